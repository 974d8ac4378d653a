"""Property tests of both flows, every scheme, with and without redistribution (issue 18 §4).

Random star-shaped and random smooth closed curves go through short runs (n ≤ 48, at most a
few steps, so that one example costs milliseconds), and each property asserts numbers:

- rigid motions (rotation, translation, reflection) and reversal give the moved result, up
  to round-off scaled by the size of the coordinates;
- scaling: the curve scaled by λ, time by λ² (curvature flow) or λ⁴ (surface diffusion) and
  every parameter by its units gives the scaled result, up to round-off;
- the area law dA/dt = −2πε + f L of the curvature flow, within its spatial discretisation
  error;
- surface diffusion's area drift: its time-discretisation part is first order in dt, within
  a measured constant;
- no NaN or infinity out of any run that returns, nor in the partial solution of an error.

The default run uses the ``fast`` profile (a handful of examples, derandomised, so `make test`
stays deterministic and takes seconds); ``make test-slow`` runs each property with 1000
examples under the ``slow`` profile. docs/testing.md records the measured margins.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TypeVar

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, target
from hypothesis import strategies as st

import curveflow as cf

settings.register_profile(
    "fast",
    max_examples=6,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "slow",
    max_examples=1000,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

ROUND_OFF = 1e-12
"""Relative agreement of runs that differ only by round-off. The runs here agree to 2e-16–1e-15
of the coordinates' size (measured over every scheme, flow and redistribution); a defect that
breaks an invariance (an orientation- or origin-dependent α, a wrong unit in a parameter)
shows at the discretisation level, 1e-6 or more for these runs. 1e-12 keeps three orders of
magnitude from each."""


# Curves -----------------------------------------------------------------------------------


@st.composite
def star_curves(draw: st.DrawFn) -> np.ndarray:
    """r(z) = 1 + Σ a_k cos(k z + p_k), k = 2..4, at node angles z + ν sin z (|ν| ≤ 0.3 keeps them
    increasing, so the nodes are unevenly spaced but in order)."""
    n = draw(st.integers(16, 48))
    amps = draw(st.lists(st.floats(0.0, 0.1), min_size=3, max_size=3))
    phases = draw(st.lists(st.floats(0.0, 2 * np.pi), min_size=3, max_size=3))
    nu = draw(st.floats(-0.3, 0.3))
    z = 2 * np.pi * np.arange(n) / n
    z = z + nu * np.sin(z)
    r = 1.0 + sum(a * np.cos((k + 2) * z + p) for k, (a, p) in enumerate(zip(amps, phases, strict=True)))
    return np.column_stack([r * np.cos(z), r * np.sin(z)])


@st.composite
def smooth_curves(draw: st.DrawFn) -> np.ndarray:
    """An ellipse of half-axes in [0.7, 1.4], turned, with harmonics 2 and 3 of amplitude ≤ 0.06
    added to each coordinate: a smooth simple curve that need not be star-shaped about its
    centre."""
    n = draw(st.integers(16, 48))
    a, b = draw(st.floats(0.7, 1.4)), draw(st.floats(0.7, 1.4))
    turn = draw(st.floats(0.0, 2 * np.pi))
    coef = draw(st.lists(st.floats(-0.06, 0.06), min_size=4, max_size=4))
    z = 2 * np.pi * np.arange(n) / n
    x = a * np.cos(z) + coef[0] * np.cos(2 * z) + coef[1] * np.sin(3 * z)
    y = b * np.sin(z) + coef[2] * np.sin(2 * z) + coef[3] * np.cos(3 * z)
    c, s = np.cos(turn), np.sin(turn)
    return np.column_stack([c * x - s * y, s * x + c * y])


curves = st.one_of(star_curves(), smooth_curves())


def min_segment(xy: np.ndarray) -> float:
    return float(np.min(np.hypot(*(np.roll(xy, -1, axis=0) - xy).T)))


# Runs -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Run:
    """One run's set-up, in a form that the invariances can transform: a flow, a scheme (None
    for surface diffusion), the redistribution weights or prescribed per-node α, the force, the
    step, the number of steps and the iterations' tolerance (a length)."""

    xy: np.ndarray
    surface_diffusion: bool
    scheme: str | None
    eps: float
    force: float
    weights: tuple[float, float, float, float] | None
    alpha: np.ndarray | None
    dt: float
    steps: int
    tol: float | None

    def evolve(self, xy: np.ndarray | None = None) -> cf.Solution:
        curve = self.xy if xy is None else xy
        redistribution: cf.Redistribution | cf.TangentialVelocity | None = None
        if self.weights is not None:
            e1, k1, k2, e2 = self.weights
            redistribution = cf.Redistribution(eps1=e1, kappa1=k1, kappa2=k2, eps2=e2)
        elif self.alpha is not None:
            redistribution = cf.TangentialVelocity(self.alpha)
        t_end = self.steps * self.dt
        if self.surface_diffusion:
            return cf.evolve(
                curve, cf.SurfaceDiffusion(), redistribution=redistribution, dt=self.dt, t_end=t_end
            )
        flow = cf.CurvatureFlow(eps=self.eps, force=self.force)
        return cf.evolve(
            curve,
            flow,
            scheme=self.scheme,
            redistribution=redistribution,
            dt=self.dt,
            t_end=t_end,
            tol=self.tol,
        )


