"""The one entry point that runs a flow."""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, TypedDict, TypeVar, overload

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._checks import count, finite, positive
from curveflow._continuation import Continuation, continuation, joined, joined_regions, region_continuation
from curveflow.curve import Curve
from curveflow.errors import CurveflowError, DegenerateGridWarning, InvalidParameterError, RunInterrupted
from curveflow.flows import CurvatureFlow, Flow, SurfaceDiffusion
from curveflow.redistribution import Redistribution, TangentialVelocity
from curveflow.region import Region
from curveflow.region_solution import RegionSolution
from curveflow.solution import Solution, StepInfo
from curveflow.stopping import StationaryStop

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "DEFAULT_SCHEME",
    "SCHEMES",
    "SURFACE_DIFFUSION_SCHEMES",
    "TOPOLOGIES",
    "EvolveOptions",
    "default_redistribution",
    "evolve",
]

SCHEMES: tuple[str, ...] = tuple(_core.scheme_names())
"""Time discretisations of the curvature–force flow, in paper 1's order."""

SURFACE_DIFFUSION_SCHEMES: tuple[str, ...] = tuple(_core.surface_diffusion_scheme_names())
"""Discretisations of :class:`SurfaceDiffusion`, the default (the paper's) first."""

TOPOLOGIES: tuple[str, ...] = tuple(_core.topology_names())
"""What a contact of the boundary does (``topology=``): ``"on"`` (a curve that touches itself
splits, two that touch merge), ``"off"`` (they pass through each other), ``"keep apart"``
(splits only: distinct curves stop where they meet)."""

DEFAULT_CONTACT: float = _core.DEFAULT_CONTACT
"""Default ``contact``: segments closer than this fraction of their mean length touch."""

DEFAULT_SCHEME = "higher-order"
"""The scheme of a :class:`CurvatureFlow` run when none is named."""

DEFAULT_RTOL, DEFAULT_ATOL = 1e-3, 1e-6
"""An adaptive run's tolerances when none are given: fractions of the curve's size (SciPy's
``solve_ivp`` defaults; a picture of the curve does not change at 1e-3)."""

_TOL, _MAX_ITER, _INITIAL_GUESS, _CONDITION = 1e-8, 100, "extrapolate", "count"
ITERATION_DEFAULTS: dict[str, float | int | str] = {
    "tol": _TOL,
    "max_iter": _MAX_ITER,
    "initial_guess": _INITIAL_GUESS,
    "condition": _CONDITION,
}
"""What :func:`evolve`'s curvature-flow iteration settings mean when left unset. They default
to ``None`` so that a flow without them (surface diffusion) can tell whether they were given."""


class EvolveOptions(TypedDict, total=False):
    """The settings of :func:`evolve` that a run file's ``[solver]`` table gives, typed as
    :func:`evolve` takes them, so that ``evolve(..., **options)`` is checked against its signature
    instead of passing an untyped ``dict``."""

    scheme: str | None
    dt: float | None
    rtol: float | None
    atol: float | None
    t_end: float
    save_every: int
    save_at: Sequence[float] | None
    tol: float | None
    max_iter: int | None
    initial_guess: str | None
    condition: str | None
    crossing: str
    topology: str | None
    contact: float | None
    threads: int | None
    stationary: tuple[float, float] | None


@overload
def evolve(
    curve: Region,
    flow: Flow,
    *,
    scheme: str | None = None,
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = "auto",
    dt: float | None = None,
    t_end: float,
    rtol: float | None = None,
    atol: float | None = None,
    save_every: int = 1,
    save_at: Sequence[float] | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    initial_guess: str | None = None,
    condition: str | None = None,
    crossing: str = "raise",
    callback: Callable[[StepInfo], object] | None = None,
    store: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    resume: Solution | RegionSolution | str | os.PathLike[str] | None = None,
    topology: str | None = None,
    contact: float | None = None,
    threads: int | None = None,
    stationary: StationaryStop | tuple[float, float] | None = None,
) -> RegionSolution: ...


@overload
def evolve(
    curve: Curve | npt.ArrayLike,
    flow: Flow,
    *,
    scheme: str | None = None,
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = "auto",
    dt: float | None = None,
    t_end: float,
    rtol: float | None = None,
    atol: float | None = None,
    save_every: int = 1,
    save_at: Sequence[float] | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    initial_guess: str | None = None,
    condition: str | None = None,
    crossing: str = "raise",
    callback: Callable[[StepInfo], object] | None = None,
    store: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    resume: Solution | RegionSolution | str | os.PathLike[str] | None = None,
    topology: None = None,
    contact: None = None,
    threads: int | None = None,
    stationary: StationaryStop | tuple[float, float] | None = None,
) -> Solution: ...


