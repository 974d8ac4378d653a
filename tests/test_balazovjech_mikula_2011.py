"""Tables 4.1-4.14 of Balažovjech & Mikula (2011), recomputed and compared with the printed values.

Every table has a fast test on its small-n rows (``test_table_fast``); ``pytest -m slow`` checks every row
(``test_table_full``, ``test_table_4_14_full``). The tolerance of each cell is set in :func:`_tolerance`,
with the reason beside it; cells that need a different kind of assertion (blow-ups, crashes, round-off
floors) have their own tests below.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Sequence

import numpy as np
import pytest

import curveflow as cf
from curveflow.papers import PAPERS, reproduce
from curveflow.papers import balazovjech_mikula_2011 as bm
from curveflow.papers.balazovjech_mikula_2011_data import TABLES

ERROR_RTOL = 5e-6
"""Default relative tolerance of an error cell. The paper prints 7 significant digits (rounding: up to
5e-7 relative); the remaining difference is how the iterations stop at TOL = 1e-8. Measured: every default
cell of Tables 4.1-4.13 agrees to 2.8e-6 or better (most to 5e-7)."""

EOC_PRINT_ATOL = 1e-5
"""The paper's EOC is log2 of its unrounded errors cut (not rounded) to five decimals: Table 4.1, n = 80,
log2 of the printed errors is 1.116678, printed 1.11667. An EOC cell also inherits the tolerances of the
two errors it comes from (see :func:`_eoc_atol`)."""

PAPER_PI = 3.14159265358
"""π cut to 12 significant digits. The paper's round-off-floor rows (Table 4.7 area, n ≥ 320; Table 4.8
radius) are what π = 3.14159265358 gives, in the reference area π(1 − 2t) and in the nodes
cos(2πi/n), sin(2πi/n); with the exact π ours sit far lower (see the tests below)."""

FAST_ROWS: dict[str, Sequence[int]] = {
    **{number: range(4) for number in TABLES if number not in ("4.12", "4.14")},
    "4.12": range(2),
}
"""The rows of the fast tests: n ≤ 80 (Table 4.12: n = 50, 100); all of them together take about a second.
Table 4.14 has its own fast test."""


def _tolerance(number: str, column: str, n: int) -> tuple[float, float] | None:
    """``(rtol, atol)`` of one error cell against the printed value; ``None`` where a dedicated test
    asserts something else."""
    if number in ("4.1", "4.2") and n == 160:
        return None  # the unstable explicit run: test_explicit_n160_is_computed_on_through_the_instability
    if number == "4.7" and column == "uniform_radius_error":
        # Theorem 3.1 makes this the floor of the fixed-point iteration stopped at TOL (1e-11 to 1e-15):
        # digits are matched to the round-off of a norm of unit radii, ~1e-16 (measured: ≤ 8e-17) for
        # n ≤ 80; beyond, only the order of magnitude (test_table_4_7_uniform_radius_floor).
        return (0.0, 3e-16) if n <= 80 else None
    if number == "4.7" and column == "nonuniform_radius_error" and n >= 320:
        return (ERROR_RTOL, 1e-15)  # 1e-11 to 1e-12: round-off in |r_i| ~ 1 adds up to ~5e-16 to the norm
    if number == "4.7" and column == "nonuniform_area_error":
        # The paper's reference π(1 − 2t) uses PAPER_PI: that adds ‖(π − PAPER_PI)(1 − 2t)‖ = 2.79e-12 to
        # every row (test_table_4_7_area_with_the_papers_pi); n ≥ 320 sit at that floor.
        return (ERROR_RTOL, 3e-12) if n <= 160 else None
    if number == "4.8" and column == "radius_error":
        return None  # round-off only: test_table_4_8_radius_floor
    if (number, column, n) in _MARGINAL_STOP_CELLS:
        # One more or one less linear solve in a step whose length change lands near TOL moves these norms
        # by 1e-5..5e-5 (test_table_4_9_marginal_stop shows it for n = 160); measured ≤ 4.7e-5.
        return (6e-5, 0.0)
    if number == "4.12":
        # NOTES item 14: an independent implementation agrees to 3-4 digits (measured here: ≤ 5.41e-4 for
        # n ≥ 100; without redistribution a step needs up to ~320 solves, each stopping at TOL).
        return None if n == 50 else (1e-3, 0.0)  # n = 50: test_table_4_12_n50
    return (ERROR_RTOL, 0.0)


_MARGINAL_STOP_CELLS = {
    ("4.9", "radius_error", 20),
    ("4.9", "angle_error", 20),
    ("4.9", "x_error", 20),
    ("4.9", "x_error", 40),
    ("4.9", "angle_error", 160),
    ("4.10", "uniform_radius_error", 40),
}


def _num(cell: object) -> float:
    """A cell that must be a number."""
    assert isinstance(cell, (int, float)), cell
    return float(cell)


def _relative(rule: tuple[float, float], paper: float) -> float:
    rtol, atol = rule
    return rtol + atol / abs(paper)


def _eoc_atol(coarse: tuple[float, float], fine: tuple[float, float], paper: tuple[float, float]) -> float:
    """EOC = log2(coarse/fine): relative errors δc, δf of the two norms move it by up to (δc + δf)/ln 2."""
    return EOC_PRINT_ATOL + (_relative(coarse, paper[0]) + _relative(fine, paper[1])) / math.log(2.0)


def _mismatches(number: str, ours_rows: Sequence[bm.Row]) -> list[str]:
    """Every cell of ``ours_rows`` that disagrees with Table ``number`` beyond its tolerance."""
    printed = TABLES[number]
    by_key = {row[0]: row for row in printed.rows}
    rules: dict[tuple[int, int], tuple[float, float] | None] = {}
    bad: list[str] = []
    for ours in ours_rows:
        paper = by_key[ours[0]]
        n = int(_num(ours[0]))
        for c, column in enumerate(printed.columns):
            if column in ("n", "dt"):
                continue
            if not column.endswith("_eoc"):
                rule = rules[n, c] = _tolerance(number, column, n)
                if rule is None:
                    continue
                ok = isinstance(ours[c], float) and math.isclose(
                    _num(ours[c]), _num(paper[c]), rel_tol=rule[0], abs_tol=rule[1]
                )
                if not ok:
                    bad.append(f"n={n} {column}: ours {ours[c]} paper {paper[c]} (rtol, atol) = {rule}")
                continue
            if paper[c] is None:
                if ours[c] is not None:
                    bad.append(f"n={n} {column}: ours {ours[c]}, the paper has none")
                continue
            above = printed.rows.index(paper) - 1
            coarse_n = int(_num(printed.rows[above][0]))
            coarse_rule, fine_rule = rules.get((coarse_n, c - 1)), rules[n, c - 1]
            if coarse_rule is None or fine_rule is None:
                continue
            atol = _eoc_atol(coarse_rule, fine_rule, (_num(printed.rows[above][c - 1]), _num(paper[c - 1])))
            if not (isinstance(ours[c], float) and abs(_num(ours[c]) - _num(paper[c])) <= atol):
                bad.append(f"n={n} {column}: ours {ours[c]} paper {paper[c]} atol {atol:.2g}")
    return bad


@pytest.mark.parametrize("number", [n for n in TABLES if n != "4.14"])
def test_table_fast(number: str) -> None:
    """The small-n rows of every table agree with the printed values."""
    assert _mismatches(number, bm.TABLE_FUNCTIONS[number](rows=FAST_ROWS[number])) == []


@pytest.mark.slow
@pytest.mark.parametrize("number", [n for n in TABLES if n != "4.14"])
def test_table_full(number: str) -> None:
    """Every row of every table agrees with the printed values."""
    rows = bm.compute(number)
    assert len(rows) == len(TABLES[number].rows)
    assert _mismatches(number, rows) == []


UNSTABLE_FACTOR = {
    ("4.1", 2): 2.0,
    ("4.1", 4): 2.0,
    ("4.2", 2): 200.0,
    ("4.2", 4): 10.0,
}
"""How far the n = 160 explicit cells may lie from the printed ones, as a factor either way. The run is
unstable from its first step (Δt = 4h², growth ~15× a step), seeded by round-off, so only magnitudes can
agree. Measured ours/paper: radius 1.17 (uniform) and 1.35 (nonuniform; an independent implementation
0.97 and 1.27); area 0.21 (nonuniform) and 0.0059 (uniform: the paper's 3.117283 is consistent with its
EOC −11.8534, so no misprint; it is the one cell two orders apart: the fourth-order area (4.7), a quartic
interpolant through the zigzag, amplifies the blown-up mode by an amount that depends on its phase)."""


@pytest.mark.parametrize("number", ["4.1", "4.2"])
def test_explicit_n160_is_computed_on_through_the_instability(number: str) -> None:
    """n = 160, Δt = 6.25e-3 breaks the explicit scheme's stability (Δt far above h²/2): round-off in the
    non-circular modes grows by ~15× a step until neighbouring nodes cross, after several steps, before T.
    The paper's code had no crossing check and printed the errors at T of the unstable run; the reproduction
    computes on through the crossings (``crossing="ignore"``) and marks the cells unstable."""
    run = bm.Run(bm.unit_circle(160, None), "explicit", 6.25e-3, bm.SHRINKING_T)
    with pytest.raises(cf.NodesCrossedError) as crossed:
        run.evolve()
    assert crossed.value.step is not None and 5 <= crossed.value.step < 16
    (stable, row) = bm.TABLE_FUNCTIONS[number](rows=[3, 4])
    paper = TABLES[number].rows[4]
    for c in (2, 4):
        cell = row[c]
        assert isinstance(cell, bm.Unstable), cell
        assert str(cell).endswith(" unstable")
        factor = UNSTABLE_FACTOR[number, c]
        assert 1.0 / factor < cell / _num(paper[c]) < factor, (cell, paper[c])
        # Unstable, as in the paper: 10-100 times the n = 80 error, where a stable run would halve it.
        assert cell > 8.0 * _num(stable[c])
        assert _num(row[c + 1]) < -3.0
    # The same n and Δt are fine for the semi-implicit scheme (Table 4.3, n = 160).
    (semi,) = bm.table_4_3(rows=[4])
    assert math.isclose(_num(semi[2]), _num(TABLES["4.3"].rows[4][2]), rel_tol=ERROR_RTOL)


def test_table_4_7_uniform_radius_floor() -> None:
    """Table 4.7, uniform circle, n > 80: the radius error is at the floor of the iteration stopped at TOL
    and of round-off (1e-13 to 1e-15); assert its order of magnitude (NOTES item 18)."""
    rows = bm.table_4_7(rows=range(4, 7))
    for ours, paper in zip(rows, TABLES["4.7"].rows[4:], strict=True):
        assert 1.0 / 3.0 < _num(ours[2]) / _num(paper[2]) < 3.0


def test_table_4_7_area_with_the_papers_pi() -> None:
    """Table 4.7 area column, every row including the floor rows n ≥ 320, when the exact area is
    PAPER_PI·(1 − 2t): the paper's numbers are reproduced to 5e-6 plus round-off (~5e-16 in norms of areas
    ~π; measured ≤ 5.4e-16)."""
    printed = TABLES["4.7"]
    for row in printed.rows:
        n, dt = int(_num(row[0])), _num(row[1])
        run = bm.Run(bm.unit_circle(n, bm.AREA_AMPLITUDE), "higher-order", dt, bm.SHRINKING_T)
        ours = bm.area_norm(run, lambda t, a0: PAPER_PI * (1.0 - 2.0 * t))
        assert math.isclose(_num(ours), _num(row[5]), rel_tol=ERROR_RTOL, abs_tol=1e-15), n


def test_table_4_7_area_below_the_papers_floor() -> None:
    """With the exact π our area error keeps falling at sixth order where the paper's flattens (its EOC
    5.65, 2.18): at n = 320 and 640 ours is below the paper's and the EOC is ~6."""
    rows = bm.table_4_7(rows=range(4, 7))
    for ours, paper in zip(rows, TABLES["4.7"].rows[4:], strict=True):
        assert _num(ours[5]) < _num(paper[5])
    assert 5.8 < _num(rows[1][6]) < 6.2
    assert 5.8 < _num(rows[2][6]) < 6.2


