"""evolve(..., resume=...): a run stopped at T/2 continues to T with the numbers of one run to
T, bit for bit, for every flow and scheme, whatever stopped it, in memory and from a store."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import curveflow as cf
from curveflow.store import open_store

AU = cf.Redistribution(eps1=1.0, kappa1=2.0, kappa2=0.0, eps2=0.0)
LD = cf.Redistribution(eps1=1.0, kappa1=2.0, kappa2=0.0, eps2=1.0)

CASES: dict[str, tuple[Any, Any, dict[str, Any]]] = {
    "explicit": (cf.shapes.nonconvex(120), cf.CurvatureFlow(force=10.0), {"scheme": "explicit", "dt": 2e-6}),
    "semi-implicit, ω": (
        cf.shapes.nonconvex(120),
        cf.CurvatureFlow(force=10.0),
        {"scheme": "semi-implicit", "dt": 1e-4, "redistribution": cf.Redistribution(omega=1.0)},
    ),
    "fully implicit, prescribed α": (
        cf.shapes.ellipse(80),
        cf.CurvatureFlow(eps=1.0, force=1.0),
        {"scheme": "fully-implicit", "dt": 1e-3, "redistribution": cf.TangentialVelocity(0.5)},
    ),
    "higher-order, extrapolated, ω": (
        cf.shapes.nonconvex(120),
        cf.CurvatureFlow(force=10.0),
        {"dt": 1e-4, "initial_guess": "extrapolate", "redistribution": cf.Redistribution(omega=1.0)},
    ),
    "higher-order, clockwise": (
        cf.Curve(cf.shapes.ellipse(64).xy[::-1]),
        cf.CurvatureFlow(eps=1.0),
        {"dt": 1e-3},
    ),
    "surface diffusion, AU": (
        cf.shapes.ellipse(100),
        cf.SurfaceDiffusion(),
        {"dt": 1e-3, "redistribution": AU},
    ),
    "surface diffusion, structure-preserving": (
        cf.shapes.nonconvex(100),
        cf.SurfaceDiffusion(),
        {"dt": 1e-4, "scheme": "structure-preserving"},
    ),
    "surface diffusion, LD, Gauss-Seidel": (
        cf.shapes.ellipse(60),
        cf.SurfaceDiffusion(solver="gauss-seidel"),
        {"dt": 1e-3, "redistribution": LD},
    ),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("stopped_at", [9, 12])  # between two saves, and on one
def test_a_continued_run_is_one_run_bit_for_bit(case: str, stopped_at: int) -> None:
    curve, flow, options = CASES[case]
    steps, dt = 20, options["dt"]
    run = {**options, "save_every": 3}
    whole = cf.evolve(curve, flow, t_end=steps * dt, **run)
    half = cf.evolve(curve, flow, t_end=stopped_at * dt, **run)
    rest = cf.evolve(curve, flow, t_end=steps * dt, resume=half, **run)
    assert rest == whole  # states, diagnostics, counters with every step's solves
    assert rest.checkpoint is not None and whole.checkpoint is not None
    for name, values in whole.checkpoint["arrays"].items():
        assert np.array_equal(rest.checkpoint["arrays"][name], values), name
    # Stopped by the callback instead, then continued twice.
    stopped = cf.evolve(curve, flow, t_end=steps * dt, callback=lambda info: info.step == 5, **run)
    again = cf.evolve(curve, flow, t_end=stopped_at * dt, resume=stopped, **run)
    assert cf.evolve(curve, flow, t_end=steps * dt, resume=again, **run) == whole


def test_an_interrupt_and_a_breakdown_are_continued() -> None:
    curve, flow = cf.shapes.nonconvex(120), cf.CurvatureFlow(force=10.0)
    run = {"dt": 1e-4, "save_every": 4, "redistribution": cf.Redistribution(omega=1.0)}
    whole = cf.evolve(curve, flow, t_end=2e-3, **run)

    def interrupt(info: cf.StepInfo) -> None:
        if info.step == 11:
            raise KeyboardInterrupt

    with pytest.raises(cf.RunInterrupted) as caught:
        cf.evolve(curve, flow, t_end=2e-3, callback=interrupt, **run)
    partial = caught.value.solution
    assert partial is not None and partial.stats.steps == 11
    assert cf.evolve(curve, flow, t_end=2e-3, resume=partial, **run) == whole
    # Table 4.1's explicit run at the unstable step breaks down; continued from its last good
    # state, it breaks down again at the same step and time, with the same states before.
    unstable = {"scheme": "explicit", "dt": 6.25e-3, "save_every": 2}
    circle = cf.shapes.circle(160)
    with pytest.raises(cf.BreakdownError) as whole_run:
        cf.evolve(circle, cf.CurvatureFlow(), t_end=0.1, **unstable)
    early = cf.evolve(circle, cf.CurvatureFlow(), t_end=0.1, callback=lambda info: info.step == 5, **unstable)
    with pytest.raises(cf.BreakdownError) as continued:
        cf.evolve(circle, cf.CurvatureFlow(), t_end=0.1, resume=early, **unstable)
    assert (continued.value.step, continued.value.time) == (whole_run.value.step, whole_run.value.time)
    assert continued.value.solution == whole_run.value.solution
    # The breakdown's own partial solution, continued, breaks down at the same step again.
    partial = whole_run.value.solution
    assert partial is not None and partial.checkpoint is not None
    with pytest.raises(cf.BreakdownError) as again:
        cf.evolve(circle, cf.CurvatureFlow(), t_end=0.1, resume=partial, **unstable)
    assert again.value.step == whole_run.value.step


def test_a_store_is_continued_in_place(tmp_path: Path) -> None:
    curve, flow = cf.shapes.nonconvex(120), cf.CurvatureFlow(force=10.0)
    run = {
        "dt": 1e-4,
        "save_every": 3,
        "initial_guess": "extrapolate",
        "redistribution": cf.Redistribution(omega=1.0),
    }
    whole = cf.evolve(curve, flow, t_end=2e-3, **run)
    path = tmp_path / "run.nc"
    cf.evolve(curve, flow, t_end=1e-3, store=path, **run)
    rest = cf.evolve(curve, flow, t_end=2e-3, store=path, resume=path, **run)
    _same_as(rest, whole)
    _same_as(open_store(path), whole)


def _same_as(stored: cf.Solution, kept: cf.Solution) -> None:
    for name in ("times", "area", "polygon_area", "length", "spacing_ratio", "iterations"):
        assert np.array_equal(getattr(stored, name), getattr(kept, name)), name
    assert list(stored.curves) == list(kept.curves)
    assert (stored.stats.steps, stored.stats.solves) == (kept.stats.steps, kept.stats.solves)
    assert stored.stop_reason == kept.stop_reason


_KILLED = """
import sys, curveflow as cf
cf.evolve(cf.shapes.nonconvex(400), cf.CurvatureFlow(force=10.0), redistribution=cf.Redistribution(omega=1.0),
          initial_guess="extrapolate", dt=1e-6, t_end=float(sys.argv[2]), save_every=50, store=sys.argv[1])
