"""What a run returns."""

from __future__ import annotations

import copy
import enum
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._checks import read_only
from curveflow.curve import Curve

__all__ = ["Solution", "Stats", "StepInfo", "StopReason"]

FloatArray = npt.NDArray[np.float64]


class StopReason(enum.StrEnum):
    """Why a run ended without an error; compares equal to its name (``"t_end"``…)."""

    T_END = "t_end"
    """The final time was reached."""
    COLLAPSED = "collapsed"
    """The curve shrank to a point."""
    CALLBACK = "callback"
    """The callback asked to stop."""
    STATIONARY = "stationary"
    """The curves stopped moving: the run's stopping rule (``evolve(stationary=...)``,
    :class:`curveflow.StationaryStop`, as :func:`curveflow.segment` stops its runs)."""


REJECTION_REASONS = ("error", "convergence", "condition", "crossing", "degenerate", "collapse", "other")
"""Why an adaptive run rejects a step attempt (:attr:`Stats.rejected`), in the core's order."""


@dataclass(frozen=True)
class Stats:
    """Counters over all steps of a run (saved or not)."""

    steps: int
    solves: int
    condition_violations: int
    halvings: int
    sweeps: int
    """Gauss–Seidel sweeps over all systems (surface diffusion with ``solver="gauss-seidel"``)."""
    step_solves: npt.NDArray[np.uint32] = field(repr=False)
    """Linear solves of every step, in order, read-only (the generated ``==`` and ``hash`` would
    fail on the array: ``__eq__`` compares it with ``np.array_equal``, ``__hash__`` leaves it out)."""
    rejected: Mapping[str, int] = field(default_factory=dict, repr=False)
    """An adaptive run's rejected step attempts by reason: ``"error"`` (the estimate above the
    tolerance), ``"convergence"`` (iterations that did not converge), ``"condition"`` (the
    diagonal-dominance condition under ``condition="halve"``), ``"crossing"`` (nodes crossed),
    ``"degenerate"`` (the grid degenerated), ``"collapse"`` (a step shortened to locate the
    collapse), ``"other"`` (a singular system, a non-finite state, a region's step that moved a
    node further than its contact search follows); empty for fixed steps."""
    step_sizes: FloatArray = field(default_factory=lambda: np.empty(0), repr=False)
    """An adaptive run's accepted step sizes, in order, read-only (empty for fixed steps)."""

    @classmethod
    def from_raw(cls, raw: Mapping[str, Any]) -> Stats:
        """The counters of the core's solution dict (a run of one curve's or a region's)."""
        return cls(
            steps=raw["steps"],
            solves=raw["total_solves"],
            condition_violations=raw["condition_violations"],
            halvings=raw["halvings"],
            sweeps=raw["sweeps"],
            step_solves=raw["step_solves"],
            rejected={k: v for k, v in raw.get("rejected", {}).items() if v},
            step_sizes=raw.get("step_sizes", np.empty(0)),
        )

    def __post_init__(self) -> None:
        object.__setattr__(self, "step_solves", read_only(np.asarray(self.step_solves)))
        object.__setattr__(self, "step_sizes", read_only(np.asarray(self.step_sizes, dtype=np.float64)))
        object.__setattr__(self, "rejected", MappingProxyType(dict(self.rejected)))

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor, so that the arrays come back read-only.
        arrays = (np.asarray(self.step_solves), dict(self.rejected), np.asarray(self.step_sizes))
        return (type(self), (*self._counters(), *arrays))

    @property
    def accepted(self) -> int:
        """Accepted steps (``steps``, under the name an adaptive run's counters use)."""
        return self.steps

    @property
    def rejected_total(self) -> int:
        """All rejected step attempts of an adaptive run."""
        return sum(self.rejected.values())

    def _counters(self) -> tuple[int, ...]:
        return (self.steps, self.solves, self.condition_violations, self.halvings, self.sweeps)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Stats):
            return NotImplemented
        return (
            self._counters() == other._counters()
            and np.array_equal(self.step_solves, other.step_solves)
            and dict(self.rejected) == dict(other.rejected)
            and np.array_equal(self.step_sizes, other.step_sizes)
        )

    def __hash__(self) -> int:
        return hash(self._counters())

    @property
    def solves_per_step(self) -> float:
        """Mean number of linear solves per step."""
        return self.solves / self.steps if self.steps else 0.0