@overload
def evolve(
    curve: Curve | Region | npt.ArrayLike,
    flow: Flow,
    *,
    scheme: str | None = None,
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = "auto",
    dt: float | None = None,
    t_end: float,
    rtol: float | None = None,
    atol: float | None = None,
    save_every: int = 1,
    save_at: Sequence[float] | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    initial_guess: str | None = None,
    condition: str | None = None,
    crossing: str = "raise",
    callback: Callable[[StepInfo], object] | None = None,
    store: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    resume: Solution | RegionSolution | str | os.PathLike[str] | None = None,
    topology: str | None = None,
    contact: float | None = None,
    threads: int | None = None,
    stationary: StationaryStop | tuple[float, float] | None = None,
) -> Solution | RegionSolution: ...


def evolve(
    curve: Curve | Region | npt.ArrayLike,
    flow: Flow,
    *,
    scheme: str | None = None,
    redistribution: Redistribution | TangentialVelocity | Literal["auto"] | None = "auto",
    dt: float | None = None,
    t_end: float,
    rtol: float | None = None,
    atol: float | None = None,
    save_every: int = 1,
    save_at: Sequence[float] | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    initial_guess: str | None = None,
    condition: str | None = None,
    crossing: str = "raise",
    callback: Callable[[StepInfo], object] | None = None,
    store: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    resume: Solution | RegionSolution | str | os.PathLike[str] | None = None,
    topology: str | None = None,
    contact: float | None = None,
    threads: int | None = None,
    stationary: StationaryStop | tuple[float, float] | None = None,
) -> Solution | RegionSolution:
    """Evolves ``curve`` by ``flow`` from t = 0 to ``t_end``: with fixed steps ``dt``, or, without
    ``dt``, with steps sized to the error tolerances ``rtol`` and ``atol``.

    Parameters
    ----------
    curve
        The initial curve: a :class:`Curve`, or anything :class:`Curve` takes (an ``(n, 2)`` array);
        a clockwise one is reversed (``Solution.reoriented`` says so). Or a :class:`Region` of
        several curves, each stepped by its own stepper (on several threads when the region
        is large), which returns a :class:`RegionSolution`.
    flow
        What moves the curve (the normal velocity): :class:`CurvatureFlow` or
        :class:`SurfaceDiffusion`.
    scheme
        For a :class:`CurvatureFlow`: ``"explicit"``, ``"semi-implicit"``,
        ``"fully-implicit"`` or ``"higher-order"`` (the default). For a :class:`SurfaceDiffusion`:
        ``"semi-implicit"`` (the default with ``dt``, the paper's flowing finite volumes) or
        ``"structure-preserving"`` (the default of an adaptive run: parametric finite elements that
        keep the enclosed area to round-off and never lengthen the curve, at any ``dt``; it moves
        its nodes by itself and refuses ``redistribution`` and the Gauss–Seidel solver).
    redistribution
        The tangential velocity: ``None`` (α = 0), a :class:`Redistribution`, or a prescribed
        :class:`TangentialVelocity`. The default ``"auto"`` is ``None`` for a fixed-step run (the
        papers' runs, unchanged) and for an adaptive run the asymptotically uniform
        redistribution in the curve's own time scale, :func:`default_redistribution`, which keeps
        traced contours well gridded (the structure-preserving scheme spaces its nodes itself and
        gets ``None``).
    dt, t_end
        Time step and final time; the last step is shortened to land on ``t_end``. Without
        ``dt`` the run is adaptive (see docs/adaptive-steps.md): each step's error is estimated
        and kept below its share ``dt / t_end`` of ``atol · R⁰ + rtol · R`` (``R = L/2π`` of the
        current curve, ``R⁰`` of the initial one), so that a curvature-flow run ends within that
        tolerance (surface diffusion: each step below the whole of it), steps that fail are
        retried smaller, and ``sol.stats`` counts the rejected ones and keeps the step sizes. The
        papers' reproductions give ``dt`` and are unchanged.
    rtol, atol
        Tolerances of an adaptive run, fractions of the curve's size (so a curve in pixels and the
        same one in metres take the same steps): defaults 1e-3 and 1e-6. Refused with ``dt``.
    save_every
        Keep every k-th step (the initial and the last state are always kept).
    save_at
        Times in ``[0, t_end]``, increasing, at which a state is kept as well: the step before
        each is shortened to land on it exactly (a fixed-step run then goes on to the grid point
        ``k · dt`` it was heading for).
    tol, max_iter
        Stopping rule of the semi-implicit iterations of the two iterated schemes:
        ``|L^{m(l)} − L^{m(l+1)}| ≤ tol`` (a length, default 1e-8), then one more solve; at most
        ``max_iter`` solves (default 100). An adaptive run sets its own, scale-aware rule (a tenth
        of the step's share of the tolerance, at most 10 solves before the step is retried
        smaller) and refuses ``tol``.
    initial_guess
        First iterate of those iterations: ``"extrapolate"`` (the default: 3r^m − 3r^{m−1} +
        r^{m−2}; fewer solves per step, 2.18 against 3.85 in the Table 4.14 gold run, the same
        result to the tolerance) or ``"previous"`` (r^m, as in the paper; the reproductions pin it).
        The extrapolation uses the accepted states of this run only: the first step, and the first
        after a change of Δt (a shortened last step, a halved one), start from r^m; the next from
        the linear 2r^m − r^{m−1}; a new :func:`evolve` from a saved state starts afresh.
    condition
        When a system fails the diagonal-dominance condition (3.6)/(3.15): ``"count"`` it (the
        default), ``"raise"`` a :class:`~curveflow.StabilityConditionError`, or ``"halve"`` the
        step.

        These four are curvature-flow settings. :class:`SurfaceDiffusion` refuses them: it has
        no such iterations (its Gauss–Seidel option takes ``tol`` and ``max_sweeps`` on the flow).
    crossing
        For a :class:`CurvatureFlow`, when two neighbouring nodes have overtaken each other (the
        polygon folds): ``"raise"`` a :class:`~curveflow.NodesCrossedError` (the default), or
        ``"ignore"`` it and go on, as the papers' codes did (the reproduction of the unstable
        explicit rows of Tables 4.1/4.2 does). Merged nodes and non-finite values still stop
        the run. Surface diffusion has no such check.
    callback
        Called after every step with a :class:`StepInfo`; a truthy return value stops the
        run (``stop_reason`` ``"callback"``).
    stationary
        Stop once the curves have stopped moving (``stop_reason`` ``"stationary"``): a
        :class:`~curveflow.StationaryStop` or its ``(window, tol)``, evaluated by the core after
        every accepted step (before ``callback``, which still sees that step), in fixed and
        adaptive runs, for a curve or a region. A run continued with ``resume=`` starts the
        rule's blocks afresh, so it stops at the earliest ``window`` after where it resumed.
    store, overwrite
        A netCDF file (``"run.nc"``) that every saved state is written to as it is saved,
        instead of being kept in memory: memory stays flat however long the run, a killed
        process leaves the states saved before it readable, and the returned
        :class:`Solution` reads its curves from the file (:func:`curveflow.store.open_store`
        reads it again later; ``stats.step_solves`` is left empty). An existing file is
        refused unless ``overwrite`` is true. Needs netCDF4 (``curveflow[io]``).
    resume
        Continue a run instead of starting one: a :class:`Solution` this function returned
        (stopped by ``t_end``, a callback, Ctrl-C or a breakdown: ``err.solution``), or the
        path of a store (then also ``store=`` that path; a killed process's store too). Call
        with the same arguments and a later ``t_end``: the result is that of one run to the
        new ``t_end``, bit for bit (the same states, counters and checkpoint). The flow,
        scheme, ``dt`` (or ``rtol`` and ``atol``) and ``save_every`` must be those of the run
        continued. An adaptive run continues bit for bit with its own ``t_end`` (stopped by a
        callback, Ctrl-C, a kill), and within its tolerance with a later one (its last step
        landed on the earlier ``t_end``): see docs/adaptive-steps.md. A region run of
        :class:`CurvatureFlow` continues from its :class:`RegionSolution` (its curves, ids,
        events and lineage come back from the checkpoint), bit for bit, splits and merges
        before the checkpoint included; it keeps no store.

    topology
        What a contact of the boundary does (see :data:`TOPOLOGIES` and docs/regions.md):
        ``"on"`` (the default for a :class:`Region`: a curve that touches itself splits, two
        curves that touch merge, the overlap of merging fronts is removed, a curve enclosing
        outside space leaves a hole, a curve that shrinks away vanishes; every change is an
        event of the :class:`RegionSolution`), ``"keep apart"`` (splits only: distinct curves
        stop where they meet), ``"off"`` (curves pass through each other). A :class:`Curve`
        defaults to ``"off"``, today's run of one curve, bit for bit, and its
        :class:`Solution`; with ``"on"`` or ``"keep apart"`` it runs as a region of one curve
        and returns a :class:`RegionSolution`. Only for :class:`CurvatureFlow`:
        :class:`SurfaceDiffusion` evolves a region's curves independently, each keeping its
        area, and has no rule for contacts.
    contact
        Two segments of lengths h1, h2 touch below the distance ``contact · (h1 + h2) / 2``;
        in (0, 1], default :data:`DEFAULT_CONTACT`.
    threads
        Most threads a region's curves are stepped on (default: the machine's cores; a force
        that is a Python callable runs on one, as the interpreter's lock would serialise it).

    Returns
    -------
    Solution or RegionSolution
        Always, for the expected endings ``"t_end"``, ``"collapsed"``, ``"callback"`` and
        ``"stationary"``.

    Raises
    ------
    InputError
        For bad input, before any step.
    BreakdownError
        For a numerical breakdown; its ``solution`` keeps the states up to the last good step.

    >>> import curveflow as cf
    >>> sol = cf.evolve(cf.shapes.circle(100), cf.CurvatureFlow(eps=1.0), dt=0.01, t_end=0.1)
    >>> str(sol.stop_reason), round(float(sol.area[0] - sol.area[-1]), 6) == round(0.2 * 3.141592653589793, 6)
    ('t_end', True)
    """
    region = isinstance(curve, Region) or topology not in (None, "off")
    if topology is not None and topology not in TOPOLOGIES:
        raise InvalidParameterError(
            f"unknown topology {topology!r}: choose one of {', '.join(repr(t) for t in TOPOLOGIES)}"
        )
    if contact is not None and not (isinstance(contact, (int, float)) and 0.0 < contact <= 1.0):
        raise InvalidParameterError(
            f"contact = {contact!r} is out of range: it is a fraction of the node spacing in (0, 1]"
        )
    if not isinstance(curve, (Curve, Region)):
        curve = Curve(curve)
    curves = curve.curves if isinstance(curve, Region) else (curve,)
    n_threads = count("threads", threads) if threads is not None else (os.cpu_count() or 1)
    if region and store is not None:
        raise InvalidParameterError(
            "store= takes runs of one curve; a region run is kept in memory (continue it with "
            "resume=<its RegionSolution>)"
        )
    if region and isinstance(flow, SurfaceDiffusion) and resume is not None:
        raise InvalidParameterError(
            "resume= takes a region run of CurvatureFlow; a region of SurfaceDiffusion runs in one call"
        )
    if (resume is not None and not isinstance(resume, (str, os.PathLike))) and (
        isinstance(resume, RegionSolution) != region
    ):
        raise InvalidParameterError(
            "a RegionSolution is continued by a region run (a Region, or topology='on'), a Solution "
            "by a run of one curve: resume the run with what it was made from"
        )
    # What a run of one curve continues (a RegionSolution was refused above for it).
    curve_resume = None if isinstance(resume, RegionSolution) else resume
    if not isinstance(flow, (CurvatureFlow, SurfaceDiffusion)):
        raise InvalidParameterError(
            f"flow must be a curveflow flow (CurvatureFlow or SurfaceDiffusion), got {type(flow).__name__}"
        )
    iteration = {"tol": tol, "max_iter": max_iter, "initial_guess": initial_guess, "condition": condition}
    if isinstance(flow, SurfaceDiffusion):
        if crossing != "raise":
            raise InvalidParameterError(
                f"crossing = {crossing!r} is a setting of CurvatureFlow, whose fold test SurfaceDiffusion "
                "does not have: leave it unset"
            )
        if scheme is None:
            # Adaptive runs take large steps, over which the paper's scheme loses its hold on the
            # area (the horse to t = 2e9: +52 % at rtol 1e-3); the structure-preserving one keeps
            # it exactly at any step.
            scheme = SURFACE_DIFFUSION_SCHEMES[0] if dt is not None else "structure-preserving"
        adaptive = dt is None and scheme != "structure-preserving"
        redistribution = _resolved(redistribution, adaptive, _shortest(curves), flow)
        given = [name for name, value in iteration.items() if value is not None]
        if given:
            raise InvalidParameterError(
                f"{', '.join(given)} {'is a setting' if len(given) == 1 else 'are settings'} of "
                "CurvatureFlow's iterated schemes, which SurfaceDiffusion does not have: leave "
                f"{'it' if len(given) == 1 else 'them'} unset (its Gauss–Seidel solver takes tol "
                "and max_sweeps: SurfaceDiffusion(solver='gauss-seidel', tol=..., max_sweeps=...))"
            )
        if topology not in (None, "off"):
            raise InvalidParameterError(
                f"topology = {topology!r}: SurfaceDiffusion has no rule for contacts (it keeps each "
                "curve's area, which a merge or split would break); its region's curves evolve "
                "independently: leave topology unset"
            )
        if contact is not None:
            raise InvalidParameterError(
                "contact is a setting of topological changes, which SurfaceDiffusion has not"
            )
        return _checked(
            _evolve_surface_diffusion(
                curves,
                isinstance(curve, Region),
                n_threads,
                flow,
                scheme,
                redistribution,
                _StepSize.checked(dt, rtol, atol, t_end, save_every, save_at, stationary),
                callback,
                _Store(store, overwrite, curve_resume),
            )
        )
    scheme = DEFAULT_SCHEME if scheme is None else scheme
    if scheme not in SCHEMES:
        raise InvalidParameterError(
            f"unknown scheme {scheme!r}: choose one of {', '.join(repr(s) for s in SCHEMES)}"
        )
    steps = _StepSize.checked(dt, rtol, atol, t_end, save_every, save_at, stationary)
    redistribution = _resolved(redistribution, steps.dt is None, _shortest(curves), flow)
    if steps.dt is None and tol is not None:
        raise InvalidParameterError(
            f"tol = {tol!r} is the stopping rule of fixed-step iterations: an adaptive run (no dt) "
            "derives its own from rtol and atol; leave tol unset, or give dt"
        )
    tol = positive("tol", _TOL if tol is None else tol)
    max_iter = count("max_iter", _MAX_ITER if max_iter is None else max_iter, minimum=2)
    alpha = weights = max_speed = None
    if isinstance(redistribution, TangentialVelocity):
        if region:
            raise InvalidParameterError(
                "a prescribed TangentialVelocity has one value per node of one curve, and a region "
                "run changes its curves: use a Redistribution"
            )
        alpha = redistribution.values(curves[0].n)
    elif isinstance(redistribution, Redistribution):
        weights, max_speed = redistribution.weights, redistribution.max_speed
    elif redistribution is not None:
        raise InvalidParameterError(
            "redistribution must be None, a Redistribution or a TangentialVelocity, "
            f"got {type(redistribution).__name__}"
        )

    weight, anisotropy, anisotropy_function = flow._core_term()

    def run(
        saved: Callable[..., None] | None, resume: tuple[int, dict[str, Any]] | None
    ) -> dict[str, object]:
        return _core.evolve_curvature(
            [(c.x, c.y) for c in curves],
            region=region,
            topology=("on" if topology is None else topology, DEFAULT_CONTACT if contact is None else contact)
            if region
            else ("off", DEFAULT_CONTACT),
            threads=n_threads,
            eps=flow.eps,
            force=flow._core_force(),
            alpha=alpha,
            weights=weights,
            max_speed=max_speed,
            scheme=scheme,
            **steps.core_arguments(),
            tol=tol,
            max_iter=max_iter,
            initial_guess=_INITIAL_GUESS if initial_guess is None else initial_guess,
            condition=_CONDITION if condition is None else condition,
            crossing=crossing,
            callback=_step_callback(callback),
            saved=saved,
            resume=resume,
            weight=weight,
            anisotropy=anisotropy,
            anisotropy_function=anisotropy_function,
            power=flow.power,
        )

    meta = {"flow": str(flow), "scheme": scheme, **steps.settings()}
    if region:
        meta["topology"] = "on" if topology is None else topology
        return _checked(_solve_region(run, flow, scheme, meta, resume))
    return _checked(_solve(run, flow, scheme, _Store(store, overwrite, curve_resume), curves[0].n, meta))


