"""Regions of the plane bounded by several closed curves: what a front of many pieces is."""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import InvalidRegionError

__all__ = ["Region"]

FloatArray = npt.NDArray[np.float64]


def _as_curve(item: Curve | npt.ArrayLike) -> Curve:
    return item if isinstance(item, Curve) else Curve(item)


def _curve_list(items: Curve | npt.ArrayLike | Sequence[Curve | npt.ArrayLike]) -> list[Curve]:
    """One curve (a :class:`Curve` or an ``(n, 2)`` array) or a sequence of them."""
    if isinstance(items, Curve):
        return [items]
    if isinstance(items, np.ndarray) and items.ndim == 2:
        return [Curve(items)]
    return [_as_curve(item) for item in items]  # type: ignore[union-attr]


def _depths(curves: Sequence[Curve]) -> list[int]:
    """How many of the other curves enclose each curve's first node."""
    return _core.nesting_depths([(c.x, c.y) for c in curves])


class Region:
    """A region of the plane: disjoint closed curves, the outer boundaries counter-clockwise
    and the holes clockwise, so that every curve's outer normal points out of the region
    (``f > 0`` grows the region and shrinks its holes).

    ``Region(outer, holes)`` takes the outer boundaries and the holes, each a :class:`Curve`
    or an ``(n, 2)`` array (one, or a sequence of them). A curve given the other way round is
    reversed, and :attr:`reoriented` says which (as :attr:`Solution.reoriented
    <curveflow.Solution.reoriented>` does for one curve). Checked at once, with the place
    named: curves that cross or touch each other or themselves, a hole outside every outer
    curve or inside another hole, an outer curve directly inside another, no curve at all
    (:class:`InvalidRegionError`). :meth:`from_curves` decides outer and hole by nesting
    instead.

    A region is a value, as a curve is: it cannot change, and equal curves make equal regions.

    >>> import curveflow as cf
    >>> ring = cf.Region(cf.shapes.circle(64, 2.0), holes=cf.shapes.circle(32, 1.0))
    >>> ring.n_curves, ring.holes[0].is_counter_clockwise, round(ring.polygon_area, 2)
    (2, False, 9.42)
    >>> ring.reoriented
    (1,)
    """

    __slots__ = ("_curves", "_n_outer", "_reoriented")

    def __init__(
        self,
        outer: Curve | npt.ArrayLike | Sequence[Curve | npt.ArrayLike],
        holes: Curve | npt.ArrayLike | Sequence[Curve | npt.ArrayLike] = (),
    ) -> None:
        outers, inners = _curve_list(outer), _curve_list(holes)
        if not outers:
            raise InvalidRegionError(
                "a region needs at least one outer curve: give one or more closed curves as outer"
            )
        reoriented = []
        curves = []
        for k, c in enumerate([*outers, *inners]):
            want_ccw = k < len(outers)
            if c.is_counter_clockwise != want_ccw:
                c = c.reversed()
                reoriented.append(k)
            curves.append(c)
        self._curves: tuple[Curve, ...] = tuple(curves)
        self._n_outer = len(outers)
        self._reoriented: tuple[int, ...] = tuple(reoriented)
        self._check()

    @classmethod
    def _oriented(cls, curves: Sequence[Curve]) -> Region:
        """A region of curves the core made: oriented, disjoint and nested as they must be."""
        region = cls.__new__(cls)
        turns = [c.is_counter_clockwise for c in curves]
        outer = [c for c, ccw in zip(curves, turns, strict=True) if ccw]
        region._curves = (*outer, *(c for c, ccw in zip(curves, turns, strict=True) if not ccw))
        region._n_outer = len(outer)
        region._reoriented = ()
        return region

    @classmethod
    def _empty(cls) -> Region:
        """What is left of a region that vanished (the last state of a collapsed run)."""
        region = cls.__new__(cls)
        region._curves, region._n_outer, region._reoriented = (), 0, ()
        return region

    def _name(self, k: int) -> str:
        return f"outer curve {k}" if k < self._n_outer else f"hole {k - self._n_outer}"

    def _check(self) -> None:
        crossing = _core.first_crossing([(c.x, c.y) for c in self._curves])
        if crossing is not None:
            a, i, b, j, x, y = crossing
            where = f"near ({x:.6g}, {y:.6g})"
            if a == b:
                raise InvalidRegionError(
                    f"{self._name(a)} crosses or touches itself {where} (segments from nodes {i} and "
                    f"{j}): a region's curves must be simple"
                )
            raise InvalidRegionError(
                f"{self._name(a)} and {self._name(b)} cross or touch {where} (segments from nodes {i} "
                f"and {j}): a region's curves must be disjoint; merge overlapping outlines first "
                "(shapely's unary_union) or evolve them with topology='on' from apart"
            )
        depths = _depths(self._curves)
        for k, depth in enumerate(depths):
            if k >= self._n_outer and depth == 0:
                raise InvalidRegionError(
                    f"{self._name(k)} lies outside every outer curve: a hole must lie inside an outer curve"
                )
            if k >= self._n_outer and depth % 2 == 0:
                raise InvalidRegionError(
                    f"{self._name(k)} lies inside another hole: give a curve inside a hole as an outer "
                    "curve (an island)"
                )
            if k < self._n_outer and depth % 2 == 1:
                raise InvalidRegionError(
                    f"{self._name(k)} lies inside another outer curve with no hole between: the two "
                    "regions overlap; give the inner curve as a hole, or drop it"
                )

    @classmethod
    def from_curves(cls, curves: Sequence[Curve | npt.ArrayLike]) -> Region:
        """A region of ``curves`` (each a :class:`Curve` or an ``(n, 2)`` array) whose nesting
        decides which bound holes: a curve inside an odd number of the others is a hole.

        >>> import curveflow as cf
        >>> r = cf.Region.from_curves([cf.shapes.circle(32, 1.0), cf.shapes.circle(64, 2.0)])
        >>> len(r.outer), len(r.holes), r.reoriented
        (1, 1, (1,))
        """
        given = _curve_list(curves)
        if not given:
            raise InvalidRegionError("a region needs at least one curve")
        depths = _depths(given)
        outer = [c for c, d in zip(given, depths, strict=True) if d % 2 == 0]
        holes = [c for c, d in zip(given, depths, strict=True) if d % 2 == 1]
        return cls(outer, holes)

    @classmethod
    def from_shapely(cls, geometry: Any) -> Region:
        """A region from a shapely ``Polygon`` or ``MultiPolygon``, holes included."""
        shapely = require("shapely", extra="io", purpose="converting shapely geometries")
        if isinstance(geometry, shapely.Polygon):
            polygons = [geometry]
        elif isinstance(geometry, shapely.MultiPolygon):
            polygons = list(geometry.geoms)
        else:
            kind = getattr(geometry, "geom_type", type(geometry).__name__)
            raise InvalidRegionError(f"expected a shapely Polygon or MultiPolygon, got {kind}")
        rings = [
            [np.asarray(p.exterior.coords)[:, :2], *(np.asarray(r.coords)[:, :2] for r in p.interiors)]
            for p in polygons
            if not p.is_empty
        ]
        return cls._from_rings(rings)

    @classmethod
    def _from_rings(cls, polygons: Sequence[Sequence[npt.ArrayLike]]) -> Region:
        """Polygons as lists of rings, the first the exterior, each ring closed or not."""
        outer: list[Curve] = []
        holes: list[Curve] = []
        for rings in polygons:
            for k, ring in enumerate(rings):
                xy = np.asarray(ring, dtype=np.float64)
                if xy.ndim != 2 or xy.shape[1] < 2:
                    raise InvalidRegionError(
                        f"a ring must be a list of [x, y] positions, got shape {xy.shape}"
                    )
                xy = xy[:, :2]
                if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
                    xy = xy[:-1]
                (outer if k == 0 else holes).append(Curve(xy))
        return cls(outer, holes)

    def to_shapely(self) -> Any:
        """The region as a shapely ``Polygon`` (one outer curve) or ``MultiPolygon``, each hole
        in the polygon of the outer curve that immediately encloses it."""
        shapely = require("shapely", extra="io", purpose="converting to shapely geometries")
        polygons = [shapely.Polygon(o.xy, [h.xy for h in holes]) for o, holes in self._polygons()]
        return polygons[0] if len(polygons) == 1 else shapely.MultiPolygon(polygons)

    def _polygons(self) -> Iterator[tuple[Curve, list[Curve]]]:
        """Each outer curve with the holes it immediately encloses."""
        outer, holes = self.outer, self.holes
        owner: list[list[Curve]] = [[] for _ in outer]
        depths = _depths(self._curves) if holes else []
        for k, hole in enumerate(holes):
            p = hole.xy[0]
            px, py = np.array([p[0]]), np.array([p[1]])
            around = [
                i
                for i, o in enumerate(outer)
                if _core.winding_numbers(o.x, o.y, px, py)[0] != 0 and depths[i] == depths[len(outer) + k] - 1
            ]
            if not around:
                # Only curves that cross leave a hole without an owner (a run with
                # topology="off" lets them; a Region made by its constructor is checked).
                raise InvalidRegionError(
                    f"hole {k} lies in no outer curve one level up: the region's curves cross; "
                    "evolve with topology='on' or 'keep apart' to keep them apart"
                )
            owner[around[0]].append(hole)
        yield from zip(outer, owner, strict=True)

    @classmethod
    def from_geojson(cls, data: Any) -> Region:
        """A region from GeoJSON: a dict, or the path of a ``.geojson`` file, holding Polygons or
        MultiPolygons (bare, in a Feature, a FeatureCollection or a GeometryCollection)."""
        if isinstance(data, (str, Path)):
            data = json.loads(Path(data).read_text(encoding="utf-8"))
        polygons: list[list[Any]] = []

        def walk(obj: Any) -> None:
            kind = obj.get("type") if isinstance(obj, dict) else None
            if kind == "FeatureCollection":
                for feature in obj.get("features", []):
                    walk(feature)
            elif kind == "Feature":
                if obj.get("geometry") is not None:
                    walk(obj["geometry"])
            elif kind == "GeometryCollection":
                for geometry in obj.get("geometries", []):
                    walk(geometry)
            elif kind == "Polygon":
                polygons.append(obj["coordinates"])
            elif kind == "MultiPolygon":
                polygons.extend(obj["coordinates"])

        walk(data)
        if not polygons:
            raise InvalidRegionError("the GeoJSON holds no Polygon or MultiPolygon")
        return cls._from_rings(polygons)

    def to_geojson(self) -> dict[str, Any]:
        """The region as a GeoJSON ``MultiPolygon`` geometry (rings closed, holes clockwise as
        curveflow keeps them; RFC 7946 readers accept either winding)."""

        def ring(c: Curve) -> list[list[float]]:
            return [*c.xy.tolist(), c.xy[0].tolist()]

        return {
            "type": "MultiPolygon",
            "coordinates": [[ring(o), *(ring(h) for h in holes)] for o, holes in self._polygons()],
        }

    @classmethod
    def from_mask(cls, mask: npt.ArrayLike, *, level: float = 0.5) -> Region:
        """Every closed contour of a binary (or grey) image at ``level``, holes as holes; pixel
        ``(row, col)`` is the point ``x = col, y = rows − 1 − row``, as for
        :func:`curveflow.io.read_curve` of an image.

        >>> import numpy as np, curveflow as cf
        >>> yy, xx = np.mgrid[:40, :40]
        >>> ring = ((xx - 20) ** 2 + (yy - 20) ** 2 < 15**2) & ((xx - 20) ** 2 + (yy - 20) ** 2 > 6**2)
        >>> r = cf.Region.from_mask(np.pad(ring, 1))
        >>> len(r.outer), len(r.holes)
        (1, 1)
        """
        from curveflow._checks import finite
        from curveflow._image import _grey

        measure = require("skimage.measure", extra="io", purpose="finding the contours of an image")
        values, _ = _grey(np.asarray(mask))
        contours = measure.find_contours(values, float(finite("level", level)))
        curves = []
        for c in contours:
            if len(c) <= 4 or not np.array_equal(c[0], c[-1]):
                continue
            xy = np.column_stack([c[:-1, 1], (values.shape[0] - 1) - c[:-1, 0]])
            keep = np.any(xy != np.roll(xy, 1, axis=0), axis=1)
            if keep.sum() >= 4:
                curves.append(Curve(xy[keep]))
        if not curves:
            raise InvalidRegionError(
                f"no closed contour at level {level:g}: a shape touching the image border has an "
                "open contour (pad the image first)"
            )
        return cls.from_curves(curves)

    def to_arrays(self) -> list[FloatArray]:
        """The curves as ``(n_i, 2)`` arrays, outer curves first."""
        return [c.xy for c in self._curves]

    @property
    def curves(self) -> tuple[Curve, ...]:
        """Every curve, outer curves first, then holes."""
        return self._curves

    @property
    def outer(self) -> tuple[Curve, ...]:
        """The outer boundaries (counter-clockwise)."""
        return self._curves[: self._n_outer]

    @property
    def holes(self) -> tuple[Curve, ...]:
        """The holes (clockwise)."""
        return self._curves[self._n_outer :]

    @property
    def reoriented(self) -> tuple[int, ...]:
        """Indices into :attr:`curves` of the curves given the other way round and reversed."""
        return self._reoriented

    @property
    def n_curves(self) -> int:
        """Number of curves."""
        return len(self._curves)

    def __len__(self) -> int:
        return self.n_curves

    def __iter__(self) -> Iterator[Curve]:
        return iter(self._curves)

    @property
    def n_nodes(self) -> int:
        """Nodes of all curves together."""
        return sum(c.n for c in self._curves)

    @property
    def length(self) -> float:
        """Total length of the boundary."""
        return float(sum(c.length for c in self._curves))

    @property
    def polygon_area(self) -> float:
        """Area, the holes' subtracted (the sum of the curves' signed polygon areas)."""
        return float(sum(c.polygon_area for c in self._curves))

    @property
    def area(self) -> float:
        """Area by fourth-order interpolation (4.7) of each curve, the holes' subtracted."""
        return float(sum(c.area for c in self._curves))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Region) and self._curves == other._curves and self._n_outer == other._n_outer

    def __hash__(self) -> int:
        return hash((self._curves, self._n_outer))

    def __repr__(self) -> str:
        return (
            f"Region({len(self.outer)} outer, {len(self.holes)} holes, {self.n_nodes} nodes, "
            f"length={self.length:.6g}, polygon_area={self.polygon_area:.6g})"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (Region._restore, (self._curves, self._n_outer, self._reoriented))

    @staticmethod
    def _restore(curves: tuple[Curve, ...], n_outer: int, reoriented: tuple[int, ...]) -> Region:
        region = Region.__new__(Region)
        region._curves, region._n_outer, region._reoriented = curves, n_outer, reoriented
        return region
