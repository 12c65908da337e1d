"""textureinfo() in the renderer, answered at compile time from the real files (RISpec 15.8,
PRMan's fields): "resolution" float[2], "channels" float, "type" "texture" / "environment" /
"shadow", "viewingmatrix" / "projectionmatrix" of shadow maps, "exists"; 1 when the map is
found, 0 (the variable unchanged) when it is missing.  A corpus-style probe shader writes the
answers to AOVs; a file rewritten between renders gives the new answers (the compiled
pipeline's folded answers are re-checked)."""

import os
import time

import numpy as np
import pytest

import runtime
from runtime.ri import parse_rib_string
from runtime.textures import make_texture, write_shadow_map
from runtime.textures.info import TextureInfo
from tests.runtime.textures.test_runtime_textures import write_image

PROBE = """
/* exercises: textureinfo() of a texture, an environment, a shadow file, an automatic shadow map and a missing name */
surface texinfo_probe(string texname = ""; string envname = ""; string shadname = "";
                      string autoname = ""; string missing = "";
                      output varying color info_tex = 0; output varying color info_env = 0;
                      output varying color info_shad = 0; output varying color info_type = 0;
                      output varying color info_found = 0; output varying color info_view = 0;
                      output varying color info_proj = 0; output varying color info_auto = 0)
{
    uniform float res[2] = {-1, -1};
    uniform float ch = -1, ex = -1;
    uniform float found = textureinfo(texname, "resolution", res);
    found += textureinfo(texname, "channels", ch);
    found += textureinfo(texname, "exists", ex);
    uniform string ty = "", ety = "", sty = "", aty = "";
    found += textureinfo(texname, "type", ty);
    info_tex = color(res[0], res[1], ch);

    uniform float eres[2] = {-1, -1};
    uniform float ech = -1;
    textureinfo(envname, "resolution", eres);
    textureinfo(envname, "channels", ech);
    textureinfo(envname, "type", ety);
    info_env = color(eres[0], eres[1], ech);

    uniform float sres[2] = {-1, -1};
    uniform float sch = -1;
    uniform matrix view = 1, proj = 1;
    textureinfo(shadname, "resolution", sres);
    textureinfo(shadname, "channels", sch);
    textureinfo(shadname, "type", sty);
    uniform float mfound = textureinfo(shadname, "viewingmatrix", view);
    mfound += textureinfo(shadname, "projectionmatrix", proj);
    info_shad = color(sres[0], sres[1], sch);
    info_view = color(comp(view, 3, 0), comp(view, 3, 1), comp(view, 0, 0));
    info_proj = color(comp(proj, 0, 0), comp(proj, 1, 1), mfound);

    uniform float mres[2] = {7, 7};
    uniform float nfound = textureinfo(missing, "resolution", mres);
    uniform float tfound = textureinfo(texname, "nosuchfield", ex);
    info_found = color(found + ex, nfound + tfound, mres[0]);
    info_type = color(ty == "texture" ? 1 : 0, ety == "environment" ? 1 : 0, sty == "shadow" ? 1 : 0);

    uniform float ares[2] = {-1, -1};
    uniform float afound = textureinfo(autoname, "resolution", ares);
    textureinfo(autoname, "type", aty);
    info_auto = color(ares[0], aty == "shadow" ? 1 : 0, afound);
    Ci = Cs;
    Oi = 1;
}
"""

VIEW = np.eye(4)
VIEW[3, :3] = (0.25, -0.5, 2.0)
PROJ = np.diag([0.5, -0.5, 1.0, 1.0])

SCENE = """
Option "searchpath" "texture" ["{folder}"]
Option "searchpath" "shader" ["{folder}"]
Option "shadow" "integer resolution" [48]
Format 8 8 1
PixelSamples 1 1
PixelFilter "box" 1 1
Display "probe" "null" "rgba,info_tex,info_env,info_shad,info_type,info_found,info_view,info_proj,info_auto"
Projection "orthographic"
WorldBegin
  LightSource "shadowspot" 1 "from" [0 0 0] "to" [0 0 1] "coneangle" 0.5 "shadowname" "auto.shad"
  Surface "texinfo_probe" "string texname" "grid.tx" "string envname" "sky.tx" "string shadname" "key.shad"
          "string autoname" "auto.shad" "string missing" "nothere.tx"
  Translate 0 0 5
  Polygon "P" [-2 2 0  2 2 0  2 -2 0  -2 -2 0]
WorldEnd
"""


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "texinfo_probe.sl").write_text(PROBE)
    write_image(tmp_path / "grid.tif", np.random.default_rng(0).random((40, 96, 4)))
    make_texture(str(tmp_path / "grid.tif"), str(tmp_path / "grid.tx"))
    write_image(tmp_path / "sky.tif", np.random.default_rng(1).random((32, 64, 3)))
    make_texture(str(tmp_path / "sky.tif"), str(tmp_path / "sky.tx"), kind="latlong")
    write_shadow_map(str(tmp_path / "key.shad"), np.full((24, 36), 3.0), PROJ, VIEW)
    return tmp_path


def _probe(folder):
    result = runtime.render(parse_rib_string(SCENE.format(folder=folder)), write=False)
    # The AOVs are filtered pixels (float32 box weights): compare to 1e-5.
    return {k: np.round(np.asarray(v, np.float64)[4, 4], 4) for k, v in result.images.items() if k.startswith("info_")}


def test_textureinfo_answers_from_the_files(folder):
    got = _probe(folder)
    np.testing.assert_array_equal(got["info_tex"], [96, 40, 4])
    np.testing.assert_array_equal(got["info_env"], [64, 32, 3])
    np.testing.assert_array_equal(got["info_shad"], [36, 24, 1])
    np.testing.assert_array_equal(got["info_type"], [1, 1, 1])
    np.testing.assert_array_equal(got["info_found"], [4 + 1, 0, 7])    # missing: 0, unchanged
    np.testing.assert_array_equal(got["info_view"], [0.25, -0.5, 1.0])
    np.testing.assert_array_equal(got["info_proj"], [0.5, -0.5, 2])
    np.testing.assert_array_equal(got["info_auto"], [48, 1, 1])        # the shadow pass's camera


def test_a_rewritten_file_gives_new_answers(folder):
    assert _probe(folder)["info_tex"][0] == 96
    write_image(folder / "grid.tif", np.random.default_rng(2).random((16, 24, 3)))
    time.sleep(0.01)
    os.remove(folder / "grid.tx")
    make_texture(str(folder / "grid.tif"), str(folder / "grid.tx"))
    np.testing.assert_array_equal(_probe(folder)["info_tex"], [24, 16, 3])


def test_the_table_matches_the_atlas_info(folder):
    from runtime.textures import atlas_for
    scene = parse_rib_string(SCENE.format(folder=folder))
    table = TextureInfo(scene)
    atlas = atlas_for(scene, ["grid.tx", "sky.tx", "key.shad", "auto.shad"], scene.camera)
    for name in ("grid.tx", "sky.tx", "key.shad", "auto.shad"):
        for field in ("resolution", "channels", "type", "exists", "viewingmatrix", "projectionmatrix"):
            want = atlas.info(name, field)
            if want is not None and isinstance(want, tuple) and len(want) == 16:
                np.testing.assert_allclose(table.get(f"{name}:{field}"), want, rtol=1e-12, atol=1e-12)
            else:
                assert table.get(f"{name}:{field}") == want, (name, field)
    assert table.get("nothere.tx:resolution") is None and table.get("grid.tx:bogus") is None
