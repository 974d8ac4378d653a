"""A segmentation's files: contours (GeoJSON, SVG), the label mask (PNG), an overlay picture and
an animation, in image coordinates (``x`` = column, ``y`` = row, downwards, as image tools and
SVG have them)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from curveflow._atomic import written
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import InvalidParameterError
from curveflow.segmentation.frame import FloatArray, PixelFrame
from curveflow.segmentation.segmenter import Segmentation

OUTPUTS = ("geojson", "svg", "labels", "overlay", "animation")
"""What :func:`write_segmentation` writes, each named ``NAME-<kind>.<ext>``."""


def _ring(result: Segmentation, curve: Curve) -> list[list[float]]:
    """A contour as a closed ring of ``[col, row]`` pairs."""
    contour = PixelFrame(*result.shape).row_col(curve.x, curve.y)
    ring: list[list[float]] = np.vstack([contour, contour[:1]])[:, ::-1].tolist()
    return ring


def write_geojson(result: Segmentation, path: Path) -> Path:
    """A FeatureCollection of one Polygon per object (outer contour ``k``, label ``k + 1`` in
    its properties), its holes as the polygon's inner rings."""
    features = [
        {
            "type": "Feature",
            "properties": {"label": k + 1, "nodes": outer.n, "holes": len(holes)},
            "geometry": {
                "type": "Polygon",
                "coordinates": [_ring(result, outer), *(_ring(result, h) for h in holes)],
            },
        }
        for k, (outer, holes) in enumerate(result.region._polygons())
    ]
    document = {"type": "FeatureCollection", "features": features}
    with written(path) as part:
        part.write_text(json.dumps(document, allow_nan=False) + "\n", encoding="utf-8")
    return path


def write_svg(result: Segmentation, path: Path) -> Path:
    """The contours as closed paths on a canvas of the image's size (one path per object, its
    holes as subpaths, filled by the even–odd rule where drawn filled)."""
    rows, cols = result.shape

    def subpath(curve: Curve) -> str:
        return "M " + " L ".join(f"{c!r},{r!r}" for c, r in _ring(result, curve)[:-1]) + " Z"

    paths = "".join(
        f'  <path id="label-{k + 1}" d="{" ".join(subpath(c) for c in (outer, *holes))}" '
        'fill="none" fill-rule="evenodd" stroke="red" stroke-width="1"/>\n'
        for k, (outer, holes) in enumerate(result.region._polygons())
    )
    text = (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{cols}" height="{rows}" '
        f'viewBox="-0.5 -0.5 {cols} {rows}">\n{paths}</svg>\n'
    )
    with written(path) as part:
        part.write_text(text, encoding="utf-8")
    return path


def write_labels(result: Segmentation, path: Path) -> Path:
    """The label mask as a PNG: 8-bit for up to 255 contours, 16-bit for more."""
    imageio = require("imageio.v3", extra="io", purpose="writing the label mask")
    labels = result.labels
    if labels.max() > np.iinfo(np.uint16).max:
        raise InvalidParameterError(f"{labels.max()} contours do not fit a 16-bit PNG label mask")
    kind = np.uint8 if labels.max() <= np.iinfo(np.uint8).max else np.uint16
    with written(path) as part:
        imageio.imwrite(part, labels.astype(kind), extension=".png")
    return path


def _image_axes(image: FloatArray, width: float = 6.0) -> tuple[Any, Any]:
    require("matplotlib", extra="plot", purpose="drawing a segmentation")
    from matplotlib.figure import Figure

    rows, cols = image.shape
    fig = Figure(figsize=(width, width * rows / cols))
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.imshow(image, cmap="gray", interpolation="nearest")
    ax.set_axis_off()
    return fig, ax


def write_overlay(result: Segmentation, image: FloatArray, path: Path, *, dpi: float = 100) -> Path:
    """The image with the final contours drawn over it."""
    fig, ax = _image_axes(image)
    for contour in result.contours:
        closed = np.vstack([contour, contour[:1]])
        ax.plot(closed[:, 1], closed[:, 0], color="red", linewidth=1.0)
    with written(path) as part:
        fig.savefig(part, dpi=dpi)
    return path


def write_animation(
    result: Segmentation, image: FloatArray, path: Path, *, frames: int = 60, fps: int = 12, dpi: float = 80
) -> Path:
    """A GIF of the runs one after another (the first, the refining run, the final pass), every
    contour of each state over the image."""
    require("matplotlib", extra="plot", purpose="animating a segmentation")
    from matplotlib import animation

    from curveflow.plot import snapshot_indices

    frame = PixelFrame(*result.shape)
    runs = result.runs
    states = [region for run in runs for region in run.regions]
    picked = snapshot_indices(np.arange(len(states), dtype=np.float64), frames, name="frames")
    fig, ax = _image_axes(image, width=5.0)
    writer = animation.PillowWriter(fps=fps)
    lines: list[Any] = []
    with written(path) as part, writer.saving(fig, str(part), dpi):
        for k in picked:
            for line in lines:
                line.remove()
            lines = []
            for curve in states[k].curves:
                contour = frame.row_col(curve.x, curve.y)
                closed = np.vstack([contour, contour[:1]])
                lines.extend(ax.plot(closed[:, 1], closed[:, 0], color="red", linewidth=1.0))
            writer.grab_frame()
    return path


def write_segmentation(
    result: Segmentation, image: FloatArray, out: Path, name: str, outputs: tuple[str, ...] = OUTPUTS
) -> list[Path]:
    """Writes ``outputs`` to ``out/NAME-contours.geojson``, ``-contours.svg``, ``-labels.png``,
    ``-overlay.png`` and ``-animation.gif``; returns the paths, in that order."""
    unknown = [o for o in outputs if o not in OUTPUTS]
    if unknown:
        raise InvalidParameterError(f"unknown outputs {unknown}: choose from {', '.join(OUTPUTS)}")
    out.mkdir(parents=True, exist_ok=True)
    writers = {
        "geojson": lambda: write_geojson(result, out / f"{name}-contours.geojson"),
        "svg": lambda: write_svg(result, out / f"{name}-contours.svg"),
        "labels": lambda: write_labels(result, out / f"{name}-labels.png"),
        "overlay": lambda: write_overlay(result, image, out / f"{name}-overlay.png"),
        "animation": lambda: write_animation(result, image, out / f"{name}-animation.gif"),
    }
    return [writers[o]() for o in OUTPUTS if o in outputs]