"""


def test_a_killed_process_is_continued_from_its_store(
    tmp_path: Path, kill_once_stored: Callable[..., None]
) -> None:
    path, t_end = tmp_path / "killed.nc", 1.0
    kill_once_stored(_KILLED, path, 6, str(t_end))
    killed = len(open_store(path))
    # Continue to a time a little past the kill, and compare with one run to that time.
    end = (killed + 3) * 50e-6
    options = {
        "redistribution": cf.Redistribution(omega=1.0),
        "initial_guess": "extrapolate",
        "dt": 1e-6,
        "save_every": 50,
    }
    flow = cf.CurvatureFlow(force=10.0)
    rest = cf.evolve(cf.shapes.nonconvex(400), flow, t_end=end, store=path, resume=path, **options)
    whole = cf.evolve(cf.shapes.nonconvex(400), flow, t_end=end, **options)
    _same_as(rest, whole)


def test_what_a_continuation_refuses(tmp_path: Path) -> None:
    curve, flow = cf.shapes.circle(32), cf.CurvatureFlow()
    half = cf.evolve(curve, flow, dt=1e-3, t_end=5e-3)
    with pytest.raises(cf.InvalidParameterError, match=r"dt 0.001 there, 0.002 here"):
        cf.evolve(curve, flow, dt=2e-3, t_end=1e-2, resume=half)
    with pytest.raises(cf.InvalidParameterError, match=r"scheme 'higher-order' there, 'semi-implicit' here"):
        cf.evolve(curve, flow, scheme="semi-implicit", dt=1e-3, t_end=1e-2, resume=half)
    with pytest.raises(cf.InvalidParameterError, match=r"flow 'CurvatureFlow\(eps=1.0, force=0.0\)' there"):
        cf.evolve(curve, cf.CurvatureFlow(force=1.0), dt=1e-3, t_end=1e-2, resume=half)
    with pytest.raises(cf.InvalidParameterError, match="must end after the state it continues from"):
        cf.evolve(curve, flow, dt=1e-3, t_end=5e-3, resume=half)
    with pytest.raises(cf.InvalidParameterError, match="has 32 values where this run has 40"):
        cf.evolve(cf.shapes.circle(40), flow, dt=1e-3, t_end=1e-2, resume=half)
    with pytest.raises(cf.InvalidParameterError, match="leave store unset"):
        cf.evolve(curve, flow, dt=1e-3, t_end=1e-2, resume=half, store=tmp_path / "x.nc")
    path = tmp_path / "run.nc"
    cf.evolve(curve, flow, dt=1e-3, t_end=5e-3, store=path)
    with pytest.raises(cf.InvalidParameterError, match="continues in its own store"):
        cf.evolve(curve, flow, dt=1e-3, t_end=1e-2, resume=path)
    with pytest.raises(cf.InvalidParameterError, match=r"dt 0\.001 there"):
        cf.evolve(curve, flow, dt=2e-3, t_end=1e-2, resume=path, store=path)
    npz = cf.io.read_solution(half.write(tmp_path / "half.npz"))
    with pytest.raises(cf.InvalidParameterError, match="no checkpoint to continue from"):
        cf.evolve(curve, flow, dt=1e-3, t_end=1e-2, resume=npz)


def _noisy_circle() -> cf.Curve:
    """A circle with 2 % radial noise: the explicit scheme's adaptive run to 0.2 rejects a step
    on its error estimate (measured: 1 since it propagates its local extrapolation, 7 before), so
    the controller's state after a rejection is exercised."""
    radius = 1.0 + 0.02 * np.random.default_rng(1).standard_normal((200, 1))
    return cf.Curve(cf.shapes.circle(200).xy * radius)


