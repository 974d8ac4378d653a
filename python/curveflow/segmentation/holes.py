"""Holes and islands that a contour cannot make by moving: seeded where the pixels ask for them."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import InvalidRegionError
from curveflow.region import Region
from curveflow.segmentation.frame import FloatArray, PixelFrame


def seeded_region(
    region: Region,
    inside: npt.NDArray[np.bool_],
    frame: PixelFrame,
    *,
    region_term: FloatArray,
    eps: float,
    speed: float,
    spacing: float,
) -> Region:
    """``region`` with a hole round every patch of pixels inside it that prefer the outside, and
    an outer contour round every patch outside it that prefers the inside, where that lowers
    the energy the flow descends.

    A contour can split, merge and vanish, but not open a hole where it does not pass: a
    one-pixel background line inside the horse's tail (6 pixels) stays inside whatever the
    force says there. The flow ``β = −εk + speed · r`` descends ``E = ε L − speed ∬_in r dA``,
    ``r`` the normalised region term (``region_term``, per pixel, > 0 where a pixel prefers the
    inside). A patch (4-connected pixels of one sign, at least two pixels from the region's
    boundary and from the image's border, so that its outline is disjoint from every curve)
    is outlined through the midpoints between its pixels and their neighbours (the 0.5 level
    of its mask), and seeded if flipping the area ``A`` and length ``L`` of that outline lowers
    ``E``: ``speed · |r̄| · A > ε L``, ``r̄`` the patch's mean. A lone pixel passes only if
    ``|r̄| > 5.66 ε / speed`` (its outline is a diamond, ``L / A = 4√2``), and ε grows with the
    noise (:func:`~curveflow.segmentation.segmenter._pixel_terms`), so noise seeds little
    (none on the noisy horse at 0.4); what is seeded then evolves with the rest, and a seed
    that the image does not hold vanishes.
    ``inside`` is the region's label mask (the pixels whose centre it encloses).
    """
    ndimage = require("scipy.ndimage", extra="segmentation", purpose="finding the patches")
    measure = require("skimage.measure", extra="segmentation", purpose="outlining the patches")
    holes, islands = list(region.holes), list(region.outer)
    for side, sign in ((inside, -1.0), (~inside, 1.0)):
        # Two pixels from the other side and from the border: a 5 × 5 erosion (separable, as a
        # minimum filter, a third of the time of binary_erosion's).
        far = ndimage.minimum_filter(side, size=5, mode="constant", cval=False)
        labels, count = ndimage.label(far & (sign * region_term > 0.0))
        if not count:
            continue
        flat = labels.ravel()
        sizes = np.bincount(flat, minlength=count + 1)[1:]
        mean = sign * np.bincount(flat, weights=region_term.ravel(), minlength=count + 1)[1:] / sizes
        # The outlines' area A is n − 1/2 for a patch of n pixels, plus 1/2 for each hole of its
        # own (each convex corner cuts an eighth of a pixel, each concave one adds one), and
        # their length at least 2√(πA), the circle's: a patch that fails with A = n (at most
        # one hole) fails with its outlines (|r̄| A / L grows with A), and is not traced.
        hopeful = np.flatnonzero(speed * mean * sizes > eps * 2.0 * np.sqrt(np.pi * sizes))
        if not hopeful.size:
            continue
        # The boxes of the hopeful patches only (finding every patch's box costs 10 ms at noise 0.4).
        kept = np.zeros(count + 1, dtype=np.intp)
        kept[hopeful + 1] = np.arange(1, hopeful.size + 1)
        for k, box in zip(hopeful, ndimage.find_objects(kept[labels]), strict=True):
            patch = np.zeros((box[0].stop - box[0].start + 2, box[1].stop - box[1].start + 2))
            patch[1:-1, 1:-1] = labels[box] == k + 1
            outlines = []
            for contour in measure.find_contours(patch, 0.5):
                rows = contour[:-1, 0] + (box[0].start - 1)
                cols = contour[:-1, 1] + (box[1].start - 1)
                # find_contours runs round the patch's outline clockwise in this frame and round
                # a hole of its own counter-clockwise: reversed, the patch is as an object of a
                # region has it, its outline counter-clockwise.
                outlines.append(Curve._made(*frame.xy(rows, cols)).reversed())
            area = sum(c.polygon_area for c in outlines)
            if speed * mean[k] * area <= eps * sum(c.length for c in outlines):
                continue
            for curve in outlines:
                # A hole's patch goes in as a hole round islands (its own holes), an object's
                # as an island round holes.
                ring = curve if sign > 0.0 else curve.reversed()
                (islands if ring.is_counter_clockwise else holes).append(
                    ring.resample(max(8, round(ring.length / spacing)))
                )
    if len(holes) == len(region.holes) and len(islands) == len(region.outer):
        return region
    try:
        return Region(islands, holes)
    except InvalidRegionError:
        return region
