"""Soak: 10^6 steps of a 1000-node curve streamed to a store, saving every 100th step (10^4
states, 160 MB of nodes), with the process's resident memory read every 10^5 steps.

A run that kept its states would grow by those 160 MB; a streamed one holds one state, so its
memory must stay flat (the margin stated in BENCHMARKS.md). Run with ``python
benchmarks/soak.py [DIR]`` (the store goes to DIR, default a temporary folder); about a
minute on the development machine.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

import curveflow as cf

STEPS, NODES, SAVE_EVERY = 10**6, 1000, 100


def resident() -> int:
    """Resident set size in bytes (Linux)."""
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def main() -> None:
    folder = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp()
    store = os.path.join(folder, "soak.nc")
    readings: list[tuple[int, int]] = []

    def watch(info: cf.StepInfo) -> None:
        if info.step == 1 or info.step % (STEPS // 10) == 0:
            readings.append((info.step, resident()))

    start = time.perf_counter()
    sol = cf.evolve(
        cf.shapes.circle(NODES, radius=10.0),
        cf.CurvatureFlow(eps=1.0, force=0.1),
        scheme="semi-implicit",
        dt=1e-5,
        t_end=STEPS * 1e-5,
        save_every=SAVE_EVERY,
        callback=watch,
        store=store,
        overwrite=True,
    )
    seconds = time.perf_counter() - start
    size = os.path.getsize(store) / 2**20
    print(f"{sol.stats.steps} steps, {len(sol)} states saved, {size:.0f} MB, {seconds:.0f} s")
    first = readings[0][1]
    for step, rss in readings:
        print(f"  step {step:>8}: resident {rss / 2**20:7.1f} MB ({(rss - first) / 2**20:+.1f} MB)")
    print(f"growth from step 1 to the end: {(readings[-1][1] - first) / 2**20:+.1f} MB")
    os.remove(store)


if __name__ == "__main__":
    main()
