"""The papers' error norms and the experimental order of convergence (computed by the core)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow import _core

__all__ = ["eoc", "nodal_error_norm", "scalar_error_norm"]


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
