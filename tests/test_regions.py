"""Regions of many curves: the object, its checks, and runs with topological changes against
exact offsets (shapely's buffer), the ODE of merging circles, analytic annulus times and
scikit-fmm's travel times."""

from __future__ import annotations

import itertools
import json
import pickle
from collections.abc import Callable

import numpy as np
import pytest
import shapely

import curveflow as cf

PURE = {"scheme": "semi-implicit", "crossing": "ignore", "redistribution": cf.Redistribution(omega=10.0)}
"""Pure-force runs: eps = 0 forms shocks at concave corners, where nodes meet; the fold test
would stop there, and the topology removes the overtaken tails."""


def disk(r: float, centre: tuple[float, float] = (0.0, 0.0), spacing: float = 0.01) -> cf.Curve:
    n = max(16, round(2 * np.pi * r / spacing))
    return cf.Curve(cf.shapes.circle(n, r).xy + np.asarray(centre))


def outline(geometry: shapely.Geometry, spacing: float) -> cf.Region:
    region = cf.Region.from_shapely(geometry)
    return cf.Region(
        [c.resample(spacing=spacing) for c in region.outer],
        [c.resample(spacing=spacing) for c in region.holes],
    )


# ---- the object -----------------------------------------------------------------------------


def test_a_region_orients_its_curves_and_subtracts_its_holes():
    outer, hole = disk(2.0), disk(1.0)
    ring = cf.Region(outer, holes=hole)
    assert ring.n_curves == len(ring) == 2
    assert ring.outer[0].is_counter_clockwise and not ring.holes[0].is_counter_clockwise
    assert ring.reoriented == (1,)  # the hole was given counter-clockwise
    assert ring.polygon_area == pytest.approx(outer.polygon_area - hole.polygon_area, rel=1e-12)
    assert ring.length == pytest.approx(outer.length + hole.length, rel=1e-12)
    assert ring.n_nodes == outer.n + hole.n
    assert cf.Region(outer.reversed(), holes=hole.reversed()).reoriented == (0,)
    assert pickle.loads(pickle.dumps(ring)) == ring
    assert cf.Region.from_curves([hole, outer]) == ring  # nesting decides the roles


@pytest.mark.parametrize(
    ("outer", "holes", "message"),
    [
        ([], [], "at least one outer curve"),
        ([disk(1.0), disk(1.0, (1.5, 0.0))], [], r"outer curve 0 and outer curve 1 cross or touch near \("),
        ([disk(2.0)], [disk(1.0, (5.0, 0.0))], "hole 0 lies outside every outer curve"),
        ([disk(2.0), disk(0.5)], [], "outer curve 1 lies inside another outer curve"),
        ([disk(3.0)], [disk(2.0), disk(1.0)], "hole 1 lies inside another hole"),
    ],
)
def test_curves_that_bound_no_region_are_refused_with_the_place(outer, holes, message):
    with pytest.raises(cf.InvalidRegionError, match=message):
        cf.Region(outer, holes)


def test_a_curve_crossing_itself_is_refused_where_it_crosses():
    bow = cf.Curve([[0, 0], [2, 2], [2, 0], [0, 2]])
    with pytest.raises(cf.InvalidRegionError, match=r"outer curve 0 crosses or touches itself near \(1, 1\)"):
        cf.Region(bow)


def test_conversions_keep_the_holes():
    poly = shapely.Polygon(disk(2.0).xy, [disk(0.5, (-1.0, 0.0)).xy, disk(0.5, (1.0, 0.0)).xy])
    multi = shapely.MultiPolygon([poly, shapely.Polygon(disk(0.5, (5.0, 0.0)).xy)])
    region = cf.Region.from_shapely(multi)
    assert (len(region.outer), len(region.holes)) == (2, 2)
    assert region.polygon_area == pytest.approx(multi.area, rel=1e-12)
    back = region.to_shapely()
    assert back.symmetric_difference(multi).area < 1e-12
    geojson = json.loads(json.dumps(region.to_geojson()))
    assert cf.Region.from_geojson({"type": "Feature", "geometry": geojson}) == region
    assert cf.Region.from_curves(region.to_arrays()) == region
    with pytest.raises(cf.InvalidRegionError, match="no Polygon or MultiPolygon"):
        cf.Region.from_geojson({"type": "Point", "coordinates": [0, 0]})


def test_a_mask_gives_every_contour_with_holes_as_holes():
    yy, xx = np.mgrid[:80, :120]
    r = np.hypot(xx - 40, yy - 40)
    mask = ((r < 30) & (r > 12)) | (np.hypot(xx - 100, yy - 40) < 10)
    region = cf.Region.from_mask(mask)
    assert (len(region.outer), len(region.holes)) == (2, 1)
    # The traced area is the pixels' to within the half-pixel staircase along the boundary.
    assert region.polygon_area == pytest.approx(mask.sum(), abs=0.5 * region.length)
    with pytest.raises(cf.InvalidRegionError, match="no closed contour"):
        cf.Region.from_mask(np.zeros((5, 5)))


# ---- runs ------------------------------------------------------------------------------------


def test_a_curve_runs_as_a_region_of_one_curve_bit_for_bit():
    curve = cf.shapes.nonconvex(120)
    flow = cf.CurvatureFlow(eps=1.0, force=5.0)
    options = {"dt": 1e-3, "t_end": 0.05, "redistribution": cf.Redistribution(omega=10.0)}
    plain = cf.evolve(curve, flow, **options)
    for topology in ("on", "keep apart", "off"):
        sol = cf.evolve(cf.Region(curve), flow, topology=topology, **options)
        assert sol.events == ()
        assert all(
            np.array_equal(r.curves[0].xy, c.xy) for r, c in zip(sol.regions, plain.curves, strict=True)
        )
        assert np.array_equal(sol.area, plain.area) and np.array_equal(sol.length, plain.length)
        assert sol.stats == plain.stats


def test_curves_stepped_on_threads_give_the_numbers_of_one_thread():
    region = cf.Region([disk(1.0, (3.0 * k, 0.0), 0.003) for k in range(4)])
    flow = cf.CurvatureFlow(eps=1.0, force=0.5)
    one = cf.evolve(region, flow, dt=1e-3, t_end=0.02, threads=1)
    two = cf.evolve(region, flow, dt=1e-3, t_end=0.02, threads=2)
    assert one == two
    # Each circle follows r' = f − ε/r: the same for all four, to the scheme's error.
    radii = [np.sqrt(c.polygon_area / np.pi) for c in one.regions[-1].curves]
    assert np.ptp(radii) < 1e-12


