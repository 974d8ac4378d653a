"""Adaptive against fixed time steps, measured in one run (issue 24 §3).

- Figure 5.2 of Mikula & Ševčovič: surface diffusion of the nonconvex curve (n = 100, AU ε1 = 1,
  κ1 = κ2 = 1) to t = 0.17, fixed τ = 1e-6 (170 000 steps, the paper's) against adaptive runs with
  the same redistribution saving at the paper's times: steps, wall time, length and area there.
- The Table 4.14 gold run (nonconvex curve, n = 3200, f = 10, ε = 1, ω = 1, higher-order scheme):
  1600 fixed steps of 1.25e-5 against adaptive runs, the area at T = 0.02 to the paper's 7 digits.
- The horse of scikit-image traced raw (2644 nodes) under ``CurvatureFlow(eps=1)`` to t = 200
  with every default, each scheme (and at rtol 1e-4), against a fixed-step reference; with the
  forces that run as one curve, with expanding and shrinking ones under ``topology="on"``
  (regions against 16 000 fixed steps with the same topology), and surface diffusion.

Run with ``python benchmarks/adaptive.py``; the results go to BENCHMARKS.md by hand.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

import curveflow as cf
from curveflow.evolve import default_redistribution


def timed(run: Callable[[], cf.Solution]) -> tuple[float, cf.Solution]:
    start = time.perf_counter()
    sol = run()
    return time.perf_counter() - start, sol


def shape_distance(a: cf.Curve, b: cf.Curve) -> float:
    """The largest distance of a node of ``a`` from the polygon ``b``."""
    p, s0 = a.xy[:, None, :], b.xy[None, :, :]
    d = np.roll(b.xy, -1, axis=0)[None] - s0
    t = np.clip(((p - s0) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return float(np.sqrt(((p - s0 - t[..., None] * d) ** 2).sum(-1)).min(axis=1).max())


def figure_5_2() -> None:
    times = [0.002, 0.004, 0.015, 0.06, 0.17]
    curve, flow = cf.shapes.nonconvex(100), cf.SurfaceDiffusion()
    au = cf.Redistribution(eps1=1.0, kappa1=1.0, kappa2=1.0)

    def fixed(dt: float) -> cf.Solution:
        return cf.evolve(curve, flow, redistribution=au, dt=dt, t_end=0.17, save_every=10**9, save_at=times)

    wall, paper = timed(lambda: fixed(1e-6))
    half = fixed(5e-7)
    # The scheme is first order: Richardson's 2 y(τ/2) − y(τ) is the reference.
    length, area = 2 * half.length[1:] - paper.length[1:], 2 * half.polygon_area[1:] - paper.polygon_area[1:]

    def errors(sol: cf.Solution) -> str:
        dl = np.max(np.abs(sol.length[1:] / length - 1))
        da = np.max(np.abs(sol.polygon_area[1:] / area - 1))
        return f"largest relative error at the paper's times: length {dl:.1e}, area {da:.1e}"

    print(
        f"Figure 5.2, fixed tau = 1e-6 (the paper's): {paper.stats.steps} steps, {wall:.2f} s, "
        f"{errors(paper)}"
    )
    print(
        "  reference: "
        + ", ".join(f"t={t:g} L={x:.5f} A={a:.5f}" for t, x, a in zip(times, length, area, strict=True))
    )
    for rtol in (1e-3, 1e-4, 1e-5):
        wall_a, sol = timed(
            lambda rtol=rtol: cf.evolve(
                curve,
                flow,
                scheme="semi-implicit",
                redistribution=au,
                t_end=0.17,
                rtol=rtol,
                save_every=10**9,
                save_at=times,
            )
        )
        print(
            f"  adaptive rtol {rtol:g}: {sol.stats.steps} steps "
            f"({paper.stats.steps / sol.stats.steps:.0f}x fewer), {dict(sol.stats.rejected)} rejected, "
            f"{wall_a:.3f} s ({wall / wall_a:.0f}x faster), {errors(sol)}"
        )


def gold() -> None:
    curve, flow = cf.shapes.nonconvex(3200), cf.CurvatureFlow(eps=1.0, force=10.0)
    omega = cf.Redistribution(omega=1.0)
    wall, fixed = timed(
        lambda: cf.evolve(curve, flow, redistribution=omega, dt=1.25e-5, t_end=0.02, save_every=10**9)
    )
    print(
        f"Table 4.14 gold run, 1600 fixed steps: area {fixed.area[-1]:.10f} (paper 3.784484), "
        f"{fixed.stats.solves} solves, {wall:.2f} s"
    )
    for tol in (1e-6, 1e-7, 1e-8, 1e-9):
        wall_a, sol = timed(
            lambda tol=tol: cf.evolve(
                curve, flow, redistribution=omega, t_end=0.02, rtol=tol, atol=tol, save_every=10**9
            )
        )
        print(
            f"  adaptive rtol = atol = {tol:g}: area {sol.area[-1]:.10f} "
            f"({abs(sol.area[-1] - fixed.area[-1]):.1e} from the fixed run's), {sol.stats.steps} steps, "
            f"{dict(sol.stats.rejected)} rejected, {sol.stats.solves} solves, {wall_a:.2f} s"
        )


def horse() -> None:
    import shapely  # noqa: F401  (Region.to_shapely needs it)
    import skimage.data

    curve = cf.io.curve_from_image(~skimage.data.horse())
    flow = cf.CurvatureFlow(eps=1.0)
    size = curve.length / (2 * math.pi)

    def reference(flow: cf.CurvatureFlow, steps: int = 8000, **options: object) -> cf.Solution:
        """Fixed higher-order steps with the redistribution an adaptive run takes by default."""
        red = default_redistribution(curve, flow)
        return cf.evolve(
            curve, flow, redistribution=red, dt=200 / steps, t_end=200, save_every=10**9, **options
        )

    wall, ref = timed(lambda: reference(flow))
    finer = reference(flow, 16000)
    d = shape_distance(ref.curves[-1], finer.curves[-1])
    print(
        f"Horse, {curve.n} nodes, R = {size:.1f} px; reference 8000 fixed higher-order steps: {wall:.2f} s, "
        f"{d / (1e-3 * size):.3f} rtol R from 16000"
    )
    for scheme in cf.SCHEMES:
        for rtol in (1e-3, 1e-4):
            wall_a, sol = timed(
                lambda scheme=scheme, rtol=rtol: cf.evolve(curve, flow, t_end=200, scheme=scheme, rtol=rtol)
            )
            d = shape_distance(sol.curves[-1], finer.curves[-1])
            print(
                f"  {scheme}, rtol {rtol:g}: {sol.stop_reason}, {sol.stats.steps} steps, "
                f"{dict(sol.stats.rejected)} rejected, {wall_a:.2f} s, distance from the reference "
                f"{d:.3f} px = {d / (rtol * size):.2f} rtol R, spacing {sol.spacing_ratio[-1]:.2f}"
            )
    for force in (-0.05, 0.02):
        pushed = cf.CurvatureFlow(eps=1.0, force=force)
        wall_f, forced = timed(lambda pushed=pushed: cf.evolve(curve, pushed, t_end=200))
        d = shape_distance(forced.curves[-1], reference(pushed).curves[-1])
        print(
            f"  with f = {force}: {forced.stop_reason}, {forced.stats.steps} steps, "
            f"{dict(forced.stats.rejected)} rejected, {wall_f:.2f} s, distance from the reference "
            f"{d:.3f} px = {d / (1e-3 * size):.2f} rtol R"
        )
    for force in (0.1, -0.1):
        pushed = cf.CurvatureFlow(eps=1.0, force=force)
        wall_t, run = timed(
            lambda pushed=pushed: cf.evolve(curve, pushed, t_end=200, topology="on", save_every=10**9)
        )
        wall_r, fine = timed(lambda pushed=pushed: reference(pushed, 16000, topology="on"))
        a, b = run.regions[-1].to_shapely(), fine.regions[-1].to_shapely()
        hausdorff = a.boundary.hausdorff_distance(b.boundary)
        difference = a.symmetric_difference(b).area
        events = [e.kind for e in run.events]
        same = events == [e.kind for e in fine.events]
        print(
            f"  with f = {force}, topology on: {run.stop_reason}, {run.stats.steps} steps, "
            f"{dict(run.stats.rejected)} rejected, {wall_t:.1f} s (16000 fixed steps {wall_r:.1f} s), "
            f"events {events} (the fixed run's the same: {same}), Hausdorff {hausdorff:.3f} px = "
            f"{hausdorff / (1e-3 * size):.2f} rtol R, symmetric difference {difference:.2f} px2 = "
            f"{difference / a.area:.1e} of the area"
        )
    wall_s, sd = timed(lambda: cf.evolve(curve, cf.SurfaceDiffusion(), t_end=2e9))
    print(
        f"  SurfaceDiffusion to t = 2e9: {sd.stop_reason}, {sd.stats.steps} steps, {dict(sd.stats.rejected)} "
        f"rejected, {wall_s:.2f} s, isoperimetric ratio {sd.isoperimetric_ratio[0]:.3f} -> "
        f"{sd.isoperimetric_ratio[-1]:.4f}, area {sd.polygon_area[0]:.1f} -> {sd.polygon_area[-1]:.1f}"
    )
    # Fixed steps of the same scheme, 4000 in each span (each from the last span's curve: the
    # scheme is one-step), as the reference at t = 2e9.
    fine = curve
    for start, end in ((0.0, 1e2), (1e2, 1e4), (1e4, 1e6), (1e6, 1e8), (1e8, 2e9)):
        fine = cf.evolve(
            fine,
            cf.SurfaceDiffusion(),
            scheme="structure-preserving",
            dt=(end - start) / 4000,
            t_end=end - start,
        ).curves[-1]
    d = shape_distance(sd.curves[-1], fine)
    print(f"    distance at t = 2e9 from 5 x 4000 fixed steps: {d:.4f} px = {d / (1e-3 * size):.3f} rtol R")


if __name__ == "__main__":
    figure_5_2()
    gold()
    horse()
