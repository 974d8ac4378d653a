"""The public objects as values: readable reprs (sizes, parameters, endings, never a wall of
numbers), equality and hashing, immutability, copying and pickling."""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import numpy as np
import pytest

import curveflow as cf


def test_a_curve_names_its_size_length_polygon_area_and_turn() -> None:
    # The area shown is the polygon's: `Curve.area` is paper 1's fourth-order area (4.7),
    # 1.693 for this square, so the label must say which one it is.
    square = cf.Curve([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert repr(square) == "Curve(n=4, length=4, polygon_area=1, ccw, bbox=[0, 1]x[0, 1])"
    assert "cw," in repr(square.reversed()) and "ccw" not in repr(square.reversed())


def test_a_reversed_curve_keeps_node_0_and_is_a_read_only_value() -> None:
    square = cf.Curve([[0, 0], [1, 0], [1, 1], [0, 1]])
    back = square.reversed()
    assert back.xy.tolist() == [[0, 0], [0, 1], [1, 1], [1, 0]]
    assert back.polygon_area == -1.0 and not back.xy.flags.writeable
    assert back.reversed() == square and hash(back.reversed()) == hash(square)


def test_a_large_run_is_summarised_not_listed() -> None:
    sol = cf.evolve(cf.shapes.circle(1000), cf.CurvatureFlow(), dt=1e-3, t_end=0.01)
    text = repr(sol)
    assert text == "Solution(11 states of 1000 nodes, t = 0..0.01, steps=10, solves=31, stop_reason=t_end)"
    assert repr(sol.stats) == "Stats(steps=10, solves=31, condition_violations=0, halvings=0, sweeps=0)"
    assert len(repr(sol.curves[-1])) < 120


def test_flows_and_velocities_show_their_parameters() -> None:
    assert repr(cf.CurvatureFlow(eps=1.0, force=10.0)) == "CurvatureFlow(eps=1.0, force=10.0)"
    assert repr(cf.SurfaceDiffusion()) == "SurfaceDiffusion(solver='direct', tol=1e-10, max_sweeps=100000)"
    assert repr(cf.Redistribution(omega=1.0)) == "Redistribution(eps1=1.0, kappa1=1.0, kappa2=0.0, eps2=0.0)"
    assert (
        repr(cf.Redistribution(omega=1.0, max_speed=2.0))
        == "Redistribution(eps1=1.0, kappa1=1.0, kappa2=0.0, eps2=0.0, max_speed=2.0)"
    )
    assert repr(cf.TangentialVelocity(1.0)) == "TangentialVelocity(alpha=1.0)"
    field = cf.ScalarField(np.zeros((300, 400)), np.arange(400.0), np.arange(300.0))
    assert repr(field) == "ScalarField(300x400 grid)"


def test_equal_curves_hash_alike_whatever_the_sign_of_their_zeros() -> None:
    square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    signed = [[-0.0, 0.0], [1.0, -0.0], [1.0, 1.0], [-0.0, 1.0]]
    a, b = cf.Curve(square), cf.Curve(signed)
    assert a == b
    assert hash(a) == hash(b)
    assert len({a, b}) == 1


SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_a_pickled_curve_is_the_same_read_only_value(protocol: int) -> None:
    # Protocols 2-4 (multiprocessing's) restored the slot with a writeable array; 0 and 1
    # could not pickle a class with __slots__ at all.
    square = cf.Curve(SQUARE)
    back = pickle.loads(pickle.dumps(square, protocol=protocol))
    assert type(back) is cf.Curve
    assert back == square and hash(back) == hash(square)
    assert back.xy.tolist() == SQUARE
    assert not back.xy.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        back.xy[0, 0] = 5.0


def test_a_copied_curve_cannot_be_changed() -> None:
    square = cf.Curve(SQUARE)
    for copied in (copy.copy(square), copy.deepcopy(square), copy.deepcopy([square])[0]):
        assert copied == square and hash(copied) == hash(square)
        assert not copied.xy.flags.writeable
    # Its array cannot be made writeable again either: it is a view of read-only nodes.
    with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
        square.xy.setflags(write=True)
    assert square.xy.tolist() == SQUARE


def test_a_curve_follows_numpy_s_copy_protocol() -> None:
    square = cf.Curve(SQUARE)
    same = np.asarray(square, copy=False)
    assert np.shares_memory(same, square.xy) and not same.flags.writeable
    assert np.shares_memory(np.asarray(square), square.xy)
    assert np.asarray(square, dtype=np.float64, copy=False).tolist() == SQUARE
    copied = np.array(square, copy=True)
    assert not np.shares_memory(copied, square.xy) and copied.flags.writeable
    copied[0, 0] = 9.0
    assert square.xy[0, 0] == 0.0
    single = np.asarray(square, dtype=np.float32)
    assert single.dtype == np.float32 and single.tolist() == SQUARE
    with pytest.raises(ValueError, match="as float32 needs a copy, which copy=False forbids"):
        np.asarray(square, dtype=np.float32, copy=False)


def test_a_masked_curve_is_refused_unless_nothing_is_masked() -> None:
    xy = np.ma.masked_array(np.array([*SQUARE, [-0.5, 0.5]]), mask=False)
    xy[2, 1] = np.ma.masked
    with pytest.raises(
        cf.InvalidCurveError,
        match=r"^a curve is a masked array with 1 masked value, the first at node 2: masked values "
        r"are missing, not data; drop them \(np\.ma\.compress_rows for nodes\) or fill them "
        r"\(\.filled\(value\)\)$",
    ):
        cf.Curve(xy)
    assert cf.Curve(np.ma.compress_rows(xy)) == cf.Curve([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-0.5, 0.5]])
    xy[4] = np.ma.masked
    with pytest.raises(
        cf.InvalidCurveError, match=r"^a curve is a masked array with 3 masked values, the first"
    ):
        cf.Curve(xy)
    with pytest.raises(
        cf.InvalidCurveError, match=r"^y is a masked array with 2 masked values, the first at node 2"
    ):
        cf.Curve.from_xy(xy.data[:, 0], xy[:, 1])
    # Nothing masked: the values are all there (np.ma functions often return such arrays).
    assert cf.Curve(np.ma.masked_array(SQUARE, mask=False)) == cf.Curve(SQUARE)
    # A field's masked values are missing samples, refused as well.
    values = np.ma.masked_invalid([[1.0, np.nan], [1.0, 1.0]])
    with pytest.raises(cf.FieldError, match=r"^values is a masked array with 1 masked value: masked values"):
        cf.ScalarField(values, x=[0.0, 1.0], y=[0.0, 1.0])


def test_errors_pickle_with_their_attributes() -> None:
    # A worker process of a ProcessPoolExecutor sends its exception pickled: OutputError and
    # RunInterrupted could not be rebuilt (their __init__ takes other parameters than args),
    # which broke the pool.
    partial = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    written, failed = [Path("out/run.npz")], [(Path("out/run.nc"), "disk full")]
    output = cf.OutputError(failed, written)
    output.solution = partial
    interrupt = cf.RunInterrupted(partial)
    interrupt.files, interrupt.failures = written, failed
    errors: list[BaseException] = [output, interrupt]
    for cls in (getattr(cf.errors, name) for name in cf.errors.__all__):
        if issubclass(cls, cf.CurveflowError) and cls is not cf.OutputError:
            error = cls("step 3 failed", time=0.25, step=3, cause="nodes crossed", raw_solution={"a": 1})
            error.solution = partial
            errors.append(error)
    every_error = {getattr(cf.errors, name) for name in cf.errors.__all__} - {cf.DegenerateGridWarning}
    assert {type(e) for e in errors} == every_error
    for error in errors:
        back = pickle.loads(pickle.dumps(error))
        assert type(back) is type(error) and str(back) == str(error) and back.args == error.args
        assert back.solution == partial
        if isinstance(error, cf.CurveflowError) and not isinstance(error, cf.OutputError):
            assert (back.time, back.step, back.cause) == (0.25, 3, "nodes crossed")
            assert back.raw_solution == {"a": 1}
    back_output = pickle.loads(pickle.dumps(output))
    assert (back_output.failures, back_output.files) == (failed, written)
    assert str(back_output).startswith("cannot write out/run.nc: disk full")
    assert isinstance(back_output, OSError)
    back_interrupt = pickle.loads(pickle.dumps(interrupt))
    assert (back_interrupt.failures, back_interrupt.files) == (failed, written)


def test_fields_copy_their_arrays_and_compare_by_value() -> None:
    values, axis = np.ones((3, 2)), np.array([0.0, 1.0])
    rows = np.array([0.0, 1.0, 2.0])
    field = cf.ScalarField(values, x=axis, y=rows)
    values[:] = 7.0
    axis[1] = 5.0
    assert field.values.tolist() == [[1.0, 1.0]] * 3 and field.x.tolist() == [0.0, 1.0]
    for array in (field.values, field.x, field.y):
        assert not array.flags.writeable
    same = cf.ScalarField(np.ones((3, 2)), x=[-0.0, 1.0], y=[0.0, 1.0, 2.0])
    assert same == field and hash(same) == hash(field)
    assert cf.ScalarField(np.zeros((3, 2)), x=[0.0, 1.0], y=[0.0, 1.0, 2.0]) != field
    assert pickle.loads(pickle.dumps(field)) == field
    assert not pickle.loads(pickle.dumps(field)).values.flags.writeable
    u = np.zeros((3, 2))
    vector = cf.VectorField(u, np.ones((3, 2)), x=[0.0, 1.0], y=[0.0, 1.0, 2.0])
    u[0, 0] = 3.0
    assert vector.u[0, 0] == 0.0 and not vector.u.flags.writeable
    twin = cf.VectorField(np.zeros((3, 2)), np.ones((3, 2)), x=[0.0, 1.0], y=[0.0, 1.0, 2.0])
    assert twin == vector and hash(twin) == hash(vector) and twin != field
    # Flows holding equal fields are equal too (their generated == compares the force).
    assert cf.CurvatureFlow(force=same) == cf.CurvatureFlow(force=field)


def test_a_tangential_velocity_copies_its_array_and_compares_by_value() -> None:
    alpha = np.array([0.0, 1.0, 2.0, 3.0])
    velocity = cf.TangentialVelocity(alpha)
    alpha[:] = 9.0
    assert velocity.values(4).tolist() == [0.0, 1.0, 2.0, 3.0]
    assert not velocity.alpha.flags.writeable  # type: ignore[union-attr]
    same = cf.TangentialVelocity([-0.0, 1.0, 2.0, 3.0])
    assert same == velocity and hash(same) == hash(velocity)
    assert cf.TangentialVelocity([0.0, 1.0, 2.0, 4.0]) != velocity
    assert cf.TangentialVelocity(1.0) != cf.TangentialVelocity([1.0] * 4)
    assert cf.TangentialVelocity(1) == cf.TangentialVelocity(1.0)
    assert hash(cf.TangentialVelocity(1)) == hash(cf.TangentialVelocity(np.array(1.0)))
    assert cf.TangentialVelocity(np.sin) == cf.TangentialVelocity(np.sin) != cf.TangentialVelocity(np.cos)
    assert len({velocity, same, cf.TangentialVelocity(np.sin)}) == 2
    back = pickle.loads(pickle.dumps(velocity))
    assert back == velocity and not back.alpha.flags.writeable  # type: ignore[union-attr]
    # values() gives the caller an array of its own.
    given = velocity.values(4)
    given[0] = 5.0
    assert velocity.values(4)[0] == 0.0


def test_a_solution_s_arrays_are_read_only() -> None:
    sol = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    arrays = {
        name: getattr(sol, name)
        for name in ("times", "area", "polygon_area", "length", "spacing_ratio", "isoperimetric_ratio")
    }
    arrays |= {"iterations": sol.iterations, "step_solves": sol.stats.step_solves}
    for name, array in arrays.items():
        assert not array.flags.writeable, name
    length = sol.length
    with pytest.raises(ValueError, match="read-only"):
        length /= length[0]
    assert sol.length[0] == pytest.approx(2 * 16 * np.sin(np.pi / 16), rel=1e-14)
    relative = sol.length / sol.length[0]  # a new array, the caller's
    assert relative[0] == 1.0 and relative.flags.writeable
    for curve in sol.curves:
        assert not curve.xy.flags.writeable


def test_solutions_compare_all_their_data_and_pickle() -> None:
    def run(force: float = 1.0, t_end: float = 0.02, scheme: str = "higher-order") -> cf.Solution:
        flow = cf.CurvatureFlow(force=force)
        return cf.evolve(cf.shapes.circle(16), flow, dt=0.01, t_end=t_end, scheme=scheme)

    sol = run()
    assert sol == run() and sol != run(force=2.0) and sol != run(t_end=0.03)
    assert sol != run(scheme="explicit") and sol != 1
    for name, value in (("scheme", "explicit"), ("flow", "CurvatureFlow(eps=1.0, force=2.0)")):
        other = copy.copy(sol)
        setattr(other, name, value)
        assert other != sol
    other = copy.copy(sol)
    other.flow = "CurvatureFlow(eps=1.0, force=1.0)"  # the flow's text, as read_solution gives it
    assert other == sol
    with pytest.raises(TypeError, match="unhashable"):
        hash(sol)
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(sol, protocol=protocol))
        assert back == sol and back.flow == cf.CurvatureFlow(force=1.0)
        assert not back.length.flags.writeable and not back.stats.step_solves.flags.writeable
        assert not back.isoperimetric_ratio.flags.writeable
    deep = copy.deepcopy(sol)
    assert deep == sol and not deep.times.flags.writeable


