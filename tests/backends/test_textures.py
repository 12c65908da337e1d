"""Texture, environment and shadow lookups over a TextureAtlas: the atlas layout and its input
checks, the float64 reference's filtering against independent computations (mip level
selection, wrap modes, the lat-long convention, percentage-closer shadows), and the OpenCL and
Warp kernels against the reference on one probe shader (built once per backend; every case
changes only inputs and the atlas).  Tolerance: the corpus tests' (``test_opencl_corpus``)."""

from __future__ import annotations

import functools
import os

import numpy as np
import pytest

from rslc.backends import texture_source as ts
from rslc.backends.plan import plan
from rslc.backends.reference.grids import make_grid
from rslc.backends.reference.interpreter import Interpreter
from rslc.backends.reference.textures import AtlasTextures
from rslc.backends.texture_source import TextureAtlas, TextureError
from rslc.driver import FrontendOptions, frontend_file, optimise
from rslc.frontend.lower import lower_unit
from rslc.passes.manager import PassContext
from tests.conftest import CORPUS_INCLUDE

RTOL, ATOL = 2e-4, 2e-5

PROBE = """surface probe(string texname = "tex.tx"; string envname = "env.tx"; string shdname = "shd.tx";
                 float scale = 1, offset = 0, chan = 0, blur = 0, width = 1, fill = 0;
                 float spread = 0, samples = 16, bias = 0, sblur = 0;
                 vector dir = vector (1, .5, .25); vector lift = vector (0, 0, 0);
                 output varying color tex = 0; output varying float texf = 0;
                 output varying color quad = 0; output varying color env = 0;
                 output varying color env4 = 0; output varying float shd = 0;
                 output varying float shd4 = 0)
{
    float a = s * scale + offset, b = t * scale + offset;
    tex = color texture(texname[chan], a, b, "blur", blur, "width", width, "fill", fill);
    texf = float texture(texname[chan + 1], a, b, "sblur", sblur, "fill", fill);
    quad = color texture(texname, a, b, a + spread, b, a + spread, b + spread, a, b + spread, "fill", fill);
    vector d = dir + vector (s - .5, t - .5, 0) * scale;
    env = color environment(envname, d, "blur", blur, "fill", fill, "width", width);
    env4 = color environment(envname, d, d + vector (spread, 0, 0), d + vector (spread, spread, 0),
                             d + vector (0, spread, 0));
    point q = P + lift;
    shd = shadow(shdname, q, "samples", samples, "bias", bias, "blur", blur);
    shd4 = shadow(shdname, q, q + dPdu * du, q + dPdu * du + dPdv * dv, q + dPdv * dv,
                  "samples", samples, "bias", bias);
    Ci = tex;
    Oi = Os;
}
"""
OUTPUTS = ("tex", "texf", "quad", "env", "env4", "shd", "shd4")
GRIDS = {"1x1": (1, 1), "2x7": (2, 7), "16x16": (16, 16)}


# ---------------------------------------------------------------------------------- atlases

