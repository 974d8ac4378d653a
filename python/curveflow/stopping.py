"""The stopping rule "the region has stopped moving", as a run's setting."""

from __future__ import annotations

from dataclasses import dataclass

from curveflow._checks import positive
from curveflow.errors import InvalidParameterError


@dataclass(frozen=True)
class StationaryStop:
    """Stop a run (``stop_reason`` ``"stationary"``) once its curves have stopped moving:
    ``cf.evolve(..., stationary=StationaryStop(window=10, tol=0.01))``, or the pair
    ``(window, tol)``. :func:`curveflow.segment` stops its runs by it.

    A description, not a callback: the core evaluates it after every accepted step of the
    time loop, for one curve and for a region alike, at no cost worth measuring (a Python
    callback cost about 40 µs a step). Time is cut into blocks of ``window / 2`` (and an even
    number of steps); at the end of every block each node's position is averaged over the
    block's steps, and the measure, in lengths per unit time, is the largest normal move
    between the last two blocks' averages: ``max_i |(r̄_i,new − r̄_i,old) · N_i| / (t̄_new −
    t̄_old)``, ``N_i`` the unit normal of the newest polygon at node ``i``. The run stops once
    it is below ``tol``, which takes at least ``window`` time units. The normal part only,
    since the redistribution slides nodes along the curve without moving the region; the
    averages, since a node flickering to and fro every other step (an explicit force on a
    steep edge) cancels over an even number of steps; the largest value, since a finger
    entering a narrow gap moves the region where its area hardly changes. A region's curves
    are told apart by their node counts: a merge, a split or a vanished curve starts the
    blocks afresh, and so does a continued run (``resume=``). docs/segmentation.md, "When a
    run stops", has the measurements.
    """

    window: float
    """Time the measure looks back over (two blocks of ``window / 2``), > 0."""
    tol: float
    """Largest normal speed of curves that have stopped, in lengths per unit time, > 0."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "window", positive("window", self.window))
        object.__setattr__(self, "tol", positive("tol", self.tol))

    @classmethod
    def of(cls, rule: StationaryStop | tuple[float, float]) -> StationaryStop:
        """``rule``, or the rule of a ``(window, tol)`` pair."""
        if isinstance(rule, StationaryStop):
            return rule
        if not isinstance(rule, (tuple, list)) or len(rule) != 2:
            raise InvalidParameterError(
                f"stationary = {rule!r}: give a StationaryStop(window=..., tol=...) or a (window, tol) pair"
            )
        return cls(window=rule[0], tol=rule[1])