def test_threads_split_unequal_curves_and_their_changes_as_one_thread_does():
    """Curves of 380 to 2360 nodes and a hole, split among the threads by their nodes, with a
    merge and the hole's vanishing on the way (and threaded steps after both): every state,
    event and counter is that of one thread."""
    region = cf.Region(
        [disk(1.0, (0.0, 0.0), 0.003), disk(0.5, (1.6, 0.0), 0.005), disk(1.5, (6.0, 0.0), 0.004)],
        holes=[disk(0.3, (6.0, 0.0), 0.005)],
    )
    flow = cf.CurvatureFlow(eps=0.1, force=1.0)
    options = {
        "dt": 1e-3,
        "t_end": 0.25,
        "scheme": "semi-implicit",
        "redistribution": cf.Redistribution(omega=10.0),
    }
    one, two, three = (cf.evolve(region, flow, threads=t, **options) for t in (1, 2, 3))
    assert one == two == three
    assert [e.kind for e in one.events] == ["merge", "vanished"]
    # The hole closes as a circle shrinking at f + ε/r: r' = −(1 + 0.1/r) from 0.3, gone at
    # 0.3 − 0.1 ln 4 = 0.161 (the collapse test drops it within a few steps of that).
    assert one.events[1].time == pytest.approx(0.3 - 0.1 * np.log(4.0), abs=0.005)


@pytest.mark.parametrize("scheme", cf.SURFACE_DIFFUSION_SCHEMES)
def test_surface_diffusion_moves_each_curve_as_alone_keeping_its_area(scheme):
    curves = [
        cf.shapes.ellipse(100, 1.0, 0.5),
        cf.Curve(cf.shapes.ellipse(120, 1.2, 0.8).xy + np.array([3.0, 0.0])),
    ]
    hole = cf.Curve(cf.shapes.ellipse(100, 0.5, 0.3).xy + np.array([3.0, 0.0]))
    redistribution = None if scheme == "structure-preserving" else cf.Redistribution(omega=10.0)
    options = {"dt": 1e-4, "t_end": 0.005, "scheme": scheme, "redistribution": redistribution}
    sol = cf.evolve(cf.Region(curves, holes=hole), cf.SurfaceDiffusion(), **options)
    alone = [cf.evolve(c, cf.SurfaceDiffusion(), **options).curves[-1] for c in [*curves, hole]]
    last = sol.regions[-1].curves
    # The outer curves bit for bit; the hole, stepped counter-clockwise and read back, too.
    assert last[0] == alone[0] and last[1] == alone[1]
    assert np.array_equal(last[2].reversed().xy, alone[2].xy)
    for a, b in zip(sol.regions[0].curves, last, strict=True):
        assert b.area == pytest.approx(a.area, rel=1e-3)
    with pytest.raises(cf.InvalidParameterError, match="SurfaceDiffusion has no rule for contacts"):
        cf.evolve(cf.Region(curves), cf.SurfaceDiffusion(), dt=1e-4, t_end=0.02, topology="on")


def ode_touch_time(r0: float, distance: float, eps: float, f: float) -> float:
    """Time at which r' = f − ε/r, r(0) = r0, reaches distance / 2 (RK4, a fine step)."""
    r, t, h = r0, 0.0, 1e-5
    rate = lambda r: f - eps / r  # noqa: E731
    while r < distance / 2:
        k1 = rate(r)
        k2 = rate(r + 0.5 * h * k1)
        k3 = rate(r + 0.5 * h * k2)
        k4 = rate(r + h * k3)
        step = h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        if r + step >= distance / 2:
            return t + h * (distance / 2 - r) / step
        r, t = r + step, t + h
    return t


@pytest.mark.parametrize(
    ("eps", "scheme"), [(0.0, "semi-implicit"), *((0.1, scheme) for scheme in cf.SCHEMES)]
)
def test_two_circles_merge_at_the_time_of_the_ode(eps, scheme):
    r0, distance, f, spacing, dt = 1.0, 2.5, 1.0, 0.01, 5e-4
    region = cf.Region([disk(r0, (-distance / 2, 0.0), spacing), disk(r0, (distance / 2, 0.0), spacing)])
    # With eps > 0 every scheme, with the fold test on; the pure force as PURE says. The neck
    # a merge leaves is a cusp of the spacing's size, where the fully implicit scheme's
    # iterations settled only for dt <= 2.5e-4 (5e-4 and 1e-3 did not, at any max_iter).
    options = PURE if eps == 0.0 else {"scheme": scheme, "redistribution": cf.Redistribution(omega=10.0)}
    dt = 2.5e-4 if scheme == "fully-implicit" else dt
    sol = cf.evolve(
        region, cf.CurvatureFlow(eps=eps, force=f), dt=dt, t_end=0.5 if eps == 0.0 else 0.3, **options
    )
    (merge,) = [e for e in sol.events if e.kind == "merge"]
    assert merge.parents == (0, 1) and sol.parents[merge.children[0]] == (0, 1)
    expected = ode_touch_time(r0, distance, eps, f)
    # Contact is declared at a gap of contact·h, h the spacing then (the circles' nodes have
    # spread with the radius, to r/r0 of the initial spacing), each front having moved
    # f − ε/r per unit time: early by at most that gap over the closing speed, within a step.
    closing = 2 * (f - eps / (distance / 2))
    gap = 0.5 * spacing * (distance / 2) / r0
    assert expected - gap / closing - dt <= merge.time <= expected + dt
    assert sol.n_curves[-1] == 1
    if eps == 0.0:
        # After the merge: the union of two discs of radius r0 + f t, the neck filled as the
        # exact offset fills it.
        exact = region.to_shapely().buffer(f * 0.5, quad_segs=256)
        got = sol.regions[-1].to_shapely()
        # The mean distance (area over length) measured 0.036 spacings, at the neck's cusp.
        assert got.symmetric_difference(exact).area < 0.05 * spacing * got.length
        assert sol.polygon_area[-1] == pytest.approx(exact.area, rel=2e-3)