def test_table_4_8_radius_floor() -> None:
    """Table 4.8 radius column. Theorem 3.2 keeps the radius exact, so ours is round-off (≤ 2e-15, 1e3-1e4
    times below the paper's). The paper's values come from its nodes at angles 2·PAPER_PI·i/n, whose
    closing segment is 2e-11 short: built that way, ours agree with every printed value to 1e-3, the
    round-off of ~1e-16 against values of 1e-12 to 1e-13 (measured ≤ 4e-4; it moved by 2e-4 when the core's
    summation order changed)."""
    printed = TABLES["4.8"]
    for ours, paper in zip(bm.table_4_8(), printed.rows, strict=True):
        assert _num(ours[2]) < 2e-15
        assert _num(ours[2]) < _num(paper[2]) / 50.0
    for paper in printed.rows:
        n, dt = int(_num(paper[0])), _num(paper[1])
        angle = 2.0 * PAPER_PI * np.arange(1, n + 1) / n
        curve = cf.Curve.from_xy(np.cos(angle), np.sin(angle))
        run = bm.Run(curve, "higher-order", dt, 1.0, eps=0.0, redistribution=cf.TangentialVelocity(1.0))
        (built,) = bm.nodal_norms(run, [bm.radius_error(lambda _: 1.0)])
        assert math.isclose(_num(built), _num(paper[2]), rel_tol=1e-3), n