def default_redistribution(curve: Curve, flow: Flow) -> Redistribution | None:
    """The redistribution an adaptive run gets by default: asymptotically uniform,
    ``Redistribution(eps1=1, kappa1=1/t_c, kappa2=1)``, so ``ω = 1/t_c + ⟨kβ⟩``.

    ``t_c`` is the initial curve's own time scale, ``R²/ε`` for a :class:`CurvatureFlow` and
    ``R⁴`` for :class:`SurfaceDiffusion` with ``R = L/2π``; the ``⟨kβ⟩`` part relaxes the spacing
    at the rate the flow itself distorts it (``ε⟨k²⟩`` for the curvature flow, large while a traced
    contour's staircase smooths out, falling as it does). Both are independent of the units of
    the curve. A curvature flow without curvature term (``eps = 0``) has no such time scale and
    gets only the ``⟨kβ⟩`` part.

    >>> import curveflow as cf
    >>> r = default_redistribution(cf.shapes.circle(64, 2.0), cf.CurvatureFlow(eps=0.5))
    >>> r.eps1, round(r.kappa1, 3), r.kappa2
    (1.0, 0.125, 1.0)
    """
    size = curve.length / (2.0 * np.pi)
    if isinstance(flow, SurfaceDiffusion):
        return Redistribution(eps1=1.0, kappa1=1.0 / size**4, kappa2=1.0)
    if isinstance(flow, CurvatureFlow):
        return Redistribution(eps1=1.0, kappa1=flow.eps / size**2, kappa2=1.0)
    return None