def offset_errors(geometry: shapely.Geometry, f: float, t: float, spacing: float) -> tuple[float, float]:
    region = outline(geometry, spacing)
    sol = cf.evolve(
        region, cf.CurvatureFlow(eps=0.0, force=f), dt=0.1 * spacing, t_end=t, save_every=10**6, **PURE
    )
    exact = region.to_shapely().buffer(f * t, quad_segs=512)
    got = sol.regions[-1].to_shapely()
    return got.hausdorff_distance(exact), got.symmetric_difference(exact).area


def c_shape() -> shapely.Geometry:
    ring = (
        shapely.Point(0, 0)
        .buffer(1.0, quad_segs=256)
        .difference(shapely.Point(0, 0).buffer(0.6, quad_segs=256))
    )
    return ring.difference(shapely.box(0.5, -0.1, 2.0, 0.1))


def dumbbell() -> shapely.Geometry:
    bells = (
        shapely.Point(-1, 0).buffer(0.7, quad_segs=256).union(shapely.Point(1, 0).buffer(0.7, quad_segs=256))
    )
    return bells.union(shapely.box(-1, -0.15, 1, 0.15))


def three_circles() -> shapely.Geometry:
    return shapely.MultiPolygon(
        [shapely.Point(x, y).buffer(0.5, quad_segs=256) for x, y in [(-0.7, 0.0), (0.7, 0.0), (0.0, 1.2)]]
    )


def star() -> shapely.Geometry:
    angles = np.linspace(0, 2 * np.pi, 11)[:-1]
    radii = np.where(np.arange(10) % 2 == 0, 1.0, 0.5)
    return shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))


@pytest.mark.parametrize(
    ("shape", "f", "t", "changes"),
    [
        (c_shape, 1.0, 0.2, "hole created"),  # the mouth (0.2 wide) closes at t = 0.1
        (dumbbell, -1.0, 0.2, "split"),  # the neck (0.3 wide) pinches at t = 0.15
        (three_circles, 1.0, 0.3, "merge"),
        (star, 1.0, 0.2, None),
        (star, -1.0, 0.2, None),
    ],
)
def test_a_pure_force_moves_the_region_to_its_exact_offset(shape, f, t, changes):
    spacings = np.array([0.02, 0.01, 0.005])
    errors = np.array([offset_errors(shape(), f, t, h) for h in spacings])
    # The symmetric difference falls at about first order (fitted slopes 0.7-1.1 on
    # 2026-12-22, docs/regions.md): a shock where fronts meet is resolved to the contact
    # distance, a fraction of the spacing. The Hausdorff distance, the worst point (a concave
    # shock), falls too but unevenly (local orders -0.35..1.1, the star's 0.0094, 0.0050,
    # 0.0063), within 3.2 spacings at the finest (the C-shape's new hole).
    area_order = np.polyfit(np.log(spacings), np.log(errors[:, 1]), 1)[0]
    assert area_order > 0.6, (errors, area_order)
    assert errors[-1, 0] < errors[0, 0]
    assert errors[-1, 0] < 3.5 * spacings[-1]
    if changes is not None:
        sol = cf.evolve(outline(shape(), 0.02), cf.CurvatureFlow(eps=0.0, force=f), dt=2e-3, t_end=t, **PURE)
        assert changes in {e.kind for e in sol.events}


def test_an_annulus_vanishes_when_its_two_curves_meet():
    outer_r, inner_r, f, spacing = 1.0, 0.5, -1.0, 0.01
    ring = cf.Region(disk(outer_r, spacing=spacing), holes=disk(inner_r, spacing=spacing))
    sol = cf.evolve(ring, cf.CurvatureFlow(eps=0.0, force=f), dt=1e-3, t_end=1.0, **PURE)
    assert sol.stop_reason == "collapsed" and sol.regions[-1].n_curves == 0
    expected = (outer_r - inner_r) / (2 * abs(f))  # they meet at r = 0.75
    assert expected - 0.5 * spacing / 2 - 1e-3 <= sol.times[-1] <= expected + 1e-3
    assert {e.kind for e in sol.events} == {"vanished"}


def test_the_states_are_built_when_read_and_are_the_regions_of_the_core_s_arrays():
    ring = cf.Region(disk(1.0, spacing=0.05), holes=disk(0.3, spacing=0.05))
    sol = cf.evolve(ring, cf.CurvatureFlow(eps=0.0, force=1.0), dt=1e-2, t_end=0.5, save_every=5, **PURE)
    regions = sol.regions
    assert len(regions) == len(sol.times) == 11 and not any(regions._built)
    last = regions[-1]
    assert regions[-1] is last and sum(r is not None for r in regions._built) == 1
    # Each state is its region: the hole (radius 0.3 − t) and the outer curve (1 + t) while
    # the hole lasts, their signed areas the polygon areas the core saved.
    assert [len(r.holes) for r in regions] == [1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0] == list(sol.n_curves - 1)
    for k, region in enumerate(regions):
        assert region.polygon_area == pytest.approx(sol.polygon_area[k], rel=1e-12)
        assert region.outer[0].is_counter_clockwise and all(not h.is_counter_clockwise for h in region.holes)
        assert len(sol.ids[k]) == region.n_curves
    assert regions[2:4] == [regions[2], regions[3]] and list(regions)[::-1] == list(reversed(regions))
    assert regions == list(regions) and regions != list(regions)[1:] and regions != tuple(regions)
    assert last.outer[0].polygon_area == pytest.approx(np.pi * 1.5**2, rel=1e-3)
    again = pickle.loads(pickle.dumps(sol))
    assert again == sol and again.regions[-1] == last


def test_an_annulus_growing_closes_its_hole():
    ring = cf.Region(disk(1.0), holes=disk(0.3))
    f = 1.0
    sol = cf.evolve(ring, cf.CurvatureFlow(eps=0.0, force=f), dt=1e-3, t_end=0.5, **PURE)
    (vanished,) = sol.events
    assert vanished.kind == "vanished" and vanished.parents == (1,)
    # The hole of radius 0.3 − f t is gone within a step of t = 0.3.
    assert 0.3 - 2e-3 <= vanished.time <= 0.3 + 1e-3
    assert sol.regions[-1].n_curves == 1
    assert sol.polygon_area[-1] == pytest.approx(np.pi * 1.5**2, rel=1e-3)


