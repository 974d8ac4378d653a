"""Many runs from one description: a base run and the parameters that vary, run serially, on
threads, on processes or on a Dask cluster, and gathered into one table.

A run is described as a run file is (``docs/run-files.md``): tables ``curve``, ``flow``,
``redistribution`` and ``solver``. The parameters that vary are that file's dotted keys
(``"solver.dt"``, ``"curve.n"``, ``"flow.eps"``, ``"redistribution.omega"``,
``"solver.scheme"``, ``"curve.shape"``…), so every run is checked by the same rules, with the
same messages, as a run file, and all of them before the first one starts.

>>> import curveflow as cf
>>> base = {"curve": {"shape": "circle", "n": 32}, "flow": {"eps": 1.0, "force": 1.0},
...         "solver": {"t_end": 0.01}}
>>> table = cf.sweep(base, {"solver.dt": [1e-3, 5e-4]})
>>> table[["solver.dt", "stop_reason", "steps"]].to_string(index=False)
' solver.dt stop_reason  steps\\n    0.0010       t_end     10\\n    0.0005       t_end     20'
"""

from __future__ import annotations

import concurrent.futures
import copy
import itertools
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy.typing as npt

from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.diagnostics import hausdorff
from curveflow.errors import InvalidParameterError
from curveflow.evolve import evolve
from curveflow.runfile import RunFileError, RunSpec, _Origin, parse, read_text, resolve
from curveflow.solution import Solution

__all__ = ["EXECUTORS", "sweep"]

EXECUTORS = ("serial", "threads", "processes")
"""The executors named by a string; a :class:`concurrent.futures.Executor` or a
``dask.distributed.Client`` may be passed instead."""

SWEEP_KEYS = ("grid", "runs", "batch")
"""The keys of a sweep file's ``[sweep]`` table: the parameters that vary, as :func:`sweep`'s
``grid`` or ``runs``, and its ``batch``."""

Measure = Callable[[Solution], Mapping[str, float]]
"""A function of a run's :class:`Solution` giving more columns of its row (name → number)."""

# The columns every row has, after the run number and the parameters that vary.
_RESULT_COLUMNS = (
    "stop_reason",
    "error",
    "message",
    "time",
    "steps",
    "solves",
    "area",
    "polygon_area",
    "length",
    "spacing_ratio",
    "isoperimetric_ratio",
    "seconds",
)


@dataclass(frozen=True)
class _Run:
    """One run as a worker gets it: already resolved, so that a worker reads no file and
    repeats no check, and a picklable whole (curves, flows and redistributions pickle)."""

    index: int
    parameters: dict[str, Any]
    spec: RunSpec