@st.composite
def runs(draw: st.DrawFn, surface_diffusion: bool | None = None) -> Run:
    """A short, stable run of either flow. Explicit steps are a fraction of its limit h²/(2ε);
    the implicit ones and surface diffusion's are small enough for the iterations to settle."""
    xy = draw(curves)
    sd = draw(st.booleans()) if surface_diffusion is None else surface_diffusion
    scheme = None if sd else draw(st.sampled_from(cf.SCHEMES))
    eps = draw(st.floats(0.5, 2.0))
    kind = draw(st.sampled_from(["none", "weights"] if sd else ["none", "weights", "alpha"]))
    weights = None
    if kind == "weights":
        weights = (
            draw(st.sampled_from([0.0, 1.0])),
            draw(st.floats(0.0, 5.0)),
            draw(st.floats(0.0, 1.0)),
            draw(st.sampled_from([0.0, 0.5, 1.0])),
        )
    alpha = None
    if kind == "alpha":
        n = len(xy)
        amplitude = draw(st.floats(-1.0, 1.0))
        alpha = amplitude * np.sin(2 * np.pi * np.arange(n) / n + draw(st.floats(0.0, 2 * np.pi)))
    if sd:
        dt = draw(st.floats(1e-5, 1e-4))
    elif scheme == "explicit":
        dt = draw(st.floats(0.05, 0.2)) * min_segment(xy) ** 2 / (2 * eps)
    else:
        dt = draw(st.floats(1e-4, 2e-3))
    return Run(
        xy=xy,
        surface_diffusion=sd,
        scheme=scheme,
        eps=eps,
        force=draw(st.floats(-2.0, 5.0)),
        weights=weights,
        alpha=alpha,
        dt=dt,
        steps=draw(st.integers(1, 4)),
        tol=None if sd else 1e-8,
    )


def final(sol: cf.Solution) -> np.ndarray:
    assert sol.stop_reason == "t_end"
    return sol.curves[-1].xy


def assert_close(got: np.ndarray, want: np.ndarray, size: float) -> None:
    """Agreement to ROUND_OFF of ``size``; hypothesis is steered towards the largest relative
    difference (``target``), and reports it with ``--hypothesis-show-statistics``."""
    err = float(np.max(np.abs(got - want)))
    target(err / size, label="difference / size")
    assert err <= ROUND_OFF * size, f"differ by {err:.3e}, {err / size:.3e} of the size {size:.3g}"


Case = TypeVar("Case")


def both_profiles(
    strategy: st.SearchStrategy[Case],
) -> Callable[[Callable[[Case], None]], tuple[Callable[[], None], Callable[[], None]]]:
    """The fast test (the default run) and the slow one (``-m slow``, 1000 examples) of one
    property."""

    def make(check: Callable[[Case], None]) -> tuple[Callable[[], None], Callable[[], None]]:
        fast = settings(settings.get_profile("fast"))(given(strategy)(check))
        slow = pytest.mark.slow(settings(settings.get_profile("slow"))(given(strategy)(check)))
        return fast, slow

    return make


# Invariances ------------------------------------------------------------------------------


@st.composite
def rigid_motions(draw: st.DrawFn) -> tuple[Run, float, np.ndarray, bool]:
    return (
        draw(runs()),
        draw(st.floats(0.0, 2 * np.pi)),
        np.array([draw(st.floats(-10.0, 10.0)), draw(st.floats(-10.0, 10.0))]),
        draw(st.booleans()),
    )


def check_rigid_motion(case: tuple[Run, float, np.ndarray, bool]) -> None:
    """Rotating, translating and (optionally) mirroring the initial curve moves the result alike.

    A mirror image runs clockwise, so evolve reverses it keeping node 0 in place (node i of the
    run is node −i mod n of the mirror image); node 0 is where α = 0, so the start node is the
    same in both runs and the results agree to round-off, not merely to discretisation error.
    """
    run, angle, shift, mirror = case
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]]) @ (np.diag([-1.0, 1.0]) if mirror else np.eye(2))
    moved = run.xy @ rotation.T + shift
    sol = run.evolve()
    other = run.evolve(moved)
    n = len(run.xy)
    order = (-np.arange(n)) % n if mirror else np.arange(n)
    assert other.reoriented == mirror
    assert np.array_equal(sol.stats.step_solves, other.stats.step_solves)
    assert_close(final(other), (final(sol) @ rotation.T + shift)[order], 2.0 + float(np.max(np.abs(shift))))


