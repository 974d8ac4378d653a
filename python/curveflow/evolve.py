"""The one entry point that runs a flow."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypedDict

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._checks import count, positive
from curveflow.curve import Curve
from curveflow.errors import CurveflowError, InvalidParameterError, RunInterrupted
from curveflow.flows import CurvatureFlow, Flow, SurfaceDiffusion
from curveflow.redistribution import Redistribution, TangentialVelocity
from curveflow.solution import Solution, StepInfo

__all__ = ["DEFAULT_SCHEME", "SCHEMES", "SURFACE_DIFFUSION_SCHEMES", "EvolveOptions", "evolve"]

SCHEMES: tuple[str, ...] = tuple(_core.scheme_names())
"""Time discretisations of the curvature–force flow, in paper 1's order."""

SURFACE_DIFFUSION_SCHEMES: tuple[str, ...] = tuple(_core.surface_diffusion_scheme_names())
"""Discretisations of :class:`SurfaceDiffusion`, the default (the paper's) first."""

DEFAULT_SCHEME = "higher-order"
"""The scheme of a :class:`CurvatureFlow` run when none is named."""

_TOL, _MAX_ITER, _INITIAL_GUESS, _CONDITION = 1e-8, 100, "previous", "count"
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
    dt: float
    t_end: float
    save_every: int
    tol: float | None
    max_iter: int | None
    initial_guess: str | None
    condition: str | None


