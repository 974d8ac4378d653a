"""Recomputes Tables 5.1-5.4 and Figures 5.1-5.4 of Mikula & Ševčovič (2005) with the public curveflow API.

Tables 5.1-5.3 follow the ellipse x = 2 cos z, y = sin z (n = 100, τ = 1e-3) to t = 2 without redistribution,
with AU and with LD redistribution, and list at the printed times the polygon length, the polygon area, the
isoperimetric ratio cut to 4 decimals and min r/max r with r = exp η (``shared/papers/NOTES.md``, second
part, items 2, 7, 8). Table 5.4 is the largest |A(t) − A(0)| over t ∈ [0, 0.96], A(0) the area of the
initial polygon and A(t) sampled at every step (item 10).

The paper solves every pentadiagonal system by Gauss–Seidel iterations stopped at TOL = 1e-10
(:data:`PAPER_SOLVER`). They stop short of the exact solution, and that bias is the size of the remaining
differences to the printed values (item 9): ``compute(number)`` iterates as the paper did (about 3.5
minutes for all four tables, 2.5 of them for the n = 160 row of Table 5.4); ``compute(number, full=False)``
solves the same systems exactly (:data:`DIRECT_SOLVER`, well under a second for all).

:data:`FIGURES` describes the runs of Figures 5.1-5.4 and the paper's times at which they are drawn;
:func:`write_figure` draws them (direct solves). The paper does not give the curves of Figures 5.2-5.4; they
are those of item 11.

>>> rows = compute("5.2", full=False)
>>> rows.solver, rows[-1][0], round(rows[-1][1], 6), TABLES["5.2"].rows[-1][1]
('direct', 2.0, 8.887212, 8.88752)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import curveflow as cf
from curveflow.papers._common import as_float, format_comparison, matching_row
from curveflow.papers.mikula_sevcovic_2005_data import TABLES

__all__ = [
    "AREA_ERROR_T",
    "DIRECT_SOLVER",
    "FIGURES",
    "PAPER_SOLVER",
    "TABLES",
    "Figure",
    "FigureRun",
    "Row",
    "Rows",
    "area_error",
    "as_number",
    "compute",
    "ellipse_run",
    "ellipse_table",
    "figure_solutions",
    "format_table",
    "redistribution",
    "state_at",
    "table_5_4",
    "table_redistribution",
    "truncate",
    "write_figure",
]

PAPER_SOLVER = cf.SurfaceDiffusion(solver="gauss-seidel", tol=1e-10)
"""The paper's Gauss–Seidel iterations, stopped once a sweep changes no unknown by more than TOL = 1e-10."""
DIRECT_SOLVER = cf.SurfaceDiffusion(solver="direct")
"""The exact banded solve of the same systems (NOTES item 9)."""
AREA_ERROR_T = 0.96
"""End of the time interval of Table 5.4."""

Row = tuple[float | int, ...]
"""One row of a table, in the column layout of the printed one."""


class Rows(list[Row]):
    """Our rows of one table and the solver of its runs (``"gauss-seidel"`` or ``"direct"``)."""

    def __init__(self, rows: Iterable[Row], solver: str) -> None:
        super().__init__(rows)
        self.solver = solver


def as_number(value: object) -> float:
    """A number of the printed tables (a cell or a setup value) as a float.

    >>> as_number(TABLES["5.4"].rows[0][0]), as_number(TABLES["5.1"].setup["tau"])
    (10.0, 0.001)
    """
    number = as_float(value)
    if number is None:
        raise TypeError(f"expected a number, got {value!r}")
    return number


def _mapping(value: object) -> Mapping[str, object]:
    if not isinstance(value, Mapping):
        raise TypeError(f"expected a mapping, got {value!r}")
    return value