def checker(h=16, w=16, cell=4) -> np.ndarray:
    y, x = np.mgrid[0:h, 0:w]
    odd = ((x // cell + y // cell) % 2).astype(float)
    return np.stack([odd, 1 - odd, (x + 0.5) / w], -1)


def latlong(h=32, w=64) -> np.ndarray:
    """A map whose texels are their own directions (RISpec lat-long convention)."""
    y, x = np.mgrid[0:h, 0:w]
    lon, lat = (x + 0.5) / w * 2 * np.pi, np.pi / 2 - (y + 0.5) / h * np.pi
    return np.stack([np.cos(lon) * np.cos(lat), np.sin(lon) * np.cos(lat), np.sin(lat)], -1)


ORTHO = np.array([[0.4, 0, 0, 0], [0, -0.4, 0, 0], [0, 0, 1, 0], [0.5, 0.5, 0, 1]])   # x, y in [-1.25, 1.25]
IDENTITY = np.eye(4)


def half_occluder(size=32, depth=1.0) -> np.ndarray:
    """Depth ``depth`` over the left half of the map (eye x < 0), far elsewhere."""
    d = np.full((size, size), 1000.0)
    d[:, : size // 2] = depth
    return d


def atlas(wrap="periodic", mipmap=True, depth=None, texture=True, ndc=ORTHO) -> TextureAtlas:
    a = TextureAtlas()
    if texture:
        a.add_texture("tex.tx", checker(), swrap=wrap, mipmap=mipmap)
    a.add_environment("env.tx", latlong())
    a.add_shadow("shd.tx", half_occluder() if depth is None else depth, ndc, IDENTITY)
    return a


# ---------------------------------------------------------------------------------- the probe

@functools.lru_cache(maxsize=1)
def probe_module():
    import tempfile
    folder = tempfile.mkdtemp(prefix="rslc-textures-")
    path = os.path.join(folder, "probe.sl")
    with open(path, "w") as handle:
        handle.write(PROBE)
    result = frontend_file(path, FrontendOptions(include_dirs=(CORPUS_INCLUDE,)))
    assert result.ok, [d.header() for d in result.sink.errors]
    module = lower_unit(result.checked, path)
    optimise(module, PassContext())
    return module, plan(module)


@functools.lru_cache(maxsize=None)
def artifact(backend: str):
    _, p = probe_module()
    if backend == "opencl":
        from rslc.backends import opencl
        return opencl.generate(p)
    from rslc.backends import warp
    from rslc.backends.warp import device
    device.configure(optimization_level=0)
    return warp.generate(p)


def _grid(grid, params):
    inputs, ctx = make_grid(probe_module()[1].function, *grid)
    inputs.update(params)
    return inputs, ctx


def reference(textures, grid=(16, 16), **params):
    inputs, ctx = _grid(grid, params)
    ctx.textures = AtlasTextures(textures) if textures is not None else None
    out = Interpreter(probe_module()[0], ctx).run(inputs=dict(inputs))
    return inputs, {k: np.asarray(out[k], dtype=np.float64) for k in OUTPUTS}


def kernel(backend, textures, grid=(16, 16), **params):
    inputs, _ = _grid(grid, params)
    art = artifact(backend)
    if backend == "opencl":
        from rslc.backends.opencl import device
        return device.run(art, inputs, [grid], textures=textures)
    from rslc.backends.warp import device
    return device.run(art, inputs, [grid], device="cpu", textures=textures)


@pytest.fixture(scope="module", params=["opencl", "warp"])
def backend(request, tmp_path_factory):
    if request.param == "opencl":
        from rslc.backends.opencl import device
        os.environ.setdefault("POCL_CACHE_DIR", str(tmp_path_factory.mktemp("pocl")))
        if not device.available():
            pytest.skip("no OpenCL platform/device (pyopencl finds none)")
    else:
        pytest.importorskip("warp")
    return request.param


def assert_close(got: dict, want: dict, names=OUTPUTS):
    for name in names:
        g, r = np.asarray(got[name], dtype=np.float64), want[name]
        scale = max(1.0, float(np.max(np.abs(r), initial=0.0)))
        bad = ~(np.abs(g - r) <= ATOL * scale + RTOL * np.abs(r))
        assert not bad.any(), f"{name}: {int(bad.sum())} values differ, first {np.argwhere(bad)[0]}: " \
                              f"got {g[tuple(np.argwhere(bad)[0])]}, reference {r[tuple(np.argwhere(bad)[0])]}"


# ---------------------------------------------------------------------------------- the atlas

def test_packed_layout_and_token_table():
    a = atlas()
    tokens, header, texels = a.buffers(["", "env.tx", "nothing", "tex.tx", "shd.tx"])
    assert tokens.dtype == np.int32 and header.dtype == np.int32 and texels.dtype == np.float32
    assert tokens.tolist() == [5, -1, 1, -1, 0, 2]
    assert header[0] == 3
    kind, channels, levels, swrap, twrap, matrices, table, _ = header[1:1 + ts.ENTRY_STRIDE]
    assert (kind, channels, levels, swrap, twrap, matrices) == (0, 3, 5, 0, 0, -1)
    offset, w, h = header[table:table + 3]
    np.testing.assert_array_equal(texels[offset:offset + w * h * 3].reshape(h, w, 3), checker().astype(np.float32))
    level4 = header[table + 3 * 4:table + 3 * 5]
    assert tuple(level4[1:]) == (1, 1)
    np.testing.assert_allclose(texels[level4[0]:level4[0] + 3], checker().mean(axis=(0, 1)), rtol=1e-6)
    shadow = header[1 + 2 * ts.ENTRY_STRIDE:1 + 3 * ts.ENTRY_STRIDE]
    assert shadow[0] == ts.KINDS["shadow"] and shadow[5] == 0
    np.testing.assert_allclose(texels[:16].reshape(4, 4), ORTHO, rtol=1e-7)
    assert [b.size for b in ts.empty_buffers()] == [1, 1, 1] and ts.empty_buffers()[0][0] == 0


def test_shadow_matrices_are_composed_with_the_camera():
    a = atlas()
    camera_to_world = np.eye(4)
    camera_to_world[3, :3] = (1.0, 2.0, 3.0)
    a.set_camera(camera_to_world)
    texels = a.pack().texels
    np.testing.assert_allclose(texels[:16].reshape(4, 4), camera_to_world @ ORTHO, rtol=1e-6)
    np.testing.assert_allclose(texels[16:32].reshape(4, 4), camera_to_world, rtol=1e-6)


@pytest.mark.parametrize("shape", [(5, 7), (8, 8), (3, 1), (1, 9)])
def test_every_mip_level_keeps_the_mean(shape):
    image = np.random.default_rng(3).random(shape + (2,))
    levels = ts.mip_chain(image)
    assert levels[-1].shape[:2] == (1, 1)
    for level in levels:
        np.testing.assert_allclose(level.mean(axis=(0, 1)), image.mean(axis=(0, 1)), rtol=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda a: a.add_texture("x", np.zeros((4,))), "expected an (h, w) or (h, w, c) image"),
    (lambda a: a.add_texture("x", np.zeros((4, 4)), swrap="mirror"), "wrap mode 'mirror'"),
    (lambda a: a.add_texture("x", np.full((2, 2), np.nan)), "finite"),
    (lambda a: a.add_texture("", np.zeros((2, 2))), "non-empty string"),
    (lambda a: a.add_shadow("s", np.zeros((2, 2, 2)), IDENTITY, IDENTITY), "one channel"),
    (lambda a: a.add_shadow("s", np.zeros((2, 2)), np.eye(3), IDENTITY), "world_to_ndc must be a finite 4x4"),
    (lambda a: a.add_environment("e", "sky"), "not an array of numbers"),
])
def test_bad_input_is_a_one_line_error(call, message):
    with pytest.raises(TextureError) as error:
        call(TextureAtlas())
    assert message in str(error.value) and "\n" not in str(error.value)


def test_option_resolution():
    assert ts.resolve_options({}) == {"sblur": 0.0, "tblur": 0.0, "swidth": 1.0, "twidth": 1.0,
                                      "samples": 16.0, "fill": 0.0, "bias": 0.0}
    r = ts.resolve_options({"blur": 0.5, "tblur": 0.25, "width": 2.0, "filter": "box"})
    assert (r["sblur"], r["tblur"], r["swidth"], r["twidth"]) == (0.5, 0.25, 2.0, 2.0)


def test_textureinfo_answers():
    a = atlas()
    assert a.info("tex.tx", "resolution") == (16.0, 16.0) and a.info("env.tx", "type") == "environment"
    assert a.queries()["shd.tx:projectionmatrix"] == tuple(ORTHO.reshape(-1))
    assert a.info("nothing", "resolution") is None


# ---------------------------------------------------------------------------------- the reference

def _bilinear(level, s, t, wrap):
    h, w, _ = level.shape
    x, y = s * w - 0.5, t * h - 0.5
    x0, y0 = int(np.floor(x)), int(np.floor(y))
    fx, fy = x - x0, y - y0

    def at(i, j):
        if wrap == "periodic":
            return level[j % h, i % w]
        if wrap == "clamp":
            return level[min(max(j, 0), h - 1), min(max(i, 0), w - 1)]
        return level[j, i] if 0 <= i < w and 0 <= j < h else np.zeros(level.shape[2])
    return ((1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0))
            + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1)))


