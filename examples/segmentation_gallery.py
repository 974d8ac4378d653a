"""The pictures of docs/segmentation.md: curveflow.segment on images scikit-image ships.

Run it headless with ``MPLBACKEND=Agg python examples/segmentation_gallery.py [OUTPUT_DIR]``
(default ``docs/images``); it prints each picture's IoU against the ground truth.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from skimage import data

import curveflow as cf
from curveflow.segmentation import Grid, Seeds, intersection_over_union


def _show(ax: plt.Axes, image: np.ndarray, title: str) -> None:
    ax.imshow(image, cmap="gray", interpolation="nearest")
    ax.set_title(title, fontsize="small")
    ax.set_axis_off()
    ax.set_autoscale_on(False)  # a contour pressed against the border may sit half a pixel out


def _draw(ax: plt.Axes, contours: list[np.ndarray], **line: object) -> None:
    for contour in contours:
        closed = np.vstack([contour, contour[:1]])
        ax.plot(closed[:, 1], closed[:, 0], **line)


def horse(out: Path) -> Path:
    """The noisy horse (σ = 0.25) grown from one seed: the first run's states, then the result."""
    mask = data.horse()
    image = mask + 0.25 * np.random.default_rng(0).standard_normal(mask.shape)
    result = cf.segment(image, Seeds([(150, 200)], radius=10))
    iou = intersection_over_union(result.mask, ~mask)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.2))
    _show(left, image, "the first run, every 20 time units")
    first = result.first_run
    frame = cf.segmentation.PixelFrame(*image.shape)
    for k, (t, region) in enumerate(zip(first.times, first.regions, strict=True)):
        if k % 2 == 0 or k == len(first.times) - 1:
            _draw(
                left,
                [frame.row_col(c.x, c.y) for c in region.curves],
                color=plt.cm.autumn(t / first.times[-1]),
                linewidth=0.8,
            )
    _show(right, image, f"the result (after the final pass): IoU {iou:.4f}")
    _draw(right, result.contours, color="red", linewidth=0.8)
    path = out / "segmentation-horse.png"
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"{path}: horse, noise 0.25, IoU {iou:.4f}")
    return path


def polarity(out: Path) -> Path:
    """scikit-image #3183: what the inside is, fixed by the polarity."""
    rows, cols = np.mgrid[:80, :80]
    image = (((rows - 40) ** 2 + (cols - 44) ** 2) < 18**2).astype(float)
    image += 0.15 * np.random.default_rng(1).standard_normal(image.shape)
    seed = Seeds([(10.0, 10.0)], radius=5.0)
    auto = cf.segment(image, seed, polarity="auto", t_end=25.0, refine=False)
    bright = cf.segment(image, seed, polarity="bright")
    fig, axes = plt.subplots(1, 3, figsize=(9, 3.6))
    _show(axes[0], image, "start: a seed in the background")
    angle = np.linspace(0.0, 2.0 * np.pi, 60)
    _draw(
        axes[0], [np.column_stack([10.0 + 5.0 * np.sin(angle), 10.0 + 5.0 * np.cos(angle)])], color="yellow"
    )
    _show(axes[1], image, 'polarity="auto": the inside is\nwhat it encloses (background), t = 25')
    _draw(axes[1], auto.contours, color="red")
    stop = bright.first_run.stop_reason
    _show(axes[2], image, f'polarity="bright": the seed\nfinds no bright object ({stop})')
    path = out / "segmentation-polarity.png"
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"{path}: auto keeps {int(auto.mask.sum())} background pixels inside; bright: {stop}")
    return path


def blobs(out: Path) -> Path:
    """binary_blobs with noise, from a grid of small circles: "find every object" in one region
    run (circles on the background vanish, those on a blob grow and merge)."""
    truth = data.binary_blobs(length=256, blob_size_fraction=0.1, volume_fraction=0.25, rng=1)
    image = truth + 0.25 * np.random.default_rng(0).standard_normal(truth.shape)
    init = Grid()
    result = cf.segment(image, init, polarity="bright")
    iou = intersection_over_union(result.mask, truth)
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4.6))
    _show(left, image, "binary_blobs + noise 0.25, and the grid of circles")
    frame = cf.segmentation.PixelFrame(*image.shape)
    circles = cf.segmentation.initial_contours(init, frame, spacing=2.0)
    _draw(left, [frame.row_col(c.x, c.y) for c in circles], color="yellow", linewidth=0.6)
    merges = sum(e.kind == "merge" for e in result.first_run.events)
    _show(right, image, f"{len(result.region.outer)} objects ({merges} merges): IoU {iou:.4f}")
    _draw(right, result.contours, color="red", linewidth=0.8)
    path = out / "segmentation-blobs.png"
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"{path}: binary_blobs, noise 0.25, IoU {iou:.4f}")
    return path


def main(out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    return [horse(out), polarity(out), blobs(out)]


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/images"))