def test_keep_apart_stops_two_fronts_where_they_meet():
    region = cf.Region([disk(1.0, (-1.2, 0.0)), disk(1.0, (1.2, 0.0))])
    sol = cf.evolve(
        region, cf.CurvatureFlow(eps=0.0, force=1.0), dt=1e-3, t_end=0.5, topology="keep apart", **PURE
    )
    assert sol.events == () and set(sol.n_curves) == {2}
    a, b = (c.to_shapely() for c in sol.regions[-1].curves)
    # They meet at t = 0.2 and stop there: apart, within a few spacings, and never overlapping.
    assert a.intersection(b).area == 0.0
    assert 0.0 < a.distance(b) < 0.03
    # Away from the contact they kept growing: the right half of the right disc is at 1 + 0.5.
    assert max(c.xy[:, 0].max() for c in sol.regions[-1].curves) == pytest.approx(1.2 + 1.5, abs=0.01)


IGNITIONS, IGNITION_RADIUS = [(-1.0, -0.9), (1.0, -0.9), (0.0, 1.1)], 0.2


def slow_disk_speed(gx: np.ndarray, gy: np.ndarray) -> np.ndarray:
    """Speed 1 with a slow disk (speed 0.25) of radius 0.5 at the origin, its edge smoothed
    over 0.05 (2.5 cells of the test's grid)."""
    return 0.25 + 0.375 * (1 + np.tanh((np.hypot(gx, gy) - 0.5) / 0.05))


def travel_time_fronts(points: int) -> Callable[[float], shapely.MultiLineString]:
    """The level sets T = t of scikit-fmm's second-order travel time from the three ignition
    circles through the slow disk, on a grid of ``points`` squared over [-3, 3]²."""
    skfmm = pytest.importorskip("skfmm")
    measure = pytest.importorskip("skimage.measure")
    xs = np.linspace(-3.0, 3.0, points)
    dx = float(xs[1] - xs[0])
    gx, gy = np.meshgrid(xs, xs)
    phi = np.min([np.hypot(gx - a, gy - b) - IGNITION_RADIUS for a, b in IGNITIONS], axis=0)
    travel = skfmm.travel_time(phi, slow_disk_speed(gx, gy), dx=dx, order=2)

    def front(t: float) -> shapely.MultiLineString:
        rings = []
        for c in measure.find_contours(travel, t):
            xy = np.column_stack(
                [np.interp(c[:, 1], np.arange(points), xs), np.interp(c[:, 0], np.arange(points), xs)]
            )
            # Thin closed contours along the ridges of T (where fronts met) are the grid's.
            if len(xy) > 3 and shapely.Polygon(xy).area > (2 * dx) ** 2:
                rings.append(shapely.LineString(xy))
        return shapely.MultiLineString(rings)

    return front


def ignition_fronts(spacing: float, dt: float, **options: object) -> cf.RegionSolution:
    """Our fronts from the ignition circles at node spacing ``spacing``, the speed read from the
    test's 301-point grid."""
    xs = np.linspace(-3.0, 3.0, 301)
    speed = slow_disk_speed(*np.meshgrid(xs, xs))
    region = cf.Region([disk(IGNITION_RADIUS, p, spacing) for p in IGNITIONS])
    flow = cf.CurvatureFlow(eps=0.0, force=cf.ScalarField(speed, x=xs, y=xs))
    return cf.evolve(region, flow, dt=dt, **options, **PURE)


def fronts_of(sol: cf.RegionSolution, k: int) -> shapely.MultiLineString:
    return shapely.MultiLineString([shapely.LinearRing(c.xy) for c in sol.regions[k].curves])


def test_fronts_from_several_ignitions_follow_the_fast_marching_travel_time():
    dx = 0.02
    theirs = travel_time_fronts(301)
    sol = ignition_fronts(0.01, 2e-3, t_end=1.1, save_every=50)
    kinds = [e.kind for e in sol.events]
    assert kinds == ["merge", "merge", "hole created"]  # the fronts close around the obstacle
    changes = np.array([e.time for e in sol.events])
    for k, t in enumerate(sol.times):
        # The level set starts at the grid's resolution of the ignition circles; just after a
        # change it is ill-conditioned (a neck widens as the root of the time since the merge).
        if t < 0.15 or np.any((t >= changes) & (t < changes + 0.05)):
            continue
        # Within a grid spacing while the fronts pass the obstacle apart; after they met, within
        # 2.5 (1.5-2.4 measured, 3.3 at t = 1.2): that is our node spacing's error at the
        # corners where fronts met, not the grid's (see the next test).
        assert fronts_of(sol, k).hausdorff_distance(theirs(t)) < (dx if t < changes[0] else 2.5 * dx), t


@pytest.mark.slow
def test_after_the_fronts_meet_the_distance_to_fast_marching_is_our_node_spacing_s():
    """From t = 1.0 to 1.3 the front lies up to 3.5 grid cells (0.069) from scikit-fmm's at
    node spacing 0.01. The reference is converged: on grids of 301, 601 and 1201 points it
    moves by 0.003 (0.0692, 0.0665, 0.0662 at t = 1.2). Ours falls at first order with the
    spacing (2026-12-22: largest distance over t = 1.0...1.3 0.0686, 0.0365, 0.0186 at spacing
    0.01, 0.005, 0.0025): the corners where fronts met (at (±1.2, 0.45)) and the hole's
    boundary at the slow disk's edge ((±0.46, 0.11)), which a pure-force front of straight
    segments resolves to its spacing."""
    theirs = travel_time_fronts(1201)
    times = [1.0, 1.1, 1.2, 1.3]
    spacings = [0.01, 0.005, 0.0025]
    largest = []
    for spacing in spacings:
        sol = ignition_fronts(spacing, spacing / 5, t_end=1.3, save_at=times, save_every=10**6)
        assert [e.kind for e in sol.events] == ["merge", "merge", "hole created"]
        kept = [k for k, t in enumerate(sol.times) if t in times]
        assert len(kept) == len(times)
        largest.append(max(fronts_of(sol, k).hausdorff_distance(theirs(sol.times[k])) for k in kept))
    order = np.polyfit(np.log(spacings), np.log(largest), 1)[0]
    assert order > 0.8, (largest, order)  # 0.95 measured
    assert largest[-1] < 0.025, largest  # 0.0186 measured: within the test grid's spacing