ADAPTIVE = {
    "explicit, rejections": (
        _noisy_circle(),
        cf.CurvatureFlow(eps=1.0, force=0.5),
        {"scheme": "explicit"},
        0.2,
    ),
    "higher-order, save_at": (
        cf.shapes.nonconvex(120),
        cf.CurvatureFlow(force=10.0),
        {"rtol": 1e-4, "save_at": [0.004, 0.01]},
        0.02,
    ),
    "collapse": (cf.shapes.circle(64), cf.CurvatureFlow(eps=1.0), {"scheme": "semi-implicit"}, 1.0),
    "surface diffusion, structure-preserving": (cf.shapes.nonconvex(100), cf.SurfaceDiffusion(), {}, 0.01),
    "surface diffusion, paper's scheme": (
        cf.shapes.nonconvex(100),
        cf.SurfaceDiffusion(),
        {"scheme": "semi-implicit"},
        0.01,
    ),
}


@pytest.mark.parametrize("case", list(ADAPTIVE))
@pytest.mark.parametrize("stopped_at", [5, 6])  # between two saves, and on one
def test_an_adaptive_run_continues_bit_for_bit(case: str, stopped_at: int) -> None:
    """The checkpoint keeps the time, the proposed step and the error history: continued with
    the same t_end, the run takes the same steps, states, step sizes and rejections."""
    curve, flow, options, t_end = ADAPTIVE[case]
    run = {**options, "t_end": t_end, "save_every": 3}
    whole = cf.evolve(curve, flow, **run)
    assert whole.stats.steps > stopped_at + 5 and len(whole.stats.step_sizes) == whole.stats.steps
    stopped = cf.evolve(curve, flow, callback=lambda info: info.step == stopped_at, **run)
    assert stopped.stats.steps == stopped_at and stopped.checkpoint is not None
    assert stopped.checkpoint["numbers"]["adaptive_time"] == stopped.times[-1]
    rest = cf.evolve(curve, flow, resume=stopped, **run)
    assert rest == whole  # states, diagnostics, counters, step sizes and rejections
    assert rest.checkpoint is not None and whole.checkpoint is not None
    assert rest.checkpoint["numbers"] == whole.checkpoint["numbers"]
    for name, values in whole.checkpoint["arrays"].items():
        assert np.array_equal(rest.checkpoint["arrays"][name], values), name