def sweep(
    base: Mapping[str, Any] | str | os.PathLike[str],
    grid: Mapping[str, Sequence[Any]] | None = None,
    *,
    runs: Sequence[Mapping[str, Any]] | None = None,
    executor: str | concurrent.futures.Executor | Any = "serial",
    workers: int | None = None,
    batch: int | None = None,
    reference: Curve | Solution | npt.ArrayLike | None = None,
    measure: Measure | None = None,
    progress: bool = False,
) -> Any:
    """Runs ``base`` once for every combination of ``grid`` (or every entry of ``runs``) and
    returns one row per run as a :class:`pandas.DataFrame`, in the order of the runs.

    Parameters
    ----------
    base
        The run that the others vary: a run file's tables as a mapping (what ``tomllib``
        reads; ``[output]`` is ignored, a sweep writes its table only), or the path of a run
        file (its curve files are read relative to its folder). A file may carry a ``[sweep]``
        table with ``grid`` or ``runs`` (and ``batch``), used where the call gives neither:
        such a file is what ``curveflow sweep`` runs.
    grid
        Dotted run-file keys and the values each takes; the runs are every combination, the
        last key varying fastest (as :func:`itertools.product`). A table may be replaced
        whole: ``{"redistribution": [{"kind": "none"}, {"omega": 10.0}]}``.
    runs
        Instead of ``grid``: the runs as a list of ``{dotted key: value}`` mappings.
    executor
        ``"serial"`` (default), ``"threads"`` (a run releases Python's interpreter lock, so
        threads use several cores), ``"processes"``, a :class:`concurrent.futures.Executor`,
        or a ``dask.distributed.Client`` (``pip install "curveflow[dask]"``). The numbers are
        the same, bit for bit, whatever runs them; only ``seconds`` differs.
    workers
        Threads or processes of a named executor (default: the CPU count).
    batch
        Runs per task (default 1), so that many short runs do not each pay an executor's
        overhead per task (Dask's is milliseconds).
    reference
        A curve (or a :class:`Solution`, whose last state is taken) that every run's last
        state is compared with: columns ``hausdorff`` (the symmetric Hausdorff distance of
        the two polygons' nodes to the other polygon), ``area_error`` and ``length_error``
        (this run's polygon area and length minus the reference's).
    measure
        A function of a run's :class:`Solution` returning more columns (name → number). For
        processes and Dask it must pickle (a module-level function, not a lambda).
    progress
        A progress bar on stderr over the runs as they finish (needs tqdm).

    Returns
    -------
    pandas.DataFrame
        ``run`` (the run's number), one column per varied key, then ``stop_reason``
        (``"t_end"``, ``"collapsed"``, ``"callback"``, ``"stationary"``, or empty for a run that
        failed),
        ``error`` and ``message`` (the exception's class and text of a failed run, else
        empty), the last good state's ``time``, ``area``, ``polygon_area``, ``length``,
        ``spacing_ratio`` and ``isoperimetric_ratio`` (of a failed run too, where it got
        that far), ``steps``, ``solves``, ``seconds`` (the run's wall time), and the
        reference and measure columns. A run that fails is a row with its error; the
        others go on.

    Raises
    ------
    RunFileError
        A key or value that is not a valid run, naming the run and the key; nothing has run.
    InvalidParameterError
        An empty grid, ``grid`` and ``runs`` together, an unknown executor, ``workers`` or
        ``batch`` below 1.
    """
    pandas = require("pandas", extra="sweep", purpose="a sweep's table")
    data, origin, table = _base(base)
    if grid is None and runs is None:
        grid, runs = table.get("grid"), table.get("runs")
    batch = table.get("batch", 1) if batch is None else batch
    varied = _runs(grid, runs)
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise InvalidParameterError(f"batch must be a whole number >= 1, got {batch!r}")
    jobs = [_Run(k, params, _resolve(data, origin, k, params)) for k, params in enumerate(varied)]
    target = _reference(reference)
    batches = [jobs[k : k + batch] for k in range(0, len(jobs), batch)]
    bar = _progress(len(jobs)) if progress else None
    rows: list[dict[str, Any]] = []
    try:
        for done in _execute(executor, workers, batches, target, measure):
            rows += done
            if bar is not None:
                bar.update(len(done))
    finally:
        if bar is not None:
            bar.close()
    rows.sort(key=lambda row: row["run"])
    columns = ["run", *dict.fromkeys(key for params in varied for key in params), *_RESULT_COLUMNS]
    extra = [c for row in rows for c in row if c not in columns]
    return pandas.DataFrame(rows, columns=[*columns, *dict.fromkeys(extra)])


def _base(
    base: Mapping[str, Any] | str | os.PathLike[str],
) -> tuple[dict[str, Any], _Origin, dict[str, Any]]:
    """The base run's tables, where they come from, and a sweep file's ``[sweep]`` table."""
    if isinstance(base, Mapping):
        data, origin = copy.deepcopy(dict(base)), _Origin("sweep base")
    else:
        path = Path(os.path.expanduser(os.fspath(base)))
        text = read_text(path).removeprefix("\ufeff")  # as loads reads it, for the line numbers
        data = parse(text, str(path))
        origin = _Origin(str(path), text, {}, path.resolve().parent)
    data.pop("output", None)
    table = data.pop("sweep", {})
    if not isinstance(table, dict) or not set(table) <= set(SWEEP_KEYS):
        unknown = sorted(set(table) - set(SWEEP_KEYS)) if isinstance(table, dict) else table
        raise RunFileError(f"{origin.where('sweep')}: [sweep] takes {', '.join(SWEEP_KEYS)}; got {unknown!r}")
    return data, origin, table


