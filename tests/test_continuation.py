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
