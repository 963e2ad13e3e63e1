"""Camera image -> input of the perceptual field over (image x, image y, hue).

The image is shrunk to the field's resolution (area averaging), converted to HSV, and each cell's colour strength
(its saturation, where saturation and value exceed their minimum) is split linearly between the two nearest of
``hue_bins`` cyclic hue bins. Grey and dark things (table, arm) give no input; saturated objects and the hand do, about
equally whatever their hue and shading (shading lowers the value, not the saturation), so that the colour cue, not the
colour itself, decides which objects pass the perceptual field's threshold.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class RetinaParams:
    """Resolution of the perceptual field and the colour-strength thresholds."""

    width: int = 64
    height: int = 48
    hue_bins: int = 16
    min_saturation: float = 0.35
    min_value: float = 0.15

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.width, self.height, self.hue_bins)


def hue_of_rgb(rgb: tuple[int, int, int]) -> float:
    """Hue [deg, 0..360) of an RGB colour, as OpenCV computes it."""
    px = np.array([[rgb]], dtype=np.uint8)
    return float(cv2.cvtColor(px, cv2.COLOR_RGB2HSV)[0, 0, 0]) * 2.0


def hue_bin(hue_deg: float, bins: int) -> float:
    """Fractional hue-bin coordinate of a hue (bin k is centred on hue k * 360 / bins)."""
    return (hue_deg % 360.0) / 360.0 * bins


class Retina:
    """Preprocesses camera images into a (width, height, hue_bins) array, reusing its buffers.

    Per cell, the colour strength and the two hue bins with their weights are looked up by the cell's 8-bit
    saturation, value and hue (tables made once from the same expressions), and only cells with colour are written:
    a camera image is mostly grey table, and the output is cleared only where the last image wrote. ``share`` holds
    the same split without the strength (each coloured cell's two weights sum to one): how much of a cell's hue lies
    in each bin, whatever its saturation.
    """

    def __init__(self, params: RetinaParams = RetinaParams()):
        self.params = params
        self.out = np.zeros(params.shape)
        self.share = np.zeros(params.shape)  # each coloured cell's split between its two hue bins, without strength
        self._flat = self.out.reshape(-1)
        self._share_flat = self.share.reshape(-1)
        # Flat index of cell (x, y) in the (x, y, hue) array, in the row-major (y, x) order of the image.
        ys, xs = np.mgrid[0 : params.height, 0 : params.width]
        self._base = ((xs * params.height + ys) * params.hue_bins).reshape(-1)
        level = np.arange(256) / 255.0
        self._strength = level  # saturation as strength
        self._sat_ok = level >= params.min_saturation
        self._val_ok = level >= params.min_value
        pos = np.arange(180) / 180.0 * params.hue_bins  # OpenCV hue is 0..179 for 0..358 deg
        self._lo = np.floor(pos).astype(int) % params.hue_bins
        self._hi = (self._lo + 1) % params.hue_bins
        self._frac = pos - np.floor(pos)
        self._written = np.empty(0, dtype=int)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        p = self.params
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ValueError(f"retina: expected an HxWx3 uint8 RGB image, got {image.shape} {image.dtype}")
        small = cv2.resize(image, (p.width, p.height), interpolation=cv2.INTER_AREA)
        hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV).reshape(-1, 3)
        cells = np.flatnonzero(self._sat_ok[hsv[:, 1]] & self._val_ok[hsv[:, 2]])
        hue = hsv[cells, 0]
        strength, frac, base = self._strength[hsv[cells, 1]], self._frac[hue], self._base[cells]
        self._flat[self._written] = 0.0
        self._share_flat[self._written] = 0.0
        # Each cell's two hue bins are distinct, so plain fancy-index assignment adds nothing twice.
        lo, hi = base + self._lo[hue], base + self._hi[hue]
        self._flat[lo] = strength * (1.0 - frac)
        self._flat[hi] += strength * frac
        self._share_flat[lo] = 1.0 - frac
        self._share_flat[hi] += frac
        self._written = np.concatenate([lo, hi])
        return self.out
