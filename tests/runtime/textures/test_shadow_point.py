"""Point-light shadows: shadowpoint's six cube-face maps (sfpx ... sfnz) rendered by six
automatic 90-degree shadow passes; the shader picks the face by the major axis of L.  A point
light above a plane with an occluder whose shadow crosses the seam of the +z and +x faces:
the shadowed region is the analytic central projection of the occluder."""

import numpy as np
import pytest

from runtime.ri import parse_rib_string
from runtime.textures.shadows import FACE_AXES, POINT_FACES, light_camera
from tests.runtime.textures.test_runtime_textures import render_textured

FACES = " ".join(f'"{face}" "{face[2:]}.shd"' for face in POINT_FACES)
SCENE = f"""
Option "shadow" "integer resolution" [128]
Format 64 64 1
PixelSamples 2 2
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -4 4 -4 4
WorldBegin
  LightSource "shadowpoint" 1 "from" [0 0 3] "intensity" 36 {FACES} "samples" 16 "width" 1 "bias" 0.05
  Surface "matte" "Kd" 1 "Ka" 0
  AttributeBegin
    Translate 0 0 6
    Polygon "P" [-4 4 0  4 4 0  4 -4 0  -4 -4 0]
  AttributeEnd
  AttributeBegin
    Translate 1.25 0 4.5
    Polygon "P" [-0.5 0.5 0  0.5 0.5 0  0.5 -0.5 0  -0.5 -0.5 0]
  AttributeEnd
WorldEnd
"""
PX = 64 / 8.0      # raster pixels per world unit (orthographic eye, ScreenWindow -4 4)


def raster(x):
    return int(round((x + 4.0) * PX))


def test_the_six_face_cameras_look_along_the_axes_with_90_degree_frusta():
    scene = parse_rib_string(SCENE)
    light = scene.lights[0]
    for face in POINT_FACES:
        camera, w2l = light_camera(scene, light, 32, f"{face[2:]}.shd")
        assert camera.projection == "perspective" and camera.fov == 90.0
        forward = np.array(FACE_AXES[face][0], np.float64)
        p = np.append(np.array([0.0, 0.0, 3.0]) + 2.0 * forward, 1.0) @ w2l   # 2 units along the axis
        np.testing.assert_allclose(p[:3], [0.0, 0.0, 2.0], atol=1e-12)


@pytest.fixture(scope="module")
def rendered():
    mp = pytest.MonkeyPatch()
    try:
        return render_textured(mp, parse_rib_string(SCENE))
    finally:
        mp.undo()


def test_six_automatic_cube_face_passes(rendered):
    _, atlas = rendered
    for face in POINT_FACES:
        e = atlas.entries[f"{face[2:]}.shd"]
        assert e.kind == "shadow" and e.levels[0].shape == (128, 128, 1)
    # The +z face sees the plane (light depth 3) and the occluder (1.5); -z sees nothing.
    pz = np.asarray(atlas.entries["pz.shd"].levels[0])[:, :, 0]
    assert np.isclose(pz.min(), 1.5, atol=0.02) and np.any(np.isclose(pz, 3.0, atol=0.02))
    assert np.asarray(atlas.entries["nz.shd"].levels[0]).min() >= 1e29


def test_the_shadow_is_the_analytic_projection_across_the_face_seam(rendered):
    result, _ = rendered
    ci = result.images["Ci"][..., 0]
    # Occluder x in [0.75, 1.75], y in [-0.5, 0.5] at light distance 1.5, the plane at 3:
    # the shadow is x in [1.5, 3.5], y in [-1, 1]; it crosses the +z/+x seam at x = 3.
    shadow = ci[raster(-0.8):raster(0.8), raster(1.9):raster(3.4)]
    assert shadow.max() < 0.02, shadow.max()
    lit = ci[raster(-0.8):raster(0.8), raster(-3.4):raster(-1.6)]     # the mirror image: lit
    assert lit.min() > 0.5
    beyond = ci[raster(1.3):raster(3.0), raster(1.9):raster(3.4)]      # |y| > 1: lit
    assert beyond.min() > 0.5
    # Edges within two pixels: the far edge x = 3.5 (in the +x face) on the middle row, the
    # side edges y = +-1 on the column x = 2.5 (+z face) and x = 3.25 (+x face).
    row = ci[raster(0.0)]
    far = raster(3.0) + int(np.argmax(row[raster(3.0):] > 0.5 * row[raster(3.8)]))
    assert abs(far - raster(3.5)) <= 2, far
    for x in (2.5, 3.25):
        col = ci[:, raster(x)]
        level = col[raster(1.6)]
        down = raster(0.0) + int(np.argmax(col[raster(0.0):] > 0.5 * level))
        up = raster(0.0) - int(np.argmax(col[raster(0.0)::-1] > 0.5 * level))
        assert abs(down - raster(1.0)) <= 2 and abs(up + 1 - raster(-1.0)) <= 2, (x, up, down)
