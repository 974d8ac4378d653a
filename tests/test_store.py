"""Streaming a run to a store: the same states as a run that keeps them, flat memory, and what
a breakdown, a stop, a killed process and a full disk leave in the file."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import curveflow as cf
from curveflow.store import StoreError, StoreWriter, open_store

SERIES = ("times", "area", "polygon_area", "length", "spacing_ratio", "iterations", "isoperimetric_ratio")


def _same_states(streamed: cf.Solution, kept: cf.Solution) -> None:
    for name in SERIES:
        assert np.array_equal(getattr(streamed, name), getattr(kept, name)), name
    assert len(streamed.curves) == len(kept.curves)
    assert streamed.curves == kept.curves and kept.curves == streamed.curves  # bit for bit
    assert (streamed.stop_reason, streamed.reoriented, streamed.rotation_index, streamed.scheme) == (
        kept.stop_reason,
        kept.reoriented,
        kept.rotation_index,
        kept.scheme,
    )
    s, k = streamed.stats, kept.stats
    assert (s.steps, s.solves, s.condition_violations, s.halvings, s.sweeps) == (
        k.steps,
        k.solves,
        k.condition_violations,
        k.halvings,
        k.sweeps,
    )
    assert len(s.step_solves) == 0  # per step, so not kept by a store (memory stays flat)
    assert str(streamed.flow) == str(kept.flow)


RUNS = {
    "higher-order, AU": (
        lambda: cf.shapes.nonconvex(200),
        cf.CurvatureFlow(force=10.0),
        {"redistribution": cf.Redistribution(omega=1.0), "dt": 1e-4, "t_end": 0.01, "save_every": 7},
    ),
    "fully implicit, clockwise": (
        lambda: cf.Curve(cf.shapes.ellipse(64).xy[::-1]),
        cf.CurvatureFlow(eps=1.0, force=0.5),
        {"scheme": "fully-implicit", "dt": 1e-3, "t_end": 0.05, "save_every": 10},
    ),
    "surface diffusion, AU": (
        lambda: cf.shapes.ellipse(100),
        cf.SurfaceDiffusion(),
        {
            "redistribution": cf.Redistribution(eps1=1.0, kappa1=2.0, kappa2=0.0, eps2=0.0),
            "dt": 1e-3,
            "t_end": 0.2,
        },
    ),
}


@pytest.mark.parametrize("case", list(RUNS))
def test_a_streamed_run_has_the_states_of_a_kept_one_bit_for_bit(case: str, tmp_path: Path) -> None:
    curve, flow, options = RUNS[case]
    kept = cf.evolve(curve(), flow, **options)  # type: ignore[arg-type]
    streamed = cf.evolve(curve(), flow, store=tmp_path / "run.nc", **options)  # type: ignore[arg-type]
    _same_states(streamed, kept)
    _same_states(open_store(tmp_path / "run.nc"), kept)
    xarray = pytest.importorskip("xarray")
    with xarray.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.attrs["complete"] == 1 and ds.attrs["stop"] == "t_end"
        assert np.array_equal(ds["x"].values[-1], kept.curves[-1].x)


def test_an_existing_store_is_refused_unless_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "run.nc"
    run = {"dt": 1e-3, "t_end": 0.01, "store": path}
    first = cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), **run)  # type: ignore[arg-type]
    with pytest.raises(StoreError, match="exists: pass overwrite=True"):
        cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), **run)  # type: ignore[arg-type]
    assert open_store(path).times[-1] == first.times[-1]  # the refused run left it alone
    second = cf.evolve(cf.shapes.circle(48), cf.CurvatureFlow(), overwrite=True, **run)  # type: ignore[arg-type]
    assert second.curves[0].n == 48
    with pytest.raises(StoreError, match="does not exist: create it first"):
        cf.evolve(
            cf.shapes.circle(32), cf.CurvatureFlow(), dt=1e-3, t_end=0.01, store=tmp_path / "no" / "r.nc"
        )


def test_a_run_refused_before_its_first_step_leaves_no_store(tmp_path: Path) -> None:
    with pytest.raises(cf.InvalidParameterError):
        cf.evolve(
            cf.shapes.circle(32), cf.CurvatureFlow(), dt=1e-3, t_end=0.01, tol=-1.0, store=tmp_path / "r.nc"
        )
    with pytest.raises(cf.InvalidParameterError):
        cf.evolve(
            cf.shapes.circle(32),
            cf.CurvatureFlow(),
            dt=1e-3,
            t_end=0.01,
            initial_guess="x",
            store=tmp_path / "r.nc",
        )
    assert not (tmp_path / "r.nc").exists()


def test_files_that_are_not_stores_are_refused(tmp_path: Path) -> None:
    text = tmp_path / "notes.nc"
    text.write_text("hello")
    with pytest.raises(StoreError, match="not a netCDF file"):
        open_store(text)
    with pytest.raises(StoreError, match="no such store"):
        open_store(tmp_path / "missing.nc")
    pytest.importorskip("xarray")
    other = tmp_path / "other.nc"
    cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), dt=1e-3, t_end=0.01).write(other)
    with pytest.raises(StoreError, match="not a curveflow store"):
        open_store(other)


def test_a_new_store_appears_at_its_path_only_once_its_first_state_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Until then it is made under a hidden name beside it, so that a reader never opens a
    header without its variables; afterwards it is the only file there."""
    path = tmp_path / "run.nc"
    seen: list[tuple[bool, str]] = []
    append = StoreWriter.append

    def watched(self: StoreWriter, *args: Any) -> None:
        if not seen:
            seen.append((self.target.exists(), self.path.name))
        append(self, *args)

    monkeypatch.setattr(StoreWriter, "append", watched)
    cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), dt=1e-3, t_end=0.01, store=path)
    assert seen == [(False, f".run.nc.{os.getpid()}.part.nc")]
    assert len(open_store(path)) == 11 and [p.name for p in tmp_path.iterdir()] == ["run.nc"]


