"""The stopping rule of a segmentation: the region has stopped moving."""

from __future__ import annotations

import numpy as np

from curveflow.segmentation.frame import FloatArray, successors
from curveflow.solution import StepInfo


class StationaryStop:
    """A per-step ``callback`` of :func:`curveflow.evolve` that stops a run once its region
    has stopped moving.

    Time is cut into blocks of ``window / 2`` (and an even number of steps); at the end of
    every block each node's position is averaged over the block's steps, and the measure, in
    pixels per unit time, is the largest normal move between the last two blocks' averages:
    ``max_i |(r̄_i,new − r̄_i,old) · N_i| / (t̄_new − t̄_old)``, ``N_i`` the unit normal of the
    newest polygon at node ``i`` (from its two neighbours), ``t̄`` the blocks' mean times. So
    it looks at the last ``window`` time units. The normal part only: the tangential part is
    the redistribution sliding nodes along the curve, which does not move the region. The
    averages make a boundary that only flickers about its place count as still: a node
    stepping to and fro across an edge every other step, as the explicit force makes it where
    the image is steep, cancels over an even number of steps; the
    largest value makes every part of the boundary count: a finger growing into a narrow gap
    while the rest is still moves the region, where the area or the centroid would hardly
    change (a 126-pixel sliver of the horse is 0.06 pixels of area per unit length). The run
    stops once the measure is below ``tol``, which takes at least ``window`` time units. The
    cost is one pass over the nodes a step. A region's curves are told apart by
    ``StepInfo.curve_nodes`` (each node's neighbours are those of its own curve); when the
    curves change (a merge, a split, a curve vanishing) the blocks start afresh.

    ``stopped`` says whether it stopped the run; ``rate`` is the last measure (``inf`` before
    two blocks are complete).
    """

    def __init__(self, *, window: float, tol: float) -> None:
        self.window, self.tol = window, tol
        self.rate = float("inf")
        self.stopped = False
        self._previous: tuple[float, FloatArray, FloatArray] | None = None
        self._block_start: float | None = None
        self._sums: tuple[float, FloatArray, FloatArray] | None = None
        self._steps = 0
        self._nodes: tuple[int, ...] = ()
        self._after = self._before = np.zeros(0, dtype=np.intp)

    def __call__(self, info: StepInfo) -> bool:
        x, y, time = info.x, info.y, info.time
        nodes = info.curve_nodes if info.curve_nodes is not None else (len(x),)
        if not len(x):
            return False
        if self._sums is None or nodes != self._nodes:
            self._previous, self._block_start, self._nodes = None, time, nodes
            self._sums, self._steps = (0.0, np.zeros_like(x), np.zeros_like(y)), 0
            self._after = successors(nodes)
            self._before = np.empty_like(self._after)
            self._before[self._after] = np.arange(len(x))
        t_sum, x_sum, y_sum = self._sums
        x_sum += x
        y_sum += y
        self._sums = (t_sum + time, x_sum, y_sum)
        self._steps += 1
        assert self._block_start is not None
        if time - self._block_start < 0.5 * self.window or self._steps % 2:
            return False
        k = self._steps
        block = (self._sums[0] / k, x_sum / k, y_sum / k)
        previous, self._previous = self._previous, block
        self._block_start, self._sums, self._steps = time, (0.0, np.zeros_like(x), np.zeros_like(y)), 0
        if previous is None:
            return False
        tx = x[self._after] - x[self._before]
        ty = y[self._after] - y[self._before]
        chord = np.hypot(tx, ty)
        move = np.abs((block[1] - previous[1]) * ty - (block[2] - previous[2]) * tx) / np.where(
            chord > 0.0, chord, 1.0
        )
        self.rate = float(move.max()) / (block[0] - previous[0])
        self.stopped = self.rate < self.tol
        return self.stopped
