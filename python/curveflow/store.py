"""Stores: a run's saved states streamed to a netCDF file as the run goes.

``cf.evolve(..., store="run.nc")`` writes every saved state (nodes and diagnostics) to the
file when it is saved, keeps none of them in memory, and returns a :class:`Solution` that
reads its curves from the file when they are asked for: memory stays flat over a run of any
length, and a run that is killed leaves every state saved before it readable.

Why netCDF, in its classic 64-bit-offset form: the states are records along an unlimited
``state`` dimension, and appending one rewrites only the record count in the header, so a
process killed between two saves leaves a file that reads back whole (HDF5-based netCDF-4 can
be left unreadable by a kill mid-write); xarray, netCDF4 and every netCDF tool read it; and
netCDF4 is already the ``io`` extra's writer. The file says whether the run finished
(``complete``); a store that did not is read as the partial solution of a breakdown is.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, overload

import numpy as np
import numpy.typing as npt

from curveflow._atomic import written
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import InvalidParameterError, OutputError
from curveflow.solution import REJECTION_REASONS, Solution

__all__ = ["StoreError", "open_store", "saved_checkpoint"]

FORMAT = 1
"""The layout of the file; a reader refuses another."""

_FILL = 9.969209968386869e36
"""netCDF's default fill value of a double: what a record reads that was never written."""
_DIAGNOSTICS = ("area", "polygon_area", "length", "spacing_ratio")
_COUNTERS = (
    "steps",
    "total_solves",
    "condition_violations",
    "halvings",
    "sweeps",
    *(f"rejected_{reason}" for reason in REJECTION_REASONS),
)
"""The run's counters as the core passes them with each state; a store written before the
rejections were counted has the first five (its rejections read as none)."""
INITIAL_STEPS_BETWEEN = 1024
"""Width of the rows of step sizes a new store starts with (``save_every`` where that is
less): an adaptive run's steps since the previous saved state, NaN after them. A record holds
a fixed number, so a state that brings more widens the store (:meth:`StoreWriter._widen`)."""


class StoreError(InvalidParameterError):
    """A store that cannot be used: one that exists where a new one is asked for, or a file
    that is not a curveflow store."""


