"""Motion blur against analytic motion: a square moving across the shutter.

A 0.5-unit-wide square translating 2 units over the shutter (MotionBegin around Translate,
transform blur), seen orthographically at 8 pixels per unit with a 1-pixel box filter: each
pixel's time-averaged coverage is the box filter of the swept square, a trapezoid (ramps
of 0.5 units, plateau 0.25).  With 8 x 8 subpixels (64 distinct times) the row-averaged
profile must match it to 0.03 (noise of 64 jittered samples per pixel, 8 rows averaged:
about 0.01); the static square (no shutter) must not match it, so the test can fail.
"""

import numpy as np
import pytest

from tests.runtime.motion.motion_scenes import moving_square, render, trapezoid

TOLERANCE = 0.03


@pytest.mark.parametrize("method", ["stochastic", "accumulate"])
def test_moving_square_profile_is_the_box_filtered_sweep(method):
    result = render(moving_square(8), motion=method)
    profile = result.images["a"][..., 0].mean(axis=0)
    expected = trapezoid()
    assert np.max(np.abs(profile - expected)) < TOLERANCE, np.round(profile - expected, 3)
    assert abs(profile.sum() - expected.sum()) < 0.05 * expected.sum()


def test_a_closed_shutter_gives_the_unblurred_square_at_shutter_open():
    scene = moving_square(8, extra="Shutter 0 0\n")
    profile = render(scene).images["a"][..., 0].mean(axis=0)
    assert np.max(np.abs(profile - trapezoid())) > 0.5        # the same check fails
    assert profile[6:10].min() == 1.0 and profile[11:].max() == 0.0 and profile[:5].max() == 0.0


def test_deformation_blur_matches_transform_blur():
    """The same motion as moving P (MotionBegin around the Polygon)."""
    from runtime.ri import parse_rib_string
    scene = parse_rib_string("""
Format 32 8 1
PixelSamples 8 8
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -2 2 -0.5 0.5
Shutter 0 1
WorldBegin
  Surface "constant"
  Translate 0 0 5
  MotionBegin [0 0.5 1]
    Polygon "P" [-1.25 -2 0  -0.75 -2 0  -0.75 2 0  -1.25 2 0]
    Polygon "P" [-0.25 -2 0  0.25 -2 0  0.25 2 0  -0.25 2 0]
    Polygon "P" [0.75 -2 0  1.25 -2 0  1.25 2 0  0.75 2 0]
  MotionEnd
WorldEnd""")
    assert scene.primitives[0].motion.times == (0.0, 0.5, 1.0)
    profile = render(scene).images["a"][..., 0].mean(axis=0)
    assert np.max(np.abs(profile - trapezoid())) < TOLERANCE
