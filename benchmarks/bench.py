"""Python-level benchmarks of curveflow, reported as ratios measured in one run.

(c) The Table 4.14 gold run end to end from Python (nonconvex curve, n = 3200, f = 10,
ε = 1, ω = 1, higher-order scheme, Δt = 1.25e-5 to T = 0.02), with the paper's first
iterate and with the extrapolated one, against the best of several repetitions.
Scaling: the cost per node and per linear solve of the same run for n = 400 … 51200, which
must stay flat for a cost linear in n.
Surface diffusion: the runs of Tables 5.1-5.3 (ellipse, n = 100, τ = 1e-3 to t = 2) end to end, with the
direct solver (the default) and with the paper's Gauss-Seidel.

Run with ``make bench`` (or ``python benchmarks/bench.py``); results go to BENCHMARKS.md by hand.
"""

from __future__ import annotations

import platform
import time

import curveflow as cf


def gold(n: int = 3200, initial_guess: str = "previous", t_end: float = 0.02) -> tuple[float, cf.Solution]:
    """Wall time and solution of the Table 4.14 higher-order run."""
    start = time.perf_counter()
    sol = cf.evolve(
        cf.shapes.nonconvex(n),
        cf.CurvatureFlow(eps=1.0, force=10.0),
        scheme="higher-order",
        redistribution=cf.Redistribution(omega=1.0),
        dt=1.25e-5,
        t_end=t_end,
        save_every=100,
        initial_guess=initial_guess,
    )
    return time.perf_counter() - start, sol


def best_of(repeats: int, **kwargs: object) -> tuple[float, cf.Solution]:
    """The fastest of ``repeats`` runs (the others only add noise from the machine)."""
    runs = [gold(**kwargs) for _ in range(repeats)]  # type: ignore[arg-type]
    return min(runs, key=lambda r: r[0])


def ellipse_table_run(number: str, solver: cf.SurfaceDiffusion) -> tuple[float, cf.Solution]:
    """Wall time and solution of the run of Table 5.1, 5.2 or 5.3 (saving only the final state)."""
    from curveflow.papers import mikula_sevcovic_2005 as paper

    start = time.perf_counter()
    sol = cf.evolve(
        cf.shapes.ellipse(100, a=2.0, b=1.0),
        solver,
        redistribution=paper.table_redistribution(number),
        dt=1e-3,
        t_end=2.0,
        save_every=2000,
    )
    return time.perf_counter() - start, sol


def main() -> None:
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print("(c) Table 4.14 gold run, n = 3200, 1600 steps")
    for guess in ("previous", "extrapolate"):
        seconds, sol = best_of(5, initial_guess=guess)
        print(
            f"  initial_guess={guess:<12} {seconds:7.3f} s   area {sol.area[-1]:.7f}   "
            f"{sol.stats.solves_per_step:.2f} solves/step   paper 22.25 s -> {22.25 / seconds:5.1f}x faster"
        )
    print("scaling (initial_guess=extrapolate, T = 0.002): ns per node per linear solve")
    base = None
    for n in (400, 1600, 6400, 25600, 51200):
        seconds, sol = best_of(3, n=n, initial_guess="extrapolate", t_end=0.002)
        per = seconds / (n * sol.stats.solves) * 1e9
        base = base or per
        print(f"  n = {n:6d}: {per:6.1f} ns  ({per / base:4.2f} x the n = 400 cost)")
    print("surface diffusion, Tables 5.1-5.3 runs (n = 100, 2000 steps), best of 5 (Gauss-Seidel: one run)")
    for number in ("5.1", "5.2", "5.3"):
        for name, solver in (
            ("direct", cf.SurfaceDiffusion()),
            ("gauss-seidel", cf.SurfaceDiffusion(solver="gauss-seidel")),
        ):
            repeats = 5 if name == "direct" else 1
            seconds, sol = min(
                (ellipse_table_run(number, solver) for _ in range(repeats)), key=lambda r: r[0]
            )
            print(
                f"  Table {number} {name:<12} {seconds:8.4f} s   L = {sol.length[-1]:.6f}   "
                f"A = {sol.polygon_area[-1]:.6f}"
            )


if __name__ == "__main__":
    main()