def test_fronts_kept_apart_that_pass_through_each_other_in_a_step_are_a_breakdown():
    """Two discs 0.1 apart under a pure force f = 1, kept apart, with dt = 0.03 (1.5 node
    spacings a step): the first step leaves them 0.04 apart, the second would overlap them by
    0.02, deeper than holding back their contact segments undoes, and keep-apart may not merge
    them. The run stops with the time and step of the failed step and the solution up to it,
    whose last state is the one before that step: apart, not overlapping."""
    region = cf.Region([disk(1.0, (-1.05, 0.0), 0.02), disk(1.0, (1.05, 0.0), 0.02)])
    with pytest.raises(cf.BreakdownError, match=r"crosses itself at \(.*keep apart.*reduce dt") as info:
        cf.evolve(
            region, cf.CurvatureFlow(eps=0.0, force=1.0), dt=0.03, t_end=0.5, topology="keep apart", **PURE
        )
    err = info.value
    assert type(err) is cf.BreakdownError
    assert (err.time, err.step) == (pytest.approx(0.03), 2)
    sol = err.solution
    assert isinstance(sol, cf.RegionSolution) and sol.stop_reason is None
    assert list(sol.times) == [0.0, pytest.approx(0.03)] and set(sol.n_curves) == {2}
    a, b = (c.to_shapely() for c in sol.regions[-1].curves)
    assert a.intersection(b).area == 0.0
    # Each disc grew by f·dt = 0.03 (the polygon's radius, to its spacing's error).
    assert a.distance(b) == pytest.approx(0.1 - 2 * 0.03, abs=1e-3)
    # At dt = 0.01 (half a spacing a step) they are held apart, as keep-apart promises.
    kept = cf.evolve(
        region, cf.CurvatureFlow(eps=0.0, force=1.0), dt=0.01, t_end=0.2, topology="keep apart", **PURE
    )
    a, b = (c.to_shapely() for c in kept.regions[-1].curves)
    assert a.intersection(b).area == 0.0


def test_a_disc_kept_apart_that_jumps_into_another_in_a_step_is_a_breakdown_not_a_vanishing():
    """The discs above with dt = 0.1 (five node spacings a step): each grows by 0.1 and the
    first step takes each 0.05 into the other. Holding back their contact segments folds
    them; the reconnection of a disc's own folds leaves its main loop starting at its node
    (0.05, 0), inside the other disc, which the geometry alone would judge overlap and drop
    (before 2026-12-22 the left disc "vanished" and the run went on with one). A distinct
    curve never vanishes by entering another: the run stops at the first step with the
    initial state, both discs."""
    region = cf.Region([disk(1.0, (-1.05, 0.0), 0.02), disk(1.0, (1.05, 0.0), 0.02)])
    flow = cf.CurvatureFlow(eps=0.0, force=1.0)
    message = r"crosses itself at \(0\.0499.*keep apart.*reduce dt"
    with pytest.raises(cf.BreakdownError, match=message) as info:
        cf.evolve(region, flow, dt=0.1, t_end=0.5, topology="keep apart", **PURE)
    err = info.value
    assert type(err) is cf.BreakdownError
    assert (err.time, err.step) == (0.0, 1)
    sol = err.solution
    assert isinstance(sol, cf.RegionSolution) and sol.stop_reason is None and sol.events == ()
    assert list(sol.times) == [0.0] and sol.regions[-1] == region
    # With topology on, what the step took into the other disc is the merge's swallowed
    # overlap: one curve of the two, 0.1 after the start.
    merged = cf.evolve(region, flow, dt=0.1, t_end=0.1, **PURE)
    ((time, kind, parents),) = ((e.time, e.kind, e.parents) for e in merged.events)
    assert (time, kind, parents) == (pytest.approx(0.1), "merge", (0, 1))
    assert list(merged.n_curves) == [2, 1]


def test_keep_apart_still_drops_what_is_not_a_distinct_curve():
    """Genuine vanishings under keep apart, unchanged by the rule above: a small disc shrinks
    away beside a big one (its collapse, at r/|f| = 0.1), the C-shape closes its mouth into a
    hole and drops the pieces of its own overlap there, and an expanding star drops the
    overtaken tails at its concave corners; both within 3.5 spacings of the exact offset, as
    with topology on (measured 2.91 and 2.86 spacings)."""
    pure = cf.CurvatureFlow(eps=0.0, force=-1.0)
    region = cf.Region([disk(1.0, (-1.2, 0.0), 0.02), disk(0.1, (0.5, 0.0), 0.02)])
    sol = cf.evolve(region, pure, dt=0.01, t_end=0.3, topology="keep apart", **PURE)
    ((time, kind, parents),) = ((e.time, e.kind, e.parents) for e in sol.events)
    assert (kind, parents) == ("vanished", (1,)) and 0.1 - 0.01 <= time <= 0.1 + 0.01
    assert sol.regions[-1].n_curves == 1 and sol.stop_reason == "t_end"
    h = 0.01
    for shape, kinds in ((c_shape, ["hole created"]), (star, [])):
        sol = cf.evolve(
            outline(shape(), h),
            cf.CurvatureFlow(eps=0.0, force=1.0),
            dt=h / 5,
            t_end=0.2,
            topology="keep apart",
            **PURE,
        )
        assert [e.kind for e in sol.events] == kinds
        exact = shape().buffer(0.2, quad_segs=256)
        assert sol.regions[-1].to_shapely().hausdorff_distance(exact) < 3.5 * h


# ---- continuing a run -------------------------------------------------------------------------


