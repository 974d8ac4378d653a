"""Curves in and out of files, and the results of a run.

Read a curve with :func:`read_curve`, which picks the format from the file's extension:

========  =============================  =======================================================
format    extensions                     content
========  =============================  =======================================================
csv       ``.csv``                       ``x, y`` per line (comma or whitespace), optional header
                                         (a first line not starting with a number)
txt       ``.txt`` ``.dat`` ``.xy``      the same
json      ``.json``                      ``{"x": [...], "y": [...]}`` or ``[[x, y], ...]``
geojson   ``.geojson``                   a Polygon (its exterior ring) or a closed LineString,
                                         bare or in a Feature / FeatureCollection
svg       ``.svg``                       the first closed path or shape (``index`` picks another)
npy       ``.npy``                       an ``(n, 2)`` array
npz       ``.npz``                       arrays ``x`` and ``y`` (or ``xy``); a saved run's states
image     ``.png`` ``.jpg`` ``.tif`` …   the longest closed contour at ``level``
========  =============================  =======================================================

A closing point that repeats the first node is dropped; nothing else is changed, so writing
a curve with :func:`write_curve` and reading it back gives the same nodes, bit for bit. SVG
has its y axis pointing down: y is negated on the way in and out, so pictures stay upright.

A run's results go out with :func:`write_solution` (``.npz``, ``.csv``, ``.geojson``,
``.svg``, ``.nc``), also reached as ``Solution.write``. JSON has no NaN or infinity: the JSON
and GeoJSON writers put ``null`` there (a figure-eight's isoperimetric ratio is infinite);
CSV writes ``inf`` and ``nan``, netCDF stores them as they are.

Bad files raise :class:`CurveFileError` (an :class:`~curveflow.InputError`) naming the file
and, where there is one, the line; a missing optional library raises
:class:`MissingDependencyError` naming the extra to install.

>>> import tempfile, pathlib, curveflow as cf
>>> from curveflow.io import read_curve, write_curve
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> c = cf.shapes.ellipse(40)
>>> write_curve(c, folder / "ellipse.csv")
PosixPath('...ellipse.csv')
>>> read_curve(folder / "ellipse.csv") == c
True
"""

from __future__ import annotations

import cmath
import contextlib
import json
import math
import re
import warnings
import xml.etree.ElementTree as ET
import zipfile
import zlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from curveflow._checks import INT64_MAX, count, finite, nodes
from curveflow._optional import MissingDependencyError, require
from curveflow.curve import Curve
from curveflow.errors import InputError, InvalidCurveError, InvalidParameterError

if TYPE_CHECKING:
    import xarray

    from curveflow.solution import Solution

__all__ = [
    "CURVE_FORMATS",
    "READ_OPTIONS",
    "SOLUTION_FORMATS",
    "CurveFileError",
    "MissingDependencyError",
    "curve_format",
    "curve_from_image",
    "curve_from_shapely",
    "curve_to_shapely",
    "read_curve",
    "read_solution",
    "solution_to_xarray",
    "write_curve",
    "write_solution",
]

FloatArray = npt.NDArray[np.float64]
PathLike = str | Path


class CurveFileError(InputError):
    """A file cannot be read as a curve: missing, unreadable, malformed, or holding no closed curve."""


CURVE_FORMATS: dict[str, tuple[str, ...]] = {
    "csv": (".csv",),
    "txt": (".txt", ".dat", ".xy"),
    "json": (".json",),
    "geojson": (".geojson",),
    "svg": (".svg",),
    "npy": (".npy",),
    "npz": (".npz",),
    "image": (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp"),
}
"""Curve file formats and their extensions."""

READ_OPTIONS: dict[str, dict[str, int | float | None]] = {
    "csv": {},
    "txt": {},
    "json": {"index": 0},
    "geojson": {"index": 0},
    "svg": {"index": 0, "n": None},
    "npy": {},
    "npz": {"index": 0},
    "image": {"level": 0.5},
}
"""The options :func:`read_curve` accepts for each format, with their defaults.

``index``: which curve of a file holding several (0 the first, −1 the last). ``n`` (SVG):
sample ``n`` nodes equally spaced in arc length; by default a path of straight segments keeps
its vertices and a path with curved segments is sampled with 200 nodes. ``level`` (image):
the contour level, on the grey values of :func:`curve_from_image` (uint8 and uint16 pictures
scaled to [0, 1]).
"""

SOLUTION_FORMATS: dict[str, str] = {
    "npz": ".npz",
    "csv": ".csv",
    "geojson": ".geojson",
    "svg": ".svg",
    "netcdf": ".nc",
}
"""What :func:`write_solution` writes, and the extension of each."""

_SVG_CURVED_NODES = 200


def curve_format(path: PathLike) -> str:
    """The curve format of ``path``, from its extension.

    >>> curve_format("data/blob.PNG"), curve_format("c.geojson")
    ('image', 'geojson')
    """
    suffix = Path(path).suffix.lower()
    for name, suffixes in CURVE_FORMATS.items():
        if suffix in suffixes:
            return name
    known = ", ".join(s for suffixes in CURVE_FORMATS.values() for s in suffixes)
    raise CurveFileError(
        f"{path}: cannot tell the format from the extension {suffix!r}; known extensions: {known}"
    )


def _check_format(format: str | None, path: PathLike, table: dict[str, Any]) -> str:
    name = format if format is not None else curve_format(path)
    if name not in table:
        raise InvalidParameterError(f"unknown format {name!r}: choose one of {', '.join(table)}")
    return name


def _check_options(fmt: str, options: dict[str, Any]) -> dict[str, Any]:
    allowed = READ_OPTIONS[fmt]
    for key in options:
        if key not in allowed:
            takes = ", ".join(allowed) if allowed else "no options"
            raise InvalidParameterError(f"option {key!r} does not apply to {fmt} files ({fmt} takes {takes})")
    merged = {**allowed, **options}
    if "index" in merged:
        merged["index"] = count("index", merged["index"], minimum=-INT64_MAX)
    if merged.get("n") is not None:
        merged["n"] = nodes("n", merged["n"])
    if "level" in merged:
        merged["level"] = finite("level", merged["level"])
    return merged


def _pick(candidates: Sequence[Any] | npt.NDArray[Any], index: int, what: str) -> Any:
    if not -len(candidates) <= index < len(candidates):
        raise CurveFileError(f"index {index} is out of range: there are {len(candidates)} {what}")
    return candidates[index]


def _only_curve(index: int) -> None:
    """Refuses an ``index`` that would pick another curve than the only one of the file.

    Ignoring it would hand back the first curve as if it were the one asked for.
    """
    if index not in (0, -1):
        raise CurveFileError(f"index {index} is out of range: the file holds one curve (use index 0)")


def _points_to_curve(points: npt.ArrayLike) -> Curve:
    xy = np.asarray(points, dtype=np.float64)
    if xy.ndim == 2 and len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    return Curve(xy)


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


def read_curve(path: PathLike, *, format: str | None = None, **options: Any) -> Curve:
    """Reads a closed curve from ``path``; the format comes from the extension unless given.

    ``options`` are those of :data:`READ_OPTIONS` for the format (``index``, ``n``, ``level``).

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "square.txt"
    >>> _ = p.write_text("x y\\n0 0\\n1 0\\n1 1\\n0 1\\n0 0\\n")
    >>> read_curve(p).xy.tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> _ = p.write_text("0 0\\n1 zero\\n")
    >>> read_curve(p)
    Traceback (most recent call last):
    ...
    curveflow.io.CurveFileError: ...square.txt, line 2: 'zero' is not a number (expected x and y, ...)
    """
    fmt = _check_format(format, path, READ_OPTIONS)
    opts = _check_options(fmt, options)
    file = _existing_file(path)
    with _about(file):
        if fmt in ("csv", "txt"):
            return _points_to_curve(_parse_table(_read_text(file), str(file)))
        if fmt == "json":
            return _points_to_curve(_parse_json(_read_text(file), opts["index"]))
        if fmt == "geojson":
            return _points_to_curve(_geojson_points(_load_json(_read_text(file)), opts["index"]))
        if fmt == "svg":
            return _read_svg(file, opts["index"], opts["n"])
        if fmt == "npy":
            return _points_to_curve(_read_npy(file))
        if fmt == "npz":
            return _points_to_curve(_read_npz(file, opts["index"]))
        return curve_from_image(_read_image(file), level=float(opts["level"]))


def _read_text(file: Path) -> str:
    """The file's text; ``utf-8-sig`` drops the byte-order mark that Excel and Notepad write."""
    try:
        return file.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as err:
        raise CurveFileError(f"{file}: not a UTF-8 text file ({err.reason} at byte {err.start})") from err


_SPLIT = re.compile(r"\s*[,;]\s*|\s+")
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
"""A decimal number (CSV, SVG); stricter than ``float``, which also takes ``1_000`` and ``٣``."""
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)
_NUMBER_START = re.compile(r"[+-]?\.?[0-9]")