def redistribution(weights: Mapping[str, float]) -> cf.Redistribution | None:
    """The tangential velocity of a weight set ``{eps1, kappa1, kappa2, eps2}``; ``None`` (α = 0) if all
    are zero.

    >>> redistribution({"eps1": 1.0, "kappa1": 2.0, "kappa2": 0.0, "eps2": 0.0})
    Redistribution(eps1=1.0, kappa1=2.0, kappa2=0.0, eps2=0.0)
    """
    if not any(weights.values()):
        return None
    return cf.Redistribution(**weights)


def table_redistribution(number: str, column: str | None = None) -> cf.Redistribution | None:
    """The redistribution of Table ``number``; Table 5.4 has one per column prefix (``"none"``, ``"au"``,
    ``"ld"``)."""
    value = TABLES[number].setup["redistribution"]
    if column is not None:
        value = _mapping(value)[column]
    return redistribution({name: as_number(weight) for name, weight in _mapping(value).items()})


def truncate(value: float, decimals: int = 4) -> float:
    """``value`` cut, not rounded, to ``decimals`` decimals: how the paper prints the isoperimetric ratio
    (NOTES item 7).

    >>> truncate(1.0005536), truncate(1.18921)
    (1.0005, 1.1892)
    """
    scale = 10.0**decimals
    return math.floor(value * scale) / scale


def _steps(t: float, dt: float) -> int:
    """The number of steps of size ``dt`` that reach ``t`` (which must be a multiple of ``dt``)."""
    steps = round(t / dt)
    if not math.isclose(steps * dt, t, rel_tol=1e-9, abs_tol=1e-15):
        raise ValueError(f"t = {t} is not a multiple of dt = {dt}")
    return steps


def _save_every(times: Iterable[float], dt: float) -> int:
    """The largest ``save_every`` that keeps the states at every one of ``times``."""
    return math.gcd(*(_steps(t, dt) for t in times if t > 0)) or 1


def state_at(sol: cf.Solution, t: float) -> int:
    """The index of the saved state at time ``t``."""
    hits = np.flatnonzero(np.isclose(sol.times, t, rtol=1e-9, atol=1e-12))
    if not len(hits):
        raise KeyError(f"no state saved at t = {t}")
    return int(hits[0])


def ellipse_run(number: str, solver: cf.SurfaceDiffusion = PAPER_SOLVER) -> cf.Solution:
    """The run of Table 5.1, 5.2 or 5.3, keeping the states at the printed times."""
    printed = TABLES[number]
    setup = printed.setup
    dt = as_number(setup["tau"])
    return cf.evolve(
        cf.shapes.ellipse(int(as_number(setup["n"])), as_number(setup["a"]), as_number(setup["b"])),
        solver,
        redistribution=table_redistribution(number),
        dt=dt,
        t_end=as_number(setup["t_end"]),
        save_every=_save_every((as_number(row[0]) for row in printed.rows), dt),
    )


def ellipse_table(number: str, solver: cf.SurfaceDiffusion = PAPER_SOLVER) -> list[Row]:
    """Table 5.1, 5.2 or 5.3: at each printed time the polygon length, the polygon area, the isoperimetric
    ratio (cut to 4 decimals) and min r/max r with r = exp η."""
    sol = ellipse_run(number, solver)
    rows: list[Row] = []
    for printed in TABLES[number].rows:
        t = as_number(printed[0])
        k = state_at(sol, t)
        iso = float(sol.isoperimetric_ratio[k])
        rows.append(
            (t, float(sol.length[k]), float(sol.polygon_area[k]), truncate(iso), float(sol.spacing_ratio[k]))
        )
    return rows


def area_error(
    n: int, dt: float, tangential: cf.Redistribution | None, solver: cf.SurfaceDiffusion = PAPER_SOLVER
) -> float:
    """Table 5.4's error: max over t ∈ [0, 0.96] of |A(t) − A(0)|, the polygon area at every step."""
    sol = cf.evolve(
        cf.shapes.ellipse(n, 2.0, 1.0),
        solver,
        redistribution=tangential,
        dt=dt,
        t_end=AREA_ERROR_T,
        save_every=1,
    )
    return float(np.max(np.abs(sol.polygon_area - sol.polygon_area[0])))


