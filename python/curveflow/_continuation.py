"""Continuing a run from where it stopped: ``evolve(..., resume=previous)``.

A run stopped at T/2 (by ``t_end``, a callback, Ctrl-C, a breakdown, or a killed process that
streamed to a store) is continued from the scheme's checkpoint of its last state, on the time
grid of the run it continues (step k ends at k·dt) and saving where that run would: the result
is the solution of one run to T, bit for bit. An adaptive run's checkpoint holds its time and
its controller's state as well (proposed step, error history), and it continues bit for bit
when it keeps its ``t_end`` (a run stopped by a callback, Ctrl-C, a kill); see
docs/adaptive-steps.md for a later ``t_end``. What must agree is checked here: the flow, the
scheme, ``dt`` (or ``rtol`` and ``atol``) and ``save_every``; the scheme checks its own state
(node count, kind).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from curveflow.errors import InvalidParameterError
from curveflow.region_solution import RegionSolution
from curveflow.solution import Solution, Stats

_MUST_AGREE = ("flow", "scheme", "dt", "rtol", "atol", "save_every")


@dataclass(frozen=True)
class Continuation:
    """Where a continued run starts: the solution so far (``None`` for a store continued in
    place), the steps taken and the scheme's checkpoint after them."""

    previous: Solution | None
    store: Path | None
    first_step: int
    checkpoint: dict[str, Any]
    counters: tuple[int, ...] = ()

    @property
    def core_argument(self) -> tuple[int, dict[str, Any]]:
        return self.first_step, self.checkpoint


def continuation(
    resume: Solution | str | os.PathLike[str] | None,
    settings: dict[str, Any],
    store: str | os.PathLike[str] | None,
) -> Continuation | None:
    """What ``resume=`` asks to continue, checked against this call's ``settings``."""
    if resume is None:
        return None
    if isinstance(resume, Solution):
        if store is not None:
            raise InvalidParameterError(
                "a solution kept in memory continues in memory: leave store unset (a stored run "
                "continues in its store: resume='run.nc', store='run.nc')"
            )
        if resume.checkpoint is None:
            raise InvalidParameterError(
                "this solution has no checkpoint to continue from (one read from a file other than "
                "a store keeps none): continue a solution that evolve returned, or a store"
            )
        _check(resume.settings, settings, "the solution")
        return Continuation(resume, None, resume.stats.steps, resume.checkpoint)
    from curveflow.store import StoreError, open_store, saved_checkpoint

    path = Path(os.path.expanduser(os.fspath(resume)))
    if store is None or Path(os.path.expanduser(os.fspath(store))).resolve() != path.resolve():
        raise InvalidParameterError(
            f"a stored run continues in its own store: pass store={str(path)!r} together with resume"
        )
    stored = open_store(path)
    _check(stored.settings, settings, f"the store {path}")
    found = saved_checkpoint(path)
    if found is None:
        raise StoreError(f"the store {path} holds no checkpoint to continue from (no state was saved)")
    first_step, checkpoint, counters = found
    return Continuation(None, path, first_step, checkpoint, counters)


def _check(before: dict[str, Any], now: dict[str, Any], what: str) -> None:
    differ = [
        f"{key} {before.get(key)!r} there, {now.get(key)!r} here"
        for key in _MUST_AGREE
        if before.get(key) != now.get(key)
    ]
    if differ:
        raise InvalidParameterError(
            f"{what} is not of this run, so it cannot be continued by it: {'; '.join(differ)} "
            "(continue a run with the flow, scheme, dt or rtol and atol, and save_every it was made with)"
        )


def joined(previous: Solution, raw: dict[str, Any], save_every: int) -> dict[str, Any]:
    """The states of ``previous`` followed by those of its continuation ``raw``, as one run
    to the continuation's end saves them: the state continued from appears once, and not at
    all where it is off the save grid (a run stopped between two saves)."""
    on_grid = previous.stats.steps % save_every == 0
    keep = len(previous) if on_grid else len(previous) - 1
    out = dict(raw)
    _join_series(previous, raw, keep, out)
    for axis in ("x", "y"):
        out[axis] = [getattr(c, axis) for c in previous.curves[:keep]] + list(raw[axis])[1:]
    _join_stats(previous.stats, raw, out)
    out["reoriented"] = previous.reoriented
    return out