def test_a_region_run_continued_from_its_solution_is_the_uninterrupted_run():
    """An annulus's hole vanishes at t = 0.128 and two circles merge at 0.268: a run to 0.4
    stopped before both, between them, after both, and off the save grid (step 301 of
    save_every 7), and continued: the same states, ids, events, lineage and counters, bit for
    bit (the continuation puts back each curve's scheme state, ids and history from the
    checkpoint, and its first step searches for contacts afresh, which finds none that the
    watch of the uninterrupted run had not)."""
    region = cf.Region(
        [disk(1.0, (-1.25, 0.0), 0.02), disk(1.0, (1.25, 0.0), 0.02), disk(1.0, (0.0, 4.0), 0.02)],
        holes=[disk(0.25, (0.0, 4.0), 0.02)],
    )
    flow = cf.CurvatureFlow(eps=0.1, force=1.0)
    options = {"dt": 1e-3, "scheme": "semi-implicit", "redistribution": cf.Redistribution(omega=10.0)}
    whole = cf.evolve(region, flow, t_end=0.4, save_every=7, **options)
    assert [(e.time, e.kind) for e in whole.events] == [(0.128, "vanished"), (0.268, "merge")]
    for t in (0.1, 0.2, 0.3, 0.301):
        first = cf.evolve(region, flow, t_end=t, save_every=7, **options)
        assert first.checkpoint is not None and first.checkpoint["kind"].startswith("region:")
        rest = cf.evolve(region, flow, t_end=0.4, save_every=7, resume=first, **options)
        assert rest == whole, t
    # An adaptive run stopped by a callback continues with its t_end bit for bit, the event
    # times included (the region's clock, the sum of its steps, comes back from the checkpoint).
    adaptive = {**options, "rtol": 1e-3, "atol": 1e-4}
    del adaptive["dt"]
    whole = cf.evolve(region, flow, t_end=0.4, **adaptive)
    assert [e.kind for e in whole.events] == ["vanished", "merge"]
    for stop in (20, whole.stats.steps - 5):
        first = cf.evolve(
            region, flow, t_end=0.4, callback=lambda info, stop=stop: info.step >= stop, **adaptive
        )
        assert first.stop_reason == "callback"
        assert cf.evolve(region, flow, t_end=0.4, resume=first, **adaptive) == whole, stop
    # A single curve with topology on is a region run: its solution continues as one.
    c = cf.shapes.circle(100, 1.0)
    one = cf.evolve(c, flow, dt=1e-3, t_end=0.05, topology="on")
    assert cf.evolve(c, flow, dt=1e-3, t_end=0.1, topology="on", resume=one) == cf.evolve(
        c, flow, dt=1e-3, t_end=0.1, topology="on"
    )


def test_a_region_run_refuses_what_it_cannot_continue():
    region = cf.Region([disk(1.0), disk(1.0, (3.0, 0.0))])
    flow = cf.CurvatureFlow(eps=1.0)
    regions = cf.evolve(region, flow, dt=1e-3, t_end=0.01)
    curve = cf.evolve(disk(1.0), flow, dt=1e-3, t_end=0.01)
    with pytest.raises(cf.InvalidParameterError, match="a RegionSolution is continued by a region run"):
        cf.evolve(disk(1.0), flow, dt=1e-3, t_end=0.02, resume=regions)
    with pytest.raises(cf.InvalidParameterError, match="a RegionSolution is continued by a region run"):
        cf.evolve(region, flow, dt=1e-3, t_end=0.02, resume=curve)
    with pytest.raises(cf.InvalidParameterError, match=r"region solution is not of this run.*dt 0.001 there"):
        cf.evolve(region, flow, dt=2e-3, t_end=0.02, resume=regions)
    with pytest.raises(cf.InvalidParameterError, match="a region run continues from the RegionSolution"):
        cf.evolve(region, flow, dt=1e-3, t_end=0.02, resume="run.nc")
    with pytest.raises(cf.InvalidParameterError, match="resume= takes a region run of CurvatureFlow"):
        cf.evolve(region, cf.SurfaceDiffusion(), dt=1e-3, t_end=0.02, resume=regions)


# ---- bad input -------------------------------------------------------------------------------


def test_bad_topology_options_are_refused():
    region = cf.Region(disk(1.0))
    flow = cf.CurvatureFlow(eps=1.0)
    with pytest.raises(cf.InvalidParameterError, match="unknown topology 'sometimes'"):
        cf.evolve(region, flow, dt=1e-3, t_end=0.01, topology="sometimes")
    for contact in (0.0, 1.5, float("nan")):
        with pytest.raises(cf.InvalidParameterError, match=r"contact = .* is out of range"):
            cf.evolve(region, flow, dt=1e-3, t_end=0.01, contact=contact)
    with pytest.raises(cf.InvalidParameterError, match="store= takes runs of one curve"):
        cf.evolve(region, flow, dt=1e-3, t_end=0.01, store="x.nc")
    with pytest.raises(cf.InvalidParameterError, match="prescribed TangentialVelocity"):
        cf.evolve(region, flow, dt=1e-3, t_end=0.01, redistribution=cf.TangentialVelocity(0.1))


# ---- writers and plots -----------------------------------------------------------------------


def test_a_region_run_writes_geojson_npz_and_csv_that_read_back(tmp_path):
    ring = cf.Region(disk(1.0, spacing=0.05), holes=disk(0.3, spacing=0.05))
    sol = cf.evolve(ring, cf.CurvatureFlow(eps=0.0, force=1.0), dt=0.01, t_end=0.4, save_every=10, **PURE)
    assert [e.kind for e in sol.events] == ["vanished"]
    data = json.loads(sol.write(tmp_path / "ring.geojson").read_text())
    assert len(data["features"]) == len(sol) and data["events"][0]["kind"] == "vanished"
    for feature, region in zip(data["features"], sol.regions, strict=True):
        assert cf.Region.from_geojson(feature) == region
    arrays = np.load(sol.write(tmp_path / "ring.npz"))
    offsets, states = arrays["curve_offsets"], arrays["state_offsets"]
    first = [arrays["x"][offsets[k] : offsets[k + 1]] for k in range(states[0], states[1])]
    assert [len(x) for x in first] == [c.n for c in sol.regions[0].curves]
    assert np.array_equal(first[1], sol.regions[0].holes[0].x) and arrays["holes"][1]
    rows = (tmp_path / "ring.csv").read_text() if sol.write(tmp_path / "ring.csv") else ""
    assert len(rows.splitlines()) == 1 + sum(r.n_nodes for r in sol.regions)
    svg = sol.write(tmp_path / "ring.svg").read_text()
    assert svg.count("<path") == sum(r.n_curves for r in sol.regions) and "(hole)" in svg
    xr = pytest.importorskip("xarray")
    with xr.open_dataset(sol.write(tmp_path / "ring.nc")) as ds:
        counts = ds["node_count"].values
        assert counts.sum() == ds.sizes["node"] == sum(r.n_nodes for r in sol.regions)
        last = int(ds["curve_count"].values[-1])
        assert np.array_equal(ds["x"].values[-counts[-1] :], sol.regions[-1].curves[-1].x) and last == 1
        assert list(ds["event_kind"].values) == ["vanished"]
    with pytest.raises(cf.InvalidParameterError, match="cannot write a region run as 'txt'"):
        sol.write(tmp_path / "ring.txt")


