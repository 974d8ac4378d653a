"""Runs release the interpreter lock: threads go on side by side, and give the serial results."""

from __future__ import annotations

import threading

import numpy as np

import curveflow as cf


def diffusion(n: int = 20_000, steps: int = 40) -> cf.Solution:
    dt = 6.4 / n**2
    return cf.evolve(
        cf.shapes.ellipse(n),
        cf.SurfaceDiffusion(),
        redistribution=cf.Redistribution(eps1=1.0, kappa1=1.0),
        dt=dt,
        t_end=steps * dt,
    )


def forced() -> cf.Solution:
    """A run that calls Python every step: it takes the lock back for each call of the force."""
    return cf.evolve(cf.shapes.nonconvex(2000), cf.CurvatureFlow(force=lambda x, y: x), dt=1e-5, t_end=1e-3)


def test_runs_in_threads_give_the_serial_results() -> None:
    runs = [diffusion, forced]
    serial = [run() for run in runs]
    threaded: list[cf.Solution | None] = [None] * len(runs)

    def work(i: int) -> None:
        threaded[i] = runs[i]()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(runs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for ours, reference in zip(threaded, serial, strict=True):
        assert ours is not None
        np.testing.assert_array_equal(ours.curves[-1].xy, reference.curves[-1].xy)
        np.testing.assert_array_equal(ours.length, reference.length)


def test_python_threads_go_on_while_a_run_computes() -> None:
    # With the lock held for the whole run (as before), the other thread would not get a single
    # turn until the run ended; without it, it counts millions while the run takes ~0.1 s.
    turns = 0
    done = threading.Event()

    def count() -> None:
        nonlocal turns
        while not done.is_set():
            turns += 1

    counter = threading.Thread(target=count)
    counter.start()
    before = turns
    diffusion()
    during = turns - before
    done.set()
    counter.join()
    assert during > 10_000
