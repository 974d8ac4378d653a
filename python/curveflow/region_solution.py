"""What a run of a region returns: its states as regions, with identities and events."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, overload

import numpy as np
import numpy.typing as npt

from curveflow._checks import read_only
from curveflow.curve import Curve
from curveflow.region import Region
from curveflow.solution import Stats, StopReason

__all__ = ["RegionEvent", "RegionSolution"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RegionEvent:
    """A topological change of a region run."""

    time: float
    """End of the step after which it happened."""
    kind: str
    """``"split"``, ``"merge"``, ``"vanished"`` or ``"hole created"``."""
    parents: tuple[int, ...]
    """Ids of the curves before."""
    children: tuple[int, ...]
    """Ids of the curves after (none for ``"vanished"``)."""


def _outer_first(holes: Sequence[bool]) -> list[int]:
    """The curves of a saved state in a region's order: the outer curves, then the holes."""
    return [k for k, hole in enumerate(holes) if not hole] + [k for k, hole in enumerate(holes) if hole]


_Parts = tuple[Any, Sequence[int], Sequence[bool]]
"""A saved state's curves as the core lists them: their ids, node counts and hole flags."""


class _States(Sequence[Region]):
    """The regions of a run's saved states, each built from the core's arrays when first read
    and kept: ``(x, y, (ids, nodes, holes))`` per state, its curves' nodes one after another."""

    __slots__ = ("_built", "_states")

    def __init__(self, states: list[tuple[FloatArray, FloatArray, _Parts]]) -> None:
        self._states = states
        self._built: list[Region | None] = [None] * len(states)

    def __len__(self) -> int:
        return len(self._states)

    @overload
    def __getitem__(self, k: int) -> Region: ...
    @overload
    def __getitem__(self, k: slice) -> list[Region]: ...
    def __getitem__(self, k: int | slice) -> Region | list[Region]:
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        region = self._built[k]
        if region is None:
            x, y, (_, nodes, holes) = self._states[k]
            cuts = np.cumsum([0, *nodes])
            curves = [Curve._made(x[a:b], y[a:b]) for a, b in itertools.pairwise(cuts)]
            ordered = [curves[i] for i in _outer_first(holes)]
            region = self._built[k] = Region._oriented(ordered) if curves else Region._empty()
        return region

    def __eq__(self, other: object) -> bool:
        # As the list of regions it was before it was built lazily.
        if isinstance(other, (list, _States)):
            return list(self) == list(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"[{', '.join(map(repr, self))}]"


class RegionSolution:
    """Saved states of a region run and their diagnostics.

    Per saved state (aligned with :attr:`times`): the :class:`~curveflow.Region`
    (:attr:`regions`), the stable id of each of its curves (:attr:`ids`, aligned with
    ``regions[k].curves``), and the region's area with the holes subtracted, its total length
    and spacing ratio (the least of its curves'). :attr:`events` logs every split, merge,
    vanishing curve and new hole; :attr:`parents` says which curves each curve came from. A
    region that vanished ends the run with ``stop_reason`` ``"collapsed"``, its last state
    then empty.
    """

    __hash__ = None  # type: ignore[assignment]

    def __init__(self, raw: dict[str, Any], *, flow: object = None, scheme: str = "") -> None:
        self.times: FloatArray = read_only(np.asarray(raw["times"]))
        states = list(zip(raw["x"], raw["y"], raw["curves"], strict=True))
        self.regions: Sequence[Region] = _States(states)
        """The region of each saved state (each built from the core's nodes when first read:
        a run saves many states, and most callers read the last)."""
        self.ids: Sequence[tuple[int, ...]] = [
            tuple(int(state_ids[k]) for k in _outer_first(holes)) for _, _, (state_ids, _, holes) in states
        ]
        """The id of each curve of each state, in the order of ``regions[k].curves``."""
        self.area: FloatArray = read_only(np.asarray(raw["area"]))
        """Fourth-order area (4.7), holes subtracted."""
        self.polygon_area: FloatArray = read_only(np.asarray(raw["polygon_area"]))
        """Polygon area, holes subtracted."""
        self.length: FloatArray = read_only(np.asarray(raw["length"]))
        """Total length of the boundary."""
        self.spacing_ratio: FloatArray = read_only(np.asarray(raw["spacing_ratio"]))
        """The least shortest-over-longest local length of the curves (NaN for an empty state)."""
        self.iterations: npt.NDArray[np.uint32] = read_only(np.asarray(raw["solves"]))
        """Linear solves of the step that produced each saved state, over all curves."""
        self.stats = Stats.from_raw(raw)
        self.events: tuple[RegionEvent, ...] = tuple(
            RegionEvent(float(t), str(kind), tuple(map(int, p)), tuple(map(int, c)))
            for t, kind, p, c in raw["events"]
        )
        """Every topological change, in order."""
        self.parents: dict[int, tuple[int, ...]] = {int(i): tuple(map(int, p)) for i, p, _ in raw["lineage"]}
        """For every curve of the run, the curves it was made of (none for the initial ones)."""
        self.born: dict[int, float] = {int(i): float(t) for i, _, t in raw["lineage"]}
        """For every curve of the run, the time it first existed."""
        self.reoriented: bool = bool(raw["reoriented"])
        """Whether the input was a clockwise curve reversed before the run."""
        stop = raw["stop"]
        self.stop_reason: StopReason | None = StopReason(stop) if stop is not None else None
        """Why the run ended; ``None`` for the partial solution of a breakdown."""
        self.flow = flow
        self.scheme = scheme
        self.checkpoint: dict[str, Any] | None = raw.get("checkpoint")
        """The region's state after the last step (the last good one of a breakdown): its
        curves' schemes' states, their ids and the history, which ``evolve(..., resume=this)``
        continues from; ``None`` for a solution read from a file."""
        self.settings: dict[str, Any] = dict(raw.get("settings", {}))
        """What the run was asked for."""

    @property
    def n_curves(self) -> npt.NDArray[np.int64]:
        """Number of curves of each saved state."""
        return read_only(np.array([len(ids) for ids in self.ids], dtype=np.int64))

    def __len__(self) -> int:
        return len(self.times)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RegionSolution):
            return NotImplemented
        return (
            all(
                np.array_equal(getattr(self, name), getattr(other, name), equal_nan=True)
                for name in ("times", "area", "polygon_area", "length", "spacing_ratio", "iterations")
            )
            and list(self.regions) == list(other.regions)
            and list(self.ids) == list(other.ids)
            and self.events == other.events
            and self.parents == other.parents
            and self.stats == other.stats
            and (self.stop_reason, self.scheme, str(self.flow))
            == (other.stop_reason, other.scheme, str(other.flow))
        )

    def __repr__(self) -> str:
        t = self.times[-1] if len(self.times) else 0.0
        counts = self.n_curves
        fewest, most = (int(counts.min()), int(counts.max())) if len(counts) else (0, 0)
        return (
            f"RegionSolution({len(self.times)} states of {fewest}..{most} "
            f"curves, t = {self.times[0]:g}..{t:g}, {len(self.events)} events, steps={self.stats.steps}, "
            f"stop_reason={self.stop_reason!s})"
        )

    def plot(self, ax: Any = None, **options: Any) -> Any:
        """Overlaid snapshots coloured by time: :func:`curveflow.plot.plot_region_solution`."""
        from curveflow.plot import plot_region_solution

        return plot_region_solution(self, ax, **options)

    def animate(self, path: Any, **options: Any) -> Any:
        """Writes a ``.gif`` or ``.mp4`` of the saved states: :func:`curveflow.plot.animate_regions`."""
        from curveflow.plot import animate_regions

        return animate_regions(self, path, **options)

    def write(self, path: Any, **options: Any) -> Any:
        """Writes the run to a file: :func:`curveflow._region_files.write_region_solution`
        (``.geojson``, ``.npz``, ``.csv``)."""
        from curveflow._region_files import write_region_solution

        return write_region_solution(self, path, **options)