class StoreWriter:
    """Appends saved states to a new store; the core calls :meth:`append` with each one."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        n: int,
        meta: dict[str, Any],
        *,
        overwrite: bool,
        continued: tuple[int, int, tuple[int, ...]] | None = None,
    ) -> None:
        """A new store, or with ``continued = (first_step, save_every, counters)`` the store
        of the run that a continuation goes on with: its states after the checkpoint it
        continues from are written again (a kill may have left one more than the checkpoint
        has), and its counters go on from the checkpoint's."""
        netcdf = require("netCDF4", extra="io", purpose="streaming a run to a store")
        self.netcdf = netcdf
        self.path = Path(os.path.expanduser(os.fspath(path)))
        self.target = self.path
        """Where the store is to be; ``path`` is where it is being written until its first state."""
        self.broken = False
        self.skip_first = continued is not None
        self.counter_offset: tuple[int, ...] = (0,) * len(_COUNTERS)
        if continued is not None:
            first_step, save_every, self.counter_offset = continued
            self.file = netcdf.Dataset(self.path, "a")
            self.file.set_auto_mask(False)
            steps = np.asarray(self.file["step"][: len(self.file.dimensions["state"])])
            # The state continued from stays where it is on the save grid (the continuation
            # does not save it again), and goes where it is not (one run would not have it).
            at = int(np.searchsorted(steps, first_step))
            self.count = at + 1 if first_step % save_every == 0 else at
            self.file.setncatts({"complete": 0, "meta": json.dumps(meta)})
            self.slots_made = True
            # A state off the save grid is written over by the next saved one, which one run
            # would have saved with the step sizes of both stretches.
            off_grid = self.count == at and "step_sizes" in self.file.variables
            self.carried = _row(self.file, at) if off_grid else np.empty(0)
            return
        if self.path.exists() and not overwrite:
            raise StoreError(
                f"the store {self.path} exists: pass overwrite=True to replace it, or another path"
            )
        if not self.path.parent.is_dir():
            raise StoreError(f"the folder of the store {self.path} does not exist: create it first")
        self.path.unlink(missing_ok=True)
        # Made under a hidden name beside it and renamed onto its path once its first state is
        # written (:meth:`_publish`): netCDF writes a header in pieces as variables are defined,
        # and a reader that opened it meanwhile saw a store without its variables.
        self.path = self.target.with_name(f".{self.target.name}.{os.getpid()}.part{self.target.suffix}")
        self.path.unlink(missing_ok=True)
        self.file = netcdf.Dataset(self.path, "w", format="NETCDF3_64BIT_OFFSET")
        self.file.createDimension("state", None)
        self.file.createDimension("node", n)
        self.file.setncatts({"curveflow_store": FORMAT, "complete": 0, "states": 0, "meta": json.dumps(meta)})
        for name in ("time", *_DIAGNOSTICS):
            self.file.createVariable(name, "f8", ("state",))
        self.file.createVariable("solves", "i4", ("state",))
        self.file.createVariable("step", "i4", ("state",))
        self.file.createVariable("x", "f8", ("state", "node"))
        self.file.createVariable("y", "f8", ("state", "node"))
        if meta["dt"] is None:
            # An adaptive run's step sizes, each state's row those since the previous state
            # (NaN after them): netCDF classic has one unlimited dimension, the states'.
            self.file.createDimension("steps_between", min(meta["save_every"], INITIAL_STEPS_BETWEEN))
            self.file.createVariable("step_sizes", "f8", ("state", "steps_between"))
        self.count = 0
        self.slots_made = False
        self.carried = np.empty(0)

    def append(self, state: tuple[Any, ...], counters: tuple[int, ...], checkpoint: dict[str, Any]) -> None:
        """Writes one state (``(step, time, x, y, area, polygon_area, length, spacing_ratio,
        solves, step_sizes)``, the last an adaptive run's steps since the previous state), the
        run's counters to it and the run's checkpoint there, and flushes them, so that a
        process killed after it keeps all three."""
        if self.skip_first:  # a continuation's first state is the one it continues from
            self.skip_first = False
            return
        step, time, x, y, area, polygon_area, length, spacing_ratio, solves, step_sizes = state
        k = self.count
        try:
            sizes = np.concatenate([self.carried, step_sizes])
            if "step_sizes" in self.file.variables and len(sizes) > len(
                self.file.dimensions["steps_between"]
            ):
                self._widen(len(sizes))
            v = self.file.variables
            if not self.slots_made:
                self._make_slots(checkpoint)
            # The nodes first and the time last: a record cut off by a kill has no time.
            v["x"][k, :], v["y"][k, :] = x, y
            v["area"][k], v["polygon_area"][k], v["length"][k], v["spacing_ratio"][k] = (
                area,
                polygon_area,
                length,
                spacing_ratio,
            )
            if "step_sizes" in v:
                row = np.full(len(self.file.dimensions["steps_between"]), np.nan)
                row[: len(sizes)] = sizes
                v["step_sizes"][k, :] = row
                self.carried = np.empty(0)
            v["solves"][k], v["step"][k], v["time"][k] = solves, step, time
            # Two slots taken in turn: a kill while one is written leaves the other whole,
            # and the slot's state number, written last, says which state it belongs to.
            slot = k % 2
            for name, values in checkpoint["arrays"].items():
                v[f"checkpoint_{name}"][slot, :] = values
            names = json.loads(self.file.getncattr("checkpoint_numbers"))
            v["checkpoint_number"][slot, :] = [checkpoint["numbers"][name] for name in names]
            v["checkpoint_counters"][slot, :] = np.add(counters, self.counter_offset)
            v["checkpoint_step"][slot], v["checkpoint_state"][slot] = step, k
            self.file.sync()
        except RuntimeError as err:  # netCDF's own failures (a full disk) are failures of the file
            self.broken = True
            raise OSError(f"cannot write to the store {self.target}: {err}") from err
        self.count += 1
        if self.path != self.target:
            self._publish()

    def _publish(self) -> None:
        """Moves the store from its hidden name onto its path (closed, so that the rename also
        works where open files cannot be renamed) and goes on writing it there."""
        self.file.close()
        os.replace(self.path, self.target)
        self.path = self.target
        self.file = self.netcdf.Dataset(self.path, "a")
        self.file.set_auto_mask(False)

    def _widen(self, needed: int) -> None:
        """Rows of step sizes at least ``needed`` wide (and at least twice as wide as before, so
        that a run rewrites its store only a logarithmic number of times): netCDF classic cannot
        widen a dimension in place, so the store is copied into a new file with wider rows, NaN
        padded, which replaces it by a rename only once it is whole (a kill meanwhile leaves the
        store as it was, and the copy hidden beside it is removed)."""
        width = max(needed, 2 * len(self.file.dimensions["steps_between"]))
        old = self.file
        with written(self.path) as part:
            new = self.netcdf.Dataset(part, "w", format="NETCDF3_64BIT_OFFSET")
            new.set_auto_mask(False)
            try:
                new.setncatts(old.__dict__)
                for name, dimension in old.dimensions.items():
                    size = None if dimension.isunlimited() else len(dimension)
                    new.createDimension(name, width if name == "steps_between" else size)
                for name, variable in old.variables.items():
                    fill = variable.__dict__.get("_FillValue")
                    made = new.createVariable(name, variable.dtype, variable.dimensions, fill_value=fill)
                    made.setncatts({a: b for a, b in variable.__dict__.items() if a != "_FillValue"})
                records = len(old.dimensions["state"])
                for name, variable in old.variables.items():
                    if name == "step_sizes":
                        rows = np.full((records, width), np.nan)
                        rows[:, : variable.shape[1]] = variable[:records, :]
                        new.variables[name][:records, :] = rows
                    elif variable.dimensions[:1] == ("state",):
                        new.variables[name][:records] = variable[:records]
                    else:
                        new.variables[name][:] = variable[:]
            finally:
                new.close()
            old.close()
        self.file = self.netcdf.Dataset(self.path, "a")
        self.file.set_auto_mask(False)

    def _make_slots(self, checkpoint: dict[str, Any]) -> None:
        """The checkpoint's variables, made before the first record (a classic netCDF file
        takes new variables cheaply only while it holds no data)."""
        names = list(checkpoint["numbers"])
        self.file.createDimension("slot", 2)
        self.file.createDimension("checkpoint_numbers", max(1, len(names)))
        for name in checkpoint["arrays"]:
            self.file.createVariable(f"checkpoint_{name}", "f8", ("slot", "node"))
        self.file.createVariable("checkpoint_number", "f8", ("slot", "checkpoint_numbers"))
        self.file.createVariable("checkpoint_step", "i4", ("slot",))
        self.file.createDimension("counter", len(_COUNTERS))
        self.file.createVariable("checkpoint_counters", "f8", ("slot", "counter"))
        state = self.file.createVariable("checkpoint_state", "i4", ("slot",), fill_value=-1)
        state[:] = [-1, -1]
        self.file.setncatts(
            {
                "checkpoint_kind": checkpoint["kind"],
                "checkpoint_arrays": json.dumps(list(checkpoint["arrays"])),
                "checkpoint_numbers": json.dumps(names),
            }
        )
        self.slots_made = True

    def close(self, raw: dict[str, Any] | None, *, failed: str = "") -> None:
        """Records how the run ended (``raw``: the core's counters and stop reason; ``None``
        after an interrupt) and closes the file."""
        if self.broken:
            # netCDF cannot close a file whose write failed (its close fails too, and the
            # handle is then freed twice at exit): let go of it, as its finaliser does
            # without checking. The records synced before the failure stay readable.
            del self.file
            if self.path != self.target:  # none were: the failure came before the first state
                self.path.unlink(missing_ok=True)
            return
        if raw is not None:
            counts = [raw[name] for name in _COUNTERS[:5]] + [raw["rejected"][r] for r in REJECTION_REASONS]
            counters = {
                name: int(count) + add
                for name, count, add in zip(_COUNTERS, counts, self.counter_offset, strict=True)
            }
            self.file.setncatts(
                {
                    "counters": json.dumps(counters),
                    "stop": raw["stop"] or "",
                    "reoriented": int(bool(raw["reoriented"])),
                    "rotation_index": json.dumps(raw.get("rotation_index")),
                    "complete": int(raw["stop"] is not None),
                    "states": self.count,
                }
            )
        if failed:
            self.file.setncatts({"failed": failed})
        if self.path != self.target:
            self._publish()
        self.file.close()

    def abandon(self) -> None:
        """Closes the file after the run could not start (the store holds no state)."""
        self.file.close()
        self.path.unlink(missing_ok=True)