def _shortest(curves: tuple[Curve, ...]) -> Curve:
    """The curve whose time scale sets a region's default redistribution: the shortest, which
    changes fastest."""
    return min(curves, key=lambda c: c.length)


def _resolved(
    redistribution: Redistribution | TangentialVelocity | str | None, adaptive: bool, curve: Curve, flow: Flow
) -> Redistribution | TangentialVelocity | None:
    """``redistribution`` with ``"auto"`` made :func:`default_redistribution` (adaptive) or ``None``."""
    if not isinstance(redistribution, str):
        return redistribution
    if redistribution != "auto":
        raise InvalidParameterError(
            f"redistribution = {redistribution!r}: give None, 'auto', a Redistribution "
            "or a TangentialVelocity"
        )
    return default_redistribution(curve, flow) if adaptive else None


DEGENERATE_SPACING = 1e-4
"""Below this shortest-over-longest local length at its end, a run warns
(:class:`~curveflow.errors.DegenerateGridWarning`): a semi-implicit run of a traced contour
without redistribution returned ``"t_end"`` at 8.3e-14 without a word. Surface diffusion
stops with a breakdown well before (below 1e-3)."""


_S = TypeVar("_S", Solution, RegionSolution, Solution | RegionSolution)


def _checked(solution: _S) -> _S:
    ratio = float(solution.spacing_ratio[-1])
    if ratio < DEGENERATE_SPACING:
        warnings.warn(
            DegenerateGridWarning(
                f"the run ended at t = {solution.times[-1]:g} with its shortest local length "
                f"{ratio:.2g} of its longest (below {DEGENERATE_SPACING:g}): the grid no longer "
                "resolves the curve there; redistribute (redistribution=cf.Redistribution(omega=...)) "
                "or use more nodes"
            ),
            stacklevel=3,
        )
    return solution