@dataclass(frozen=True)
class StepInfo:
    """What the per-step ``callback`` of :func:`curveflow.evolve` sees."""

    step: int
    time: float
    x: FloatArray
    y: FloatArray
    system_lengths: FloatArray
    """Segment lengths of the step's last linear system (the weights of the papers' norms)."""
    solves: int
    curve_nodes: tuple[int, ...] | None = None
    """The node count of each curve, in the order of ``x`` (a region's curves follow one
    another there; one curve: ``(len(x),)``). ``None`` where it was not given."""

    @property
    def xy(self) -> FloatArray:
        """The nodes as an ``(n, 2)`` array."""
        return np.column_stack([self.x, self.y])


_SERIES = ("times", "area", "polygon_area", "length", "spacing_ratio", "iterations")
"""The per-state arrays of a :class:`Solution` that a run gives (and ``==`` compares)."""
_ARRAYS = (*_SERIES, "_isoperimetric_ratio")
"""All its per-state arrays, each read-only."""


class _Discard:
    """A file that forgets what is written: trying whether an object pickles costs no memory."""

    def write(self, data: bytes) -> int:
        return len(data)


def _portable(flow: object) -> object:
    """``flow`` if it pickles, else its text (the text :func:`curveflow.io.read_solution` gives
    back): a force that is a lambda or a closure does not pickle, and the solution must."""
    if flow is None or isinstance(flow, str):
        return flow
    try:
        pickle.Pickler(_Discard(), protocol=pickle.HIGHEST_PROTOCOL).dump(flow)
    except Exception:  # PicklingError, AttributeError or TypeError, as the object decides
        return str(flow)
    return flow


def _flow_text(flow: object) -> str | None:
    """What is compared of a flow: its text, as files keep it (``flow`` of ``read_solution``)."""
    return None if flow is None else str(flow)


