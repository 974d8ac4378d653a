"""One call for the common case: an image and an initial contour in, contours, labels and runs out."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from curveflow._checks import count, positive
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import BreakdownError, InvalidParameterError, InvalidRegionError
from curveflow.evolve import evolve
from curveflow.flows import CurvatureFlow
from curveflow.redistribution import Redistribution
from curveflow.region import Region
from curveflow.region_solution import RegionSolution
from curveflow.segmentation.chan_vese import POLARITIES, ChanVeseForce
from curveflow.segmentation.edges import edge_indicator, inverse_gaussian_gradient, smoothing_sigma
from curveflow.segmentation.flips import flipped_labels
from curveflow.segmentation.frame import FloatArray, PixelFrame
from curveflow.segmentation.geodesic import geodesic_flow
from curveflow.segmentation.images import contrast_range, grey_image, noise_deviation
from curveflow.segmentation.initial import Grid, Init, initial_contours
from curveflow.segmentation.masks import Labels, mask_outlines, region_labels
from curveflow.solution import StepInfo, StopReason
from curveflow.stopping import StationaryStop

MODELS = ("chan-vese", "geodesic")
EDGES = ("inverse-gaussian", "rational")
OBJECTS = ("merge", "apart")
TOPOLOGY = {"merge": "on", "apart": "keep apart"}
"""The region run's topology for each choice of ``objects``: contours that meet merge, or
stop where they meet (both split where a contour pinches off)."""

SCHEME = "semi-implicit"
"""One linear solve a step, stable in the curvature term at any step: what large steps need."""
REFINE_EPS, REFINE_SPACING, REFINE_DT, REFINE_SIGMA = 0.125, 0.5, 0.5, 0.75
"""The refining run's ε, node spacing, time step and smoothing σ, as shares of the first run's
(scanned on the noisy horse: ε 1/4 or 1/8, σ 1, 0.75, 0.6 or 0.5, dt 1/2 or 1/4; this is the
best that stops at every noise level, docs/segmentation.md)."""
REDISTRIBUTION = Redistribution(omega=1.0)
"""Asymptotically uniform spacing, relaxed within about one unit of time: a contour growing
into a leg or shrinking round it keeps its nodes evenly spread (the first and the refining
run bound its speed to a node spacing a step, :func:`_bounded`)."""
FINAL_SPACING, FINAL_DT, FINAL_STEPS = 0.25, 0.125, 40
"""The Chan–Vese model's final pass, on the unsmoothed image: its node spacing and time step
as shares of the first run's (a step moves a node at most ``speed · dt`` = 0.25 pixel with the
defaults, half the node spacing, so that neighbours pushed apart by pixels of either sign do
not cross), and its length in steps, which at most ``5 · speed · dt`` = 10 pixels of travel
(docs/segmentation.md, "The final pass")."""
FINAL_NOISE = 3.0
"""The final pass's ε is ``FINAL_NOISE · speed · σn² / (c_in − c_out)²``, ``σn²`` the noise
variance left about the two means: the region term's weight against the length's falls as
the noise rises (scanned on the noisy horse and blobs: 1.5, 2, 3, 4.5, 6, 9)."""
FINAL_REDISTRIBUTION = Redistribution(eps1=0.0, kappa1=1.0)
"""Relaxation to uniform spacing without the ``kβ`` term: on the unsmoothed image β changes
sign between neighbouring nodes, ``kβ`` is large where they zigzag, and the tangential
velocity it integrates slid nodes round the tips of one-pixel fingers, cutting them off."""


@dataclass(frozen=True)
class Segmentation:
    """What :func:`segment` returns."""

    region: Region
    """The final region in the image's plane (``x = col, y = rows − 1 − row``): its outer
    contours counter-clockwise and its holes clockwise (empty when every contour vanished)."""
    labels: Labels = field(repr=False)
    """An ``int32`` image of the input's shape: 0 outside, ``k + 1`` inside outer contour
    ``k`` (``region.outer[k]``) and not in one of its holes."""
    solution: RegionSolution = field(repr=False)
    """The last run (with ``refine`` the Chan–Vese model's final pass, the geodesic model's
    refining run): its states, events (merges, splits, vanished contours) and diagnostics;
    plots, animations and writers work on it."""
    first_run: RegionSolution = field(repr=False)
    """The first run: where the contours travelled from their start (the same as
    ``solution`` without ``refine``)."""
    means: tuple[float, float] | None
    """``(c_in, c_out)`` the Chan–Vese run ended with, over the whole region (``None`` for
    the geodesic model)."""
    shape: tuple[int, int]
    runs: tuple[RegionSolution, ...] = field(repr=False)
    """Every run in order: the first, then with ``refine`` the refining run and (Chan–Vese)
    the final pass."""
    stop_reason: StopReason | None
    """Why the runs ended: that of the last run with a stopping rule (the final pass is a fixed
    number of steps, so with ``refine`` the refining run's): ``"stationary"`` (the stopping
    rule), ``"t_end"``, ``"collapsed"`` (every contour vanished), ``"callback"``, or ``None``
    when a contour folded (the last good state is kept)."""

    @property
    def curves(self) -> tuple[Curve, ...]:
        """The final contours, outer ones first, then the holes."""
        return self.region.curves

    @property
    def contours(self) -> list[FloatArray]:
        """The final contours as ``(n, 2)`` arrays of sub-pixel ``(row, col)``, as
        ``skimage.measure.find_contours`` returns them (not repeating the first point)."""
        frame = PixelFrame(*self.shape)
        return [frame.row_col(c.x, c.y) for c in self.curves]

    @property
    def mask(self) -> npt.NDArray[np.bool_]:
        """``labels > 0``: the pixels inside the region."""
        return self.labels > 0


def segment(
    image: npt.ArrayLike,
    init: Init = "box",
    *,
    model: str = "chan-vese",
    channel_axis: int | None = None,
    sigma: float = 1.0,
    eps: float = 2.0,
    speed: float = 2.0,
    lambda1: float = 1.0,
    lambda2: float = 1.0,
    polarity: str = "auto",
    edge: str = "rational",
    contrast: float = 0.05,
    alpha: float = 100.0,
    balloon: float = 0.0,
    attraction: float = 1.0,
    objects: str = "merge",
    spacing: float = 2.0,
    dt: float = 1.0,
    t_end: float = 1000.0,
    window: float = 10.0,
    tol: float = 0.01,
    save_every: int = 10,
    refine: bool = True,
    callback: Callable[[StepInfo], object] | None = None,
) -> Segmentation:
    """Segments ``image`` by evolving ``init`` with the Chan–Vese region force or the geodesic
    active contour, until the region stops moving.

    Lengths are in pixels, times in the flow's units (a speed of 1 moves a contour one pixel
    per unit time). The defaults segment the scikit-image gallery's images (``data.horse()``
    with noise, ``data.coins()``, ``data.binary_blobs()``; docs/segmentation.md).

    Parameters
    ----------
    image
        A 2-D grey image (booleans, integers scaled as :func:`~curveflow.io.curve_from_image`
        does, floats as they are); a colour image needs ``channel_axis`` (converted by
        luminance, as ``skimage.color.rgb2gray``). No NaN; not constant.
    init
        The initial contour(s): ``"box"`` (the image less 5 pixels, shrinking onto the
        objects; the default), ``"grid"`` (circles of 5 pixels every 16 everywhere, "find
        every object"; needs ``polarity``), a
        :class:`~curveflow.segmentation.Box`, :class:`~curveflow.segmentation.Seeds` (circles
        around ``(row, col)`` points, growing inside the objects), an ``(n, 2)`` array of
        ``(row, col)`` points, a :class:`~curveflow.Curve` in the image's plane, or a boolean
        mask of the image's shape (its regions' outlines). Every node must lie in the image.
    model
        ``"chan-vese"`` (region means; the default) or ``"geodesic"`` (edges).
    sigma
        The Gaussian smoothing of the image in pixels: of the values the Chan–Vese force reads
        (0 for none; its final pass reads the image as it is), and of the gradient of the edge
        indicator (> 0).
    eps
        ε, the weight of the curvature term (pixels² per unit time): with ``speed`` it sets the
        sharpest corner kept, of radius about ``eps / speed`` pixels.
    speed
        The Chan–Vese force's largest speed, pixels per unit time (at pixels equal to a mean).
    lambda1, lambda2
        The weights of the inside and the outside term (Chan–Vese's λ1, λ2).
    polarity
        What the inside is: ``"auto"`` (the region the initial contour encloses; its mean is
        ``c_in`` as measured), ``"bright"`` or ``"dark"`` (``c_in`` is the brighter / darker
        mean, whichever side it was measured on). The inside of a contour is fixed by its
        orientation (counter-clockwise: the inside is on the left), so the object is never
        swapped for the background (docs/segmentation.md).
    edge, contrast, alpha
        The geodesic model's edge indicator: ``"rational"``, ``1 / (1 + |∇G_σ*I|² / contrast²)``
        (``contrast`` in grey levels per pixel: a gradient of ``contrast`` halves ``g``; on
        ``data.coins()`` IoU 0.991 against the reference, 0.961 with 0.1, where some edges fade
        below it), or ``"inverse-gaussian"``, ``1 / sqrt(1 + alpha |∇G_σ*I|)``
        (scikit-image's).
    balloon, attraction
        The geodesic model's ``b`` (pixels per unit time, either sign: > 0 inflates a contour
        started inside its object, < 0 shrinks one started round it; 0, the default, only
        snaps a contour that starts near the edges onto them) and ``c`` (≥ 0, the pull down
        the slope of ``g``). A balloon crosses an edge where ``b g`` beats ``c |∇g|``: on the
        noisy horse (σ = 0.25) ``b`` = 0.5 with ``c`` = 3, ``sigma`` 2, ``dt`` 0.5 from a seed
        (docs/segmentation.md). The image's border is an edge to this model: a contour stops
        there.
    objects
        ``"merge"`` (contours that meet become one; the default) or ``"apart"`` (contours stop
        where they meet, so objects never merge). Either way every contour evolves in one
        region run (:func:`curveflow.evolve` with ``topology="on"`` or ``"keep apart"``): a
        contour that pinches off splits, one that shrinks away vanishes, and the Chan–Vese
        means are those inside and outside all of them together.
    spacing
        The node spacing in pixels (a contour starts with enough nodes for a length of the
        image's border at this spacing).
    dt, t_end
        The time step (a step moves a contour at most ``speed · dt`` pixels, and in the first
        and the refining run its nodes slide along it at most about a node spacing: the
        tangential velocity is bounded by the run's spacing over its step, docs/segmentation.md)
        and the longest run.
    window, tol
        The stopping rule (:class:`~curveflow.StationaryStop`, evaluated by the core): stop
        with ``stop_reason`` ``"stationary"`` once no part of the boundary has moved more than
        ``tol`` pixels per unit time, in the normal direction, over ``window`` time units.
    save_every
        Keep every k-th state in the runs' solutions (the first and the last always).
    refine
        After the run stops, run again from its contours with ε × 1/8, the node spacing and
        the step halved and ``sigma`` × 0.75 (until they stop again): the first run needs
        ``eps / speed`` of about the node spacing, so that fronts meeting where a contour
        shrinks round a corner stay resolved
        (smaller, they fold into swallowtails); once the contour sits on the boundary nothing
        travels far, and the finer run sharpens corners and narrow parts. The Chan–Vese model
        then makes a final pass of 40 steps on the unsmoothed image (node spacing / 4, step
        / 8, ε from the noise left about the means; with ``objects="merge"`` from the outlines
        of the refined labels with the patches of pixels flipped whose flip lowers the
        energy: strands, gaps and holes the smoothing lost), which keeps one-pixel strands and
        gaps and decides each boundary pixel by its own value (on the noisy horse at σ = 0.25:
        IoU 0.9901 after the first run, 0.9971 after the refining run, 0.9989 after the final
        pass; at 0.1 the exact mask; docs/segmentation.md).
    callback
        Called after every step of every run with its :class:`~curveflow.StepInfo` (the step
        the stopping rule stops at included); a truthy return value stops that run
        (``"callback"``).

    >>> import curveflow as cf
    >>> yy, xx = np.mgrid[:64, :64]
    >>> disk = (yy - 30) ** 2 + (xx - 34) ** 2 < 15**2
    >>> result = cf.segment(disk.astype(float))
    >>> str(result.stop_reason), cf.segmentation.intersection_over_union(result.mask, disk)
    ('stationary', 1.0)
    """
    if model not in MODELS:
        raise InvalidParameterError(f"unknown model {model!r}: choose one of {', '.join(map(repr, MODELS))}")
    for name, value, names in (
        ("polarity", polarity, POLARITIES),
        ("objects", objects, OBJECTS),
        ("edge", edge, EDGES),
    ):
        if value not in names:
            raise InvalidParameterError(
                f"unknown {name} {value!r}: choose one of {', '.join(map(repr, names))}"
            )
    values = grey_image(image, channel_axis=channel_axis)
    contrast_range(values)
    frame = PixelFrame.of(values)
    sigma = smoothing_sigma(sigma, values.shape, allow_zero=model == "chan-vese")
    eps = positive("eps", eps, allow_zero=True)
    spacing, dt, window, tol = (
        positive(n, v) for n, v in (("spacing", spacing), ("dt", dt), ("window", window), ("tol", tol))
    )
    t_end = positive("t_end", t_end)
    save_every = count("save_every", save_every)
    if (
        model == "chan-vese"
        and polarity == "auto"
        and (isinstance(init, Grid) or (isinstance(init, str) and init == "grid"))
    ):
        raise InvalidParameterError(
            "a grid of circles encloses objects and background alike, so what it encloses does not "
            "say which is the inside: give polarity='bright' or 'dark'"
        )
    curves = initial_contours(init, frame, spacing=spacing)
    if model == "chan-vese":
        speed = positive("speed", speed)
        lambda1, lambda2 = positive("lambda1", lambda1), positive("lambda2", lambda2)

        def flows(eps: float, sigma: float, dt: float) -> tuple[CurvatureFlow, ChanVeseForce | None]:
            upright = frame.upright(_smoothed(values, sigma))
            force = ChanVeseForce(
                frame,
                upright,
                speed=speed,
                lambda1=lambda1,
                lambda2=lambda2,
                polarity=polarity,
                border=4.0 * speed * dt,
            )
            return CurvatureFlow(eps=eps, force=force), force
    else:
        g = (
            edge_indicator(values, sigma=sigma, contrast=contrast)
            if edge == "rational"
            else inverse_gaussian_gradient(values, alpha=alpha, sigma=sigma)
        )
        attraction = positive("attraction", attraction, allow_zero=True)

        def flows(eps: float, sigma: float, dt: float) -> tuple[CurvatureFlow, ChanVeseForce | None]:
            return geodesic_flow(g, frame, eps=eps, balloon=balloon, attraction=attraction), None

    run = _RunSettings(
        TOPOLOGY[objects], dt, t_end, window, tol, save_every, callback, _bounded(REDISTRIBUTION, spacing, dt)
    )
    first, force = _evolve_region(_initial_region(curves), flows(eps, sigma, dt), run)
    runs = [first]
    if refine and _final(first).n_curves:
        fine = dataclasses.replace(
            run,
            dt=dt * REFINE_DT,
            redistribution=_bounded(REDISTRIBUTION, spacing * REFINE_SPACING, dt * REFINE_DT),
        )
        start = _resampled(_final(first), spacing * REFINE_SPACING)
        refined, force = _evolve_region(start, flows(eps * REFINE_EPS, sigma * REFINE_SIGMA, fine.dt), fine)
        runs.append(refined)
        start = _resampled(_final(refined), spacing * FINAL_SPACING)
        inside = region_labels(start, frame) > 0 if model == "chan-vese" else np.zeros(0, dtype=bool)
        if inside.any() and not inside.all():
            # The Chan–Vese model's final pass: a fixed number of steps, on the unsmoothed image.
            final = dataclasses.replace(
                run, dt=dt * FINAL_DT, t_end=FINAL_STEPS * dt * FINAL_DT, redistribution=FINAL_REDISTRIBUTION
            )
            terms, final_eps = _pixel_terms(
                values, start, frame, speed=speed, lambda1=lambda1, lambda2=lambda2, polarity=polarity
            )
            if objects == "merge":
                # Contours that merge change the region's topology freely: the pass starts from
                # the outlines of the refined labels with the patches flipped that ask for it
                # (strands and gaps the smoothing lost, holes and islands no contour passes).
                # Kept apart, each object keeps its own (and the region term of every pixel is
                # not needed).
                flipped = flipped_labels(
                    inside, terms(*frame.centres()).reshape(values.shape), eps=final_eps, speed=speed
                )
                outlined = _outlined(flipped, frame, spacing * FINAL_SPACING)
                start = start if outlined is None else outlined
            passed, force = _evolve_region(start, flows(final_eps, 0.0, final.dt), final)
            runs.append(passed)
    stopped = runs[-2] if len(runs) == 3 else runs[-1]
    region = _final(runs[-1])
    means = None if force is None else force.means
    return Segmentation(
        region,
        region_labels(region, frame),
        runs[-1],
        first,
        means,
        frame.shape,
        tuple(runs),
        stopped.stop_reason,
    )


def _bounded(redistribution: Redistribution, spacing: float, dt: float) -> Redistribution:
    """``redistribution`` with its nodes sliding at most about one node spacing a step.

    The running sum of the tangential velocity grows with a contour's length and winding:
    shrinking from the box onto a dozen noisy blobs it reached 15–30 pixels per unit time
    against the force's 2, and the scheme's implicit tangential term then damped lobes the
    force was pushing out until whole objects were dropped without any topological event
    (docs/segmentation.md, "The tangential velocity's bound")."""
    return dataclasses.replace(redistribution, max_speed=spacing / dt)


def _final(solution: RegionSolution) -> Region:
    """The region a run ended with: none where it vanished (a lone curve's run keeps the last
    state before its collapse, a speck of the size of a step)."""
    return Region._empty() if solution.stop_reason == StopReason.COLLAPSED else solution.regions[-1]


def _resampled(region: Region, spacing: float) -> Region:
    """``region`` with its nodes ``spacing`` apart; as it is where the resampled contours
    would touch (contours kept apart end within a contact distance of each other, and the
    chords of a resampled concave corner move it out by a fraction of a pixel)."""
    try:
        return Region(
            [c.resample(spacing=spacing) for c in region.outer],
            [c.resample(spacing=spacing) for c in region.holes],
        )
    except InvalidRegionError:
        return region


def _outlined(mask: npt.NDArray[np.bool_], frame: PixelFrame, spacing: float) -> Region | None:
    """The region of ``mask``'s outlines with nodes about ``spacing`` apart, or ``None`` where
    it has no region (every pixel flipped to one side)."""
    if not mask.any() or mask.all():
        return None
    # Not clipped to the image: a border pixel's centre would lie on the outline (the pass's
    # force has its ramp outside the image, where a contour pressed against the border settles).
    outlines = mask_outlines(mask, frame, clip=False)
    curves = [c.resample(max(8, round(c.length / spacing))) for c in outlines]
    try:
        return Region(
            [c for c in curves if c.is_counter_clockwise], [c for c in curves if not c.is_counter_clockwise]
        )
    except InvalidRegionError:
        return None


def _initial_region(curves: Sequence[Curve]) -> Region:
    """The initial contours as one region: the counter-clockwise ones its outer curves, the
    clockwise ones (a mask's holes) its holes."""
    try:
        return Region(
            [c for c in curves if c.is_counter_clockwise], [c for c in curves if not c.is_counter_clockwise]
        )
    except InvalidRegionError as err:
        raise InvalidRegionError(
            f"the initial contours must not overlap or touch: {err}; give seeds farther apart, or "
            "one contour round the objects they share"
        ) from err


def _pixel_terms(
    values: FloatArray,
    region: Region,
    frame: PixelFrame,
    *,
    speed: float,
    lambda1: float,
    lambda2: float,
    polarity: str,
) -> tuple[ChanVeseForce, float]:
    """The normalised region term on the unsmoothed image, and the final pass's ε, for
    ``region``.

    The region term is the Chan–Vese force's own (the core's, with ``speed`` 1), with the
    means it takes of ``region``: read at the pixel centres, where the bilinear image is the
    pixel's value, it is what the flips decide by, as the final pass will see it.

    Chan–Vese's energy is the negative log-likelihood of an image of two means under Gaussian
    noise of variance ``σn²`` when its region terms are weighted by ``1 / (2 σn²)``: against
    the length term the region term should weigh less the noisier the image. Normalised by
    ``(c_in − c_out)²``, as the force is, that makes ``ε ∝ speed · σn² / (c_in − c_out)²``
    (``FINAL_NOISE``): 0.06 at noise 0.1 on the horse, keeping its one-pixel strands, and 0.97
    at 0.4, where a smaller one lets the contour chase the noise. ``σn`` is the image's own
    (:func:`noise_deviation`), not that of the region's two sides about their means, which
    would count the pixels the refined contour has wrong.
    """
    force = ChanVeseForce(
        frame, frame.upright(values), speed=1.0, lambda1=lambda1, lambda2=lambda2, polarity=polarity
    )
    curves = region.curves
    force.observe_region(
        0.0,
        np.concatenate([c.x for c in curves]),
        np.concatenate([c.y for c in curves]),
        [len(c) for c in curves],
    )
    assert force.means is not None
    c_in, c_out = force.means
    contrast = max(abs(c_in - c_out), 1e-6 * float(values.max() - values.min()))
    return force, FINAL_NOISE * speed * noise_deviation(values) ** 2 / contrast**2


def _smoothed(values: FloatArray, sigma: float) -> FloatArray:
    if sigma == 0.0:
        return values
    ndimage = require("scipy.ndimage", extra="segmentation", purpose="smoothing the image")
    smoothed: FloatArray = ndimage.gaussian_filter(values, sigma, mode="nearest")
    return smoothed


@dataclass(frozen=True)
class _RunSettings:
    """What every run of a segmentation is given besides its contours and flow."""

    topology: str
    dt: float
    t_end: float
    window: float
    tol: float
    save_every: int
    callback: Callable[[StepInfo], object] | None
    redistribution: Redistribution


def _evolve_region(
    region: Region,
    flow_and_force: tuple[CurvatureFlow, ChanVeseForce | None],
    run: _RunSettings,
) -> tuple[RegionSolution, ChanVeseForce | None]:
    """One region run of every contour together, until the region stops moving.

    A Chan–Vese force is shown the whole region before every step (its ``observe_region``),
    so that its means are those inside and outside every contour at once, holes subtracted;
    the topology merges contours that meet (``"on"``) or stops them there (``"keep apart"``),
    and drops those that vanish. One contour is the region of one contour, by the same path.
    """
    flow, force = flow_and_force
    try:
        solution = evolve(
            region,
            flow,
            scheme=SCHEME,
            redistribution=run.redistribution,
            dt=run.dt,
            t_end=run.t_end,
            save_every=run.save_every,
            callback=run.callback,
            topology=run.topology,
            crossing="ignore",
            stationary=StationaryStop(window=run.window, tol=run.tol),
        )
    except BreakdownError as err:
        # A contour that folds or crosses another (fronts meeting in a narrow gap within one
        # step) ends the run at its last good state, with no stop reason.
        if not isinstance(err.solution, RegionSolution):
            raise
        solution = err.solution
    return solution, force