def test_a_region_run_plots_its_snapshots():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    region = cf.Region([disk(0.5, (-0.6, 0.0), 0.05), disk(0.5, (0.6, 0.0), 0.05)])
    sol = cf.evolve(region, cf.CurvatureFlow(eps=0.0, force=1.0), dt=0.01, t_end=0.2, **PURE)
    ax = sol.plot()
    assert "1 merge" in ax.get_title()
    assert len(ax.lines) == sum(sol.regions[k].n_curves for k in cf.plot.snapshot_indices(sol.times, 6))
    matplotlib.pyplot.close("all")


def test_a_region_run_animates_its_states(tmp_path):
    pytest.importorskip("PIL")
    region = cf.Region([disk(0.5, (-0.6, 0.0), 0.05), disk(0.5, (0.6, 0.0), 0.05)])
    sol = cf.evolve(region, cf.CurvatureFlow(eps=0.0, force=1.0), dt=0.01, t_end=0.2, **PURE)
    out = sol.animate(tmp_path / "merge.gif", frames=5)
    from PIL import Image

    with Image.open(out) as gif:
        assert gif.n_frames == 5


def test_a_failing_curve_puts_every_curve_of_the_region_back():
    # The small circle's explicit step is unstable (dt = 2 h²), the big one's is not.
    big, small = cf.shapes.circle(50, 1.0), disk(0.3, (3.0, 0.0), 0.0314)
    flow = cf.CurvatureFlow(eps=1.0)
    options = {"dt": 2e-3, "t_end": 0.05, "scheme": "explicit"}
    with pytest.raises(cf.NodesCrossedError) as caught:
        cf.evolve(cf.Region([big, small]), flow, save_every=1000, **options)
    err = caught.value
    assert err.time == pytest.approx(0.028) and err.step == 15
    # The last state, taken from the steppers after the failed step, is the one before it:
    # the big circle's step, which succeeded, was undone too.
    last = err.solution.regions[-1]
    assert err.solution.times[-1] == err.time and last.n_curves == 2
    alone = cf.evolve(big, flow, **{**options, "t_end": err.time})
    assert np.array_equal(last.curves[0].xy, alone.curves[-1].xy)


def test_every_kind_of_force_acts_on_a_hole_from_the_region_s_side():
    ring = cf.Region(cf.shapes.circle(200, 1.0), holes=cf.shapes.circle(100, 0.5))
    xs = np.linspace(-2.0, 2.0, 41)
    forces = [1.0, lambda x, y: np.ones_like(x), cf.ScalarField(np.ones((41, 41)), x=xs, y=xs)]
    seen: list[int] = []
    runs = [
        cf.evolve(
            ring,
            cf.CurvatureFlow(eps=0.1, force=f),
            dt=1e-3,
            t_end=0.1,
            callback=lambda i: seen.append(i.x.size),
        )
        for f in forces
    ]
    assert set(seen) == {300}  # the callback sees every node of the region
    for run in runs[1:]:
        for mine, theirs in zip(run.regions[-1].curves, runs[0].regions[-1].curves, strict=True):
            np.testing.assert_allclose(mine.xy, theirs.xy, atol=1e-9)
    # f > 0 grows the region: the hole shrinks by r' = −(f + ε/r), the outer curve grows by f − ε/r.
    hole = np.sqrt(-runs[0].regions[-1].holes[0].polygon_area / np.pi)
    outer = np.sqrt(runs[0].regions[-1].outer[0].polygon_area / np.pi)

    def radius(r: float, rate: Callable[[float], float]) -> float:
        for _ in range(10_000):  # to t = 0.1, the midpoint rule
            r += 1e-5 * rate(r + 0.5e-5 * rate(r))
        return r

    # Within the polygons' area deficit (200 and 100 nodes) and the scheme's time error.
    assert hole == pytest.approx(radius(0.5, lambda r: -(1.0 + 0.1 / r)), abs=1e-3)
    assert outer == pytest.approx(radius(1.0, lambda r: 1.0 - 0.1 / r), abs=1e-3)


def test_a_single_curve_with_topology_on_closes_its_mouth_into_a_hole():
    curve = outline(c_shape(), 0.02).outer[0]
    flow = cf.CurvatureFlow(eps=0.0, force=1.0)
    sol = cf.evolve(curve, flow, dt=2e-3, t_end=0.15, topology="on", **PURE)
    assert isinstance(sol, cf.RegionSolution)
    (event,) = sol.events
    # The mouth, 0.2 wide, closes at t = 0.1: early by the contact gap, within a step.
    assert event.kind == "hole created" and 0.1 - 0.01 <= event.time <= 0.1 + 2e-3
    assert (len(sol.regions[-1].outer), len(sol.regions[-1].holes)) == (1, 1)
    # Without it, today's run: the curve overlaps itself, as the docs always said.
    plain = cf.evolve(curve, flow, dt=2e-3, t_end=0.15, **PURE)
    assert isinstance(plain, cf.Solution) and len(plain.curves) == len(sol.regions)
    assert not shapely.LinearRing(plain.curves[-1].xy).is_simple


# ---- adaptive steps -------------------------------------------------------------------------


def test_adaptive_steps_merge_two_circles_at_the_time_of_the_ode():
    r0, distance, eps, f, spacing = 1.0, 2.5, 0.1, 1.0, 0.01
    region = cf.Region([disk(r0, (-distance / 2, 0.0), spacing), disk(r0, (distance / 2, 0.0), spacing)])
    # No dt: the steps are sized to the tolerance, the default redistribution keeps the grid.
    sol = cf.evolve(region, cf.CurvatureFlow(eps=eps, force=f), t_end=0.3)
    (merge,) = [e for e in sol.events if e.kind == "merge"]
    assert sol.n_curves[-1] == 1 and sol.stop_reason == "t_end"
    # As for fixed steps: early by at most the contact gap over the closing speed, late by at
    # most the step that crossed it (the largest accepted step bounds it).
    expected = ode_touch_time(r0, distance, eps, f)
    closing = 2 * (f - eps / (distance / 2))
    gap = 0.5 * spacing * (distance / 2) / r0
    largest = float(sol.stats.step_sizes.max())
    assert expected - gap / closing - largest <= merge.time <= expected + largest
    assert sol.stats.accepted == sol.stats.steps == len(sol.stats.step_sizes)
    # Each circle grew by the ODE until the merge: the last state before it is two discs of
    # r(t), to the tolerance (rtol 1e-3 of the size) and the polygon's O(h²) area deficit.
    before = int(np.searchsorted(sol.times, merge.time)) - 1
    t_before, r, h = float(sol.times[before]), r0, 1e-5
    for _ in range(round(t_before / h)):
        r += h * (f - eps / r)
    r += (t_before - h * round(t_before / h)) * (f - eps / r)
    assert sol.polygon_area[before] == pytest.approx(2 * np.pi * r**2, rel=2e-3)


