"""The structure-preserving surface-diffusion scheme beside the paper's, end to end from Python.

1. The settings of Tables 5.1-5.3 (ellipse x = 2 cos z, y = sin z, n = 100, τ = 1e-3, t = 2) run with
   the paper's scheme (none, AU, LD redistribution) and with the structure-preserving one (which takes
   no redistribution): length and area at t = 2 against a fine reference (the structure-preserving
   scheme at n = 400, τ = 2.5e-5), the largest area drift over the run, the time per step (best of 5).
2. The nonconvex curve (4.15) to t = 0.17 (the end of Figure 5.2): the paper's scheme with the figure's
   redistribution at τ = 1e-6 (what it needs) and at 1e-5, 1e-4 (where it breaks down), the
   structure-preserving one at τ = 1e-4 and 1e-3 for n = 100, 150, 200: wall time to the circle, the
   final L²/(4πA), the area drift.
3. Coarse regular polygons (n = 4, 8, 12, τ = 1e-3, t = 2): the area ratio A(2)/A(0) of both schemes.

Run with ``python benchmarks/structure_preserving.py`` (about a minute); results go to BENCHMARKS.md by
hand.
"""

from __future__ import annotations

import time

import numpy as np

import curveflow as cf
from curveflow.papers import mikula_sevcovic_2005 as paper

SP = "structure-preserving"
FLOW = cf.SurfaceDiffusion()


def timed(curve: cf.Curve, **kwargs: object) -> tuple[float, cf.Solution]:
    start = time.perf_counter()
    sol = cf.evolve(curve, FLOW, **kwargs)  # type: ignore[arg-type]
    return time.perf_counter() - start, sol


def drift(sol: cf.Solution) -> float:
    return float(np.max(np.abs(sol.polygon_area / sol.polygon_area[0] - 1)))


def tables() -> None:
    print("Tables 5.1-5.3 settings (ellipse, n = 100, tau = 1e-3, t = 2), best of 5")
    _, ref = timed(cf.shapes.ellipse(400), scheme=SP, dt=2.5e-5, t_end=2.0, save_every=10**9)
    length, area = ref.length[-1], ref.polygon_area[-1]
    print(f"  reference (structure-preserving, n = 400, tau = 2.5e-5): L = {length:.6f}  A = {area:.6f}")
    runs: list[tuple[str, dict[str, object]]] = [
        (f"paper, Table {number}", {"redistribution": paper.table_redistribution(number)})
        for number in ("5.1", "5.2", "5.3")
    ]
    runs.append(("structure-preserving", {"scheme": SP}))
    print(
        "  run                          L(2)       |L-Lref|   A(2)       |A-Aref|   max area drift  us/step"
    )
    for name, options in runs:
        results = [timed(cf.shapes.ellipse(100), dt=1e-3, t_end=2.0, **options) for _ in range(5)]
        seconds, sol = min(results, key=lambda r: r[0])
        print(
            f"  {name:<28} {sol.length[-1]:.6f}  {abs(sol.length[-1] - length):.2e}   "
            f"{sol.polygon_area[-1]:.6f}  {abs(sol.polygon_area[-1] - area):.2e}   {drift(sol):.2e}        "
            f"{seconds / sol.stats.steps * 1e6:6.1f}"
        )


def nonconvex() -> None:
    print("nonconvex curve (4.15) to t = 0.17")
    figure = paper.FIGURES["5.2"].runs[0].redistribution
    for dt in (1e-6, 1e-5, 1e-4):
        try:
            seconds, sol = timed(
                cf.shapes.nonconvex(100), redistribution=figure, dt=dt, t_end=0.17, save_every=10**9
            )
            print(
                f"  paper n = 100 tau = {dt:.0e}: {seconds:7.3f} s  "
                f"L^2/(4 pi A) = {sol.isoperimetric_ratio[-1]:.5f}"
                f"  area drift {drift(sol):.2e}"
            )
        except cf.BreakdownError as err:
            print(f"  paper n = 100 tau = {dt:.0e}: breaks down at t = {err.time:.2e} (step {err.step})")
    for n in (100, 150, 200):
        for dt in (1e-4, 1e-3):
            seconds, sol = min(
                (timed(cf.shapes.nonconvex(n), scheme=SP, dt=dt, t_end=0.17) for _ in range(3)),
                key=lambda r: r[0],
            )
            print(
                f"  structure-preserving n = {n} tau = {dt:.0e}: {seconds:7.3f} s  "
                f"L^2/(4 pi A) = {sol.isoperimetric_ratio[-1]:.5f}  area drift {drift(sol):.2e}  "
                f"{sol.stats.solves_per_step:.2f} Newton iterations/step"
            )


def polygons() -> None:
    print("coarse regular polygons, tau = 1e-3, t = 2: A(2)/A(0)")
    for n in (4, 8, 12):
        _, ours = timed(cf.shapes.circle(n), scheme=SP, dt=1e-3, t_end=2.0, save_every=10**9)
        _, theirs = timed(cf.shapes.circle(n), dt=1e-3, t_end=2.0, save_every=10**9)
        ratio = theirs.polygon_area[-1] / theirs.polygon_area[0]
        kept = ours.polygon_area[-1] / ours.polygon_area[0]
        print(f"  n = {n:2d}: paper {ratio:.4f}   structure-preserving {kept:.16f}")


if __name__ == "__main__":
    tables()
    nonconvex()
    polygons()
