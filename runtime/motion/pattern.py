"""The prototype pattern of sample times and lens positions (Cook 1986; paper 5.5).

Every subpixel gets one of ``T`` distinct values ``(t, lens u, lens v)``: ``T`` is the
number of subpixels per pixel capped at :data:`MAX_VALUES`.  Times are stratified over the
shutter (value k in stratum k), lens positions are Hammersley points (k/T, radical
inverse of k) mapped to the unit disk by Shirley's concentric map and paired with the times
through a fixed random permutation (so time and lens are uncorrelated).  The value of
subpixel (gx, gy) (global subpixel coordinates) is ``(rank[local] + h(pixel)) mod T``: a
fixed random permutation of the pixel's subpixels plus a per-pixel hash shift, so every
pixel sees every value (when it has at least T subpixels) and neighbouring pixels differ.
Both methods of :mod:`runtime.motion.render` use this one table, so they converge to the
same image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from runtime.sampling.jitter import hash3_np

MAX_VALUES = 64
SEED = 0x5EED


def _radical_inverse2(k: np.ndarray) -> np.ndarray:
    out = np.zeros(k.shape, np.float64)
    scale = 0.5
    k = k.copy()
    while np.any(k):
        out += (k & 1) * scale
        k >>= 1
        scale *= 0.5
    return out


def concentric_disk(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shirley-Chiu map of [0, 1)^2 onto the unit disk (area preserving)."""
    x, y = 2.0 * a - 1.0, 2.0 * b - 1.0
    r = np.where(np.abs(x) > np.abs(y), x, y)
    phi = np.where(np.abs(x) > np.abs(y), (math.pi / 4) * y / np.where(x == 0, 1, x),
                   math.pi / 2 - (math.pi / 4) * x / np.where(y == 0, 1, y))
    phi = np.where((x == 0) & (y == 0), 0.0, phi)
    return r * np.cos(phi), r * np.sin(phi)


@dataclass(frozen=True)
class Pattern:
    """``values``: (T, 3) float64 rows (time, lens u, lens v), lens in the unit disk;
    ``xs``, ``ys`` subpixels per pixel."""

    values: np.ndarray
    xs: int
    ys: int
    rank: np.ndarray

    @property
    def count(self) -> int:
        return int(self.values.shape[0])

    def slots(self, gx0: int, gy0: int, width: int, height: int) -> np.ndarray:
        """Value index of every subpixel of the ``height x width`` block from global
        (gx0, gy0): int32 (height * width,), row-major (the framebuffer's order)."""
        gy, gx = np.mgrid[gy0:gy0 + height, gx0:gx0 + width]
        px, py = np.floor_divide(gx, self.xs), np.floor_divide(gy, self.ys)
        local = np.mod(gy, self.ys) * self.xs + np.mod(gx, self.xs)
        shift = hash3_np(px, py, SEED).reshape(px.shape) % np.uint32(self.count)
        return ((self.rank[local] + shift.astype(np.int64)) % self.count).astype(np.int32).reshape(-1)


def pattern_for(camera, max_values: int = MAX_VALUES) -> Pattern:
    """The frame's pattern (depends only on PixelSamples and the shutter)."""
    xs, ys = (max(1, int(round(float(s)))) for s in camera.pixel_samples)
    n = xs * ys
    T = max(1, min(n, int(max_values)))
    rng = np.random.RandomState(SEED)
    k = np.arange(T)
    open_, close = (float(v) for v in camera.shutter)
    close = max(open_, close)
    strata = (k + rng.uniform(0.0, 1.0, T)) / T
    times = open_ + strata * (close - open_)
    a = (k + 0.5) / T
    b = _radical_inverse2(k.astype(np.int64)) + 0.5 / T
    b = np.mod(b, 1.0)
    lu, lv = concentric_disk(a, b)
    lens = rng.permutation(T)
    values = np.stack([times, lu[lens], lv[lens]], axis=1)
    rank = rng.permutation(n).astype(np.int64)
    return Pattern(values, xs, ys, rank)
