"""Type stubs of the compiled extension: NumPy conversion and error mapping around the Rust core."""

from collections.abc import Callable
from typing import Any, final

import numpy as np
import numpy.typing as npt

_FloatArray = npt.NDArray[np.float64]

__all__ = [
    "DEFAULT_CONTACT",
    "MAX_NODES",
    "MAX_STEPS",
    "ChanVeseForce",
    "RegionStatistics",
    "check_anisotropy",
    "check_wind",
    "eoc",
    "evolve_curvature",
    "evolve_surface_diffusion",
    "first_crossing",
    "is_counter_clockwise",
    "isoperimetric_ratio",
    "label_polygons",
    "measures",
    "nesting_depths",
    "nodal_error_norm",
    "scalar_error_norm",
    "scheme_names",
    "segment_curvatures",
    "shape",
    "shape_catalog",
    "surface_diffusion_scheme_names",
    "topology_names",
    "validate_curve",
    "winding_numbers",
]

MAX_NODES: int
MAX_STEPS: int
DEFAULT_CONTACT: float

@final
class RegionStatistics:
    def __new__(cls, upright: npt.NDArray[np.float64]) -> RegionStatistics: ...
    def inside(
        self, x: _FloatArray, y: _FloatArray, nodes: list[int] | None = None
    ) -> tuple[float, float]: ...
    def means(
        self, x: _FloatArray, y: _FloatArray, nodes: list[int] | None = None
    ) -> tuple[float, float]: ...

@final
class ChanVeseForce:
    def __new__(
        cls,
        upright: npt.NDArray[np.float64],
        *,
        speed: float,
        lambda1: float,
        lambda2: float,
        polarity: str,
        border: float,
    ) -> ChanVeseForce: ...
    def observe_region(self, x: _FloatArray, y: _FloatArray, nodes: list[int]) -> tuple[float, float]: ...
    @property
    def means(self) -> tuple[float, float] | None: ...
    def __call__(self, x: _FloatArray, y: _FloatArray) -> _FloatArray: ...

def validate_curve(x: _FloatArray, y: _FloatArray) -> None: ...
def check_anisotropy(m: int, strength: float, angle: float, mobility: float | None) -> None: ...
def check_wind(ux: float, uy: float, length_to_breadth: float) -> None: ...
def shape(name: str, n: int, params: list[float]) -> tuple[_FloatArray, _FloatArray]: ...
def shape_catalog() -> list[tuple[str, tuple[list[tuple[str, float]], str]]]: ...
def nodal_error_norm(errors: _FloatArray, lengths: _FloatArray, dt: float) -> float: ...
def scalar_error_norm(errors: _FloatArray, dt: float) -> float: ...
def eoc(coarse: float, fine: float) -> float: ...
def measures(x: _FloatArray, y: _FloatArray) -> tuple[float, float, float]: ...
def is_counter_clockwise(x: _FloatArray, y: _FloatArray) -> bool: ...
def isoperimetric_ratio(lengths: _FloatArray, areas: _FloatArray) -> _FloatArray: ...
def segment_curvatures(x: _FloatArray, y: _FloatArray) -> tuple[_FloatArray, _FloatArray]: ...
def scheme_names() -> list[str]: ...
def topology_names() -> list[str]: ...
def first_crossing(
    curves: list[tuple[_FloatArray, _FloatArray]],
) -> tuple[int, int, int, int, float, float] | None: ...
def nesting_depths(curves: list[tuple[_FloatArray, _FloatArray]]) -> list[int]: ...
def winding_numbers(x: _FloatArray, y: _FloatArray, px: _FloatArray, py_: _FloatArray) -> list[int]: ...
def label_polygons(
    shape: tuple[int, int], row: _FloatArray, col: _FloatArray, nodes: list[int], rings: list[int]
) -> npt.NDArray[np.int32]: ...
def surface_diffusion_scheme_names() -> list[str]: ...
def evolve_curvature(
    curves: list[tuple[_FloatArray, _FloatArray]],
    *,
    region: bool,
    topology: tuple[str, float],
    threads: int,
    eps: float,
    force: object,
    alpha: _FloatArray | None,
    weights: tuple[float, float, float, float] | None,
    scheme: str,
    dt: float | None,
    rtol: float,
    atol: float,
    t_end: float,
    save_every: int,
    save_at: list[float],
    tol: float,
    max_iter: int,
    initial_guess: str,
    condition: str,
    crossing: str,
    callback: Callable[[int, float, _FloatArray, _FloatArray, _FloatArray, int, list[int]], object] | None,
    saved: Callable[[tuple[Any, ...], tuple[int, ...], dict[str, Any]], object] | None,
    resume: tuple[int, dict[str, Any]] | None,
    weight: object = None,
    anisotropy: tuple[int, float, float, float | None] | None = None,
    anisotropy_function: Callable[[_FloatArray, _FloatArray, _FloatArray, _FloatArray, float], object]
    | None = None,
    power: float = 1.0,
    stationary: tuple[float, float] | None = None,
    max_speed: float | None = None,
) -> dict[str, Any]: ...
def evolve_surface_diffusion(
    curves: list[tuple[_FloatArray, _FloatArray]],
    *,
    region: bool,
    threads: int,
    scheme: str,
    weights: tuple[float, float, float, float] | None,
    gauss_seidel: tuple[float, int] | None,
    dt: float | None,
    rtol: float,
    atol: float,
    t_end: float,
    save_every: int,
    save_at: list[float],
    callback: Callable[[int, float, _FloatArray, _FloatArray, _FloatArray, int, list[int]], object] | None,
    saved: Callable[[tuple[Any, ...], tuple[int, ...], dict[str, Any]], object] | None,
    resume: tuple[int, dict[str, Any]] | None,
    stationary: tuple[float, float] | None = None,
) -> dict[str, Any]: ...