test_rigid_motion, test_rigid_motion_slow = both_profiles(rigid_motions())(check_rigid_motion)


def check_reversal(run: Run) -> None:
    """The same nodes listed clockwise from the same node 0 are reversed back by evolve, and the
    run is the same run: bit for bit (reversing keeps every coordinate, and the prescribed α is
    mapped with its nodes, sign changed with the tangent)."""
    n = len(run.xy)
    order = (-np.arange(n)) % n
    reversed_run = replace(run, alpha=None if run.alpha is None else -run.alpha[order])
    sol = run.evolve()
    other = reversed_run.evolve(run.xy[order])
    assert other.reoriented and not sol.reoriented
    assert np.array_equal(final(other), final(sol))
    assert np.array_equal(other.times, sol.times)


test_reversal, test_reversal_slow = both_profiles(runs())(check_reversal)


@st.composite
def scalings(draw: st.DrawFn) -> tuple[Run, float]:
    return draw(runs()), draw(st.floats(-1.0, 1.0).map(lambda e: 10.0**e))


def check_scaling(case: tuple[Run, float]) -> None:
    """Lengths ℓ → λℓ and times τ → λ^p τ (p = 2 for the curvature flow, 4 for surface diffusion)
    map the run onto the scaled run when every parameter follows its units (docs/concepts.md,
    Units): dt and t_end by λ^p, the force and α (ℓ/τ) by λ^(1−p), κ1 (1/τ) by λ^(−p), ε2 (ℓ²/τ)
    by λ^(2−p), tol (a length) by λ; ε (ℓ²/τ in the curvature flow), ε1 and κ2 keep their value.
    """
    run, lam = case
    p = 4 if run.surface_diffusion else 2
    weights = run.weights
    if weights is not None:
        e1, k1, k2, e2 = weights
        weights = (e1, k1 * lam**-p, k2, e2 * lam ** (2 - p))
    scaled = replace(
        run,
        xy=run.xy * lam,
        dt=run.dt * lam**p,
        force=run.force * lam ** (1 - p),
        alpha=None if run.alpha is None else run.alpha * lam ** (1 - p),
        weights=weights,
        tol=None if run.tol is None else run.tol * lam,
    )
    sol, other = run.evolve(), scaled.evolve()
    assert np.array_equal(sol.stats.step_solves, other.stats.step_solves)
    assert_close(final(other) / lam, final(sol), 2.0)
    np.testing.assert_allclose(other.times / lam**p, sol.times, rtol=ROUND_OFF, atol=0.0)


test_scaling, test_scaling_slow = both_profiles(scalings())(check_scaling)


# Area laws --------------------------------------------------------------------------------