def table_5_4(rows: Sequence[int] | None = None, solver: cf.SurfaceDiffusion = PAPER_SOLVER) -> list[Row]:
    """Table 5.4: the area errors of the ellipse at the printed n and τ = 6.4/n², without, with AU (ε1 = 1,
    κ1 = 1) and with LD redistribution. ``rows`` picks printed rows by index (``None``: all)."""
    printed = TABLES["5.4"]
    out: list[Row] = []
    for index in range(len(printed.rows)) if rows is None else rows:
        n, dt = int(as_number(printed.rows[index][0])), as_number(printed.rows[index][1])
        errors = [
            area_error(n, dt, table_redistribution("5.4", prefix), solver) for prefix in ("none", "au", "ld")
        ]
        out.append((n, dt, *errors))
    return out


def compute(number: str, *, full: bool = True) -> Rows:
    """Every row of Table ``number``: with the paper's Gauss–Seidel iterations, or with ``full=False`` the
    direct solve (seconds instead of minutes)."""
    solver = PAPER_SOLVER if full else DIRECT_SOLVER
    rows = table_5_4(solver=solver) if number == "5.4" else ellipse_table(number, solver)
    return Rows(rows, solver.solver)


def _is_key(column: str) -> bool:
    return column in ("time", "n", "tau")


_FORMATS = {
    "length": ".6f",
    "area": ".6f",
    "isoperimetric_ratio": ".4f",
    "min_r_over_max_r": ".4g",
}
"""Length and area with the paper's 6 decimals, min r/max r with 4 significant digits (the paper prints 2
decimals)."""


def _format_cell(value: object, column: str) -> str:
    """Keys as printed, length and area with 6 decimals, the isoperimetric ratio with 4, errors with 6
    significant digits."""
    if value is None:
        return ""
    if isinstance(value, float):
        return format(value, _FORMATS.get(column, ".6g"))
    return str(value)


_SOLVER_LINES = {
    "gauss-seidel": "Ours: Gauss–Seidel iterations stopped at TOL = 1e-10, as in the paper.",
    "direct": (
        "Ours: direct solves (full=False / --fast); the paper's Gauss–Seidel iterations stop short of them "
        "(NOTES item 9)."
    ),
}


def _ellipse_footer(number: str, rows: Sequence[Row]) -> list[str]:
    """The largest |ours − paper| of each column over the printed times, and where it is."""
    printed = TABLES[number]
    lines = ["", "Largest |ours − paper| over the printed times:"]
    for c, column in enumerate(printed.columns[1:], start=1):
        gap, t = max(
            (abs(float(ours[c]) - as_number(matching_row(printed, ours)[c])), float(ours[0])) for ours in rows
        )
        where = f"at t = {t:g}" if gap > 0 else "(equal at every printed time)"
        lines.append(f"  {column:<20} {gap:.2e} {where}")
    return lines


def _eoc_footer(rows: Sequence[Row]) -> list[str]:
    """The EOC of each column from each row to the next (the paper prints none) and the factor none/AU."""
    printed = TABLES["5.4"]
    papers = [matching_row(printed, row) for row in rows]
    lines = ["", "EOC = log2(error(n/2) / error(n)), and none/AU, ours (paper):"]
    header = (
        ["n".rjust(6)]
        + [c.removesuffix("_area_error").rjust(18) for c in printed.columns[2:]]
        + ["none/AU".rjust(18)]
    )
    lines.append("  ".join(header))
    for i, (ours, paper) in enumerate(zip(rows, papers, strict=True)):
        cells = [str(ours[0]).rjust(6)]
        for c in range(2, len(printed.columns)):
            if i == 0:
                cells.append("".rjust(18))
                continue
            mine = cf.diagnostics.eoc(float(rows[i - 1][c]), float(ours[c]))
            theirs = cf.diagnostics.eoc(as_number(papers[i - 1][c]), as_number(paper[c]))
            cells.append(f"{mine:.2f} ({theirs:.2f})".rjust(18))
        factor = f"{float(ours[2]) / float(ours[3]):.1f} ({as_number(paper[2]) / as_number(paper[3]):.1f})"
        cells.append(factor.rjust(18))
        lines.append("  ".join(cells))
    return lines