class StoredCurves(Sequence[Curve]):
    """The curves of a store, read from the file one at a time when asked for."""

    def __init__(self, path: Path, count: int) -> None:
        self._path = path
        self._count = count

    def __len__(self) -> int:
        return self._count

    @overload
    def __getitem__(self, index: int) -> Curve: ...
    @overload
    def __getitem__(self, index: slice) -> list[Curve]: ...
    def __getitem__(self, index: int | slice) -> Curve | list[Curve]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(self._count))]
        k = range(self._count)[index]  # an IndexError with Python's own message
        with _open(self._path) as file:
            return Curve.from_xy(np.asarray(file["x"][k, :]), np.asarray(file["y"][k, :]))

    def __iter__(self) -> Iterator[Curve]:
        with _open(self._path) as file:
            for k in range(self._count):
                yield Curve.from_xy(np.asarray(file["x"][k, :]), np.asarray(file["y"][k, :]))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or len(other) != self._count:
            return NotImplemented if not isinstance(other, Sequence) else False
        return all(a == b for a, b in zip(self, other, strict=True))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"StoredCurves({str(self._path)!r}, {self._count} states)"


def _open(path: Path) -> Any:
    netcdf = require("netCDF4", extra="io", purpose="reading a store")
    try:
        file = netcdf.Dataset(path, "r")
    except FileNotFoundError:
        raise StoreError(f"{path}: no such store") from None
    except OSError as err:
        raise StoreError(f"{path}: not a netCDF file: {err}") from None
    file.set_auto_mask(False)
    return file


