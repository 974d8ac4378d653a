"""curveflow: evolve closed plane curves by geometric flows.

Lagrangian (flowing-finite-volume) schemes with tangential redistribution of grid points,
a Rust core and a NumPy front end.

>>> import curveflow as cf
>>> sol = cf.evolve(cf.shapes.circle(64), cf.CurvatureFlow(eps=1.0, force=1.0), dt=1e-3, t_end=0.01)
>>> sol.stop_reason
<StopReason.T_END: 't_end'>
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from curveflow import diagnostics, io, plot, segmentation, shapes, store
from curveflow.anisotropy import Anisotropy, AnisotropyFunction
from curveflow.curve import Curve
from curveflow.errors import (
    BreakdownError,
    ConvergenceError,
    CurveflowError,
    DegenerateGridWarning,
    FieldError,
    ForceError,
    ImageError,
    InputError,
    InvalidCurveError,
    InvalidParameterError,
    InvalidRegionError,
    NodesCrossedError,
    OutOfMemoryError,
    OutputError,
    RunInterrupted,
    StabilityConditionError,
)
from curveflow.evolve import SCHEMES, SURFACE_DIFFUSION_SCHEMES, TOPOLOGIES, evolve
from curveflow.fields import ScalarField, VectorField
from curveflow.flows import CurvatureFlow, SurfaceDiffusion
from curveflow.forces import ForceLaw, ForceSum, WindSpread
from curveflow.io import CurveFileError, read_curve
from curveflow.redistribution import Redistribution, TangentialVelocity
from curveflow.region import Region
from curveflow.region_solution import RegionEvent, RegionSolution
from curveflow.segmentation import Segmentation, segment
from curveflow.solution import Solution, Stats, StepInfo, StopReason
from curveflow.stopping import StationaryStop
from curveflow.store import StoreError
from curveflow.sweeps import sweep

try:
    __version__ = version("curveflow")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0"

__all__ = [
    "SCHEMES",
    "SURFACE_DIFFUSION_SCHEMES",
    "TOPOLOGIES",
    "Anisotropy",
    "AnisotropyFunction",
    "BreakdownError",
    "ConvergenceError",
    "CurvatureFlow",
    "Curve",
    "CurveFileError",
    "CurveflowError",
    "DegenerateGridWarning",
    "FieldError",
    "ForceError",
    "ForceLaw",
    "ForceSum",
    "ImageError",
    "InputError",
    "InvalidCurveError",
    "InvalidParameterError",
    "InvalidRegionError",
    "NodesCrossedError",
    "OutOfMemoryError",
    "OutputError",
    "Redistribution",
    "Region",
    "RegionEvent",
    "RegionSolution",
    "RunInterrupted",
    "ScalarField",
    "Segmentation",
    "Solution",
    "StabilityConditionError",
    "StationaryStop",
    "Stats",
    "StepInfo",
    "StopReason",
    "StoreError",
    "SurfaceDiffusion",
    "TangentialVelocity",
    "VectorField",
    "WindSpread",
    "__version__",
    "diagnostics",
    "evolve",
    "io",
    "plot",
    "read_curve",
    "segment",
    "segmentation",
    "shapes",
    "store",
    "sweep",
]
