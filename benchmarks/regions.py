"""Benchmarks of region runs (issue 19), as ratios measured in one run.

(a) The topology check per step against the higher-order step it follows: a circle of n nodes
(n = 10^3 ... 10^6, no contact) run with ``topology="on"`` and ``"off"``, the difference per
step over the "off" step. What "on" adds is all of it: the checkpoint each curve's step takes
to be put back, the copy of the nodes into the contact search's view, and the search (hashed
bucket grid). The cost per node of the check must stay flat for a cost linear in n.
(b) A region of 64 circles of 1000 nodes stepped on 2 threads against 1 (higher-order).
(c) One full contact search, which (a) amortises: the steps between searches only check how
far the nodes moved since the last one (and for folds), in O(n) and in order.

Each figure is the best of several interleaved repetitions. Run with
``python benchmarks/regions.py`` (all three) or ``python benchmarks/regions.py b`` (the threads
alone); results go to BENCHMARKS.md by hand.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

import curveflow as cf


def run_time(curve: cf.Curve | cf.Region, steps: int, **options: object) -> float:
    """Wall time of ``steps`` higher-order steps of a unit circle's flow (eps = 1, f = 0.5),
    Δt = h² (h the spacing): nodes move about a hundredth of a segment per step at n = 10^3
    and less beyond, as the schemes' accuracy asks."""
    flow = cf.CurvatureFlow(eps=1.0, force=0.5)
    n = curve.n if isinstance(curve, cf.Curve) else curve.curves[0].n
    dt = (2 * np.pi / n) ** 2
    start = time.perf_counter()
    cf.evolve(  # type: ignore[call-overload]
        curve,
        flow,
        scheme="higher-order",
        redistribution=cf.Redistribution(omega=10.0),
        dt=dt,
        t_end=steps * dt,
        save_every=steps,
        **options,
    )
    return time.perf_counter() - start


def best(repeats: int, *runs: tuple[cf.Curve | cf.Region, int, dict[str, object]]) -> list[float]:
    """The fastest of ``repeats`` interleaved repetitions of each run."""
    times = [[run_time(c, s, **o) for c, s, o in runs] for _ in range(repeats)]
    return [min(column) for column in zip(*times, strict=True)]


def topology_check() -> None:
    print("(a) topology check per step, circle of n nodes, higher-order step")
    print(f"{'n':>9} {'step off (ms)':>14} {'check (ms)':>11} {'check/step':>11} {'check ns/node':>14}")
    for n in (1_000, 10_000, 100_000, 1_000_000):
        steps = max(10, 5_000_000 // n) if n < 10**6 else 10
        circle = cf.shapes.circle(n, 1.0)
        off, on = best(3 if n < 10**6 else 2, (circle, steps, {}), (circle, steps, {"topology": "on"}))
        step, check = off / steps, (on - off) / steps
        print(
            f"{n:>9} {1e3 * step:>14.3f} {1e3 * check:>11.3f} {check / step:>11.3f} {1e9 * check / n:>14.1f}"
        )


def full_search() -> None:
    print("(c) one full contact search (the first step of a run searches), against the step")
    print(f"{'n':>9} {'search (ms)':>12} {'search/step':>12} {'search ns/node':>15}")
    for n in (1_000, 10_000, 100_000, 1_000_000):
        circle = cf.shapes.circle(n, 1.0)
        repeats = 7 if n < 10**6 else 3
        off, on = best(repeats, (circle, 1, {}), (circle, 1, {"topology": "on"}))
        # One step of each; the step's own cost from (a)'s longer runs is close to `off`.
        print(f"{n:>9} {1e3 * (on - off):>12.3f} {(on - off) / off:>12.2f} {1e9 * (on - off) / n:>15.1f}")


def quiet_step(region: cf.Region, steps: int, **options: object) -> float:
    """The 10th percentile of the wall times between consecutive steps of one run (each seen
    by a callback): on a shared machine most steps are slowed by other processes now and
    then, a step of the percentile's was not, so it shows what the split gives where the
    cores are free."""
    stamps: list[float] = []
    run_time(region, steps, callback=lambda _: stamps.append(time.perf_counter()), **options)
    return float(np.percentile(np.diff(stamps), 10))


def threads() -> None:
    """The step of a region of 64 circles of 1000 nodes on 2 threads against 1: the difference
    of a run of 220 steps and one of 20 over 200, which leaves out what a run does once (the
    steppers' set-up, the first step's contact search, the solution's arrays), and the 10th
    percentile of single steps."""
    circle = cf.shapes.circle(1000, 1.0).xy
    region = cf.Region([cf.Curve(circle + np.array([3.0 * (k % 8), 3.0 * (k // 8)])) for k in range(64)])
    for topology in ("off", "on"):
        runs: list[tuple[cf.Curve | cf.Region, int, dict[str, object]]] = [
            (region, steps, {"threads": t, "topology": topology}) for t in (1, 2) for steps in (20, 220)
        ]
        short1, long1, short2, long2 = best(5, *runs)
        one, two = (long1 - short1) / 200, (long2 - short2) / 200
        quiet = [[quiet_step(region, 200, threads=t, topology=topology) for t in (1, 2)] for _ in range(3)]
        quiet1, quiet2 = (min(column) for column in zip(*quiet, strict=True))
        print(
            f"(b) 64 circles x 1000 nodes, topology {topology!r}, higher-order step: "
            f"1 thread {1e3 * one:.2f} ms, 2 threads {1e3 * two:.2f} ms, speed-up {one / two:.2f} "
            f"(whole 20-step runs {short1 / short2:.2f}); 10th percentile of single steps "
            f"{1e3 * quiet1:.2f} and {1e3 * quiet2:.2f} ms, {quiet1 / quiet2:.2f}"
        )


def main() -> None:
    print(f"cores: {os.cpu_count()}, load average: {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    parts = sys.argv[1:] or ["a", "b", "c"]
    for part, bench in (("a", topology_check), ("c", full_search), ("b", threads)):
        if part in parts:
            bench()
    print(f"load average after: {', '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