def test_an_adaptive_breakdown_and_collapse_continued_end_as_they_did() -> None:
    """What a user gets who continues an adaptive run that ended early. A breakdown's partial
    solution holds the controller's last proposal, below the run's floor (1e-12 t_end): the
    continuation tries that step once (here it is accepted), and the next step breaks down again
    with the same cause at the same time to 1e-12 t_end, with the partial solution's states before
    it; a redistribution given to the continuation takes it on to t_end (here, where no segment
    could change by more than half its length in a step up to the breakdown, at t = 0.0083; before
    that limit the grid had degenerated beyond the redistribution's help: the semi-implicit run at
    rtol 0.3 this test took then broke down at step 644, now at 22, t = 0.022). A collapsed run,
    continued, is collapsed: the solution it continues, unchanged."""
    curve, flow = cf.shapes.nonconvex(120), cf.CurvatureFlow(force=10.0)
    run = {"scheme": "higher-order", "rtol": 0.02, "redistribution": None, "t_end": 0.05, "save_every": 50}
    with pytest.raises(cf.BreakdownError, match="the grid degenerated") as whole:
        cf.evolve(curve, flow, **run)
    partial = whole.value.solution
    assert partial is not None and partial.checkpoint is not None
    assert (whole.value.step, partial.stats.steps) == (23, 22)  # measured
    numbers = partial.checkpoint["numbers"]
    assert (
        0 < numbers["adaptive_proposed"] < 1e-12 * run["t_end"] and numbers["adaptive_after_rejection"] == 1
    )
    with pytest.raises(cf.BreakdownError, match="the grid degenerated") as again:
        cf.evolve(curve, flow, resume=partial, **run)
    assert again.value.step == whole.value.step + 1
    assert again.value.time == pytest.approx(whole.value.time, abs=1e-12 * run["t_end"])
    continued = again.value.solution
    assert continued is not None and continued.stats.steps == partial.stats.steps + 1
    # The breakdown's last state is off the save grid: the continuation's own last state takes its
    # place, as one run would have saved it.
    assert np.array_equal(continued.times[:-1], partial.times[:-1])
    assert 0 < continued.times[-1] - partial.times[-1] < 1e-12 * run["t_end"]
    assert continued.stats.rejected["degenerate"] == partial.stats.rejected["degenerate"] + 1
    redistributed = {**run, "redistribution": cf.Redistribution(omega=1.0)}
    rescued = cf.evolve(curve, flow, resume=partial, **redistributed)
    assert rescued.stop_reason == "t_end" and rescued.times[-1] == run["t_end"]
    circle = cf.shapes.circle(64)
    collapse = {"scheme": "semi-implicit", "t_end": 1.0}
    collapsed = cf.evolve(circle, cf.CurvatureFlow(eps=1.0), **collapse)
    assert collapsed.stop_reason == "collapsed" and collapsed.checkpoint is not None
    assert cf.evolve(circle, cf.CurvatureFlow(eps=1.0), resume=collapsed, **collapse) == collapsed


