"""Image segmentation by Lagrangian active contours.

An image becomes the pieces of a curve's normal velocity: the Chan–Vese region force (the
inside and outside means of the whole region, followed as its contours move) or the geodesic
active contour's edge indicator; :func:`segment` evolves the initial contours with it in one
region run (merging or kept apart) until the region stops moving and returns sub-pixel
contours, a label mask and the runs. docs/segmentation.md has the
gallery, the conventions and the measurements against scikit-image.
"""

from __future__ import annotations

from curveflow.segmentation.chan_vese import POLARITIES, ChanVeseForce
from curveflow.segmentation.edges import edge_indicator, gradient_magnitude, inverse_gaussian_gradient
from curveflow.segmentation.frame import PixelFrame
from curveflow.segmentation.geodesic import geodesic_flow
from curveflow.segmentation.images import grey_image
from curveflow.segmentation.initial import Box, Grid, Init, Seeds, initial_contours
from curveflow.segmentation.masks import hausdorff_distance, intersection_over_union, label_mask
from curveflow.segmentation.region_statistics import RegionStatistics
from curveflow.segmentation.segmenter import MODELS, Segmentation, segment
from curveflow.stopping import StationaryStop

__all__ = [
    "MODELS",
    "POLARITIES",
    "Box",
    "ChanVeseForce",
    "Grid",
    "Init",
    "PixelFrame",
    "RegionStatistics",
    "Seeds",
    "Segmentation",
    "StationaryStop",
    "edge_indicator",
    "geodesic_flow",
    "gradient_magnitude",
    "grey_image",
    "hausdorff_distance",
    "initial_contours",
    "intersection_over_union",
    "inverse_gaussian_gradient",
    "label_mask",
    "segment",
]
