"""Pictures: the right curves and series are drawn, files are written, matplotlib stays lazy."""

from __future__ import annotations

import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import curveflow as cf
from curveflow import plot

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures() -> Iterator[None]:
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def solution() -> cf.Solution:
    return cf.evolve(
        cf.shapes.nonconvex(400),
        cf.CurvatureFlow(eps=1.0, force=10.0),
        redistribution=cf.Redistribution(omega=1.0),
        dt=2e-4,
        t_end=0.01,
        save_every=5,
    )


def test_importing_curveflow_does_not_import_matplotlib() -> None:
    code = (
        "import sys, curveflow, curveflow.io, curveflow.plot, curveflow.runfile, curveflow.cli\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib was imported'\n"
        "assert not {'svgpathtools', 'xarray', 'tqdm', 'skimage'} & set(sys.modules)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_snapshot_indices_spread_in_time() -> None:
    times = np.linspace(0.0, 1.0, 101)
    assert plot.snapshot_indices(times, 5) == [0, 25, 50, 75, 100]
    assert plot.snapshot_indices(times[:3], 5) == [0, 1, 2]
    assert plot.snapshot_indices([0.0, 0.01, 0.02, 1.0], 2) == [0, 3]
    with pytest.raises(cf.InvalidParameterError, match="snapshots = 0"):
        plot.snapshot_indices(times, 0)


def test_plot_draws_the_chosen_snapshots(solution: cf.Solution) -> None:
    ax = solution.plot(snapshots=3)
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["t = 0", "t = 0.005", "t = 0.01"]
    for line, k in zip(lines, [0, 5, 10], strict=True):
        x, y = line.get_data()
        np.testing.assert_array_equal(x[:-1], solution.curves[k].x)
        assert (x[-1], y[-1]) == (x[0], y[0])
        assert line.get_markevery() == 4
    assert ax.get_aspect() == 1.0
    assert "every 4th node marked" in ax.get_title()
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["t = 0", "t = 0.005", "t = 0.01"]


def test_plot_into_given_axes_without_markers(solution: cf.Solution) -> None:
    _, ax = plt.subplots()
    assert solution.plot(ax=ax, snapshots=2, nodes=False) is ax
    assert all(line.get_marker() in ("None", None, "") for line in ax.get_lines())
    assert plot.plot_curve(cf.shapes.circle(12), nodes=3).get_lines()[0].get_markevery() == 3


def test_plot_diagnostics_series(solution: cf.Solution) -> None:
    fig = solution.plot_diagnostics()
    axes = fig.get_axes()
    assert [ax.get_ylabel() for ax in axes] == ["length L", "area A", "L² / (4πA)", "min / max local length"]
    expected = [
        [solution.length],
        [solution.area, solution.polygon_area],
        [solution.isoperimetric_ratio],
        [solution.spacing_ratio],
    ]
    for ax, series in zip(axes, expected, strict=True):
        for line, values in zip(ax.get_lines(), series, strict=True):
            np.testing.assert_array_equal(line.get_xdata(), solution.times)
            np.testing.assert_array_equal(line.get_ydata(), values)


def test_plot_diagnostics_says_why_a_figure_eight_has_no_isoperimetric_ratio() -> None:
    eight = cf.evolve(cf.shapes.figure_eight(64), cf.SurfaceDiffusion(), dt=1e-4, t_end=1e-3)
    assert np.all(eight.isoperimetric_ratio == np.inf)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        axes = eight.plot_diagnostics().get_axes()
    assert [t.get_text() for t in axes[2].texts] == ["infinite: the signed area vanishes"]
    assert all(not ax.texts for i, ax in enumerate(axes) if i != 2)


def test_write_pictures(tmp_path: Path, solution: cf.Solution) -> None:
    snapshots = plot.write_snapshots(solution, tmp_path / "s.png", dpi=50)
    diagnostics = plot.write_diagnostics(solution, tmp_path / "d.png", dpi=50)
    with Image.open(snapshots) as a, Image.open(diagnostics) as b:
        assert a.format == b.format == "PNG"
        assert b.size == (450, 300)
        assert a.size[0] == 375


def test_animate_gif(tmp_path: Path, solution: cf.Solution) -> None:
    path = solution.animate(tmp_path / "run.gif", frames=4, dpi=40, fps=5)
    with Image.open(path) as gif:
        assert gif.n_frames == 4
        assert gif.size == (240, 240)
        assert gif.info["duration"] == 200


def test_animate_formats(tmp_path: Path, solution: cf.Solution) -> None:
    from matplotlib import animation

    with pytest.raises(cf.InvalidParameterError, match=r"cannot animate to 'run.avi'.*\.gif or \.mp4"):
        solution.animate(tmp_path / "run.avi")
    if animation.writers.is_available("ffmpeg"):
        assert solution.animate(tmp_path / "run.mp4", frames=3, dpi=40).stat().st_size > 0
    else:
        with pytest.raises(cf.InvalidParameterError, match="needs ffmpeg"):
            solution.animate(tmp_path / "run.mp4")


def test_one_state_solution_can_be_drawn(tmp_path: Path) -> None:
    sol = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.1, t_end=0.0)
    assert len(sol.plot().get_lines()) == 1
    assert len(sol.plot_diagnostics().get_axes()) == 4
    with Image.open(sol.animate(tmp_path / "one.gif", dpi=30)) as gif:
        assert gif.n_frames == 1