@dataclass(frozen=True)
class _StepSize:
    """When a run steps, saves and stops, checked: fixed steps ``dt``, or adaptive ones (``dt``
    None) to ``rtol`` and ``atol``; the stopping rule, if any."""

    dt: float | None
    rtol: float
    atol: float
    t_end: float
    save_every: int
    save_at: tuple[float, ...]
    stationary: StationaryStop | None

    RTOL: ClassVar[float] = DEFAULT_RTOL
    ATOL: ClassVar[float] = DEFAULT_ATOL

    @classmethod
    def checked(
        cls,
        dt: float | None,
        rtol: float | None,
        atol: float | None,
        t_end: float,
        save_every: int,
        save_at: Sequence[float] | None,
        stationary: StationaryStop | tuple[float, float] | None,
    ) -> _StepSize:
        t_end = positive("t_end", t_end, allow_zero=True)
        if dt is not None:
            pairs = (("rtol", rtol), ("atol", atol))
            given = [f"{name} = {value!r}" for name, value in pairs if value is not None]
            if given:
                raise InvalidParameterError(
                    f"dt = {dt!r} and {' and '.join(given)} contradict each other: dt fixes the steps, "
                    "the tolerances size adaptive ones; give dt alone, or leave it out"
                )
            dt = positive("dt", dt)
        rtol = positive("rtol", cls.RTOL if rtol is None else rtol)
        atol = positive("atol", cls.ATOL if atol is None else atol)
        times: list[float] = []
        for t in () if save_at is None else save_at:
            t = finite("save_at", t)
            if not 0.0 <= t <= t_end:
                raise InvalidParameterError(
                    f"save_at time {t!r} lies outside [0, t_end = {t_end!r}]: give times within the run"
                )
            if times and t <= times[-1]:
                raise InvalidParameterError(
                    f"save_at times must increase: {t!r} follows {times[-1]!r}; sort them and drop repeats"
                )
            times.append(t)
        rule = None if stationary is None else StationaryStop.of(stationary)
        return cls(dt, rtol, atol, t_end, count("save_every", save_every), tuple(times), rule)

    def core_arguments(self) -> dict[str, Any]:
        """The arguments of the core's run functions (the initial state is always saved, so a
        save time of 0 is that state)."""
        return {
            "dt": self.dt,
            "rtol": self.rtol,
            "atol": self.atol,
            "t_end": self.t_end,
            "save_every": self.save_every,
            "save_at": [t for t in self.save_at if t > 0.0],
            "stationary": None if self.stationary is None else (self.stationary.window, self.stationary.tol),
        }

    def settings(self) -> dict[str, Any]:
        """What a continuation must ask for too (a Solution's ``settings``), and the stopping rule."""
        adaptive = {} if self.dt is not None else {"rtol": self.rtol, "atol": self.atol}
        # Kept to say how the run stopped; a continuation may change it (its blocks start afresh).
        rule = self.stationary
        stationary = {} if rule is None else {"stationary": [rule.window, rule.tol]}
        return {
            "dt": self.dt,
            **adaptive,
            "t_end": self.t_end,
            "save_every": self.save_every,
            "save_at": list(self.save_at),
            **stationary,
        }