def turning_angles(xy: np.ndarray) -> np.ndarray:
    """The signed turn from each segment to the next, in (−π, π]."""
    seg = xy - np.roll(xy, 1, axis=0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    turn: np.ndarray = (np.roll(heading, -1) - heading + np.pi) % (2 * np.pi) - np.pi
    return turn


AREA_LAW_SHARE = 0.5
"""The polygon's area rate Σ v_i·N_i (N_i the node normal, of the length of the dual segment)
misses the law dA/dt = −2πε + f L at relative order φ², φ the largest turning angle between
segments: the curvature terms sum the sines of the turning angles where the law has the angles
(1 − φ²/6), and the node normal is the dual segment shortened by cos(φ/2) ≈ 1 − φ²/8, with
uneven spacing adding to both. The residual is therefore c·T·(2πε + |f| L)·φ², and hypothesis's
search for the largest c (``target``, 2000 examples of all four schemes) found 0.235. The bound
is 0.5; a wrong sign or factor in either term of the law is off by c ≈ 1/φ², 10 to 40."""


def check_area_law(run: Run) -> None:
    """For a simple curve under the curvature flow with a constant force, the polygon area moves
    as dA/dt = −2πε + f L: A(T) − A(0) against −2πεT + f ∫L dt (trapezoidal, each step saved).

    dt is at most 1e-4 and tol 1e-12, so the time error (O(dt·T) for the first-order schemes)
    and the iterations' error (about tol·L) stay far below the spatial bound.
    """
    run = replace(run, dt=min(run.dt, 1e-4), tol=1e-12)
    sol = run.evolve()
    t, area, length = sol.times, sol.polygon_area, sol.length
    law = -2 * np.pi * run.eps * t[-1] + run.force * np.trapezoid(length, t)
    residual = (area[-1] - area[0]) - law
    phi2 = max(float(np.max(turning_angles(c.xy) ** 2)) for c in sol.curves)
    scale = t[-1] * (2 * np.pi * run.eps + abs(run.force) * float(np.max(length))) * phi2
    target(abs(residual) / scale, label="area-law residual / (T (2πε + |f| L) φ²)")
    bound = AREA_LAW_SHARE * scale
    assert abs(residual) <= bound, f"residual {residual:.3e} above {bound:.3e}"


test_area_law, test_area_law_slow = both_profiles(runs(surface_diffusion=False))(check_area_law)


SD_DRIFT_FIRST_ORDER = 10.0
"""Surface diffusion keeps the enclosed area; the scheme's polygon area drifts by
D(τ) = D₀ + E(τ) over a time T: D₀ is the drift of the space discretisation, which does not
vanish as τ → 0 (5.05e-4 over T = 2e-3 for a 32-node star with modes of 15 %, from τ = 4e-4
down to 2.5e-5; a regular polygon's area grows too, docs/concepts.md), and E(τ) that of the
time discretisation, first order. Its part |D(τ) − D(τ/2)| is C (τ/2) T / h⁴, h the shortest
segment: the stiffest modes of the scheme decay at rates ∝ h⁻⁴ and set the time error.
Hypothesis's search for the largest C (``target``; T = 16τ, n ≥ 24) found 0.67 in 300 random
examples and 1.39 and 3.40 in two targeted searches of 1000–2000, and where C was largest the
Richardson ratio (D(τ) − D(τ/2)) / (D(τ/2) − D(τ/4)) was 2.00–2.03: first order. The bound is
10. Without the h⁴ the constant spread over 9–2900; on 16 to 23 nodes the h⁴ does not capture
it (C up to 4.2 in 300 random examples, with the ratio still 2.00), so those are left out. The
ratio itself is not asserted: where the drift changes little with τ the differences are small
and their ratio meaningless (0.6 to 57)."""


def check_surface_diffusion_drift(run: Run) -> None:
    """The time-discretisation part of surface diffusion's area drift is bounded by
    SD_DRIFT_FIRST_ORDER·τ·T/h⁴, first order in τ: runs to T = 16τ with τ and τ/2."""
    tau = 4 * run.dt
    end = 16 * tau
    drift = []
    for k in range(2):
        sol = replace(run, dt=tau / 2**k, steps=16 * 2**k).evolve()
        assert sol.times[-1] == pytest.approx(end, rel=1e-12)
        drift.append(sol.polygon_area[-1] - sol.polygon_area[0])
    scale = (tau / 2) * end / min_segment(run.xy) ** 4
    target(abs(drift[0] - drift[1]) / scale, label="|D(τ) − D(τ/2)| h⁴ / ((τ/2) T)")
    bound = SD_DRIFT_FIRST_ORDER * scale
    assert abs(drift[0] - drift[1]) <= bound, f"{drift[0] - drift[1]:.3e} above {bound:.3e}"


surface_diffusion_runs = runs(surface_diffusion=True).filter(lambda run: len(run.xy) >= 24)
test_surface_diffusion_drift, test_surface_diffusion_drift_slow = both_profiles(surface_diffusion_runs)(
    check_surface_diffusion_drift
)


# No NaN -----------------------------------------------------------------------------------


@st.composite
def wild_runs(draw: st.DrawFn) -> Run:
    """Any flow, scheme and redistribution from rough curves (modes of up to 45 %, as few as 4
    nodes) with steps from 1e-6 to 0.1 and forces up to ±20: many of them break down."""
    n = draw(st.integers(4, 40))
    amps = draw(st.lists(st.floats(0.0, 0.45), min_size=2, max_size=2))
    z = 2 * np.pi * np.arange(n) / n
    r = 1.0 + amps[0] * np.cos(2 * z) + amps[1] * np.sin(5 * z)
    run = draw(runs())
    return replace(
        run,
        xy=np.column_stack([r * np.cos(z), r * np.sin(z)]),
        alpha=None,
        dt=10.0 ** draw(st.floats(-6.0, -1.0)),
        force=draw(st.floats(-20.0, 20.0)),
        steps=draw(st.integers(1, 5)),
    )


def assert_finite(sol: cf.Solution) -> None:
    arrays = [sol.times, sol.area, sol.polygon_area, sol.length, sol.spacing_ratio]
    arrays += [c.xy for c in sol.curves]
    assert all(np.all(np.isfinite(a)) for a in arrays)


def check_no_nan(run: Run) -> None:
    """A run that returns has only finite numbers; one that fails raises a BreakdownError whose
    partial solution has only finite numbers too."""
    try:
        sol = run.evolve()
    except cf.BreakdownError as err:
        assert err.solution is not None
        assert_finite(err.solution)
    else:
        assert_finite(sol)


test_no_nan, test_no_nan_slow = both_profiles(wild_runs())(check_no_nan)
