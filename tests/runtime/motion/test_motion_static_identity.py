"""Static frames are untouched: a MotionBegin block whose samples are all the same is
bit-identical to no block (transform and deformation), and so is a Shutter without motion."""

import numpy as np
import pytest

from runtime.ri import parse_rib_string
from tests.runtime.motion.motion_scenes import render

HEAD = """Format 40 30 1
PixelSamples 3 3
Projection "perspective" "fov" 40
Shutter 0 1
WorldBegin
  LightSource "distantlight" 1 "from" [0 0 0] "to" [0 0.3 1]
  Surface "plastic"
  Translate 0 0 5
"""
POLY = 'Polygon "P" [-1 -1 0.5  1 -1 0  1 1 0  -1 1 0.2] "Cs" [1 0 0  0 1 0  0 0 1  1 1 1]'


@pytest.mark.parametrize("body", [
    "MotionBegin [0 1]\nTranslate 0.1 0 0\nTranslate 0.1 0 0\nMotionEnd\n" + POLY,
    "Translate 0.1 0 0\nMotionBegin [0 0.5 1]\n" + "\n".join([POLY] * 3) + "\nMotionEnd",
])
def test_identical_motion_samples_are_bit_identical_to_no_motion(body):
    static = render(parse_rib_string(HEAD + "Translate 0.1 0 0\n" + POLY + "\nWorldEnd")).image
    moving = render(parse_rib_string(HEAD + body + "\nWorldEnd")).image
    assert static[..., 3].sum() > 100
    assert np.array_equal(static, moving)


def test_a_real_motion_changes_the_image():
    static = render(parse_rib_string(HEAD + POLY + "\nWorldEnd")).image
    moving = render(parse_rib_string(
        HEAD + "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.3 0 0\nMotionEnd\n" + POLY + "\nWorldEnd")).image
    assert not np.array_equal(static, moving)