def _step_callback(
    callback: Callable[[StepInfo], object] | None,
) -> Callable[[int, float, np.ndarray, np.ndarray, np.ndarray, int, list[int]], object] | None:
    """The core's positional per-step call, turned into the user's ``callback(StepInfo)``."""
    if callback is None:
        return None

    def step_callback(
        step: int, time: float, x: np.ndarray, y: np.ndarray, h: np.ndarray, solves: int, nodes: list[int]
    ) -> object:
        return callback(StepInfo(step, time, x, y, h, solves, tuple(nodes)))

    return step_callback


@dataclass(frozen=True)
class _Store:
    """Where a run streams its states (``path`` ``None``: it keeps them)."""

    path: str | os.PathLike[str] | None
    overwrite: bool
    resume: Solution | str | os.PathLike[str] | None = None


Run = Callable[[Callable[..., None] | None, tuple[int, dict[str, Any]] | None], dict[str, Any]]
"""The core's run of a flow: ``run(saved, resume)``."""


def _solve(run: Run, flow: Flow, scheme: str, store: _Store, n: int, meta: dict[str, Any]) -> Solution:
    """Runs the core and wraps its result; a breakdown or an interrupt (Ctrl-C) gets its
    partial :class:`Solution` as ``solution``. With a store, the states go to its file and
    every solution is read from there; with ``resume``, the run continues another."""
    go_on = continuation(store.resume, meta, store.path)
    if store.path is None:
        return _solve_keeping(run, flow, scheme, meta, go_on)
    from curveflow.store import StoreWriter, streamed

    continued = None if go_on is None else (go_on.first_step, meta["save_every"], go_on.counters)
    writer = StoreWriter(store.path, n, meta, overwrite=store.overwrite, continued=continued)
    try:
        raw = run(writer.append, None if go_on is None else go_on.core_argument)
    except CurveflowError as err:
        if err.raw_solution is None:  # refused before the first step: nothing to keep
            writer.abandon()
            raise
        writer.close(err.raw_solution, failed=str(err))
        err.solution = streamed(writer)
        raise
    except KeyboardInterrupt as interrupt:
        writer.close(getattr(interrupt, "raw_solution", None), failed="interrupted")
        raise RunInterrupted(streamed(writer)).with_traceback(interrupt.__traceback__) from None
    except OSError as err:  # the store could not take a state (a full disk)
        writer.close(None, failed=str(err))
        streamed(writer, err)
        raise
    writer.close(raw)
    return streamed(writer)


