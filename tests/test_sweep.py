"""cf.sweep: a base run and the parameters that vary, on every executor, into one table."""

from __future__ import annotations

import concurrent.futures
import math
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import curveflow as cf
from curveflow.diagnostics import hausdorff

BASE = {
    "curve": {"shape": "circle", "n": 48},
    "flow": {"eps": 1.0, "force": 0.5},
    "solver": {"dt": 1e-3, "t_end": 0.05},
}
GRID = {"solver.dt": [2e-3, 1e-3], "curve.n": [32, 48], "solver.scheme": ["semi-implicit", "higher-order"]}


def _numbers(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns="seconds")


def test_a_grid_is_every_combination_in_order_and_each_row_is_the_run_itself() -> None:
    table = cf.sweep(BASE, GRID)
    assert len(table) == 8
    assert list(table.columns[:4]) == ["run", "solver.dt", "curve.n", "solver.scheme"]
    assert list(table["run"]) == list(range(8))
    # The last key varies fastest, as itertools.product.
    assert list(table["solver.scheme"][:2]) == ["semi-implicit", "higher-order"]
    assert list(table["curve.n"][:4]) == [32, 32, 48, 48]
    row = table.iloc[5]  # dt 1e-3, n 32, higher-order
    direct = cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(eps=1.0, force=0.5), dt=1e-3, t_end=0.05)
    assert row["stop_reason"] == "t_end" and row["error"] == ""
    assert row["area"] == direct.area[-1] and row["length"] == direct.length[-1]  # bit for bit
    assert row["steps"] == direct.stats.steps == 50 and row["solves"] == direct.stats.solves
    assert row["time"] == 0.05 and row["seconds"] > 0


def test_runs_as_a_list_and_a_table_replaced_whole() -> None:
    table = cf.sweep(
        BASE,
        runs=[{"redistribution": {"kind": "none"}}, {"redistribution": {"omega": 10.0}, "solver.dt": 5e-4}],
    )
    assert list(table["steps"]) == [50, 100]
    direct = cf.evolve(
        cf.shapes.circle(48),
        cf.CurvatureFlow(eps=1.0, force=0.5),
        redistribution=cf.Redistribution(omega=10.0),
        dt=5e-4,
        t_end=0.05,
    )
    assert table["length"][1] == direct.length[-1]


def test_threads_processes_and_an_executor_give_the_serial_numbers_bit_for_bit() -> None:
    serial = _numbers(cf.sweep(BASE, GRID))
    threads = _numbers(cf.sweep(BASE, GRID, executor="threads", workers=2))
    processes = _numbers(cf.sweep(BASE, GRID, executor="processes", workers=2, batch=3))
    with concurrent.futures.ThreadPoolExecutor(3) as pool:
        own = _numbers(cf.sweep(BASE, GRID, executor=pool))
    for other in (threads, processes, own):
        pd.testing.assert_frame_equal(serial, other, check_exact=True)


def test_a_failed_run_is_a_row_with_its_error_and_the_rest_go_on() -> None:
    # Two iterations at most cannot meet tol = 1e-14 on this curve: a ConvergenceError in step 1.
    table = cf.sweep(BASE, {"solver.max_iter": [100, 2], "solver.tol": [1e-14]})
    good, bad = table.iloc[0], table.iloc[1]
    assert good["stop_reason"] == "t_end" and good["error"] == ""
    assert bad["stop_reason"] == "" and bad["error"] == "ConvergenceError"
    assert "did not converge" in bad["message"]
    # The partial solution: the initial state, so its diagnostics are the initial curve's.
    assert bad["time"] == 0.0 and bad["steps"] == 0
    assert bad["polygon_area"] == pytest.approx(cf.shapes.circle(48).polygon_area, rel=1e-15)


