"""The structure-preserving surface-diffusion scheme (``scheme="structure-preserving"``): the area kept to
round-off and the length never growing, at every step and any τ, coarse polygons included; the same limits as
the paper's scheme (circles of radius √(A/π), the linear-stability rates m²(m²−1)/R⁴); its orders in τ and n;
the nonconvex curve at steps where the paper's scheme breaks down; and the settings it refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

import curveflow as cf

SP = "structure-preserving"
FLOW = cf.SurfaceDiffusion()


def run(curve: cf.Curve, dt: float, t_end: float, save_every: int = 1) -> cf.Solution:
    return cf.evolve(curve, FLOW, scheme=SP, dt=dt, t_end=t_end, save_every=save_every)


def area_drift(sol: cf.Solution) -> float:
    """Largest relative change of the polygon area over the saved states."""
    return float(np.max(np.abs(sol.polygon_area - sol.polygon_area[0])) / abs(sol.polygon_area[0]))


def length_growth(sol: cf.Solution) -> float:
    """Largest relative growth of the length from one saved state to the next (negative: it only fell)."""
    return float(np.max(np.diff(sol.length) / sol.length[:-1]))


CURVES = {
    "ellipse": lambda: cf.shapes.ellipse(100),
    "nonconvex": lambda: cf.shapes.nonconvex(100),
    "square": lambda: cf.shapes.circle(4),
    "octagon": lambda: cf.shapes.circle(8),
    "12-gon": lambda: cf.shapes.circle(12),
}


@pytest.mark.parametrize("name", list(CURVES))
@pytest.mark.parametrize("dt", [1e-3, 1e-2, 0.1, 1.0])
def test_area_kept_and_length_falling_to_t_10(name: str, dt: float) -> None:
    """Every state of the run to t = 10 saved: the area within 1e-12 relative of the initial one (measured at
    most 1.2e-14, at dt = 1e-3 on the nonconvex curve, 10⁴ steps) and no step lengthening the curve by more
    than round-off (measured at most 2.9e-16; regular polygons are steady states, whose length only
    jitters)."""
    sol = run(CURVES[name](), dt, 10.0)
    assert sol.stop_reason == "t_end"
    assert area_drift(sol) <= 1e-12
    assert length_growth(sol) <= 1e-14


def test_large_steps_keep_their_promises_where_the_papers_scheme_grows_a_square() -> None:
    """The paper's scheme grows a square's area 2.55-fold by t = 2 (its coarse-polygon drift); this one keeps
    it."""
    square = cf.shapes.circle(4)
    paper = cf.evolve(square, FLOW, dt=1e-3, t_end=2.0, save_every=2000)
    assert paper.polygon_area[-1] / paper.polygon_area[0] > 2.5
    ours = run(square, 1e-3, 2.0)
    assert area_drift(ours) <= 1e-15


def test_the_ellipse_becomes_the_circle_of_its_area() -> None:
    """At t = 10 every node lies within 5e-4 of the circle of radius √(A/π) about the centroid, outside it
    (measured 4.56e-4 to 4.83e-4): a regular 100-gon of that area has its nodes 3.3e-4 outside, and these
    nodes are not yet equidistributed (min h / max h = 0.83; BGN's spacing is reached only asymptotically),
    which costs a polygon of a given area a little more radius."""
    sol = run(cf.shapes.ellipse(100), 0.01, 10.0, save_every=1000)
    final = sol.curves[-1]
    radius = math.sqrt(sol.polygon_area[0] / math.pi)
    distance = np.hypot(final.x - final.x.mean(), final.y - final.y.mean())
    assert np.max(np.abs(distance - radius)) < 5e-4
    assert np.all(distance > radius)
    assert sol.isoperimetric_ratio[-1] - 1 < 1e-3


def mode_decay_rate(n: int, m: int, dt: float) -> float:
    """The decay rate of r = 1 + δ cos mθ (δ = 1e-3) from the slope of log(amplitude) over t ∈ [0.25, 2]/λ,
    λ = m²(m²−1) (R = 1). A regular polygon is a steady state of this scheme, so the amplitude has no floor
    and a log-linear fit sees the rate itself."""
    lam = m * m * (m * m - 1)
    steps = round(2.0 / lam / dt)
    every = steps // 100
    theta = 2 * np.pi * np.arange(n) / n
    radius = 1 + 1e-3 * np.cos(m * theta)
    curve = cf.Curve.from_xy(radius * np.cos(theta), radius * np.sin(theta))
    sol = run(curve, dt, every * dt * (steps // every), save_every=every)
    amplitude = []
    for c in sol.curves:
        phi = np.arctan2(c.y, c.x)
        basis = np.column_stack([np.ones_like(phi), np.cos(m * phi), np.sin(m * phi)])
        (mean, a, b), *_ = np.linalg.lstsq(basis, np.hypot(c.x, c.y), rcond=None)
        amplitude.append(math.hypot(a, b) / mean)
    late = sol.times >= 0.25 / lam
    return float(-np.polyfit(sol.times[late], np.log(np.array(amplitude)[late]), 1)[0])


@pytest.mark.parametrize(("m", "dt", "at_100"), [(2, 1e-5, (11.99, 12.0)), (3, 2e-6, (71.70, 71.78))])
def test_linear_stability_rate_at_n_100(m: int, dt: float, at_100: tuple[float, float]) -> None:
    """m²(m²−1)/R⁴ = 12 and 72: measured 11.9955 and 71.735 at n = 100 (the paper's scheme: 11.968, 71.52)."""
    assert at_100[0] < mode_decay_rate(100, m, dt) < at_100[1]


@pytest.mark.slow
@pytest.mark.parametrize(("m", "dt"), [(2, 2e-6), (3, 2e-6)])
def test_linear_stability_rate_converges_at_second_order_in_n(m: int, dt: float) -> None:
    """The error of the rate halves twice per doubling of n (n = 25, 50, 100, 200): at τ = 1e-5, m = 2 gave
    11.9356, 11.9836, 11.9955, 11.9983 (EOC 1.97, 1.86, 1.42: τ's own error of about 1e-3 showing), hence
    τ = 2e-6 here; m = 3: 67.910, 70.958, 71.735, 71.930 (EOC 1.97, 1.98, 2.0)."""
    exact = m * m * (m * m - 1)
    errors = np.array([exact - mode_decay_rate(n, m, dt) for n in (25, 50, 100, 200)])
    assert np.all(errors > 0)
    eoc = np.log2(errors[:-1] / errors[1:])
    assert np.all((eoc > 1.8) & (eoc < 2.2)), eoc


def length_at(n: int, dt: float, t_end: float) -> float:
    return float(run(cf.shapes.ellipse(n), dt, t_end, save_every=10**9).length[-1])


def test_first_order_in_dt() -> None:
    """The length at t = 0.2 against τ = 0.2/5120, from the ellipse (n = 64) relaxed to t = 0.05 first: errors
    5.0e-3, 2.5e-3, 1.3e-3, 6.2e-4 at τ = 0.2/10 … 0.2/80 (EOC 0.99, 1.01, 1.02). From the raw ellipse, whose
    nodes (uniform in its parameter) the scheme moves along the curve in a fast transient on the time scale
    h⁴, the EOC wanders (0.91, 0.88, 0.89, 1.09, 1.98 for τ = 0.2/10 … 0.2/320): the error there is not yet
    O(τ)."""
    relaxed = run(cf.shapes.ellipse(64), 1e-5, 0.05, save_every=10**9).curves[-1]

    def length(dt: float) -> float:
        return float(run(relaxed, dt, 0.2, save_every=10**9).length[-1])

    reference = length(0.2 / 5120)
    errors = np.array([abs(length(0.2 / k) - reference) for k in (10, 20, 40, 80)])
    eoc = np.log2(errors[:-1] / errors[1:])
    assert np.all((eoc > 0.95) & (eoc < 1.1)), eoc


def test_second_order_in_n() -> None:
    """The length of the ellipse at t = 0.2 (τ = 1e-4 for all) against n = 1600: errors 2.6e-2, 6.6e-3,
    1.7e-3, 3.9e-4 at n = 25, 50, 100, 200 (EOC 1.96, 1.99, 2.1; the n = 1600 reference's own error shows
    in the last)."""
    reference = length_at(1600, 1e-4, 0.2)
    errors = np.array([abs(length_at(n, 1e-4, 0.2) - reference) for n in (25, 50, 100, 200)])
    eoc = np.log2(errors[:-1] / errors[1:])
    assert np.all((eoc > 1.9) & (eoc < 2.2)), eoc


@pytest.mark.parametrize("n", [100, 150, 200])
@pytest.mark.parametrize("dt", [1e-3, 1e-4])
def test_the_nonconvex_curve_becomes_a_circle_at_large_steps(n: int, dt: float) -> None:
    """Figure 5.2's curve, which the paper's scheme (with the figure's redistribution) runs only at τ = 1e-6
    and breaks down on at 1e-4 and 1e-5: here it reaches L²/(4πA) ≤ 1.001 by t = 0.17 (from 3.02–3.04;
    measured 1.00093 at n = 100, τ = 1e-3), the area and length keeping their promises at every step."""
    sol = run(cf.shapes.nonconvex(n), dt, 0.17)
    assert sol.stop_reason == "t_end"
    assert sol.isoperimetric_ratio[0] > 3.0 and sol.isoperimetric_ratio[-1] < 1.001
    assert area_drift(sol) <= 1e-12
    assert length_growth(sol) <= 1e-14


# The structure-preserving scheme at n = 400, τ = 2.5e-5, t = 2 (benchmarks/structure_preserving.py): the fine
# reference of the Tables 5.1-5.3 comparison.
REFERENCE_LENGTH_AT_2 = 8.885681


def test_tables_5_1_to_5_3_setting() -> None:
    """The ellipse, n = 100, τ = 1e-3 to t = 2: the length within 1.4e-3 of the fine reference (measured
    1.37e-3; the paper's scheme: 1.15e-2 without redistribution, 1.53e-3 with AU, 6.20e-3 with LD), the area
    kept to 1e-14 (measured 1.7e-15; the paper's drifts by 2.5e-3, 6.5e-4 and 1.1e-3)."""
    sol = run(cf.shapes.ellipse(100), 1e-3, 2.0, save_every=1)
    assert abs(sol.length[-1] - REFERENCE_LENGTH_AT_2) < 1.4e-3
    assert area_drift(sol) <= 1e-14
    assert length_growth(sol) < 0


@pytest.mark.slow
def test_tables_5_1_to_5_3_reference() -> None:
    """The reference itself, and the structure-preserving run against the paper's three (Table 5.2's AU the
    closest of those, 1.53e-3 from the reference)."""
    from curveflow.papers import mikula_sevcovic_2005 as paper

    reference = run(cf.shapes.ellipse(400), 2.5e-5, 2.0, save_every=10**9)
    assert abs(reference.length[-1] - REFERENCE_LENGTH_AT_2) < 1e-6
    ours = abs(run(cf.shapes.ellipse(100), 1e-3, 2.0, save_every=10**9).length[-1] - reference.length[-1])
    for number in ("5.1", "5.2", "5.3"):
        theirs = cf.evolve(
            cf.shapes.ellipse(100),
            FLOW,
            redistribution=paper.table_redistribution(number),
            dt=1e-3,
            t_end=2.0,
            save_every=10**9,
        )
        assert ours < abs(theirs.length[-1] - reference.length[-1])


def test_a_figure_eight_runs_with_its_length_falling() -> None:
    """Rotation index 0 and a signed area of zero: the scheme needs neither. The length falls every step (to
    0.81 of its start by t = 0.2) and the signed area stays zero to round-off."""
    sol = run(cf.shapes.figure_eight(80), 1e-3, 0.2)
    assert sol.stop_reason == "t_end"
    assert sol.rotation_index == 0
    assert length_growth(sol) <= 1e-14
    assert sol.length[-1] < 0.85 * sol.length[0]
    assert np.max(np.abs(sol.polygon_area)) < 1e-13 * sol.length[0] ** 2


@pytest.mark.parametrize("dt", [1e-4, 1e-3])
def test_the_quatrefoil_becomes_a_three_fold_circle(dt: float) -> None:
    """Rotation index 3: by t = 0.34 the curve is the regular 100-gon wound three times, whose L²/(4πA) is
    100 sin²(3π/100) / (π sin(6π/100)/2) = 3.0089143 (measured 3.00891432 at τ = 1e-4, 3.00891544 at 1e-3),
    with the area and the length kept."""
    sol = run(cf.shapes.quatrefoil(100), dt, 0.34)
    assert sol.rotation_index == 3
    assert abs(sol.isoperimetric_ratio[-1] - 3.0089143) < 1e-5
    assert area_drift(sol) <= 1e-12
    assert length_growth(sol) <= 1e-14


def test_every_state_is_a_solution_of_its_step_callback_included() -> None:
    """The callback sees the same states as the saved ones; ``solves`` counts Newton iterations."""
    seen: list[float] = []
    sol = cf.evolve(
        cf.shapes.ellipse(40), FLOW, scheme=SP, dt=0.01, t_end=0.05, callback=lambda s: seen.append(s.time)
    )
    np.testing.assert_allclose(seen, sol.times[1:])
    assert sol.scheme == SP
    assert 1 <= sol.stats.solves_per_step <= 5


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"redistribution": cf.Redistribution(eps1=1.0, kappa1=1.0)}, "takes no redistribution"),
        ({"redistribution": cf.Redistribution()}, "takes no redistribution"),
    ],
)
def test_refuses_redistribution(settings: dict[str, object], message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=message):
        cf.evolve(cf.shapes.ellipse(20), FLOW, scheme=SP, dt=0.01, t_end=0.1, **settings)  # type: ignore[arg-type]


def test_refuses_gauss_seidel_and_unknown_schemes() -> None:
    with pytest.raises(cf.InvalidParameterError, match="Gauss-Seidel solver is an option of the paper's"):
        cf.evolve(
            cf.shapes.ellipse(20), cf.SurfaceDiffusion(solver="gauss-seidel"), scheme=SP, dt=0.01, t_end=0.1
        )
    with pytest.raises(cf.InvalidParameterError, match="scheme 'bgn' does not apply to SurfaceDiffusion"):
        cf.evolve(cf.shapes.ellipse(20), FLOW, scheme="bgn", dt=0.01, t_end=0.1)
    assert cf.SURFACE_DIFFUSION_SCHEMES == ("semi-implicit", "structure-preserving")
