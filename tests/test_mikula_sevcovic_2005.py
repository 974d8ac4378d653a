"""Tables 5.1-5.4 and Figures 5.1-5.4 of Mikula & Ševčovič (2005) recomputed, and the behaviour of the
surface-diffusion flow (β = −∂s²k) they show, as numbers.

The fast tests check Tables 5.2 and 5.3 with the paper's Gauss–Seidel iterations, all three ellipse tables
with the direct solve, the rows n ≤ 80 of Table 5.4, the paper's claims about Table 5.4, what the figures
show, the linear stability of the circle, the drift of a regular polygon, and bad input. ``pytest -m slow``
adds Table 5.1 and all of Table 5.4 with Gauss–Seidel (about 3.5 minutes). Each tolerance says where it
comes from; "measured" values are from this implementation.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np
import pytest

import curveflow as cf
from curveflow.papers import PAPERS, figures, reproduce
from curveflow.papers import mikula_sevcovic_2005 as ms
from curveflow.papers.mikula_sevcovic_2005_data import TABLES

LENGTH_ATOL = 1e-3
"""|ΔL| at every printed time of Tables 5.1-5.3 (NOTES item 8: what an independent implementation reaches).
Measured with Gauss–Seidel, the paper's solver: ≤ 6.7e-4 (5.1), 2.8e-4 (5.2), 9.9e-4 (5.3), all at t = 2."""
AREA_ATOL = 1.5e-3
"""|ΔA| likewise. Measured with Gauss–Seidel: ≤ 9.4e-4 (5.1), 3.9e-4 (5.2), 1.40e-3 (5.3), all at t = 2."""
DIRECT_T2_LENGTH_ATOL = 1.1e-3
"""|ΔL| at t = 2 with the direct solve, which lacks the paper's Gauss–Seidel bias (NOTES item 9): measured
1.01e-3 (5.1), 3.1e-4 (5.2), 1.04e-3 (5.3). The bias is that size: Gauss–Seidel moves the t = 2 length of
Table 5.1 by +3.4e-4, towards the paper. Every other length, and every area, keeps the tolerances above."""
RATIO_ATOL = 0.01
"""|Δ(min r/max r)|: the paper prints 2 decimals, rounded or cut (0.638 is printed 0.63, 0.916 0.92). Measured
≤ 8.3e-3, apart from Table 5.1 at t = 0.2."""
T02_RATIO = 0.3243
"""Table 5.1, t = 0.2: min r/max r that we (both solvers) and every variant of NOTES item 8 get; the paper
prints 0.36. Length and area agree there to 2.4e-5 and 1.3e-4, so the state is right; the ratio falls
smoothly 0.50, 0.43 (t = 0.02), 0.37 (0.1), 0.32 (0.2), 0.27 (0.4), and reaches 0.36 only at t ≈ 0.115 —
the printed 0.36 is most likely a misprint."""
ISO_ATOL = 1e-4 + 1e-12
"""The isoperimetric ratio is printed cut to 4 decimals (NOTES item 7): a tiny difference can move the cut
by one unit (Table 5.3, t = 0.6: ours 1.006618, the paper's own L and A give 1.006598, printed 1.0065).
Table 5.2, t = 1.0 prints 1.0008 although its L and A give 1.000798, i.e. 1.0007 cut, as ours (1.000799)."""
TABLE_5_4_RATIO = 1.25
"""Ours/paper of Table 5.4 for n ≥ 40 within this factor (measured with Gauss–Seidel: 1.037-1.197)."""
FAST_5_4_ROWS = range(4)
"""The rows n ≤ 80 of Table 5.4 (~7 s with Gauss–Seidel; n = 160 takes ~160 s)."""


def _close(a: float, b: float, atol: float) -> bool:
    return abs(a - b) <= atol


