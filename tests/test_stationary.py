"""The core's stopping rule "the curves have stopped moving" through the front end: evolve's
``stationary=``, the stop reason it records, files and stores that read it back, ``resume=``
of a run it stopped, and the run-file key. Its measure is tested in the core
(crates/curveflow/tests/stationary.rs); cf.segment's use of it in test_segmentation.py."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import curveflow as cf
from curveflow.io import read_solution
from curveflow.runfile import RunFileError, execute, resolve

GROWING = cf.CurvatureFlow(eps=0.0, force=0.3)
"""A circle of radius 10 grows at 0.3 a unit time (its 64-gon's nodes 0.1 % faster)."""


def _grow(**options: Any) -> cf.Solution:
    return cf.evolve(cf.shapes.circle(64, 10.0), GROWING, scheme="semi-implicit", dt=0.5, **options)


def test_a_run_stops_once_its_curve_moves_slower_than_tol() -> None:
    # Blocks of 2 time units and an even number of steps: the first holds steps 1-6, the
    # second 7-10, and the measure (0.3) is compared after step 10.
    stopped = _grow(t_end=40.0, stationary=(4.0, 0.31))
    assert stopped.stop_reason == cf.StopReason.STATIONARY == "stationary"
    assert (stopped.stats.steps, stopped.times[-1]) == (10, 5.0)
    assert stopped.settings["stationary"] == [4.0, 0.31]
    same = _grow(t_end=40.0, stationary=cf.StationaryStop(window=4.0, tol=0.31))
    assert same == stopped
    moving = _grow(t_end=40.0, stationary=cf.segmentation.StationaryStop(window=4.0, tol=0.29))
    assert moving.stop_reason == "t_end" and moving.times[-1] == 40.0


def test_an_adaptive_run_of_surface_diffusion_stops_round() -> None:
    # An ellipse relaxes to the circle of its area, long before t_end.
    ellipse = cf.shapes.ellipse(64, 2.0, 1.0)
    sol = cf.evolve(ellipse, cf.SurfaceDiffusion(), t_end=1000.0, stationary=(1.0, 1e-4))
    assert sol.stop_reason == "stationary" and 2.0 < sol.times[-1] < 100.0
    assert 1.0 < sol.isoperimetric_ratio[-1] < 1.001


def test_a_region_run_stops_after_its_curves_merged() -> None:
    # A tolerance no motion reaches stops as soon as two blocks of one layout are complete:
    # after the merge and the node counts' last change, not a window after the start.
    circle = cf.shapes.circle(64, 1.0)
    region = cf.Region([circle, cf.Curve(circle.xy + np.array([2.3, 0.0]))])
    flow = cf.CurvatureFlow(eps=0.05, force=1.0)
    options: dict[str, Any] = {
        "scheme": "semi-implicit",
        "redistribution": cf.Redistribution(omega=10.0),
        "dt": 0.01,
        "t_end": 10.0,
    }
    counts: list[tuple[float, tuple[int, ...]]] = []

    def layouts(info: cf.StepInfo) -> None:
        if not counts or counts[-1][1] != info.curve_nodes:
            assert info.curve_nodes is not None
            counts.append((info.time, info.curve_nodes))

    sol = cf.evolve(region, flow, stationary=(1.0, 1e300), callback=layouts, **options)
    assert sol.stop_reason == "stationary" and [e.kind for e in sol.events][:1] == ["merge"]
    changed = counts[-1][0]
    assert sol.events[0].time <= changed and changed + 1.0 <= sol.times[-1] < changed + 1.05
    # A resumed region run starts its blocks afresh: it stops a window later at the earliest.
    more = cf.evolve(region, flow, stationary=(1.0, 1e300), resume=sol, **(options | {"t_end": 20.0}))
    assert more.stop_reason == "stationary" and sol.times[-1] + 1.0 <= more.times[-1] < sol.times[-1] + 1.05
    assert more.stats.steps > sol.stats.steps


def test_a_run_the_rule_stopped_resumes_as_one_run() -> None:
    # Continued without the rule, it is the run that never had it, bit for bit.
    stopped = _grow(t_end=40.0, stationary=(4.0, 0.31))
    assert _grow(t_end=40.0, resume=stopped) == _grow(t_end=40.0)
    # Continued with it, its blocks start afresh from step 10: it stops again at step 20.
    again = _grow(t_end=40.0, stationary=(4.0, 0.31), resume=stopped)
    assert again.stop_reason == "stationary" and (again.stats.steps, again.times[-1]) == (20, 10.0)


def test_the_stop_reason_reads_back_from_files_and_stores(tmp_path: Path) -> None:
    stopped = _grow(t_end=40.0, stationary=(4.0, 0.31))
    back = read_solution(stopped.write(tmp_path / "run.npz"))
    assert back.stop_reason == cf.StopReason.STATIONARY and back.settings["stationary"] == [4.0, 0.31]
    one = cf.Region([cf.shapes.circle(64, 10.0)])
    region = cf.evolve(one, GROWING, dt=0.5, t_end=40.0, stationary=(4.0, 0.31))
    assert region.stop_reason == "stationary"
    assert str(np.load(region.write(tmp_path / "region.npz"))["stop_reason"]) == "stationary"
    pytest.importorskip("netCDF4")
    streamed = _grow(t_end=40.0, stationary=(4.0, 0.31), store=tmp_path / "run.nc")
    assert streamed.stop_reason == "stationary" and len(streamed) == len(stopped)
    stored = cf.store.open_store(tmp_path / "run.nc")
    assert stored.stop_reason == "stationary" and stored.times[-1] == 5.0
    # A store the rule stopped continues in place, without it, to t_end.
    resumed = _grow(t_end=40.0, store=tmp_path / "run.nc", resume=tmp_path / "run.nc")
    assert resumed.stop_reason == "t_end" and resumed.times[-1] == 40.0


@pytest.mark.parametrize(
    ("rule", "message"),
    [
        ((0.0, 0.1), "window = 0.0"),
        ((-1.0, 0.1), "window = -1.0"),
        ((4.0, float("nan")), "tol = nan"),
        ((4.0, float("inf")), "tol = inf"),
        ((4.0,), r"a \(window, tol\) pair"),
        ("4, 0.1", r"a \(window, tol\) pair"),
    ],
)
def test_a_rule_that_is_not_positive_is_refused(rule: Any, message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=message):
        _grow(t_end=1.0, stationary=rule)


RUN = """
[curve]
shape = "circle"
n = 64
radius = 10.0
[flow]
eps = 0.0
force = 0.3
[solver]
scheme = "semi-implicit"
dt = 0.5
t_end = 40.0
"""


def test_a_run_file_gives_the_rule_in_solver(tmp_path: Path) -> None:
    rule = "stationary = { window = 4.0, tol = 0.31 }"
    text = f'{RUN}{rule}\n[output]\ndir = {str(tmp_path)!r}\nformats = ["npz"]\n'
    spec = resolve(tomllib.loads(text))
    assert spec.sections["solver"]["stationary"] == {"window": 4.0, "tol": 0.31}
    # It prints back as it was given.
    printed = resolve(tomllib.loads(spec.to_toml()))
    assert printed.sections["solver"]["stationary"] == {"window": 4.0, "tol": 0.31}
    result = execute(spec)
    assert result.solution is not None and result.solution.stop_reason == "stationary"
    assert "stationary" not in resolve(tomllib.loads(RUN)).sections["solver"]


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("stationary = { window = 4.0 }", r"\[solver\] stationary = .*expected a table \{ window"),
        ("stationary = { window = 4.0, tol = 0.1, steps = 2 }", r"expected a table \{ window"),
        ("stationary = { window = 0.0, tol = 0.1 }", r"window and tol: expected a finite number > 0"),
        ("stationary = [4.0, 0.1]", r"expected a table"),
        ("stationary_window = 4.0", r"unknown key \[solver\] stationary_window.*did you mean \"stationary\""),
    ],
)
def test_a_run_file_rule_is_checked(line: str, message: str) -> None:
    with pytest.raises(RunFileError, match=message):
        resolve(tomllib.loads(RUN + line + "\n"))


def test_segment_calls_its_callback_every_step_beside_the_rule() -> None:
    yy, xx = np.mgrid[:64, :64]
    disk = ((yy - 30) ** 2 + (xx - 34) ** 2 < 15**2).astype(float)
    steps: list[int] = []
    result = cf.segment(disk, callback=lambda info: steps.append(info.step))
    # The first and the refining run stop by the rule; the final pass takes its fixed steps.
    assert result.first_run.stop_reason == result.stop_reason == "stationary"
    assert len(result.runs) == 3 and result.solution.stop_reason == "t_end"
    # Every step of every run, the ones the rule stopped at included.
    assert len(steps) == sum(run.stats.steps for run in result.runs)
    stopped = cf.segment(disk, callback=lambda info: info.step >= 3)
    assert stopped.first_run.stop_reason == "callback" and stopped.first_run.stats.steps == 3
