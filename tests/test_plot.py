"""Pictures: the right curves and series are drawn, files are written, matplotlib stays lazy."""

from __future__ import annotations

import copy
import math
import re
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


def exactly(message: str) -> str:
    """A ``match=`` pattern for the whole of ``message``, taken literally."""
    return f"^{re.escape(message)}$"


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
    # The first and the last state are always among them, so one would have been two.
    for count in (0, 1):
        expected = exactly(f"snapshots = {count} is not allowed: it must be an integer >= 2")
        with pytest.raises(cf.InvalidParameterError, match=expected):
            plot.snapshot_indices(times, count)
    with pytest.raises(
        cf.InvalidParameterError, match=exactly("frames = 1 is not allowed: it must be an integer >= 2")
    ):
        plot.snapshot_indices(times, 1, name="frames")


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
    # No invented y range: the panel has neither y ticks nor y tick labels, only its label and the text.
    assert list(axes[2].get_yticks()) == []
    assert axes[2].get_yticklabels() == []
    assert axes[2].get_ylabel() == "L² / (4πA)"
    assert (axes[2].texts[0].get_ha(), axes[2].texts[0].get_va()) == ("center", "center")
    assert all(len(ax.get_yticks()) > 0 for i, ax in enumerate(axes) if i != 2)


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

    with pytest.raises(
        cf.InvalidParameterError, match=r"cannot animate to 'run.avi'.*path must be \.gif or \.mp4"
    ):
        solution.animate(tmp_path / "run.avi")
    with pytest.raises(
        cf.InvalidParameterError, match=r"cannot animate to 'run'.*path must be \.gif or \.mp4"
    ):
        solution.animate(tmp_path / "run")
    # Pillow reads "..gif" as a name without an extension (os.path.splitext), as we do.
    with pytest.raises(
        cf.InvalidParameterError, match=r"cannot animate to '\.\.gif'.*path must be \.gif or \.mp4"
    ):
        solution.animate(tmp_path / "..gif")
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


def test_animate_frames_last_one_over_fps(tmp_path: Path, solution: cf.Solution) -> None:
    with Image.open(solution.animate(tmp_path / "slow.gif", frames=2, dpi=20, fps=2)) as gif:
        assert gif.info["duration"] == 500


@pytest.mark.parametrize("fps", [0, -1, 2.5, math.nan, math.inf, "12", True])
def test_animate_refuses_an_fps_that_is_not_a_positive_integer(
    tmp_path: Path, solution: cf.Solution, fps: object
) -> None:
    expected = exactly(f"fps = {fps!r} is not allowed: it must be an integer >= 1")
    with pytest.raises(cf.InvalidParameterError, match=expected):
        solution.animate(tmp_path / "run.gif", fps=fps, frames=2)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("frames", [0, 1, -3, 2.5])
def test_animate_names_frames_when_refusing_a_frame_count(
    tmp_path: Path, solution: cf.Solution, frames: object
) -> None:
    expected = exactly(f"frames = {frames!r} is not allowed: it must be an integer >= 2")
    with pytest.raises(cf.InvalidParameterError, match=expected):
        solution.animate(tmp_path / "run.gif", frames=frames)
    assert not list(tmp_path.iterdir())


def test_plot_refuses_an_unknown_colormap(solution: cf.Solution) -> None:
    how = (
        "give a registered name such as 'viridis' (sorted(matplotlib.colormaps) lists them all) "
        "or a matplotlib.colors.Colormap"
    )
    with pytest.raises(
        cf.InvalidParameterError, match=exactly(f"cmap = 12 is not a matplotlib colormap: {how}")
    ):
        solution.plot(cmap=12)
    with pytest.raises(cf.InvalidParameterError, match=r"^cmap = 'virdis' is not .*: did you mean 'viridis'"):
        solution.plot(cmap="virdis")
    with pytest.raises(cf.InvalidParameterError, match=re.escape(how)):
        solution.plot(cmap="nope")
    assert plt.get_fignums() == [], "a figure was made before the arguments were checked"
    first = solution.plot(cmap="plasma", snapshots=2).get_lines()[0]
    np.testing.assert_allclose(
        matplotlib.colors.to_rgba(first.get_color()), matplotlib.colormaps["plasma"](0.0)
    )


