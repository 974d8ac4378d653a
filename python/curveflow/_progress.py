"""Progress on stderr for the ``curveflow`` command: the one place that draws it.

Three kinds of wait, one bar each: :class:`StepProgress` follows a run step by step (it is the
``callback`` of :func:`curveflow.evolve`); :class:`Phases` follows a sequence of named pieces of
work that report nothing while they last (the output files of a run, the tables of a
reproduction, the figures), its clock ticking by itself so that a table computing for minutes
still shows it is alive; :class:`Finished` counts items that finish in any order (a sweep's
runs on several workers). Both appear only after ``delay`` seconds, so quick commands print nothing,
and :func:`wanted` decides whether to draw at all: not with ``--quiet``, not where stderr is not
a terminal (pipes, logs, CI), not without tqdm (the ``cli`` extra).
"""

from __future__ import annotations

import importlib.util
import math
import sys
import threading
import time
from types import TracebackType
from typing import IO, Any

from curveflow.solution import StepInfo

__all__ = ["Finished", "Phases", "StepProgress", "wanted"]

_STEP_UPDATES = 400
"""About this many updates of a run's bar, whatever its number of steps."""

_TICK = 0.5
"""Seconds between redraws of a :class:`Phases` bar whose phase reports nothing."""


def wanted(quiet: bool, file: IO[str] | None = None) -> bool:
    """Whether to draw progress on ``file`` (default: stderr): not ``quiet``, a terminal, tqdm installed."""
    stream = sys.stderr if file is None else file
    return not quiet and stream.isatty() and importlib.util.find_spec("tqdm") is not None


class StepProgress:
    """A bar of the time a run has reached, its steps per second and the time left.

    It does its work every k-th step only, so that it costs nothing measurable, and redraws at
    most every ``mininterval`` seconds.

    >>> import io, numpy as np
    >>> out = io.StringIO()
    >>> bar = StepProgress(t_end=1.0, dt=0.5, file=out, delay=0.0, mininterval=0.0)
    >>> for step in (1, 2):
    ...     bar(StepInfo(step, 0.5 * step, np.zeros(4), np.zeros(4), np.zeros(4), 1))
    >>> bar.close()
    >>> "t = 1/1" in out.getvalue() and "steps/s" in out.getvalue()
    True
    """

    def __init__(
        self, *, t_end: float, dt: float, file: IO[str], delay: float = 1.0, mininterval: float = 0.2
    ) -> None:
        from tqdm import tqdm

        self.every = max(1, math.ceil(t_end / dt / _STEP_UPDATES))
        self.start = time.perf_counter()
        self.bar = tqdm(
            total=t_end,
            file=file,
            delay=delay,
            mininterval=mininterval,
            desc="curveflow",
            bar_format="{desc}: {percentage:3.0f}%|{bar}| t = {n:.4g}/{total:.4g} [{elapsed}<{remaining}"
            "{postfix}]",
            leave=False,
        )

    def __call__(self, info: StepInfo) -> None:
        if info.step % self.every and info.time < self.bar.total:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed > 0:
            self.bar.set_postfix_str(f"{info.step / elapsed:,.0f} steps/s", refresh=False)
        self.bar.update(info.time - self.bar.n)

    def close(self) -> None:
        """Removes the bar."""
        self.bar.close()


class Phases:
    """A bar over ``total`` named phases: :meth:`start` begins the next one (the one before is then
    done), leaving the context ends the last. Its elapsed time is redrawn every half second by a
    thread of its own, as the phases themselves (a GIF being written, a table being computed in the
    core, which releases the interpreter lock) say nothing until they end.

    >>> import io
    >>> out = io.StringIO()
    >>> with Phases(2, desc="writing", file=out, delay=0.0) as phases:
    ...     phases.start("run.csv")
    ...     phases.start("run.gif")
    >>> "writing run.gif (2 of 2)" in out.getvalue()
    True
    """

    def __init__(self, total: int, *, desc: str, file: IO[str], delay: float = 1.0) -> None:
        self.total, self.desc, self.file, self.delay = total, desc, file, delay
        self.bar: Any = None
        """The tqdm bar, made when the first phase starts: its clock and ``delay`` count from then."""
        self.started = 0
        self.stop = threading.Event()
        self.ticker = threading.Thread(target=self._tick, daemon=True)

    def __enter__(self) -> Phases:
        self.ticker.start()
        return self

    def start(self, name: str) -> None:
        """Begins the phase ``name``; the one before it is done."""
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(
                total=self.total,
                file=self.file,
                delay=self.delay,
                mininterval=0.0,
                bar_format="{desc} |{bar}| {elapsed}",
                leave=False,
            )
        else:
            self.bar.update(1)
        self.started += 1
        self.bar.set_description_str(f"{self.desc} {name} ({self.started} of {self.total})", refresh=False)
        self._draw()

    def _draw(self) -> None:
        if self.bar is not None and time.time() - self.bar.start_t >= self.delay:
            self.bar.refresh()

    def _tick(self) -> None:
        while not self.stop.wait(_TICK):
            self._draw()

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, trace: TracebackType | None
    ) -> None:
        self.stop.set()
        self.ticker.join()
        if self.bar is not None:
            self.bar.close()


class Finished:
    """A bar over ``total`` items counted as they finish, in whatever order.

    >>> import io
    >>> out = io.StringIO()
    >>> bar = Finished(3, desc="sweep", unit="run", file=out, delay=0.0, mininterval=0.0)
    >>> bar.update(2)
    >>> bar.close()
    >>> "sweep" in out.getvalue() and "2/3" in out.getvalue()
    True
    """

    def __init__(
        self, total: int, *, desc: str, unit: str, file: IO[str], delay: float = 1.0, mininterval: float = 0.2
    ) -> None:
        from tqdm import tqdm

        self.bar = tqdm(
            total=total, desc=desc, unit=unit, file=file, delay=delay, mininterval=mininterval, leave=False
        )

    def update(self, done: int) -> None:
        """Counts ``done`` more items as finished."""
        self.bar.update(done)

    def close(self) -> None:
        """Removes the bar."""
        self.bar.close()
