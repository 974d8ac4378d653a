"""The final pass's start: the refined labels with every patch of pixels flipped that asks for it."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow._optional import require
from curveflow.segmentation.frame import FloatArray


def _cell_tables() -> tuple[FloatArray, FloatArray]:
    """The outline of a mask through its pixels' edge midpoints (its 0.5 level, as
    ``skimage.measure.find_contours`` traces it, pixels inside joined through edges only) cell
    by cell: for each of the 16 masks of a cell of 2 × 2 pixel centres (bit ``q`` for corner
    ``q``: top left, top right, bottom left, bottom right) the outline's length in the cell and
    the area inside it in each corner's quarter of the cell."""
    length = np.zeros(16)
    area = np.zeros((16, 4))
    beside = ((1, 2), (0, 3), (0, 3), (1, 2))  # the corners sharing a cell edge with corner q
    for code in range(16):
        bit = [(code >> q) & 1 for q in range(4)]
        diagonal_pair = bit[0] == bit[3] != bit[1] == bit[2]
        # One corner cut off (by one or three inside): a diagonal of half a pixel; two
        # beside each other: a straight line across; two diagonal: two cut corners.
        length[code] = {1: np.sqrt(0.5), 2: np.sqrt(2.0) if diagonal_pair else 1.0, 3: np.sqrt(0.5)}.get(
            sum(bit), 0.0
        )
        for q in range(4):
            a, b = beside[q]
            if bit[q]:
                area[code, q] = 0.25 if bit[a] or bit[b] else 0.125
            elif bit[a] and bit[b] and not diagonal_pair:
                area[code, q] = 0.125  # the one corner outside, cut off its quarter's half
    return length, area


_LENGTH, _AREA = _cell_tables()


def flipped_labels(
    inside: npt.NDArray[np.bool_], region_term: FloatArray, *, eps: float, speed: float
) -> npt.NDArray[np.bool_]:
    """``inside`` (a region's label mask) with patches of pixels flipped, one after another,
    while a flip lowers the energy the flow descends.

    The flow ``β = −εk + speed · r`` descends ``E = ε L − speed ∬_in r dA``, ``r`` the
    normalised region term (``region_term``, per pixel, > 0 where a pixel prefers the inside).
    Here ``E`` is that of the outline of a label mask through its pixels' edge midpoints,
    ``∬ r dA`` taken as each pixel's ``r`` over the part of its square the outline encloses
    (both summed cell by cell, :func:`_cell_tables`). A patch is a 4-connected set of pixels on
    one side that prefer the other; flipping it changes ``E`` only in the cells it touches, so
    patches that share no cell are weighed independently, and of those that do the one whose
    flip lowers ``E`` most goes first (a greedy descent to a mask that no single patch's flip
    improves; a pair that only together would lower ``E`` stays).

    A contour can move onto a pixel that its side's force pulls it to, but not where the force
    it reads gives it no grip: a one-pixel strand or gap lost to the refining run's smoothing
    (a 1-px line at σ = 0.75 peaks at 0.495, under the midpoint) grows back into its slit at
    0.15–0.5 pixel per unit time on the unsmoothed image, where the bilinear read at the slit's
    tip is diluted by its walls, and its last pixel, with one neighbour on its side, lies under
    a bump of the interpolant narrower than the node spacing. Nor can it open a hole where it
    does not pass. On the pixels, each is one flip: a strand of ``n`` pixels of ``|r| ≈ 1`` at
    noise 0.1 changes ``E`` by about ``2 ε n − speed · n`` (ε = 0.06), while a lone noise
    pixel inside needs ``|r| > 4√2 ε / speed`` (its outline is a diamond, ``L / A = 4√2``) and
    ε grows with the noise (:func:`~curveflow.segmentation.segmenter._pixel_terms`).

    A patch that touches no pixel of the other side (in the 8-neighbourhood) is outlined alone,
    enclosing at least half its ``n`` pixels' area: its flip lowers ``E`` only if
    ``speed · Σ|r| > ε · 2 √(π n / 2)`` (the circle's length for that area), and the others are
    not weighed.
    """
    ndimage = require("scipy.ndimage", extra="segmentation", purpose="finding the patches")
    mask = np.pad(inside, 1)
    term = np.pad(region_term, 1)
    # The pixels with a pixel of the other side among their 8 neighbours: the corners of the
    # cells of both sides.
    cells = mask[:-1, :-1].astype(np.int8) + mask[:-1, 1:] + mask[1:, :-1] + mask[1:, 1:]
    mixed = (cells > 0) & (cells < 4)
    near = np.zeros_like(mask)
    for a, b in ((0, 0), (0, 1), (1, 0), (1, 1)):
        near[a : a + mixed.shape[0], b : b + mixed.shape[1]] |= mixed
    # Every weighed patch of either side, numbered from 1 across both (0: none).
    patch = np.zeros(mask.shape, dtype=np.intp)
    count = 0
    for side, sign in ((mask, -1.0), (~mask, 1.0)):
        pixels = side & (sign * term > 0.0)
        labels, found = ndimage.label(pixels)
        if not found:
            continue
        candidates = np.flatnonzero(pixels)
        of = labels.ravel()[candidates]
        weighed = np.zeros(found + 1, dtype=bool)
        weighed[of[near.ravel()[candidates]]] = True
        sizes = np.bincount(of, minlength=found + 1)
        pull = sign * np.bincount(of, weights=term.ravel()[candidates], minlength=found + 1)
        weighed |= speed * pull > eps * np.sqrt(2.0 * np.pi * sizes)
        weighed[0] = False
        number = np.where(weighed, np.cumsum(weighed) + count, 0)
        patch += number[labels]
        count += int(weighed.sum())
    if not count:
        return inside.copy()
    # The cells (by their top-left pixel) with a corner in a patch, and each corner's term and
    # patch; the patches' pixels.
    offsets = ((0, 0), (0, 1), (1, 0), (1, 1))
    rows, cols = np.nonzero((patch[:-1, :-1] | patch[:-1, 1:] | patch[1:, :-1] | patch[1:, 1:]) > 0)
    corner_term = np.stack([term[rows + a, cols + b] for a, b in offsets], axis=-1)
    corner_patch = np.stack([patch[rows + a, cols + b] for a, b in offsets], axis=-1)
    pixel_rows, pixel_cols = np.nonzero(patch)
    pixel_patch = patch[pixel_rows, pixel_cols]
    # Greedy descent: every round flips each patch whose flip lowers E most among the patches
    # sharing a cell with it that would lower it too (so no two flips of a round meet, and each
    # change is exact), then weighs again those next to a flip and those that waited.
    pending = np.ones(count + 1, dtype=bool)
    pending[0] = False
    while True:
        live = pending[corner_patch].any(axis=1)
        corner_mask = np.stack([mask[rows[live] + a, cols[live] + b] for a, b in offsets], axis=-1)
        change, pairs = _changes(corner_mask, corner_term[live], corner_patch[live], pending, eps, speed)
        lowers = change < 0.0
        rivals = pairs[lowers[pairs[:, 0]] & lowers[pairs[:, 1]]]
        # Each lowering patch's rival: the lowest change among its lowering neighbours (ties to
        # the smaller number).
        rank = np.argsort(np.argsort(change, kind="stable"))
        rival = np.full(count + 1, count + 1)
        np.minimum.at(rival, rivals[:, 0], rank[rivals[:, 1]])
        np.minimum.at(rival, rivals[:, 1], rank[rivals[:, 0]])
        chosen = lowers & (rank < rival)
        if not chosen.any():
            break
        flip = chosen[pixel_patch]
        mask[pixel_rows[flip], pixel_cols[flip]] ^= True
        # Next: the lowering patches that waited and the others sharing a cell with a flip.
        pending = lowers & ~chosen
        pending[pairs[chosen[pairs[:, 0]], 1]] = True
        pending[pairs[chosen[pairs[:, 1]], 0]] = True
        pending[chosen] = False
        corner_patch[chosen[corner_patch]] = 0
        if not pending.any():
            break
    flipped: npt.NDArray[np.bool_] = mask[1:-1, 1:-1]
    return flipped