def open_store(path: str | os.PathLike[str]) -> Solution:
    """The :class:`Solution` of a store: its diagnostics read at once, its curves when asked for.

    A store whose run did not finish (a killed process, a breakdown) reads as the partial
    solution it is: ``stop_reason`` ``None``, the states saved up to then.
    """
    file_path = Path(os.path.expanduser(os.fspath(path)))
    with _open(file_path) as file:
        attrs = file.__dict__
        if attrs.get("curveflow_store") != FORMAT:
            raise StoreError(
                f"{file_path}: not a curveflow store (format {attrs.get('curveflow_store')!r}, "
                f"this curveflow reads {FORMAT})"
            )
        # A store is made in steps (its header, then its variables, then the checkpoint's at the
        # first state), and a reader that opens it meanwhile, or after a kill then, sees part of it.
        missing = [
            name for name in ("time", "solves", "step", "x", "y", *_DIAGNOSTICS) if name not in file.variables
        ]
        if "state" not in file.dimensions or missing:
            raise StoreError(
                f"{file_path}: an incomplete store, without {missing[0] if missing else 'states'!r}: "
                "its run is still making it, or was killed while making it; read it again later, "
                "or run again"
            )
        count = len(file.dimensions["state"])
        # A record counted by the header but cut off by a kill within an append has no time
        # (it is written last): only the fill value.
        times = np.asarray(file["time"][:count])
        unwritten = np.flatnonzero(times == _FILL)
        count = int(unwritten[0]) if unwritten.size else count
        if attrs.get("complete") == 1:  # a continuation that ended early leaves records past its end
            count = min(count, int(attrs.get("states", count)))
        meta = json.loads(attrs["meta"])
        raw: dict[str, Any] = {
            "times": times[:count],
            "x": [],
            "y": [],
            "solves": np.asarray(file["solves"][:count], dtype=np.uint32),
            "step_solves": np.zeros(0, dtype=np.uint32),
            "stop": attrs.get("stop") or None,
            "reoriented": bool(attrs.get("reoriented", 0)),
            "rotation_index": json.loads(attrs.get("rotation_index", "null")),
        }
        raw |= {name: np.asarray(file[name][:count]) for name in _DIAGNOSTICS}
        counters = json.loads(attrs.get("counters", "null"))
        if counters is None:  # a run that did not close its store: the counters of its checkpoint
            found = _slot(file, count)
            kept = (
                np.asarray(file["checkpoint_counters"][found, :])
                if found is not None
                else np.zeros(len(_COUNTERS))
            )
            # An older store's five counters: zip stops there, its rejections read as none.
            counters = {name: int(value) for name, value in zip(_COUNTERS, kept, strict=False)}
        raw["rejected"] = {reason: counters.pop(f"rejected_{reason}", 0) for reason in REJECTION_REASONS}
        raw |= counters
        # A store written before rows widened marked a state with more steps than its row held
        # with step_sizes_complete = 0; it reads none of them.
        complete = "step_sizes" in file.variables and attrs.get("step_sizes_complete", 1) == 1
        rows = [_row(file, k) for k in range(count)] if complete else []
        raw["step_sizes"] = np.concatenate(rows) if rows else np.empty(0)
    raw["settings"] = meta
    solution = Solution(raw, flow=meta.get("flow"), scheme=meta.get("scheme", ""))
    solution.curves = StoredCurves(file_path, count)
    return solution