def check_ellipse_table(number: str, rows: Sequence[ms.Row], *, direct: bool) -> None:
    """Every printed time of Table 5.1, 5.2 or 5.3 against the paper."""
    assert [row[0] for row in rows] == [row[0] for row in TABLES[number].rows]
    for ours, paper in zip(rows, TABLES[number].rows, strict=True):
        t, length, area, iso, ratio = (float(v) for v in ours)
        length_atol = DIRECT_T2_LENGTH_ATOL if direct and t == 2.0 else LENGTH_ATOL
        assert _close(length, ms.as_number(paper[1]), length_atol), (number, t, length, paper[1])
        assert _close(area, ms.as_number(paper[2]), AREA_ATOL), (number, t, area, paper[2])
        assert _close(iso, ms.as_number(paper[3]), ISO_ATOL), (number, t, iso, paper[3])
        if number == "5.1" and t == 0.2:
            assert _close(ratio, T02_RATIO, 1e-3), ratio
        else:
            assert _close(ratio, ms.as_number(paper[4]), RATIO_ATOL), (number, t, ratio, paper[4])


@pytest.mark.parametrize("number", ["5.1", "5.2", "5.3"])
def test_ellipse_tables_with_the_direct_solve(number: str) -> None:
    rows = ms.compute(number, full=False)
    assert rows.solver == "direct"
    check_ellipse_table(number, rows, direct=True)


@pytest.mark.parametrize("number", ["5.2", "5.3"])
def test_ellipse_tables_with_the_papers_gauss_seidel(number: str) -> None:
    """Tables 5.2 (~3 s) and 5.3 (~5 s) as the paper computed them; Table 5.1 (~26 s) is a slow test."""
    rows = ms.compute(number)
    assert rows.solver == "gauss-seidel"
    check_ellipse_table(number, rows, direct=False)


@pytest.mark.slow
def test_table_5_1_with_the_papers_gauss_seidel() -> None:
    check_ellipse_table("5.1", ms.compute("5.1"), direct=False)


def check_table_5_4_ratios(rows: Sequence[ms.Row]) -> None:
    for ours in rows:
        paper = next(row for row in TABLES["5.4"].rows if row[0] == ours[0])
        for c in (2, 3, 4):
            ratio = float(ours[c]) / ms.as_number(paper[c])
            # n ≥ 40 within 1.25 (NOTES item 10: ~5-20%); the coarse rows depend strongly on the O(h²)
            # choice of the initial curvature (NOTES item 6): measured 0.578 (AU, n = 20) to 1.225.
            bound = TABLE_5_4_RATIO if int(ours[0]) >= 40 else 2.0
            assert 1 / bound < ratio < bound, (ours[0], TABLES["5.4"].columns[c], ratio)


def test_table_5_4_fast() -> None:
    """The rows n ≤ 80 with the paper's Gauss–Seidel (~7 s)."""
    rows = ms.table_5_4(rows=FAST_5_4_ROWS)
    assert [(r[0], r[1]) for r in rows] == [(r[0], r[1]) for r in TABLES["5.4"].rows[:4]]
    check_table_5_4_ratios(rows)


def check_table_5_4_claims(rows: Sequence[ms.Row], last_eoc: tuple[float, float]) -> None:
    """The paper's claims: the errors fall with n at roughly second order (τ ~ h²), and AU is more than ten
    times better than no redistribution for n ≥ 20."""
    errors = np.array([[float(v) for v in row[2:]] for row in rows])
    assert np.all(np.diff(errors, axis=0) < 0), "every error falls as n doubles"
    eoc = np.log2(errors[:-1] / errors[1:])
    # From n = 40 on (the coarse rows are pre-asymptotic; the paper's own EOCs there span 1.05-2.90).
    assert np.all((eoc[2:] > 1.6) & (eoc[2:] < 2.5)), eoc
    assert np.all((eoc[-1] > last_eoc[0]) & (eoc[-1] < last_eoc[1])), eoc[-1]
    none_over_au = errors[1:, 0] / errors[1:, 1]
    assert np.all(none_over_au > 10.0), none_over_au


def test_table_5_4_claims_with_the_direct_solve() -> None:
    """All rows, direct solves (~0.3 s). Measured EOC n = 80 → 160: 2.01 (none), 1.94 (AU), 2.02 (LD):
    second order without the Gauss–Seidel bias; none/AU 20.6, 14.2, 12.5, 11.8 for n = 20..160."""
    check_table_5_4_claims(ms.table_5_4(solver=ms.DIRECT_SOLVER), last_eoc=(1.9, 2.1))


