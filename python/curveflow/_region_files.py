"""A region run's results in files: GeoJSON (a MultiPolygon with holes per saved state),
NPZ (the ragged states flattened with their offsets), CSV (one row per node) and SVG."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from curveflow._atomic import written
from curveflow.errors import InvalidParameterError

if TYPE_CHECKING:
    from curveflow.region_solution import RegionSolution

__all__ = ["REGION_SOLUTION_FORMATS", "region_solution_to_xarray", "write_region_solution"]

REGION_SOLUTION_FORMATS = {"geojson": ".geojson", "npz": ".npz", "csv": ".csv", "svg": ".svg", "nc": ".nc"}
"""What :func:`write_region_solution` writes, and the extension of each."""


def _number(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def write_region_solution(sol: RegionSolution, path: str | Path, *, format: str | None = None) -> Path:
    """Writes a region run to ``path``, in the format of its extension (or ``format``):

    - ``.geojson``: a FeatureCollection of one Feature per saved state, its geometry the
      region as a MultiPolygon with holes, its properties the time, the curves' ids, area and
      length; the collection's ``events`` member is the event log.
    - ``.npz``: ``times``; the nodes of all states as ``x``, ``y`` with ``curve_offsets``
      (where each curve starts, into ``x``) and ``state_offsets`` (where each state's curves
      start, into ``curve_ids`` and ``holes``); the diagnostics; the events as
      ``event_time``, ``event_kind`` and ``event_curves`` (``"parents>children"``).
    - ``.csv``: ``state, time, curve_id, hole, node, x, y``, one row per node.
    - ``.svg``: every curve of every saved state as a path, coloured from the first state to
      the last, titled with its time and id (y negated, as for one curve's run).
    - ``.nc``: :func:`region_solution_to_xarray` as netCDF (needs xarray and netCDF4).

    >>> import tempfile, pathlib, curveflow as cf
    >>> ring = cf.Region(cf.shapes.circle(32, 2.0), holes=cf.shapes.circle(16, 1.0))
    >>> sol = cf.evolve(ring, cf.CurvatureFlow(eps=1.0), dt=0.01, t_end=0.02)
    >>> out = write_region_solution(sol, pathlib.Path(tempfile.mkdtemp()) / "ring.geojson")
    >>> import json; len(json.loads(out.read_text())["features"])
    3
    """
    target = Path(path)
    fmt = format if format is not None else target.suffix.lstrip(".").lower()
    if fmt not in REGION_SOLUTION_FORMATS:
        raise InvalidParameterError(
            f"cannot write a region run as {fmt!r}: choose one of {', '.join(REGION_SOLUTION_FORMATS)}"
        )
    with written(target) as part:
        if fmt == "geojson":
            part.write_text(json.dumps(_geojson(sol)), encoding="utf-8")
        elif fmt == "nc":
            region_solution_to_xarray(sol).to_netcdf(part)
        elif fmt == "svg":
            part.write_text(_svg(sol), encoding="utf-8")
        elif fmt == "npz":
            with part.open("wb") as file:
                np.savez(file, **_arrays(sol))
        else:
            part.write_text(_csv(sol), encoding="utf-8")
    return target


def _geojson(sol: RegionSolution) -> dict[str, Any]:
    features = [
        {
            "type": "Feature",
            "geometry": region.to_geojson(),
            "properties": {
                "time": float(t),
                "curve_ids": list(ids),
                "area": _number(area),
                "length": _number(length),
            },
        }
        for t, region, ids, area, length in zip(
            sol.times, sol.regions, sol.ids, sol.polygon_area, sol.length, strict=True
        )
    ]
    events = [
        {"time": e.time, "kind": e.kind, "parents": list(e.parents), "children": list(e.children)}
        for e in sol.events
    ]
    return {"type": "FeatureCollection", "features": features, "events": events}


def _arrays(sol: RegionSolution) -> dict[str, Any]:
    curves = [c for r in sol.regions for c in r.curves]
    lengths = [c.n for c in curves]
    per_state = [r.n_curves for r in sol.regions]
    empty = np.zeros(0)
    return {
        "times": np.asarray(sol.times),
        "x": np.concatenate([c.x for c in curves]) if curves else empty,
        "y": np.concatenate([c.y for c in curves]) if curves else empty,
        "curve_offsets": np.cumsum([0, *lengths]),
        "state_offsets": np.cumsum([0, *per_state]),
        "curve_ids": np.array([i for ids in sol.ids for i in ids], dtype=np.int64),
        "holes": np.array([not c.is_counter_clockwise for c in curves], dtype=bool),
        "area": np.asarray(sol.area),
        "polygon_area": np.asarray(sol.polygon_area),
        "length": np.asarray(sol.length),
        "spacing_ratio": np.asarray(sol.spacing_ratio),
        "event_time": np.array([e.time for e in sol.events]),
        "event_kind": np.array([e.kind for e in sol.events], dtype=str),
        "event_curves": np.array(
            [f"{' '.join(map(str, e.parents))}>{' '.join(map(str, e.children))}" for e in sol.events],
            dtype=str,
        ),
        "stop_reason": np.array("" if sol.stop_reason is None else str(sol.stop_reason)),
    }


def _csv(sol: RegionSolution) -> str:
    lines = ["state,time,curve_id,hole,node,x,y"]
    for k, (t, region, ids) in enumerate(zip(sol.times, sol.regions, sol.ids, strict=True)):
        for curve, i in zip(region.curves, ids, strict=True):
            hole = int(not curve.is_counter_clockwise)
            lines.extend(
                f"{k},{float(t)!r},{i},{hole},{j},{x!r},{y!r}" for j, (x, y) in enumerate(curve.xy.tolist())
            )
    return "\n".join(lines) + "\n"


def _svg(sol: RegionSolution) -> str:
    from curveflow._svg import _svg_document

    curves, titles = [], []
    for t, region, ids in zip(sol.times, sol.regions, sol.ids, strict=True):
        for curve, i in zip(region.curves, ids, strict=True):
            curves.append(curve)
            titles.append(f"t = {t:.6g}, curve {i}{' (hole)' if not curve.is_counter_clockwise else ''}")
    return _svg_document(curves, titles)


def region_solution_to_xarray(sol: RegionSolution) -> Any:
    """The run as an :class:`xarray.Dataset` of contiguous ragged arrays (the CF conventions'
    layout): ``x``, ``y`` over ``node`` (every node of every state, curve after curve);
    ``curve_id``, ``hole``, ``curve_state`` and ``node_count`` (its ``sample_dimension`` is
    ``node``) over ``curve``; ``curve_count`` and the diagnostics over ``time``; the events over
    ``event`` (``event_parents`` and ``event_children`` as space-separated ids).

    >>> import curveflow as cf
    >>> ring = cf.Region(cf.shapes.circle(32, 2.0), holes=cf.shapes.circle(16, 1.0))
    >>> ds = region_solution_to_xarray(cf.evolve(ring, cf.CurvatureFlow(eps=1.0), dt=0.01, t_end=0.02))
    >>> dict(ds.sizes)
    {'node': 144, 'curve': 6, 'time': 3, 'event': 0}
    """
    from curveflow._optional import require

    xr = require("xarray", extra="io", purpose="building an xarray Dataset")
    arrays = _arrays(sol)
    states = np.repeat(np.arange(len(sol)), np.diff(arrays["state_offsets"]))
    counts = np.diff(arrays["curve_offsets"])
    data_vars: dict[str, Any] = {
        "x": ("node", arrays["x"]),
        "y": ("node", arrays["y"]),
        "curve_id": ("curve", arrays["curve_ids"]),
        "hole": ("curve", arrays["holes"].astype(np.int8)),
        "curve_state": ("curve", states),
        "node_count": ("curve", counts, {"sample_dimension": "node"}),
        "curve_count": ("time", np.diff(arrays["state_offsets"])),
        **{name: ("time", arrays[name]) for name in ("area", "polygon_area", "length", "spacing_ratio")},
        "event_time": ("event", arrays["event_time"]),
        "event_kind": ("event", arrays["event_kind"].astype(object)),
        "event_parents": (
            "event",
            np.array([" ".join(map(str, e.parents)) for e in sol.events], dtype=object),
        ),
        "event_children": (
            "event",
            np.array([" ".join(map(str, e.children)) for e in sol.events], dtype=object),
        ),
    }
    attrs = {
        "stop": str(sol.stop_reason),
        "scheme": sol.scheme,
        "flow": str(sol.flow),
        "steps": sol.stats.steps,
    }
    return xr.Dataset(data_vars, coords={"time": np.asarray(sol.times)}, attrs=attrs)