def _runs(
    grid: Mapping[str, Sequence[Any]] | None, runs: Sequence[Mapping[str, Any]] | None
) -> list[dict[str, Any]]:
    if (grid is None) == (runs is None):
        # Neither, or both: an empty grid ({}) counts as given, and is refused below.
        raise InvalidParameterError(
            "give the parameters that vary either as grid= (every combination) or as runs= (a list)"
        )
    if runs is not None:
        out = [dict(run) for run in runs]
    else:
        assert grid is not None
        values = []
        for key, options in grid.items():
            if isinstance(options, (str, bytes)) or not isinstance(options, Iterable):
                raise InvalidParameterError(
                    f"grid[{key!r}] must be a list of values, got {options!r} (write [{options!r}] for one)"
                )
            values.append(list(options))
        out = [dict(zip(grid, combo, strict=True)) for combo in itertools.product(*values)] if grid else []
    if not out:
        raise InvalidParameterError(
            "the sweep has no runs: the grid needs at least one key and every list of it a value, "
            "runs= at least one run (for a single run, call curveflow.evolve)"
        )
    return out


def _resolve(data: dict[str, Any], origin: _Origin, index: int, params: Mapping[str, Any]) -> RunSpec:
    run = copy.deepcopy(data)
    for key, value in params.items():
        parts = str(key).split(".")
        if not all(parts) or len(parts) > 2 or (len(parts) == 1 and not isinstance(value, Mapping)):
            raise RunFileError(
                f"sweep run {index}: {key!r} is not a run-file key: write table.key (e.g. solver.dt), "
                "or a table name with a mapping to replace the table"
            )
        if parts[0] == "output":
            raise RunFileError(f"sweep run {index}: {key!r}: a sweep writes no run outputs, only its table")
        if len(parts) == 1:
            run[parts[0]] = dict(value)
        else:
            table = run.setdefault(parts[0], {})
            if not isinstance(table, dict):
                raise RunFileError(f"sweep run {index}: {parts[0]} is not a table in the base run")
            table[parts[1]] = value
    sweep_origin = _Origin(
        f"{origin.name} (sweep run {index}: {_describe(params)})",
        origin.text,
        {str(key): f"sweep run {index}," for key in params},
        origin.base,
    )
    spec = resolve(run, origin=sweep_origin)
    if spec.is_region:
        # Its rows (the last curve's distance to a reference, the measure) are of one curve's run.
        raise RunFileError(
            f"sweep run {index}: a sweep varies runs of one curve; this one is a region run "
            '([curve] curves or region, or [solver] topology other than "off"): run it with curveflow run'
        )
    return spec


def _describe(params: Mapping[str, Any]) -> str:
    return ", ".join(f"{key} = {value!r}" for key, value in params.items())


def _reference(reference: Curve | Solution | npt.ArrayLike | None) -> Curve | None:
    if reference is None:
        return None
    if isinstance(reference, Solution):
        return reference.curves[-1]
    return reference if isinstance(reference, Curve) else Curve(reference)


def _progress(total: int) -> Any:
    require("tqdm", extra="cli", purpose="a sweep's progress bar")
    from curveflow._progress import Finished

    return Finished(total, desc="sweep", unit="run", file=sys.stderr, delay=0.0)


