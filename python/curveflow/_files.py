"""What the readers and writers of :mod:`curveflow.io` share: :class:`CurveFileError` and small helpers.

One place that the format modules and :mod:`curveflow.io` import, so that no module imports
:mod:`curveflow.io` itself.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow.curve import Curve
from curveflow.errors import InputError

FloatArray = npt.NDArray[np.float64]
PathLike = str | Path


class CurveFileError(InputError):
    """A file cannot be read as a curve: missing, unreadable, malformed, or holding no closed curve."""

    __module__ = "curveflow.io"


_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
"""A decimal number (CSV, SVG); stricter than ``float``, which also takes ``1_000`` and ``٣``."""


def _pick(candidates: Sequence[Any] | npt.NDArray[Any], index: int, what: str) -> Any:
    if not -len(candidates) <= index < len(candidates):
        raise CurveFileError(f"index {index} is out of range ({what}: {len(candidates)})")
    return candidates[index]


def _only_curve(index: int) -> None:
    """Refuses an ``index`` that would pick another curve than the only one of the file.

    Ignoring it would hand back the first curve as if it were the one asked for.
    """
    if index not in (0, -1):
        raise CurveFileError(f"index {index} is out of range: the file holds one curve (use index 0)")


def _without_closing_point(xy: FloatArray) -> FloatArray:
    """``xy`` without a last row that repeats the first: files close their rings so, a Curve must not."""
    if xy.ndim == 2 and len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        return xy[:-1]
    return xy


def _points_to_curve(points: npt.ArrayLike) -> Curve:
    return Curve(_without_closing_point(np.asarray(points, dtype=np.float64)))


@contextlib.contextmanager
def _about(file: Path) -> Iterator[None]:
    """Makes every input problem met while reading ``file`` a :class:`CurveFileError` naming it."""
    try:
        yield
    except CurveFileError as err:
        if str(err).startswith(str(file)):
            raise
        raise CurveFileError(f"{file}: {err}") from err
    except (InputError, OSError) as err:
        raise CurveFileError(f"{file}: {err}") from err


def _existing_file(path: PathLike) -> Path:
    file = Path(path)
    if not file.exists():
        raise CurveFileError(f"{file}: no such file")
    if not file.is_file():
        raise CurveFileError(f"{file}: not a file")
    return file


def _brief(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _num(v: float) -> str:
    return repr(float(v))


def _ring(curve: Curve) -> list[list[float]]:
    return [*curve.xy.tolist(), curve.xy[0].tolist()]


def _polygon(curve: Curve) -> dict[str, Any]:
    return {"type": "Polygon", "coordinates": [_ring(curve)]}
