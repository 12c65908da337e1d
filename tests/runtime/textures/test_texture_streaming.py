"""Out-of-core textures streamed from their files (paper 5.2: the CPU-side cache manager reads
the tiles a fetch misses from the disk): the loader gives a tiled .tx file's levels and a
shadow file's depth as :class:`FileLevel` s (shapes and tiling from the header, no pixel
read); the tile cache reads only the requested tiles through its bounded host LRU; the result
equals the resident atlas bit for bit."""

import numpy as np
import pytest

import runtime.textures.loader as loader
from rslc.backends.texture_cache import TileCache
from rslc.backends.texture_source import FileLevel
from runtime.ri import parse_rib_string
from runtime.textures import atlas_for, make_texture, write_shadow_map
from tests.runtime.textures.test_runtime_textures import PLANE, render_textured, write_image


def noise_image(h, w, c=3, seed=3):
    return np.random.default_rng(seed).random((h, w, c)).astype(np.float32)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stream")
    write_image(folder / "odd.tif", noise_image(200, 136))      # partial edge tiles at every level
    make_texture(str(folder / "odd.tif"), str(folder / "odd.tx"), swrap="clamp", twrap="periodic")
    write_image(folder / "big.tif", noise_image(512, 512, seed=5))
    make_texture(str(folder / "big.tif"), str(folder / "big.tx"))
    depth = np.random.default_rng(7).random((70, 90)).astype(np.float32) * 10
    write_shadow_map(str(folder / "d.shad"), depth, np.eye(4), np.eye(4))   # scanline EXR
    return folder


def _atlas(folder, names):
    scene = parse_rib_string(f'Option "searchpath" "texture" ["{folder}"]\n' + PLANE.format(name=names[0]))
    return atlas_for(scene, names, scene.camera)


@pytest.mark.parametrize("tile", [16, 24])
def test_every_streamed_tile_equals_the_resident_tile(files, tile):
    names = ["odd.tx", "d.shad"]
    streamed = _atlas(files, names)
    for name in names:
        assert all(isinstance(level, FileLevel) for level in streamed.entries[name].levels), name
    assert len(streamed.entries["odd.tx"].levels) == 8 and streamed.entries["odd.tx"].levels[0].tiled
    assert not streamed.entries["d.shad"].levels[0].tiled          # a band of scanlines per read
    resident = _atlas(files, names)
    resident.materialize()
    assert not any(isinstance(level, FileLevel) for e in resident.entries.values() for level in e.levels)
    a, b = TileCache(streamed, 4, tile=tile), TileCache(resident, 4, tile=tile)
    np.testing.assert_array_equal(a.buffers(names)[1], b.buffers(names)[1])    # same page tables
    for cell, (k, level, tx, ty) in a.cells.items():
        assert np.array_equal(a.tile_data(k, level, tx, ty), b.tile_data(k, level, tx, ty)), (k, level, tx, ty)
    assert a.stats["host_tile_reads"] > 0 and a.stats["host_cache_hits"] > 0
    assert b.stats["host_tile_reads"] == 0
    # The packed resident buffers of the streamed atlas (np.asarray of its levels) are the same too.
    np.testing.assert_array_equal(streamed.pack().texels, resident.pack().texels)


def test_the_host_lru_is_bounded_and_counts_hits(files):
    atlas = _atlas(files, ["big.tx"])
    level = atlas.entries["big.tx"].levels[0]
    block_bytes = level.tile[0] * level.tile[1] * 3 * 4
    cache = TileCache(atlas, 4, tile=16, host_bytes=2 * block_bytes)
    cache.buffers(["big.tx"])
    for tx in range(8):                      # 8 cache tiles of file tile (0, 0), then of (1, 0)
        cache.tile_data(0, 0, tx, 0)
    assert cache.stats["host_tile_reads"] == 2 and cache.stats["host_cache_hits"] == 6
    for fx in range(4):                      # four file tiles through a two-tile LRU
        cache.tile_data(0, 0, 4 * fx, 4)
    assert cache.stats["host_evictions"] >= 2 and cache._host_used <= 2 * block_bytes


@pytest.fixture(params=["warp", "opencl"])
def backend(request, tmp_path_factory):
    if request.param == "opencl":
        import os

        from rslc.backends.opencl import device
        os.environ.setdefault("POCL_CACHE_DIR", str(tmp_path_factory.mktemp("pocl")))
        if not device.available():
            pytest.skip("no OpenCL platform/device (pyopencl finds none)")
    return request.param


def test_a_streamed_render_equals_the_resident_render_reading_only_requested_tiles(files, monkeypatch, backend):
    """A 512 x 512 float texture (about 4.2 MB with its MIP levels) through a 96 KB pool:
    textures 40x the pool.  No whole level is read (read_image is never called) and the host
    reads fewer file tiles than the file holds (the 160-pixel plane reads MIP levels 1 and 2)."""
    plane = PLANE.format(name="big.tx").replace("Format 64 64 1", "Format 160 160 1")
    text = f'Option "searchpath" "texture" ["{files}"]\n' + plane
    resident, ratlas = render_textured(monkeypatch, parse_rib_string(text), backend=backend)
    assert "texture_fetches" not in resident.stats
    assert not any(isinstance(level, FileLevel) for level in ratlas.entries["big.tx"].levels)

    def no_whole_reads(path):
        raise AssertionError(f"read_image({path}) in a streamed render")

    monkeypatch.setattr(loader, "read_image", no_whole_reads)
    scene = parse_rib_string('Option "limits" "texturememory" [96]\n' + text)
    streamed, satlas = render_textured(monkeypatch, scene, backend=backend)
    assert satlas.resident_bytes() > 40 * 96 * 1024
    assert all(isinstance(level, FileLevel) for level in satlas.entries["big.tx"].levels)
    stats = streamed.stats
    total = sum(-(-lv.shape[0] // lv.tile[1]) * -(-lv.shape[1] // lv.tile[0]) for lv in satlas.entries["big.tx"].levels)
    assert stats["texture_fetches"] > 0 and stats["texture_reruns"] > 0 and stats["texture_fallbacks"] == 0
    assert 0 < stats["texture_host_tile_reads"] < total, (stats["texture_host_tile_reads"], total)
    for name in resident.images:
        assert np.array_equal(resident.images[name], streamed.images[name]), name
    # A host LRU of one 64 x 64 RGB float file tile (48 KB): re-reads, the same image.
    tight = parse_rib_string('Option "limits" "hosttexturememory" [64]\n'
                             'Option "limits" "texturememory" [96]\n' + text)
    again, _ = render_textured(monkeypatch, tight, backend=backend)
    assert again.stats["texture_host_evictions"] > 0
    assert again.stats["texture_host_tile_reads"] > stats["texture_host_tile_reads"]
    for name in resident.images:
        assert np.array_equal(resident.images[name], again.images[name]), name
