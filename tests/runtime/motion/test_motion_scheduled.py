"""Moving and defocused frames under the region schedulers: the records' bounds and the
shaded grids' bounds include the sweep and the circle of confusion, so a frame cut into many
regions equals the unscheduled frame bit for bit; and transparency blurs as coverage does."""

import numpy as np

from runtime.ri import parse_rib_string
from tests.runtime.motion.motion_scenes import moving_square, render, trapezoid

SCENE = """Format 48 32 1
PixelSamples 4 4
Projection "perspective" "fov" 40
Shutter 0 1
DepthOfField 2.8 0.6 5
WorldBegin
  Surface "constant"
  AttributeBegin
    Color [1 0 0]
    Translate -0.6 0 4
    MotionBegin [0 1]
      Translate 0 0 0
      Translate 1.2 0.2 0
    MotionEnd
    Sphere 0.35 -0.35 0.35 360
  AttributeEnd
  AttributeBegin
    Color [0 1 0]
    Opacity [0.5 0.5 0.5]
    MotionBegin [0 0.5 1]
      Polygon "P" [-2 -1 9  0 -1 9  0 1 9  -2 1 9]
      Polygon "P" [-1 -1 8  1 -1 8  1 1 8  -1 1 8]
      Polygon "P" [0 -1 9  2 -1 9  2 1 9  0 1 9]
    MotionEnd
  AttributeEnd
WorldEnd"""


def test_regions_equal_the_whole_frame():
    whole = render(parse_rib_string(SCENE), scheduler="none").image
    buckets = render(parse_rib_string(SCENE), scheduler="bucket", bucket_size=8)
    assert buckets.stats.get("regions", 0) > 4
    assert whole[..., 3].sum() > 50
    assert np.array_equal(whole, buckets.image)


def test_transparent_motion_blur_scales_the_profile():
    scene = moving_square(8, extra="")
    text_opaque = render(scene).images["a"][..., 0].mean(axis=0)
    from tests.runtime.motion.motion_scenes import ORTHO
    half = 0.5
    transparent = parse_rib_string(ORTHO.format(w=32, h=8, ps=8, b=-half, t=half) + """
WorldBegin
  Surface "constant"
  Opacity [0.5 0.5 0.5]
  Translate 0 0 5
  MotionBegin [0 1]
    Translate -1 0 0
    Translate 1 0 0
  MotionEnd
  Polygon "P" [-0.25 -2 0  0.25 -2 0  0.25 2 0  -0.25 2 0]
WorldEnd""")
    profile = render(transparent).images["a"][..., 0].mean(axis=0)
    np.testing.assert_allclose(profile, 0.5 * text_opaque, atol=1e-6)
    assert np.max(np.abs(profile - 0.5 * trapezoid())) < 0.02