@pytest.mark.slow
def test_table_5_4_full() -> None:
    """All of Table 5.4 with the paper's Gauss–Seidel (~3 minutes). Its last EOC 2.41 (none, from the printed
    values) is the Gauss–Seidel bias of NOTES item 9: we get 2.41 too (direct: 2.01)."""
    rows = ms.table_5_4()
    check_table_5_4_ratios(rows)
    check_table_5_4_claims(rows, last_eoc=(2.1, 2.5))
    printed = TABLES["5.4"].rows
    ours = math.log2(float(rows[-2][2]) / float(rows[-1][2]))
    paper = math.log2(ms.as_number(printed[-2][2]) / ms.as_number(printed[-1][2]))
    assert abs(ours - paper) < 0.05, (ours, paper)


def test_format_table_shows_ours_beside_the_paper() -> None:
    text = ms.format_table("5.2", ms.compute("5.2", full=False))
    lines = text.splitlines()
    assert lines[0].startswith("Table 5.2. Several quantities")
    assert lines[1].startswith("Ours: direct solves")
    assert "isoperimetric_ratio" in lines
    row = next(line.split() for line in lines if line.split()[:2] == ["2", "8.887520"])
    assert row[2] == "8.887212" and math.isclose(float(row[3]), 8.887212 / 8.88752, rel_tol=1e-6)
    assert "Largest |ours − paper| over the printed times:" in lines
    table_5_4 = ms.format_table("5.4", ms.table_5_4(rows=range(2), solver=ms.DIRECT_SOLVER))
    assert "none_area_error" in table_5_4.splitlines()
    assert "1.20 (1.31)" in table_5_4  # the EOC n = 10 → 20 of the none column, ours and the paper's


def test_reproduce_and_registry() -> None:
    assert PAPERS["mikula-sevcovic-2005"] is ms
    text = reproduce("mikula-sevcovic-2005", "5.3", full=False)
    assert text.startswith("Table 5.3.") and "8.880521" in text
    with pytest.raises(cf.InvalidParameterError, match=r"choose one of 5\.1, 5\.2, 5\.3, 5\.4"):
        reproduce("mikula-sevcovic-2005", "4.1")
    with pytest.raises(cf.InvalidParameterError, match="has no figures"):
        figures("balazovjech-mikula-2011")
    with pytest.raises(cf.InvalidParameterError, match=r"unknown figure '5\.9'.*choose one of 5\.1, 5\.2"):
        figures("mikula-sevcovic-2005", "5.9")


@pytest.fixture(scope="module")
def figure_runs() -> dict[str, list[cf.Solution]]:
    """The runs of the four figures at the paper's settings (~3.5 s)."""
    return {number: ms.figure_solutions(number) for number in ms.FIGURES}


def regular_polygon_isoperimetric_ratio(n: int, winding: int = 1) -> float:
    """``L²/(4πA) = (n/π) tan(π·winding/n)`` of the regular n-gon traversed ``winding`` times round (nodes at
    angles 2π·winding·i/n): the least ratio n nodes can have (1.000329 and 3.008943 for n = 100)."""
    return n / math.pi * math.tan(math.pi * winding / n)


def test_figure_5_1_the_ellipse_becomes_a_circle(figure_runs: dict[str, list[cf.Solution]]) -> None:
    """Without and with AU redistribution the isoperimetric ratio falls to 1 and the area stays; only AU
    spreads the nodes evenly (measured: min r/max r 0.214 and 0.988 at t = 2)."""
    none, au = figure_runs["5.1"]
    bound = regular_polygon_isoperimetric_ratio(100)  # 1.000329
    for sol in (none, au):
        assert np.all(np.diff(sol.isoperimetric_ratio) < 0)
        assert bound <= sol.isoperimetric_ratio[-1] < 1.001
    # AU ends as the regular 100-gon (measured 1.0003317); without, the bunched nodes cost a little more.
    assert au.isoperimetric_ratio[-1] - bound < 1e-5
    # Area kept: measured −0.25 % without (the paper: −0.23 %) and +0.065 % with AU (the paper: +0.07 %).
    assert abs(none.polygon_area[-1] / none.polygon_area[0] - 1) < 3e-3
    assert abs(au.polygon_area[-1] / au.polygon_area[0] - 1) < 1e-3
    assert au.spacing_ratio[-1] > 0.98 and none.spacing_ratio[-1] < 0.25


