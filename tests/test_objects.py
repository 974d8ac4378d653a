"""The public objects as values: readable reprs (sizes, parameters, endings, never a wall of
numbers), equality and hashing."""

from __future__ import annotations

import numpy as np

import curveflow as cf


def test_a_curve_names_its_size_length_polygon_area_and_turn() -> None:
    # The area shown is the polygon's: `Curve.area` is paper 1's fourth-order area (4.7),
    # 1.693 for this square, so the label must say which one it is.
    square = cf.Curve([[0, 0], [1, 0], [1, 1], [0, 1]])
    assert repr(square) == "Curve(n=4, length=4, polygon_area=1, ccw, bbox=[0, 1]x[0, 1])"
    assert "cw," in repr(square.reversed()) and "ccw" not in repr(square.reversed())


def test_a_large_run_is_summarised_not_listed() -> None:
    sol = cf.evolve(cf.shapes.circle(1000), cf.CurvatureFlow(), dt=1e-3, t_end=0.01)
    text = repr(sol)
    assert text == "Solution(11 states of 1000 nodes, t = 0..0.01, steps=10, solves=40, stop_reason=t_end)"
    assert repr(sol.stats) == "Stats(steps=10, solves=40, condition_violations=0, halvings=0, sweeps=0)"
    assert len(repr(sol.curves[-1])) < 120


def test_flows_and_velocities_show_their_parameters() -> None:
    assert repr(cf.CurvatureFlow(eps=1.0, force=10.0)) == "CurvatureFlow(eps=1.0, force=10.0)"
    assert repr(cf.SurfaceDiffusion()) == "SurfaceDiffusion(solver='direct', tol=1e-10, max_sweeps=100000)"
    assert repr(cf.Redistribution(omega=1.0)) == "Redistribution(eps1=1.0, kappa1=1.0, kappa2=0.0, eps2=0.0)"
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
