"""The multi-device render keeps the one-device frame's effects: the Imager shader and the
``post`` hook run once on the assembled image, and stochastic motion blur (time and lens
samples hashed like the jitter) is the same whatever device renders a region."""

import numpy as np

import runtime
from runtime.multidevice import render_multidevice
from runtime.ri import parse_rib_string

IMAGER_SCENE = """Format 24 16 1
PixelSamples 2 2
Projection "perspective" "fov" 40
Imager "background" "color background" [1 0 0]
WorldBegin
  Surface "constant"
  Color [0 1 0]
  Translate -1.2 0 5
  Disk 0 0.5 360
  Translate 0.8 0.2 0
  Disk 0 0.5 360
  Translate 0.8 -0.4 0
  Disk 0 0.5 360
  Translate 0.8 0.2 0
  Disk 0 0.5 360
WorldEnd"""

MOTION_SCENE = """Format 48 12 1
PixelSamples 3 3
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -2 2 -0.5 0.5
Shutter 0 1
WorldBegin
  Surface "constant"
  Translate 0 0 5
  MotionBegin [0 1]
    Translate -1 0 0
    Translate 1 0 0
  MotionEnd
  Polygon "P" [-0.25 -2 0  0.25 -2 0  0.25 2 0  -0.25 2 0]
  Polygon "P" [0.75 -2 0  1.0 -2 0  1.0 2 0  0.75 2 0]
  Polygon "P" [-1.25 -2 0  -1.0 -2 0  -1.0 2 0  -1.25 2 0]
WorldEnd"""


def same(a, b):
    assert sorted(a.images) == sorted(b.images)
    for name in a.images:
        assert np.array_equal(a.images[name], b.images[name]), name


def test_imager_and_post_run_once_on_the_assembled_image():
    scene = parse_rib_string(IMAGER_SCENE)

    def post(images):
        return {k: v * 0.5 for k, v in images.items()}

    one = runtime.render(scene, write=False, post=post)
    two = render_multidevice(scene, "cpu,cpu", write=False, post=post, n_min=1)
    same(one, two)
    assert sum(d["rendered"] for d in two.stats["devices"]) > 1
    assert np.allclose(two.images["a"], 0.5)          # background imager, then post


def test_stochastic_motion_blur_on_two_devices_matches():
    scene = parse_rib_string(MOTION_SCENE)
    one = runtime.render(scene, write=False, motion="stochastic")
    two = render_multidevice(scene, ["cpu", "cpu"], write=False, motion="stochastic", n_min=1)
    same(one, two)
    assert sum(d["rendered"] for d in two.stats["devices"]) > 1
    alpha = one.images["a"][..., 0]
    assert 0 < alpha.mean() < 1 and np.any((alpha > 0) & (alpha < 1))    # blurred