def _looks_numeric(field: str) -> bool:
    """Whether a field starts as a number does: such a first line is data, never a header."""
    return bool(_NUMBER_START.match(field) or _NON_FINITE.fullmatch(field))


def _is_header(fields: list[str]) -> bool:
    """A first line is a header when it does not start with a number and holds a word.

    Guessing from any non-numeric field would drop a first node written ``5 5 # start`` or
    ``0,,0`` without a word; these are data, and get the same error as on any other line.
    """
    return not _looks_numeric(fields[0]) and any(f and not _looks_numeric(f) for f in fields)


def _table_row(fields: list[str], stripped: str, where: str, hint: str) -> tuple[float, float]:
    values: list[float] = []
    for field in fields:
        if _DECIMAL.fullmatch(field) or _NON_FINITE.fullmatch(field):
            values.append(float(field))
            continue
        if not field:
            problem = "an empty field"
        elif field.startswith("#"):
            problem = "a comment after the numbers (comments go on a line of their own)"
        else:
            problem = f"{field!r} is not a number"
        raise CurveFileError(
            f"{where}: {problem} (expected x and y, comma or whitespace separated; got {stripped!r}{hint})"
        )
    if len(values) != 2:
        raise CurveFileError(f"{where}: expected two numbers x and y, got {len(values)} in {stripped!r}")
    if not all(math.isfinite(v) for v in values):
        raise CurveFileError(f"{where}: coordinates must be finite, got {stripped!r}")
    return values[0], values[1]


def _parse_table(text: str, where: str) -> FloatArray:
    rows: list[tuple[float, float]] = []
    first = True
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    for lineno, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = _SPLIT.split(stripped)
        is_first, first = first, False
        if is_first and _is_header(fields):
            continue
        hint = "; a first line that starts with a number is data, not a header" if is_first else ""
        rows.append(_table_row(fields, stripped, f"{where}, line {lineno}", hint))
    if not rows:
        raise CurveFileError(f"{where}: no data lines (expected one 'x y' pair per line)")
    return np.array(rows, dtype=np.float64)