def test_table_4_9_marginal_stop() -> None:
    """Table 4.9, n = 160: one step's length change lies between 0.99·TOL and TOL, so our run does one solve
    fewer there than the paper's did and its angle error is 4.7e-5 off. Stopping at 0.99·TOL makes that
    extra solve and all three columns agree to 1e-6."""
    printed = TABLES["4.9"].rows[4]
    n, dt = int(_num(printed[0])), _num(printed[1])
    phi0 = bm.node_angles(n, bm.RADIUS_AMPLITUDE)
    errors = [bm.radius_error(lambda _: 1.0), bm.angle_error(phi0, 1.0), bm.x_error(phi0, 1.0)]
    alpha = cf.TangentialVelocity(1.0)
    curve = bm.unit_circle(n, bm.RADIUS_AMPLITUDE)
    at_tol = bm.nodal_norms(bm.Run(curve, "higher-order", dt, 1.0, eps=0.0, redistribution=alpha), errors)
    below = bm.nodal_norms(
        bm.Run(curve, "higher-order", dt, 1.0, eps=0.0, redistribution=alpha, tol=0.99 * bm.TOL), errors
    )
    assert not math.isclose(_num(at_tol[1]), _num(printed[4]), rel_tol=1e-5)
    for ours, paper in zip(below, (printed[2], printed[4], printed[6]), strict=True):
        assert math.isclose(_num(ours), _num(paper), rel_tol=1e-6)


