"""The speed-up of :func:`curveflow.sweep` on several workers, measured in one run: 64 runs
(the nonconvex curve, n = 800, f = 10, ω = 1, higher-order, Δt = 2e-5 to T = 0.02, 1000
steps each, about 0.07 s) serially, on 2 threads, on 2 processes and on a Dask LocalCluster of 2 worker
processes (one task per run, and batches of 8); then Dask's overhead per task from 256 runs of
one step each.

Run with ``make bench`` (or ``python benchmarks/sweep.py``); results go to BENCHMARKS.md by hand.
"""

from __future__ import annotations

import os
import platform
import time

import curveflow as cf

BASE = {
    "curve": {"shape": "nonconvex", "n": 800},
    "flow": {"eps": 1.0, "force": 10.0},
    "redistribution": {"omega": 1.0},
    "solver": {"scheme": "higher-order", "dt": 2e-5, "t_end": 0.02, "save_every": 1000},
}
# 64 runs that differ a little, so that no two are the same work.
GRID = {"flow.force": [10.0 + k / 8 for k in range(64)]}


def timed(label: str, serial: float | None, **options: object) -> float:
    start = time.perf_counter()
    table = cf.sweep(BASE, GRID, **options)  # type: ignore[arg-type]
    seconds = time.perf_counter() - start
    assert (table["error"] == "").all()
    ratio = f"  {serial / seconds:.2f}x serial" if serial else ""
    print(f"  {label:<28} {seconds:7.2f} s{ratio}")
    return seconds


def main() -> None:
    import distributed

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    print("64 runs, n = 800, 1000 steps each")
    cf.sweep(BASE, GRID)  # warm-up: the first sweep pays for imports and cold caches
    serial = timed("serial", None)
    timed("2 threads", serial, executor="threads", workers=2)
    timed("2 processes", serial, executor="processes", workers=2)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        timed("dask, 2 workers, 1 run/task", serial, executor=client)
        timed("dask, 2 workers, 8 runs/task", serial, executor=client, batch=8)
        short = {**BASE, "solver": {**BASE["solver"], "t_end": 2e-5}}
        grid = {"flow.force": [10.0 + k / 64 for k in range(256)]}
        start = time.perf_counter()
        cf.sweep(short, grid)
        alone = time.perf_counter() - start
        for batch in (1, 16):
            start = time.perf_counter()
            cf.sweep(short, grid, executor=client, batch=batch)
            over = (time.perf_counter() - start - alone / 2) / (256 / batch)
            print(f"  dask overhead per task, {batch:>2} runs/task: {1e3 * over:6.2f} ms")


if __name__ == "__main__":
    main()
