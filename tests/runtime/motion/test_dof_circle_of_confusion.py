"""Depth of field: a small disk off the focal plane spreads over the thin-lens circle of
confusion (RISpec DepthOfField fstop focallength focaldistance; lens radius = focallength /
(2 fstop)).

The image of a point through a thin lens is a uniform disk of diameter D; its second moment
about the centroid is D^2 / 8.  Measured from the alpha image (a disk of radius rho adds
rho^2 / 2, the pixel box 1/6), D must match ``|A f (z - zf)| / (z (zf - f))`` converted to
pixels within 5 %; a disk on the focal plane stays sharp."""

import math

import numpy as np
import pytest

from runtime.ri import parse_rib_string
from tests.runtime.motion.motion_scenes import coc_diameter_pixels, render

W, FOV = 96, 40.0


def _radius(z):
    """Disk radius giving about 2.2 pixels at depth z (enough samples hit it: ~1000)."""
    return z / 60.0


def _scene(z, dof="DepthOfField 1.0 1.0 6"):
    return parse_rib_string(f"""Format {W} {W} 1
PixelSamples 8 8
PixelFilter "box" 1 1
Projection "perspective" "fov" {FOV}
{dof}
WorldBegin
 Surface "constant"
 Translate 0 0 {z}
 Disk 0 {_radius(z)} 360
WorldEnd""")


def _second_moment(alpha):
    a = alpha.astype(np.float64)
    ys, xs = np.mgrid[0:W, 0:W] + 0.5
    m = a.sum()
    cx, cy = (a * xs).sum() / m, (a * ys).sum() / m
    return (a * ((xs - cx) ** 2 + (ys - cy) ** 2)).sum() / m, m


@pytest.mark.parametrize("z", [3.0, 15.0])
def test_coc_diameter_matches_thin_lens_optics(z):
    var, mass = _second_moment(render(_scene(z), scheduler="none").images["a"][..., 0])
    rho = _radius(z) / z * (W / 2) / math.tan(math.radians(FOV) / 2)
    diameter = math.sqrt(8.0 * max(var - rho * rho / 2 - 1.0 / 6.0, 0.0))
    expected = coc_diameter_pixels(1.0, 1.0, 6.0, z, W, FOV)
    assert abs(diameter - expected) < 0.05 * expected, (diameter, expected)
    sharp, sharp_mass = _second_moment(render(_scene(z, dof=""), scheduler="none").images["a"][..., 0])
    assert abs(mass - sharp_mass) < 0.05 * sharp_mass           # defocus keeps the energy
    assert sharp < var / 4


def test_in_focus_disk_stays_sharp():
    defocused, _ = _second_moment(render(_scene(6.0)).images["a"][..., 0])
    sharp, _ = _second_moment(render(_scene(6.0, dof="")).images["a"][..., 0])
    assert abs(defocused - sharp) < 0.05 * sharp + 0.05