def test_plot_takes_a_colormap_object(solution: cf.Solution) -> None:
    magma = matplotlib.colormaps["magma"].reversed()
    lines = solution.plot(cmap=magma, snapshots=2).get_lines()
    np.testing.assert_allclose(matplotlib.colors.to_rgba(lines[0].get_color()), magma(0.0))
    np.testing.assert_allclose(matplotlib.colors.to_rgba(lines[1].get_color()), magma(0.9))
    plt.close("all")
    with pytest.raises(
        cf.InvalidParameterError, match=r"^cmap = <class 'matplotlib.colors.Colormap'> is not a"
    ):
        solution.plot(cmap=matplotlib.colors.Colormap)
    assert plt.get_fignums() == []


@pytest.mark.parametrize("snapshots", [0, 1, -2, 2.5, [0, 99], True])
def test_plot_refuses_a_snapshot_count_that_is_not_an_integer_of_at_least_2(
    tmp_path: Path, solution: cf.Solution, snapshots: object
) -> None:
    expected = exactly(f"snapshots = {snapshots!r} is not allowed: it must be an integer >= 2")
    with pytest.raises(cf.InvalidParameterError, match=expected):
        solution.plot(snapshots=snapshots)
    with pytest.raises(cf.InvalidParameterError, match=expected):
        plot.write_snapshots(solution, tmp_path / "s.png", snapshots=snapshots)
    assert plt.get_fignums() == []
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("nodes", [0, -1, 2.5, None, "3"])
def test_drawing_refuses_a_bad_node_step(tmp_path: Path, solution: cf.Solution, nodes: object) -> None:
    expected = exactly(f"nodes = {nodes!r} is not allowed: give True, False or an integer step k >= 1")
    with pytest.raises(cf.InvalidParameterError, match=expected):
        solution.plot(nodes=nodes)
    with pytest.raises(cf.InvalidParameterError, match=expected):
        plot.plot_curve(solution.curves[0], nodes=nodes)
    with pytest.raises(cf.InvalidParameterError, match=expected):
        solution.animate(tmp_path / "run.gif", nodes=nodes, frames=2)
    assert plt.get_fignums() == []
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("dpi", [0, -5, math.nan, math.inf])
def test_writers_refuse_a_dpi_that_is_not_a_positive_finite_number(
    tmp_path: Path, solution: cf.Solution, dpi: float
) -> None:
    expected = exactly(f"dpi = {dpi!r} is not allowed: it must be a finite number > 0")
    panels = [("t = 0", [(solution.curves[0], "")])]
    for write in (
        lambda: plot.write_snapshots(solution, tmp_path / "s.png", dpi=dpi),
        lambda: plot.write_diagnostics(solution, tmp_path / "d.png", dpi=dpi),
        lambda: plot.write_panels(panels, tmp_path / "p.png", dpi=dpi),
        lambda: solution.animate(tmp_path / "run.gif", dpi=dpi, frames=2),
    ):
        with pytest.raises(cf.InvalidParameterError, match=expected):
            write()
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["a.xyz", "a", "a.gif.bak", "..png"])
def test_writers_refuse_an_extension_matplotlib_cannot_save(
    tmp_path: Path, solution: cf.Solution, name: str
) -> None:
    formats = ", ".join(
        f".{ext}" for ext in sorted(matplotlib.figure.Figure().canvas.get_supported_filetypes())
    )
    assert {".pdf", ".png", ".svg"} < set(formats.split(", "))
    why = "the extension of path must be one matplotlib can write"
    expected = exactly(f"cannot save a picture as {name!r}: {why}: {formats}")
    panels = [("t = 0", [(solution.curves[0], "")])]
    for write in (
        lambda: plot.write_snapshots(solution, tmp_path / name),
        lambda: plot.write_diagnostics(solution, tmp_path / name),
        lambda: plot.write_panels(panels, tmp_path / name),
    ):
        with pytest.raises(cf.InvalidParameterError, match=expected):
            write()
    assert not list(tmp_path.iterdir())


def test_writers_take_any_extension_matplotlib_can_save(tmp_path: Path, solution: cf.Solution) -> None:
    assert (
        plot.write_diagnostics(solution, tmp_path / "d.SVG", dpi=20).read_text().lstrip().startswith("<?xml")
    )
    with Image.open(plot.write_snapshots(solution, tmp_path / "s.jpg", snapshots=2, dpi=20)) as jpeg:
        assert jpeg.format == "JPEG"