def _join_series(
    previous: Solution | RegionSolution, raw: dict[str, Any], keep: int, out: dict[str, Any]
) -> None:
    """The first ``keep`` values of each saved series of a run, then its continuation's after
    the state continued from, written into ``out``."""
    for name, series in (
        ("times", "times"),
        ("area", "area"),
        ("polygon_area", "polygon_area"),
        ("length", "length"),
        ("spacing_ratio", "spacing_ratio"),
        ("solves", "iterations"),
    ):
        out[name] = np.concatenate([getattr(previous, series)[:keep], np.asarray(raw[name])[1:]])


def _join_stats(stats: Stats, raw: dict[str, Any], out: dict[str, Any]) -> None:
    """The counters of a run followed by its continuation ``raw``, written into ``out``."""
    out["step_solves"] = np.concatenate([stats.step_solves, np.asarray(raw["step_solves"])])
    out["step_sizes"] = np.concatenate([stats.step_sizes, np.asarray(raw["step_sizes"])])
    out["rejected"] = {
        reason: count + stats.rejected.get(reason, 0) for reason, count in raw["rejected"].items()
    }
    for name, value in (
        ("steps", stats.steps),
        ("total_solves", stats.solves),
        ("condition_violations", stats.condition_violations),
        ("halvings", stats.halvings),
        ("sweeps", stats.sweeps),
    ):
        out[name] = raw[name] + value


@dataclass(frozen=True)
class RegionContinuation:
    """Where a continued region run starts: the solution so far, the steps taken and the
    region's checkpoint after them (its curves, their identities and the history)."""

    previous: RegionSolution
    first_step: int
    checkpoint: dict[str, Any]

    @property
    def core_argument(self) -> tuple[int, dict[str, Any]]:
        return self.first_step, self.checkpoint


def region_continuation(resume: object, settings: dict[str, Any]) -> RegionContinuation | None:
    """What ``resume=`` asks a region run to continue, checked against this call's ``settings``."""
    if resume is None:
        return None
    if not isinstance(resume, RegionSolution):
        raise InvalidParameterError(
            "a region run continues from the RegionSolution it returned (a region run keeps no "
            f"store): got {type(resume).__name__}"
        )
    if resume.checkpoint is None:
        raise InvalidParameterError(
            "this region solution has no checkpoint to continue from (one read from a file keeps "
            "none): continue a solution that evolve returned"
        )
    _check(resume.settings, settings, "the region solution")
    return RegionContinuation(resume, resume.stats.steps, resume.checkpoint)


def joined_regions(previous: RegionSolution, raw: dict[str, Any], save_every: int) -> dict[str, Any]:
    """The states of ``previous`` followed by those of its continuation ``raw``, as one run to
    the continuation's end saves them (see :func:`joined`); the event log and lineage are the
    continuation's, which its checkpoint carried on from ``previous``."""
    on_grid = previous.stats.steps % save_every == 0
    keep = len(previous) if on_grid else len(previous) - 1
    out = dict(raw)
    _join_series(previous, raw, keep, out)
    states = [(r.curves, ids, len(r.outer)) for r, ids in zip(previous.regions, previous.ids, strict=True)]
    out["x"] = [
        np.concatenate([c.x for c in curves]) if curves else np.empty(0) for curves, _, _ in states[:keep]
    ]
    out["y"] = [
        np.concatenate([c.y for c in curves]) if curves else np.empty(0) for curves, _, _ in states[:keep]
    ]
    out["curves"] = [
        (list(ids), [c.n for c in curves], [k >= n_outer for k in range(len(curves))])
        for curves, ids, n_outer in states[:keep]
    ]
    for axis in ("x", "y", "curves"):
        out[axis] = out[axis] + list(raw[axis])[1:]
    _join_stats(previous.stats, raw, out)
    out["reoriented"] = previous.reoriented
    return out
