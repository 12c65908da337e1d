"""The work-stealing scheduler of paper 6 (Listing 4) on fake devices: the dispatched
regions tile the crop exactly once, idle devices steal, stolen regions carry no records (the
thief recomputes them), adaptive n_min splits only while another device is idle, the memory
test splits regions that do not fit, and an error in one thread reaches the caller."""

import threading
import time

import numpy as np
import pytest

from runtime.multidevice import Task, WorkStealing
from runtime.schedulers import RegionTooLarge


class FakeDevice:
    """A device whose render takes ``cost`` seconds per record (a sleep: releases the GIL)."""

    def __init__(self, name, bounds, free=2 ** 40, per_record=1, cost=0.0):
        self.device, self.bounds = name, np.asarray(bounds, np.float64)
        self.free, self.per_record, self.cost = free, per_record, cost
        self.rendered = []

    def region_bytes(self, rect, records):
        return int(records.size) * self.per_record

    def free_bytes(self):
        return self.free

    def render(self, region):
        self.rendered.append(region)
        time.sleep(self.cost * region.records.size)
        h, w = region.height, region.width
        return {"Ci": np.full((h, w, 1), float(len(self.rendered)), np.float32)}


def corner_bounds(n=400, w=64, h=48, seed=1):
    """``n`` one-pixel records, all in the top-left quarter."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, w / 2 - 1, n)
    y = rng.uniform(0, h / 2 - 1, n)
    return np.stack([x, x + 1, y, y + 1], 1)


def run(devices, tasks, n_min=None):
    covered = np.zeros((48, 64), np.int32)
    lock = threading.Lock()

    def on_pixels(rect, pixels):
        x0, x1, y0, y1 = rect
        with lock:
            covered[y0:y1, x0:x1] += 1

    ws = WorkStealing(devices, on_pixels, n_min)
    return ws.run(tasks), covered, ws


@pytest.mark.parametrize("count", [1, 2, 3, 4])
def test_regions_cover_the_crop_once_and_every_record_is_rendered(count):
    bounds = corner_bounds()
    devices = [FakeDevice(f"d{k}", bounds, cost=3e-4) for k in range(count)]
    stats, covered, ws = run(devices, [Task((0, 64, 0, 48))], n_min=25)
    rendered = [r for d in devices for r in d.rendered]
    # every pixel with records was rendered by exactly one region (regions tile the crop)
    tiles = np.zeros((48, 64), np.int32)
    for r in rendered:
        tiles[r.y0:r.y1, r.x0:r.x1] += 1
    assert tiles.max() == 1 and np.array_equal(tiles, covered)
    seen = set()
    for r in rendered:
        want = np.flatnonzero((bounds[:, 0] <= r.x1) & (bounds[:, 1] >= r.x0)
                              & (bounds[:, 2] <= r.y1) & (bounds[:, 3] >= r.y0))
        assert np.array_equal(r.records, want)          # primInQuad, owner's or recomputed
        seen.update(want.tolist())
    assert seen == set(range(len(bounds)))
    assert sum(s.rendered for s in stats) == len(rendered)
    if count > 1:
        assert sum(s.steals for s in stats) > 0
        assert sum(s.rendered > 0 for s in stats) >= 2


def test_idle_devices_balance_a_skewed_frame():
    """All records in one corner: the first device splits while the others are idle, they
    steal, and the rendering time is shared (busy within a factor 2)."""
    devices = [FakeDevice(f"d{k}", corner_bounds(), cost=5e-4) for k in range(2)]
    stats, _, ws = run(devices, [Task((0, 64, 0, 48))])
    busy = [s.busy_s for s in stats]
    assert stats[1].steals > 0
    assert min(busy) / max(busy) > 0.5, busy
    assert min(s.records for s in stats) / max(s.records for s in stats) > 0.5


def test_no_balance_split_without_idle_devices():
    """One device never splits a region that fits (nobody is idle): one region."""
    device = FakeDevice("d0", corner_bounds())
    stats, _, _ = run([device], [Task((0, 64, 0, 48))], n_min=1)
    assert stats[0].regions == 1 and stats[0].balance_splits == 0


def test_memory_splits_regions_that_do_not_fit():
    device = FakeDevice("d0", corner_bounds(), free=50)
    stats, _, _ = run([device], [Task((0, 64, 0, 48))])
    assert stats[0].memory_splits > 0
    assert all(r.records.size <= 50 for r in device.rendered)


def test_a_pixel_that_does_not_fit_is_a_clear_error():
    bounds = np.tile([[3.0, 3.5, 3.0, 3.5]], (10, 1))
    device = FakeDevice("d0", bounds, free=5)
    with pytest.raises(RegionTooLarge, match=r"pixel \(\d+, \d+\) needs 10 bytes"):
        run([device, FakeDevice("d1", bounds, free=5)], [Task((0, 64, 0, 48))])


def test_fixed_tasks_are_stolen_whole():
    """Buckets (fixed tasks) are never split; the second device steals some."""
    bounds = corner_bounds()
    devices = [FakeDevice(f"d{k}", bounds, cost=1e-4) for k in range(2)]
    tasks = [Task((x, x + 16, y, y + 16), fixed=True) for y in range(0, 48, 16) for x in range(0, 64, 16)]
    stats, covered, _ = run(devices, tasks)
    assert sum(s.regions for s in stats) == len(tasks)
    assert sum(s.balance_splits + s.memory_splits for s in stats) == 0
    assert stats[1].steals > 0
