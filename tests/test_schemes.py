"""The four time discretisations of Balažovjech & Mikula (2011): Theorems 3.1 and 3.2, Remark 2 and the
order of convergence of each scheme."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

import curveflow as cf
from curveflow.evolve import DEGENERATE_SPACING

TIGHT_TOL = 1e-14
"""Stopping tolerance of the iterations where a theorem's exact value is checked: about ten units in the
last place of lengths up to 4π (1e-15 can sit below the length's own round-off for r = 2 and never stop).
The fixed-point maps contract, so stopping there leaves the radius converged far below 1e-12."""
MAX_ITER = 100_000
EXACT = 1e-12
"""How close "exact" is: the theorems' radii to round-off of unit-sized coordinates (measured ≤ 1e-14)."""

CURVATURE = cf.CurvatureFlow(eps=1.0)


def _one_step(curve: cf.Curve, scheme: str, dt: float) -> cf.Solution:
    return cf.evolve(curve, CURVATURE, scheme=scheme, dt=dt, t_end=dt, tol=TIGHT_TOL, max_iter=MAX_ITER)


def _radii(curve: cf.Curve) -> np.ndarray:
    return np.hypot(curve.x, curve.y)


def _order(dts: list[float], errors: list[float]) -> float:
    """Least-squares slope of log(error) against log(Δt)."""
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


@pytest.mark.parametrize("radius", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("fraction", [0.01, 0.1, 0.25, 0.4, 0.45])
def test_theorem_3_1_one_step_is_exact(radius: float, fraction: float) -> None:
    """One higher-order step of Δt ≤ r²/2 on a uniform circle lands on the exact circle of radius
    sqrt(r² − 2Δt) with the nodes still uniform."""
    dt = fraction * radius**2
    sol = _one_step(cf.shapes.circle(32, radius), "higher-order", dt)
    end = sol.curves[-1]
    assert np.max(np.abs(_radii(end) - math.sqrt(radius**2 - 2.0 * dt))) < EXACT
    assert np.ptp(end.segment_lengths) < EXACT


def test_theorem_3_1_contraction_slows_near_the_limit() -> None:
    """The fixed-point map g of the proof has g'(λ*) → 1 as Δt → r²/2: the iterations need more and more
    solves, yet still converge to the exact radius."""
    solves = []
    for fraction in (0.1, 0.3, 0.45, 0.49):
        sol = _one_step(cf.shapes.circle(32), "higher-order", fraction)
        assert np.max(np.abs(_radii(sol.curves[-1]) - math.sqrt(1.0 - 2.0 * fraction))) < EXACT
        solves.append(sol.stats.solves)
    assert solves == sorted(solves)
    assert solves[-1] > 10 * solves[0]


def test_theorem_3_1_every_step_is_exact() -> None:
    """Five steps of Δt = 0.09 from the unit circle: every state is on the exact circle sqrt(1 − 2t)."""
    sol = cf.evolve(cf.shapes.circle(20), CURVATURE, dt=0.09, t_end=0.45, tol=TIGHT_TOL, max_iter=MAX_ITER)
    assert len(sol.curves) == 6
    for t, curve in zip(sol.times, sol.curves, strict=True):
        assert np.max(np.abs(_radii(curve) - math.sqrt(1.0 - 2.0 * t))) < EXACT


@pytest.mark.parametrize("n", [10, 32])
@pytest.mark.parametrize("alpha", [0.1, -0.15])
@pytest.mark.parametrize("dt", [0.1, 1.0, 10.0])
def test_theorem_3_2_rotation_keeps_radius_and_spacing(n: int, alpha: float, dt: float) -> None:
    """ε = 0 and a constant α on a uniform circle: three higher-order steps keep the radius and the
    spacing for any Δt, and turn the circle by the argument of λ in (3.24) each step,
    2·atan(αΔt sin φ / (2h)) with φ = 2π/n.

    α is small because the core refuses a step in which a segment turns by more than 90° (its test for
    crossing nodes), which a rigid rotation by more than 90° a step also trips: at Δt = 10 these α turn the
    circle by 0.6 to 1.2 rad a step."""
    start = cf.shapes.circle(n)
    sol = cf.evolve(
        start,
        cf.CurvatureFlow(eps=0.0),
        redistribution=cf.TangentialVelocity(alpha),
        dt=dt,
        t_end=3.0 * dt,
        tol=TIGHT_TOL,
        max_iter=MAX_ITER,
    )
    end = sol.curves[-1]
    h = 2.0 * math.sin(math.pi / n)
    assert np.max(np.abs(_radii(end) - 1.0)) < EXACT
    assert np.max(np.abs(end.segment_lengths - h)) < EXACT
    turn = 2.0 * math.atan(alpha * dt * math.sin(2.0 * math.pi / n) / (2.0 * h))
    turned = (end.x + 1j * end.y) / (start.x + 1j * start.y) * np.exp(-3j * turn)
    assert np.max(np.abs(np.angle(turned))) < EXACT


REMARK_2: dict[str, Callable[[float, float], float]] = {
    "explicit": lambda r, dt: r - dt / r,
    # NOTES item 17: the printed formula repeats the fully implicit one; the scheme gives r³/(r² + Δt).
    "semi-implicit": lambda r, dt: r**3 / (r**2 + dt),
    "fully-implicit": lambda r, dt: (r + math.sqrt(r**2 - 4.0 * dt)) / 2.0,
}


@pytest.mark.parametrize("scheme", list(REMARK_2))
@pytest.mark.parametrize("radius", [1.0, 2.0])
@pytest.mark.parametrize("fraction", [0.01, 0.1, 0.2, 0.24])
def test_remark_2_one_step_radius(scheme: str, radius: float, fraction: float) -> None:
    """One step of the first-order schemes on a uniform circle gives the radii of Remark 2 exactly, for any
    n (the fully implicit one needs Δt ≤ r²/4)."""
    dt = fraction * radius**2
    sol = _one_step(cf.shapes.circle(24, radius), scheme, dt)
    assert np.max(np.abs(_radii(sol.curves[-1]) - REMARK_2[scheme](radius, dt))) < EXACT


@pytest.mark.parametrize("scheme", list(REMARK_2))
def test_first_order_on_the_uniform_circle(scheme: str) -> None:
    """Radius at T = 0.2 against the exact sqrt(1 − 2T), Δt = T/16 … T/256. By Remark 2 the radius of a
    uniform circle follows a recursion independent of n, so the error is purely temporal. Measured orders:
    0.994, 0.985, 1.007."""
    t_end = 0.2
    dts = [t_end / 2**k for k in range(4, 9)]
    errors = []
    for dt in dts:
        sol = cf.evolve(cf.shapes.circle(16), CURVATURE, scheme=scheme, dt=dt, t_end=t_end, tol=TIGHT_TOL)
        errors.append(abs(float(np.mean(_radii(sol.curves[-1]))) - math.sqrt(1.0 - 2.0 * t_end)))
    assert abs(_order(dts, errors) - 1.0) < 0.03


@pytest.mark.parametrize(
    ("scheme", "order", "coarsest"),
    [
        ("explicit", 1, 4e-3),
        ("semi-implicit", 1, 1e-2),
        ("fully-implicit", 1, 1e-2),
        ("higher-order", 2, 1e-2),
    ],
)
def test_order_on_the_nonuniform_circle_area(scheme: str, order: int, coarsest: float) -> None:
    """Fourth-order area at T = 0.2 of the nonuniform circle (n = 32, amplitude 0.2), five halvings of Δt,
    against a run with the same n and a Δt 32 times below the finest. With n fixed the spatial error is the
    same in every run and cancels; the reference's own temporal error is 32^p times below the finest run's.
    So the differences are the temporal error alone: first order for the explicit, semi-implicit and fully
    implicit schemes, second for the higher-order one (measured 1.008, 0.999, 1.015, 2.002). The explicit
    scheme starts at Δt = 4e-3, below its stability bound ~h²/2 = 0.019 with room; TOL = 1e-13 keeps the
    iterations' stopping error below the higher-order scheme's finest difference (8e-12)."""
    curve = cf.shapes.nonuniform_circle(32, amplitude=0.2)

    def area(dt: float) -> float:
        sol = cf.evolve(curve, CURVATURE, scheme=scheme, dt=dt, t_end=0.2, tol=1e-13, max_iter=MAX_ITER)
        return float(sol.area[-1])

    dts = [coarsest / 2**k for k in range(5)]
    reference = area(dts[-1] / 32)
    errors = [abs(area(dt) - reference) for dt in dts]
    assert abs(_order(dts, errors) - order) < 0.05


def test_a_run_that_ends_with_a_degenerate_grid_warns_and_a_healthy_one_does_not() -> None:
    # Table 4.12's nonconvex curve without redistribution: at n = 100, dt = 1e-3 it ends at
    # min r / max r = 5.1e-5 (the reproduction, which shows what the paper shows, says nothing);
    # with ω = 10 the grid stays healthy (0.85).
    curve = cf.shapes.nonconvex(100)
    flow = cf.CurvatureFlow(eps=1.0)
    with pytest.warns(
        cf.DegenerateGridWarning, match=r"ended at t = 0.3 with its shortest local length 5.1e-05"
    ):
        sol = cf.evolve(curve, flow, scheme="semi-implicit", dt=1e-3, t_end=0.3)
    assert sol.stop_reason == "t_end" and sol.spacing_ratio[-1] < DEGENERATE_SPACING
    healthy = cf.evolve(
        curve, flow, scheme="semi-implicit", redistribution=cf.Redistribution(omega=10.0), dt=1e-3, t_end=0.3
    )
    assert healthy.spacing_ratio[-1] > 0.1


def test_the_extrapolated_first_iterate_starts_from_each_runs_own_states() -> None:
    """The default ``initial_guess="extrapolate"`` has no history at a run's start: its first step
    starts from r^m exactly as ``"previous"`` does (the same solves, the same state), the second from
    the linear extrapolation, later ones from the quadratic, with fewer solves; a run started again
    from a saved state starts afresh the same way."""
    flow, curve = cf.CurvatureFlow(eps=1.0, force=10.0), cf.shapes.nonconvex(200)
    options = {"redistribution": cf.Redistribution(omega=1.0), "dt": 1e-5, "t_end": 4e-4}
    paper = cf.evolve(curve, flow, initial_guess="previous", **options)  # type: ignore[arg-type]
    ours = cf.evolve(curve, flow, **options)  # type: ignore[arg-type]
    assert ours.stats.step_solves[0] == paper.stats.step_solves[0]
    np.testing.assert_array_equal(ours.curves[1].xy, paper.curves[1].xy)
    assert ours.stats.solves < 0.75 * paper.stats.solves  # measured 135 against 199
    # Both stop within TOL = 1e-8 of a length change; measured 8.9e-9 apart after 40 steps.
    np.testing.assert_allclose(ours.curves[-1].xy, paper.curves[-1].xy, rtol=0, atol=2e-8)
    resumed = cf.evolve(ours.curves[-1], flow, **options)  # type: ignore[arg-type]
    fresh = cf.evolve(ours.curves[-1], flow, initial_guess="previous", **options)  # type: ignore[arg-type]
    assert resumed.stats.step_solves[0] == fresh.stats.step_solves[0]
    np.testing.assert_array_equal(resumed.curves[1].xy, fresh.curves[1].xy)