def _execute(
    executor: Any,
    workers: int | None,
    batches: list[list[_Run]],
    reference: Curve | None,
    measure: Measure | None,
) -> Iterator[list[dict[str, Any]]]:
    """The rows of each batch, as batches finish."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidParameterError(f"workers must be a whole number >= 1, got {workers!r}")
    if isinstance(executor, str):
        if executor == "serial":
            for runs in batches:
                yield _run_batch(runs, reference, measure)
            return
        pools = {
            "threads": concurrent.futures.ThreadPoolExecutor,
            "processes": concurrent.futures.ProcessPoolExecutor,
        }
        if executor not in pools:
            raise InvalidParameterError(
                f"unknown executor {executor!r}: choose {', '.join(map(repr, EXECUTORS))}, "
                "or pass a concurrent.futures.Executor or a dask.distributed.Client"
            )
        with pools[executor](max_workers=workers or os.cpu_count() or 1) as pool:
            yield from _on_futures(pool, batches, reference, measure)
        return
    if _is_dask_client(executor):
        distributed = require("distributed", extra="dask", purpose="a sweep on Dask")
        futures = [executor.submit(_run_batch, runs, reference, measure, pure=False) for runs in batches]
        for future in distributed.as_completed(futures):
            yield future.result()
        return
    if isinstance(executor, concurrent.futures.Executor):
        yield from _on_futures(executor, batches, reference, measure)
        return
    raise InvalidParameterError(
        f"executor must be one of {', '.join(map(repr, EXECUTORS))}, a concurrent.futures.Executor "
        f"or a dask.distributed.Client, got {type(executor).__name__}"
    )


def _on_futures(
    pool: concurrent.futures.Executor,
    batches: list[list[_Run]],
    reference: Curve | None,
    measure: Measure | None,
) -> Iterator[list[dict[str, Any]]]:
    futures = [pool.submit(_run_batch, runs, reference, measure) for runs in batches]
    try:
        for future in concurrent.futures.as_completed(futures):
            yield future.result()
    finally:
        for future in futures:
            future.cancel()


def _is_dask_client(executor: Any) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed" and hasattr(executor, "submit")


def _run_batch(runs: list[_Run], reference: Curve | None, measure: Measure | None) -> list[dict[str, Any]]:
    """The rows of ``runs``; module-level so that processes and Dask workers can unpickle it."""
    return [_run_one(run, reference, measure) for run in runs]


def _run_one(run: _Run, reference: Curve | None, measure: Measure | None) -> dict[str, Any]:
    spec = run.spec
    row: dict[str, Any] = {"run": run.index, **run.parameters}
    start = time.perf_counter()
    solution: Solution | None
    try:
        result = evolve(spec.curve, spec.flow, redistribution=spec.redistribution, **spec.evolve_options)
        assert isinstance(result, Solution)  # a region run is refused when the sweep is made
        solution = result
        row |= {"stop_reason": str(solution.stop_reason), "error": "", "message": ""}
    except Exception as err:  # a failed run is a row with its error; the sweep goes on
        solution = getattr(err, "solution", None)
        row |= {"stop_reason": "", "error": type(err).__name__, "message": str(err)}
    row["seconds"] = time.perf_counter() - start
    row |= _diagnostics(solution)
    if solution is not None and len(solution) > 0:
        last = solution.curves[-1]
        if reference is not None:
            row |= {
                "hausdorff": hausdorff(last.xy, reference.xy),
                "area_error": float(solution.polygon_area[-1]) - reference.polygon_area,
                "length_error": float(solution.length[-1]) - reference.length,
            }
        if measure is not None:
            row |= {str(k): v for k, v in measure(solution).items()}
    return row


def _diagnostics(solution: Solution | None) -> dict[str, Any]:
    names = ("area", "polygon_area", "length", "spacing_ratio", "isoperimetric_ratio")
    if solution is None or len(solution) == 0:
        return {"time": math.nan, "steps": 0, "solves": 0} | dict.fromkeys(names, math.nan)
    out: dict[str, Any] = {"time": float(solution.times[-1])}
    out |= {"steps": solution.stats.steps, "solves": solution.stats.solves}
    return out | {name: float(getattr(solution, name)[-1]) for name in names}