def test_figure_5_2_the_nonconvex_curve_becomes_a_circle(figure_runs: dict[str, list[cf.Solution]]) -> None:
    """The nonconvex curve (4.15), AU with ε1 = 1, κ1 = κ2 = 1 at τ = 1e-6: round by t = 0.17 (ratio 3.02 →
    1.0021), the area within 1 % throughout (measured: at most −0.85 % at t ≈ 0.05, −0.09 % at the end), and
    min r/max r rising all the time (0.066 → 0.33). Continued from there with τ = 1e-4 it reaches 0.94 at
    t = 3: AU relaxes at the rate κ1 = 1 once ⟨kβ⟩ has died out."""
    (sol,) = figure_runs["5.2"]
    assert sol.isoperimetric_ratio[0] > 3.0 and sol.isoperimetric_ratio[-1] < 1.005
    assert np.max(np.abs(sol.polygon_area / sol.polygon_area[0] - 1)) < 0.01
    assert np.all(np.diff(sol.spacing_ratio) > 0)
    later = cf.evolve(
        sol.curves[-1],
        ms.DIRECT_SOLVER,
        redistribution=ms.FIGURES["5.2"].runs[0].redistribution,
        dt=1e-4,
        t_end=3.0,
        save_every=1000,
    )
    assert np.all(np.diff(later.spacing_ratio) > 0) and later.spacing_ratio[-1] > 0.9
    assert later.isoperimetric_ratio[-1] - regular_polygon_isoperimetric_ratio(100) < 1e-4


def test_figure_5_2_without_redistribution_needs_a_ten_times_smaller_step() -> None:
    """The paper: without redistribution the run is unstable at τ = 1e-6, min r/max r degenerates and it
    crashes; τ = 1e-7 is stable. Here the first step at τ = 1e-6 takes min r/max r from 0.066 to 2.7e-4 and
    the run stops; at τ = 1e-7 it runs, but the ratio falls below 0.01 (AU: 0.16 at t = 0.002)."""
    with pytest.raises(cf.BreakdownError, match=r"min r / max r") as info:
        cf.evolve(cf.shapes.nonconvex(100), ms.DIRECT_SOLVER, dt=1e-6, t_end=0.17)
    assert info.value.step == 1
    sol = cf.evolve(cf.shapes.nonconvex(100), ms.DIRECT_SOLVER, dt=1e-7, t_end=0.002, save_every=1000)
    assert sol.stop_reason == "t_end" and sol.spacing_ratio[-1] < 0.01


def test_figure_5_3_the_quatrefoil_becomes_a_three_fold_circle(
    figure_runs: dict[str, list[cf.Solution]],
) -> None:
    """Rotation index 3 kept; L²/(4πA) → 3 (measured 3.0099 at t = 0.34: the regular 100-gon wound three times
    has 3.0090); the nodes lie on a circle about their centre to 1.6 %. The area grows 7.1 % (NOTES item 12:
    the regular-polygon drift, three times wound, at ~0.33 per unit time)."""
    (sol,) = figure_runs["5.3"]
    assert sol.rotation_index == 3
    final = sol.curves[-1]
    edges = np.diff(np.vstack([final.xy, final.xy[:1]]), axis=0)
    before = np.roll(edges, 1, axis=0)
    turning = np.arctan2(
        before[:, 0] * edges[:, 1] - before[:, 1] * edges[:, 0], np.sum(before * edges, axis=1)
    )
    assert round(float(turning.sum()) / (2 * np.pi)) == 3
    iso = sol.isoperimetric_ratio
    assert iso[0] > 4.7 and regular_polygon_isoperimetric_ratio(100, 3) <= iso[-1] < 3.012
    radius = np.hypot(final.x - final.x.mean(), final.y - final.y.mean())
    assert np.ptp(radius) / radius.mean() < 0.05 and radius.std() / radius.mean() < 0.03
    assert 0.06 < sol.polygon_area[-1] / sol.polygon_area[0] - 1 < 0.08


