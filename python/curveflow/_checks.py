"""Numbers and counts checked where they enter the API, so that a wrong type or size gets an
``InvalidParameterError`` naming the argument instead of a TypeError or OverflowError from the
conversion to the core (or an allocation that aborts the process)."""

from __future__ import annotations

import math
import numbers
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow.errors import CurveflowError, InvalidParameterError

MAX_NODES: int = _core.MAX_NODES
"""Most nodes a curve may have (``Curve::MAX_NODES`` of the core)."""


def real(name: str, value: Any) -> float:
    """``value`` as a float; booleans, strings and complex numbers are refused (``float`` would
    take ``True`` as 1, parse ``"1e3"``, and drop an imaginary part with only a warning)."""
    reason = "it must be a real number"
    if not isinstance(value, (bool, np.bool_, str, bytes, complex, np.complexfloating)):
        try:
            return float(value)
        except OverflowError:
            reason = "it is too large for a float"
        except (TypeError, ValueError):
            pass
    raise InvalidParameterError(f"{name} = {value!r} is not allowed: {reason}")


def finite(name: str, value: Any) -> float:
    """A finite float of any sign."""
    try:
        v = real(name, value)
    except InvalidParameterError:
        v = math.nan
    if not math.isfinite(v):
        raise InvalidParameterError(f"{name} = {value!r} is not allowed: it must be a finite number")
    return v


def positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """A finite float, > 0 (or >= 0); one message for a wrong type and a wrong value."""
    try:
        v = real(name, value)
    except InvalidParameterError:
        v = math.nan
    if not (math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidParameterError(f"{name} = {value!r} is not allowed: it must be a finite number {bound}")
    return v


INT64_MAX = 2**63 - 1
"""Largest count the core's 64-bit counters take (steps to save, iterations)."""


def _integral(value: Any) -> int | None:
    """``value`` as an int if it is one (not a bool) or an integral float, else ``None``."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (numbers.Integral, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        return int(value)
    return None


def count(name: str, value: Any, *, minimum: int = 1, maximum: int = INT64_MAX) -> int:
    """An integer in ``[minimum, maximum]``. Integral floats such as ``1e3`` are taken; ``True``
    is refused although it is an ``int``: a flag passed for a count is a mistake, not the count 1."""
    n = _integral(value)
    if n is None or not minimum <= n <= maximum:
        unbounded = maximum == INT64_MAX and (n is None or n < minimum)
        allowed = f">= {minimum}" if unbounded else f"from {minimum} to {maximum}"
        raise InvalidParameterError(f"{name} = {value!r} is not allowed: it must be an integer {allowed}")
    return n


def nodes(name: str, value: Any) -> int:
    """A node count: 4 to :data:`MAX_NODES`."""
    return count(name, value, minimum=4, maximum=MAX_NODES)


def real_array(
    name: str, value: Any, error: type[CurveflowError] = InvalidParameterError
) -> npt.NDArray[np.float64]:
    """``value`` as a contiguous float64 array; text, objects, ragged lists and complex values
    are refused with ``error`` (NumPy would raise a bare ValueError, or drop an imaginary part)."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as e:
        raise error(f"{name} must be an array of real numbers: {e}") from None
    if array.dtype.kind not in "iuf":
        raise error(f"{name} must be an array of real numbers, got an array of dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)


_Array = TypeVar("_Array", bound="np.ndarray[Any, Any]")


def read_only(array: _Array) -> _Array:
    """``array`` made read-only, seen through a read-only view: NumPy lets an array that owns its
    data be made writeable again (``setflags(write=True)``), but not a view of a read-only array.

    What :class:`Curve`, :class:`~curveflow.Solution`, the fields and the tangential velocity
    keep is such a view, so that a value object cannot change once made.
    """
    array.setflags(write=False)
    view = array.view()
    view.setflags(write=False)
    return view


def value_hash(*arrays: npt.NDArray[Any]) -> int:
    """The hash of arrays that a value object compares with ``np.array_equal``: ``+ 0.0`` turns
    −0.0 into 0.0, which ``==`` already takes for the same number."""
    return hash(tuple((a + 0.0).tobytes() for a in arrays))


def refuse_masked(name: str, value: Any, error: type[CurveflowError], *, item: str | None = None) -> None:
    """Refuses a masked array with masked entries, as a force returning one is refused: NumPy's
    conversions read through the mask and would take the hidden values as data. A masked array
    with nothing masked is its plain values (``np.ma`` functions often return one). ``item``
    names the rows (``"node"``) to say where the first masked value is."""
    if np.ma.is_masked(value):
        mask = np.ma.getmaskarray(value)
        masked = int(mask.sum())
        where = ""
        if item is not None and mask.ndim >= 1:
            first = int(np.flatnonzero(mask.reshape(len(mask), -1).any(axis=1))[0])
            where = f", the first at {item} {first}"
        raise error(
            f"{name} is a masked array with {masked} masked value{'s' if masked > 1 else ''}{where}: "
            "masked values are missing, not data; drop them (np.ma.compress_rows for nodes) or fill "
            "them (.filled(value))"
        )