def test_table_4_12_n50() -> None:
    """Table 4.12, n = 50: without redistribution the run crashes (the iterations diverge once nodes
    cluster) at t ≈ 0.06 (NOTES item 14; ours: 0.059); with it the error is 0.981× the paper's, exactly what
    the independent implementation of NOTES item 14 measured (3 digits at this coarsest row)."""
    (row,) = bm.table_4_12(rows=[0])
    crash = row[2]
    assert isinstance(crash, bm.Crash)
    assert crash.error == "ConvergenceError"
    assert 0.05 < crash.time < 0.07
    assert abs(_num(row[4]) / _num(TABLES["4.12"].rows[0][4]) - 0.981) < 0.002


def _check_4_14(rows: Sequence[bm.Row]) -> None:
    """Table 4.14 cells that were computed: areas and CPU times."""
    printed = TABLES["4.14"].rows
    for ours, paper in zip(rows, printed, strict=True):
        dt = _num(ours[0])
        assert math.isclose(dt, _num(paper[0]), rel_tol=1e-6)
        if ours[1] is not None:
            # NOTES item 16: the paper's semi-implicit areas sit above ours (and above an independent
            # implementation's) by ~5.5·Δt, a first-order offset that vanishes with Δt (unresolved);
            # plus half a unit of the printed 7th digit.
            assert abs(_num(ours[1]) - _num(paper[1])) <= 1e-6 + 6.5 * dt
            assert 0.0 < _num(ours[2]) < _num(paper[2])
        # The higher-order column reproduces to the printed digits (rounding 5e-7; measured ≤ 4.5e-7).
        assert abs(_num(ours[4]) - _num(paper[4])) <= 6e-7
        # CPU: our core is 20-50× faster than the paper's machine; a factor 1 leaves room for a busy machine.
        assert 0.0 < _num(ours[5]) < _num(paper[5])
    semi = [_num(r[1]) for r in rows if r[1] is not None]
    higher = [_num(r[4]) for r in rows]
    # Semi-implicit: first order in Δt (successive differences halve); higher order: second (quarter).
    for a, b, c in zip(semi, semi[1:], semi[2:], strict=False):
        assert 1.8 < (b - a) / (c - b) < 2.2
    for a, b, c in zip(higher, higher[1:], higher[2:], strict=False):
        assert 3.7 < (a - b) / (b - c) < 4.2


