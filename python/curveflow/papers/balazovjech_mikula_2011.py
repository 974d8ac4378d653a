"""Recomputes Tables 4.1-4.14 of Balažovjech & Mikula (2011) with the public curveflow API.

Every ``table_4_*`` function describes one table's runs and returns its rows in the column layout of the
printed table (:data:`~curveflow.papers.balazovjech_mikula_2011_data.TABLES`): the key columns (``n``,
``dt``) as the run used them, the error columns recomputed, the EOC columns (4.9) from the row above.
``rows`` picks printed rows by index (``None``: all of them); an EOC needs the row above it, and is ``None``
where that row was not computed or did not give a number.

The setups follow ``shared/papers/NOTES.md``: iterations stopped at ``TOL = 1e-8`` starting from the previous
state (item 7), norm weights from the step's last linear system (item 8), the two amplitudes of the
nonuniform circle (item 9), the reference areas of item 11, wrapped angle errors (item 12) and the inferred
run parameters of items 13-16. A run that breaks down (raises :class:`curveflow.BreakdownError`) gives a
:class:`Crash` in every cell it would have filled, but for an explicit run whose nodes crossed: the paper's
code had no such check and printed the errors at T of the run gone unstable (Tables 4.1/4.2, n = 160), so that
run is redone with ``crossing="ignore"`` and its cells are :class:`Unstable` numbers.

>>> rows = table_4_13(rows=[0])
>>> rows[0][:2], round(rows[0][2] / 9.400042e-3, 5)
((10, 0.1), 1.0)
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

import curveflow as cf
from curveflow.papers._common import as_float, format_comparison
from curveflow.papers.balazovjech_mikula_2011_data import TABLES

__all__ = [
    "AREA_AMPLITUDE",
    "MAX_ITER",
    "RADIUS_AMPLITUDE",
    "SEMI_IMPLICIT_FAST_ROWS",
    "SHRINKING_T",
    "TABLES",
    "TABLE_4_14_N",
    "TABLE_4_14_T",
    "TABLE_FUNCTIONS",
    "TOL",
    "Cell",
    "Crash",
    "NodalError",
    "Row",
    "Run",
    "Unstable",
    "angle_error",
    "area_norm",
    "compute",
    "ellipse_radius_error",
    "expanding_area",
    "final_area",
    "format_table",
    "nodal_norms",
    "node_angles",
    "radius_error",
    "shrinking_area_discrete",
    "shrinking_area_exact",
    "shrinking_radius",
    "table_4_1",
    "table_4_2",
    "table_4_3",
    "table_4_4",
    "table_4_5",
    "table_4_6",
    "table_4_7",
    "table_4_8",
    "table_4_9",
    "table_4_10",
    "table_4_11",
    "table_4_12",
    "table_4_13",
    "table_4_14",
    "unit_circle",
    "x_error",
]

FloatArray = npt.NDArray[np.float64]

TOL = 1e-8
"""Stopping tolerance of the semi-implicit iterations in every table (NOTES item 7)."""
MAX_ITER = 10_000
"""Cap on the linear solves of one step. The paper has none: without redistribution the nonconvex curve of
Table 4.12 needs up to ~320 solves a step at n = 100, and its n = 50 run only fails (at t ~ 0.06, as the
paper's "crash") when the iterations are let run."""
_FINAL_ONLY = 1_000_000_000
"""``save_every`` that keeps only the initial and the last state."""
SEMI_IMPLICIT_FAST_ROWS = 3
"""Table 4.14: the semi-implicit rows computed when ``full=False`` (the finer four take 0.05-0.4 million
steps of n = 3200 each)."""


@dataclass(frozen=True)
class Crash:
    """A run that raised :class:`curveflow.BreakdownError`: the paper's "crash" (Table 4.12) or a blow-up."""

    time: float
    """Time of the last good state."""
    step: int
    """The step that failed."""
    error: str = field(compare=False)
    """The exception's class name."""

    def __str__(self) -> str:
        return f"crash t={self.time:.4g}"


class Unstable(float):
    """An error of a run that went unstable and was computed on past its crossed nodes, as the paper did
    (Tables 4.1/4.2, n = 160). A number like any other (EOCs and ratios use it), printed as unstable: its
    value depends on how round-off seeded the blow-up, so only its order of magnitude means anything."""

    def __str__(self) -> str:
        return f"{float(self):.4e} unstable"

    def __repr__(self) -> str:
        return f"Unstable({float(self)!r})"


Cell = float | int | Crash | None
Row = tuple[Cell, ...]
NodalError = Callable[[cf.StepInfo], FloatArray]
"""The error of every node at one time level, from the step's state."""


@dataclass(frozen=True)
class Run:
    """One evolution of the paper: the curve, the flow and how it is discretised."""

    curve: cf.Curve
    scheme: str
    dt: float
    t_end: float
    eps: float = 1.0
    force: float = 0.0
    redistribution: cf.Redistribution | cf.TangentialVelocity | None = None
    tol: float = TOL
    crossing: str = "raise"

    def evolve(
        self, callback: Callable[[cf.StepInfo], object] | None = None, save_every: int = 1
    ) -> cf.Solution:
        """Runs it with the paper's iteration (the previous state as first guess, stopped at ``tol``).
        The runs without redistribution end with the degenerate grids the paper shows them to
        (Table 4.12: 2.2e-8 at T), so the :class:`~curveflow.DegenerateGridWarning` is not shown."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cf.DegenerateGridWarning)
            return self._evolve(callback, save_every)

    def _evolve(self, callback: Callable[[cf.StepInfo], object] | None, save_every: int) -> cf.Solution:
        return cf.evolve(
            self.curve,
            cf.CurvatureFlow(eps=self.eps, force=self.force),
            scheme=self.scheme,
            redistribution=self.redistribution,
            dt=self.dt,
            t_end=self.t_end,
            save_every=save_every,
            tol=self.tol,
            max_iter=MAX_ITER,
            initial_guess="previous",
            crossing=self.crossing,
            callback=callback,
        )


def _crash(err: cf.BreakdownError) -> Crash:
    return Crash(time=float(err.time or 0.0), step=int(err.step or 0), error=type(err).__name__)


def _cells(run: Run, count: int, compute: Callable[[Run], list[float]]) -> list[float | Crash]:
    """``compute(run)``, or a :class:`Crash` in each of its ``count`` cells where the run breaks down. An
    explicit run whose nodes crossed is computed on through the crossing (the paper's code did not check)
    and its cells are :class:`Unstable`."""
    try:
        return list(compute(run))
    except cf.NodesCrossedError as err:
        if run.scheme != "explicit":
            return [_crash(err)] * count
        crossed = err
    except cf.BreakdownError as err:
        return [_crash(err)] * count
    try:
        return [Unstable(value) for value in compute(replace(run, crossing="ignore"))]
    except cf.BreakdownError:
        return [_crash(crossed)] * count


def nodal_norms(run: Run, errors: Sequence[NodalError]) -> list[float | Crash]:
    """Norms (4.5), (4.12), (4.13) of several nodal errors of one run, summed over m = 1..M with the weights
    ``(h_i + h_{i+1})/2`` of each step's last linear system (NOTES item 8)."""

    def compute(run: Run) -> list[float]:
        levels: list[list[FloatArray]] = [[] for _ in errors]
        lengths: list[FloatArray] = []

        def record(info: cf.StepInfo) -> None:
            lengths.append(np.array(info.system_lengths))
            for level, error in zip(levels, errors, strict=True):
                level.append(error(info))

        run.evolve(callback=record, save_every=_FINAL_ONLY)
        return [
            cf.diagnostics.nodal_error_norm(np.array(level), np.array(lengths), run.dt) for level in levels
        ]

    return _cells(run, len(errors), compute)


def area_norm(run: Run, reference: Callable[[FloatArray, float], FloatArray]) -> float | Crash:
    """Norm (4.6) of the fourth-order area (4.7) against ``reference(t, A0)``, A0 the fourth-order area of
    the discrete initial curve, summed over m = 1..M."""

    def compute(run: Run) -> list[float]:
        sol = run.evolve()
        errors = sol.area[1:] - reference(sol.times[1:], float(sol.area[0]))
        return [cf.diagnostics.scalar_error_norm(errors, run.dt)]

    (cell,) = _cells(run, 1, compute)
    return cell


def radius_error(exact: Callable[[float], float]) -> NodalError:
    """``|r_i| − R(t)``."""
    return lambda info: np.hypot(info.x, info.y) - exact(info.time)


def ellipse_radius_error(a: float, b: float) -> NodalError:
    """``sqrt(x²/a² + y²/b²) − 1`` (Table 4.11)."""
    return lambda info: np.sqrt((info.x / a) ** 2 + (info.y / b) ** 2) - 1.0


def _wrap(angle: FloatArray) -> FloatArray:
    """To (−π, π]."""
    return np.asarray(np.pi - np.mod(np.pi - angle, 2.0 * np.pi))


def angle_error(phi0: FloatArray, alpha: float) -> NodalError:
    """``atan2(y, x) − (φ_i(0) + αt)`` wrapped to (−π, π] (NOTES item 12)."""
    return lambda info: _wrap(np.arctan2(info.y, info.x) - (phi0 + alpha * info.time))


def x_error(phi0: FloatArray, alpha: float) -> NodalError:
    """``x_i − cos(φ_i(0) + αt)`` (4.13)."""
    return lambda info: info.x - np.cos(phi0 + alpha * info.time)


def shrinking_radius(t: float) -> float:
    """Radius (4.3) of the unit circle shrinking by curvature."""
    return math.sqrt(1.0 - 2.0 * t)


def shrinking_area_discrete(t: FloatArray, a0: float) -> FloatArray:
    """(4.4) from the discrete initial area: ``A0 − 2πt`` (NOTES item 11)."""
    return a0 - 2.0 * np.pi * t


def shrinking_area_exact(t: FloatArray, a0: float) -> FloatArray:
    """The exact area ``π − 2πt`` of the shrinking unit circle (Table 4.7, NOTES item 11)."""
    del a0
    return np.pi - 2.0 * np.pi * t


def expanding_area(t: FloatArray, a0: float) -> FloatArray:
    """``π(1 + ft)²`` with f = 1 (Table 4.13, NOTES items 11 and 15)."""
    del a0
    return np.pi * (1.0 + t) ** 2


def node_angles(n: int, amplitude: float = 0.0) -> FloatArray:
    """Parameter angles ``z + amplitude·sin 2z`` of the nodes of (4.1)/(4.2), ``z = 2πj/n``."""
    z = 2.0 * np.pi * np.arange(n) / n
    return np.asarray(z + amplitude * np.sin(2.0 * z))


def unit_circle(n: int, amplitude: float | None) -> cf.Curve:
    """(4.1) for ``amplitude=None``, else (4.2) with that amplitude (NOTES item 9)."""
    if amplitude is None:
        return cf.shapes.circle(n)
    return cf.shapes.nonuniform_circle(n, amplitude=amplitude)


RADIUS_AMPLITUDE = 0.2
"""Amplitude of (4.2) in the radius, angle and x-coordinate tests (NOTES item 9)."""
AREA_AMPLITUDE = 0.125
"""Amplitude of (4.2) in the area tests, as printed (NOTES item 9)."""
SHRINKING_T = 0.1
"""T of the shrinking circle, Tables 4.1-4.7."""


def _is_key(column: str) -> bool:
    return column in ("n", "dt") or column.endswith("_dt")


def _rows(
    number: str,
    rows: Sequence[int] | None,
    cells: Callable[[int, tuple[object, ...]], Mapping[str, Cell]],
) -> list[Row]:
    """Assembles the selected rows of a table: ``cells(index, printed_row)`` gives the recomputed columns by
    name, key columns it leaves out are copied from the printed row, EOC columns come from the row above."""
    printed = TABLES[number]
    indices = range(len(printed.rows)) if rows is None else rows
    out: list[Row] = []
    previous: dict[int, Row] = {}
    for index in indices:
        ours = cells(index, printed.rows[index])
        row: list[Cell] = []
        for c, column in enumerate(printed.columns):
            if column in ours:
                row.append(ours[column])
            elif column.endswith("_eoc"):
                above = previous.get(index - 1)
                coarse = as_float(above[c - 1]) if above is not None else None
                fine = as_float(row[c - 1])
                row.append(None if coarse is None or fine is None else cf.diagnostics.eoc(coarse, fine))
            elif _is_key(column):
                key = printed.rows[index][c]
                assert isinstance(key, (int, float))
                row.append(key)
            else:
                raise KeyError(f"Table {number}: no value for column {column!r}")
        previous[index] = tuple(row)
        out.append(tuple(row))
    return out


def _n_dt(row: tuple[object, ...]) -> tuple[int, float]:
    n, dt = row[0], row[1]
    assert isinstance(n, int) and isinstance(dt, float)
    return n, dt


def _circle_radius_table(number: str, scheme: str, rows: Sequence[int] | None) -> list[Row]:
    """Tables 4.1, 4.3, 4.5: radius error (4.5) of the shrinking unit circle, uniform and nonuniform."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        out: dict[str, Cell] = {}
        for prefix, amplitude in (("uniform", None), ("nonuniform", RADIUS_AMPLITUDE)):
            run = Run(unit_circle(n, amplitude), scheme, dt, SHRINKING_T)
            (out[f"{prefix}_radius_error"],) = nodal_norms(run, [radius_error(shrinking_radius)])
        return out

    return _rows(number, rows, cells)


def _circle_area_table(number: str, scheme: str, rows: Sequence[int] | None) -> list[Row]:
    """Tables 4.2, 4.4, 4.6: area error (4.6) of the shrinking unit circle against ``A0 − 2πt``."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        return {
            f"{prefix}_area_error": area_norm(
                Run(unit_circle(n, amplitude), scheme, dt, SHRINKING_T), shrinking_area_discrete
            )
            for prefix, amplitude in (("uniform", None), ("nonuniform", AREA_AMPLITUDE))
        }

    return _rows(number, rows, cells)


def table_4_1(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.1: explicit scheme, radius error of the shrinking circle (n = 160 goes unstable: computed on
    through the crossed nodes, :class:`Unstable`)."""
    return _circle_radius_table("4.1", "explicit", rows)


def table_4_2(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.2: explicit scheme, area error of the shrinking circle (n = 160 goes unstable: computed on
    through the crossed nodes, :class:`Unstable`)."""
    return _circle_area_table("4.2", "explicit", rows)


def table_4_3(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.3: semi-implicit scheme, radius error of the shrinking circle."""
    return _circle_radius_table("4.3", "semi-implicit", rows)


def table_4_4(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.4: semi-implicit scheme, area error of the shrinking circle."""
    return _circle_area_table("4.4", "semi-implicit", rows)


def table_4_5(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.5: fully implicit scheme, radius error of the shrinking circle."""
    return _circle_radius_table("4.5", "fully-implicit", rows)


def table_4_6(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.6: fully implicit scheme, area error of the shrinking circle."""
    return _circle_area_table("4.6", "fully-implicit", rows)


def table_4_7(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.7: higher-order scheme, radius errors (uniform, nonuniform 0.2) and the area error
    (nonuniform 0.125) against the exact ``π − 2πt``."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        radius = [radius_error(shrinking_radius)]
        return {
            "uniform_radius_error": nodal_norms(
                Run(unit_circle(n, None), "higher-order", dt, SHRINKING_T), radius
            )[0],
            "nonuniform_radius_error": nodal_norms(
                Run(unit_circle(n, RADIUS_AMPLITUDE), "higher-order", dt, SHRINKING_T), radius
            )[0],
            "nonuniform_area_error": area_norm(
                Run(unit_circle(n, AREA_AMPLITUDE), "higher-order", dt, SHRINKING_T), shrinking_area_exact
            ),
        }

    return _rows("4.7", rows, cells)


def _rotation_table(number: str, amplitude: float | None, rows: Sequence[int] | None) -> list[Row]:
    """Tables 4.8, 4.9: the unit circle moved along itself by α = 1 for T = 1 (4.10), errors in radius,
    angle and x coordinate from one run."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        phi0 = node_angles(n, amplitude or 0.0)
        run = Run(
            unit_circle(n, amplitude),
            "higher-order",
            dt,
            1.0,
            eps=0.0,
            redistribution=cf.TangentialVelocity(1.0),
        )
        norms = nodal_norms(run, [radius_error(lambda _: 1.0), angle_error(phi0, 1.0), x_error(phi0, 1.0)])
        return dict(zip(("radius_error", "angle_error", "x_error"), norms, strict=True))

    return _rows(number, rows, cells)


def table_4_8(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.8: constant tangential velocity on the uniform circle (radius error at round-off)."""
    return _rotation_table("4.8", None, rows)


def table_4_9(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.9: constant tangential velocity on the nonuniform circle (amplitude 0.2)."""
    return _rotation_table("4.9", RADIUS_AMPLITUDE, rows)


def table_4_10(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.10: α_i = sin(2πi/n) fixed per node on the unit circle, T = 0.2 (NOTES item 13)."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        out: dict[str, Cell] = {}
        for prefix, amplitude in (("uniform", None), ("nonuniform", RADIUS_AMPLITUDE)):
            run = Run(
                unit_circle(n, amplitude),
                "higher-order",
                dt,
                0.2,
                eps=0.0,
                redistribution=cf.TangentialVelocity(np.sin),
            )
            (out[f"{prefix}_radius_error"],) = nodal_norms(run, [radius_error(lambda _: 1.0)])
        return out

    return _rows("4.10", rows, cells)


def table_4_11(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.11: the ellipse (4.14) moved along itself by α = 1 and α_i = sin(2πi/n), T = 1; error in
    ``sqrt(x²/4 + y²)`` against 1 (NOTES item 13)."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        out: dict[str, Cell] = {}
        for prefix, alpha in (
            ("uniform_velocity", cf.TangentialVelocity(1.0)),
            ("nonuniform_velocity", cf.TangentialVelocity(np.sin)),
        ):
            run = Run(cf.shapes.ellipse(n, 2.0, 1.0), "higher-order", dt, 1.0, eps=0.0, redistribution=alpha)
            (out[f"{prefix}_radius_error"],) = nodal_norms(run, [ellipse_radius_error(2.0, 1.0)])
        return out

    return _rows("4.11", rows, cells)


def table_4_12(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.12: the nonconvex curve (4.15) shrinking by curvature to T = 0.3 (NOTES item 14), without and
    with the redistribution (2.2), ω = 10; area error against ``A0 − 2πt``. The n = 50 run without
    redistribution gives a :class:`Crash`."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        return {
            f"{prefix}_area_error": area_norm(
                Run(cf.shapes.nonconvex(n), "higher-order", dt, 0.3, redistribution=red),
                shrinking_area_discrete,
            )
            for prefix, red in (
                ("without_redistribution", None),
                ("with_redistribution", cf.Redistribution(omega=10.0)),
            )
        }

    return _rows("4.12", rows, cells)


def table_4_13(rows: Sequence[int] | None = None) -> list[Row]:
    """Table 4.13: the unit circle expanding by the force f = 1 alone (4.16) to T = 0.1; area error
    against ``π(1 + t)²`` (NOTES item 15)."""

    def cells(_: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        n, dt = _n_dt(printed)
        return {
            f"{prefix}_area_error": area_norm(
                Run(unit_circle(n, amplitude), "higher-order", dt, 0.1, eps=0.0, force=1.0), expanding_area
            )
            for prefix, amplitude in (("uniform", None), ("nonuniform", AREA_AMPLITUDE))
        }

    return _rows("4.13", rows, cells)


def final_area(run: Run) -> tuple[float, float]:
    """The fourth-order area at ``t_end`` and the CPU seconds of the run."""
    start = time.process_time()
    sol = run.evolve(save_every=_FINAL_ONLY)
    return float(sol.area[-1]), time.process_time() - start


TABLE_4_14_N = 3200
TABLE_4_14_T = 0.02


def table_4_14(rows: Sequence[int] | None = None, *, full: bool = True) -> list[Row]:
    """Table 4.14: the nonconvex curve (4.15) at n = 3200 with f = 10, ε = 1, ω = 1 to T = 0.02 (NOTES item
    16); the area at T and our CPU seconds, semi-implicit at exact halvings of Δt = 3.125e-6 and
    higher-order at the printed Δt. ``full=False`` leaves the semi-implicit area and CPU of all but the
    first :data:`SEMI_IMPLICIT_FAST_ROWS` rows ``None``."""
    curve = cf.shapes.nonconvex(TABLE_4_14_N)
    redistribution = cf.Redistribution(omega=1.0)

    def cells(index: int, printed: tuple[object, ...]) -> dict[str, Cell]:
        out: dict[str, Cell] = {}
        higher_order_dt = as_float(printed[3])
        assert higher_order_dt is not None
        dts = {"semi_implicit": 3.125e-6 / 2**index, "higher_order": higher_order_dt}
        for prefix, dt in dts.items():
            out[f"{prefix}_dt"] = dt
            if prefix == "semi_implicit" and not full and index >= SEMI_IMPLICIT_FAST_ROWS:
                out[f"{prefix}_area"] = out[f"{prefix}_cpu_s"] = None
                continue
            run = Run(
                curve, prefix.replace("_", "-"), dt, TABLE_4_14_T, force=10.0, redistribution=redistribution
            )
            out[f"{prefix}_area"], out[f"{prefix}_cpu_s"] = final_area(run)
        return out

    return _rows("4.14", rows, cells)


TABLE_FUNCTIONS: dict[str, Callable[..., list[Row]]] = {
    "4.1": table_4_1,
    "4.2": table_4_2,
    "4.3": table_4_3,
    "4.4": table_4_4,
    "4.5": table_4_5,
    "4.6": table_4_6,
    "4.7": table_4_7,
    "4.8": table_4_8,
    "4.9": table_4_9,
    "4.10": table_4_10,
    "4.11": table_4_11,
    "4.12": table_4_12,
    "4.13": table_4_13,
    "4.14": table_4_14,
}
"""The recomputation of each table, by its number."""


def compute(number: str, *, full: bool = True) -> list[Row]:
    """Every row of Table ``number`` (``full=False`` skips the expensive rows of Table 4.14)."""
    if number == "4.14":
        return table_4_14(full=full)
    return TABLE_FUNCTIONS[number]()


def _format_cell(value: object, column: str) -> str:
    """EOCs and areas with 8 significant digits, errors, times and steps as 7-digit mantissas."""
    if value is None:
        return ""
    if isinstance(value, Unstable):
        return str(value)
    if isinstance(value, float):
        return f"{value:.8g}" if column.endswith(("_eoc", "_area")) else f"{value:.6e}"
    return str(value)


def format_table(number: str, ours_rows: Sequence[Row]) -> str:
    """Our rows of Table ``number`` beside the printed ones: one block per value column (an error and the
    EOC beside it share a block), each with the paper's value, ours and the ratio ours/paper."""
    return format_comparison(TABLES[number], ours_rows, is_key=_is_key, format_cell=_format_cell)
