"""SVG drawings: reading a curve from a path or shape element, sampling it by arc length, writing curves.

Separate because SVG parsing (element attributes, svgpathtools, the ``_ArcLength`` sampler)
is a concept of its own, shared by :func:`curveflow.io.write_curve` and solution writing.
"""

from __future__ import annotations

import cmath
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow._files import _DECIMAL, CurveFileError, FloatArray, _brief, _num, _pick, _points_to_curve
from curveflow._optional import require
from curveflow.curve import Curve

_SVG_CURVED_NODES = 200


_SVG_SHAPES = ("path", "polygon", "polyline", "line", "rect", "circle", "ellipse")


def _flip(y: FloatArray) -> FloatArray:
    """``y`` negated, from curveflow's y axis to SVG's, which points down, or back.

    ``0.0 - y`` rather than ``-y``: the same for every number but zero, which it keeps 0.0 where
    ``-y`` makes it -0.0, shown as ``-0.0`` in the nodes read and in the paths written.
    """
    flipped: FloatArray = 0.0 - y
    return flipped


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
        curve = _points_to_curve(np.column_stack([vertices.real, _flip(vertices.imag)]))
        return curve if n is None else curve.resample(n)
    points = _ArcLength(path, svgpathtools.Arc).sample(_SVG_CURVED_NODES if n is None else n)
    return _points_to_curve(np.column_stack([points.real, _flip(points.imag)]))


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
        d = " ".join(
            f"{'M' if i == 0 else 'L'} {_num(x)},{_num(y)}"
            for i, (x, y) in enumerate(zip(curve.x, _flip(curve.y), strict=True))
        )
        style = f'fill="none" stroke="{colour}" stroke-width="{stroke:.3g}"'
        lines.append(f'<path {style} d="{d} Z"><title>{title}</title></path>')
    lines.append("</svg>")
    return "\n".join(lines) + "\n"