def test_a_store_read_while_it_is_made_is_refused_as_incomplete(tmp_path: Path) -> None:
    """A reader that opens a store between its header and its variables (a run that polls its own
    store, a kill while the store is made) gets a StoreError, not netCDF's IndexError."""
    netcdf = pytest.importorskip("netCDF4")
    path = tmp_path / "half.nc"
    cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), dt=1e-3, t_end=0.01, store=path)
    assert len(open_store(path)) == 11
    with (
        netcdf.Dataset(path) as whole,
        netcdf.Dataset(tmp_path / "part.nc", "w", format="NETCDF3_64BIT_OFFSET") as part,
    ):
        part.setncatts(whole.__dict__)
        part.createDimension("state", None)
        part.createVariable("time", "f8", ("state",))
    with pytest.raises(StoreError, match=r"an incomplete store, without 'solves'.*run again"):
        open_store(tmp_path / "part.nc")


def test_a_breakdown_and_a_stop_are_in_the_store(tmp_path: Path) -> None:
    # Table 4.1's unstable explicit row breaks down; the store keeps the states up to it.
    path = tmp_path / "crash.nc"
    with pytest.raises(cf.BreakdownError) as caught:
        cf.evolve(
            cf.shapes.circle(160), cf.CurvatureFlow(), scheme="explicit", dt=6.25e-3, t_end=0.1, store=path
        )
    err = caught.value
    with pytest.raises(cf.BreakdownError) as again:
        cf.evolve(cf.shapes.circle(160), cf.CurvatureFlow(), scheme="explicit", dt=6.25e-3, t_end=0.1)
    kept = again.value
    assert err.solution is not None and kept.solution is not None
    _same_states(err.solution, kept.solution)
    assert err.solution.stop_reason is None and err.solution.times[-1] == err.time
    stopped = cf.evolve(
        cf.shapes.circle(32),
        cf.CurvatureFlow(),
        dt=1e-3,
        t_end=1.0,
        callback=lambda i: i.step == 5,
        store=tmp_path / "s.nc",
    )
    assert stopped.stop_reason == "callback" and stopped.times[-1] == pytest.approx(5e-3, rel=1e-12)


_LONG_RUN = """
import sys, curveflow as cf
cf.evolve(cf.shapes.nonconvex(400), cf.CurvatureFlow(force=10.0), redistribution=cf.Redistribution(omega=1.0),
          dt=1e-6, t_end=1.0, save_every=50, store=sys.argv[1])
"""


def test_a_killed_process_leaves_every_state_it_saved_readable(
    tmp_path: Path, kill_once_stored: Callable[..., None]
) -> None:
    path = tmp_path / "killed.nc"
    kill_once_stored(_LONG_RUN, path, 5)
    partial = open_store(path)
    assert partial.stop_reason is None and len(partial) >= 5
    # The states in the file are those of a run that keeps them, bit for bit.
    kept = cf.evolve(
        cf.shapes.nonconvex(400),
        cf.CurvatureFlow(force=10.0),
        redistribution=cf.Redistribution(omega=1.0),
        dt=1e-6,
        t_end=float(partial.times[-1]),
        save_every=50,
    )
    assert np.array_equal(partial.times, kept.times)
    assert list(partial.curves) == list(kept.curves)


