"""The run-file layer in process: the bounds of its integers and steps, and alpha expressions that
would break Python's parser or give complex values; each is a RunFileError naming the key."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from curveflow import (
    CurveflowError,
    InvalidParameterError,
    NodesCrossedError,
    OutputError,
    RunInterrupted,
    StepInfo,
    evolve,
    runfile,
)
from curveflow import io as cf_io
from curveflow.io import read_solution
from curveflow.runfile import MAX_COUNT, MAX_NODES, MAX_STEPS, AlphaExpression, RunFileError
from curveflow.solution import Solution

BASE: dict[str, Any] = {"curve": {"shape": "circle", "n": 16}, "solver": {"dt": 1e-3, "t_end": 0.01}}


def resolve(**tables: dict[str, Any]) -> runfile.RunSpec:
    """The base run with ``tables`` merged in, resolved."""
    data = {section: dict(BASE.get(section, {})) for section in runfile.SECTIONS}
    for section, keys in tables.items():
        data[section] |= keys
    return runfile.resolve(data)


@pytest.mark.parametrize(
    ("tables", "value"),
    [
        ({"solver": {"save_every": MAX_STEPS}}, ("solver", "save_every", MAX_STEPS)),
        ({"solver": {"max_iter": MAX_COUNT}}, ("solver", "max_iter", MAX_COUNT)),
        ({"flow": {"kind": "surface-diffusion", "max_sweeps": MAX_COUNT}}, ("flow", "max_sweeps", MAX_COUNT)),
        ({"output": {"fps": MAX_COUNT}}, ("output", "fps", MAX_COUNT)),
        # exactly MAX_STEPS steps, saving only the first and the last state
        ({"solver": {"dt": 0.5, "t_end": 5e8, "save_every": MAX_STEPS}}, ("solver", "t_end", 5e8)),
    ],
    ids=["save_every", "max_iter", "max_sweeps", "fps", "steps"],
)
def test_the_bounds_themselves_are_allowed(tables: dict[str, Any], value: tuple[str, str, Any]) -> None:
    section, key, expected = value
    assert resolve(**tables).sections[section][key] == expected


@pytest.mark.parametrize(
    ("tables", "message"),
    [
        (
            {"curve": {"n": MAX_NODES + 1}},
            "[curve] n = 100000001: expected an integer >= 4 and <= 100_000_000 "
            "(the most nodes a curve may have)",
        ),
        (
            {"curve": {"resample": MAX_NODES + 1}},
            "[curve] resample = 100000001: expected an integer >= 4 and <= 100_000_000",
        ),
        (
            {"solver": {"save_every": MAX_STEPS + 1}},
            "[solver] save_every = 1000000001: expected an integer >= 1 and <= 1_000_000_000",
        ),
        (
            {"solver": {"max_iter": MAX_COUNT + 1}},
            "[solver] max_iter = 1000000001: expected an integer >= 2 and <= 1_000_000_000",
        ),
        (
            {"flow": {"kind": "surface-diffusion", "max_sweeps": 0}},
            "[flow] max_sweeps = 0: expected an integer >= 1 and <= 1_000_000_000",
        ),
        (
            {"output": {"snapshots": MAX_COUNT + 1}},
            "[output] snapshots = 1000000001: expected an integer >= 2 and <= 1_000_000_000",
        ),
        (
            {"output": {"frames": 1}},
            "[output] frames = 1: expected an integer >= 2 and <= 1_000_000_000",
        ),
        (
            {"solver": {"dt": 0.5, "t_end": 5e8 + 1}},
            "[solver] dt = 0.5: t_end / dt = 1e+09 steps, more than a run may take (1e+09)",
        ),
        (
            {"solver": {"dt": 1e-308, "t_end": 1e308}},
            "[solver] dt = 1e-308: t_end / dt = inf steps, more than a run may take (1e+09)",
        ),
        ({"curve": {"n": 10**5000}}, "n = <an integer of more than 4300 digits>: expected an integer"),
        ({"curve": {"n": 32.0}}, "[curve] n = 32.0: expected an integer >= 4"),
        ({"curve": {"n": [32]}}, "[curve] n = [32]: expected an integer >= 4"),
        ({"flow": {"eps": False}}, "[flow] eps = false: expected a number"),
        ({"flow": {"force": -(10**400)}}, "expected a finite number"),
        ({"output": {"name": "a" * 300}}, "choose a shorter name"),
        ({"output": {"dir": 3}}, "[output] dir = 3: expected a non-empty string"),
        ({"output": {"name": "sub/run"}}, "expected a file name without a directory"),
        ({"output": {"name": ".."}}, '[output] name = "..": expected a file name with more than dots in it'),
    ],
    ids=lambda v: v if isinstance(v, str) and len(v) < 40 else None,
)
def test_out_of_range_and_wrong_types_name_the_key(tables: dict[str, Any], message: str) -> None:
    with pytest.raises(RunFileError) as raised:
        resolve(**tables)
    assert message in str(raised.value)


def test_a_run_file_with_an_integer_of_more_than_4300_digits() -> None:
    with pytest.raises(RunFileError, match=r"^<run>: not valid TOML: an integer of more than 4300 digits"):
        runfile.loads("[curve]\nshape = 'circle'\nn = " + "9" * 5000 + "\n")


def test_tilde_in_paths_is_the_home_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HOME", str(tmp_path))
    assert resolve(output={"dir": "~/runs"}).output["dir"] == str(tmp_path / "runs")
    (tmp_path / "c.csv").write_text("x,y\n0,0\n1,0\n1,1\n0,1\n")
    spec = runfile.resolve({"curve": {"file": "~/c.csv"}, "solver": BASE["solver"]})
    assert spec.sections["curve"]["file"] == str(tmp_path / "c.csv")
    assert spec.curve.n == 4


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("(-1)**0.5", 'alpha must be real, but "(-1)**0.5" gives complex values'),
        ("sin((-8)**(1/3))", 'alpha must be real, but "sin((-8)**(1/3))" gives complex values'),
    ],
)
def test_complex_alpha_is_refused(text: str, message: str) -> None:
    with pytest.raises(InvalidParameterError, match="^" + re.escape(message)):
        AlphaExpression(text)(np.zeros(4))
    with pytest.raises(RunFileError) as raised:
        resolve(redistribution={"alpha": text})
    assert f"[redistribution] alpha = {runfile._toml_value(text)}: {message}" in str(raised.value)


def test_alpha_that_is_real_after_a_complex_step_is_kept() -> None:
    assert AlphaExpression("abs((-1)**0.5)")(np.zeros(3)).tolist() == pytest.approx([1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("-" * 100_000 + "1", "too long or too deeply nested for an expression"),
        ("+".join(["theta"] * 100_000), "too long or too deeply nested for an expression"),
        ("sin + 1", "sin is a function; call it: sin(theta)"),
        ("exp", "exp is a function; call it: exp(theta)"),
        ("sin(1, 2)", "sin takes one argument, without a name, got 2: sin(theta)"),
        ("cos()", "cos takes one argument, without a name, got 0: cos(theta)"),
        ("sin(x=1)", "sin takes one argument, without a name, got 1 by name: sin(theta)"),
        ("gamma(theta)", "unknown function gamma (known: "),
    ],
    ids=["nested", "long", "function-in-a-sum", "function-alone", "two", "none", "by-name", "unknown"],
)
def test_alpha_texts_that_are_no_expression(text: str, message: str) -> None:
    with pytest.raises(InvalidParameterError, match=re.escape(message)):
        AlphaExpression(text)
    with pytest.raises(RunFileError, match=re.escape(message)):
        resolve(redistribution={"alpha": text})


def test_alpha_with_an_integer_beyond_the_floats_is_infinite_and_refused() -> None:
    assert AlphaExpression("1" + "0" * 400)(np.zeros(2)).tolist() == [np.inf, np.inf]
    assert AlphaExpression("1/1" + "0" * 400)(np.zeros(1)).tolist() == [0.0]
    with pytest.raises(RunFileError, match="the tangential velocity must be finite at every node"):
        resolve(redistribution={"alpha": "1" + "0" * 400})


FULL_DEVICE = Path("/dev/full")


@pytest.mark.skipif(not FULL_DEVICE.exists(), reason="needs /dev/full, where every write fails")
def test_an_output_that_cannot_be_written_keeps_the_run_and_the_other_outputs(tmp_path: Path) -> None:
    """A write that fails after the checks (here ENOSPC from /dev/full behind ``run.csv``) leaves
    the other outputs written, and the error keeps the run, the files and each failure."""
    (tmp_path / "run.csv").symlink_to(FULL_DEVICE)
    spec = resolve(output={"dir": str(tmp_path), "name": "run", "formats": ["npz", "csv", "geojson"]})
    with pytest.raises(OutputError) as caught:
        runfile.execute(spec)
    err = caught.value
    assert isinstance(err, OSError) and isinstance(err, CurveflowError)
    assert err.failures == [(tmp_path / "run.csv", "No space left on device")]
    assert err.files == [tmp_path / "run.npz", tmp_path / "run.geojson"]
    assert f"cannot write {tmp_path / 'run.csv'}: No space left on device" in str(err)
    assert err.solution is not None and err.solution.times[-1] == pytest.approx(0.01)
    np.testing.assert_array_equal(
        read_solution(tmp_path / "run.npz").curves[-1].xy, err.solution.curves[-1].xy
    )
    assert err.__cause__ is None


@pytest.mark.skipif(not FULL_DEVICE.exists(), reason="needs /dev/full, where every write fails")
def test_an_output_error_after_a_breakdown_has_the_breakdown_as_cause(tmp_path: Path) -> None:
    (tmp_path / "run.npz").symlink_to(FULL_DEVICE)
    spec = resolve(
        curve={"shape": "circle", "n": 160},
        solver={"scheme": "explicit", "dt": 6.25e-3, "t_end": 0.2},
        output={"dir": str(tmp_path), "name": "run", "formats": ["npz", "csv"]},
    )
    with pytest.raises(OutputError) as caught:
        runfile.execute(spec)
    assert isinstance(caught.value.__cause__, NodesCrossedError)
    assert caught.value.files == [tmp_path / "run.csv"]
    assert caught.value.solution is caught.value.__cause__.solution


@pytest.mark.skipif(not FULL_DEVICE.exists(), reason="needs /dev/full, where every write fails")
def test_ctrl_c_stays_an_interrupt_when_an_output_cannot_be_written(tmp_path: Path) -> None:
    """A Ctrl-C (here a callback raising KeyboardInterrupt) still ends as RunInterrupted when an
    output fails: the interrupt carries what was written and what failed."""
    (tmp_path / "run.csv").symlink_to(FULL_DEVICE)
    spec = resolve(output={"dir": str(tmp_path), "name": "run", "formats": ["npz", "csv"]})

    def interrupt_at_step_3(info: StepInfo) -> None:
        if info.step == 3:
            raise KeyboardInterrupt

    with pytest.raises(RunInterrupted) as caught:
        runfile.execute(spec, callback=interrupt_at_step_3)
    assert caught.value.files == [tmp_path / "run.npz"]
    assert caught.value.failures == [(tmp_path / "run.csv", "No space left on device")]
    assert read_solution(tmp_path / "run.npz").times[-1] == pytest.approx(0.003)


def cut_off_csv(monkeypatch: pytest.MonkeyPatch, failure: BaseException) -> None:
    """Makes the csv writer write a first line and then raise ``failure``; the others write."""
    real = cf_io.write_solution

    def failing_csv(solution: Solution, path: Path, *, format: str) -> Path:
        if format == "csv":
            path.write_text("t,length\n0,1\n")
            raise failure
        return real(solution, path, format=format)

    monkeypatch.setattr(cf_io, "write_solution", failing_csv)


@pytest.mark.parametrize(
    ("failure", "reason"),
    [
        (OSError(28, "No space left on device"), "No space left on device"),
        (RuntimeError("NetCDF: HDF error"), "RuntimeError: NetCDF: HDF error"),
    ],
)
def test_a_file_cut_off_by_a_failed_write_is_removed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: Exception, reason: str
) -> None:
    """The writer fails half-way (as a full disk or netCDF4 does): no shorter ``run.csv`` is left
    to be read back as if it were the run, and the npz after it is still written."""
    cut_off_csv(monkeypatch, failure)
    spec = resolve(output={"dir": str(tmp_path), "name": "run", "formats": ["csv", "npz"]})
    with pytest.raises(OutputError) as caught:
        runfile.execute(spec)
    assert caught.value.failures == [(tmp_path / "run.csv", reason)]
    assert caught.value.files == [tmp_path / "run.npz"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]


def test_ctrl_c_while_a_file_is_written_removes_it_and_names_those_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C half-way through the csv (after the npz): the cut-off csv is gone, and the interrupt
    says the npz was written; it used to leave a GIF of 143 frames out of 800 and say nothing."""
    cut_off_csv(monkeypatch, KeyboardInterrupt())
    spec = resolve(output={"dir": str(tmp_path), "name": "run", "formats": ["npz", "csv"]})
    with pytest.raises(RunInterrupted) as caught:
        runfile.execute(spec)
    assert caught.value.files == [tmp_path / "run.npz"]
    assert caught.value.solution is not None and caught.value.solution.stop_reason == "t_end"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]


