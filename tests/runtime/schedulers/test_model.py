"""The memory model checked against what the stages really allocate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.devices.warp_device import init
from runtime.schedulers import (FramebufferCost, ShadingCost, dice_peak_bytes, estimate_samples,
                                grid_bytes, grid_vertices, record_peak_bytes, vertex_bytes)
from sched_helpers import ortho_camera, quad_batch

wp = init()

RIB = """Format 64 48 1
Projection "perspective" "fov" [40]
WorldBegin
Translate 0 0 5
Patch "bilinear" "P" [-1 -1 0 1 -1 0 -1 1 0 1 1 0] "varying color Cs" [1 0 0 0 1 0 0 0 1 1 1 1]
    "varying float foo" [0 1 2 3] "varying float[2] st" [0 0 1 0 0 1 1 1]
Sphere 1 -1 1 360 "uniform vector dir" [0 1 0]
WorldEnd
"""


def _recording(monkeypatch, names=("empty", "zeros", "array", "clone", "full")):
    """Record the bytes of every Warp array made (outermost calls: wp.zeros builds one
    through wp.array) while the patch is active."""
    made, depth = [], [0]

    def record(fn):
        def wrapped(*args, **kwargs):
            depth[0] += 1
            try:
                out = fn(*args, **kwargs)
            finally:
                depth[0] -= 1
            if depth[0] == 0:
                made.append(out.capacity)
            return out
        return wrapped
    for name in names:
        monkeypatch.setattr(wp, name, record(getattr(wp, name)))
    return made


def test_grid_bytes_are_exactly_what_the_dicer_allocates(monkeypatch):
    from runtime.geometry.convert import to_patches
    from runtime.geometry.dice import dice
    from runtime.geometry.patches import concat
    from runtime.geometry.split import split_and_bound
    from runtime.ri import parse_rib_string
    scene = parse_rib_string(RIB)
    ps = concat([to_patches(p, i) for i, p in enumerate(scene.primitives)])
    records = split_and_bound(ps, scene.camera, 1.0, "cpu")
    made = _recording(monkeypatch)
    grids = dice(ps, records)
    primvars = [("Cs", 3), ("foo", 1), ("st", 2), ("dir", 3)]
    nu, nv = records.nu.numpy(), records.nv.numpy()
    assert np.array_equal(grid_vertices(nu, nv), grids.nu * grids.nv)
    allocated = sum(a.capacity for a in grids.arrays.values())
    assert int(grid_bytes(nu, nv, primvars).sum()) == allocated
    assert vertex_bytes(primvars) == 84 + 4 * 7           # st folded into s, t
    # everything dice() allocates lives until it returns: its peak is the total made, less
    # the primitive variables' per-patch sources and the scan's 2-int readback (not per
    # grid or vertex: not modelled)
    sources = 4 * ps.n * (4 * 3 + 4 * 1 + 4 * 2 + 1 * 3) + 8
    assert sum(made) - sources == int(dice_peak_bytes(nu, nv, primvars).sum())


def test_bad_primvar_lists():
    with pytest.raises(ValueError, match='"Cs" listed twice'):
        vertex_bytes([("Cs", 3), ("Cs", 3)])
    with pytest.raises(ValueError, match="width 0"):
        vertex_bytes([("foo", 0)])
    with pytest.raises(ValueError, match="at least 1 x 1"):
        grid_bytes([0], [3])


SHADER = """surface sched_probe(float Kd = 0.5; color tint = 1; float n = 3) {
    normal Nf = faceforward(normalize(N), I);
    float k = 0, i;
    for (i = 0; i < n; i += 1) k += noise(P * i);
    Ci = Cs * tint * Kd * k * diffuse(Nf) + Du(s) * Dv(t);
    Oi = Os;
}
"""


def _artifact():
    from rslc import driver
    lowered = driver.lower(driver.frontend(SHADER, "probe.sl"))
    module = driver.compose_standalone(driver.prepare_shader(lowered))
    return driver.artifact(module, "warp")


def test_shading_cost_is_what_the_warp_runner_allocates(monkeypatch):
    """Run the Warp runner with the build and launch stubbed out and every wp.array /
    wp.zeros it makes recorded: their bytes are the cost, exactly."""
    import rslc.backends.warp.device as runner
    artifact = _artifact()
    cost = ShadingCost.of(artifact)
    monkeypatch.setattr(runner, "load", lambda artifact, device: None)
    monkeypatch.setattr(runner, "_launcher", lambda *a, **k: (lambda: None))
    import rslc.backends.warp.noiselib as noiselib
    perm = noiselib.perm_array("cpu")
    monkeypatch.setattr(noiselib, "perm_array", lambda device: perm)     # fixed tables:
    monkeypatch.setattr(runner, "buffers_for", lambda textures, strings: [])   # not scheduled
    made = _recording(monkeypatch, ("array", "zeros"))
    batch = [(4, 3), (2, 2), (5, 5)]
    n = sum(a * b for a, b in batch)
    rng = np.random.default_rng(0)
    inputs = {s.name: rng.random((n, s.width) if s.width > 1 else n) if s.varying
              else (rng.random(s.width) if s.width > 1 else 0.5)
              for s in artifact.inputs if not s.integer}
    runner.run(artifact, inputs, batch, device="cpu")
    assert made and sum(made) == int(cost.bytes(n, len(batch)))


def test_shading_cost_by_slot_kind():
    from rslc.backends.base import Artifact, SlotInfo
    art = Artifact("warp", "", [], inputs=[SlotInfo("P", "v:point", "global", 3, True, False),
                                           SlotInfo("Kd", "u:float", "param", 1, False, False),
                                           SlotInfo("M", "u:matrix", "space", 16, False, False)],
                   outputs=[SlotInfo("Ci", "v:color", "output", 3, True, False),
                            SlotInfo("o", "u:float", "output", 1, False, False)],
                   temps=[SlotInfo("t0", "v:float[4]", "temp", 4, True, False),
                          SlotInfo("g0", "u:vector", "grid", 3, False, False)], strings=[])
    cost = ShadingCost.of(art, extra_per_vertex=10)
    assert cost == ShadingCost(4 * (3 + 3 + 4) + 4 + 10, 4 * (1 + 3) + 20, 4 * (1 + 16) + 4)
    assert cost.bytes(100, 2) == 100 * cost.per_vertex + 2 * cost.per_grid + cost.fixed


def test_framebuffer_cost_matches_the_framebuffer():
    from runtime.sampling.framebuffer import Framebuffer
    channels = [("N", 3), ("s", 1)]
    camera = ortho_camera(20, 12, samples=(3, 2), widths=(3.0, 2.0), crop=(0.25, 0.75, 0.0, 0.5))
    fb = Framebuffer(camera, channels, "cpu")
    cost = FramebufferCost.of(channels, camera.pixel_samples, camera.filter_widths)
    assert cost.ncols == fb.ncols and cost.margin == (1, 1) and cost.pixel_samples == (3, 2)
    w, h = fb.crop[2], fb.crop[3]
    assert fb.nsub == (w + 2) * (h + 2) * 6
    held = fb.zbuf.capacity + fb.opaque_z.capacity + fb.opaque_attr.capacity + fb.opaque_matte.capacity
    assert held == fb.nsub * (16 + 4 * fb.ncols) <= cost.region_bytes(w, h)
    assert cost.region_bytes(w, h) == (w + 2) * (h + 2) * cost.bytes_per_pixel


def test_sample_estimate_bounds_the_sampling_stage():
    """The 'bound' estimate is at least the slots the count pass of 5.3 allocates for a
    transparent grid, and 'area' is close to the sample points it records."""
    from runtime.sampling.framebuffer import Framebuffer
    camera = ortho_camera(32, 32, samples=(3, 3))
    rng = np.random.default_rng(4)
    for _ in range(4):
        x0, y0 = rng.uniform(1, 14, 2)
        x1, y1 = x0 + rng.uniform(3, 16), y0 + rng.uniform(3, 16)
        nu, nv = (int(k) for k in rng.integers(2, 12, 2))
        fb = Framebuffer(camera, [], "cpu")
        fb.add(quad_batch(x0, y0, x1, y1, 5.0, nu + 1, nv + 1, Ci=(0.2, 0.2, 0.2), Oi=(0.5, 0.5, 0.5)))
        bound = np.array([[x0, x1, 32 - y1, 32 - y0]])        # raster y is down
        slots, hits = fb.stats["sample_slots"], fb.stats["records"]
        assert slots <= estimate_samples(bound, [nu], [nv], (3, 3))[0]
        area = estimate_samples(bound, [nu], [nv], (3, 3), method="area")[0]
        assert abs(hits - area) <= 0.1 * area + 2 * 3 * (x1 - x0 + y1 - y0)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.floats(-50, 50), min_size=4, max_size=4), st.integers(1, 31), st.integers(1, 31),
       st.floats(-60, 60), st.floats(0, 40), st.sampled_from(["bound", "area"]))
def test_property_clipped_estimates_cover_the_whole(xy, nu, nv, cut, size, method):
    """Clipping to the whole bound changes nothing, a disjoint clip gives 0, and the two
    halves of any split of a clip together estimate at least the clip (so a BSP split never
    loses samples)."""
    x0, x1 = sorted(xy[:2])
    y0, y1 = sorted(xy[2:])
    b = np.array([[x0, x1, y0, y1]])
    whole = estimate_samples(b, [nu], [nv], (2, 3), method=method)[0]
    assert estimate_samples(b, [nu], [nv], (2, 3), clip=(x0, x1, y0, y1), method=method)[0] == whole
    assert estimate_samples(b, [nu], [nv], (2, 3), clip=(x1 + 1, x1 + 2, y0, y1), method=method)[0] == 0
    clip = (cut, cut + size, y0 - 1, y1 + 1)
    mid = cut + size / 2
    parts = [estimate_samples(b, [nu], [nv], (2, 3), clip=c, method=method)[0]
             for c in ((cut, mid, *clip[2:]), (mid, cut + size, *clip[2:]))]
    full = estimate_samples(b, [nu], [nv], (2, 3), clip=clip, method=method)[0]
    assert sum(parts) >= full


def test_record_peak_bytes_adds_the_parts():
    nu, nv = np.array([3, 31]), np.array([2, 31])
    fb = FramebufferCost(9, (2, 2), (1, 1))
    shade = ShadingCost(100, 40, 1000)
    got = record_peak_bytes(nu, nv, [("Cs", 3)], shade, samples=[10, 0], framebuffer=fb)
    verts = (nu + 1) * (nv + 1)
    want = dice_peak_bytes(nu, nv, [("Cs", 3)]) + verts * 100 + 40 + np.array([10, 0]) * fb.per_sample
    assert np.array_equal(got, want)
    with pytest.raises(ValueError, match="1 sample counts for 2 records"):
        record_peak_bytes(nu, nv, [], samples=[1], framebuffer=fb)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 8), st.floats(0.5, 8), st.floats(0.3, 9), st.floats(0.3, 9),
       st.integers(1, 9), st.integers(1, 9), st.integers(0, 11), st.integers(0, 11),
       st.integers(1, 4), st.integers(1, 4))
def test_property_clipped_estimate_bounds_a_cropped_framebuffer(x0, y0, w, h, nu, nv, cx, cy, cw, ch):
    """The slots the sampling stage's count pass allocates for a transparent grid in a
    cropped framebuffer never exceed the estimate clipped to that crop."""
    import dataclasses

    from runtime.sampling.framebuffer import Framebuffer
    from runtime.schedulers import Region
    camera = ortho_camera(12, 12, samples=(2, 3), widths=(1.0, 1.0))       # no margin
    region = Region(cx, min(12, cx + cw), cy, min(12, cy + ch), np.zeros(0, np.int64))
    fb = Framebuffer(dataclasses.replace(camera, crop_window=region.crop_window(12, 12)), [], "cpu")
    fb.add(quad_batch(x0, y0, x0 + w, y0 + h, 3.0, nu + 1, nv + 1, Ci=(0.1, 0.1, 0.1), Oi=(0.5, 0.5, 0.5)))
    bound = np.array([[x0, x0 + w, 12 - y0 - h, 12 - y0]])
    clip = (region.x0, region.x1, region.y0, region.y1)
    assert fb.stats["sample_slots"] <= estimate_samples(bound, [nu], [nv], (2, 3), clip=clip)[0]