_FULL_DISK = """
import resource, signal, sys, curveflow as cf
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead
resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
try:
    cf.evolve(cf.shapes.circle(1000), cf.CurvatureFlow(), dt=1e-5, t_end=0.01, store=sys.argv[1])
except cf.OutputError as err:
    print(type(err.__cause__).__name__, len(err.solution), err.solution.times[-1], err)
"""


def test_a_full_disk_is_an_output_error_with_the_states_written(tmp_path: Path) -> None:
    path = tmp_path / "full.nc"
    done = subprocess.run(
        [sys.executable, "-c", _FULL_DISK, str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    cause, states, last, message = done.stdout.split(" ", 3)
    # 200 kB holds the header and 12 states of 1000 nodes (16 kB each) at most.
    assert cause == "OSError" and 1 <= int(states) <= 12
    assert f"after {states} states" in message and str(path) in message
    partial = open_store(path)
    assert len(partial) == int(states) and partial.times[-1] == float(last)


def test_the_soak_keeps_memory_flat() -> None:
    """The memory of a streamed run does not grow with its saved states (the soak benchmark
    runs 10^6 steps; this is its short form): the resident size after 4000 saved states of 1000
    nodes (32 MB of states) is within 8 MB of that after 400."""
    script = textwrap.dedent(
        """
        import resource, sys, tempfile, os, curveflow as cf
        def rss(): return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        with tempfile.TemporaryDirectory() as d:
            sizes = []
            for k, steps in enumerate((400, 4000)):
                cf.evolve(cf.shapes.circle(1000), cf.CurvatureFlow(force=1.0), scheme="semi-implicit",
                          dt=1e-6, t_end=steps * 1e-6, store=os.path.join(d, f"r{k}.nc"))
                sizes.append(rss())
        print(sizes[1] - sizes[0])
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) < 8 * 2**20


def test_a_run_file_streams_to_its_store_and_the_cli_resumes_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from curveflow import cli

    run = tmp_path / "long.toml"
    run.write_text(
        '[curve]\nshape = "nonconvex"\nn = 150\n[flow]\nforce = 10.0\n[redistribution]\nomega = 1.0\n'
        '[solver]\ndt = 1e-4\nt_end = 1e-3\nsave_every = 3\n[output]\nformats = ["csv"]\nstore = true\n',
        encoding="utf-8",
    )
    out = ["--out", str(tmp_path), "-q"]
    assert cli.main(["run", str(run), "--resume", *out]) == 2  # nothing to continue yet
    assert "long-store.nc does not exist" in capsys.readouterr().err
    assert cli.main(["run", str(run), *out]) == 0
    assert "long-store.nc" in capsys.readouterr().out
    assert cli.main(["run", str(run), "--set", "solver.t_end=2e-3", "--resume", *out]) == 0
    whole = cf.evolve(
        cf.shapes.nonconvex(150),
        cf.CurvatureFlow(force=10.0),
        redistribution=cf.Redistribution(omega=1.0),
        dt=1e-4,
        t_end=2e-3,
        save_every=3,
    )
    stored = open_store(tmp_path / "long-store.nc")
    assert np.array_equal(stored.times, whole.times) and list(stored.curves) == list(whole.curves)
    assert stored.stats.steps == 20 and stored.stop_reason == "t_end"
    # Without the store the .npz limit applies as before; with it, only formats holding every state.
    big = run.read_text().replace("t_end = 1e-3", "t_end = 1e3").replace("save_every = 3", "save_every = 1")
    run.write_text(big.replace("max_saved_mb", "x"), encoding="utf-8")
    assert cli.main(["run", str(run), "--dry-run", *out]) == 0
    run.write_text(big.replace('formats = ["csv"]', 'formats = ["npz"]'), encoding="utf-8")
    assert cli.main(["run", str(run), "--dry-run", *out]) == 2
    assert "max_saved_mb" in capsys.readouterr().err


def _noisy_circle() -> cf.Curve:
    """A circle with 2 % radial noise: the explicit scheme's adaptive run to 0.2 rejects 7 steps
    on their error estimate (measured)."""
    radius = 1.0 + 0.02 * np.random.default_rng(1).standard_normal((200, 1))
    return cf.Curve(cf.shapes.circle(200).xy * radius)


@pytest.mark.parametrize("save_every", [1, 7])
def test_a_streamed_adaptive_run_keeps_its_step_sizes_rejections_and_settings(
    save_every: int, tmp_path: Path
) -> None:
    options = {"scheme": "explicit", "t_end": 0.2, "save_every": save_every, "save_at": [0.05, 0.1]}
    flow = cf.CurvatureFlow(eps=1.0, force=0.5)
    kept = cf.evolve(_noisy_circle(), flow, **options)
    assert kept.stats.rejected["error"] > 0 and len(kept.stats.step_sizes) == kept.stats.steps
    path = tmp_path / "run.nc"
    for streamed in (cf.evolve(_noisy_circle(), flow, store=path, **options), open_store(path)):
        _same_states(streamed, kept)
        assert np.array_equal(streamed.stats.step_sizes, kept.stats.step_sizes)
        assert streamed.stats.rejected == kept.stats.rejected
        assert streamed.settings == kept.settings and streamed.settings["save_at"] == [0.05, 0.1]


def test_a_killed_adaptive_run_keeps_its_rejections_and_step_sizes_to_its_last_state(
    tmp_path: Path, kill_once_stored: Callable[..., None]
) -> None:
    """A store the run did not close reads its counters, rejections included, from its newest
    checkpoint, and its step sizes from the states it holds."""
    path = tmp_path / "killed.nc"
    kill_once_stored(_ADAPTIVE_RUN, path, 4)
    stored = open_store(path)
    assert stored.stop_reason is None and len(stored) >= 4
    assert len(stored.stats.step_sizes) == stored.stats.steps
    np.testing.assert_allclose(np.cumsum(stored.stats.step_sizes)[9::10], stored.times[1:], rtol=1e-12)


_ADAPTIVE_RUN = """
import sys, curveflow as cf
cf.evolve(cf.shapes.nonconvex(400), cf.CurvatureFlow(force=10.0), scheme="explicit", t_end=1.0,
          rtol=1e-6, save_every=10, store=sys.argv[1])
"""


def test_more_steps_between_saves_than_a_row_holds_widen_the_rows_and_lose_none(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A store's rows of step sizes start INITIAL_STEPS_BETWEEN wide (a record has a fixed width);
    a state with more steps since the one before widens them, by rewriting the store into a wider
    file renamed onto it: every step size reads back, equal to the run's kept in memory."""
    monkeypatch.setattr(cf.store, "INITIAL_STEPS_BETWEEN", 4)
    # Stretches of 8 to about 90 steps between the saves: the rows widen 4 -> 8 -> ... as needed.
    options = {
        "scheme": "explicit",
        "t_end": 0.2,
        "save_every": 10**6,
        "save_at": [1e-4, 3e-4, 2e-3, 0.02, 0.1],
    }
    flow = cf.CurvatureFlow(eps=1.0, force=0.5)
    kept = cf.evolve(_noisy_circle(), flow, **options)
    path = tmp_path / "run.nc"
    streamed = cf.evolve(_noisy_circle(), flow, store=path, **options)
    assert streamed.stats.steps == kept.stats.steps == 301
    assert np.array_equal(streamed.stats.step_sizes, kept.stats.step_sizes)
    assert streamed.stats.rejected == kept.stats.rejected == {"error": 54}
    assert np.array_equal(streamed.times, kept.times) and streamed.curves[-1] == kept.curves[-1]
    stretches = np.diff(np.searchsorted(np.cumsum(kept.stats.step_sizes), kept.times, side="right"))
    netcdf = pytest.importorskip("netCDF4")
    with netcdf.Dataset(path) as file:
        width = len(file.dimensions["steps_between"])
    assert 4 < max(stretches) <= width < 2 * max(stretches), (stretches, width)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no copy left beside it
    # A continuation of the widened store goes on writing into it, bit for bit.
    stopped = cf.evolve(
        _noisy_circle(), flow, store=tmp_path / "cut.nc", callback=lambda i: i.step == 300, **options
    )
    assert stopped.stats.steps == 300
    rest = cf.evolve(_noisy_circle(), flow, store=tmp_path / "cut.nc", resume=tmp_path / "cut.nc", **options)
    assert np.array_equal(rest.stats.step_sizes, kept.stats.step_sizes)