def _solve_keeping(
    run: Run, flow: Flow, scheme: str, meta: dict[str, Any], go_on: Continuation | None
) -> Solution:
    def solution(raw: dict[str, Any]) -> Solution:
        if go_on is not None and go_on.previous is not None:
            raw = joined(go_on.previous, raw, meta["save_every"])
        return Solution(raw | {"settings": meta}, flow=flow, scheme=scheme)

    try:
        raw = run(None, None if go_on is None else go_on.core_argument)
    except CurveflowError as err:
        if err.raw_solution is not None:
            err.solution = solution(err.raw_solution)
        raise
    except KeyboardInterrupt as interrupt:
        # The binding hangs the states on the interrupt it re-raises (see its callbacks module).
        states = getattr(interrupt, "raw_solution", None)
        partial = solution(states) if states is not None else None
        raise RunInterrupted(partial).with_traceback(interrupt.__traceback__) from None
    return solution(raw)


def _solve_region(
    run: Run,
    flow: Flow,
    scheme: str,
    meta: dict[str, Any],
    resume: Solution | RegionSolution | str | os.PathLike[str] | None = None,
) -> RegionSolution:
    """Runs the core on a region and wraps its result; a breakdown or an interrupt gets its
    partial :class:`RegionSolution` as ``solution``; with ``resume`` (a RegionSolution), the
    run continues that one."""
    go_on = region_continuation(resume, meta)

    def solution(raw: dict[str, Any]) -> RegionSolution:
        if go_on is not None:
            raw = joined_regions(go_on.previous, raw, meta["save_every"])
        return RegionSolution(raw | {"settings": meta}, flow=flow, scheme=scheme)

    try:
        raw = run(None, None if go_on is None else go_on.core_argument)
    except CurveflowError as err:
        if err.raw_solution is not None:
            err.solution = solution(err.raw_solution)
        raise
    except KeyboardInterrupt as interrupt:
        states = getattr(interrupt, "raw_solution", None)
        raise RunInterrupted(solution(states) if states is not None else None).with_traceback(
            interrupt.__traceback__
        ) from None
    return solution(raw)


