"""The image a segmentation reads: one grey value per pixel, checked before anything is computed."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow._image import _grey
from curveflow.errors import ImageError

FloatImage = npt.NDArray[np.float64]


def grey_image(image: npt.ArrayLike, *, channel_axis: int | None = None) -> FloatImage:
    """``image`` as a 2-D float64 array of grey values.

    A 2-D array is taken as it is (booleans as 0 and 1, uint8 and uint16 divided by their
    maximum, other integers scaled from their range to [0, 1], floats unchanged). A colour
    image is refused unless ``channel_axis`` names its channel axis, as in scikit-image; it is
    then converted by luminance, ``0.2125 R + 0.7154 G + 0.0721 B`` (ITU-R BT.709, the weights
    of ``skimage.color.rgb2gray``), an alpha channel multiplying it (transparent is black).

    >>> grey_image(np.zeros((2, 3, 3), np.uint8), channel_axis=-1).shape
    (2, 3)
    """
    array = np.asarray(image)
    if np.ma.is_masked(image):
        raise ImageError("the image is a masked array with masked pixels: fill them (.filled(value)) first")
    if channel_axis is None:
        if array.ndim != 2:
            hint = (
                "; for a colour image pass channel_axis=-1 (converted by luminance, as rgb2gray)"
                if array.ndim == 3 and array.shape[-1] in (3, 4)
                else ""
            )
            raise ImageError(f"the image must be a 2-D array of grey values, got shape {array.shape}{hint}")
    else:
        if array.ndim != 3:
            raise ImageError(
                f"channel_axis = {channel_axis} names a channel axis, but the image has shape {array.shape}"
            )
        try:
            array = np.moveaxis(array, channel_axis, -1)
        except np.exceptions.AxisError:
            raise ImageError(
                f"channel_axis = {channel_axis} is not an axis of an image of shape {array.shape}"
            ) from None
        if array.shape[-1] not in (1, 2, 3, 4):
            raise ImageError(
                f"the channel axis has {array.shape[-1]} channels: grey (1), grey and alpha (2), "
                "RGB (3) or RGBA (4) are converted"
            )
    values, _ = _grey(array)
    return np.ascontiguousarray(values, dtype=np.float64)


def contrast_range(values: FloatImage) -> float:
    """The span of grey values, refused when zero: a constant image has no boundary to find."""
    low, high = float(values.min()), float(values.max())
    if not high > low:
        raise ImageError(f"the image is constant (every pixel is {low:g}): there is no boundary to segment")
    return high - low


def noise_deviation(values: FloatImage) -> float:
    """The standard deviation of the image's pixel noise, from the image alone.

    The median absolute value of the mixed second difference ``[1, −2, 1] ⊗ [1, −2, 1]``
    (Immerkær's mask, whose response to white noise of variance ``σ²`` has variance ``36 σ²``),
    over ``6 / 1.4826`` (a Gaussian's median absolute value over its deviation). The mask is
    zero on any ``f(row) + g(col)``: on ramps and on edges along the pixel axes, so that of a
    piecewise-constant image only the corners and slanted edges answer, and the median does not
    hear those. An estimate from a segmentation's two sides counts every pixel it has wrong as
    noise (on ``binary_blobs(128, 0.15, 0.35)`` three to four times the noise, measured). An
    image narrower than the mask (3 pixels) has none to tell: 0.
    """
    if min(values.shape) < 3:
        return 0.0
    # In place, and the middle element by a partition (np.median copies and sorts twice): 1 ms
    # on 256 × 256 pixels against 3.5.
    rows = values[:-2] + values[2:]
    rows -= values[1:-1]
    rows -= values[1:-1]
    mixed = rows[:, :-2] + rows[:, 2:]
    mixed -= rows[:, 1:-1]
    mixed -= rows[:, 1:-1]
    flat = np.abs(mixed, out=mixed).ravel()
    middle = flat.size // 2
    flat.partition(middle)
    return float(flat[middle]) * 1.4826 / 6.0


def pixel_mask(name: str, mask: Any, shape: tuple[int, ...]) -> npt.NDArray[np.bool_]:
    """A boolean mask of the image's shape with at least one pixel set."""
    array = np.asarray(mask)
    if array.shape != shape:
        raise ImageError(f"{name} has shape {array.shape}, but the image has shape {shape}")
    if array.dtype.kind != "b":
        raise ImageError(f"{name} must be a boolean array (True inside), got dtype {array.dtype}")
    if not array.any():
        raise ImageError(f"{name} is empty: no pixel is True, so it marks no region to start from")
    return array