RUN_TEXT = """\
[curve]
shape = "circle"
n = 16

[flow]
eps = 1.0
force = 0.5

[solver]
dt = 1e-3
t_end = 0.01
"""
"""A run file whose table headers (lines 1, 5, 9) are apart from its keys."""


@pytest.mark.parametrize(
    ("edit", "overrides", "location"),
    [
        (
            ("eps = 1.0\nforce = 0.5", "force = 0.5\neps = -1.0"),
            [],
            "run.toml:7: [flow]: eps = -1.0 is not allowed",
        ),
        (("n = 16", "n = 16\nradius = -2"), [], "run.toml:4: [curve]: radius = -2 is not allowed"),
        ((), ["flow.eps=-1"], "--set flow.eps: [flow]: eps = -1.0 is not allowed"),
        ((), ["curve.radius=-1"], "--set curve.radius: [curve]: radius = -1 is not allowed"),
        ((), ["flow={kind='surface-diffusion', solver='x'}"], "--set flow: [flow]: unknown solver 'x'"),
        (
            ("t_end = 0.01", 't_end = 0.01\ncondition = "x"'),
            [],
            "run.toml:12: [solver]: unknown condition policy",
        ),
        ((), ["solver.initial_guess=x"], '--set solver.initial_guess: [solver]: unknown initial guess "x"'),
    ],
    ids=[
        "eps-in-file",
        "radius-in-file",
        "eps-by-set",
        "radius-by-set",
        "solver-of-a-flow",
        "condition",
        "guess",
    ],
)
def test_a_value_refused_where_it_is_used_names_its_line_or_set(
    edit: tuple[str, str] | tuple[()], overrides: list[str], location: str
) -> None:
    """The flow, the shape and the solver check some values themselves; their errors name the key's
    own line, or the --set that gave it, as the run file's own checks do (not the table's header)."""
    text = RUN_TEXT.replace(*edit) if edit else RUN_TEXT
    with pytest.raises(RunFileError, match="^" + re.escape(location)):
        runfile.loads(text, overrides, source="run.toml")


