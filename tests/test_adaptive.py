"""Adaptive time steps through the Python entry point: runs without ``dt`` on traced contours
agree with fine fixed-step runs to the tolerance, save times are exact, the statistics are
kept, and every contradictory or out-of-range setting is refused with its name."""

from __future__ import annotations

import functools
import math
import re
import tomllib
from typing import Any

import numpy as np
import pytest

import curveflow as cf
from curveflow import runfile
from curveflow.evolve import default_redistribution


def traced_blob() -> cf.Curve:
    """A disk with a bar traced from a 70 × 90 binary image: 216 nodes at pixel spacing, with the
    staircase curvature a real contour has (the horse's, 2644 nodes, is the slow test's)."""
    yy, xx = np.mgrid[0:70, 0:90]
    image = ((xx - 30) ** 2 + (yy - 35) ** 2 < 20**2) | ((abs(xx - 58) < 22) & (abs(yy - 35) < 8))
    return cf.io.curve_from_image(image)


def shape_distance(a: cf.Curve, b: cf.Curve) -> float:
    """The largest distance of a node of ``a`` from the polygon ``b`` (its shape, not its nodes)."""
    p, s0 = a.xy[:, None, :], b.xy[None, :, :]
    d = np.roll(b.xy, -1, axis=0)[None] - s0
    t = np.clip(((p - s0) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return float(np.sqrt(((p - s0 - t[..., None] * d) ** 2).sum(-1)).min(axis=1).max())


def size(curve: cf.Curve) -> float:
    return curve.length / (2 * math.pi)


def reference(curve: cf.Curve, flow: cf.CurvatureFlow, t_end: float, steps: int) -> cf.Curve:
    """The higher-order scheme with many fixed steps and the redistribution an adaptive run takes
    by default."""
    sol = cf.evolve(
        curve,
        flow,
        redistribution=default_redistribution(curve, flow),
        dt=t_end / steps,
        t_end=t_end,
        save_every=10**9,
    )
    return sol.curves[-1]


@pytest.mark.parametrize("scheme", cf.SCHEMES)
def test_a_traced_contour_runs_with_every_default_and_agrees_with_a_fine_run(scheme: str) -> None:
    # The default rtol 1e-3 of the curve's size R (30.5 pixels here). Every scheme lands within
    # rtol · R of the reference, measured 2026-12-22: higher-order (second order) 0.05, explicit 0.30,
    # semi-implicit 0.25, fully implicit 0.10. The first-order schemes propagate the local
    # extrapolation of their step doubling (second order); without it their errors per step added
    # up to 0.2-0.9 √rtol · R / 10 (6-28 rtol · R).
    curve, flow, t_end = traced_blob(), cf.CurvatureFlow(eps=1.0), 40.0
    sol = cf.evolve(curve, flow, t_end=t_end, scheme=scheme)
    assert sol.stop_reason == "t_end" and sol.times[-1] == t_end
    assert sol.spacing_ratio[-1] > 0.1  # the default redistribution keeps the grid
    error = shape_distance(sol.curves[-1], reference(curve, flow, t_end, 20_000))
    assert error <= 1e-3 * size(curve), (scheme, error)
    # The area law dA/dt = −2π of curve shortening, to the staircase's spatial error.
    assert sol.polygon_area[-1] == pytest.approx(curve.polygon_area - 2 * math.pi * t_end, rel=2e-3)


def circle_radius_under_the_force_law(force: float, t: float) -> float:
    """The radius at ``t`` of the unit circle under dr/dt = -1/r + force (ε = 1, 0 < force < 1), from
    the closed form t(r) = F(r) - F(1), F(r) = r/force + ln|force r - 1|/force², by bisection."""

    def elapsed(r: float) -> float:
        primitive = lambda q: q / force + math.log(abs(force * q - 1.0)) / force**2  # noqa: E731
        return primitive(r) - primitive(1.0)

    low, high = 0.0, 1.0  # the circle shrinks: the time elapsed grows as r falls
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if elapsed(mid) < t else (mid, high)
    return 0.5 * (low + high)


def test_a_circle_under_the_force_law_lands_within_the_tolerance() -> None:
    # dr/dt = -1/r + f on the unit circle, f = 0.5, to t = 0.5: r = 0.65043 (closed form). The 64-node
    # polygon's own solution (4000 fixed higher-order steps, 5e-10 from 20 000) lies 4.66e-4 inside it,
    # a spatial error of order 2 (1.17e-4 at 128 nodes: 4.0 times less), which no step size removes;
    # the time error is measured against it. Measured 2026-12-22 with error per unit step, max over
    # the nodes / (rtol · R) at rtol 1e-3 and 1e-5: explicit 0.059, 0.65; semi-implicit 0.76, 1.12;
    # fully implicit 0.37, 1.02; higher-order 0.13, 0.86 (with error per step 0.48, 0.72; 1.18, 1.53;
    # 0.46, 0.65; 0.14, 3.08). Above 1 because a shrinking circle amplifies a radial error (two
    # concentric circles keep r1² - r2², so r1 - r2 grows as they shrink): the steps' errors add up
    # to the tolerance and the flow enlarges them. Held to 1.5.
    force, t_end = 0.5, 0.5
    exact = circle_radius_under_the_force_law(force, t_end)
    assert exact == pytest.approx(0.6504342460073396, rel=1e-12)
    flow = cf.CurvatureFlow(eps=1.0, force=force)
    polygon = {}
    for n in (64, 128):
        fixed = cf.evolve(cf.shapes.circle(n), flow, dt=t_end / 4000, t_end=t_end, save_every=10**9)
        polygon[n] = float(np.hypot(*fixed.curves[-1].xy.T).mean())
    assert (exact - polygon[64]) / (exact - polygon[128]) == pytest.approx(4.0, rel=0.01)
    for scheme in cf.SCHEMES:
        for rtol in (1e-3, 1e-5):
            sol = cf.evolve(cf.shapes.circle(64), flow, t_end=t_end, scheme=scheme, rtol=rtol)
            r = np.hypot(*sol.curves[-1].xy.T)
            error = float(np.abs(r - polygon[64]).max()) / (rtol * exact)
            assert error <= 1.5, (scheme, rtol, error)


def test_a_driving_force_and_surface_diffusion_run_adaptively() -> None:
    curve = traced_blob()
    flow = cf.CurvatureFlow(eps=1.0, force=0.2)
    sol = cf.evolve(curve, flow, t_end=40.0)
    error = shape_distance(sol.curves[-1], reference(curve, flow, 40.0, 20_000))
    # Measured 0.055 rtol · R (47 steps, 2026-12-22; 0.05 with error per step).
    assert error <= 0.1 * 1e-3 * size(curve), error / (1e-3 * size(curve))
    # Surface diffusion to a near-circle: its time scale is R⁴ (8.6e5 pixel⁴); by t = 3e5 the bar
    # has been absorbed. An adaptive run takes the structure-preserving scheme: the area is kept to
    # round-off (the paper's scheme, with the adaptive run's large steps, gained 0.32 % here and
    # 52 % on the horse to t = 2e9).
    sd = cf.evolve(curve, cf.SurfaceDiffusion(), t_end=3e5)
    assert sd.stop_reason == "t_end" and sd.scheme == "structure-preserving"
    assert sd.polygon_area[-1] == pytest.approx(curve.polygon_area, rel=1e-12)
    assert sd.isoperimetric_ratio[-1] < 1.01 < sd.isoperimetric_ratio[0]
    assert sd.stats.steps < 200, sd.stats.steps
    paper = cf.evolve(curve, cf.SurfaceDiffusion(), scheme="semi-implicit", t_end=3e5)
    assert paper.polygon_area[-1] == pytest.approx(curve.polygon_area, rel=5e-3)
    assert paper.isoperimetric_ratio[-1] < 1.01


def test_the_statistics_of_an_adaptive_run() -> None:
    sol = cf.evolve(cf.shapes.nonconvex(200), cf.CurvatureFlow(eps=1.0, force=10.0), t_end=0.02)
    stats = sol.stats
    assert stats.accepted == stats.steps == len(stats.step_sizes) == len(stats.step_solves)
    assert float(np.sum(stats.step_sizes)) == pytest.approx(0.02, rel=1e-12)
    reasons = {"error", "convergence", "condition", "crossing", "degenerate", "collapse", "other"}
    assert set(stats.rejected) <= reasons
    assert stats.rejected_total == sum(stats.rejected.values())
    assert not stats.step_sizes.flags.writeable
    # A fixed-step run has neither.
    fixed = cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(eps=1.0), dt=0.01, t_end=0.05)
    assert fixed.stats.rejected == {} and len(fixed.stats.step_sizes) == 0
    assert fixed.settings["dt"] == 0.01 and sol.settings["dt"] is None and sol.settings["rtol"] == 1e-3


def test_the_explicit_scheme_runs_at_its_stability_limit_by_rejections() -> None:
    # Forward Euler is stable only for Δt below about h²/2; the controller finds that limit from
    # the error estimate (steps that grow past it are rejected) and the run stays accurate: within
    # rtol · R of a fine run (measured 0.30, 2026-12-22).
    curve, flow = cf.shapes.nonconvex(200), cf.CurvatureFlow(eps=1.0)
    sol = cf.evolve(curve, flow, scheme="explicit", t_end=2e-3)
    assert sol.stop_reason == "t_end"
    assert sol.stats.rejected.get("error", 0) >= 1
    error = shape_distance(sol.curves[-1], reference(curve, flow, 2e-3, 2000))
    assert error <= 1e-3 * size(curve), error


def test_save_at_lands_exactly_in_both_modes() -> None:
    times = [0.0, 0.013, 0.05, 0.0777, 0.1]
    circle, flow = cf.shapes.circle(32), cf.CurvatureFlow(eps=1.0)
    for dt in (0.01, None):
        sol = cf.evolve(circle, flow, dt=dt, t_end=0.1, save_every=10**6, save_at=times)
        assert list(sol.times) == times
        # The higher-order scheme is exact on a circle: r² = 1 − 2t.
        radius = [cf.shapes.circle(32, math.sqrt(1 - 2 * t)).polygon_area for t in times]
        np.testing.assert_allclose(sol.polygon_area, radius, rtol=1e-6)


def test_the_collapse_time_is_located_to_the_tolerance() -> None:
    for rtol in (1e-3, 1e-5):
        sol = cf.evolve(cf.shapes.circle(64), cf.CurvatureFlow(eps=1.0), t_end=1.0, rtol=rtol)
        assert sol.stop_reason == "collapsed"
        assert abs(sol.times[-1] - 0.5) <= 0.5 * rtol


def test_a_curve_in_pixels_and_in_metres_takes_the_same_steps() -> None:
    curve = traced_blob()
    metres = cf.Curve(curve.xy * 1e-3)
    flow = cf.CurvatureFlow(eps=1.0)
    a, b = cf.evolve(curve, flow, t_end=40.0), cf.evolve(metres, flow, t_end=40.0 * 1e-6)
    assert a.stats.steps == b.stats.steps and a.stats.rejected == b.stats.rejected
    assert b.length[-1] * 1e3 == pytest.approx(a.length[-1], rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"rtol": 0.0}, "rtol = 0.0 is not allowed"),
        ({"rtol": -1e-3}, "rtol = -0.001 is not allowed"),
        ({"rtol": math.nan}, "rtol = nan is not allowed"),
        ({"atol": math.inf}, "atol = inf is not allowed"),
        ({"atol": "small"}, "atol = 'small' is not allowed"),
        ({"dt": 1e-3, "rtol": 1e-4}, "dt = 0.001 and rtol = 0.0001 contradict each other"),
        ({"dt": 1e-3, "atol": 1e-9}, "dt = 0.001 and atol = 1e-09 contradict each other"),
        ({"save_at": [0.05, 0.2]}, "save_at time 0.2 lies outside [0, t_end = 0.1]"),
        ({"save_at": [-0.01]}, "save_at time -0.01 lies outside"),
        ({"save_at": [0.05, 0.02]}, "save_at times must increase: 0.02 follows 0.05"),
        ({"save_at": [0.05, 0.05]}, "save_at times must increase"),
        ({"save_at": [math.nan]}, "save_at = nan is not allowed"),
        ({"tol": 1e-10}, "an adaptive run (no dt) derives its own"),
        ({"redistribution": "uniform"}, "redistribution = 'uniform'"),
    ],
)
def test_bad_step_settings_are_refused(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(cf.InvalidParameterError, match=re.escape(message)):
        cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(eps=1.0), t_end=0.1, **kwargs)


