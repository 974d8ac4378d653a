"""The ``curveflow`` command end to end, through a subprocess; every bad input exits 2 naming the problem."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

import curveflow as cf
from curveflow import cli, runfile
from curveflow.cli import DEMO_RUN
from curveflow.io import read_solution, write_curve

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ENV = {**os.environ, "MPLBACKEND": "Agg"}

BASE_RUN = """\
[curve]
shape = "ellipse"
n = 32

[flow]
eps = 1.0
force = 0.5

[redistribution]
omega = 1.0

[solver]
dt = 1e-3
t_end = 0.005

[output]
formats = ["npz", "csv"]
"""


def curveflow(*args: str | Path, cwd: Path, home: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Runs the command (``home``: the home folder ``~`` stands for)."""
    return subprocess.run(
        [sys.executable, "-m", "curveflow.cli", *map(str, args)],
        cwd=cwd,
        env=ENV if home is None else {**ENV, "HOME": str(home)},
        capture_output=True,
        text=True,
        timeout=120,
    )


def run_file(folder: Path, text: str = BASE_RUN, name: str = "run.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_demo_writes_pictures_animation_and_diagnostics(tmp_path: Path) -> None:
    result = curveflow("demo", "--out", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "area   = 3.784484" in result.stdout  # paper 1, Table 4.14: the gold-standard area at T = 0.02
    assert "length = 8.481218" in result.stdout
    for name in ("demo.png", "demo-diagnostics.png", "demo.gif", "demo.csv"):
        assert (tmp_path / "out" / name).stat().st_size > 0
        assert str(tmp_path / "out" / name) in result.stdout
    diagnostics = np.genfromtxt(tmp_path / "out" / "demo.csv", delimiter=",", names=True)
    assert diagnostics["time"][-1] == 0.02
    assert len(diagnostics) == 41
    assert "steps/s" not in result.stderr  # no progress bar when stderr is not a terminal


def test_demo_is_a_valid_run_file() -> None:
    spec = runfile.loads(DEMO_RUN, name="demo")
    assert spec.sections["curve"] == {"shape": "nonconvex", "n": 3200, "resample": None}
    assert spec.sections["solver"]["dt"] == 1.25e-5


def exact_formats() -> list[str]:
    return ["csv", "txt", "json", "geojson", "svg", "npy", "npz"]


@pytest.mark.parametrize("fmt", exact_formats())
def test_run_from_each_curve_format(tmp_path: Path, fmt: str) -> None:
    curve = cf.shapes.nonconvex(60)
    source = write_curve(curve, tmp_path / f"curve.{fmt}")
    text = BASE_RUN.replace('shape = "ellipse"\nn = 32', f'file = "{source.name}"')
    result = curveflow("run", run_file(tmp_path, text), "--out", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    sol = read_solution(tmp_path / "out" / "run.npz")
    assert sol.curves[0] == curve
    assert sol.times[-1] == 0.005


def test_run_from_an_image_with_resampling(tmp_path: Path) -> None:
    skimage_io = pytest.importorskip("skimage.io")
    rows, cols = np.mgrid[0:80, 0:80]
    skimage_io.imsave(
        tmp_path / "disk.png", ((rows - 40) ** 2 + (cols - 40) ** 2 < 25**2).astype(np.uint8) * 255
    )
    text = BASE_RUN.replace('shape = "ellipse"\nn = 32', 'file = "disk.png"\nlevel = 0.5\nresample = 64')
    text = text.replace("dt = 1e-3\nt_end = 0.005", "dt = 1.0\nt_end = 5.0")
    result = curveflow("run", run_file(tmp_path, text), "--out", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    sol = read_solution(tmp_path / "out" / "run.npz")
    assert sol.curves[0].n == 64
    assert abs(sol.polygon_area[0] / (np.pi * 25**2) - 1.0) < 0.03


def test_dry_run_prints_the_resolved_run(tmp_path: Path) -> None:
    result = curveflow(
        "run", run_file(tmp_path), "--dry-run", "--set", "solver.scheme=semi-implicit", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    resolved = tomllib.loads(result.stdout)
    assert list(resolved) == list(runfile.SECTIONS)
    assert resolved["curve"] == {"shape": "ellipse", "n": 32, "a": 2.0, "b": 1.0}
    assert resolved["flow"] == {"kind": "curvature", "eps": 1.0, "force": 0.5}
    assert resolved["redistribution"] == {
        "kind": "mikula-sevcovic",
        "eps1": 1.0,
        "kappa1": 1.0,
        "kappa2": 0.0,
        "eps2": 0.0,
    }
    assert resolved["solver"] == {
        "scheme": "semi-implicit",
        "dt": 1e-3,
        "t_end": 0.005,
        "save_every": 1,
        "tol": 1e-8,
        "max_iter": 100,
        "initial_guess": "extrapolate",
        "condition": "count",
    }
    assert resolved["output"]["dir"] == str(tmp_path / "curveflow-out")
    assert "# resample: not set" in result.stdout
    assert not (tmp_path / "curveflow-out").exists()
    again = curveflow("run", run_file(tmp_path, result.stdout, "resolved.toml"), "--dry-run", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert again.stdout.splitlines()[1:] == result.stdout.splitlines()[1:]


def test_set_replaces_a_table_and_prescribes_alpha(tmp_path: Path) -> None:
    result = curveflow(
        "run",
        run_file(tmp_path),
        "--dry-run",
        "--set",
        "redistribution={kind='prescribed', alpha='sin(2*pi*i/n)'}",
        "--set",
        "output.formats=gif",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    resolved = tomllib.loads(result.stdout)
    assert resolved["redistribution"] == {"kind": "prescribed", "alpha": "sin(2*pi*i/n)"}
    assert resolved["output"]["formats"] == ["gif"]


def papers_available() -> bool:
    try:
        from curveflow.papers import reproduce  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not papers_available(), reason="curveflow.papers.reproduce is not in this tree yet")
def test_reproduce_a_cheap_table(tmp_path: Path) -> None:
    result = curveflow("reproduce", "balazovjech-mikula-2011", "--table", "4.13", "--fast", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "Table 4.13" in result.stdout
    assert "9.400042e-03" in result.stdout  # the paper's n = 10 uniform area error, printed beside ours
    bad = curveflow("reproduce", "balazovjech-mikula-2011", "--table", "4.99", cwd=tmp_path)
    assert bad.returncode == 2
    assert "unknown table '4.99'" in bad.stderr
    unknown = curveflow("reproduce", "balazovjech-mikula-2010", cwd=tmp_path)
    assert unknown.returncode == 2
    assert 'did you mean "balazovjech-mikula-2011"' in unknown.stderr


def test_shapes_and_version(tmp_path: Path) -> None:
    shapes = curveflow("shapes", cwd=tmp_path)
    assert shapes.returncode == 0
    for name, (params, _) in cf._core.shape_catalog():
        assert name in shapes.stdout
        for param, default in params:
            assert f"{param} = {default:g}" in shapes.stdout
    version = subprocess.run(
        [sys.executable, "-m", "curveflow", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    assert version.stdout.strip() == f"curveflow {cf.__version__}"


def write(folder: Path, name: str, content: str | bytes) -> Path:
    path = folder / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


def image_without_contour(folder: Path) -> Path:
    skimage_io = pytest.importorskip("skimage.io")
    image = np.zeros((20, 20), dtype=np.uint8)
    image[5:15, 5:15] = 255
    skimage_io.imsave(folder / "square.png", image, check_contrast=False)
    return folder / "square.png"


BAD_INPUTS = {
    "unknown key": (["--set", "solver.dtt=1"], 'unknown key [solver] dtt; did you mean "dt"?'),
    "unknown key in the file": (
        [],
        'run.toml:10: unknown key [redistribution] omgea; did you mean "omega"?',
    ),
    "wrong type": (["--set", 'solver.dt="abc"'], '[solver] dt = "abc": expected a number > 0'),
    "wrong type in a list": (["--set", "output.formats=[1]"], "formats = [1]: expected a string"),
    "unknown scheme": (
        ["--set", "solver.scheme=explict"],
        'unknown scheme "explict"; did you mean "explicit"?',
    ),
    "value out of range": (
        ["--set", "flow.eps=-1"],
        "error: --set flow.eps: [flow]: eps = -1.0 is not allowed",
    ),
    "missing key": (["--set", "solver={dt=1e-3}"], "[solver] needs t_end (a number >= 0)"),
    "a required key misspelt": (
        ["--set", "solver={dt=1e-3, t_ned=0.01}"],
        "[solver] needs t_end (a number >= 0); did you misspell it as t_ned (--set solver",
    ),
    "an optional key misspelt": (
        ["--set", "solver={dtt=1e-3, t_end=0.01}"],
        'unknown key [solver] dtt; did you mean "dt"?',
    ),
    "unknown shape parameter": (
        ["--set", "curve.radius=2"],
        'unknown key [curve] radius (allowed with shape "ellipse"',
    ),
    "malformed --set": (["--set", "dt"], "expected section.key=value"),
    "missing curve file": (["--set", "curve={file='missing.csv'}"], "missing.csv: no such file"),
    "malformed CSV line": (["--set", "curve={file='bad.csv'}"], "bad.csv, line 3: 'oops' is not a number"),
    "GeoJSON without a polygon": (
        ["--set", "curve={file='points.geojson'}"],
        "no Polygon or closed LineString",
    ),
    "SVG without a closed path": (["--set", "curve={file='open.svg'}"], "no closed path among its 1 path"),
    "image without a contour at the level": (
        ["--set", "curve={file='square.png', level=2.0}"],
        "square.png: no closed contour at level 2 (grey values",
    ),
    "output directory cannot be written": (["--out", "a-file/sub"], "cannot write there"),
    "mp4 without ffmpeg": (["--set", "output.formats=['mp4']"], "mp4 needs ffmpeg"),
    "node count beyond the machine's integers": (
        ["--set", "curve.n=99999999999999999999"],
        "--set curve.n: [curve] n = 99999999999999999999: expected an integer >= 4 and <= 100_000_000 "
        "(the most nodes a curve may have)",
    ),
    "node count above the cap": (
        ["--set", "curve.n=1000000000000", "--dry-run"],
        "[curve] n = 1000000000000: expected an integer >= 4 and <= 100_000_000",
    ),
    "resample above the cap": (
        ["--set", "curve.resample=1000000000000"],
        "[curve] resample = 1000000000000: expected an integer >= 4 and <= 100_000_000",
    ),
    "SVG sampling above the cap": (
        ["--set", "curve={file='open.svg', n=1000000000000}"],
        "[curve] n = 1000000000000: expected an integer >= 4 and <= 100_000_000",
    ),
    "save_every beyond the machine's integers": (
        ["--set", "solver.save_every=99999999999999999999"],
        "[solver] save_every = 99999999999999999999: expected an integer >= 1 and <= 1_000_000_000",
    ),
    "max_iter beyond the machine's integers": (
        ["--set", "solver.max_iter=99999999999999999999"],
        "[solver] max_iter = 99999999999999999999: expected an integer >= 2 and <= 1_000_000_000",
    ),
    "max_iter below 2": (["--set", "solver.max_iter=1"], "[solver] max_iter = 1: expected an integer >= 2"),
    "max_sweeps beyond the machine's integers": (
        ["--set", "flow={kind='surface-diffusion', max_sweeps=99999999999999999999}"],
        "[flow] max_sweeps = 99999999999999999999: expected an integer >= 1 and <= 1_000_000_000",
    ),
    "frames beyond the machine's integers": (
        ["--set", "output.frames=99999999999999999999"],
        "[output] frames = 99999999999999999999: expected an integer >= 2 and <= 1_000_000_000",
    ),
    "a boolean for a node count": (
        ["--set", "curve.n=true"],
        "[curve] n = true: expected an integer >= 4 and <= 100_000_000",
    ),
    "a boolean for a number": (["--set", "solver.dt=true"], "[solver] dt = true: expected a number > 0"),
    "a table for a number": (["--set", "flow.force={a=1}"], "[flow] force = { a = 1 }: expected a number"),
    "an integer beyond the floats": (
        ["--set", "flow.force=" + "9" * 400],
        f"[flow] force = {'9' * 60}... (400 characters): expected a finite number",
    ),
    "an integer of more than 4300 digits": (
        ["--set", "curve.n=" + "9" * 5000],
        "--set curve.n: an integer of more than 4300 digits",
    ),
    "complex alpha": (
        ["--set", "redistribution.alpha=(-1)**0.5", "--dry-run"],
        '--set redistribution.alpha: [redistribution] alpha = "(-1)**0.5": alpha must be real',
    ),
    "a function as alpha": (
        ["--set", "redistribution={alpha='sin'}"],
        "alpha = \"sin\": 'sin': sin is a function; call it: sin(theta)",
    ),
    "an alpha nested too deeply": (
        ["--set", "redistribution={alpha='" + "-" * 100_000 + "1'}"],
        "too long or too deeply nested for an expression",
    ),
    "steps beyond the cap": (
        ["--set", "solver.dt=1e-300"],
        "[solver] dt = 1e-300: t_end / dt = 5e+297 steps, more than a run may take (1e+09): "
        "choose a larger dt or a smaller t_end",
    ),
    "output name too long": (
        ["--set", "output.name=" + "a" * 300],
        "is 304 bytes, more than the 255 that the file system of [output] dir takes: choose a shorter name",
    ),
    "NUL in the output name": (
        ["--set", 'output.name="a\\u0000b"'],
        "expected a file name without a directory (the directory is [output] dir) or NUL character",
    ),
    "NUL in the output folder": (
        ["--set", 'output.dir="a\\u0000b"'],
        'dir = "a\\u0000b": expected a path, without the NUL character',
    ),
    "home folder of an unknown user": (
        ["--set", "output.dir=~no-such-user-cf/runs"],
        'dir = "~no-such-user-cf/runs": cannot expand ~no-such-user-cf',
    ),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_exits_2_naming_the_problem(tmp_path: Path, case: str) -> None:
    args, message = BAD_INPUTS[case]
    if case == "mp4 without ffmpeg":
        from matplotlib import animation

        if animation.writers.is_available("ffmpeg"):
            pytest.skip("ffmpeg is installed here")
    text = BASE_RUN.replace("omega = 1.0", "omgea = 1.0") if case == "unknown key in the file" else BASE_RUN
    write(tmp_path, "bad.csv", "x,y\n0,0\noops,1\n1,1\n0,1\n")
    write(tmp_path, "points.geojson", json.dumps({"type": "Point", "coordinates": [0, 0]}))
    write(tmp_path, "open.svg", '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 1 0 L 1 1"/></svg>')
    write(tmp_path, "a-file", "not a folder")
    if case == "image without a contour at the level":
        image_without_contour(tmp_path)
    result = curveflow("run", run_file(tmp_path, text), *args, cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert message in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "run.toml: no such run file"),
        ("[solver\ndt = 1", "run.toml: not valid TOML: "),
        (
            'dt = 1e-3\n[curve]\nshape = "circle"\n',
            "run.toml:1: unknown table or key 'dt' at the top level; it belongs in [solver]",
        ),
        (
            '[curve]\nshape = "circle"\n[solvr]\ndt = 1e-3\n',
            "run.toml:3: unknown table or key 'solvr' at the top level; did you mean \"solver\"?",
        ),
        ('[curve]\nshape = "circle"\nfile = "c.csv"\n', "give either shape or file, not both"),
    ],
    ids=["missing", "syntax", "misplaced-key", "misspelt-table", "shape-and-file"],
)
def test_bad_run_files(tmp_path: Path, content: str | None, message: str) -> None:
    if content is not None:
        run_file(tmp_path, content)
    result = curveflow("run", tmp_path / "run.toml", cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert message in result.stderr


@pytest.mark.parametrize("table", ["solvr", "SOLVER"])
def test_a_table_misspelt_in_a_set_names_the_set(tmp_path: Path, table: str) -> None:
    # It used to name the run file, which has no such table, and SOLVER got no suggestion.
    text = '[curve]\nshape = "circle"\n[solver]\ndt = 1e-3\nt_end = 1e-2\n'
    result = curveflow("run", run_file(tmp_path, text), "--set", f"{table}.dt=0.01", cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    expected = f"curveflow: error: --set {table}.dt: unknown table or key '{table}' at the top level; "
    assert result.stderr.startswith(expected + 'did you mean "solver"?'), result.stderr


def test_breakdown_exits_1_and_keeps_the_partial_results(tmp_path: Path) -> None:
    example = EXAMPLES / "paper1" / "table-4.01-4.02-shrinking-circle-explicit.toml"
    result = curveflow(
        "run",
        example,
        "--set",
        "curve.n=160",
        "--set",
        "solver.dt=6.25e-3",
        "--set",
        "output.formats=['npz', 'csv']",
        "--out",
        tmp_path,
        cwd=tmp_path,
    )
    assert result.returncode == 1, (result.stdout, result.stderr)
    # the unstable row of Table 4.1 blows up from round-off, so the step it fails in is not pinned
    found = re.search(
        r"numerical breakdown in step (\d+) at t = (\S+): nodes \d+ and \d+ crossed", result.stderr
    )
    assert found, result.stderr
    step, time = int(found.group(1)), float(found.group(2))
    assert 0.05 < time < 0.1
    sol = read_solution(tmp_path / f"{example.stem}.npz")
    assert sol.stop_reason is None
    assert len(sol) == step  # the initial state and every step before the failing one
    assert sol.times[-1] == pytest.approx(time, rel=1e-6)
    assert len(np.genfromtxt(tmp_path / f"{example.stem}.csv", delimiter=",", names=True)) == step


@pytest.mark.parametrize("script", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_example_scripts_run_headless(tmp_path: Path, script: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(script), str(tmp_path)],
        cwd=tmp_path,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert list(tmp_path.glob("*.png"))


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("paper*/*.toml")), ids=lambda p: p.name)
def test_example_run_files_resolve(path: Path, tmp_path: Path) -> None:
    dt = runfile.load(path).sections["solver"]["dt"]
    spec = runfile.load(path, [f"solver.t_end={2 * dt!r}", "output.formats=['csv']"], out=str(tmp_path))
    result = runfile.execute(spec)
    assert result.error is None
    assert result.solution is not None
    assert result.solution.stats.steps == 2
    assert result.files == [tmp_path / f"{path.stem}.csv"]


# The command with its phases' bars drawn at once instead of after their second of delay: a GIF
# written in under a second on a quiet machine showed no bar, and the test failed by the clock.
PHASES_AT_ONCE = (
    "import functools, sys, curveflow._progress, curveflow.cli as cli; "
    "cli.Phases = functools.partial(curveflow._progress.Phases, delay=0.0); sys.exit(cli.main())"
)


def run_in_terminal(args: list[str], cwd: Path, *, phases_at_once: bool = False) -> tuple[int, str]:
    """Runs the command with stderr on a pseudo-terminal of 24 x 100 characters; returns status and stderr."""
    pty = pytest.importorskip("pty")
    import fcntl
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    with subprocess.Popen(
        [sys.executable, *(["-c", PHASES_AT_ONCE] if phases_at_once else ["-m", "curveflow.cli"]), *args],
        cwd=cwd,
        env=ENV,
        stdout=subprocess.DEVNULL,
        stderr=slave,
    ) as process:
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
        status = process.wait(timeout=120)
    os.close(master)
    return status, b"".join(chunks).decode(errors="replace")


@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")
def test_progress_bar_on_a_terminal_and_quiet(tmp_path: Path) -> None:
    example = EXAMPLES / "paper1" / "table-4.14-nonconvex-driving-force.toml"
    args = ["run", str(example), "--set", "solver.dt=1e-6", "--set", "solver.save_every=100000"]
    args += ["--set", "output.formats=['csv']", "--out", str(tmp_path)]
    status, stderr = run_in_terminal(args, tmp_path)
    assert status == 0, stderr
    assert "steps/s" in stderr  # shown once the run takes longer than a second
    assert "t = 0.0" in stderr and "/0.02 [" in stderr
    status, stderr = run_in_terminal([*args, "--set", "solver.dt=1e-5", "--quiet"], tmp_path)
    assert status == 0, stderr
    assert "steps/s" not in stderr


@pytest.mark.parametrize("path", sorted((EXAMPLES / "paper2").glob("table-*.toml")), ids=lambda p: p.name)
def test_paper2_table_run_files_run(path: Path, tmp_path: Path) -> None:
    """The surface-diffusion run files of Tables 5.1-5.3 run to t = 2, saving the tables' times."""
    result = curveflow("run", path, "--set", "output.formats=['csv']", "--out", tmp_path, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "stopped: t_end" in result.stdout
    table = np.genfromtxt(tmp_path / f"{path.stem}.csv", delimiter=",", names=True)
    np.testing.assert_allclose(table["time"], np.linspace(0.0, 2.0, 11), atol=1e-12)


def test_surface_diffusion_solver_options_belong_in_flow(tmp_path: Path) -> None:
    text = '[curve]\nshape = "circle"\n[flow]\nkind = "surface-diffusion"\n'
    text += "[solver]\ndt = 1e-3\nt_end = 1\ntol = 1e-9\n"
    result = curveflow("run", run_file(tmp_path, text), cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "unknown key [solver] tol" in result.stderr
    assert 'with [flow] kind = "surface-diffusion", whose own options are in [flow]' in result.stderr


def test_figures_writes_a_paper_figure(tmp_path: Path) -> None:
    """Figure 5.1 (two runs of 2000 steps) into the default folder; bad requests exit 2 naming the problem."""
    result = curveflow("figures", "mikula-sevcovic-2005", "--figure", "5.1", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    picture = tmp_path / "curveflow-out" / "figures" / "figure-5.1.png"
    assert str(picture) in result.stdout
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "a-file").write_text("not a folder")
    for args, message in [
        (
            ["--figure", "5.9"],
            "unknown figure '5.9' of 'mikula-sevcovic-2005': choose one of 5.1, 5.2, 5.3, 5.4",
        ),
        (["--figure", "5.1", "--out", "a-file/sub"], "cannot write the figures to a-file/sub"),
    ]:
        bad = curveflow("figures", "mikula-sevcovic-2005", *args, cwd=tmp_path)
        assert bad.returncode == 2, (bad.stdout, bad.stderr)
        assert message in bad.stderr and "Traceback" not in bad.stderr
    no_figures = curveflow("figures", "balazovjech-mikula-2011", cwd=tmp_path)
    assert no_figures.returncode == 2
    assert "'balazovjech-mikula-2011' has no figures to regenerate" in no_figures.stderr
    unknown = curveflow("figures", "mikula-sevcovic-2004", cwd=tmp_path)
    assert unknown.returncode == 2
    assert 'did you mean "mikula-sevcovic-2005"' in unknown.stderr


def test_tilde_is_the_home_folder(tmp_path: Path) -> None:
    """``~`` in the run file's path, its curve file, ``[output] dir`` and ``--out`` is the home folder
    (no shell expands it inside quotes or after ``=``); no folder named ``~`` is made."""
    home, work = tmp_path / "home", tmp_path / "work"
    home.mkdir()
    work.mkdir()
    curve = cf.shapes.nonconvex(60)
    write_curve(curve, home / "curve.csv")
    run_file(home, BASE_RUN.replace('shape = "ellipse"\nn = 32', 'file = "~/curve.csv"'))
    result = curveflow("run", "~/run.toml", "--set", "output.dir=~/runs", cwd=work, home=home)
    assert result.returncode == 0, result.stderr
    assert read_solution(home / "runs" / "run.npz").curves[0] == curve
    assert sorted(p.name for p in (home / "runs").iterdir()) == ["run.csv", "run.npz"]
    dry = curveflow("run", "~/run.toml", "--out", "~/other", "--dry-run", cwd=work, home=home)
    assert dry.returncode == 0, dry.stderr
    resolved = tomllib.loads(dry.stdout)
    assert resolved["output"]["dir"] == str(home / "other")
    assert resolved["curve"]["file"] == str(home / "curve.csv")
    assert list(work.iterdir()) == []
    unknown = curveflow("run", "~no-such-user-cf/run.toml", cwd=work, home=home)
    assert unknown.returncode == 2
    assert "~no-such-user-cf/run.toml: no such run file" in unknown.stderr


def test_figures_out_expands_the_home_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from curveflow import papers

    received: list[object] = []

    def figures(
        paper: str, figure: str | None = None, *, out: str | Path = ".", progress: object = None
    ) -> list[Path]:
        received.append(out)
        return []

    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setattr(papers, "figures", figures)
    assert cli.main(["figures", "mikula-sevcovic-2005", "--out", "~/figures"]) == 0
    assert received == [str(tmp_path / "figures")]


def test_too_long_output_name_fails_before_anything_is_computed(tmp_path: Path) -> None:
    for extra in ([], ["--dry-run"]):
        args = ["--set", "output.name=" + "a" * 300, *extra]
        result = curveflow("run", run_file(tmp_path), *args, cwd=tmp_path)
        assert result.returncode == 2, (result.stdout, result.stderr)
        assert "--set output.name: [output] name = " in result.stderr
        assert "choose a shorter name" in result.stderr and "Traceback" not in result.stderr
        assert result.stdout == ""
    assert not (tmp_path / "curveflow-out").exists()


@pytest.mark.parametrize(
    ("edit", "args", "location"),
    [
        (("eps = 1.0", "eps = -1.0"), [], "run.toml:6: [flow]: eps = -1.0 is not allowed"),
        (("n = 32", "n = 32\nb = -2"), [], "run.toml:4: [curve]: b = -2 is not allowed"),
        ((), ["--set", "flow.eps=-1"], "--set flow.eps: [flow]: eps = -1.0 is not allowed"),
        ((), ["--set", "curve.a=-1"], "--set curve.a: [curve]: a = -1 is not allowed"),
        (
            ("omega = 1.0", "omega = 1.0\nkappa1 = 2.0"),
            [],
            "run.toml:10, run.toml:11: [redistribution]: give either omega or kappa1",
        ),
        (
            (),
            ["--set", "redistribution.kappa1=1"],
            "run.toml:10, --set redistribution.kappa1: [redistribution]: give either omega or kappa1",
        ),
        (
            ("[redistribution]\nomega = 1.0\n", ""),
            ["--set", "redistribution.omega=1", "--set", "redistribution.kappa1=1"],
            "--set redistribution.omega, --set redistribution.kappa1: [redistribution]: give either omega",
        ),
        (
            (),
            ["--set", "solver.condition=x"],
            '--set solver.condition: [solver]: unknown condition policy "x"',
        ),
        (
            (),
            ["--set", "solver.t_end=1e9"],
            "run.toml:13, --set solver.t_end: [solver] dt = 0.001: t_end / dt",
        ),
        (
            ('shape = "ellipse"', 'shape = "ellipse"\nfile = "c.csv"'),
            [],
            "run.toml:2, run.toml:3: [curve] give either shape or file, not both",
        ),
        (
            (),
            ["--set", "curve.file=c.csv"],
            "run.toml:2, --set curve.file: [curve] give either shape or file",
        ),
    ],
    ids=[
        "eps-in-file",
        "shape-parameter-in-file",
        "eps-by-set",
        "shape-parameter-by-set",
        "omega-and-kappa1-in-file",
        "kappa1-by-set",
        "omega-and-kappa1-by-set",
        "condition-by-set",
        "steps-by-set",
        "shape-and-file-in-file",
        "file-by-set",
    ],
)
def test_a_value_error_names_the_line_or_set_of_the_value(
    tmp_path: Path, edit: tuple[str, str] | tuple[()], args: list[str], location: str
) -> None:
    """What the flow, the shape, the redistribution or the solver refuses is reported where the
    value came from, the key's own line or its --set, not at the line of the table's header
    (``[flow]`` is line 5, ``[curve]`` line 1, ``[solver]`` line 12), nor at a table the file lacks."""
    run_file(tmp_path, BASE_RUN.replace(*edit) if edit else BASE_RUN)
    result = curveflow("run", "run.toml", *args, "--dry-run", cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert result.stderr.startswith(f"curveflow: error: {location}"), result.stderr


def test_a_long_output_name_is_told_by_its_own_length(tmp_path: Path) -> None:
    """The name's 250 characters, not the 252 of its quoted TOML form."""
    args = ["--set", "output.name=" + "a" * 250, "--set", "output.formats=['png']", "--dry-run"]
    result = curveflow("run", run_file(tmp_path), *args, cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    name = f'--set output.name: [output] name = "{"a" * 59}... (250 characters): '
    assert result.stderr.startswith(f"curveflow: error: {name}the longest output file name, "), result.stderr
    assert f"{'a' * 60}... (266 characters), is 266 bytes, more than the 255" in result.stderr


def test_output_file_that_cannot_be_written_fails_before_the_run(tmp_path: Path) -> None:
    """Each output file is tried before the first step: a folder in the way of ``run.csv`` stops the
    run at once; the file tried before it is removed again, an existing one is left as it was."""
    out = tmp_path / "out"
    (out / "run.csv").mkdir(parents=True)
    (out / "run.geojson").write_text("kept")
    text = BASE_RUN.replace('formats = ["npz", "csv"]', 'formats = ["npz", "geojson", "csv"]')
    result = curveflow("run", run_file(tmp_path, text), "--out", out, cwd=tmp_path)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert f'[output] name = "run": cannot write {out / "run.csv"}: Is a directory' in result.stderr
    assert "choose another [output] name or dir" in result.stderr
    assert "stopped:" not in result.stdout and "Traceback" not in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["run.csv", "run.geojson"]
    assert (out / "run.geojson").read_text() == "kept"


@pytest.mark.skipif(sys.platform == "win32", reason="needs POSIX signals")
def test_ctrl_c_stops_a_run_within_a_step_and_writes_the_states_up_to_then(tmp_path: Path) -> None:
    # 10⁸ steps: minutes of work, so only the interrupt can end the run within the timeout. The
    # core's loop used to notice Ctrl-C only once the whole run was done.
    path = run_file(tmp_path)
    settings = ["solver.dt=1e-10", "solver.t_end=1e-2", "solver.save_every=10000"]
    args = ["run", path, "-q", *(a for s in settings for a in ("--set", s)), "--out", tmp_path / "out"]
    with subprocess.Popen(
        [sys.executable, "-u", "-m", "curveflow.cli", *map(str, args)],
        cwd=tmp_path,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # A shell starting background jobs may leave SIGINT ignored, and Python keeps it so.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    ) as process:
        assert process.stdout is not None
        assert process.stdout.readline().startswith("curveflow: ellipse")  # printed as the run starts
        time.sleep(0.5)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert re.search(r"curveflow: interrupted at t = \S+; the states computed up to then are written", err)
    sol = read_solution(tmp_path / "out" / "run.npz")
    assert len(sol) >= 1 and sol.stop_reason is None and 0 < sol.times[-1] < 1e-2
    assert str(tmp_path / "out" / "run.csv") in out


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full, where every write fails")
def test_an_output_that_fails_while_written_exits_1_naming_it(tmp_path: Path) -> None:
    """The checks before the run pass (/dev/full opens), the write fails (ENOSPC): the other
    outputs are written and the message names the file; a figure is reported the same way."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.csv").symlink_to("/dev/full")
    result = curveflow("run", run_file(tmp_path), "--out", out, cwd=tmp_path)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert f"curveflow: error: cannot write {out / 'run.csv'}: No space left on device" in result.stderr
    assert f"the outputs written: {out / 'run.npz'}" in result.stderr and "Traceback" not in result.stderr
    assert read_solution(out / "run.npz").times[-1] == pytest.approx(0.005)

    (out / "figure-5.1.png").symlink_to("/dev/full")
    result = curveflow("figures", "mikula-sevcovic-2005", "--figure", "5.1", "--out", out, cwd=tmp_path)
    assert result.returncode == 1, (result.stdout, result.stderr)
    failed = f"curveflow: error: cannot write {out / 'figure-5.1.png'}: No space left on device"
    assert result.stderr.startswith(failed) and "the outputs written: none" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full, where every write fails")
def test_a_breakdown_is_still_reported_when_an_output_fails(tmp_path: Path) -> None:
    example = EXAMPLES / "paper1" / "table-4.01-4.02-shrinking-circle-explicit.toml"
    out = tmp_path / "out"
    out.mkdir()
    (out / f"{example.stem}.npz").symlink_to("/dev/full")
    args = ["--set", "curve.n=160", "--set", "solver.dt=6.25e-3", "--set", "output.formats=['npz', 'csv']"]
    result = curveflow("run", example, *args, "--out", out, cwd=tmp_path)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert "broke down" in result.stdout and f"  {out / (example.stem + '.csv')}" in result.stdout
    assert re.search(r"numerical breakdown in step \d+ at t = \S+: nodes \d+ and \d+ crossed", result.stderr)
    assert f"cannot write {out / (example.stem + '.npz')}: No space left on device" in result.stderr
    assert "Traceback" not in result.stderr


def test_an_interrupt_names_the_outputs_it_could_not_write(capsys: pytest.CaptureFixture[str]) -> None:
    interrupt = cf.RunInterrupted(None)
    interrupt.files = [Path("out/run.npz")]
    interrupt.failures = [(Path("out/run.csv"), "No space left on device")]
    assert cli._interrupted(interrupt) == 130
    captured = capsys.readouterr()
    assert "  out/run.npz" in captured.out
    assert "curveflow: error: cannot write out/run.csv: No space left on device" in captured.err


def test_any_other_file_system_error_is_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def failing(_: object) -> int:
        raise OSError(5, "Input/output error", "/mnt/gone/run.toml")

    monkeypatch.setattr(cli, "_shapes", failing)
    assert cli.main(["shapes"]) == 1
    assert capsys.readouterr().err == "curveflow: error: /mnt/gone/run.toml: Input/output error\n"


def test_surface_diffusion_summary_leads_with_the_polygon_area(tmp_path: Path) -> None:
    """Paper 2's diagnostic is the polygon area (Table 5.2, t = 2: 6.283582 printed, 6.283147 ours);
    the summary led with the fourth-order area, 6.287283, which paper 2 never reports."""
    path = EXAMPLES / "paper2" / "table-5.2-ellipse-asymptotically-uniform.toml"
    result = curveflow("run", path, "--set", "output.formats=['csv']", "--out", tmp_path, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "  area   = 6.283147 (polygon; fourth-order (4.7) 6.287283)\n" in result.stdout
    assert "SurfaceDiffusion(solver='direct'), dt = 0.001" in result.stdout  # no tol, max_sweeps


@pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")
@pytest.mark.parametrize(
    ("args", "shown"),
    [
        (
            ["run", str(EXAMPLES / "paper2" / "figure-5.4-figure-eight.toml"), "--set", "solver.t_end=0.05"],
            "writing figure-5.4-figure-eight.gif (4 of 4) |",
        ),
        (
            ["reproduce", "balazovjech-mikula-2011", "--table", "4.14", "--fast"],
            "reproducing Table 4.14 (1 of 1) |",
        ),
        (["figures", "mikula-sevcovic-2005", "--figure", "5.2"], "drawing Figure 5.2 (1 of 1) |"),
    ],
    ids=["writing", "reproduce", "figures"],
)
def test_progress_of_the_phases_that_report_nothing_themselves(
    args: list[str], shown: str, tmp_path: Path
) -> None:
    """Writing a GIF (seconds), a table (Table 4.14 --fast: 6 s; in full minutes) and a figure
    showed nothing; now a bar names the phase and its clock ticks, off with --quiet."""
    args = [*args, "--out", str(tmp_path)] if args[0] != "reproduce" else args
    status, stderr = run_in_terminal(args, tmp_path, phases_at_once=True)
    assert status == 0, stderr
    assert shown in stderr
    if args[0] == "run":  # the same switch turns every bar off
        status, stderr = run_in_terminal([*args, "--quiet"], tmp_path, phases_at_once=True)
        assert status == 0, stderr
        assert shown not in stderr


def test_reproduce_help_lists_the_papers_and_how_long_their_tables_take(tmp_path: Path) -> None:
    from curveflow import papers

    result = curveflow("reproduce", "--help", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    for paper in papers.PAPERS:
        assert f"\n  {paper}\n    Tables " in result.stdout
        assert list(papers.DURATIONS[paper]) == list(papers.PAPERS[paper].TABLES)
    assert "(measured 2026-12-21, on the\n2-core development machine" in result.stdout
    assert "4.14: 1.2–3.0 min" in result.stdout and "5.4: 3.9–8.4" in result.stdout