def evolve(
    curve: Curve | npt.ArrayLike,
    flow: Flow,
    *,
    scheme: str | None = None,
    redistribution: Redistribution | TangentialVelocity | None = None,
    dt: float,
    t_end: float,
    save_every: int = 1,
    tol: float | None = None,
    max_iter: int | None = None,
    initial_guess: str | None = None,
    condition: str | None = None,
    callback: Callable[[StepInfo], object] | None = None,
) -> Solution:
    """Evolves ``curve`` by ``flow`` from t = 0 to ``t_end`` with fixed steps ``dt``.

    Parameters
    ----------
    curve
        The initial curve: a :class:`Curve`, or anything :class:`Curve` takes (an ``(n, 2)`` array);
        a clockwise one is reversed (``Solution.reoriented`` says so).
    flow
        What moves the curve (the normal velocity): :class:`CurvatureFlow` or
        :class:`SurfaceDiffusion`.
    scheme
        For a :class:`CurvatureFlow`: ``"explicit"``, ``"semi-implicit"``,
        ``"fully-implicit"`` or ``"higher-order"`` (the default). For a :class:`SurfaceDiffusion`:
        ``"semi-implicit"`` (the default, the paper's flowing finite volumes) or
        ``"structure-preserving"`` (parametric finite elements that keep the enclosed area to
        round-off and never lengthen the curve, at any ``dt``; it moves its nodes by itself and
        refuses ``redistribution`` and the Gauss–Seidel solver).
    redistribution
        The tangential velocity: ``None`` (α = 0), a :class:`Redistribution`, or a prescribed
        :class:`TangentialVelocity`.
    dt, t_end
        Time step and final time; the last step is shortened to land on ``t_end``.
    save_every
        Keep every k-th step (the initial and the last state are always kept).
    tol, max_iter
        Stopping rule of the semi-implicit iterations of the two iterated schemes:
        ``|L^{m(l)} − L^{m(l+1)}| ≤ tol`` (a length, default 1e-8), then one more solve; at most
        ``max_iter`` solves (default 100).
    initial_guess
        First iterate of those iterations: ``"previous"`` (r^m, as in the paper; the default) or
        ``"extrapolate"`` (3r^m − 3r^{m−1} + r^{m−2}, linear while only one earlier step of this
        Δt exists; fewer solves per step).
    condition
        When a system fails the diagonal-dominance condition (3.6)/(3.15): ``"count"`` it (the
        default), ``"raise"`` a :class:`~curveflow.StabilityConditionError`, or ``"halve"`` the
        step.

        These four are curvature-flow settings. :class:`SurfaceDiffusion` refuses them: it has
        no such iterations (its Gauss–Seidel option takes ``tol`` and ``max_sweeps`` on the flow).
    callback
        Called after every step with a :class:`StepInfo`; a truthy return value stops the
        run (``stop_reason`` ``"callback"``).

    Returns
    -------
    Solution
        Always, for the expected endings ``"t_end"``, ``"collapsed"`` and ``"callback"``.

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
    if not isinstance(curve, Curve):
        curve = Curve(curve)
    if not isinstance(flow, (CurvatureFlow, SurfaceDiffusion)):
        raise InvalidParameterError(
            f"flow must be a curveflow flow (CurvatureFlow or SurfaceDiffusion), got {type(flow).__name__}"
        )
    iteration = {"tol": tol, "max_iter": max_iter, "initial_guess": initial_guess, "condition": condition}
    if isinstance(flow, SurfaceDiffusion):
        given = [name for name, value in iteration.items() if value is not None]
        if given:
            raise InvalidParameterError(
                f"{', '.join(given)} {'is a setting' if len(given) == 1 else 'are settings'} of "
                "CurvatureFlow's iterated schemes, which SurfaceDiffusion does not have: leave "
                f"{'it' if len(given) == 1 else 'them'} unset (its Gauss–Seidel solver takes tol "
                "and max_sweeps: SurfaceDiffusion(solver='gauss-seidel', tol=..., max_sweeps=...))"
            )
        return _evolve_surface_diffusion(curve, flow, scheme, redistribution, dt, t_end, save_every, callback)
    scheme = DEFAULT_SCHEME if scheme is None else scheme
    if scheme not in SCHEMES:
        raise InvalidParameterError(
            f"unknown scheme {scheme!r}: choose one of {', '.join(repr(s) for s in SCHEMES)}"
        )
    dt, t_end, save_every = _run_options(dt, t_end, save_every)
    tol = positive("tol", _TOL if tol is None else tol)
    max_iter = count("max_iter", _MAX_ITER if max_iter is None else max_iter, minimum=2)
    alpha = weights = None
    if isinstance(redistribution, TangentialVelocity):
        alpha = redistribution.values(curve.n)
    elif isinstance(redistribution, Redistribution):
        weights = redistribution.weights
    elif redistribution is not None:
        raise InvalidParameterError(
            "redistribution must be None, a Redistribution or a TangentialVelocity, "
            f"got {type(redistribution).__name__}"
        )

    def run() -> dict[str, object]:
        return _core.evolve_curvature(
            curve.x,
            curve.y,
            eps=flow.eps,
            force=flow._core_force(),
            alpha=alpha,
            weights=weights,
            scheme=scheme,
            dt=dt,
            t_end=t_end,
            save_every=save_every,
            tol=tol,
            max_iter=max_iter,
            initial_guess=_INITIAL_GUESS if initial_guess is None else initial_guess,
            condition=_CONDITION if condition is None else condition,
            callback=_step_callback(callback),
        )

    return _solve(run, flow, scheme)


def _run_options(dt: float, t_end: float, save_every: int) -> tuple[float, float, int]:
    return positive("dt", dt), positive("t_end", t_end, allow_zero=True), count("save_every", save_every)


def _step_callback(
    callback: Callable[[StepInfo], object] | None,
) -> Callable[[int, float, np.ndarray, np.ndarray, np.ndarray, int], object] | None:
    """The core's positional per-step call, turned into the user's ``callback(StepInfo)``."""
    if callback is None:
        return None

    def step_callback(
        step: int, time: float, x: np.ndarray, y: np.ndarray, h: np.ndarray, solves: int
    ) -> object:
        return callback(StepInfo(step, time, x, y, h, solves))

    return step_callback


def _solve(run: Callable[[], dict[str, object]], flow: Flow, scheme: str) -> Solution:
    """Runs the core and wraps its result; a breakdown or an interrupt (Ctrl-C) gets its
    partial :class:`Solution` as ``solution``."""
    try:
        raw = run()
    except CurveflowError as err:
        if err.raw_solution is not None:
            err.solution = Solution(err.raw_solution, flow=flow, scheme=scheme)
        raise
    except KeyboardInterrupt as interrupt:
        # The binding hangs the states on the interrupt it re-raises (see its callbacks module).
        states = getattr(interrupt, "raw_solution", None)
        partial = Solution(states, flow=flow, scheme=scheme) if states is not None else None
        raise RunInterrupted(partial).with_traceback(interrupt.__traceback__) from None
    return Solution(raw, flow=flow, scheme=scheme)


def _evolve_surface_diffusion(
    curve: Curve,
    flow: SurfaceDiffusion,
    scheme: str | None,
    redistribution: Redistribution | TangentialVelocity | None,
    dt: float,
    t_end: float,
    save_every: int,
    callback: Callable[[StepInfo], object] | None,
) -> Solution:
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
    weights = redistribution.weights if redistribution is not None else None
    dt, t_end, save_every = _run_options(dt, t_end, save_every)

    def run() -> dict[str, object]:
        return _core.evolve_surface_diffusion(
            curve.x,
            curve.y,
            scheme=scheme,
            weights=weights,
            gauss_seidel=flow._core_gauss_seidel(),
            dt=dt,
            t_end=t_end,
            save_every=save_every,
            callback=_step_callback(callback),
        )

    return _solve(run, flow, scheme)