def _load_json(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise CurveFileError(f"line {err.lineno}, column {err.colno}: invalid JSON: {err.msg}") from err
    except RecursionError:
        raise CurveFileError("invalid JSON: arrays or objects are nested too deeply") from None
    except ValueError as err:  # an integer of more digits than Python converts
        raise CurveFileError(f"invalid JSON: {err}") from err


def _brief(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_LARGEST_INTEGER = int(np.finfo(np.float64).max)
"""Integers beyond it overflow ``float``; JSON allows them, a coordinate cannot be one."""


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CurveFileError(f"{what} is {_brief(value)}: expected a finite number")
    if isinstance(value, int) and abs(value) > _LARGEST_INTEGER:
        digits = int(value.bit_length() * math.log10(2))
        raise CurveFileError(f"{what} is an integer of about {digits} digits: too large for a coordinate")
    number = float(value)
    if not math.isfinite(number):
        raise CurveFileError(f"{what} is {_brief(value)}: expected a finite number")
    return number


def _pairs(items: Any, what: str, *, extra: bool = False) -> FloatArray:
    """``[[x, y], ...]`` as an array; ``extra`` lets positions carry more (a GeoJSON altitude)."""
    if not isinstance(items, list):
        raise CurveFileError(f"{what} must be a list of [x, y] pairs, got {type(items).__name__}")
    out = np.empty((len(items), 2))
    for i, item in enumerate(items):
        if not isinstance(item, list) or len(item) < 2 or (len(item) > 2 and not extra):
            raise CurveFileError(f"{what}, point {i} is {_brief(item)}: expected [x, y]")
        out[i] = (_number(item[0], f"{what}, point {i}, x"), _number(item[1], f"{what}, point {i}, y"))
    return out


def _parse_json(text: str, index: int) -> FloatArray:
    data = _load_json(text)
    if isinstance(data, dict) and "type" in data:
        return _geojson_points(data, index)
    if isinstance(data, dict):
        if "x" not in data or "y" not in data:
            raise CurveFileError(
                f'expected {{"x": [...], "y": [...]}} or [[x, y], ...]; the object has keys {sorted(data)}'
            )
        _only_curve(index)
        xs, ys = data["x"], data["y"]
        if not isinstance(xs, list) or not isinstance(ys, list) or len(xs) != len(ys):
            raise CurveFileError('"x" and "y" must be lists of numbers of equal length')
        return np.column_stack(
            [
                [_number(v, f'"x"[{i}]') for i, v in enumerate(xs)],
                [_number(v, f'"y"[{i}]') for i, v in enumerate(ys)],
            ]
        ).reshape(-1, 2)
    if isinstance(data, list):
        _only_curve(index)
        return _pairs(data, "the list")
    raise CurveFileError(f'expected {{"x": [...], "y": [...]}} or [[x, y], ...], got {type(data).__name__}')


def _member_list(obj: dict[str, Any], key: str, where: str) -> list[Any]:
    """``obj[key]``, which GeoJSON says is an array; anything else is a malformed file."""
    value = obj.get(key)
    if not isinstance(value, list):
        got = "nothing" if key not in obj else type(value).__name__
        at = f"{where}: " if where else ""
        raise CurveFileError(f'{at}the {obj["type"]}\'s "{key}" must be a list, got {got}')
    return value


def _geojson_geometries(obj: Any, where: str, found: list[str]) -> Iterator[tuple[str, Any]]:
    """Every candidate ring, as (what it is, its positions), in document order.

    ``where`` is the object's place in the document (``features[2].geometry``), for messages;
    ``found`` collects what was seen that is not a curve, for the message when nothing is.
    """
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        found.append("something without a GeoJSON type")
        return
    kind = obj["type"]
    at = f"{where}." if where else ""
    if kind == "FeatureCollection":
        for i, feature in enumerate(_member_list(obj, "features", where)):
            yield from _geojson_geometries(feature, f"{at}features[{i}]", found)
    elif kind == "Feature":
        if obj.get("geometry") is None:
            found.append("a Feature without geometry")
        else:
            yield from _geojson_geometries(obj["geometry"], f"{at}geometry", found)
    elif kind == "GeometryCollection":
        for i, geometry in enumerate(_member_list(obj, "geometries", where)):
            yield from _geojson_geometries(geometry, f"{at}geometries[{i}]", found)
    elif kind == "Polygon":
        rings = _member_list(obj, "coordinates", where)
        if rings:
            yield f"{at}coordinates[0] (a Polygon's exterior ring)", rings[0]
        else:
            found.append("an empty Polygon")
    elif kind == "MultiPolygon":
        polygons = _member_list(obj, "coordinates", where)
        for i, polygon in enumerate(polygons):
            if not isinstance(polygon, list):
                raise CurveFileError(
                    f"{at}coordinates[{i}]: a MultiPolygon's polygons must be lists of rings, "
                    f"got {type(polygon).__name__}"
                )
            if polygon:
                yield f"{at}coordinates[{i}][0] (a MultiPolygon's exterior ring)", polygon[0]
        if not any(polygons):
            found.append("an empty MultiPolygon")
    elif kind == "LineString":
        coords = _member_list(obj, "coordinates", where)
        if len(coords) > 3 and coords[0] == coords[-1]:
            yield f"{at}coordinates (a closed LineString)", coords
        else:
            found.append("a LineString that is not closed")
    else:
        found.append(f"a {kind}")


def _geojson_points(data: Any, index: int) -> FloatArray:
    found: list[str] = []
    try:
        candidates = list(_geojson_geometries(data, "", found))
    except RecursionError:
        raise CurveFileError("collections are nested too deeply") from None
    if not candidates:
        seen = f" (found {', '.join(dict.fromkeys(found))})" if found else ""
        raise CurveFileError(
            f"no Polygon or closed LineString{seen}: a curve is a Polygon's exterior ring or a LineString "
            "whose last position repeats its first"
        )
    what, coords = _pick(candidates, index, "polygons and closed line strings")
    return _pairs(coords, what, extra=True)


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


def _read_npy(file: Path) -> FloatArray:
    start = _magic(file)
    if start[:4] in _ZIP_MAGIC:
        raise CurveFileError("this is an .npz archive, not an .npy array: rename it to .npz")
    if start != _NPY_MAGIC:
        raise CurveFileError("not a NumPy .npy file (it does not start with the .npy header)")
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
    try:
        value = archive[name]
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


_SVG_SHAPES = ("path", "polygon", "polyline", "line", "rect", "circle", "ellipse")


def _svg_number(text: str, label: str, name: str) -> float:
    """An attribute's number: plain or in ``px`` (the user unit); no other unit is converted."""
    stripped = text.strip()
    number = stripped[:-2].rstrip() if stripped.endswith("px") else stripped
    if not _DECIMAL.fullmatch(number):
        raise CurveFileError(
            f"{label}: {name}={text!r} is not a number (lengths in units other than px are not supported)"
        )
    value = float(number)
    if not math.isfinite(value):
        raise CurveFileError(f"{label}: {name}={text!r} is not finite")
    return value


def _svg_attribute(element: ET.Element, name: str, label: str, *, size: bool = False) -> float | None:
    """The attribute as a number (``None`` when absent); a ``size`` must not be negative."""
    text = element.get(name)
    if text is None:
        return None
    value = _svg_number(text, label, name)
    if size and value < 0:
        raise CurveFileError(f"{label}: {name}={text!r} is negative (SVG forbids a negative {name})")
    return value


def _svg_points(element: ET.Element, label: str) -> list[tuple[float, float]]:
    text = element.get("points", "")
    if re.fullmatch(r"[\s,]*", _DECIMAL.sub(" ", text)) is None:
        raise CurveFileError(f"{label}: points={_brief(text)} is malformed (expected numbers x,y x,y ...)")
    values = [float(m) for m in _DECIMAL.findall(text)]
    if len(values) % 2:
        raise CurveFileError(f"{label}: points has an odd count of numbers ({len(values)})")
    if not all(math.isfinite(v) for v in values):
        raise CurveFileError(f"{label}: points has a number too large to be finite")
    return list(zip(values[::2], values[1::2], strict=True))


def _svg_d(element: ET.Element, tag: str, label: str, svg_to_paths: Any) -> str:
    """The path data of a shape element; ``""`` for one that SVG does not draw (zero size)."""
    if tag == "path":
        return element.get("d", "")
    if tag in ("polygon", "polyline"):
        points = _svg_points(element, label)
        if not points:
            return ""
        d = "M " + " L ".join(f"{_num(x)},{_num(y)}" for x, y in points)
        return d + " Z" if tag == "polygon" else d

    def number(name: str, *, size: bool = False) -> float:
        return _svg_attribute(element, name, label, size=size) or 0.0

    if tag == "line":
        return f"M {_num(number('x1'))},{_num(number('y1'))} L {_num(number('x2'))},{_num(number('y2'))}"
    if tag == "circle":
        r = number("r", size=True)
        return str(svg_to_paths.ellipse2pathd({"cx": number("cx"), "cy": number("cy"), "r": r})) if r else ""
    rx = _svg_attribute(element, "rx", label, size=True)
    ry = _svg_attribute(element, "ry", label, size=True)
    rx, ry = (ry if rx is None else rx), (rx if ry is None else ry)  # SVG 2: one gives both
    if tag == "ellipse":
        if not rx or not ry:
            return ""
        return str(svg_to_paths.ellipse2pathd({"cx": number("cx"), "cy": number("cy"), "rx": rx, "ry": ry}))
    width, height = number("width", size=True), number("height", size=True)
    if not width or not height:
        return ""
    rect = {"x": number("x"), "y": number("y"), "width": width, "height": height}
    if rx or ry:
        rect |= {"rx": rx or 0.0, "ry": ry or 0.0}
    return str(svg_to_paths.rect2pathd(rect))


def _svg_paths(file: Path, svgpathtools: Any) -> list[Any]:
    """The paths of the drawing's shape elements, in document order, each checked on its own."""
    try:
        root = ET.parse(file).getroot()
    except ET.ParseError as err:
        raise CurveFileError(f"cannot parse the SVG: {err}") from err
    counts = dict.fromkeys(_SVG_SHAPES, 0)
    paths = []
    for element in root.iter():
        tag = element.tag.rpartition("}")[2] if isinstance(element.tag, str) else ""
        if tag not in counts:
            continue
        counts[tag] += 1
        name = element.get("id")
        label = f'<{tag} id="{name}">' if name else f"<{tag}> number {counts[tag]}"
        d = _svg_d(element, tag, label, svgpathtools.svg_to_paths)
        try:
            with np.errstate(all="ignore"):  # an arc of infinite radius; refused just below
                path = svgpathtools.parse_path(d)
        except Exception as err:  # the path parser raises many kinds
            raise CurveFileError(
                f"{label}: malformed path data {_brief(d)} (expected SVG path commands and finite numbers; "
                f"{err})"
            ) from err
        coordinates = [
            value
            for seg in path
            for value in (
                (seg.start, seg.end, seg.radius, seg.center)
                if isinstance(seg, svgpathtools.Arc)
                else seg.bpoints()
            )
        ]
        if not all(cmath.isfinite(value) for value in coordinates):
            raise CurveFileError(f"{label}: the path data has a number too large to be finite")
        paths.append(path)
    return paths


def _read_svg(file: Path, index: int, n: int | None) -> Curve:
    svgpathtools = require("svgpathtools", extra="io", purpose="reading SVG")
    paths = _svg_paths(file, svgpathtools)
    closed = [sub for path in paths for sub in path.continuous_subpaths() if len(sub) and sub.isclosed()]
    if not closed:
        raise CurveFileError(
            f"no closed path among its {len(paths)} path(s) and shapes: a curve is a path closed by Z "
            "(or ending at its start), a polygon, a rect, a circle or an ellipse"
        )
    path = _pick(closed, index, "closed paths")
    if all(isinstance(seg, svgpathtools.Line) for seg in path):
        vertices = np.array([seg.start for seg in path if seg.start != seg.end])
        curve = _points_to_curve(np.column_stack([vertices.real, -vertices.imag]))
        return curve if n is None else curve.resample(n)
    points = _ArcLength(path, svgpathtools.Arc).sample(_SVG_CURVED_NODES if n is None else n)
    return _points_to_curve(np.column_stack([points.real, -points.imag]))


class _ArcLength:
    """Positions at given arc lengths along a path of lines, Bézier curves and elliptical arcs.

    svgpathtools inverts the arc length point by point with adaptive quadrature, seconds per
    thousand points. Here every segment is a cubic Bézier (lines and quadratics raised exactly)
    or an arc, evaluated for many parameters at once: a table of Gauss–Legendre lengths over
    ``_PIECES`` pieces of each segment brackets each target, and a safeguarded Newton step on
    the same quadrature finds its parameter to rounding.
    """

    _PIECES = 16
    _CHUNK = 1 << 15
    _NODES, _WEIGHTS = np.polynomial.legendre.leggauss(8)

    def __init__(self, path: Any, arc_type: Any) -> None:
        count = len(path)
        self.bezier = np.zeros((count, 4), dtype=np.complex128)
        self.is_arc = np.zeros(count, dtype=bool)
        self.centre = np.zeros(count, dtype=np.complex128)
        self.radius = np.zeros(count, dtype=np.complex128)
        self.rotation = np.zeros(count, dtype=np.complex128)
        self.theta = np.zeros(count)
        self.delta = np.zeros(count)
        for k, seg in enumerate(path):
            if isinstance(seg, arc_type):
                self.is_arc[k] = True
                self.centre[k], self.radius[k], self.rotation[k] = seg.center, seg.radius, seg.rot_matrix
                self.theta[k], self.delta[k] = math.radians(seg.theta), math.radians(seg.delta)
                continue
            p = seg.bpoints()
            if len(p) == 2:
                p = (p[0], p[0] + (p[1] - p[0]) / 3, p[1] + (p[0] - p[1]) / 3, p[1])
            elif len(p) == 3:
                p = (p[0], p[0] + 2 * (p[1] - p[0]) / 3, p[2] + 2 * (p[1] - p[2]) / 3, p[2])
            self.bezier[k] = p
        pieces = np.arange(count * self._PIECES)
        starts = (pieces % self._PIECES) / self._PIECES
        lengths = self._integral(pieces // self._PIECES, starts, starts + 1.0 / self._PIECES)
        self.table = np.concatenate([[0.0], np.cumsum(lengths)])

    def _evaluate(self, k: npt.NDArray[np.intp], t: FloatArray, *, derivative: bool) -> npt.NDArray[Any]:
        """Points (or derivatives) of segments ``k`` at parameters ``t``, arrays of one shape."""
        out = np.empty(np.shape(t), dtype=np.complex128)
        on_arc = self.is_arc[k]
        ka, ta = k[on_arc], t[on_arc]
        angle = self.theta[ka] + ta * self.delta[ka]
        rx, ry = self.radius[ka].real, self.radius[ka].imag
        if derivative:
            out[on_arc] = self.rotation[ka] * (-rx * np.sin(angle) + 1j * ry * np.cos(angle)) * self.delta[ka]
        else:
            out[on_arc] = self.centre[ka] + self.rotation[ka] * (rx * np.cos(angle) + 1j * ry * np.sin(angle))
        b, tb = self.bezier[k[~on_arc]].T, t[~on_arc]
        u = 1.0 - tb
        if derivative:
            out[~on_arc] = 3.0 * (
                (b[1] - b[0]) * u * u + 2.0 * (b[2] - b[1]) * u * tb + (b[3] - b[2]) * tb * tb
            )
        else:
            out[~on_arc] = b[0] * u**3 + 3.0 * b[1] * u * u * tb + 3.0 * b[2] * u * tb * tb + b[3] * tb**3
        return out

    def _integral(self, k: npt.NDArray[np.intp], a: FloatArray, b: FloatArray) -> FloatArray:
        """Arc length of segments ``k`` from parameter ``a`` to ``b``, by Gauss–Legendre."""
        half = 0.5 * (b - a)
        t = (a + half)[:, None] + half[:, None] * self._NODES[None, :]
        speed = np.abs(self._evaluate(np.repeat(k[:, None], len(self._NODES), axis=1), t, derivative=True))
        result: FloatArray = half * (speed @ self._WEIGHTS)
        return result

    def sample(self, count: int) -> npt.NDArray[np.complex128]:
        """``count`` points equally spaced in arc length, the first at the path's start."""
        targets = np.arange(count) * (self.table[-1] / count)
        chunks = [self._at(targets[i : i + self._CHUNK]) for i in range(0, count, self._CHUNK)]
        return np.concatenate(chunks)

    def _at(self, targets: FloatArray) -> npt.NDArray[np.complex128]:
        """The points at arc lengths ``targets``."""
        count = len(targets)
        piece = np.clip(np.searchsorted(self.table, targets, side="right") - 1, 0, len(self.table) - 2)
        k = piece // self._PIECES
        lo = (piece % self._PIECES) / self._PIECES
        hi = lo + 1.0 / self._PIECES
        start, base = lo.copy(), self.table[piece]
        span = self.table[piece + 1] - base
        t = lo + (hi - lo) * np.divide(targets - base, span, out=np.zeros(count), where=span > 0)
        active = np.arange(count)
        for _ in range(64):
            excess = base[active] + self._integral(k[active], start[active], t[active]) - targets[active]
            moving = np.abs(excess) > 1e-13 * self.table[-1]
            active, excess = active[moving], excess[moving]
            if not len(active):
                break
            now = t[active]
            lo[active] = np.where(excess < 0, now, lo[active])
            hi[active] = np.where(excess > 0, now, hi[active])
            speed = np.abs(self._evaluate(k[active], now, derivative=True))
            newton = now - np.divide(excess, speed, out=np.full(len(active), np.inf), where=speed > 0)
            inside = (newton >= lo[active]) & (newton <= hi[active])
            t[active] = np.where(inside, newton, 0.5 * (lo[active] + hi[active]))
        return self._evaluate(k, t, derivative=False)


def _read_image(file: Path) -> npt.NDArray[Any]:
    """The decoded picture; decoding from bytes leaves no file open when a decoder gives up."""
    imageio = require("imageio.v3", extra="io", purpose="reading images")
    data = file.read_bytes()
    if not data:
        raise CurveFileError("the file is empty")
    try:
        with warnings.catch_warnings():
            # Probing imageio's plugins for a damaged file warns of deprecated plugins.
            warnings.simplefilter("ignore", DeprecationWarning)
            return np.asarray(imageio.imread(data, extension=file.suffix.lower()))
    except Exception as err:  # imageio and its decoders raise many kinds
        reason = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise CurveFileError(
            f"cannot read the image: damaged, or not a {file.suffix.lower()} image ({reason})"
        ) from err


def _grey(image: npt.NDArray[Any]) -> tuple[FloatArray, str]:
    """Grey values of an image in [0, 1] where it has a known range, and how they were made.

    The bit depths image files use, uint8 and uint16, are divided by their maximum, so that
    a level means the same for every picture. Other integer arrays (``astype(int)`` of a mask
    or a 0..255 picture) have no such range: their own minimum and maximum become 0 and 1.
    """
    kind = image.dtype.kind
    if kind == "b":
        values, how = image.astype(np.float64), "booleans as 0 and 1"
    elif kind == "u" and image.dtype.itemsize <= 2:
        top = np.iinfo(image.dtype).max
        values, how = image.astype(np.float64) / top, f"{image.dtype} values divided by {top}"
    elif kind in "iu":
        if image.size == 0:
            raise InvalidParameterError(f"the image is empty (shape {image.shape})")
        low, high = int(image.min()), int(image.max())
        values = (image.astype(np.float64) - low) / (high - low or 1)
        how = f"{image.dtype} values scaled from their range {low}..{high} to [0, 1]"
    elif kind == "f":
        values, how = image.astype(np.float64), "floating-point values as given"
        if not np.all(np.isfinite(values)):
            raise InvalidParameterError(
                "the image has NaN or infinite values: every pixel needs a grey value"
            )
    else:
        raise InvalidParameterError(f"an image holds numbers or booleans, got dtype {image.dtype}")
    if values.ndim == 3 and values.shape[2] in (1, 2):
        values = values[..., 0] * (values[..., 1] if values.shape[2] == 2 else 1.0)
    elif values.ndim == 3 and values.shape[2] in (3, 4):
        alpha = values[..., 3] if values.shape[2] == 4 else 1.0
        values = (0.2125 * values[..., 0] + 0.7154 * values[..., 1] + 0.0721 * values[..., 2]) * alpha
    if values.ndim != 2:
        raise InvalidParameterError(
            f"an image is a 2-D grey or (rows, cols, 1 to 4 channels) array, got shape {image.shape}"
        )
    if min(values.shape) < 2:
        raise InvalidParameterError(
            f"the image is {values.shape[0]} × {values.shape[1]} pixels: a contour needs at least 2 × 2"
        )
    return values, how


def curve_from_image(image: npt.ArrayLike, *, level: float = 0.5) -> Curve:
    """The longest closed contour of a binary or grey image at ``level``, counter-clockwise.

    Grey values: uint8 and uint16 images are divided by 255 and 65535, other integer arrays
    are scaled from their own minimum and maximum to [0, 1], booleans are 0 and 1, floating
    point values are taken as they are; colour images by luminance, transparent pixels count
    as black. Pixel ``(row, col)`` becomes the point ``x = col, y = rows − 1 − row``, so the
    curve looks as the picture does. A shape touching the border has no closed contour: pad
    the image first.

    >>> disk = np.add.outer(np.arange(-20, 21) ** 2, np.arange(-20, 21) ** 2) < 15**2
    >>> c = curve_from_image(disk)
    >>> c.is_counter_clockwise, round(c.polygon_area / (np.pi * 15**2), 1)
    (True, 1.0)
    >>> curve_from_image(disk.astype(int) * 255) == c
    True
    """
    measure = require("skimage.measure", extra="io", purpose="finding the contour of an image")
    level = finite("level", level)
    values, how = _grey(np.asarray(image))
    contours = measure.find_contours(values, float(level))
    closed = [c for c in contours if len(c) > 4 and np.array_equal(c[0], c[-1])]
    if not closed:
        lo, hi = float(values.min()), float(values.max())
        hint = (
            "a shape touching the image border has an open contour" if contours else "choose a level inside"
        )
        raise InvalidCurveError(
            f"no closed contour at level {level:g} (grey values, {how}, span {lo:g}..{hi:g}; {hint})"
        )
    best = max(closed, key=lambda c: float(np.hypot(*np.diff(c, axis=0).T).sum()))[:-1]
    xy = np.column_stack([best[:, 1], (values.shape[0] - 1) - best[:, 0]])
    keep = np.any(xy != np.roll(xy, 1, axis=0), axis=1)
    curve = Curve(xy[keep])
    return curve if curve.is_counter_clockwise else curve.reversed()


def curve_from_shapely(geometry: Any) -> Curve:
    """A curve from a shapely ``Polygon`` (its exterior ring), ``LinearRing`` or closed ``LineString``.

    >>> import shapely
    >>> curve_from_shapely(shapely.box(0, 0, 2, 1)).n
    4
    """
    shapely = require("shapely", extra="io", purpose="converting shapely geometries")
    if isinstance(geometry, shapely.Polygon):
        if geometry.is_empty:
            raise InvalidCurveError("the shapely Polygon is empty")
        coords = geometry.exterior.coords
    elif isinstance(geometry, shapely.LineString) and geometry.is_closed:
        coords = geometry.coords
    else:
        kind = getattr(geometry, "geom_type", type(geometry).__name__)
        raise InvalidCurveError(f"expected a shapely Polygon, LinearRing or closed LineString, got {kind}")
    return _points_to_curve(np.asarray(coords, dtype=np.float64)[:, :2])


def curve_to_shapely(curve: Curve, *, kind: str = "polygon") -> Any:
    """The curve as a shapely ``Polygon`` (``kind="polygon"``) or ``LinearRing`` (``kind="ring"``).

    >>> import curveflow as cf
    >>> round(curve_to_shapely(cf.shapes.circle(64)).area, 4)
    3.1365
    """
    shapely = require("shapely", extra="io", purpose="converting to shapely geometries")
    if kind == "polygon":
        return shapely.Polygon(curve.xy)
    if kind == "ring":
        return shapely.LinearRing(curve.xy)
    raise InvalidParameterError(f"unknown kind {kind!r}: choose 'polygon' or 'ring'")


def _num(v: float) -> str:
    return repr(float(v))


def _svg_document(curves: Sequence[Curve], titles: Sequence[str]) -> str:
    xy = np.vstack([c.xy for c in curves])
    x0, x1 = float(xy[:, 0].min()), float(xy[:, 0].max())
    y0, y1 = float(-xy[:, 1].max()), float(-xy[:, 1].min())
    size = max(x1 - x0, y1 - y0) or 1.0
    pad = 0.05 * size
    width, height = x1 - x0 + 2 * pad, y1 - y0 + 2 * pad
    stroke = 0.004 * size
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" '
        f'viewBox="{x0 - pad:.6g} {y0 - pad:.6g} {width:.6g} {height:.6g}" '
        f'width="600" height="{max(1, round(600 * height / width))}">',
        "<!-- written by curveflow: y is negated, as the y axis of SVG points down -->",
    ]
    last = max(len(curves) - 1, 1)
    for k, (curve, title) in enumerate(zip(curves, titles, strict=True)):
        s = k / last
        colour = "#{:02x}{:02x}{:02x}".format(
            *(round(a + (b - a) * s) for a, b in ((31, 214), (119, 39), (180, 40)))
        )
        d = " ".join(f"{'M' if i == 0 else 'L'} {_num(x)},{_num(-y)}" for i, (x, y) in enumerate(curve.xy))
        style = f'fill="none" stroke="{colour}" stroke-width="{stroke:.3g}"'
        lines.append(f'<path {style} d="{d} Z"><title>{title}</title></path>')
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def _ring(curve: Curve) -> list[list[float]]:
    return [*curve.xy.tolist(), curve.xy[0].tolist()]


def write_curve(curve: Curve, path: PathLike, *, format: str | None = None) -> Path:
    """Writes ``curve`` to ``path`` in the format of its extension (any of :data:`CURVE_FORMATS` but image).

    Numbers are written with all their digits: :func:`read_curve` gives back the same nodes.
    """
    fmt = _check_format(format, path, {k: v for k, v in CURVE_FORMATS.items() if k != "image"})
    file = Path(path)
    if fmt in ("csv", "txt"):
        sep = "," if fmt == "csv" else " "
        file.write_text(
            f"x{sep}y\n" + "".join(f"{_num(x)}{sep}{_num(y)}\n" for x, y in curve.xy), encoding="utf-8"
        )
    elif fmt == "json":
        document = {"x": curve.x.tolist(), "y": curve.y.tolist()}
        file.write_text(json.dumps(document, allow_nan=False) + "\n", encoding="utf-8")
    elif fmt == "geojson":
        feature = {"type": "Feature", "properties": {"n": curve.n}, "geometry": _polygon(curve)}
        file.write_text(json.dumps(feature, allow_nan=False) + "\n", encoding="utf-8")
    elif fmt == "svg":
        file.write_text(_svg_document([curve], [f"{curve.n} nodes"]), encoding="utf-8")
    elif fmt == "npy":
        with file.open("wb") as fh:
            np.save(fh, np.asarray(curve.xy))
    else:
        with file.open("wb") as fh:
            np.savez(fh, x=curve.x, y=curve.y)
    return file


def _finite_or_null(value: float | int) -> float | int | None:
    """JSON (RFC 8259) has no NaN or infinity: ``null`` stands for them, as GDAL and browsers expect.

    The isoperimetric ratio of a figure-eight is infinite (its signed area vanishes).
    """
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _polygon(curve: Curve) -> dict[str, Any]:
    return {"type": "Polygon", "coordinates": [_ring(curve)]}


def _diagnostics(sol: Solution) -> dict[str, npt.NDArray[Any]]:
    return {
        "time": sol.times,
        "area": sol.area,
        "polygon_area": sol.polygon_area,
        "length": sol.length,
        "isoperimetric_ratio": sol.isoperimetric_ratio,
        "spacing_ratio": sol.spacing_ratio,
        "solves": sol.iterations,
    }


def write_solution(sol: Solution, path: PathLike, *, format: str | None = None) -> Path:
    """Writes a run's saved states and diagnostics; the format comes from the extension.

    - ``.npz``: everything (:func:`read_solution` reads it back into a :class:`~curveflow.Solution`);
    - ``.csv``: one row of diagnostics per saved state (time, area, polygon_area, length,
      isoperimetric_ratio, spacing_ratio, solves);
    - ``.geojson``: a FeatureCollection, one Polygon per saved state with its time and diagnostics;
    - ``.svg``: the saved curves overlaid, coloured by time;
    - ``.nc``: the :func:`solution_to_xarray` Dataset as netCDF (needs xarray and netCDF4).

    >>> import tempfile, pathlib, curveflow as cf
    >>> sol = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    >>> out = write_solution(sol, pathlib.Path(tempfile.mkdtemp()) / "run.csv")
    >>> out.read_text().splitlines()[0]
    'time,area,polygon_area,length,isoperimetric_ratio,spacing_ratio,solves'
    """
    by_suffix = {suffix: name for name, suffix in SOLUTION_FORMATS.items()}
    fmt = format if format is not None else by_suffix.get(Path(path).suffix.lower())
    if fmt not in SOLUTION_FORMATS:
        allowed = ", ".join(f"{s} ({n})" for n, s in SOLUTION_FORMATS.items())
        raise InvalidParameterError(
            f"cannot write a solution to {str(path)!r}: use one of the extensions {allowed}"
        )
    file = Path(path)
    if fmt == "npz":
        with file.open("wb") as fh:
            np.savez(fh, **_npz_arrays(sol))
    elif fmt == "csv":
        columns = _diagnostics(sol)
        rows = zip(*columns.values(), strict=True)
        body = "".join(
            ",".join(str(int(v)) if k == "solves" else _num(v) for k, v in zip(columns, row, strict=True))
            + "\n"
            for row in rows
        )
        file.write_text(",".join(columns) + "\n" + body, encoding="utf-8")
    elif fmt == "geojson":
        diagnostics = _diagnostics(sol)
        features = [
            {
                "type": "Feature",
                "properties": {
                    "state": k,
                    **{name: _finite_or_null(values[k].item()) for name, values in diagnostics.items()},
                },
                "geometry": _polygon(curve),
            }
            for k, curve in enumerate(sol.curves)
        ]
        file.write_text(
            json.dumps({"type": "FeatureCollection", "features": features}, allow_nan=False) + "\n",
            encoding="utf-8",
        )
    elif fmt == "svg":
        file.write_text(_svg_document(sol.curves, [f"t = {t:g}" for t in sol.times]), encoding="utf-8")
    else:
        solution_to_xarray(sol).to_netcdf(file)
    return file


def _npz_arrays(sol: Solution) -> dict[str, Any]:
    from curveflow import __version__

    return {
        "times": sol.times,
        "x": np.array([c.x for c in sol.curves]),
        "y": np.array([c.y for c in sol.curves]),
        "area": sol.area,
        "polygon_area": sol.polygon_area,
        "length": sol.length,
        "spacing_ratio": sol.spacing_ratio,
        "isoperimetric_ratio": sol.isoperimetric_ratio,
        "solves": sol.iterations,
        "step_solves": sol.stats.step_solves,
        "steps": sol.stats.steps,
        "total_solves": sol.stats.solves,
        "condition_violations": sol.stats.condition_violations,
        "halvings": sol.stats.halvings,
        "sweeps": sol.stats.sweeps,
        "reoriented": sol.reoriented,
        "stop": "" if sol.stop_reason is None else sol.stop_reason.value,
        "scheme": sol.scheme,
        "flow": "" if sol.flow is None else str(sol.flow),
        "curveflow_version": __version__,
        **({} if sol.rotation_index is None else {"rotation_index": sol.rotation_index}),
    }


_SOLUTION_SERIES = ("area", "polygon_area", "length", "spacing_ratio")
_COUNTERS = ("steps", "total_solves", "condition_violations", "halvings", "sweeps")


def _solution_float(archive: np.lib.npyio.NpzFile, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    """A real, finite member of the given shape (``None``: any length), as float64."""
    values = _real(_member(archive, name), f"member {name!r}")
    if values.ndim != len(shape) or any(
        want not in (None, got) for want, got in zip(shape, values.shape, strict=True)
    ):
        sizes = ["n" if size is None else str(size) for size in shape]
        want = f"({sizes[0]},)" if len(sizes) == 1 else f"({', '.join(sizes)})"
        raise CurveFileError(f"member {name!r} has shape {values.shape}, expected {want}")
    if not np.all(np.isfinite(values)):
        raise CurveFileError(f"member {name!r} has NaN or infinite values")
    return values


def _solution_integers(
    archive: np.lib.npyio.NpzFile, name: str, length: int | None
) -> npt.NDArray[np.uint32]:
    """Solve counts: non-negative integers, one per state (``length``) or per step (``None``)."""
    values = _member(archive, name)
    if values.dtype.kind not in "iu" or values.ndim != 1 or (length is not None and len(values) != length):
        want = "n" if length is None else str(length)
        raise CurveFileError(
            f"member {name!r} must be ({want},) integers, got {values.dtype} of shape {values.shape}"
        )
    if len(values) and (values.min() < 0 or values.max() > np.iinfo(np.uint32).max):
        raise CurveFileError(f"member {name!r} has counts outside 0..{np.iinfo(np.uint32).max}")
    return values.astype(np.uint32)


def _solution_scalar(archive: np.lib.npyio.NpzFile, name: str, kinds: str, what: str) -> Any:
    """A single value of one of the dtype ``kinds``, as a Python object."""
    value = _member(archive, name)
    if value.shape != () or value.dtype.kind not in kinds:
        raise CurveFileError(
            f"member {name!r} must be a single {what}, got {value.dtype} of shape {value.shape}"
        )
    return value.item()


def read_solution(path: PathLike) -> Solution:
    """Reads back a :class:`~curveflow.Solution` written to ``.npz`` by :func:`write_solution`.

    Its ``flow`` is the text of the flow's repr (the flow object itself is not stored). The
    arrays ``times``, ``x``, ``y``, ``area``, ``polygon_area``, ``length``, ``spacing_ratio``
    and ``solves`` are required and checked against each other; a missing counter is 0 (or
    what ``step_solves`` implies), a missing ``reoriented`` false, a missing ``stop``,
    ``scheme`` or ``flow`` unknown.
    """
    from curveflow.solution import Solution, StopReason

    file = _existing_file(path)
    with _about(file), _open_npz(file) as archive:
        missing = {"times", "x", "y", *_SOLUTION_SERIES, "solves"} - set(archive.files)
        if missing:
            raise CurveFileError(f"not a curveflow solution (missing {', '.join(sorted(missing))})")
        times = _solution_float(archive, "times", (None,))
        if not len(times):
            raise CurveFileError("member 'times' is empty: a solution has at least its initial state")
        x = _solution_float(archive, "x", (None, None))
        if len(x) != len(times):
            raise CurveFileError(
                f"member 'x' holds {len(x)} saved states but 'times' has {len(times)}: one time per state"
            )
        raw: dict[str, Any] = {
            "times": times,
            "x": x,
            "y": _solution_float(archive, "y", x.shape),
            **{name: _solution_float(archive, name, (len(times),)) for name in _SOLUTION_SERIES},
            "solves": _solution_integers(archive, "solves", len(times)),
        }
        present = set(archive.files)
        step_solves = (
            _solution_integers(archive, "step_solves", None)
            if "step_solves" in present
            else np.zeros(0, dtype=np.uint32)
        )
        implied = {"steps": len(step_solves), "total_solves": int(step_solves.sum())}
        for name in _COUNTERS:
            count = (
                _solution_scalar(archive, name, "iu", "integer") if name in present else implied.get(name, 0)
            )
            if count < 0:
                raise CurveFileError(f"member {name!r} is {count}: a count is not negative")
            raw[name] = int(count)
        if "step_solves" in present and len(step_solves) != raw["steps"]:
            raise CurveFileError(
                f"member 'step_solves' has {len(step_solves)} entries but 'steps' is {raw['steps']}: "
                "there is one per step"
            )
        raw["step_solves"] = step_solves
        if "rotation_index" in present:
            raw["rotation_index"] = int(_solution_scalar(archive, "rotation_index", "iu", "integer"))
        reoriented = (
            _solution_scalar(archive, "reoriented", "biu", "boolean") if "reoriented" in present else False
        )
        if reoriented not in (0, 1):
            raise CurveFileError(f"member 'reoriented' is {reoriented}: expected true or false (1 or 0)")
        raw["reoriented"] = bool(reoriented)
        text = {
            name: _solution_scalar(archive, name, "U", "text") if name in present else ""
            for name in ("stop", "scheme", "flow")
        }
        reasons = [reason.value for reason in StopReason]
        if text["stop"] and text["stop"] not in reasons:
            raise CurveFileError(
                f"member 'stop' is {text['stop']!r}: expected one of {', '.join(reasons)} or empty"
            )
        raw["stop"] = text["stop"] or None
        try:
            return Solution(raw, flow=text["flow"] or None, scheme=text["scheme"])
        except InvalidCurveError as err:
            raise CurveFileError(
                f"members 'x' and 'y' hold a state that is not a valid curve: {err}"
            ) from err


_ATTRS = (
    "steps",
    "total_solves",
    "condition_violations",
    "halvings",
    "sweeps",
    "reoriented",
    "stop",
    "scheme",
    "flow",
    "curveflow_version",
)


def solution_to_xarray(sol: Solution) -> xarray.Dataset:
    """The run as an :class:`xarray.Dataset`: ``x``, ``y`` over ``(time, node)``, diagnostics over ``time``.

    ``Dataset.to_netcdf`` writes it (with the netCDF4 package installed).

    >>> import curveflow as cf
    >>> ds = solution_to_xarray(cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02))
    >>> dict(ds.sizes), ds.attrs["scheme"]
    ({'time': 3, 'node': 16, 'step': 2}, 'higher-order')
    """
    xr = require("xarray", extra="io", purpose="building an xarray Dataset")
    arrays = _npz_arrays(sol)
    diagnostics = _diagnostics(sol)
    data_vars: dict[str, Any] = {
        "x": (("time", "node"), arrays["x"]),
        "y": (("time", "node"), arrays["y"]),
        **{name: ("time", values) for name, values in diagnostics.items() if name != "time"},
        "step_solves": ("step", np.asarray(arrays["step_solves"])),
    }
    attrs = {key: arrays[key] for key in _ATTRS}
    attrs["reoriented"] = int(attrs["reoriented"])
    dataset: xarray.Dataset = xr.Dataset(
        data_vars,
        coords={
            "time": sol.times,
            "node": np.arange(arrays["x"].shape[1]),
            "step": np.arange(1, len(arrays["step_solves"]) + 1),
        },
        attrs=attrs,
    )
    return dataset
