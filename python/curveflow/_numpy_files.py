"""Readers of NumPy ``.npy`` arrays and ``.npz`` archives, checked member by member.

Separate because both curve files and saved runs (:func:`curveflow.io.read_solution`) are
``.npz`` archives and share these checks.
"""

from __future__ import annotations

import contextlib
import math
import zipfile
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt

from curveflow._files import CurveFileError, FloatArray, _only_curve, _pick

_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")
_ARCHIVE_ERRORS = (
    ValueError,
    OSError,
    EOFError,
    RuntimeError,
    NotImplementedError,
    zipfile.BadZipFile,
    zlib.error,
)
"""What NumPy and zipfile raise on a damaged archive or member (RuntimeError: an encrypted one)."""

_DTYPE_KINDS = {
    "b": "booleans",
    "c": "complex numbers",
    "O": "Python objects",
    "S": "bytes",
    "U": "text",
    "V": "records or raw bytes",
    "M": "dates",
    "m": "time differences",
}


def _magic(file: Path) -> bytes:
    with file.open("rb") as fh:
        start = fh.read(6)
    if not start:
        raise CurveFileError("the file is empty")
    return start


def _real(array: Any, what: str) -> FloatArray:
    """``array`` as float64, refusing what is not real numbers (a cast would drop or fail)."""
    if not isinstance(array, np.ndarray):
        raise CurveFileError(f"{what} is not a NumPy array but {type(array).__name__}")
    if array.dtype.kind not in "iuf":
        holds = _DTYPE_KINDS.get(array.dtype.kind, "not numbers")
        raise CurveFileError(f"{what} holds {holds} (dtype {array.dtype}), not real numbers")
    return np.asarray(array, dtype=np.float64)


def _xy_rows(array: Any, what: str) -> FloatArray:
    values = _real(array, what)
    if values.ndim != 2 or values.shape[1] != 2:
        raise CurveFileError(f"expected an (n, 2) array of (x, y) rows, got shape {values.shape} in {what}")
    return values


def _check_header(fh: IO[bytes], size: int, what: str) -> None:
    """Refuses an ``.npy`` header (read from ``fh``, a file of ``size`` bytes) that claims more data
    than the file holds: NumPy allocates what the header claims before it reads, so that a damaged
    or hostile 200-byte file claiming 10¹¹ rows would fail for memory, not as a bad file."""
    try:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):  # 3.0 differs in the text encoding of its names only
            shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            return  # NumPy refuses it when read, before it allocates
    except (ValueError, EOFError):
        return  # likewise: an unreadable header is NumPy's to name
    if dtype.hasobject:
        return  # refused when read (no pickles), before anything is allocated
    claimed = math.prod(shape) * dtype.itemsize
    held = size - fh.tell()
    if claimed > held:
        raise CurveFileError(
            f"{what}: its header claims shape {shape} of {dtype} ({claimed:,} bytes), but only {held:,} "
            "bytes follow it: the file is cut off or damaged; write it again (numpy.save)"
        )


def _read_npy(file: Path) -> FloatArray:
    start = _magic(file)
    if start[:4] in _ZIP_MAGIC:
        raise CurveFileError("this is an .npz archive, not an .npy array: rename it to .npz")
    if start != _NPY_MAGIC:
        raise CurveFileError("not a NumPy .npy file (it does not start with the .npy header)")
    with file.open("rb") as fh:
        _check_header(fh, file.stat().st_size, "the array")
    try:
        array = np.load(file, allow_pickle=False)
    except (ValueError, EOFError) as err:
        raise CurveFileError(f"not a readable NumPy .npy file: {err}") from err
    return _xy_rows(array, "the array")


@contextlib.contextmanager
def _open_npz(file: Path) -> Iterator[np.lib.npyio.NpzFile]:
    if _magic(file)[:4] not in _ZIP_MAGIC:
        raise CurveFileError("not a NumPy .npz archive (it is not a zip file)")
    try:
        archive = np.load(file, allow_pickle=False)
    except _ARCHIVE_ERRORS as err:
        raise CurveFileError(f"not a readable NumPy .npz archive: {err}") from err
    with archive:
        yield archive


def _member(archive: np.lib.npyio.NpzFile, name: str) -> npt.NDArray[Any]:
    """One array of the archive; a member that is not a readable ``.npy`` is named in the error."""
    members = archive.zip
    assert members is not None  # an open archive has its zip file
    stored = f"{name}.npy" if f"{name}.npy" in members.namelist() else name
    info = members.getinfo(stored)
    # What the archive says the member holds; one stored uncompressed holds no more than its bytes.
    size = (
        min(info.file_size, info.compress_size)
        if info.compress_type == zipfile.ZIP_STORED
        else info.file_size
    )
    try:
        with members.open(info) as fh:
            if fh.read(len(_NPY_MAGIC)) == _NPY_MAGIC:
                fh.seek(0)
                _check_header(fh, size, f"member {name!r}")
        value = archive[name]
    except CurveFileError:
        raise
    except _ARCHIVE_ERRORS as err:
        raise CurveFileError(f"member {name!r} cannot be read as a NumPy array: {err}") from err
    if not isinstance(value, np.ndarray):
        raise CurveFileError(f"member {name!r} is not a NumPy array (.npy) but a file of another kind")
    return value


def _read_npz(file: Path, index: int) -> FloatArray:
    with _open_npz(file) as archive:
        keys = list(archive.keys())
        if "x" in keys and "y" in keys:
            x = _real(_member(archive, "x"), "member 'x'")
            y = _real(_member(archive, "y"), "member 'y'")
            if x.shape != y.shape or x.ndim not in (1, 2):
                raise CurveFileError(
                    f"arrays x and y must have one shape, (n,) or (states, n); got {x.shape}, {y.shape}"
                )
            if x.ndim == 2:
                return np.column_stack([_pick(x, index, "saved states"), _pick(y, index, "saved states")])
            _only_curve(index)
            return np.column_stack([x, y])
        if "xy" in keys:
            name = "xy"
        elif len(keys) == 1:
            name = keys[0]
        else:
            raise CurveFileError(f"expected arrays 'x' and 'y' or 'xy', found {', '.join(keys) or 'none'}")
        _only_curve(index)
        return _xy_rows(_member(archive, name), f"member {name!r}")
