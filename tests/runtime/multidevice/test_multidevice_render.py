"""A frame rendered on several devices (Warp "cpu" entries, one scheduling thread each) is
the one-device frame bit for bit, whatever regions were stolen (paper 6; the jitter hashes
absolute subpixel coordinates and micropolygon ids come from the frame's record indices).
On a frame whose geometry is all in one corner, idle devices steal and the busy times are
balanced: the least busy device within a factor 2 of the busiest."""

import subprocess
import sys

import numpy as np
import pytest

import runtime
from runtime.multidevice import render_multidevice
from tests.runtime.render.golden_images import small_scene

from tests.runtime.multidevice.skewed_scene import skewed_scene


def assert_same(a, b):
    assert sorted(a.images) == sorted(b.images)
    for name in a.images:
        assert a.images[name].shape == b.images[name].shape, name
        assert np.array_equal(a.images[name], b.images[name]), name


@pytest.fixture(scope="module", params=["spheres", "curves", "teapot", "displaced"])
def example(request):
    scene = small_scene(request.param)
    return scene, runtime.render(scene, write=False)


@pytest.mark.parametrize("devices", [["cpu", "cpu"], "cpu,cpu,cpu"])
def test_several_devices_match_one_device(example, devices):
    scene, one = example
    result = runtime.render(scene, write=False, device=devices)
    assert_same(one, result)
    per = result.stats["devices"]
    assert len(per) == (2 if isinstance(devices, list) else 3)
    assert sum(d["rendered"] for d in per) >= 2
    assert result.stats["grids"] >= one.stats["grids"] > 0       # grids on split lines are diced twice


def test_bucket_scheduler_on_two_devices_matches(example):
    scene, one = example
    result = render_multidevice(scene, ["cpu", "cpu"], write=False, scheduler="bucket", bucket_size=16)
    assert_same(one, result)
    assert result.stats["regions"] == 5 * 4


def test_small_budget_splits_by_memory_on_each_device():
    scene = small_scene("curves")
    one = runtime.render(scene, write=False, scheduler="none")
    result = render_multidevice(scene, ["cpu", "cpu"], write=False, memory_mb=2)
    assert_same(one, result)
    assert sum(d["memory_splits"] for d in result.stats["devices"]) > 0
    assert result.stats["estimated_region_peak"] <= result.stats["memory_budget"] - result.stats["memory_reserve"]


@pytest.mark.parametrize("count", [2, 3])
def test_skewed_frame_steals_and_balances(tmp_path, count):
    scene = skewed_scene(tmp_path)
    one = runtime.render(scene, write=False)
    result = render_multidevice(scene, ["cpu"] * count, write=False, n_min=8)
    assert_same(one, result)
    per = result.stats["devices"]
    assert result.stats["steals"] > 0
    assert all(d["rendered"] > 0 for d in per)
    busy = [d["busy_s"] for d in per]
    assert min(busy) / max(busy) > 0.5, busy
    records = [d["records"] for d in per]
    assert min(records) / max(records) > 0.3, records


def test_cli_accepts_a_device_list(tmp_path):
    out = tmp_path / "two.tif"
    rib = tmp_path / "skewed.rib"
    from tests.runtime.multidevice.skewed_scene import skewed_rib
    rib.write_text(skewed_rib(3))
    done = subprocess.run([sys.executable, "-m", "runtime.cli", str(rib), "-o", str(out), "--device", "cpu,cpu",
                           "--stats"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert out.exists() and "steals" in done.stderr
    bad = subprocess.run([sys.executable, "-m", "runtime.cli", str(rib), "--device", "cpu,gpu"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "comma-separated list" in bad.stderr


def test_device_lists_parse_and_bad_entries_are_one_line_errors():
    from runtime.multidevice import parse_devices
    from runtime.renderer import RenderError
    assert parse_devices("cpu,cpu") == ["cpu", "cpu"]
    assert parse_devices(("cuda:0", " cuda:1")) == ["cuda:0", "cuda:1"]
    assert parse_devices(None) == []
    with pytest.raises(RenderError, match="empty entry"):
        runtime.render(small_scene("spheres"), write=False, device="cpu,")
    with pytest.raises(RenderError, match="unknown Warp device"):
        runtime.render(small_scene("spheres"), write=False, device=["cpu", "cuda:99"])
