"""The texture stage end to end: txmake, the loader's kinds and wraps, textured and shadowed renders."""

import os
import subprocess
import sys
import warnings

import numpy as np
import OpenImageIO as oiio
import pytest

from runtime.ri import parse_rib_string
from runtime.textures import atlas_for, make_texture, read_image, write_shadow_map
from runtime.textures.txmake import TxmakeError

import runtime
import runtime.renderer as renderer


def write_image(path, pixels):
    a = np.ascontiguousarray(np.asarray(pixels, dtype=np.float32))
    if a.ndim == 2:
        a = a[:, :, None]
    spec = oiio.ImageSpec(a.shape[1], a.shape[0], a.shape[2], "float")
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    out.write_image(a)
    out.close()


def render_textured(monkeypatch, scene, **kwargs):
    """runtime.render (which builds the frame's atlas with atlas_for); returns the result and
    the atlas of the outer frame (shadow passes build their own, earlier)."""
    import runtime.textures as textures
    original = textures.atlas_for
    atlases = []

    def capture(*args, **kw):
        atlas = original(*args, **kw)
        atlases.append(atlas)
        return atlas

    monkeypatch.setattr(textures, "atlas_for", capture)
    result = runtime.render(scene, write=False, **kwargs)
    return result, atlases[-1] if atlases else None


def checker(n=8, size=64):
    y, x = np.mgrid[0:size, 0:size] // (size // n)
    return np.repeat(((x + y) % 2).astype(np.float32)[:, :, None], 3, axis=2)


def test_txmake_round_trip_is_tiled_and_mipmapped(tmp_path):
    src, dst = tmp_path / "a.tif", tmp_path / "a.tx"
    image = np.random.default_rng(1).random((32, 64, 3)).astype(np.float32)
    write_image(src, image)
    make_texture(str(src), str(dst), swrap="clamp", twrap="black")
    inp = oiio.ImageInput.open(str(dst))
    spec = inp.spec()
    assert spec.tile_width > 0 and spec.getattribute("wrapmodes") == "clamp,black"
    sizes = []
    while inp.seek_subimage(0, len(sizes)):
        sizes.append((inp.spec().width, inp.spec().height))
    np.testing.assert_allclose(inp.seek_subimage(0, 0) and inp.read_image(format="float"), image, atol=1e-6)
    inp.close()
    assert sizes[0] == (64, 32) and sizes[-1] == (1, 1) and len(sizes) == 7


def test_txmake_cli_errors_are_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "runtime.textures.txmake", str(tmp_path / "no.tif"),
                          str(tmp_path / "o.tx")], capture_output=True, text=True)
    assert run.returncode == 1 and run.stderr.count("\n") == 1 and "no such file" in run.stderr
    with pytest.raises(TxmakeError, match="wrap mode"):
        make_texture(str(tmp_path / "no.tif"), str(tmp_path / "o.tx"), swrap="mirror")


def test_loader_kinds_and_wraps(tmp_path):
    write_image(tmp_path / "img.tif", checker())
    make_texture(str(tmp_path / "img.tif"), str(tmp_path / "c.tx"), "clamp", "periodic")
    make_texture(str(tmp_path / "img.tif"), str(tmp_path / "env.tx"), kind="latlong")
    write_shadow_map(str(tmp_path / "d.shad"), np.full((4, 4), 2.0), np.eye(4), np.eye(4))
    write_shadow_map(str(tmp_path / "depth.zfile"), np.full((2, 2), 3.0), np.eye(4) * 2, np.eye(4))
    scene = parse_rib_string(f'Option "searchpath" "texture" ["{tmp_path}"]\n'
                             'MakeTexture "img.tif" "job.tx" "black" "clamp" "box" 1 1\n'
                             'MakeShadow "depth.zfile" "job.shad"\n'
                             'WorldBegin\nWorldEnd\n')
    atlas = atlas_for(scene, ["world", "c.tx", "env.tx", "d.shad", "job.tx", "img.tif", "job.shad"], scene.camera)
    assert atlas.entries["job.shad"].kind == "shadow"
    np.testing.assert_allclose(atlas.entries["job.shad"].world_to_ndc, np.eye(4) * 2)
    np.testing.assert_allclose(atlas.entries["job.shad"].levels[0], 3.0)
    e = atlas.entries
    assert (e["c.tx"].kind, e["c.tx"].swrap, e["c.tx"].twrap) == ("texture", "clamp", "periodic")
    assert len(e["c.tx"].levels) == 7                       # the file's own levels
    assert e["env.tx"].kind == "environment" and e["d.shad"].kind == "shadow"
    assert (e["job.tx"].kind, e["job.tx"].swrap, e["job.tx"].twrap) == ("texture", "black", "clamp")
    assert os.path.isfile(tmp_path / "job.tx")              # made next to its input
    assert (e["img.tif"].kind, len(e["img.tif"].levels)) == ("texture", 7)   # atlas-built chain
    assert "world" not in atlas
    assert read_image(str(tmp_path / "c.tx")) is read_image(str(tmp_path / "c.tx"))   # cached