def format_table(number: str, ours_rows: Sequence[Row]) -> str:
    """Our rows of Table ``number`` beside the printed ones, one block per column with the paper's value,
    ours and the ratio ours/paper; then the largest differences (Tables 5.1-5.3) or the EOCs (Table 5.4)."""
    caption, rest = format_comparison(
        TABLES[number], ours_rows, is_key=_is_key, format_cell=_format_cell
    ).split("\n", 1)
    lines = [caption]
    if isinstance(ours_rows, Rows):
        lines.append(_SOLVER_LINES[ours_rows.solver])
    lines.append(rest)
    lines += _eoc_footer(ours_rows) if number == "5.4" else _ellipse_footer(number, ours_rows)
    return "\n".join(lines)


@dataclass(frozen=True)
class FigureRun:
    """One evolution of a figure (n = 100, direct solves) and the paper's times at which it is drawn."""

    label: str
    """What distinguishes the run (the panel titles of Figure 5.1)."""
    shape: str
    """A built-in shape (``curveflow shapes``)."""
    redistribution: cf.Redistribution | None
    dt: float
    times: tuple[float, ...]
    """One panel each, the curve at that time."""
    final: float
    """The last panel: the initial curve and the curve at this time."""
    params: Mapping[str, float] = field(default_factory=dict)
    """The shape's parameters."""
    n: int = 100

    def curve(self) -> cf.Curve:
        """The initial curve."""
        return cf.shapes.by_name(self.shape, self.n, **self.params)

    def evolve(self, solver: cf.SurfaceDiffusion = DIRECT_SOLVER) -> cf.Solution:
        """Runs it to :attr:`final`, keeping the states at every time the figure shows."""
        return cf.evolve(
            self.curve(),
            solver,
            redistribution=self.redistribution,
            dt=self.dt,
            t_end=self.final,
            save_every=_save_every((*self.times, self.final), self.dt),
        )


@dataclass(frozen=True)
class Figure:
    """A figure of the paper: its caption, its runs and what we chose where the paper says nothing."""

    number: str
    caption: str
    """The paper's caption."""
    title: str
    """Our title over the panels: the curve and the settings."""
    runs: tuple[FigureRun, ...]
    note: str
    columns: int = 3


_AU_FIGURES = cf.Redistribution(eps1=1.0, kappa1=1.0, kappa2=1.0)
"""ε1 = 1, κ1 = κ2 = 1, ε2 = 0: the AU redistribution of Figures 5.2-5.4."""