@pytest.mark.parametrize(
    ("added", "overrides", "location"),
    [
        ("[redistribution]\nomega = 1.0\nkappa1 = 2.0\n", [], "run.toml:14, run.toml:15: [redistribution]: "),
        (
            "[redistribution]\nomega = 1.0\n",
            ["redistribution.kappa1=1"],
            "run.toml:14, --set redistribution.kappa1: ",
        ),
        (
            "",
            ["redistribution.omega=1", "redistribution.kappa1=1"],
            "--set redistribution.omega, --set redistribution.kappa1: ",
        ),
        ("", ["redistribution={omega=1, kappa1=1}"], "--set redistribution: [redistribution]: "),
    ],
    ids=["file", "file-and-set", "sets", "table-by-set"],
)
def test_omega_with_kappa1_names_both(added: str, overrides: list[str], location: str) -> None:
    with pytest.raises(RunFileError, match="^" + re.escape(location) + ".*give either omega or kappa1"):
        runfile.loads(RUN_TEXT + "\n" + added, overrides, source="run.toml")


SURFACE_DIFFUSION = RUN_TEXT.replace("eps = 1.0\nforce = 0.5", 'kind = "surface-diffusion"')


@pytest.mark.parametrize(
    ("overrides", "location"),
    [
        (
            ["solver.scheme=explicit"],
            "run.toml:6, --set solver.scheme: [flow], [solver]: scheme 'explicit' does not apply",
        ),
        (
            ["redistribution.alpha=1"],
            "run.toml:6, --set redistribution.alpha: [flow], [redistribution]: SurfaceDiffusion",
        ),
        (
            ["redistribution.omega=1", "redistribution.max_speed=2"],
            "run.toml:6, --set redistribution.max_speed: [flow], [redistribution]: a Redistribution's "
            "max_speed bounds the tangential velocity of CurvatureFlow's schemes",
        ),
        (
            ["solver.scheme=structure-preserving", "redistribution.omega=1"],
            "--set solver.scheme, --set redistribution.omega: [solver], [redistribution]: the "
            "structure-preserving scheme takes no redistribution",
        ),
    ],
    ids=["scheme", "alpha", "max_speed", "structure-preserving-with-redistribution"],
)
def test_what_surface_diffusion_does_not_take_names_its_kind_too(overrides: list[str], location: str) -> None:
    with pytest.raises(RunFileError, match="^" + re.escape(location)):
        runfile.loads(SURFACE_DIFFUSION, overrides, source="run.toml")


