"""The papers' error norms and the experimental order of convergence (computed by the core), and
the Hausdorff distance of two polygons."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow import _core

__all__ = ["eoc", "hausdorff", "nodal_error_norm", "scalar_error_norm"]


def nodal_error_norm(errors: npt.ArrayLike, lengths: npt.ArrayLike, dt: float) -> float:
    """``sqrt(Σ_m Δt Σ_i e_i² (h_i + h_{i+1})/2)``, the norm of (4.5), (4.12) and (4.13).

    ``errors`` and ``lengths`` have shape ``(M, n)``: one row per time level m = 1..M, the
    lengths being those of the step's last linear system (``StepInfo.system_lengths``).

    >>> nodal_error_norm([[1.0, 1.0, 1.0, 1.0]], [[0.5, 0.5, 0.5, 0.5]], 0.25)  # sqrt(0.25 · 4 · 0.5)
    0.7071067811865476
    """
    e = np.ascontiguousarray(errors, dtype=np.float64)
    h = np.ascontiguousarray(lengths, dtype=np.float64)
    return float(_core.nodal_error_norm(np.atleast_2d(e), np.atleast_2d(h), float(dt)))


def scalar_error_norm(errors: npt.ArrayLike, dt: float) -> float:
    """``sqrt(Σ_m e_m² Δt)``, the norm of (4.6).

    >>> scalar_error_norm([3.0, 4.0], 1.0)
    5.0
    """
    return float(_core.scalar_error_norm(np.ascontiguousarray(errors, dtype=np.float64), float(dt)))


def eoc(coarse: float, fine: float) -> float:
    """Experimental order of convergence (4.9), ``log2(coarse / fine)``.

    >>> eoc(4e-3, 1e-3)
    2.0
    """
    return float(_core.eoc(float(coarse), float(fine)))


def hausdorff(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """The symmetric Hausdorff distance between two closed polygons given by their nodes,
    measured from each polygon's nodes to the other polygon's segments (exact for polygons
    whose farthest points are nodes, as they are for the convex and star-shaped curves of
    the papers; within the node spacing otherwise).

    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> round(hausdorff(square, [[0, 0], [2, 0], [2, 2], [0, 2]]), 12)
    1.414213562373
    """
    p, q = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return max(_one_sided(p, q), _one_sided(q, p))


def _one_sided(points: npt.NDArray[np.float64], polygon: npt.NDArray[np.float64]) -> float:
    start, end = polygon, np.roll(polygon, -1, axis=0)
    edge = end - start
    length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), np.finfo(float).tiny)
    worst = 0.0
    # Blocks of points keep the points × segments temporaries at a few MB for any size.
    step = max(1, 2**18 // len(polygon))
    for k in range(0, len(points), step):
        block = points[k : k + step, None, :]
        s = np.clip(np.einsum("pij,ij->pi", block - start, edge) / length2, 0.0, 1.0)
        nearest = start + s[..., None] * edge
        distance = np.sqrt(np.min(np.sum((block - nearest) ** 2, axis=-1), axis=1))
        worst = max(worst, float(distance.max()))
    return worst
