"""Bad motion blocks give one-line errors at the offending request, and a motion block
records a moving primitive."""

import io

import numpy as np
import pytest

from runtime.ri import RibError, parse_rib_string

W = "WorldBegin\n"
SQUARE = 'Polygon "P" [0 0 0 1 0 0 1 1 0 0 1 0]'


@pytest.mark.parametrize("text,needle", [
    (W + "MotionBegin [1 0]\n", "MotionBegin times must be increasing"),
    (W + "MotionBegin [0 0]\n", "MotionBegin times must be increasing"),
    (W + "MotionBegin []\n", "MotionBegin needs at least one time"),
    (W + "MotionBegin [0 1]\nTranslate 1 0 0\nScale 1 1 1\n", "inside a motion block of Translate"),
    (W + "MotionBegin [0 1]\nTranslate 1 0 0\nMotionEnd\n", "motion block has 1 samples for 2 times"),
    (W + "MotionBegin [0 1]\nTranslate 1 0 0\nTranslate 1 0 0\nTranslate 1 0 0\n", "too many motion samples"),
    (W + "MotionBegin [0 1]\nMotionBegin [0 1]\n", "MotionBegin inside a motion block"),
    (W + "MotionBegin [0 1]\n" + SQUARE + '\nPolygon "P" [0 0 0 1 0 0 1 1 0]\nMotionEnd\n',
     "different primitive variables or sizes"),
    (W + "MotionBegin [0 1]\nSphere 1 -1 1 360\nSphere 2 -2 2 360\nMotionEnd\n",
     "changes 'radius'"),
])
def test_bad_motion_blocks_are_one_line_errors(text, needle):
    with pytest.raises(RibError) as info:
        parse_rib_string(text + "WorldEnd\n", "m.rib", error_handler="abort", stream=io.StringIO())
    line = info.value.format()
    assert needle in line and "\n" not in line and line.startswith("m.rib:"), line


def test_transform_motion_is_recorded_per_primitive():
    s = parse_rib_string(W + "MotionBegin [0 0.5 1]\nTranslate 0 0 0\nTranslate 1 0 0\n"
                         "Translate 3 0 0\nMotionEnd\nScale 2 2 2\n" + SQUARE + "\nWorldEnd")
    (prim,) = s.primitives
    assert prim.motion.times == (0.0, 0.5, 1.0)
    np.testing.assert_allclose([x[3, 0] for x in prim.motion.xforms], [0, 1, 3])
    np.testing.assert_allclose(prim.motion.xforms[2][0, 0], 2.0)     # later concats apply
    np.testing.assert_array_equal(prim.object_to_camera, prim.motion.xforms[0])


def test_attribute_end_restores_the_static_transform():
    s = parse_rib_string(W + "AttributeBegin\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\n"
                         "MotionEnd\n" + SQUARE + "\nAttributeEnd\n" + SQUARE + "\nWorldEnd")
    assert s.primitives[0].motion is not None and s.primitives[1].motion is None


def test_unknown_motion_method_is_a_one_line_render_error():
    from runtime.renderer import RenderError, render
    from tests.runtime.motion.motion_scenes import moving_square
    with pytest.raises(RenderError, match='unknown motion method "blurry"'):
        render(moving_square(2, extra='Option "render" "string motionmethod" ["blurry"]\n'), write=False)


def test_camera_motion_before_world_moves_every_primitive():
    s = parse_rib_string("MotionBegin [0 1]\nTranslate 0 0 5\nTranslate 1 0 5\nMotionEnd\n"
                         + W + SQUARE + "\nIdentity\n" + SQUARE + "\nWorldEnd")
    moving, reset = s.primitives
    np.testing.assert_allclose([x[3, 0] for x in moving.motion.xforms], [0, 1])
    assert reset.motion is None