def test_figure_5_4_the_figure_eight_shrinks_to_a_point(figure_runs: dict[str, list[cf.Solution]]) -> None:
    """Zero signed area kept (|A| ≤ 1e-10 against L² ~ 160; measured 3.4e-11), rotation index 0, and the
    curve vanishes: stop_reason "collapsed" at t = 0.7007, with L⁴ falling linearly towards that time
    (self-similar shrinking; measured fit of t ≥ 0.5: extinction at 0.7010, residual 0.13 % of L⁴(0.5))."""
    (shown,) = figure_runs["5.4"]
    assert shown.rotation_index == 0 and shown.stop_reason == "t_end"
    run = ms.FIGURES["5.4"].runs[0]
    sol = cf.evolve(
        run.curve(), ms.DIRECT_SOLVER, redistribution=run.redistribution, dt=run.dt, t_end=1.0, save_every=100
    )
    assert sol.stop_reason == "collapsed" and 0.69 < sol.times[-1] < 0.71
    assert np.max(np.abs(sol.polygon_area)) < 1e-10
    # L²/(4πA) is not defined at zero area: infinite while |A| ≤ 1e-12 L², which holds at every saved time
    # but the last two (t ≥ 0.7, L < 2), where the area's round-off is no longer small against L².
    iso = sol.isoperimetric_ratio
    assert run.curve().isoperimetric_ratio == np.inf and np.all(iso[:-2] == np.inf)
    assert np.all(np.abs(iso[-2:]) > 1e8)
    assert sol.length[-1] < 0.05 * sol.length[0]
    late = sol.times >= 0.5
    fit = np.polyfit(sol.times[late], sol.length[late] ** 4, 1)
    assert abs(-fit[1] / fit[0] - sol.times[-1]) < 2e-3
    residual = np.polyval(fit, sol.times[late]) - sol.length[late] ** 4
    assert np.max(np.abs(residual)) < 5e-3 * sol.length[late][0] ** 4


@pytest.mark.parametrize(("n", "winding"), [(4, 1), (100, 1), (100, 3)])
def test_isoperimetric_ratio_of_regular_polygons(n: int, winding: int) -> None:
    theta = 2 * np.pi * winding * np.arange(n) / n
    curve = cf.Curve.from_xy(2.0 * np.cos(theta), 2.0 * np.sin(theta))
    exact = regular_polygon_isoperimetric_ratio(n, winding)
    assert curve.isoperimetric_ratio == pytest.approx(exact, rel=1e-13)


def perturbed_circle(n: int, m: int, delta: float = 1e-3) -> cf.Curve:
    """``r = 1 + δ cos mθ`` at nodes θ = 2πi/n."""
    theta = 2 * np.pi * np.arange(n) / n
    radius = 1 + delta * np.cos(m * theta)
    return cf.Curve.from_xy(radius * np.cos(theta), radius * np.sin(theta))


def mode_amplitude(curve: cf.Curve, m: int) -> float:
    """The relative amplitude of the mode m of the radius, by least squares in the polar angle."""
    phi = np.arctan2(curve.y, curve.x)
    basis = np.column_stack([np.ones_like(phi), np.cos(m * phi), np.sin(m * phi)])
    (mean, a, b), *_ = np.linalg.lstsq(basis, np.hypot(curve.x, curve.y), rcond=None)
    return float(np.hypot(a, b) / mean)


