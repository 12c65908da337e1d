"""Small scenes shared by the motion blur / depth of field tests."""

from __future__ import annotations

import math

import numpy as np

import runtime
from runtime.ri import parse_rib_string

ORTHO = """
Format {w} {h} 1
PixelSamples {ps} {ps}
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -2 2 {b} {t}
Shutter 0 1
"""


def moving_square(ps: int, w: int = 32, h: int = 8, extra: str = "") -> object:
    """A 0.5 x 1 square moving from x = -1 to x = +1 over the shutter, orthographic view of
    x in [-2, 2] (8 pixels per unit)."""
    half = 2.0 * h / w
    return parse_rib_string(ORTHO.format(w=w, h=h, ps=ps, b=-half, t=half) + extra + """
WorldBegin
  Surface "constant"
  Translate 0 0 5
  MotionBegin [0 1]
    Translate -1 0 0
    Translate 1 0 0
  MotionEnd
  Polygon "P" [-0.25 -2 0  0.25 -2 0  0.25 2 0  -0.25 2 0]
WorldEnd
""")


def trapezoid(w: int = 32, units: float = 4.0, width: float = 0.5, travel: float = 2.0,
              steps: int = 4000) -> np.ndarray:
    """Analytic time-averaged coverage of each pixel column: the box filter of the square
    swept from centre -travel/2 to +travel/2 (a trapezoid), integrated numerically."""
    edges = np.linspace(-units / 2, units / 2, w + 1)
    t = (np.arange(steps) + 0.5) / steps
    centre = -travel / 2 + travel * t
    lo = np.maximum(edges[:-1][None, :], (centre - width / 2)[:, None])
    hi = np.minimum(edges[1:][None, :], (centre + width / 2)[:, None])
    return (np.clip(hi - lo, 0, None) / (edges[1] - edges[0])).mean(axis=0)


def render(scene, **kw):
    kw.setdefault("write", False)
    return runtime.render(scene, **kw)


def coc_diameter_pixels(fstop: float, f: float, zf: float, z: float, xres: int, fov: float) -> float:
    """Thin-lens circle of confusion (Potmesil and Chakravarty 1981) in pixels: on the film
    ``c = A f |z - zf| / (z (zf - f))`` with aperture ``A = f / fstop`` (RISpec lens radius
    f / (2 fstop)); the film at the image distance ``v = f zf / (zf - f)`` maps to screen
    tangents by 1 / v and the screen half-width tan(fov/2) spans xres / 2 pixels."""
    A = f / fstop
    c = A * f * abs(z - zf) / (z * (zf - f))
    v = f * zf / (zf - f)
    return c / v * (xres / 2) / math.tan(math.radians(fov) / 2)