def _changes(
    corner_mask: npt.NDArray[np.bool_],
    corner_term: FloatArray,
    corner_patch: npt.NDArray[np.intp],
    pending: npt.NDArray[np.bool_],
    eps: float,
    speed: float,
) -> tuple[FloatArray, npt.NDArray[np.intp]]:
    """The change of ``E`` that flipping each ``pending`` patch alone makes (0 for the others),
    from the cells with a corner in one (each row a cell: its corners' mask, term and patch,
    0 none), and the pairs of patches that share one of those cells."""
    code = (corner_mask.astype(np.intp) << np.arange(4)).sum(axis=-1)
    before = _cell_energy(code, corner_term, eps, speed)
    change = np.zeros(pending.size)
    pairs = []
    for q in range(4):
        # Each pending patch once per cell: at the first of its corners there.
        first = pending[corner_patch[:, q]]
        for p in range(q):
            first &= corner_patch[:, p] != corner_patch[:, q]
            meet = (
                (corner_patch[:, p] > 0)
                & (corner_patch[:, q] > 0)
                & (corner_patch[:, p] != corner_patch[:, q])
            )
            pairs.append(np.column_stack([corner_patch[meet, p], corner_patch[meet, q]]))
        at = np.flatnonzero(first)
        own = ((corner_patch[at] == corner_patch[at, q : q + 1]) << np.arange(4)).sum(axis=-1)
        after = _cell_energy(code[at] ^ own, corner_term[at], eps, speed)
        change += np.bincount(corner_patch[at, q], weights=after - before[at], minlength=pending.size)
    return change, np.concatenate(pairs).astype(np.intp)


def _cell_energy(code: npt.NDArray[np.intp], term: FloatArray, eps: float, speed: float) -> FloatArray:
    """``E`` of cells of the given masks whose corners' region terms are ``term``."""
    energy: FloatArray = eps * _LENGTH[code] - speed * (_AREA[code] * term).sum(axis=-1)
    return energy