def test_a_run_file_bounds_the_tangential_velocity() -> None:
    # [redistribution] max_speed is Redistribution(max_speed=): the same run as in Python, bit
    # for bit, and printed back; a bound that is not > 0 is refused at its key.
    from curveflow import Redistribution

    spec = resolve(redistribution={"omega": 1.0, "max_speed": 0.5}, flow={"force": 0.5})
    assert spec.redistribution == Redistribution(omega=1.0, max_speed=0.5)
    assert "max_speed = 0.5" in spec.to_toml()
    sol = evolve(spec.curve, spec.flow, redistribution=spec.redistribution, **spec.evolve_options)
    same = evolve(
        spec.curve, spec.flow, redistribution=Redistribution(omega=1.0, max_speed=0.5), **spec.evolve_options
    )
    assert np.array_equal(sol.curves[-1].xy, same.curves[-1].xy)
    with pytest.raises(RunFileError, match=r"\[redistribution\] max_speed"):
        resolve(redistribution={"omega": 1.0, "max_speed": 0.0})


def test_a_run_file_selects_the_structure_preserving_scheme() -> None:
    spec = runfile.loads(SURFACE_DIFFUSION, ["solver.scheme=structure-preserving"], source="run.toml")
    sol = evolve(spec.curve, spec.flow, redistribution=spec.redistribution, **spec.evolve_options)
    assert sol.scheme == "structure-preserving"
    assert abs(sol.polygon_area[-1] / sol.polygon_area[0] - 1) < 1e-14