def test_surface_diffusion_refuses_the_same_bad_settings() -> None:
    with pytest.raises(cf.InvalidParameterError, match="contradict each other"):
        cf.evolve(cf.shapes.circle(32), cf.SurfaceDiffusion(), dt=1e-3, rtol=1e-4, t_end=0.1)
    with pytest.raises(cf.InvalidParameterError, match="save_at times must increase"):
        cf.evolve(cf.shapes.circle(32), cf.SurfaceDiffusion(), t_end=0.1, save_at=[0.05, 0.01])


def test_a_run_file_without_dt_is_adaptive() -> None:
    text = '[curve]\nshape = "circle"\nn = 64\n[solver]\nt_end = 0.2\nrtol = 1e-4\nsave_at = [0.1]\n'
    spec = runfile.resolve(tomllib.loads(text))
    assert spec.sections["redistribution"]["kind"] == "auto"
    sol = cf.evolve(spec.curve, spec.flow, redistribution=spec.redistribution, **spec.evolve_options)
    assert 0.1 in list(sol.times) and sol.times[-1] == 0.2 and sol.settings["rtol"] == 1e-4
    with pytest.raises(runfile.RunFileError, match=r"rtol sizes adaptive steps, which dt = 0\.01 fixes"):
        runfile.resolve(tomllib.loads(text.replace("t_end = 0.2", "t_end = 0.2\ndt = 0.01")))