FIGURES: dict[str, Figure] = {
    "5.1": Figure(
        number="5.1",
        caption=(
            "Initial ellipse and the representing gridpoints together with circular asymptotical shapes and "
            "their discrete representations without (left) and with (right) tangential redistributions."
        ),
        title="Figure 5.1: the ellipse of Tables 5.1 and 5.2 (n = 100, τ = 1e-3) at t = 0 and t = 2",
        runs=(
            FigureRun("without redistribution (Table 5.1)", "ellipse", None, 1e-3, (), 2.0),
            FigureRun(
                "AU, ε1 = 1, κ1 = 2 (Table 5.2)",
                "ellipse",
                table_redistribution("5.2"),
                1e-3,
                (),
                2.0,
            ),
        ),
        note=(
            "The paper gives no time for the 'asymptotical shapes'; t = 2 is the end of Tables 5.1 and 5.2, "
            "whose runs these are."
        ),
        columns=2,
    ),
    "5.2": Figure(
        number="5.2",
        caption=(
            "Evolution of the highly nonconvex curve plotted in time steps t = 0, 0.002, 0.004, 0.015, "
            "0.060, and the last plot shows the initial curve and the asymptotical shape at time t = 0.170."
        ),
        title=(
            "Figure 5.2: the nonconvex curve (4.15) of Balažovjech & Mikula, n = 100, AU ε1 = 1, "
            "κ1 = κ2 = 1, τ = 1e-6"
        ),
        runs=(FigureRun("AU", "nonconvex", _AU_FIGURES, 1e-6, (0.0, 0.002, 0.004, 0.015, 0.06), 0.17),),
        note=(
            "The curve is not given; the nonconvex curve (4.15) of Balažovjech & Mikula (NOTES item 11). "
            "Without redistribution the run breaks down in its first step at this τ, as the paper says."
        ),
    ),
    "5.3": Figure(
        number="5.3",
        caption=(
            "Evolution of the quatrefoil plotted in time steps t = 0, 0.01, 0.03, 0.05, 0.08, and the last "
            "plot shows the initial curve and the asymptotical shape at time t = 0.34. Since the index of "
            "quatrefoil curve is 3, it is asymptotically winding on 3-circle."
        ),
        title=(
            r"Figure 5.3: the quatrefoil $(e^{3iz} + e^{-iz})/2$, n = 100, AU ε1 = 1, κ1 = κ2 = 1, "
            "τ = 1e-5"
        ),
        runs=(FigureRun("AU", "quatrefoil", _AU_FIGURES, 1e-5, (0.0, 0.01, 0.03, 0.05, 0.08), 0.34),),
        note="The curve is not given; the four-leaf rose of rotation index 3 (NOTES item 11).",
    ),
    "5.4": Figure(
        number="5.4",
        caption=(
            "Evolution of the Lissajous curve plotted in time steps t = 0, 0.01, 0.06, 0.24, 0.60, and the "
            "last plot shows initial curve and the curve at time t = 0.66 just before shrinking. The "
            "Lissajous curve is shrinking to a point due to conservation of the zero enclosed area."
        ),
        title="Figure 5.4: the figure-eight 1.35·(cos z, sin 2z), n = 100, AU ε1 = 1, κ1 = κ2 = 1, τ = 1e-5",
        runs=(
            FigureRun(
                "AU",
                "figure_eight",
                _AU_FIGURES,
                1e-5,
                (0.0, 0.01, 0.06, 0.24, 0.6),
                0.66,
                params={"scale": 1.35},
            ),
        ),
        note=(
            "The curve is not given; the Lissajous figure-eight s·(cos z, sin 2z) with s = 1.35, which "
            "shrinks to a point at t ≈ 0.70, matching the paper's times (NOTES item 11)."
        ),
    ),
}
"""The figures by number."""


def figure_solutions(number: str) -> list[cf.Solution]:
    """The runs of Figure ``number``, one solution each (direct solves)."""
    return [run.evolve() for run in FIGURES[number].runs]


def write_figure(number: str, folder: str | Path) -> Path:
    """Draws Figure ``number`` into ``folder/figure-NUMBER.png``: a panel for each of the paper's times, and
    one with the initial curve and the last one (both panels of Figure 5.1 are of that kind)."""
    from curveflow.plot import write_panels

    figure = FIGURES[number]
    panels = []
    for run, sol in zip(figure.runs, figure_solutions(number), strict=True):
        prefix = f"{run.label}\n" if len(figure.runs) > 1 else ""
        for t in run.times:
            panels.append((f"{prefix}t = {t:g}", [(sol.curves[state_at(sol, t)], "")]))
        last = sol.curves[state_at(sol, run.final)]
        panels.append(
            (f"{prefix}t = 0 and t = {run.final:g}", [(sol.curves[0], "t = 0"), (last, f"t = {run.final:g}")])
        )
    path = Path(folder) / f"figure-{number}.png"
    try:
        return write_panels(panels, path, columns=figure.columns, title=figure.title)
    except OSError as err:
        raise cf.OutputError([(path, err.strerror or str(err))], []) from None
