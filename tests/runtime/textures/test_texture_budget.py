"""The frame's texture memory in the scheduler's budget: ``texture_bytes`` of a resident atlas
(its packed buffers) and of a tile cache (its pool and page tables), reserved once per frame by
``render_regions``: a budget that cannot hold the resident textures plus one region fails
with a message naming the textures, while a tile cache that fits renders the resident image.

The Warp renderer puts a tile cache in front of every atlas (``texturememory`` defaults to
PRMan's 8192 KB); the resident cases replace ``renderer._texture_source`` by the identity."""

import numpy as np
import pytest

import runtime
import runtime.renderer as renderer
from rslc.backends.texture_cache import TileCache
from rslc.backends.texture_source import TextureAtlas
from runtime.ri import parse_rib_string
from runtime.textures import make_texture, texture_bytes, texture_reservation
from tests.runtime.textures.test_runtime_textures import PLANE, checker, write_image

MIB = 1 << 20


def test_texture_bytes_of_the_atlas_and_of_a_tile_cache():
    atlas = TextureAtlas()
    atlas.add_texture("a", np.zeros((64, 32, 3)))
    packed = atlas.pack()
    texels = 3 * sum(h * w for h, w in [(64, 32), (32, 16), (16, 8), (8, 4), (4, 2), (2, 1), (1, 1)])
    assert packed.texels.size == texels
    assert texture_bytes(atlas) == packed.header.nbytes + 4 * texels
    cache = TileCache(atlas, pool_tiles=4, tile=8)
    _, header, pool = cache.buffers([])
    assert texture_bytes(cache) == header.nbytes + pool.nbytes
    assert pool.size == 4 * 8 * 8 * 3 and texture_bytes(cache) < texture_bytes(atlas)
    assert texture_bytes(None) == 0 and texture_reservation(None) is None
    assert texture_reservation(cache).tag == "textures (tile cache)"
    assert texture_reservation(atlas).capacity == texture_bytes(atlas)
    with pytest.raises(TypeError, match="TextureAtlas, TileCache or None"):
        texture_bytes(np.zeros(3))


@pytest.fixture(scope="module")
def textured(tmp_path_factory):
    """The plane with a 256 x 256 checker: about 1 MB of resident texels."""
    folder = tmp_path_factory.mktemp("budget")
    write_image(folder / "checker.tif", checker(n=8, size=256))
    make_texture(str(folder / "checker.tif"), str(folder / "checker.tx"))
    text = f'Option "searchpath" "texture" ["{folder}"]\n' + PLANE.format(name="checker.tx")
    atlas = TextureAtlas()
    atlas.add_texture("checker.tx", checker(n=8, size=256))
    return text, texture_bytes(atlas)


def _render(text, memory_mb, backend="warp"):
    """The device accountant and tile cache are those of a device backend (Warp)."""
    return runtime.render(parse_rib_string(text), write=False, scheduler="memory", memory_mb=memory_mb,
                          backend=backend)


@pytest.fixture
def resident(monkeypatch):
    monkeypatch.setattr(renderer, "_texture_source", lambda atlas, *args: atlas)


def test_budget_below_the_resident_textures_fails_naming_them(textured, resident):
    text, nbytes = textured
    assert MIB < nbytes < 2 * MIB
    with pytest.raises(renderer.RenderError, match=rf'"textures \(resident atlas\)": {nbytes} bytes requested'):
        _render(text, 0.75)


def test_budget_of_the_textures_plus_less_than_a_region_fails(textured, resident):
    text, nbytes = textured
    with pytest.raises(renderer.RenderError, match=r"dicing: pixel \(0, 0\) needs \d+ bytes"):
        _render(text, (nbytes + 16 * 1024) / MIB)


def test_textures_within_texturememory_stay_resident_and_are_counted(textured):
    text, nbytes = textured     # texturememory 8192 KB by default: more than this atlas
    result = _render(text, 64)
    assert "texture_fetches" not in result.stats           # no tile cache in front of it
    assert result.stats["tracked_peak"] >= nbytes


def test_tile_cache_in_the_same_budget_renders_the_resident_image(textured, monkeypatch):
    text, nbytes = textured
    with monkeypatch.context() as m:
        m.setattr(renderer, "_texture_source", lambda atlas, *args: atlas)
        whole = _render(text, 64)
    assert whole.stats["tracked_peak"] >= nbytes          # the atlas was accounted
    with pytest.raises(renderer.RenderError):            # resident, 1.25 MB cannot hold it + a region
        with monkeypatch.context() as m:
            m.setattr(renderer, "_texture_source", lambda atlas, *args: atlas)
            _render(text, 1.25)
    cached = _render('Option "limits" "texturememory" [96]\n' + text, 1.25)
    assert cached.stats["texture_fetches"] > 0
    assert cached.stats["tracked_peak"] <= cached.stats["memory_budget"]
    for name in whole.images:
        assert np.array_equal(whole.images[name], cached.images[name]), name


def test_llvm_backend_reads_the_resident_textures_for_the_same_image(textured):
    """On the CPU backend the host is the device: no tile cache, the same pixels."""
    text, _ = textured
    limited = 'Option "limits" "texturememory" [96]\n' + text
    cached, direct = _render(limited, 64), _render(limited, 64, backend="llvm")
    assert cached.stats["texture_fetches"] > 0 and "texture_fetches" not in direct.stats
    for name in cached.images:
        assert np.array_equal(cached.images[name], direct.images[name]), name