def test_a_solution_of_a_lambda_force_pickles_with_the_flow_s_text() -> None:
    # A lambda or a closure does not pickle: the solution must, to come back from a worker process.
    scale = 0.5
    flow = cf.CurvatureFlow(force=lambda x, y: scale * x)
    sol = cf.evolve(cf.shapes.circle(16), flow, dt=0.01, t_end=0.02)
    back = pickle.loads(pickle.dumps(sol))
    assert back.flow == "CurvatureFlow(eps=1.0, force=<lambda>)"
    assert back == sol and back.curves == sol.curves
    assert sol.flow is flow  # the solution itself keeps its flow
    assert copy.deepcopy(sol).flow == flow


def test_resample_to_a_spacing() -> None:
    ellipse = cf.shapes.ellipse(2000, a=2.0, b=1.0)
    coarse = ellipse.resample(spacing=0.1)
    assert coarse.n == round(ellipse.length / 0.1) == 97
    segments = np.hypot(*np.diff(np.vstack([coarse.xy, coarse.xy[:1]]), axis=0).T)
    # Equal in arc length along the 2000-gon: the chords differ from L/n by the sagitta only.
    assert np.allclose(segments, ellipse.length / coarse.n, rtol=2e-3)
    assert cf.shapes.circle(8).resample(spacing=100.0).n == 4  # never below the minimum
    for bad in ({}, {"n": 10, "spacing": 0.1}):
        with pytest.raises(cf.InvalidParameterError, match=r"either n .* or spacing"):
            ellipse.resample(**bad)  # type: ignore[arg-type]
    with pytest.raises(cf.InvalidParameterError, match=r"spacing = -1\.0 is not allowed"):
        ellipse.resample(spacing=-1.0)