def test_an_interrupted_adaptive_run_and_its_store_continue_bit_for_bit(tmp_path: Path) -> None:
    curve, flow, options, t_end = ADAPTIVE["explicit, rejections"]
    run = {**options, "t_end": t_end, "save_every": 4}
    whole = cf.evolve(curve, flow, **run)
    assert whole.stats.rejected["error"] == 60  # measured (1 with error per step)

    def interrupt(info: cf.StepInfo) -> None:
        if info.step == 30:
            raise KeyboardInterrupt

    with pytest.raises(cf.RunInterrupted) as caught:
        cf.evolve(curve, flow, callback=interrupt, **run)
    partial = caught.value.solution
    assert partial is not None and partial.stats.steps == 30
    assert cf.evolve(curve, flow, resume=partial, **run) == whole
    # Streamed, stopped between two saves (step 30 is off the grid of 4), continued in place.
    path = tmp_path / "run.nc"
    cf.evolve(curve, flow, callback=lambda info: info.step == 30, store=path, **run)
    rest = cf.evolve(curve, flow, store=path, resume=path, **run)
    for stored in (rest, open_store(path)):
        _same_as(stored, whole)
        assert np.array_equal(stored.stats.step_sizes, whole.stats.step_sizes)
        assert stored.stats.rejected == whole.stats.rejected


def test_an_adaptive_run_continued_to_a_later_t_end_stays_within_its_tolerance() -> None:
    """Not bit for bit: the run to T/2 shortened its last step to land on T/2, and the run's
    span sets each step's share dt/T of the tolerance (error per unit step) and the iterations'
    (a tenth of it): the run to T/2 gave each step twice the share the run to T gives it, so it
    took fewer steps, and the continuation's errors add up to at most 1.5 tolerances (the run to
    T/2's one, the second half's half). The continuation is an adaptive run from T/2 with the
    controller's state, and its end lies within the tolerance of the run to T (measured on the
    nonconvex curve at rtol 1e-4: 1.3e-5 of the size R, 0.13 rtol, in 63 steps against 80)."""
    curve, flow = cf.shapes.nonconvex(120), cf.CurvatureFlow(force=10.0)
    whole = cf.evolve(curve, flow, t_end=0.02, rtol=1e-4)
    half = cf.evolve(curve, flow, t_end=0.01, rtol=1e-4)
    rest = cf.evolve(curve, flow, t_end=0.02, rtol=1e-4, resume=half)
    assert rest.times[-1] == whole.times[-1] == 0.02
    size = whole.length[-1] / (2 * np.pi)
    off = np.max(np.hypot(*(rest.curves[-1].xy - whole.curves[-1].xy).T)) / size
    assert 0.0 < off < 1e-4
    assert rest.stats.steps < whole.stats.steps


def test_what_an_adaptive_continuation_refuses() -> None:
    curve, flow = cf.shapes.circle(32), cf.CurvatureFlow()
    half = cf.evolve(curve, flow, t_end=0.05, rtol=1e-4)
    with pytest.raises(cf.InvalidParameterError, match=r"rtol 0\.0001 there, 0\.001 here"):
        cf.evolve(curve, flow, t_end=0.1, resume=half)
    with pytest.raises(cf.InvalidParameterError, match=r"dt None there, 0\.001 here"):
        cf.evolve(curve, flow, dt=1e-3, t_end=0.1, resume=half)
    with pytest.raises(cf.InvalidParameterError, match="must end after the state it continues from"):
        cf.evolve(curve, flow, t_end=0.05, rtol=1e-4, resume=half)
    fixed = cf.evolve(curve, flow, dt=1e-3, t_end=0.05)
    with pytest.raises(cf.InvalidParameterError, match=r"dt 0\.001 there, None here"):
        cf.evolve(curve, flow, t_end=0.1, resume=fixed)
