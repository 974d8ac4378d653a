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
from curveflow.segmentation.frame import FloatArray, PixelFrame
from curveflow.segmentation.geodesic import geodesic_flow
from curveflow.segmentation.images import contrast_range, grey_image
from curveflow.segmentation.initial import Grid, Init, initial_contours
from curveflow.segmentation.masks import Labels, region_labels
from curveflow.segmentation.stopping import StationaryStop
from curveflow.solution import StepInfo, StopReason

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
into a leg or shrinking round it keeps its nodes evenly spread."""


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
    """The last run (with ``refine`` the refining run): its states, events (merges, splits,
    vanished contours), diagnostics and stop reason; plots, animations and writers work on it."""
    first_run: RegionSolution = field(repr=False)
    """The first run: where the contours travelled from their start (the same as
    ``solution`` without ``refine``)."""
    means: tuple[float, float] | None
    """``(c_in, c_out)`` the Chan–Vese run ended with, over the whole region (``None`` for
    the geodesic model)."""
    shape: tuple[int, int]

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

    @property
    def stop_reason(self) -> StopReason | None:
        """Why the last run ended: ``"stationary"`` (the stopping rule), ``"t_end"``,
        ``"collapsed"`` (every contour vanished), ``"callback"``, or ``None`` when a contour
        folded (the last good state is kept)."""
        return self.solution.stop_reason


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
        (0 for none), and of the gradient of the edge indicator (> 0).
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
        The time step (a step moves a contour at most ``speed · dt`` pixels) and the longest
        run.
    window, tol
        The stopping rule (:class:`~curveflow.segmentation.StationaryStop`): stop with
        ``stop_reason`` ``"stationary"`` once the area change per unit length and the centroid
        have moved less than ``tol`` pixels per unit time over ``window`` time units.
    save_every
        Keep every k-th state in the runs' solutions (the first and the last always).
    refine
        After the run stops, run again from its contours with ε × 1/8, the node spacing and
        the step halved and ``sigma`` × 0.75 (until they stop again): the first run needs
        ``eps / speed`` of about the node spacing, so that fronts meeting where a contour
        shrinks round a corner stay resolved
        (smaller, they fold into swallowtails); once the contour sits on the boundary nothing
        travels far, and the finer run sharpens corners and narrow parts (on the noisy horse
        at σ = 0.25: IoU 0.9901 → 0.9971).
    callback
        Called after every step of both runs with its :class:`~curveflow.StepInfo`; a truthy
        return value stops that run (``"callback"``).

    >>> import curveflow as cf
    >>> yy, xx = np.mgrid[:64, :64]
    >>> disk = (yy - 30) ** 2 + (xx - 34) ** 2 < 15**2
    >>> result = cf.segment(disk.astype(float))
    >>> str(result.solution.stop_reason), cf.segmentation.intersection_over_union(result.mask, disk)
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

    run = _RunSettings(TOPOLOGY[objects], dt, t_end, window, tol, save_every, callback)
    first, force = _evolve_region(_initial_region(curves), flows(eps, sigma, dt), run)
    last = first
    if refine and _final(first).n_curves:
        fine = dataclasses.replace(run, dt=dt * REFINE_DT)
        start = _resampled(_final(first), spacing * REFINE_SPACING)
        last, force = _evolve_region(start, flows(eps * REFINE_EPS, sigma * REFINE_SIGMA, fine.dt), fine)
    region = _final(last)
    means = None if force is None else force.means
    return Segmentation(region, region_labels(region, frame), last, first, means, frame.shape)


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
    stop = StationaryStop(window=run.window, tol=run.tol)

    def observe(info: StepInfo) -> bool:
        stopped = stop(info)
        return bool(run.callback(info)) if run.callback is not None and not stopped else stopped

    try:
        solution = evolve(
            region,
            flow,
            scheme=SCHEME,
            redistribution=REDISTRIBUTION,
            dt=run.dt,
            t_end=run.t_end,
            save_every=run.save_every,
            callback=observe,
            topology=run.topology,
            crossing="ignore",
        )
    except BreakdownError as err:
        # A contour that folds or crosses another (fronts meeting in a narrow gap within one
        # step) ends the run at its last good state, with no stop reason.
        if not isinstance(err.solution, RegionSolution):
            raise
        solution = err.solution
    if stop.stopped:
        solution.stop_reason = StopReason.STATIONARY
    return solution, force
