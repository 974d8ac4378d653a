"""curveflow.segment beside scikit-image's active contours, on images scikit-image ships.

    .venv/bin/python benchmarks/segmentation.py [--quick]

For every case: IoU against the ground truth (polygons rasterised by pixel centre), the
Hausdorff distance between the boundaries (pixels) and the wall time, for curveflow and for
``active_contour``, ``morphological_geodesic_active_contour``, ``morphological_chan_vese`` and
``chan_vese``, each with the parameters of scikit-image's gallery and, where they do better,
parameters tuned here (named in the table). curveflow's time is the best of 5 runs; each
scikit-image method runs once (they take seconds). The level-set methods' output is read
whichever way round fits the truth better (their foreground and background can come out
swapped, scikit-image #3183): that favours them. BENCHMARKS.md has the results.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage
from skimage import data, filters, morphology
from skimage import segmentation as skseg

import curveflow as cf
from curveflow.segmentation import Grid, Seeds, hausdorff_distance, intersection_over_union
from curveflow.segmentation.masks import polygon_pixels

Mask = np.ndarray


@dataclass
class Case:
    name: str
    image: np.ndarray
    truth: Mask
    ours: Callable[[np.ndarray], Mask]
    """curveflow's run, its init included."""
    ours_setting: str
    more: list[tuple[str, Callable[[np.ndarray], Mask]]] = field(default_factory=list)
    """curveflow with other settings (tuned for the case, the other model), and what they are."""
    rivals: list[tuple[str, Callable[[np.ndarray], Mask]]] = field(default_factory=list)
    """scikit-image with settings tuned for the case (from curveflow's init), and what they are."""


def _noisy(mask: Mask, sigma: float, seed: int = 0) -> np.ndarray:
    return mask.astype(float) + sigma * np.random.default_rng(seed).standard_normal(mask.shape)


def _background_threshold(image: np.ndarray) -> Mask:
    """A rough init mask for objects on an uneven background: Otsu's threshold of the image
    smoothed by σ = 2 less its background (the image smoothed by σ = 20, wider than a coin),
    specks of up to 20 pixels removed."""
    smooth = ndimage.gaussian_filter(image, 2.0) - ndimage.gaussian_filter(image, 20.0)
    rough = smooth > filters.threshold_otsu(smooth)
    return np.asarray(morphology.remove_small_objects(rough, max_size=20))


# The geodesic model on the noisy horse, grown from the seed: a balloon b = 0.5 below the pull
# c = 3 at the edges, the edge indicator's σ = 2 against the noise, dt 0.5 (scanned: b 0.3,
# 0.5, 1; c 1, 3, 5; σ 1.5, 2, 3; contrast 0.03, 0.05, 0.1; eps 2, 4, 8; dt 0.5, 1).
HORSE_GEODESIC = {"model": "geodesic", "balloon": 0.5, "attraction": 3.0, "sigma": 2.0, "dt": 0.5}


def _smoothed_threshold(image: np.ndarray) -> Mask:
    """A rough init mask: Otsu's threshold of the image smoothed by σ = 2, specks of up to 20
    pixels removed."""
    smooth = ndimage.gaussian_filter(image, 2.0)
    rough = smooth > filters.threshold_otsu(smooth)
    return np.asarray(morphology.remove_small_objects(rough, max_size=20))


def cases(quick: bool) -> list[Case]:
    horse = data.horse()  # the horse is False
    out = []
    for sigma in (0.25,) if quick else (0.1, 0.25, 0.4):
        out.append(
            Case(
                f"horse, noise σ = {sigma}",
                _noisy(horse, sigma),
                ~horse,
                lambda image: cf.segment(image, Seeds([(150, 200)], radius=10)).mask,
                "one seed (row 150, col 200, radius 10), defaults",
                # Less smoothing where there is less noise (scanned: sigma 0.5, 0.75, 1, 1.25).
                [
                    (
                        "the same, sigma 0.75",
                        lambda image: cf.segment(image, Seeds([(150, 200)], radius=10), sigma=0.75).mask,
                    )
                ]
                if sigma == 0.1
                else [],
            )
        )
        out[-1].more.append(
            (
                "geodesic, the seed, balloon 0.5, attraction 3, sigma 2, dt 0.5",
                lambda image: cf.segment(image, Seeds([(150, 200)], radius=10), **HORSE_GEODESIC).mask,
            )
        )
    if quick:
        return out
    blobs = data.binary_blobs(length=256, blob_size_fraction=0.1, volume_fraction=0.25, rng=1)
    out.append(
        Case(
            "binary_blobs (37 objects), noise σ = 0.25",
            _noisy(blobs, 0.25),
            blobs,
            lambda image: (
                cf.segment(image, _smoothed_threshold(image), objects="apart", polarity="bright").mask
            ),
            "init: mask of Otsu's threshold after σ = 2 smoothing (in the time); objects='apart', "
            "polarity='bright'",
            [
                (
                    "init: Grid() (circles of 5 px every 16), polarity='bright', objects='merge'",
                    lambda image: cf.segment(image, Grid(), polarity="bright").mask,
                ),
                (
                    "geodesic, the same init, objects='apart', defaults",
                    lambda image: (
                        cf.segment(image, _smoothed_threshold(image), objects="apart", model="geodesic").mask
                    ),
                ),
            ],
        )
    )
    coins = data.coins() / 255.0
    # No ground truth ships with coins: the reference is scikit-image's own gallery segmentation
    # ("Comparing edge-based and region-based segmentation"): watershed of the Sobel gradient
    # from markers below 30 and above 150 grey levels, holes filled.
    markers = np.zeros(coins.shape, dtype=np.int32)
    markers[coins < 30 / 255] = 1
    markers[coins > 150 / 255] = 2
    reference = ndimage.binary_fill_holes(skseg.watershed(filters.sobel(coins), markers) == 2)
    out.append(
        Case(
            "coins (24 objects; reference, not truth)",
            coins,
            reference,
            lambda image: (
                cf.segment(image, _smoothed_threshold(image), objects="apart", polarity="bright").mask
            ),
            "as binary_blobs",
            [
                (
                    "init: Otsu's threshold less the background (σ 20; in the time), as above",
                    lambda image: (
                        cf.segment(
                            image, _background_threshold(image), objects="apart", polarity="bright"
                        ).mask
                    ),
                ),
                (
                    "geodesic, that init, objects='apart', defaults",
                    lambda image: (
                        cf.segment(
                            image, _background_threshold(image), objects="apart", model="geodesic"
                        ).mask
                    ),
                ),
            ],
            # From curveflow's init (scanned: σ 1, 2, 5; balloon −1, 0, 1; 10 to 230 iterations:
            # 0.9885–0.9886 from 10 iterations on at σ 1, balloon 1).
            [
                (
                    "morphological_geodesic_active_contour (tuned: that init, σ 1, balloon 1, 10 it.)",
                    _mgac_from_init,
                )
            ],
        )
    )
    return out