def decay_rate(n: int, m: int, dt: float) -> float:
    """The decay rate of the mode m of a perturbed unit circle, against the exact m²(m²−1).

    The amplitude is sampled about 100 times over t ∈ [0.25, 2]/λ: after the first fast transients, before
    it reaches a floor of ~1e-3·δ/(n/100)² that the regular-polygon drift (NOTES item 12) forces. A fit of
    a_{j+1} = g·a_j + c sees through the floor (a log-linear fit would not: 11.80 instead of 11.97 at n = 100,
    m = 2, over [1, 4]/λ); λ = (g^{−1/s} − 1)/τ undoes the backward-Euler damping of s steps.
    """
    lam = m * m * (m * m - 1)
    steps = round(2.0 / lam / dt)
    every = steps // 100
    sol = cf.evolve(
        perturbed_circle(n, m), ms.DIRECT_SOLVER, dt=dt, t_end=every * dt * (steps // every), save_every=every
    )
    amplitude = np.array([mode_amplitude(c, m) for c in sol.curves])[sol.times >= 0.25 / lam]
    g, _ = np.polyfit(amplitude[:-1], amplitude[1:], 1)
    return float((g ** (-1.0 / every) - 1.0) / dt)


@pytest.mark.parametrize(("m", "dt", "at_100"), [(2, 1e-5, (11.95, 12.0)), (3, 2e-6, (71.4, 72.0))])
def test_linear_stability_of_the_circle(m: int, dt: float, at_100: tuple[float, float]) -> None:
    """r = 1 + δ cos mθ decays like exp(−m²(m²−1)t) (12 for m = 2, 72 for m = 3); the discrete rate
    converges at second order in n. Measured (n = 25, 50, 100, 200): m = 2: 11.488, 11.872, 11.968, 11.992
    (EOC 2.00, 1.98, 1.93); m = 3: 64.61, 70.11, 71.52, 71.88 (EOC 1.97, 1.99, 1.99). NOTES item 13 has 11.90
    and 71.3 at n = 100, a measurement nearer to the drift floor. τ is small enough that its own error
    (~0.002 for m = 2, 0.005 for m = 3) does not spoil the EOC at n = 200."""
    exact = m * m * (m * m - 1)
    rates = {n: decay_rate(n, m, dt) for n in (25, 50, 100, 200)}
    assert at_100[0] < rates[100] < at_100[1]
    errors = np.array([exact - rates[n] for n in sorted(rates)])
    assert np.all(errors > 0)
    eoc = np.log2(errors[:-1] / errors[1:])
    assert np.all((eoc > 1.85) & (eoc < 2.15)), eoc


@pytest.mark.parametrize(("n", "radius"), [(100, math.sqrt(2.0)), (100, 1.0), (200, math.sqrt(2.0))])
def test_a_regular_polygon_is_not_a_steady_state(n: int, radius: float) -> None:
    """NOTES item 12. On a regular n-gon of radius R, β = 0, α = 0, and r and k keep their initial values:
    r = 2R sin(π/n) and k = (2π/n)/r, i.e. kR = x/sin x with x = π/n, slightly above 1. The x-system then
    reduces to x^j = x^{j−1} + τγ x^j with γ = ((x/sin x)² − 1)/R⁴ ≈ π²/(3n²R⁴): the polygon grows,
    A(t_m) = A₀ (1 − τγ)^(−2m), dA/dt = 2γA₀ ≈ 2π³/(3n²R²). For the circle of the ellipse's area 2π
    (R = √2, n = 100) that is 1.033e-3, the 1.03e-3 of NOTES item 12; the unit circle grows at 2.066e-3.
    Asserted to 1e-8 relative (round-off of the near-cancelling (x/sin x)² − 1), with and without AU."""
    x = math.pi / n
    gamma = ((x / math.sin(x)) ** 2 - 1) / radius**4
    dt = 1e-3
    for weights in (None, cf.Redistribution(eps1=1.0, kappa1=2.0)):
        sol = cf.evolve(
            cf.shapes.circle(n, radius),
            ms.DIRECT_SOLVER,
            redistribution=weights,
            dt=dt,
            t_end=2.0,
            save_every=100,
        )
        steps = np.round(sol.times / dt)
        predicted = sol.polygon_area[0] * (1 - dt * gamma) ** (-2 * steps)
        np.testing.assert_allclose(sol.polygon_area, predicted, rtol=1e-8)
        rate = np.polyfit(sol.times, sol.polygon_area, 1)[0]
        assert math.isclose(rate, 2 * gamma * sol.polygon_area[0], rel_tol=2e-3)  # growth over [0, 2]
    if n == 100 and radius == math.sqrt(2.0):
        assert math.isclose(2 * gamma * sol.polygon_area[0], 1.03e-3, rel_tol=5e-3)


def test_gauss_seidel_agrees_with_the_direct_solve() -> None:
    """Ten steps of Table 5.2's run: the paper's Gauss–Seidel stops ~1e-8 short of the exact solve per step
    (NOTES item 9; measured gap 1.1e-7 in x after 10 steps), and the gap shrinks with TOL in proportion."""
    curve = cf.shapes.ellipse(100)
    weights = ms.table_redistribution("5.2")

    def run(flow: cf.SurfaceDiffusion) -> cf.Solution:
        return cf.evolve(curve, flow, redistribution=weights, dt=1e-3, t_end=0.01, save_every=10)

    direct = run(ms.DIRECT_SOLVER)
    paper = run(ms.PAPER_SOLVER)
    tight = run(cf.SurfaceDiffusion(solver="gauss-seidel", tol=1e-13))
    assert direct.stats.sweeps == 0 and paper.stats.sweeps > 1000 * paper.stats.steps
    gap = np.max(np.abs(paper.curves[-1].xy - direct.curves[-1].xy))
    assert 1e-9 < gap < 1e-6
    assert np.max(np.abs(tight.curves[-1].xy - direct.curves[-1].xy)) < gap / 300
    assert abs(paper.length[-1] - direct.length[-1]) < 1e-6


@pytest.mark.parametrize(
    ("weights", "message"),
    [
        ({"eps1": -1.0}, "eps1 = -1.0 is not allowed: it must be a finite number >= 0"),
        ({"kappa1": float("nan")}, "kappa1 = nan is not allowed"),
        ({"kappa2": float("inf")}, "kappa2 = inf is not allowed"),
        ({"eps2": -0.5}, "eps2 = -0.5 is not allowed"),
    ],
)
def test_bad_redistribution_weights_are_rejected(weights: dict[str, float], message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=re.escape(message)):
        cf.Redistribution(**weights)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"solver": "gauss-seidel", "tol": 0.0}, "tol = 0.0 is not allowed"),
        ({"solver": "gauss-seidel", "tol": -1e-10}, "tol = -1e-10 is not allowed"),
        (
            {"solver": "gauss-seidel", "tol": float("nan")},
            "it must be a finite number > 0",
        ),
        ({"solver": "gauss-seidel", "max_sweeps": 0}, "max_sweeps = 0 is not allowed"),
        ({"solver": "jacobi"}, "unknown solver 'jacobi': choose one of 'direct', 'gauss-seidel'"),
    ],
)
def test_bad_solver_options_are_rejected(options: dict[str, object], message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=re.escape(message)):
        cf.SurfaceDiffusion(**options)  # type: ignore[arg-type]