def saved_checkpoint(path: str | os.PathLike[str]) -> tuple[int, dict[str, Any], tuple[int, ...]] | None:
    """The steps taken, the scheme's checkpoint and the run's counters at the newest state a
    store kept a checkpoint of (``None`` before the first), for ``evolve(..., resume=path)``."""
    file_path = Path(os.path.expanduser(os.fspath(path)))
    with _open(file_path) as file:
        slot = _slot(file, len(open_store(file_path)))
        if slot is None:
            return None
        arrays = {
            name: np.asarray(file[f"checkpoint_{name}"][slot, :])
            for name in json.loads(file.checkpoint_arrays)
        }
        values = np.asarray(file["checkpoint_number"][slot, :])
        numbers = {name: float(values[i]) for i, name in enumerate(json.loads(file.checkpoint_numbers))}
        kept = [int(c) for c in np.asarray(file["checkpoint_counters"][slot, :])]
        counters = (*kept, *[0] * (len(_COUNTERS) - len(kept)))  # an older store's five
        checkpoint = {"kind": file.checkpoint_kind, "arrays": arrays, "numbers": numbers}
        return int(file["checkpoint_step"][slot]), checkpoint, counters


def _row(file: Any, k: int) -> npt.NDArray[np.float64]:
    """The step sizes state ``k`` keeps (those of the steps since the state before it)."""
    row: npt.NDArray[np.float64] = np.asarray(file["step_sizes"][k, :], dtype=np.float64)
    return row[~np.isnan(row)]


def _slot(file: Any, count: int) -> int | None:
    """The checkpoint slot of the newest of the first ``count`` states that has one."""
    if "checkpoint_state" not in file.variables:
        return None
    states = np.asarray(file["checkpoint_state"][:])
    usable = [slot for slot in (0, 1) if 0 <= states[slot] < count]
    return max(usable, key=lambda s: states[s]) if usable else None


def streamed(writer: StoreWriter, error: BaseException | None = None) -> Solution:
    """The solution of a store just written; for a write that failed, an :class:`OutputError`
    with it is raised instead."""
    solution = open_store(writer.path)
    if isinstance(error, OSError):
        failure = OutputError([(writer.path, f"{error} (after {writer.count} states)")], [])
        failure.solution = solution
        raise failure from error
    return solution
