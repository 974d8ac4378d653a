"""Readers of the text formats that list a curve's points: CSV and TXT tables, JSON and GeoJSON.

They parse text into an ``(n, 2)`` array with messages that name the line or the JSON member,
apart from the binary formats and from the choice of format in :mod:`curveflow.io`.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from curveflow._files import (
    _DECIMAL,
    CurveFileError,
    FloatArray,
    _brief,
    _num,
    _only_curve,
    _pick,
    _without_closing_point,
)
from curveflow.curve import Curve


def _read_text(file: Path) -> str:
    """The file's text; ``utf-8-sig`` drops the byte-order mark that Excel and Notepad write."""
    try:
        return file.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as err:
        raise CurveFileError(f"{file}: not a UTF-8 text file ({err.reason} at byte {err.start})") from err


_SPLIT = re.compile(r"\s*[,;]\s*|\s+")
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


def _parse_table(text: str, where: str) -> tuple[FloatArray, list[int]]:
    """The table's ``(n, 2)`` points and the line number of each."""
    rows: list[tuple[float, float]] = []
    numbers: list[int] = []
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
        numbers.append(lineno)
    if not rows:
        raise CurveFileError(f"{where}: no data lines (expected one 'x y' pair per line)")
    return np.array(rows, dtype=np.float64), numbers


def _table_curve(text: str, where: str) -> Curve:
    """The curve of a CSV or TXT table; consecutive nodes that coincide are named by their lines.

    :class:`Curve` names them by node index, which is not a line of the file once a header,
    comments and blank lines are skipped: the user would have to count data rows to find them.
    """
    rows, numbers = _parse_table(text, where)
    xy = _without_closing_point(rows)
    if len(xy) > 1:
        coincide = np.flatnonzero((xy == np.roll(xy, -1, axis=0)).all(axis=1))
        if len(coincide):
            i = int(coincide[0])
            j = (i + 1) % len(xy)
            raise CurveFileError(
                f"{where}, lines {numbers[i]} and {numbers[j]}: nodes {i} and {j} coincide at "
                f"({_num(xy[i, 0])}, {_num(xy[i, 1])}): remove one of these lines (consecutive nodes "
                "must differ; only a last line that repeats the first node may, it closes the curve and is "
                "dropped)"
            )
    return Curve(xy)


def _load_json(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise CurveFileError(f"line {err.lineno}, column {err.colno}: invalid JSON: {err.msg}") from err
    except RecursionError:
        raise CurveFileError("invalid JSON: arrays or objects are nested too deeply") from None
    except ValueError as err:  # an integer of more digits than Python converts
        raise CurveFileError(f"invalid JSON: {err}") from err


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


_JSON_SHAPES = '{"x": [...], "y": [...]}, [[x, y], ...] or a list of curves [[[x, y], ...], ...]'
"""What a (non-GeoJSON) JSON curve file may hold, for the messages."""


def _is_list_of_curves(data: list[Any]) -> bool:
    """Whether a JSON list holds curves (its first item is a list of lists), not points."""
    return bool(data) and isinstance(data[0], list) and bool(data[0]) and isinstance(data[0][0], list)


def _parse_json(text: str, index: int) -> FloatArray:
    data = _load_json(text)
    if isinstance(data, dict) and "type" in data:
        return _geojson_points(data, index)
    if isinstance(data, dict):
        if "x" not in data or "y" not in data:
            raise CurveFileError(f"expected {_JSON_SHAPES}; the object has keys {sorted(data)}")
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
    if isinstance(data, list) and _is_list_of_curves(data):
        curve = _pick(data, index, "curves in the list")
        return _pairs(curve, f"curve {index % len(data)} of the list")
    if isinstance(data, list):
        _only_curve(index)
        return _pairs(data, "the list")
    raise CurveFileError(f"expected {_JSON_SHAPES}, got {type(data).__name__}")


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
