"""Bad input gets a typed error naming the problem; breakdown keeps the work done so far."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

import curveflow as cf

FLOW = cf.CurvatureFlow(eps=1.0)


def run(curve: cf.Curve | None = None, flow: cf.CurvatureFlow = FLOW, **kwargs: object) -> cf.Solution:
    options: dict[str, object] = {"dt": 1e-3, "t_end": 0.01}
    options.update(kwargs)
    return cf.evolve(curve if curve is not None else cf.shapes.circle(32), flow, **options)  # type: ignore[arg-type]


def square_with(node: list[float], index: int) -> np.ndarray:
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [-0.5, 0.5]])
    xy[index] = node
    return xy


@pytest.mark.parametrize(
    ("xy", "message"),
    [
        ([[0, 0], [1, 0], [0, 1]], "at least 4 nodes, got 3"),
        (square_with([np.nan, 0.0], 2), "node 2 has a non-finite coordinate"),
        (square_with([np.inf, 0.0], 1), "node 1 has a non-finite coordinate"),
        (square_with([1.0, 0.0], 2), "nodes 1 and 2 coincide"),
        (square_with([0.0, 0.0], 4), "nodes 4 and 0 coincide"),
        (np.zeros((5, 3)), "(n, 2) array"),
        (np.zeros(8), "(n, 2) array"),
        ("abcd", "a curve must be an array of real numbers, got an array of dtype <U4"),
        ([[0, 0], [1, 0], [1]], "a curve must be an array of real numbers: setting an array element"),
        (
            np.ones((4, 2)) * (1 + 1j),
            "a curve must be an array of real numbers, got an array of dtype complex128",
        ),
        # Squared lengths must neither overflow nor underflow (Curve::MAX_COORDINATE, MIN_SEPARATION).
        (square_with([2e150, 0.0], 1), "node 1 at (2e150, 0) is too far out: coordinates beyond ±1e150"),
        (1e-151 * square_with([1.0, 0.0], 1), "nodes 0 and 1 are only 1e-151 apart: below 1e-150"),
    ],
)
def test_invalid_curves_are_rejected_with_the_offending_node(xy: object, message: str) -> None:
    with pytest.raises(cf.InvalidCurveError, match=message.replace("(", r"\(").replace(")", r"\)")) as info:
        cf.Curve(xy)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, cf.CurveflowError)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": 0.0}, "dt = 0.0 is not allowed"),
        ({"dt": -1e-3}, "dt = -0.001 is not allowed"),
        ({"dt": float("nan")}, "dt = nan is not allowed"),
        ({"t_end": -1.0}, "t_end = -1.0 is not allowed"),
        ({"tol": 0.0}, "tol = 0.0 is not allowed"),
        ({"tol": -1e-8}, "tol = -1e-08 is not allowed"),
        ({"save_every": 0}, "save_every = 0"),
        ({"max_iter": 1}, "max_iter"),
        ({"dt": "1e-3"}, "dt = '1e-3' is not allowed: it must be a finite number > 0"),
        ({"dt": True}, "dt = True is not allowed: it must be a finite number > 0"),
        ({"dt": 1e-300}, "t_end / dt = 1e298 is not allowed: a run takes at most 1e9 steps"),
        # Subnormal times: t_end = 1e-310 was one step reported as a singular system.
        ({"dt": 1e-310}, "dt = 1e-310 is not allowed: dt must be finite and at least 1e-300"),
        ({"t_end": 1e-310}, "t_end = 1e-310 is not allowed: t_end must be finite and 0 or at least 1e-300"),
        ({"save_every": 2.5}, "save_every = 2.5 is not allowed: it must be an integer >= 1"),
        # Beyond the core's 64-bit counters: an error, not an OverflowError from the conversion.
        (
            {"save_every": 10**30},
            "save_every = 10{30} is not allowed: it must be an integer from 1 to 9223372036854775807",
        ),
        ({"max_iter": 10**30}, "max_iter = 10{30} is not allowed: it must be an integer from 2 to"),
        ({"condition": "ignore"}, 'unknown condition policy "ignore"'),
        ({"initial_guess": "zero"}, 'unknown initial guess "zero"'),
        ({"crossing": "skip"}, 'unknown crossing policy "skip": choose "raise" or "ignore"'),
    ],
)
def test_invalid_run_options_are_rejected(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=message.replace("10{30}", str(10**30))):
        run(**kwargs)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        # 10¹² nodes used to abort the process in the allocation; the bound comes first.
        (
            lambda: cf.shapes.circle(10**12),
            "n = 1000000000000 is not allowed: it must be an integer from 4 to 100000000",
        ),
        (lambda: cf.shapes.circle(-1), "n = -1 is not allowed: it must be an integer from 4 to 100000000"),
        (lambda: cf.shapes.circle(4.5), "n = 4.5 is not allowed: it must be an integer from 4 to 100000000"),
        (lambda: cf.shapes.circle(True), "n = True is not allowed: it must be an integer from 4"),
        (
            lambda: cf.shapes.circle(8, radius="2"),
            "radius = '2' is not allowed: it must be a real number",
        ),
        (lambda: cf.shapes.circle(8).resample(10**12), "n = 1000000000000 is not allowed"),
        (lambda: cf.shapes.circle(8).resample("8"), "n = '8' is not allowed: it must be an integer from 4"),
        (lambda: cf.CurvatureFlow(eps="1"), "eps = '1' is not allowed: it must be a finite number >= 0"),
        (
            lambda: cf.CurvatureFlow(force=[1.0, 2.0]),
            r"force = \[1.0, 2.0\] is not allowed: it must be a finite number",
        ),
        (lambda: cf.SurfaceDiffusion(max_sweeps=2**32), "max_sweeps = 4294967296 is not allowed"),
        (lambda: cf.Redistribution(omega=1j), "omega = 1j is not allowed: it must be a finite number >= 0"),
        (lambda: cf.TangentialVelocity(1j).values(4), "alpha = 1j is not allowed"),
        (
            lambda: cf.TangentialVelocity(["a"] * 4).values(4),
            "the tangential velocity must be an array of real",
        ),
    ],
)
def test_numbers_and_counts_of_the_wrong_type_or_size_are_rejected(make: object, message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=message):
        make()  # type: ignore[operator]


def test_shapes_out_of_the_curve_scale_are_rejected() -> None:
    with pytest.raises(cf.InvalidCurveError, match="node 0 at \\(1e200, 0\\) is too far out"):
        cf.shapes.circle(8, radius=1e200)
    with pytest.raises(cf.InvalidCurveError, match=r"nodes 0 and 1 are only 7\.65366864730179\de-301 apart"):
        cf.shapes.circle(8, radius=1e-300)


@pytest.mark.parametrize("flow", [cf.CurvatureFlow(), cf.SurfaceDiffusion()])
def test_a_curve_at_the_small_end_of_its_range_evolves_as_the_unit_one_scaled(flow: cf.Flow) -> None:
    """x → s·x maps each flow to itself with t → s²·t (curvature) or s⁴·t (surface diffusion)
    down to the smallest curve it takes; curvature flow used to stop with "nodes crossed" below a
    spacing of 1e-81 (its fold test's h⁴ underflowed)."""
    # The iterated schemes' tol is a length, so it would have to scale too: semi-implicit.
    scheme, power, s = (
        ("semi-implicit", 2, 1e-140) if isinstance(flow, cf.CurvatureFlow) else (None, 4, 1e-72)
    )
    unit = cf.shapes.ellipse(64, 2.0, 1.0)
    dt, t_end = 1e-4, 1e-2
    tiny = cf.Curve(unit.xy * s)
    ours = cf.evolve(tiny, flow, scheme=scheme, dt=dt * s**power, t_end=t_end * s**power)
    reference = cf.evolve(unit, flow, scheme=scheme, dt=dt, t_end=t_end)
    assert ours.stats.steps == 100
    np.testing.assert_allclose(ours.curves[-1].xy / s, reference.curves[-1].xy, rtol=0, atol=1e-12)


def test_surface_diffusion_refuses_curves_whose_time_scale_leaves_the_floats() -> None:
    unit = cf.shapes.ellipse(64, 2.0, 1.0)
    flow = cf.SurfaceDiffusion()
    with pytest.raises(
        cf.InvalidCurveError,
        match=r"only 9\.8\d+e-77 apart: surface diffusion takes segments of at least 1e-75",
    ):
        cf.evolve(cf.Curve(unit.xy * 1e-75), flow, dt=1e-300, t_end=1e-299)
    with pytest.raises(cf.InvalidCurveError, match=r"the curve is 9\.68\d+e75 long: .* at most 1e75"):
        cf.evolve(cf.Curve(unit.xy * 1e75), flow, dt=1.0, t_end=1.0)


def test_a_curvature_flow_figure_eight_is_evolved_not_declared_collapsed() -> None:
    # Its signed area is 0 and stays 0 (rotation index 0), so the area cannot signal a collapse.
    sol = cf.evolve(cf.shapes.figure_eight(64), cf.CurvatureFlow(), dt=1e-4, t_end=0.05)
    assert sol.stop_reason == "t_end" and sol.stats.steps == 500
    assert sol.length[-1] < sol.length[0]


def test_an_unknown_scheme_lists_the_valid_ones() -> None:
    with pytest.raises(cf.InvalidParameterError) as info:
        run(scheme="crank-nicolson")
    text = str(info.value)
    for name in ("explicit", "semi-implicit", "fully-implicit", "higher-order"):
        assert repr(name) in text


def test_negative_eps_and_omega_are_rejected() -> None:
    with pytest.raises(cf.InvalidParameterError, match=r"eps = -1\.0"):
        cf.CurvatureFlow(eps=-1.0)
    with pytest.raises(cf.InvalidParameterError, match=r"omega = -2\.0"):
        cf.Redistribution(omega=-2.0)
    with pytest.raises(cf.InvalidParameterError, match="kappa2 = nan"):
        cf.Redistribution(kappa2=float("nan"))
    with pytest.raises(cf.InvalidParameterError, match="not both"):
        cf.Redistribution(omega=1.0, kappa1=1.0)
    with pytest.raises(cf.InvalidParameterError, match=r"max_speed = 0\.0 .* > 0"):
        cf.Redistribution(omega=1.0, max_speed=0.0)


def test_a_bounded_tangential_velocity_is_refused_by_surface_diffusion() -> None:
    with pytest.raises(cf.InvalidParameterError, match="SurfaceDiffusion's length equation"):
        cf.evolve(
            cf.shapes.circle(32),
            cf.SurfaceDiffusion(),
            dt=1e-3,
            t_end=1e-3,
            redistribution=cf.Redistribution(omega=1.0, max_speed=1.0),
        )


def test_a_prescribed_velocity_of_the_wrong_length_is_rejected() -> None:
    with pytest.raises(cf.InvalidParameterError, match="shape \\(3,\\) for a curve of 32 nodes"):
        run(redistribution=cf.TangentialVelocity([1.0, 2.0, 3.0]))


def test_a_force_of_the_wrong_shape_or_with_nan_is_a_force_error() -> None:
    with pytest.raises(cf.ForceError, match="returned 31 values for 32 nodes"):
        run(flow=cf.CurvatureFlow(force=lambda x, y: x[:-1]))
    with pytest.raises(cf.ForceError, match="shape \\(32,\\)"):
        run(flow=cf.CurvatureFlow(force=lambda x, y: np.zeros((32, 2))))
    with pytest.raises(cf.ForceError, match="force is NaN at node 0"):
        run(flow=cf.CurvatureFlow(force=lambda x, y: np.where(y == 0.0, np.nan, 1.0)))


@pytest.mark.parametrize(
    ("values", "message"),
    [
        # float64 conversion would drop the imaginary part, parse text, and read through a mask.
        (lambda x: x * 1j, "returned values of dtype complex128; it must return real numbers"),
        (lambda x: ["1"] * len(x), "returned values of dtype <U1; it must return real numbers"),
        (lambda x: x > 0, "returned values of dtype bool; it must return real numbers"),
        (lambda x: np.ma.masked_less(x, 0.0), "returned a masked array with masked values"),
    ],
)
def test_a_force_that_returns_no_real_numbers_is_a_force_error(values: object, message: str) -> None:
    with pytest.raises(cf.ForceError, match=message):
        run(flow=cf.CurvatureFlow(force=lambda x, y: values(x)))  # type: ignore[operator]


def test_a_force_returning_ints_a_list_or_float32_is_taken() -> None:
    reference = run(flow=cf.CurvatureFlow(force=1.0))
    for values in (
        lambda x: np.ones(len(x), int),
        lambda x: [1.0] * len(x),
        lambda x: np.ones_like(x, np.float32),
    ):
        sol = run(flow=cf.CurvatureFlow(force=lambda x, y, v=values: v(x)))
        np.testing.assert_allclose(sol.area, reference.area, rtol=1e-12)


def test_a_force_that_raises_is_the_cause_of_a_force_error() -> None:
    def force(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        raise KeyError("no such material")

    with pytest.raises(cf.ForceError, match="the force callable raised KeyError: 'no such material'") as info:
        run(flow=cf.CurvatureFlow(force=force))
    assert isinstance(info.value.__cause__, KeyError) and info.value.solution is None


def failing_after_five_calls(error: BaseException) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """A zero force that raises ``error`` from its sixth call on."""
    calls = 0

    def force(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        nonlocal calls
        calls += 1
        if calls > 5:
            raise error
        return np.zeros_like(x)

    return force


def test_a_force_that_raises_mid_run_keeps_the_states_computed_before() -> None:
    force = failing_after_five_calls(ZeroDivisionError("material table ran out"))

    with pytest.raises(
        cf.ForceError,
        match=r"raised ZeroDivisionError: material table ran out in step 6 starting at t = 0\.005",
    ) as info:
        run(flow=cf.CurvatureFlow(force=force), scheme="semi-implicit", t_end=1.0)
    error = info.value
    assert isinstance(error.__cause__, ZeroDivisionError)
    # The run's set-up makes the first evaluation, which serves step 1; each later semi-implicit
    # step makes one at its start, so the sixth call fails in step 6, at t = 5Δt.
    assert error.step == 6 and error.time == pytest.approx(5e-3)
    assert error.solution is not None and len(error.solution.times) == 6


def test_the_force_callable_is_called_once_per_evaluation_with_all_nodes() -> None:
    calls: list[int] = []

    def force(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        calls.append(x.size)
        return np.ones_like(x)

    sol = run(flow=cf.CurvatureFlow(eps=1.0, force=force), scheme="semi-implicit", t_end=0.005)
    # The semi-implicit scheme needs the force once per step, at the state it starts from.
    assert calls == [32] * sol.stats.steps


def field_grid(lo: float = -2.0, hi: float = 2.0, m: int = 41) -> tuple[np.ndarray, np.ndarray]:
    axis = np.linspace(lo, hi, m)
    return axis, axis


def test_a_field_grid_that_is_not_regular_is_rejected() -> None:
    x, y = field_grid()
    x[3] += 0.01
    field = cf.ScalarField(np.ones((y.size, x.size)), x=x, y=y)
    with pytest.raises(cf.FieldError, match="x grid is not regular: line 3"):
        run(flow=cf.CurvatureFlow(force=field))


def test_a_field_that_does_not_cover_the_curve_is_rejected() -> None:
    x, y = field_grid(-0.5, 0.5)
    field = cf.ScalarField(np.ones((y.size, x.size)), x=x, y=y)
    with pytest.raises(cf.FieldError, match=r"node 0 at \(1, 0\) lies outside the field grid"):
        run(flow=cf.CurvatureFlow(force=field))


def test_a_field_with_values_of_the_wrong_shape_is_rejected() -> None:
    x, y = field_grid()
    with pytest.raises(cf.FieldError, match="shape \\(len\\(y\\), len\\(x\\)\\)"):
        run(flow=cf.CurvatureFlow(force=cf.ScalarField(np.ones((3, 3)), x=x, y=y)))


@pytest.mark.parametrize(
    ("make", "message"),
    [
        # Same size as the right shape, so only the constructor can tell (the core sees the values flat).
        (lambda: cf.ScalarField(np.ones((5, 3)), x=np.arange(5.0), y=np.arange(3.0)), "it looks transposed"),
        (lambda: cf.ScalarField(np.ones((3, 3)), x=np.ones((3, 3)), y=np.arange(3.0)), "x must be a 1-D"),
        (lambda: cf.ScalarField(np.ones((1, 3)), x=np.arange(3.0), y=[0.0]), "y must be a 1-D .* at least 2"),
        (
            lambda: cf.ScalarField([["a"]], x=[0.0, 1.0], y=[0.0, 1.0]),
            "values must be an array of real numbers",
        ),
        (lambda: cf.ScalarField(np.ones((2, 2)) * 1j, x=[0.0, 1.0], y=[0.0, 1.0]), "dtype complex128"),
        (
            lambda: cf.VectorField(np.ones((2, 3)), np.ones((3, 3)), x=np.arange(3.0), y=np.arange(2.0)),
            r"v has shape \(3, 3\), but the grid needs shape \(len\(y\), len\(x\)\) = \(2, 3\)$",
        ),
    ],
)
def test_a_field_of_the_wrong_shape_is_rejected_when_made(make: object, message: str) -> None:
    with pytest.raises(cf.FieldError, match=message):
        make()  # type: ignore[operator]


def test_a_breakdown_keeps_the_solution_up_to_the_last_good_step() -> None:
    # Table 4.1's unstable row: explicit, n = 160, Δt = 6.25e-3 ≫ h²/2.
    with pytest.raises(cf.BreakdownError) as info:
        run(cf.shapes.circle(160), scheme="explicit", dt=6.25e-3, t_end=0.1, save_every=1000)
    err = info.value
    assert isinstance(err, ArithmeticError)
    assert err.time is not None and 0.0 < err.time < 0.1
    assert err.step is not None and err.step >= 2
    assert f"step {err.step}" in str(err)
    sol = err.solution
    assert sol is not None and sol.stop_reason is None
    assert sol.times[-1] == pytest.approx(err.time)
    assert np.all(np.isfinite(sol.curves[-1].xy))


def test_non_converging_iterations_raise_a_convergence_error() -> None:
    with pytest.raises(cf.ConvergenceError, match="did not converge in 2 iterations") as info:
        run(cf.shapes.nonconvex(100), scheme="higher-order", max_iter=2, tol=1e-14)
    assert info.value.solution is not None


def test_one_gauss_seidel_sweep_is_named_in_the_singular() -> None:
    flow = cf.SurfaceDiffusion(solver="gauss-seidel", max_sweeps=1)
    with pytest.raises(
        cf.ConvergenceError, match=r"Gauss–Seidel did not converge in 1 sweep \(last change 0\.\d+ is"
    ) as info:
        cf.evolve(cf.shapes.ellipse(50, a=2.0, b=1.0), flow, dt=1e-3, t_end=0.01)
    assert info.value.step == 1
    # Its own settings, not the curvature schemes' max_iter and tol.
    assert "raise max_sweeps, or use the direct solver" in str(info.value)
    assert "max_iter" not in str(info.value)


def test_a_callback_can_stop_the_run_and_its_exceptions_propagate() -> None:
    seen: list[float] = []

    def stop_after_three(info: cf.StepInfo) -> bool:
        seen.append(info.time)
        assert info.xy.shape == (32, 2) and info.system_lengths.shape == (32,)
        return info.step == 3

    sol = run(callback=stop_after_three, t_end=1.0)
    assert str(sol.stop_reason) == "callback"
    assert sol.times[-1] == pytest.approx(3e-3) and seen == pytest.approx([1e-3, 2e-3, 3e-3])

    def fail(info: cf.StepInfo) -> None:
        raise RuntimeError("observer failed")

    with pytest.raises(RuntimeError, match="observer failed"):
        run(callback=fail)


def test_a_clockwise_curve_is_reversed_and_the_solution_says_so() -> None:
    ccw = cf.shapes.ellipse(64)
    sol = run(ccw.reversed())
    assert sol.reoriented and not run(ccw).reoriented
    assert sol.area[-1] == pytest.approx(run(ccw).area[-1], abs=1e-14)


def test_an_interrupt_in_the_force_passes_through_with_the_states_up_to_then() -> None:
    # Ctrl-C while the force runs must stay a KeyboardInterrupt (not a ForceError, which is a
    # ValueError that `except ValueError` would swallow), and keeps what was computed.
    force = failing_after_five_calls(KeyboardInterrupt())

    with pytest.raises(cf.RunInterrupted) as info:
        run(flow=cf.CurvatureFlow(force=force), scheme="semi-implicit", t_end=1.0)
    assert isinstance(info.value, KeyboardInterrupt)
    partial = info.value.solution
    assert partial is not None
    assert len(partial) == 6 and partial.times[-1] == pytest.approx(5e-3) and partial.stop_reason is None


def test_system_exit_in_the_force_passes_through() -> None:
    def force(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        raise SystemExit(3)

    with pytest.raises(SystemExit) as info:
        run(flow=cf.CurvatureFlow(force=force))
    assert info.value.code == 3


def test_an_interrupt_in_the_callback_keeps_the_states_up_to_then() -> None:
    def callback(info: cf.StepInfo) -> None:
        if info.step == 7:
            raise KeyboardInterrupt

    with pytest.raises(cf.RunInterrupted) as info:
        cf.evolve(cf.shapes.circle(20), cf.SurfaceDiffusion(), dt=1e-4, t_end=1.0, callback=callback)
    partial = info.value.solution
    assert partial is not None
    assert len(partial) == 8 and partial.times[-1] == pytest.approx(7e-4) and partial.stop_reason is None


def test_a_callback_value_without_a_truth_value_is_a_typed_error() -> None:
    with pytest.raises(
        cf.InvalidParameterError,
        match="the callback returned a ndarray, which is neither true nor false: return True to stop",
    ) as info:
        run(callback=lambda step: np.array([True, False]))
    assert isinstance(info.value.__cause__, ValueError)


_OUT_OF_MEMORY = """
import resource, sys
import curveflow as cf
curve = cf.shapes.circle(10**6)
with open("/proc/self/status") as status:
    used = next(int(line.split()[1]) for line in status if line.startswith("VmSize:")) * 1024
# 100 MB more than the process holds: the workspace of either flow is 0.2 to 0.3 GB.
resource.setrlimit(resource.RLIMIT_AS, (used + 100 * 2**20, resource.RLIM_INFINITY))
for flow in (cf.SurfaceDiffusion(), cf.CurvatureFlow()):
    try:
        cf.evolve(curve, flow, dt=1e-20, t_end=1e-20)
    except cf.OutOfMemoryError as err:
        assert isinstance(err, MemoryError) and err.solution is None, err
        print(err)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc and limits RLIMIT_AS")
def test_a_workspace_that_does_not_fit_is_a_memory_error_not_an_abort() -> None:
    """Under a limit on the address space, a curve of 10⁶ nodes used to abort the process
    (``memory allocation of 8000000 bytes failed``, SIGABRT); each flow now raises an
    OutOfMemoryError naming the size of the allocation that failed, and the process goes on."""
    done = subprocess.run([sys.executable, "-c", _OUT_OF_MEMORY], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert (
        lines
        == [
            "cannot allocate 8000000 bytes for the run's workspace: not enough memory is free "
            "(or the process's limit, ulimit -v, is lower); give fewer nodes (Curve.resample(n)) "
            "or free memory"
        ]
        * 2
    )


def test_surface_diffusion_refuses_the_crossing_policy_of_curvature_flow() -> None:
    with pytest.raises(cf.InvalidParameterError, match="crossing = 'ignore' is a setting of CurvatureFlow"):
        cf.evolve(cf.shapes.ellipse(32), cf.SurfaceDiffusion(), dt=1e-4, t_end=1e-3, crossing="ignore")
