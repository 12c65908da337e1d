"""The out-of-core tile cache (rslc.backends.texture_cache, paper section 5.2): the Warp kernels
reading a small pool of tiles give exactly the resident atlas's results, with fetches and
re-runs counted; the manager's LRU eviction; missing maps still give fill; a working set
larger than the pool is split by grids or shaded resident (with a warning)."""

from __future__ import annotations

import numpy as np
import pytest

from rslc.backends.texture_cache import TileCache
from rslc.backends.texture_source import TextureAtlas
from tests.backends.test_textures import OUTPUTS, half_occluder, latlong, ORTHO, IDENTITY

pytest.importorskip("warp")


def big_texture(size=128) -> np.ndarray:
    rng = np.random.default_rng(7)
    return rng.random((size, size, 3))


def atlas(with_others=False) -> TextureAtlas:
    a = TextureAtlas()
    a.add_texture("tex.tx", big_texture())          # 64 + 16 + 4 + 5 = 89 tiles of 16x16
    if with_others:
        a.add_environment("env.tx", latlong())
        a.add_shadow("shd.tx", half_occluder(), ORTHO, IDENTITY)
    return a


def shade(textures, grid=(16, 16), **params):
    from tests.backends.test_textures import kernel
    return kernel("warp", textures, grid, **params)


def assert_identical(got, want):
    for name in OUTPUTS:
        np.testing.assert_array_equal(np.asarray(got[name]), np.asarray(want[name]), err_msg=name)


def test_tiles_reassemble_the_levels():
    a = atlas()
    cache = TileCache(a, pool_tiles=8)
    level = a.entries["tex.tx"].levels[1]          # 64x64: 4x4 tiles
    rebuilt = np.concatenate([np.concatenate([cache.tile_data(0, 1, tx, ty) for tx in range(4)], 1)
                              for ty in range(4)], 0)
    np.testing.assert_array_equal(rebuilt, level)
    tokens, header, texels = cache.buffers(["tex.tx"])
    assert len(cache.cells) == 89 and texels.size == 8 * 16 * 16 * 3


def test_pool_of_8_tiles_matches_the_resident_atlas():
    a = atlas()
    params = dict(scale=0.5, offset=0.25, spread=1 / 30)
    want = shade(a, **params)
    cache = TileCache(a, pool_tiles=8)
    got = shade(cache, **params)
    assert_identical(got, want)
    assert cache.stats["fetches"] > 0 and cache.stats["reruns"] > 0 and cache.stats["fallbacks"] == 0
    assert len(cache.cells) >= 10 * cache.pool_tiles
    # another region: evictions, still identical; then a warm pass needs no re-run
    params2 = dict(scale=0.25, offset=0.6, spread=1 / 60)   # level 1: 4 new tiles, one eviction
    assert_identical(shade(cache, **params2), shade(a, **params2))
    assert cache.stats["evictions"] > 0
    reruns = cache.stats["reruns"]
    assert_identical(shade(cache, **params2), shade(a, **params2))
    assert cache.stats["reruns"] == reruns


def test_missing_map_gives_fill():
    cache = TileCache(atlas(), pool_tiles=8)
    got = shade(cache, texname="nothing.tx", fill=0.25)
    assert np.all(np.asarray(got["tex"]) == np.float32(0.25))
    assert_identical(got, shade(cache.atlas, texname="nothing.tx", fill=0.25))


def test_every_kind_through_the_cache():
    a = atlas(with_others=True)
    cache = TileCache(a, pool_tiles=40)
    params = dict(scale=0.5, offset=0.25, spread=1 / 30, samples=4)
    assert_identical(shade(cache, **params), shade(a, **params))
    assert cache.stats["fallbacks"] == 0


def test_working_set_larger_than_the_pool_falls_back_resident():
    a = atlas()
    cache = TileCache(a, pool_tiles=2)
    with pytest.warns(RuntimeWarning, match="exceeds the pool"):
        got = shade(cache, scale=1.0, spread=0.0)
    assert_identical(got, shade(a, scale=1.0, spread=0.0))
    assert cache.stats["fallbacks"] == 1


def test_lru_eviction_keeps_hot_tiles():
    cache = TileCache(atlas(), pool_tiles=2)
    cache.buffers([])
    cells = sorted(cache.cells)[:3]
    a, b, c = cells
    assert len(cache.resolve(np.zeros(2, np.int32), [a, b])) == 2
    used = np.zeros(2, np.int32)
    used[cache.resident[a]] = 1                    # a was hit in the last pass, b not
    cache.resolve(used, [c])
    assert a in cache.resident and c in cache.resident and b not in cache.resident
    assert cache.header[b] == -1 and cache.header[c] >= 0 and cache.stats["evictions"] == 1


def test_batch_over_the_pool_is_split_by_grids():
    from rslc.backends.warp import device
    from tests.backends.test_textures import _grid, artifact
    params = dict(scale=0.25, offset=0.1, spread=1 / 60)
    first, _ = _grid((16, 16), params)
    second = dict(first, s=np.asarray(first["s"]) + 2.0, t=np.asarray(first["t"]) + 2.0)   # half the map away
    batch = {k: (np.concatenate([first[k], second[k]]) if np.ndim(first[k]) and np.shape(first[k])[0] == 256
                 else first[k]) for k in first}
    a = atlas()
    cache = TileCache(a, pool_tiles=6)
    got = device.run(artifact("warp"), batch, [(16, 16), (16, 16)], device="cpu", textures=cache)
    want = device.run(artifact("warp"), batch, [(16, 16), (16, 16)], device="cpu", textures=a)
    assert_identical(got, want)
    assert cache.stats["splits"] == 1 and cache.stats["fallbacks"] == 0, cache.stats


def test_other_backends_refuse_a_cache_clearly():
    from rslc.backends.texture_source import buffers_for
    with pytest.raises(TypeError, match="Warp and OpenCL device runners"):
        buffers_for(TileCache(atlas(), pool_tiles=8), ["tex.tx"])
