"""From a picture to a run: the contour of a binary image becomes the initial curve.

Draws a blob (a union of three discs) into an image, saves it as PNG, reads its contour back
with :func:`curveflow.io.read_curve`, resamples it to 200 nodes, lets it shrink by curvature
with redistribution and writes the saved states as GeoJSON and a picture.

Run it headless with ``MPLBACKEND=Agg python examples/curve_from_image.py [OUTPUT_DIR]``
(default ``curveflow-out``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import skimage.io

import curveflow as cf
from curveflow.io import read_curve, write_solution


def blob_image(size: int = 200) -> np.ndarray:
    """A white blob on black: three overlapping discs."""
    rows, cols = np.mgrid[0:size, 0:size]
    discs = [(100, 70, 45), (80, 130, 40), (140, 120, 35)]
    inside = np.zeros((size, size), dtype=bool)
    for r, c, radius in discs:
        inside |= (rows - r) ** 2 + (cols - c) ** 2 < radius**2
    return (inside * 255).astype(np.uint8)


def main(out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    picture = out / "blob.png"
    skimage.io.imsave(picture, blob_image(), check_contrast=False)
    contour = read_curve(picture, level=0.5)
    curve = contour.resample(200)
    print(f"contour: {contour}\nresampled: {curve}")
    sol = cf.evolve(
        curve,
        cf.CurvatureFlow(eps=1.0),
        redistribution=cf.Redistribution(omega=1.0),
        dt=1.0,
        t_end=400.0,
        save_every=40,
    )
    print(sol)
    files = [write_solution(sol, out / "blob.geojson")]
    ax = sol.plot(snapshots=6)
    ax.figure.savefig(out / "blob-flow.png", dpi=120)
    files.append(out / "blob-flow.png")
    print("wrote", *files, sep="\n  ")
    return files


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "curveflow-out"))