def test_adaptive_steps_find_the_time_an_annulus_vanishes():
    outer_r, inner_r, f, spacing = 1.0, 0.5, -1.0, 0.01
    ring = cf.Region(disk(outer_r, spacing=spacing), holes=disk(inner_r, spacing=spacing))
    sol = cf.evolve(
        ring,
        cf.CurvatureFlow(eps=0.0, force=f),
        t_end=1.0,
        scheme="semi-implicit",
        crossing="ignore",
        redistribution=cf.Redistribution(omega=10.0),
    )
    assert sol.stop_reason == "collapsed" and sol.regions[-1].n_curves == 0
    expected = (outer_r - inner_r) / (2 * abs(f))
    largest = float(sol.stats.step_sizes.max())
    assert expected - 0.5 * spacing / 2 - largest <= sol.times[-1] <= expected + largest


class _SeesTheRegion:
    """A force of the whole region: ``observe_region`` is shown every curve before each step."""

    def __init__(self, fail: bool = False) -> None:
        self.shown: list[tuple[float, tuple[int, ...], float]] = []
        self.fail = fail

    def observe_region(self, time: float, x: np.ndarray, y: np.ndarray, nodes: np.ndarray) -> None:
        if self.fail:
            raise KeyError("no such region")
        cuts = np.cumsum([0, *nodes])
        area = sum(
            cf.Curve(np.column_stack([x[a:b], y[a:b]])).polygon_area for a, b in itertools.pairwise(cuts)
        )
        self.shown.append((time, tuple(int(n) for n in nodes), area))

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.full_like(x, 0.5)


def test_a_force_object_is_shown_the_whole_region_before_every_step():
    # An annulus (R = 2, hole r = 1) under f = 0.5: before each of the 4 steps the force sees
    # both curves, the hole clockwise (the area π(R² − r²) less the polygons' deficit), and
    # the region's time; the per-step callback sees the same node counts after each step.
    outer, hole = cf.shapes.circle(200, 2.0), cf.shapes.circle(100, 1.0)
    force = _SeesTheRegion()
    nodes = []
    cf.evolve(
        cf.Region(outer, holes=hole),
        cf.CurvatureFlow(eps=0.0, force=force),
        scheme="semi-implicit",
        dt=0.01,
        t_end=0.04,
        callback=lambda info: nodes.append(info.curve_nodes),
    )
    assert [t for t, _, _ in force.shown] == pytest.approx([0.0, 0.01, 0.02, 0.03])
    assert all(n == (200, 100) for _, n, _ in force.shown) and nodes == [(200, 100)] * 4
    assert force.shown[0][2] == pytest.approx(outer.polygon_area - hole.polygon_area, rel=1e-14)
    # The region grew (the outer curve out, the hole in, by f t each).
    assert force.shown[-1][2] > force.shown[0][2]
    with pytest.raises(
        cf.ForceError, match="the force's observe_region raised KeyError: 'no such region'"
    ) as info:
        cf.evolve(
            cf.Region(outer, holes=hole),
            cf.CurvatureFlow(eps=0.0, force=_SeesTheRegion(fail=True)),
            scheme="semi-implicit",
            dt=0.01,
            t_end=0.04,
        )
    assert isinstance(info.value.__cause__, KeyError)


def test_a_region_run_that_breaks_down_keeps_a_last_state_of_whole_curves():
    # A failed step whose contact search had dropped the vanishing curves from the region's view
    # of its nodes recorded the last state from that view against the full layout (a panic,
    # "range end index out of range", found by 36 grid circles kept apart on noisy blobs); the
    # view is rebuilt when the step is put back.
    pytest.importorskip("skimage")
    from skimage import data

    blobs = data.binary_blobs(length=256, blob_size_fraction=0.1, volume_fraction=0.25, rng=1)
    image = blobs + 0.25 * np.random.default_rng(0).standard_normal(blobs.shape)
    result = cf.segment(
        image, cf.segmentation.Grid(20.0, 6.0), polarity="bright", objects="apart", refine=False
    )
    assert result.stop_reason is None  # the breakdown's last good state, kept
    last = result.solution.regions[-1]
    assert last.n_curves == len(result.solution.ids[-1]) and all(c.n >= 3 for c in last.curves)


def test_a_hole_that_no_outer_curve_encloses_is_a_typed_error() -> None:
    """A run's region is taken as the core made it, unchecked; with topology="off" its curves may
    cross, and a hole can end outside every outer curve. Asking for its polygons then says so
    instead of failing with an IndexError."""
    outer = cf.shapes.circle(32, 1.0)
    small = cf.shapes.circle(16, 0.2)
    hole = cf.Curve.from_xy(small.x + 3.0, small.y).reversed()
    region = cf.Region._oriented([outer, hole])
    with pytest.raises(cf.InvalidRegionError, match=r"hole 0 lies in no outer curve.*topology='on'"):
        region.to_shapely()


def test_the_core_counts_the_curves_around_each_curve_as_the_region_check_reads_them() -> None:
    from curveflow import _core

    ring = cf.Region(cf.shapes.circle(64, 2.0), holes=cf.shapes.circle(32, 1.0))
    island = cf.shapes.circle(16, 0.5)
    beside = cf.shapes.circle(16, 0.5).xy + np.array([5.0, 0.0])
    curves = [*ring.curves, island, cf.Curve(beside)]
    assert _core.nesting_depths([(c.x, c.y) for c in curves]) == [0, 1, 2, 0]
    with pytest.raises(ValueError, match="at least one node, x and y of one length"):
        _core.nesting_depths([(np.zeros(3), np.zeros(2))])