def test_a_curve_refused_as_a_whole_names_its_table_and_each_set() -> None:
    """Nodes too close together come from all the keys of [curve]: the message names the table's
    line for those of the file and the --set of the one that changed it."""
    with pytest.raises(RunFileError, match=r"^run\.toml:1, --set curve\.radius: \[curve\]: nodes 0 and 1"):
        runfile.loads(RUN_TEXT, ["curve.radius=1e-320"], source="run.toml")


def test_a_long_string_is_told_by_its_own_length_without_quotes() -> None:
    with pytest.raises(RunFileError) as raised:
        resolve(output={"name": "a" * 250, "formats": ["png"]})
    assert f'[output] name = "{"a" * 59}... (250 characters): ' in str(raised.value)
    assert runfile._brief("é\0" * 50).endswith("... (100 characters)")  # not the 352 of its TOML text
    with pytest.raises(
        InvalidParameterError, match=r"^'theta\+theta.*\.\.\. \(97 characters\): unknown name x"
    ):
        AlphaExpression("theta+" * 16 + "x")


def test_the_resolved_run_of_a_file_whose_name_breaks_a_line_reads_back() -> None:
    """The printout's header comment names the run file: a line break in the name used to end
    the comment and leave the rest of the name as TOML that did not parse."""
    spec = runfile.loads(RUN_TEXT, source="new\nline.toml")
    printed = spec.to_toml()
    assert printed.splitlines()[0].startswith("# new line.toml, resolved by curveflow")
    assert runfile.loads(printed).to_toml().splitlines()[1:] == printed.splitlines()[1:]