@functools.cache
def horse() -> cf.Curve:
    """skimage's horse traced raw: 2644 nodes at pixel spacing, staircase curvature up to 1.67."""
    skimage_data = pytest.importorskip("skimage.data")
    curve = cf.io.curve_from_image(~skimage_data.horse())
    assert curve.n == 2644
    return curve


@functools.cache
def horse_reference(force: float) -> cf.Curve:
    """8000 fixed higher-order steps to t = 200: 0.025 rtol · R from 16 000 (measured), so the
    reference's own error is far below every bound below."""
    return reference(horse(), cf.CurvatureFlow(eps=1.0, force=force), 200.0, 8000)


# The final distance from the reference in units of rtol · R (R = 366 px, rtol = 1e-3: 0.37 px),
# measured 2026-12-22, and the bound each scheme is held to (about twice the measured). A step may
# leave its share dt / t_end of the tolerance (error per unit step), estimated for the solution the
# run propagates (the higher-order scheme's half steps; the first-order schemes' extrapolation of
# their steps of dt, dt/2 and dt/4), so the steps' errors add up to at most the tolerance over the
# run: explicit 0.008 (1131 steps), fully implicit 0.052 (754), higher-order 0.054 (549),
# semi-implicit 0.151 (1280). With error per step they were 0.10, 0.58, 1.78 and 11.6 (1802, 333,
# 77 and 126 steps): the steps' errors added up over the run (docs/adaptive-steps.md).
HORSE_BOUNDS = {"fully-implicit": 0.1, "higher-order": 0.1, "explicit": 0.02, "semi-implicit": 0.3}