def _mgac_from_init(image: np.ndarray) -> Mask:
    """The morphological geodesic contour from the background-corrected threshold (in the time)."""
    gimage = skseg.inverse_gaussian_gradient(image, sigma=1.0)
    return skseg.morphological_geodesic_active_contour(
        gimage,
        num_iter=10,
        init_level_set=_background_threshold(image),
        smoothing=1,
        balloon=1,
        threshold="auto",
    ).astype(bool)


def _either_way(mask: Mask, truth: Mask) -> Mask:
    mask = np.asarray(mask, dtype=bool)
    return mask if intersection_over_union(mask, truth) >= intersection_over_union(~mask, truth) else ~mask


def skimage_methods(image: np.ndarray) -> list[tuple[str, Callable[[], Mask]]]:
    rows, cols = image.shape

    def snake() -> Mask:
        # The gallery's snake (astronaut): a circle, here an ellipse round the whole image.
        s = np.linspace(0, 2 * np.pi, 400)
        init = np.column_stack([rows / 2 + (rows / 2 - 5) * np.sin(s), cols / 2 + (cols / 2 - 5) * np.cos(s)])
        smooth = filters.gaussian(image, sigma=3, preserve_range=False)
        contour = skseg.active_contour(smooth, init, alpha=0.015, beta=10, gamma=0.001)
        return polygon_pixels(contour, image.shape)

    def mgac() -> Mask:
        gimage = skseg.inverse_gaussian_gradient(image)
        init = np.zeros(image.shape, dtype=np.int8)
        init[10:-10, 10:-10] = 1
        return skseg.morphological_geodesic_active_contour(
            gimage, num_iter=230, init_level_set=init, smoothing=1, balloon=-1, threshold=0.69
        ).astype(bool)

    def mcv(smoothing: int) -> Callable[[], Mask]:
        return lambda: skseg.morphological_chan_vese(
            image,
            num_iter=35,
            init_level_set=skseg.checkerboard_level_set(image.shape, 6),
            smoothing=smoothing,
        ).astype(bool)

    def cv(mu: float) -> Callable[[], Mask]:
        return lambda: np.asarray(
            skseg.chan_vese(image, mu=mu, lambda1=1, lambda2=1, tol=1e-3, max_num_iter=200, dt=0.5)
        )

    return [
        ("active_contour (gallery: α 0.015, β 10, γ 0.001, σ 3)", snake),
        ("morphological_geodesic_active_contour (gallery: 230 it., balloon −1, threshold 0.69)", mgac),
        ("morphological_chan_vese (gallery: 35 it., checkerboard 6, smoothing 3)", mcv(3)),
        ("morphological_chan_vese (tuned: smoothing 1)", mcv(1)),
        ("chan_vese (gallery: μ 0.25, 200 it., dt 0.5)", cv(0.25)),
        ("chan_vese (tuned: μ 0.05)", cv(0.05)),
    ]


def timed(run: Callable[[], Any], repeat: int) -> tuple[Any, float]:
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return result, best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="horse at σ = 0.25 only")
    args = parser.parse_args()
    cf.segment(np.eye(20), "box")  # imports and first calls out of the timings
    for case in cases(args.quick):
        print(f"\n### {case.name}\n")
        print("| method | IoU | Hausdorff (px) | time (s) |\n|---|---|---|---|")
        ours, seconds = timed(lambda case=case: case.ours(case.image), 5)
        rows = [(f"**curveflow** ({case.ours_setting})", ours, seconds)]
        for setting, run in case.more:
            other, seconds = timed(lambda run=run, case=case: run(case.image), 5)
            rows.append((f"**curveflow** ({setting})", other, seconds))
        rivals = [(name, lambda run=run, case=case: run(case.image)) for name, run in case.rivals]
        for name, method in skimage_methods(case.image) + rivals:
            mask, seconds = timed(method, 1)
            rows.append((name, _either_way(mask, case.truth), seconds))
        for name, mask, seconds in rows:
            iou = intersection_over_union(mask, case.truth)
            print(
                f"| {name} | {iou:.5f} | {hausdorff_distance(mask, case.truth):.1f} | {seconds:.3f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