@pytest.mark.parametrize("wrap", ["periodic", "clamp", "black"])
@pytest.mark.parametrize("level", [0, 1, 2])
def test_reference_level_selection_and_wraps(wrap, level):
    """A footprint of 2**k texels reads mip level k, bilinearly, with the map's wrap mode."""
    a = atlas(wrap)
    levels = ts.mip_chain(checker())
    s = np.array([-0.3, 0.02, 0.5, 0.97, 1.4])
    t = np.array([0.5, -0.2, 0.33, 1.1, 0.01])
    foot = 2.0 ** level / 16.0   # Du(s)*du in s units: 2**level level-0 texels
    got = AtlasTextures(a).lookup("texture", "tex.tx", 0.0, [s, t], [foot, 0.0, 0.0, 0.0], {}, 5, 3)
    want = [_bilinear(levels[level].astype(np.float32).astype(np.float64), si, ti, wrap) for si, ti in zip(s, t)]
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_reference_trilinear_between_levels_and_the_mean():
    a = atlas()
    levels = [lv.astype(np.float32).astype(np.float64) for lv in ts.mip_chain(checker())]
    src = AtlasTextures(a)
    foot = 2.0 ** 1.25 / 16.0
    got = src.lookup("texture", "tex.tx", 0.0, [np.array([0.3]), np.array([0.6])], [foot, 0, 0, 0], {}, 1, 3)
    want = 0.75 * _bilinear(levels[1], 0.3, 0.6, "periodic") + 0.25 * _bilinear(levels[2], 0.3, 0.6, "periodic")
    np.testing.assert_allclose(got[0], want, rtol=1e-9)
    huge = src.lookup("texture", "tex.tx", 0.0, [np.array([0.3]), np.array([0.6])], [], {"blur": 5.0}, 1, 3)
    np.testing.assert_allclose(huge[0], checker().mean(axis=(0, 1)), rtol=1e-6)
    flat = atlas(mipmap=False)
    sharp = AtlasTextures(flat).lookup("texture", "tex.tx", 0.0, [np.array([0.3]), np.array([0.6])], [],
                                       {"blur": 5.0}, 1, 3)
    np.testing.assert_allclose(sharp[0], _bilinear(levels[0], 0.3, 0.6, "periodic"), rtol=1e-9)