def test_table_4_14_fast() -> None:
    """Table 4.14 without the four finest semi-implicit runs (~7 s)."""
    rows = bm.table_4_14(full=False)
    assert [r[1] is None for r in rows] == [i >= bm.SEMI_IMPLICIT_FAST_ROWS for i in range(7)]
    _check_4_14(rows)


@pytest.mark.slow
def test_table_4_14_full() -> None:
    """All of Table 4.14 (~2 minutes): the semi-implicit column converges to the higher-order gold value."""
    rows = bm.table_4_14()
    _check_4_14(rows)
    assert abs(_num(rows[-1][1]) - _num(rows[-1][4])) < 1.5e-6
    assert abs(_num(rows[-1][4]) - 3.7844844) < 1e-7


def test_format_table_shows_ours_beside_the_paper() -> None:
    """The printer puts paper, ours and the ratio side by side, one block per error (and its EOC)."""
    rows = bm.table_4_13(rows=range(2))
    text = bm.format_table("4.13", rows)
    lines = text.splitlines()
    assert lines[0].startswith("Table 4.13. Numerical area errors")
    assert "uniform_area_error | uniform_area_eoc" in lines
    row = next(line for line in lines if line.split()[:1] == ["20"])
    n, dt, paper, ours, ratio, paper_eoc, ours_eoc, eoc_ratio = row.split()
    assert (n, dt) == ("20", "5.000000e-02")
    assert (float(paper), float(paper_eoc)) == (2.085962e-3, 2.17195)
    assert math.isclose(float(ours), _num(rows[1][2]), rel_tol=1e-6)
    assert math.isclose(float(ratio), 1.0, abs_tol=1e-6)
    assert math.isclose(float(ours_eoc), _num(rows[1][3]), rel_tol=1e-7)
    assert math.isclose(float(eoc_ratio), 1.0, abs_tol=3e-6)


def test_reproduce_and_registry() -> None:
    """``reproduce`` prints one or all tables and refuses unknown names, listing the valid ones."""
    text = reproduce("balazovjech-mikula-2011", "4.13")
    assert text.startswith("Table 4.13.") and "9.400042e-03" in text
    assert PAPERS["balazovjech-mikula-2011"] is bm
    with pytest.raises(cf.InvalidParameterError, match="choose one of balazovjech-mikula-2011"):
        reproduce("no-such-paper")
    with pytest.raises(cf.InvalidParameterError, match=r"choose one of 4\.1, 4\.2, .*, 4\.14"):
        reproduce("balazovjech-mikula-2011", "5.1")


def test_import_curveflow_stays_light() -> None:
    """The paper modules are imported only when looked up."""
    code = (
        "import sys, curveflow, curveflow.papers as p; "
        "assert 'curveflow.papers.balazovjech_mikula_2011' not in sys.modules; "
        "p.PAPERS['balazovjech-mikula-2011']; "
        "assert 'curveflow.papers.balazovjech_mikula_2011' in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