@pytest.mark.slow
@pytest.mark.parametrize("scheme", cf.SCHEMES)
def test_the_horse_runs_with_every_default(scheme: str) -> None:
    # Issue 24 §3: `cf.evolve(curve, cf.CurvatureFlow(eps=1.0), t_end=200)` and no other argument but
    # the scheme, against the fine fixed-step reference.
    curve = horse()
    sol = cf.evolve(curve, cf.CurvatureFlow(eps=1.0), t_end=200, scheme=scheme)
    assert sol.stop_reason == "t_end" and sol.spacing_ratio[-1] > 0.3
    error = shape_distance(sol.curves[-1], horse_reference(0.0)) / (1e-3 * size(curve))
    assert error <= HORSE_BOUNDS[scheme], (scheme, error)


@pytest.mark.slow
def test_the_final_error_on_the_horse_is_proportional_to_rtol() -> None:
    # At rtol 1e-4 every scheme lands within the tolerance too (measured 0.067, 0.121, 0.059, 0.049
    # rtol · R: higher-order, semi-implicit, fully implicit, explicit), and the explicit scheme at
    # 2e-3 and 3e-3, where it folded the polygon before no segment could change by more than half
    # its length in a step, at 0.007 of each.
    curve, flow = horse(), cf.CurvatureFlow(eps=1.0)
    for scheme, rtol, bound in (
        ("higher-order", 1e-4, 0.15),
        ("semi-implicit", 1e-4, 0.25),
        ("explicit", 2e-3, 0.02),
        ("explicit", 3e-3, 0.02),
    ):
        sol = cf.evolve(curve, flow, t_end=200, scheme=scheme, rtol=rtol)
        error = shape_distance(sol.curves[-1], horse_reference(0.0)) / (rtol * size(curve))
        assert error <= bound, (scheme, rtol, error)