def test_reference_latlong_convention():
    """Texels hold their own directions: a lookup returns (about) the direction looked up."""
    src = AtlasTextures(atlas())
    d = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.3, -0.8, 0.5], [0.2, 0.1, -0.97], [-1, 0, 0.01]])
    got = src.lookup("environment", "env.tx", 0.0, [d * 3.0], [], {}, len(d), 3)
    np.testing.assert_allclose(got, d / np.linalg.norm(d, axis=1, keepdims=True), atol=0.02)


def test_reference_shadow_lit_shadowed_penumbra_and_bias():
    src = AtlasTextures(atlas())
    x = np.linspace(-1.0, 1.0, 41)
    p = np.stack([x, np.zeros_like(x), np.full_like(x, 4.0)], -1)
    hard = src.lookup("shadow", "shd.tx", 0.0, [p], [], {"samples": 1.0}, len(x), 1)
    assert np.all(hard[x < -0.1] == 1.0) and np.all(hard[x > 0.1] == 0.0)
    soft = src.lookup("shadow", "shd.tx", 0.0, [p], [], {"samples": 16.0, "blur": 0.3}, len(x), 1)
    inner = np.abs(x) <= 0.6   # farther out, part of the filter region leaves the map: lit
    assert np.all(np.diff(soft[inner]) <= 1e-12), "the occlusion falls off across the edge"
    assert soft[inner][0] == 1.0 and soft[inner][-1] == 0.0 and 0.3 < soft[20] < 0.7
    assert len(set(np.round(soft[(soft > 0) & (soft < 1)], 6))) > 3, "a penumbra, not a step"
    near = AtlasTextures(atlas(depth=np.full((8, 8), 3.9)))
    assert np.all(near.lookup("shadow", "shd.tx", 0.0, [p], [], {}, len(x), 1) == 1.0)
    assert np.all(near.lookup("shadow", "shd.tx", 0.0, [p], [], {"bias": 0.2}, len(x), 1) == 0.0)
    # a perspective light (hw = y + z): s = (x + z/2) / hw, t = (z/2) / hw; behind it, unoccluded
    perspective = np.array([[1.0, 0, 0, 0], [0, 0, 0, 1.0], [0.5, 0.5, 0, 1.0], [0, 0, 0, 0]])
    lens = AtlasTextures(atlas(ndc=perspective))
    front = lens.lookup("shadow", "shd.tx", 0.0, [p], [], {"samples": 1.0}, len(x), 1)
    assert np.all(front[x < -0.1] == 1.0) and np.all(front[x > 0.1] == 0.0)
    behind = p * np.array([1.0, 1.0, -1.0])
    assert np.all(lens.lookup("shadow", "shd.tx", 0.0, [behind], [], {}, len(x), 1) == 0.0)