def _evolve_surface_diffusion(
    curves: tuple[Curve, ...],
    region: bool,
    threads: int,
    flow: SurfaceDiffusion,
    scheme: str | None,
    redistribution: Redistribution | TangentialVelocity | None,
    steps: _StepSize,
    callback: Callable[[StepInfo], object] | None,
    store: _Store,
) -> Solution | RegionSolution:
    scheme = SURFACE_DIFFUSION_SCHEMES[0] if scheme is None else scheme
    if scheme not in SURFACE_DIFFUSION_SCHEMES:
        raise InvalidParameterError(
            f"scheme {scheme!r} does not apply to SurfaceDiffusion: choose "
            f"{' or '.join(repr(s) for s in SURFACE_DIFFUSION_SCHEMES)} (the default, the paper's)"
        )
    if isinstance(redistribution, TangentialVelocity):
        raise InvalidParameterError(
            "SurfaceDiffusion takes redistribution=None or a Redistribution; "
            "a prescribed TangentialVelocity is only for CurvatureFlow"
        )
    if redistribution is not None and not isinstance(redistribution, Redistribution):
        raise InvalidParameterError(
            f"redistribution must be None or a Redistribution, got {type(redistribution).__name__}"
        )
    if redistribution is not None and redistribution.max_speed is not None:
        raise InvalidParameterError(
            "a Redistribution's max_speed bounds the tangential velocity of CurvatureFlow's "
            "schemes; SurfaceDiffusion's length equation needs α unbounded: leave max_speed unset"
        )
    weights = redistribution.weights if redistribution is not None else None

    def run(
        saved: Callable[..., None] | None, resume: tuple[int, dict[str, Any]] | None
    ) -> dict[str, object]:
        return _core.evolve_surface_diffusion(
            [(c.x, c.y) for c in curves],
            region=region,
            threads=threads,
            scheme=scheme,
            weights=weights,
            gauss_seidel=flow._core_gauss_seidel(),
            **steps.core_arguments(),
            callback=_step_callback(callback),
            saved=saved,
            resume=resume,
        )

    meta = {"flow": str(flow), "scheme": scheme, **steps.settings()}
    if region:
        return _solve_region(run, flow, scheme, meta)
    return _solve(run, flow, scheme, store, curves[0].n, meta)