def test_loader_warns_once_per_missing_or_corrupt_map(tmp_path):
    (tmp_path / "bad.tx").write_text("not an image")
    scene = parse_rib_string(f'Option "searchpath" "texture" ["{tmp_path}"]\nWorldBegin\nWorldEnd\n')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert atlas_for(scene, ["gone.tx", "bad.tx", "gone.tx"], scene.camera) is None
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2 and "gone.tx" in messages[0] and "bad.tx" in messages[1]


PLANE = """
Format 64 64 1
PixelSamples 2 2
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -1 1 -1 1
WorldBegin
  LightSource "ambientlight" 1 "intensity" 1
  Surface "paintedplastic" "texturename" "{name}" "Ka" 1 "Kd" 0 "Ks" 0
  Translate 0 0 5
  Polygon "P" [-1 1 0  1 1 0  1 -1 0  -1 -1 0] "st" [0 0  1 0  1 1  0 1]
WorldEnd
"""


def test_paintedplastic_renders_the_checker(tmp_path, monkeypatch):
    write_image(tmp_path / "checker.tif", checker(n=4, size=64))
    make_texture(str(tmp_path / "checker.tif"), str(tmp_path / "checker.tx"))
    scene = parse_rib_string(f'Option "searchpath" "texture" ["{tmp_path}"]\n' + PLANE.format(name="checker.tx"))
    result, atlas = render_textured(monkeypatch, scene)
    ci = result.images["Ci"][..., 0]
    # 4x4 squares of 16 pixels; (s, t) = (0, 0) at the top-left, black there.
    for i in range(4):
        for j in range(4):
            block = ci[16 * i + 4:16 * i + 12, 16 * j + 4:16 * j + 12]
            assert np.allclose(block, float((i + j) % 2), atol=0.02), (i, j, block.mean())


def test_small_texture_memory_renders_the_same_image_through_the_tile_cache(tmp_path, monkeypatch):
    """Option "limits" "texturememory" [KB] puts a device tile cache in front of the atlas
    (paper 5.2): a pool far smaller than the texture gives the resident image, bit for bit."""
    write_image(tmp_path / "checker.tif", checker(n=8, size=256))
    make_texture(str(tmp_path / "checker.tif"), str(tmp_path / "checker.tx"))
    text = f'Option "searchpath" "texture" ["{tmp_path}"]\n' + PLANE.format(name="checker.tx")
    # The device tile cache belongs to the GPU-style backends (llvm shades in host memory).
    resident, _ = render_textured(monkeypatch, parse_rib_string(text), backend="warp")
    cached, _ = render_textured(monkeypatch, parse_rib_string('Option "limits" "texturememory" [96]\n' + text),
                                backend="warp")
    assert cached.stats["texture_fetches"] > 0 and cached.stats["texture_reruns"] > 0
    for name in resident.images:
        assert np.array_equal(resident.images[name], cached.images[name]), name