def test_the_reference_columns_and_a_measure() -> None:
    # Concentric regular polygons at the same angles: the Hausdorff distance is the difference
    # of the radii; rotated by half a segment, r2 − r1·cos(π/n).
    r1, r2, n = 0.7, 1.3, 24
    inner, outer = cf.shapes.circle(n, radius=r1).xy, cf.shapes.circle(n, radius=r2).xy
    assert hausdorff(inner, outer) == pytest.approx(r2 - r1, rel=1e-14)
    turn = np.pi / n
    rotated = inner @ np.array([[np.cos(turn), np.sin(turn)], [-np.sin(turn), np.cos(turn)]])
    assert hausdorff(rotated, outer) == pytest.approx(r2 - r1 * np.cos(turn), rel=1e-14)
    # A fine run as the reference: the error falls at the higher-order scheme's second order in dt
    # (the nonconvex curve, where the scheme is not exact).
    base = {
        "curve": {"shape": "nonconvex", "n": 200},
        "flow": {"force": 10.0},
        "redistribution": {"omega": 1.0},
        "solver": {"t_end": 0.01},
    }
    reference = cf.evolve(
        cf.shapes.nonconvex(200),
        cf.CurvatureFlow(force=10.0),
        redistribution=cf.Redistribution(omega=1.0),
        dt=2.5e-5,
        t_end=0.01,
    )
    table = cf.sweep(
        base, {"solver.dt": [1e-3, 5e-4, 2.5e-4]}, reference=reference, measure=_measure, executor="threads"
    )
    errors = table["hausdorff"].to_numpy()
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.7), orders
    assert table["area_error"][2] == table["polygon_area"][2] - reference.curves[-1].polygon_area
    assert list(table["nodes"]) == [200, 200, 200]


def _measure(solution: cf.Solution) -> dict[str, float]:
    return {"nodes": solution.curves[-1].n}


def test_progress_goes_to_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    cf.sweep(BASE, {"solver.dt": [2e-3, 1e-3]}, progress=True)
    assert "sweep" in capsys.readouterr().err


def test_a_run_file_as_the_base(tmp_path: Path) -> None:
    np.savetxt(tmp_path / "curve.csv", cf.shapes.ellipse(40).xy, delimiter=",")
    run = tmp_path / "run.toml"
    run.write_text(
        '[curve]\nfile = "curve.csv"\n[solver]\ndt = 1e-3\nt_end = 0.01\n[output]\nformats = ["png"]\n',
        encoding="utf-8",
    )
    table = cf.sweep(run, {"flow.force": [0.0, 1.0]})
    assert list(table["stop_reason"]) == ["t_end", "t_end"]
    assert table["polygon_area"][1] > table["polygon_area"][0]
    assert not (tmp_path / "curveflow-out").exists()  # a sweep writes no run outputs


@pytest.mark.parametrize(
    ("grid", "runs", "message"),
    [
        ({"solver.dtt": [1e-3]}, None, r'sweep run 0, solver\.dtt: unknown key.*did you mean "dt"'),
        (
            {"solver.dt": [-1e-3]},
            None,
            r"sweep run 0, solver\.dt: \[solver\] dt = -0\.001: expected a finite number > 0",
        ),
        ({"curve.n": [32, 2]}, None, r"sweep run 1.*curve\.n"),
        ({"dt": [1e-3]}, None, "not a run-file key"),
        ({"output.dir": ["x"]}, None, "writes no run outputs"),
    ],
)
def test_a_bad_run_is_refused_before_any_runs(grid: dict, runs: list | None, message: str) -> None:
    with pytest.raises(cf.runfile.RunFileError, match=message):
        cf.sweep(BASE, grid, runs=runs)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"grid": {"solver.dt": []}}, "no runs"),
        ({"grid": {}}, "no runs"),
        ({"runs": []}, "no runs"),
        ({"grid": {"solver.dt": 1e-3}}, r"must be a list of values.*\[0\.001\]"),
        ({"grid": {"solver.dt": [1e-3]}, "runs": [{}]}, "either as grid="),
        ({}, "either as grid="),
        ({"grid": {"solver.dt": [1e-3]}, "executor": "gpu"}, "unknown executor 'gpu'"),
        ({"grid": {"solver.dt": [1e-3]}, "executor": 3}, "got int"),
        ({"grid": {"solver.dt": [1e-3]}, "executor": "threads", "workers": 0}, "workers must be"),
        ({"grid": {"solver.dt": [1e-3]}, "batch": 0}, "batch must be"),
    ],
)
def test_bad_sweep_options(options: dict, message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=message):
        cf.sweep(BASE, **options)


