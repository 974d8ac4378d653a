"""Driving forces of every kind give the same run when they describe the same f, and the
expanding circle follows its exact law."""

from __future__ import annotations

import numpy as np
import pytest

import curveflow as cf

RUN = {"scheme": "higher-order", "dt": 1e-3, "t_end": 0.05}


def final_area(force: cf.flows.Force, curve: cf.Curve | None = None) -> float:
    sol = cf.evolve(curve or cf.shapes.circle(64), cf.CurvatureFlow(eps=0.0, force=force), **RUN)  # type: ignore[arg-type]
    return float(sol.area[-1])


def test_a_constant_force_expands_the_circle_by_its_discrete_exact_law() -> None:
    # Table 4.13's flow on a uniform n-gon: f n_i / ((h_i + h_{i+1})/2) is f cos(π/n) along
    # the radius, so the polygon stays regular with r(t) = 1 + f cos(π/n) t, and the
    # higher-order scheme integrates a constant speed exactly. Against the continuous law
    # π (1 + f t)² the difference is the O(h²) spatial error, 2.2e-4 here.
    n, f, t = 64, 2.0, 0.05
    radius = 1.0 + f * np.cos(np.pi / n) * t
    assert final_area(f) == pytest.approx(cf.shapes.circle(n, radius).area, rel=1e-12)
    assert final_area(f) == pytest.approx(np.pi * (1 + f * t) ** 2, rel=3e-4)


def test_a_callable_a_scalar_field_and_a_radial_vector_field_agree_with_the_constant() -> None:
    reference = final_area(2.0)
    assert final_area(lambda x, y: np.full_like(x, 2.0)) == pytest.approx(reference, abs=1e-13)
    axis = np.linspace(-3.0, 3.0, 61)
    gx, gy = np.meshgrid(axis, axis)
    # Bilinear interpolation reproduces a constant exactly.
    scalar = cf.ScalarField(np.full(gx.shape, 2.0), x=axis, y=axis)
    assert final_area(scalar) == pytest.approx(reference, abs=1e-13)
    # V = 2 r/|r| is twice the outer unit normal of every circle about the origin, so its
    # normal component is f = 2 up to the bilinear interpolation of V (a few 1e-3 on this
    # grid, and the discrete node normal is not exactly radial either).
    norm = np.maximum(np.hypot(gx, gy), 1e-3)
    vector = cf.VectorField(2.0 * gx / norm, 2.0 * gy / norm, x=axis, y=axis)
    assert final_area(vector) == pytest.approx(reference, rel=2e-3)


def test_a_position_dependent_force_moves_the_curve_where_it_acts() -> None:
    # f = x pushes the right half out and the left half in: the centroid moves right.
    sol = cf.evolve(cf.shapes.circle(128), cf.CurvatureFlow(eps=0.1, force=lambda x, y: x), **RUN)  # type: ignore[arg-type]
    start, end = sol.curves[0].xy.mean(axis=0), sol.curves[-1].xy.mean(axis=0)
    assert end[0] - start[0] > 0.02 and abs(end[1] - start[1]) < 1e-12


def test_the_curve_leaving_a_field_is_a_breakdown_with_the_partial_solution() -> None:
    axis = np.linspace(-1.2, 1.2, 25)
    field = cf.ScalarField(np.full((25, 25), 5.0), x=axis, y=axis)
    with pytest.raises(cf.FieldError, match="left the field grid") as info:
        cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(eps=0.0, force=field), dt=1e-3, t_end=1.0)
    sol = info.value.solution
    assert sol is not None and info.value.time is not None
    # r = 1 + 5t reaches 1.2 at t = 0.04.
    assert info.value.time == pytest.approx(0.04, abs=2e-3)


def test_a_shrinking_circle_ends_with_collapsed_at_its_extinction_time() -> None:
    sol = cf.evolve(cf.shapes.circle(64), cf.CurvatureFlow(eps=1.0), dt=1e-3, t_end=1.0, save_every=50)
    assert str(sol.stop_reason) == "collapsed"
    assert 0.498 <= sol.times[-1] <= 0.5
    assert np.all(np.isfinite(sol.area)) and sol.area[-1] < 0.01


def test_condition_raise_stops_and_halve_recovers() -> None:
    options = {"scheme": "semi-implicit", "dt": 0.05, "t_end": 0.2}
    flow = cf.CurvatureFlow(eps=0.1)
    fast = cf.TangentialVelocity(30.0)
    message = r"\(3\.6\)/\(3\.15\) fails at node \d+ for dt = 0\.05:"
    with pytest.raises(cf.StabilityConditionError, match=message):
        cf.evolve(cf.shapes.circle(20), flow, redistribution=fast, condition="raise", **options)  # type: ignore[arg-type]
    sol = cf.evolve(cf.shapes.circle(20), flow, redistribution=fast, condition="halve", **options)  # type: ignore[arg-type]
    assert str(sol.stop_reason) == "t_end" and sol.stats.halvings > 0 and sol.stats.condition_violations == 0


def test_a_tangential_velocity_function_that_raises_is_an_invalid_parameter() -> None:
    # As a force function that raises gives a ForceError with its exception as the cause.
    def broken(theta: np.ndarray) -> np.ndarray:
        return np.full_like(theta, 1.0 / (theta.size - len(theta)))

    velocity = cf.TangentialVelocity(broken)
    message = "the tangential velocity function broken raised ZeroDivisionError: float division by zero"
    with pytest.raises(cf.InvalidParameterError, match=message) as info:
        cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), redistribution=velocity, **RUN)  # type: ignore[arg-type]
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    with pytest.raises(cf.InvalidParameterError, match="function <lambda> raised KeyError: 'alpha'"):
        cf.TangentialVelocity(lambda theta: {}["alpha"]).values(8)
    # A masked result is refused as a masked force is: NumPy would read through the mask.
    masked = cf.TangentialVelocity(lambda theta: np.ma.masked_greater(np.sin(theta), 0.9))
    with pytest.raises(cf.InvalidParameterError, match="tangential velocity is a masked array with 1 masked"):
        masked.values(8)


def test_a_field_reads_its_own_copy_of_the_caller_s_arrays() -> None:
    # The field is frozen: changing the array it was made from after must not change the next run.
    axis = np.linspace(-3.0, 3.0, 61)
    values = np.full((61, 61), 2.0)
    field = cf.ScalarField(values, x=axis, y=axis)
    before = final_area(field)
    values[:] = -5.0
    axis *= 0.1
    assert final_area(field) == before
    assert final_area(field) == pytest.approx(final_area(2.0), abs=1e-13)