def test_missing_texture_warns_once_and_renders_the_fill(tmp_path, monkeypatch):
    scene = parse_rib_string(f'Option "searchpath" "texture" ["{tmp_path}"]\n' + PLANE.format(name="nothere.tx"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result, atlas = render_textured(monkeypatch, scene)
    hits = [w for w in caught if "nothere.tx" in str(w.message)]
    assert len(hits) == 1 and atlas is None
    np.testing.assert_allclose(result.images["Ci"][8:56, 8:56], 0.0, atol=1e-6)   # texture() fill 0


SHADOW_SCENE = """
Format 64 64 1
PixelSamples 2 2
PixelFilter "box" 1 1
Projection "orthographic"
ScreenWindow -2 2 -2 2
WorldBegin
  LightSource "shadowspot" 1 "from" [0 0 0] "to" [0 0 1] "coneangle" 0.7 "conedeltaangle" 0.01
      "intensity" 36 "shadowname" "auto.shad" "samples" 16 "width" 1 "bias" 0.05
  Surface "matte" "Kd" 1 "Ka" 0
  AttributeBegin
    Translate 0 0 6
    Polygon "P" [-2 2 0  2 2 0  2 -2 0  -2 -2 0]
  AttributeEnd
  AttributeBegin
    Translate 0 0 3
    Polygon "P" [-0.5 0.5 0  0.5 0.5 0  0.5 -0.5 0  -0.5 -0.5 0]
  AttributeEnd
WorldEnd
"""


def test_shadowspot_automatic_shadow_pass_darkens_the_umbra(monkeypatch):
    scene = parse_rib_string(SHADOW_SCENE)
    result, atlas = render_textured(monkeypatch, scene)
    assert atlas is not None and atlas.entries["auto.shad"].kind == "shadow"
    ci = result.images["Ci"][..., 0]
    # Orthographic eye at the light: the occluder (z = 3, half-size 0.5) covers |x|,|y| < 0.5,
    # its shadow on the plane (z = 6) is the central projection: |x|,|y| < 1.0 on the plane,
    # which the eye sees at the same (x, y): raster 16 px per unit.  The occluder itself is
    # lit; the plane ring 1.0 < r < 2 is lit too (the cone reaches tan(0.7) * 6 = 5.05).
    px = 64 / 4.0

    def raster(x):
        return int(round((x + 2.0) * px))

    occluder = ci[raster(-0.45):raster(0.45), raster(-0.45):raster(0.45)]
    assert occluder.min() > 0.5
    # Plane points in the shadow but outside the occluder's image: 0.5 < |x| < 1.0.
    band = ci[raster(-0.2):raster(0.2), raster(0.6):raster(0.9)]
    assert band.max() < 0.02, band.max()
    lit = ci[raster(-0.2):raster(0.2), raster(1.2):raster(1.8)]
    assert lit.min() > 0.5
    # The edge: the shadow boundary at |x| = 1.0 (raster 16 and 48) within a couple of pixels,
    # along the middle row and column (first pixel above half the lit level, walking out).
    for line in (ci[32], ci[:, 32]):
        level = line[raster(1.2)]
        right = raster(0.55) + int(np.argmax(line[raster(0.55):] > 0.5 * level))
        left = raster(-0.55) - int(np.argmax(line[raster(-0.55)::-1] > 0.5 * level))
        assert abs(right - raster(1.0)) <= 2 and abs(left + 1 - raster(-1.0)) <= 2, (left, right)


def test_distant_shadow_map_depth_matches_its_matrices():
    from runtime.textures import render_shadow_map
    scene = parse_rib_string(SHADOW_SCENE.replace('LightSource "shadowspot"', 'LightSource "distantlight"')
                             .replace('"coneangle" 0.7 "conedeltaangle" 0.01', '')
                             .replace('"shadowname" "auto.shad" "samples" 16 "width" 1 "bias" 0.05', ''))
    depth, w2ndc, w2c = render_shadow_map(scene, scene.lights[0], 32)
    world = np.array([[0.0, 0.0, 3.0, 1.0], [1.5, 1.5, 6.0, 1.0], [-1.5, -1.5, 6.0, 1.0]])
    for p in world:
        h = p @ w2ndc
        s, t = h[0] / h[3], h[1] / h[3]
        assert 0 < s < 1 and 0 < t < 1
        z = (p @ w2c)[2]
        assert depth[int(t * 32), int(s * 32)] == pytest.approx(z, abs=1e-3)


def test_shadow_pass_is_independent_of_the_eye():
    """Primitives are re-expressed from the eye's camera to the light's: moving the eye
    (a camera transform before WorldBegin) leaves the shadow map unchanged."""
    from runtime.textures import render_shadow_map
    plain = parse_rib_string(SHADOW_SCENE)
    moved = parse_rib_string(SHADOW_SCENE.replace("WorldBegin", "Rotate 25 0 1 0\nTranslate 0.5 -0.2 1\nWorldBegin", 1))
    assert not np.allclose(moved.world_to_camera, np.eye(4))
    a = render_shadow_map(plain, plain.lights[0], 64)
    b = render_shadow_map(moved, moved.lights[0], 64)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-4, atol=1e-4)
    assert set(np.unique(np.round(a[0], 3))) == {3.0, 6.0, np.float32(1e30)}


def test_makeshadow_without_its_zfile_falls_back_to_a_shadow_pass():
    scene = parse_rib_string('MakeShadow "missing.zfile" "auto.shad"\n' + SHADOW_SCENE)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        atlas = atlas_for(scene, ["auto.shad"], scene.camera, shadow_resolution=32)
    assert [w for w in caught if "missing.zfile" in str(w.message)]
    assert atlas.entries["auto.shad"].kind == "shadow" and atlas.entries["auto.shad"].levels[0].shape == (32, 32, 1)