def test_a_run_file_may_start_with_a_byte_order_mark(tmp_path: Path) -> None:
    """Windows editors start UTF-8 files with one; tomllib took it for a bad character."""
    path = tmp_path / "bom.toml"
    path.write_text(
        '\ufeff[curve]\nshape = "circle"\nn = 16\n[solver]\ndt = 1e-3\nt_end = 0.01\n', encoding="utf-8"
    )
    spec = runfile.load(path)
    assert spec.sections["curve"]["n"] == 16
    assert spec.sections["solver"]["t_end"] == 0.01


def test_saved_states_beyond_the_limit_are_refused_with_the_save_every_that_fits() -> None:
    """Figure 5.2's run saving every step: 170 001 states of 100 nodes, 16 bytes a node, 272 MB."""
    figure = {"curve": {"shape": "nonconvex", "n": 100}, "solver": {"dt": 1e-6, "t_end": 0.17}}
    message = (
        "run: [solver] save_every: the run would save 170_001 states of 100 nodes, 272 MB (16 bytes a "
        "node a state, kept in memory and written to the .npz), more than [output] max_saved_mb = 256: "
        "raise save_every to 2 or more, or [output] max_saved_mb above 272"
    )
    with pytest.raises(RunFileError, match=f"^{re.escape(message)}$"):
        runfile.resolve(figure)
    assert (
        runfile.resolve(figure | {"output": {"max_saved_mb": 300}}).sections["output"]["max_saved_mb"] == 300
    )
    saved = runfile.resolve(figure | {"solver": figure["solver"] | {"save_every": 2}})
    assert saved.sections["output"]["max_saved_mb"] == runfile.MAX_SAVED_MB == 256
    one_step = {"curve": {"shape": "circle", "n": 100}, "solver": {"dt": 1.0, "t_end": 1.0}}
    with pytest.raises(
        RunFileError,
        match=r"2 states of 100 nodes, 0\.0032 MB .* raise \[output\] max_saved_mb above 0\.0032$",
    ):
        runfile.resolve(one_step | {"output": {"max_saved_mb": 0.002}})