@pytest.mark.slow
def test_the_horse_with_a_force_and_surface_diffusion() -> None:
    # As one curve, forces between -0.05 and 0.02 run to t = 200 (measured: f = -0.1 pinches a leg
    # at t = 44, f = 0.03 makes two legs touch at t = 155; both NodesCrossedError). The default
    # higher-order scheme with error per unit step: f = -0.05 0.050 rtol · R (1053 steps),
    # f = 0.02 0.171 (649) from the reference (2026-12-22; with error per step 0.72 and 2.66,
    # 210 and 140 steps); held to about twice that.
    curve = horse()
    for force, bound in ((-0.05, 0.1), (0.02, 0.35)):
        forced = cf.evolve(curve, cf.CurvatureFlow(eps=1.0, force=force), t_end=200)
        assert forced.stop_reason == "t_end"
        error = shape_distance(forced.curves[-1], horse_reference(force)) / (1e-3 * size(curve))
        assert error <= bound, (force, error)
    round_ = cf.evolve(curve, cf.SurfaceDiffusion(), t_end=2e9)
    assert round_.isoperimetric_ratio[-1] < 1.001
    assert round_.polygon_area[-1] == pytest.approx(curve.polygon_area, rel=1e-12)
    # Against fixed steps of the same (structure-preserving) scheme, 2000 in each of the spans
    # 0-1e2, 1e2-1e4, 1e4-1e6, 1e6-1e8, 1e8-2e9 (each started from the last span's curve; the
    # scheme is one-step): at t = 2e9 0.019 rtol · R (191 steps, error per step: surface diffusion
    # propagates a first-order solution; docs/adaptive-steps.md), the reference 0.004 rtol · R from
    # 4000 a span (measured 2026-12-22).
    fine = curve
    for start, end in ((0.0, 1e2), (1e2, 1e4), (1e4, 1e6), (1e6, 1e8), (1e8, 2e9)):
        fine = cf.evolve(
            fine,
            cf.SurfaceDiffusion(),
            scheme="structure-preserving",
            dt=(end - start) / 2000,
            t_end=end - start,
        ).curves[-1]
    assert shape_distance(round_.curves[-1], fine) <= 0.1 * 1e-3 * size(curve)


@pytest.mark.slow
def test_the_horse_under_an_expanding_force_changes_topology_and_agrees_with_a_fine_run() -> None:
    # f = 0.1 makes the legs touch: as one curve a NodesCrossedError; with topology="on" the contacts
    # reconnect (two holes made, both vanish) and the run reaches t = 200 (5130 steps, most of them
    # held by the contact limit of regions). Against 16 000 fixed higher-order steps with the same
    # topology: the same events, and the regions' boundaries 0.018 px apart (Hausdorff, 0.05 rtol · R),
    # symmetric difference 1.25 px² (1.7e-5 of the area), measured 2026-12-22 (with error per step
    # 5091 steps, 0.004 px, 0.8 px²); held to rtol · R and 1e-4 of the area.
    shapely = pytest.importorskip("shapely")
    curve = horse()
    flow = cf.CurvatureFlow(eps=1.0, force=0.1)
    with pytest.raises(cf.NodesCrossedError):
        cf.evolve(curve, flow, t_end=200)
    sol = cf.evolve(curve, flow, t_end=200, topology="on", save_every=10**9)
    fine = cf.evolve(
        curve,
        flow,
        t_end=200,
        topology="on",
        dt=200 / 16000,
        redistribution=default_redistribution(curve, flow),
        save_every=10**9,
    )
    assert sol.stop_reason == fine.stop_reason == "t_end"
    assert [e.kind for e in sol.events] == [e.kind for e in fine.events]
    assert [e.kind for e in sol.events].count("hole created") == 2
    a, b = sol.regions[-1].to_shapely(), fine.regions[-1].to_shapely()
    assert isinstance(a, shapely.geometry.base.BaseGeometry)
    assert a.boundary.hausdorff_distance(b.boundary) <= 1e-3 * size(curve)
    assert a.symmetric_difference(b).area <= 1e-4 * a.area