class Solution:
    """Saved states of a run and their diagnostics.

    All per-state arrays are aligned with :attr:`times`; the initial and the last state are
    always saved. The same names mean the same thing for every flow. The arrays are read-only
    (copy one to change it: ``sol.length / sol.length[0]``, ``sol.length.copy()``), so that
    what the run computed is what :meth:`write` writes.

    Two solutions are equal when all their data are: the states, the diagnostics, the counters,
    ``rotation_index``, ``reoriented``, ``stop_reason``, ``scheme`` and the flow's text (a file
    keeps only that: ``read_solution(path) == sol`` for a ``.npz`` written by ``sol.write``).
    A solution is not hashable, as its list of curves is not.

    A solution pickles (``pickle.loads(pickle.dumps(sol)) == sol``), so that a run can return it
    from another process: ``flow`` travels as it is where it pickles, else as its text (a force
    that is a lambda or a closure).
    """

    __hash__ = None  # type: ignore[assignment]

    def __init__(self, raw: dict[str, Any], *, flow: object = None, scheme: str = "") -> None:
        self.times: FloatArray = read_only(np.asarray(raw["times"]))
        self.curves: Sequence[Curve] = [Curve.from_xy(x, y) for x, y in zip(raw["x"], raw["y"], strict=True)]
        """The saved states' curves: a list, or for a run streamed to a store a sequence that
        reads each from the file when it is asked for."""
        self.area: FloatArray = read_only(np.asarray(raw["area"]))
        """Fourth-order area (4.7), the area paper 1 reports."""
        self.polygon_area: FloatArray = read_only(np.asarray(raw["polygon_area"]))
        """Polygon area (4.8)."""
        self.length: FloatArray = read_only(np.asarray(raw["length"]))
        """Polygon length."""
        self.spacing_ratio: FloatArray = read_only(np.asarray(raw["spacing_ratio"]))
        """Shortest over longest local length (segments, or the scheme's r = exp η)."""
        self.iterations: npt.NDArray[np.uint32] = read_only(np.asarray(raw["solves"]))
        """Linear solves of the step that produced each saved state (0 for the first)."""
        self._isoperimetric_ratio: FloatArray = read_only(
            _core.isoperimetric_ratio(
                np.ascontiguousarray(self.length, dtype=np.float64),
                np.ascontiguousarray(self.polygon_area, dtype=np.float64),
            )
        )
        self.stats = Stats.from_raw(raw)
        self.rotation_index: int | None = raw.get("rotation_index")
        """Rotation index of the curve, for flows whose scheme tracks it (surface diffusion)."""
        self.reoriented: bool = raw["reoriented"]
        """Whether the input was clockwise and was reversed before the run."""
        stop = raw["stop"]
        self.stop_reason: StopReason | None = StopReason(stop) if stop is not None else None
        """Why the run ended; ``None`` for the partial solution of a breakdown."""
        self.flow = flow
        self.scheme = scheme
        self.checkpoint: dict[str, Any] | None = raw.get("checkpoint")
        """The scheme's state after the last step (the last good one of a breakdown), which
        ``evolve(..., resume=this)`` continues from; ``None`` for a solution read from a file."""
        self.settings: dict[str, Any] = dict(raw.get("settings", {}))
        """What the run was asked for that a continuation must ask for too (the flow's text,
        scheme, dt, save_every)."""

    @property
    def isoperimetric_ratio(self) -> FloatArray:
        """``L² / (4π A)`` with the signed polygon area, per saved state (as
        :attr:`Curve.isoperimetric_ratio`: ``inf`` where the area vanishes, a figure-eight)."""
        return self._isoperimetric_ratio

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Solution):
            return NotImplemented
        return (
            all(np.array_equal(getattr(self, name), getattr(other, name)) for name in _SERIES)
            and self.curves == other.curves
            and self.stats == other.stats
            and (self.rotation_index, self.reoriented, self.stop_reason, self.scheme)
            == (other.rotation_index, other.reoriented, other.stop_reason, other.scheme)
            and _flow_text(self.flow) == _flow_text(other.flow)
        )

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "flow": _portable(self.flow)}

    def __setstate__(self, state: dict[str, Any]) -> None:
        # Unpickled arrays are writeable again; the curves and `stats` see to their own.
        self.__dict__.update(state)
        for name in _ARRAYS:
            if name in state:
                setattr(self, name, read_only(np.asarray(state[name])))

    def __copy__(self) -> Solution:
        new = type(self).__new__(type(self))
        new.__dict__.update(self.__dict__)  # read-only arrays and curves: shared, as values
        return new

    def __deepcopy__(self, memo: dict[int, Any]) -> Solution:
        # Not through `__getstate__`: a copy in this process keeps the flow, pickled or not.
        new = type(self).__new__(type(self))
        memo[id(self)] = new
        new.__setstate__(copy.deepcopy(self.__dict__, memo))
        return new

    def __len__(self) -> int:
        return len(self.times)

    def __repr__(self) -> str:
        n = self.curves[0].n if self.curves else 0
        t = self.times[-1] if len(self.times) else 0.0
        return (
            f"Solution({len(self.times)} states of {n} nodes, t = {self.times[0]:g}..{t:g}, "
            f"steps={self.stats.steps}, solves={self.stats.solves}, stop_reason={self.stop_reason!s}"
            f"{', reoriented' if self.reoriented else ''})"
        )

    def plot(self, ax: Any = None, **options: Any) -> Any:
        """Overlaid snapshots coloured by time, nodes marked: :func:`curveflow.plot.plot_solution`."""
        from curveflow.plot import plot_solution

        return plot_solution(self, ax, **options)

    def plot_diagnostics(self, fig: Any = None) -> Any:
        """Length, area, isoperimetric and spacing ratio: :func:`curveflow.plot.plot_diagnostics`."""
        from curveflow.plot import plot_diagnostics

        return plot_diagnostics(self, fig)

    def animate(self, path: Any, **options: Any) -> Any:
        """Writes a ``.gif`` or ``.mp4`` of the saved states: :func:`curveflow.plot.animate`."""
        from curveflow.plot import animate

        return animate(self, path, **options)

    def write(self, path: Any, **options: Any) -> Any:
        """Writes the run to a file: :func:`curveflow.io.write_solution` (.npz, .csv, .geojson, .svg, .nc)."""
        from curveflow.io import write_solution

        return write_solution(self, path, **options)

    def to_xarray(self) -> Any:
        """The run as an :class:`xarray.Dataset`: :func:`curveflow.io.solution_to_xarray`."""
        from curveflow.io import solution_to_xarray

        return solution_to_xarray(self)