def test_write_panels_checks_its_layout(tmp_path: Path) -> None:
    panels = [("circle", [(cf.shapes.circle(12), "")])]
    for columns in (0, -1, 1.5):
        expected = exactly(f"columns = {columns!r} is not allowed: it must be an integer >= 1")
        with pytest.raises(cf.InvalidParameterError, match=expected):
            plot.write_panels(panels, tmp_path / "p.png", columns=columns)
    for size in (0, -1.0, math.nan):
        expected = exactly(f"panel_size = {size!r} is not allowed: it must be a finite number > 0")
        with pytest.raises(cf.InvalidParameterError, match=expected):
            plot.write_panels(panels, tmp_path / "p.png", panel_size=size)
    assert not list(tmp_path.iterdir())
    # More columns than panels are cut to the panels: one panel of 2 inches at 25 dpi.
    with Image.open(plot.write_panels(panels, tmp_path / "p.png", columns=3, panel_size=2.0, dpi=25)) as png:
        assert png.size == (50, 50)


def test_write_panels_says_what_a_panel_is(tmp_path: Path, solution: cf.Solution) -> None:
    curve = solution.curves[0]
    panels = "panels must be a list of panels, each (title, [(curve, label), ...]), got"
    expected = f"{panels} Solution; write_snapshots(sol, path) draws a run's curves"
    with pytest.raises(cf.InvalidParameterError, match=exactly(expected)):
        plot.write_panels(solution, tmp_path / "p.png")  # type: ignore[arg-type]
    with pytest.raises(cf.InvalidParameterError, match=exactly(f"{panels} Curve")):
        plot.write_panels(curve, tmp_path / "p.png")  # type: ignore[arg-type]
    panel = (
        "a panel is (title, [(curve, label), ...]), a str title and a list of curves with their legend labels"
    )
    for bad, kinds in (
        ((curve, ""), "(Curve, str)"),
        (("t = 0", curve), "(str, Curve)"),
        ([3, []], "[int, list]"),
    ):
        with pytest.raises(cf.InvalidParameterError, match=exactly(f"panels[1] is {kinds}: {panel}")):
            plot.write_panels([("t = 0", [(curve, "")]), bad], tmp_path / "p.png")  # type: ignore[list-item]
    entry = "expected (curve, label), a curveflow.Curve and its str legend label ('' for none)"
    for wrong, kinds in (
        (curve, "Curve"),
        ((curve, None), "(Curve, NoneType)"),
        (("a", curve), "(str, Curve)"),
    ):
        with pytest.raises(cf.InvalidParameterError, match=exactly(f"panels[0] curve 1 is {kinds}: {entry}")):
            plot.write_panels([("t = 0", [(curve, "a"), wrong])], tmp_path / "p.png")  # type: ignore[list-item]
    assert not list(tmp_path.iterdir())
    assert plt.get_fignums() == []


def test_a_solution_without_states_is_refused(tmp_path: Path, solution: cf.Solution) -> None:
    empty = copy.copy(solution)
    empty.times, empty.curves = solution.times[:0], []
    expected = exactly("the solution has no saved states: there is nothing to draw")
    for draw in (
        empty.plot,
        empty.plot_diagnostics,
        lambda: empty.animate(tmp_path / "run.gif"),
        lambda: plot.write_snapshots(empty, tmp_path / "s.png"),
        lambda: plot.write_diagnostics(empty, tmp_path / "d.png"),
    ):
        with pytest.raises(cf.InvalidParameterError, match=expected):
            draw()
    assert plt.get_fignums() == []
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("flow", "shown", "title"),
    [
        (cf.SurfaceDiffusion(), "SurfaceDiffusion(solver='direct'), semi-implicit scheme, n = 100", 1),
        (
            cf.SurfaceDiffusion(solver="gauss-seidel"),
            "SurfaceDiffusion(solver='gauss-seidel', tol=1e-10, max_sweeps=100000),\n"
            "semi-implicit scheme, n = 100",
            2,
        ),
    ],
    ids=["direct", "gauss-seidel"],
)
def test_titles_fit_the_picture_and_name_only_the_settings_that_apply(
    flow: cf.SurfaceDiffusion, shown: str, title: int
) -> None:
    """A surface-diffusion title ran past the left edge of the snapshot picture (about 90 characters
    on one line) and listed the Gauss–Seidel tol and max_sweeps for the direct solve too."""
    from matplotlib.figure import Figure

    redistribution = cf.Redistribution(eps1=1.0, kappa1=1.0, kappa2=1.0)
    sol = cf.evolve(cf.shapes.nonconvex(100), flow, redistribution=redistribution, dt=1e-6, t_end=2e-6)
    fig = Figure(figsize=plot._snapshot_size(sol), dpi=150, layout="constrained")
    ax = plot.plot_solution(sol, fig.add_subplot())
    assert ax.get_title() == f"{shown}\n(every node marked)"
    assert len(ax.get_title().splitlines()) == title + 1
    fig.draw_without_rendering()
    box = ax.title.get_window_extent()
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width
    assert sol.plot_diagnostics().get_suptitle() == shown