def _die_once(solution: cf.Solution) -> dict[str, float]:
    """Kills the worker process that runs it the first time (a marker file remembers)."""
    marker = Path(os.environ["CURVEFLOW_TEST_MARKER"])
    if not marker.exists():
        marker.write_text("died")
        os._exit(1)
    return {}


def _cli_on_a_scheduler(address: str, folder: Path) -> None:
    from curveflow import cli

    run = folder / "circles.toml"
    run.write_text(
        '[curve]\nshape = "circle"\nn = 32\n[solver]\nt_end = 0.01\n'
        '[sweep]\ngrid = {"solver.dt" = [1e-3, 2e-3]}\n'
    )
    assert cli.main(["sweep", str(run), "--scheduler", address, "--out", str(folder), "-q"]) == 0
    table = pd.read_csv(folder / "circles-sweep.csv", keep_default_na=False)
    assert list(table["steps"]) == [10, 5]


def test_dask_gives_the_serial_numbers_and_a_worker_that_dies_costs_a_retry(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    marker = tmp_path / "marker"
    os.environ["CURVEFLOW_TEST_MARKER"] = str(marker)
    serial = _numbers(cf.sweep(BASE, GRID))
    try:
        with (
            distributed.LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
            ) as c,
            distributed.Client(c) as client,
        ):
            pd.testing.assert_frame_equal(
                serial, _numbers(cf.sweep(BASE, GRID, executor=client)), check_exact=True
            )
            killed = cf.sweep(BASE, GRID, executor=client, measure=_die_once, batch=2)
            _cli_on_a_scheduler(c.scheduler_address, tmp_path)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
        del os.environ["CURVEFLOW_TEST_MARKER"]
    assert marker.read_text() == "died"
    pd.testing.assert_frame_equal(serial, _numbers(killed), check_exact=True)
    assert not math.isnan(killed["area"].sum())


def test_the_cli_runs_table_4_14s_higher_order_column_to_the_papers_digits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from curveflow import cli
    from curveflow.papers.balazovjech_mikula_2011_data import TABLES

    example = Path(__file__).resolve().parent.parent / "examples" / "sweeps" / "table-4.14-higher-order.toml"
    assert cli.main(["sweep", str(example), "--workers", "2", "--out", str(tmp_path), "-q"]) == 0
    out = capsys.readouterr().out
    assert "7 runs, 0 failed" in out
    table = pd.read_csv(tmp_path / "table-4.14-higher-order-sweep.csv", keep_default_na=False)
    printed = TABLES["4.14"].rows
    assert list(table["solver.dt"]) == [row[3] for row in printed]
    # The paper prints 7 significant digits: each area within half a unit of the last.
    for ours, row in zip(table["area"], printed, strict=True):
        assert abs(ours - row[4]) <= 5e-7, (ours, row)


def test_the_cli_refuses_a_bad_sweep_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from curveflow import cli

    bad = tmp_path / "bad.toml"
    bad.write_text('[curve]\nshape = "circle"\n[solver]\ndt = 1e-3\nt_end = 0.01\n[sweep]\ngird = {}\n')
    assert cli.main(["sweep", str(bad), "--out", str(tmp_path)]) == 2
    assert "[sweep] takes grid, runs, batch; got ['gird']" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["sweep", str(bad), "--workers", "0"])


def test_a_papers_tables_side_by_side_in_processes_print_the_same() -> None:
    from curveflow import papers

    serial = papers.reproduce("mikula-sevcovic-2005", full=False)
    started: list[str] = []
    parallel = papers.reproduce("mikula-sevcovic-2005", full=False, workers=2, progress=started.append)
    assert parallel == serial and "Table 5.4" in serial
    assert sorted(started) == [f"Table 5.{k} done" for k in range(1, 5)]
    with pytest.raises(cf.InvalidParameterError, match="workers"):
        papers.reproduce("mikula-sevcovic-2005", full=False, workers=0)