def test_reference_missing_map_channels_and_kind_give_fill():
    src = AtlasTextures(atlas())
    st = [np.array([0.3]), np.array([0.4])]
    assert src.lookup("texture", "nothing.tx", 0.0, st, [], {}, 1, 3) is None
    assert src.lookup("texture", "env.tx", 0.0, st, [], {}, 1, 3) is None   # an environment map
    got = src.lookup("texture", "tex.tx", 2.0, st, [], {"fill": 0.25}, 1, 3)
    assert got[0, 1] == got[0, 2] == 0.25 and 0 < got[0, 0] < 1
    assert src.lookup("texture", "tex.tx", 3.0, st, [], {"fill": 0.5}, 1, 1)[0] == 0.5


# ---------------------------------------------------------------------------------- the kernels

CASES = {
    "defaults": dict(),
    "wide_blur": dict(scale=3.0, offset=-0.4, blur=0.05, width=2.0, spread=0.3, samples=9, sblur=0.1),
    "channels": dict(chan=2.0, fill=0.375, spread=0.05, bias=0.5),
    "mean": dict(scale=400.0, blur=2.0, samples=4, spread=2.0),
    "penumbra": dict(blur=0.2, samples=25, lift=(0.1, 0.0, 0.0)),
}


@pytest.mark.parametrize("wrap", ["periodic", "clamp", "black"])
@pytest.mark.parametrize("case", list(CASES))
def test_kernels_match_the_reference(backend, case, wrap):
    a = atlas(wrap)
    for grid in GRIDS.values():
        _, want = reference(a, grid, **CASES[case])
        assert_close(kernel(backend, a, grid, **CASES[case]), want)


def test_kernels_large_footprint_is_the_mean(backend):
    a = atlas()
    got = kernel(backend, a, **CASES["mean"])
    np.testing.assert_allclose(got["tex"], np.broadcast_to(checker().mean(axis=(0, 1)), got["tex"].shape), rtol=1e-5)


def test_kernels_missing_map_and_wrong_kind_give_fill(backend):
    got = kernel(backend, atlas(texture=False), fill=0.625)
    assert np.all(got["tex"] == 0.625) and np.all(got["texf"] == 0.625) and np.all(got["quad"] == 0.625)
    got = kernel(backend, atlas(), texname="env.tx", fill=0.25)
    assert np.all(got["tex"] == 0.25)
    got = kernel(backend, None, fill=0.5)   # no atlas at all
    assert np.all(got["tex"] == 0.5) and np.all(got["env"] == 0.5) and np.all(got["shd"] == 0.0)


def test_kernels_shadow_lit_shadowed_and_penumbra(backend):
    a = atlas()
    inputs, want = reference(a, blur=0.2, samples=16)
    got = kernel(backend, a, blur=0.2, samples=16)
    assert_close(got, want, ["shd", "shd4"])
    x = np.asarray(inputs["P"])[:, 0]
    shd = np.asarray(got["shd"])
    y = np.asarray(inputs["P"])[:, 1]
    inner = (np.abs(x) < 0.7) & (np.abs(y) < 0.7)   # the filter region (blur + grid step) stays in the map
    assert np.all(shd[inner & (x < -0.4)] == 1.0) and np.all(shd[inner & (x > 0.4)] == 0.0)
    edge = shd[np.abs(x) < 0.1]
    assert edge.size and np.all((edge > 0) & (edge < 1))


def test_kernels_shadow_bias(backend):
    """Receivers at z 3.85..4.8 over a depth map at 3.5: shadowed without bias, lit with 1.5."""
    a = atlas(depth=np.full((8, 8), 3.5))
    inputs, _ = _grid((16, 16), {})
    inner = np.all(np.abs(np.asarray(inputs["P"])[:, :2]) < 0.9, axis=1)   # shd4's quad stays in the map
    for bias, expected in ((0.0, 1.0), (1.5, 0.0)):
        got = kernel(backend, a, bias=bias, samples=4)
        assert np.all(np.asarray(got["shd"]) == expected) and np.all(np.asarray(got["shd4"])[inner] == expected)