def test_bad_input_for_the_flow_is_rejected_before_any_step() -> None:
    flow = cf.SurfaceDiffusion()
    repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    with pytest.raises(cf.InvalidCurveError, match="nodes 1 and 2 coincide"):
        cf.evolve(repeated, flow, dt=1e-4, t_end=1e-3)  # type: ignore[arg-type]
    ellipse = cf.shapes.ellipse(32)
    with pytest.raises(
        cf.InvalidParameterError, match="scheme 'higher-order' does not apply to SurfaceDiffusion"
    ):
        cf.evolve(ellipse, flow, scheme="higher-order", dt=1e-4, t_end=1e-3)
    with pytest.raises(
        cf.InvalidParameterError, match="a prescribed TangentialVelocity is only for CurvatureFlow"
    ):
        cf.evolve(ellipse, flow, redistribution=cf.TangentialVelocity(1.0), dt=1e-4, t_end=1e-3)
    with pytest.raises(cf.InvalidParameterError, match=re.escape("dt = 0.0 is not allowed")):
        cf.evolve(ellipse, flow, dt=0.0, t_end=1e-3)
    assert cf.evolve(ellipse, flow, scheme="semi-implicit", dt=1e-4, t_end=1e-3).stop_reason == "t_end"


@pytest.mark.parametrize(
    ("settings", "named"),
    [
        ({"tol": 1e-3}, "tol is a setting"),
        ({"tol": -1.0}, "tol is a setting"),
        ({"max_iter": 1}, "max_iter is a setting"),
        ({"initial_guess": "extrapolate", "condition": "raise"}, "initial_guess, condition are settings"),
    ],
)
def test_the_curvature_schemes_iteration_settings_are_refused(
    settings: dict[str, object], named: str
) -> None:
    # They used to be taken and ignored: tol=1e-3 meant to loosen Gauss–Seidel changed nothing.
    with pytest.raises(cf.InvalidParameterError, match=named) as err:
        cf.evolve(cf.shapes.ellipse(32), cf.SurfaceDiffusion(), dt=1e-4, t_end=1e-3, **settings)  # type: ignore[arg-type]
    assert "SurfaceDiffusion(solver='gauss-seidel', tol=..., max_sweeps=...)" in str(err.value)
