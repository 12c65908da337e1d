"""The subpixel framebuffer: sample shaded grids (paper 5.3), then composite and filter (5.4).

    fb = Framebuffer(camera, [("N", 3), ("Cs", 3)], "cpu")
    fb.add(ShadedBatch(nu, nv, start, arrays, matte, sides, smooth))   # any number of times
    images = fb.resolve()          # {"Ci": (h, w, 3), "Oi", "a", "z", "N", "Cs"} float32

Layout: every vertex's channels are packed into one float32 row ``[Ci(3), Oi(3), AOVs...]``
(K columns) so that one set of kernels serves any list of AOVs.  The sample region is the
crop window widened by ``ceil(filter half-width - 1/2)`` pixels on each side (every subpixel
whose sample can fall in a crop pixel's filter support), at PixelSamples (rounded, at least
1) subpixels per pixel.  Opaque hits live in per-subpixel buffers (z-buffer of 64-bit
``depth << 32 | micropolygon id`` keys, with the winner's channels); other hits are
records, compacted per batch and appended to device arrays that grow by doubling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from runtime.composite.composite import (KIND_COLOR, KIND_NEAREST, KIND_OVER, column_tables,
                                         composite)
from runtime.composite.filter import filter_pixels, filter_table
from runtime.devices.warp_device import exclusive_scan, init

from . import sample as smp
from .jitter import load_kernels

wp = init()

COLOR_AOVS = frozenset({"Cs", "Os"})
RESERVED = frozenset({"Ci", "Oi", "z", "a"})


@dataclass
class ShadedBatch:
    """Shaded grids handed to :meth:`Framebuffer.add`.

    ``nu``/``nv``: vertices per row/column of each grid (>= 2); ``start``: each grid's first
    vertex (vertex i of a grid is at column i % nu, row i // nu); ``arrays``: Warp arrays on
    the framebuffer's device, per vertex: "P", "Ci" (premultiplied), "Oi" (wp.vec3, camera
    space), optional "Ng" (needed where sides == 1) and AOVs (float32 or wp.vec3);
    per grid ``matte`` (1: holdout), ``sides`` (1 or 2), ``smooth`` (0: constant shading);
    optional ``ids`` (int64 per grid): the id of each grid's first micropolygon (the others
    follow in row-major order).  Ids break depth ties between opaque hits (smaller wins), so a
    renderer that gives each grid the same ids whatever the batching (e.g. from its index
    in the frame's dice list) gets the same image from any schedule; default: ids in the
    order micropolygons reach this framebuffer.  Ids must stay below 2**32."""

    nu: np.ndarray
    nv: np.ndarray
    start: np.ndarray
    arrays: dict
    matte: np.ndarray
    sides: np.ndarray
    smooth: np.ndarray
    ids: np.ndarray | None = None
    motion: object = None       # runtime.motion.render.MovingSamples: sample in (x, y, t, lens)

    def __post_init__(self) -> None:
        self.nu, self.nv, self.start = (np.asarray(a, np.int32).reshape(-1)
                                        for a in (self.nu, self.nv, self.start))
        g = self.nu.shape[0]
        self.matte, self.sides, self.smooth = (   # one value for all grids, or one per grid
            np.full(g, int(np.asarray(a).reshape(-1)[0]), np.int32) if np.asarray(a).size == 1
            else np.asarray(a, np.int32).reshape(-1) for a in (self.matte, self.sides, self.smooth))
        if self.ids is not None:
            self.ids = np.asarray(self.ids, np.int64).reshape(-1)
        for name, a in (("nv", self.nv), ("start", self.start), ("matte", self.matte),
                        ("sides", self.sides), ("smooth", self.smooth),
                        *((("ids", self.ids),) if self.ids is not None else ())):
            if a.shape[0] != g:
                raise ValueError(f"ShadedBatch: {name} has {a.shape[0]} entries for {g} grids")

    def validate(self, device, used) -> int:
        """Check the batch against the contract (arrays named in ``used`` that are present);
        returns the vertex count.  Errors are one-line ValueErrors."""
        for name in ("P", "Ci", "Oi"):
            if name not in self.arrays:
                raise ValueError(f'ShadedBatch: missing vertex array "{name}"')
        n = self.arrays["P"].shape[0]
        for name in [u for u in used if u in self.arrays]:
            a = self.arrays[name]
            if not isinstance(a, wp.array) or a.ndim != 1 or a.shape[0] != n:
                raise ValueError(f'ShadedBatch: "{name}" must be a 1-D Warp array of {n} vertices')
            if a.device != device:
                raise ValueError(f'ShadedBatch: "{name}" is on {a.device}, the framebuffer on {device}')
            if a.dtype not in (wp.vec3, wp.float32):
                raise ValueError(f'ShadedBatch: "{name}" must be float32 or wp.vec3, not {a.dtype}')
        for name in ("P", "Ci", "Oi", "Ng"):
            if name in self.arrays and self.arrays[name].dtype != wp.vec3:
                raise ValueError(f'ShadedBatch: "{name}" must be wp.vec3')
        if self.nu.size and (self.nu.min() < 2 or self.nv.min() < 2):
            raise ValueError("ShadedBatch: grids need at least 2 x 2 vertices")
        if self.nu.size and (self.start.min() < 0 or
                             np.max(self.start.astype(np.int64) + self.nu * self.nv.astype(np.int64)) > n):
            raise ValueError("ShadedBatch: a grid's vertices run past the vertex arrays")
        if not np.isin(self.sides, (1, 2)).all():
            raise ValueError("ShadedBatch: sides must be 1 or 2")
        if (self.sides == 1).any() and "Ng" not in self.arrays:
            raise ValueError('ShadedBatch: one-sided grids (sides 1) need the "Ng" array')
        return n


@dataclass(frozen=True)
class Channel:
    name: str
    width: int
    offset: int          # first column in the packed row
    kind: int            # KIND_OVER / KIND_COLOR / KIND_NEAREST


def _layout(channels) -> list[Channel]:
    """Ci and Oi first, then each AOV once.  An entry is (name, width) or (name, width, type);
    a width-3 AOV composites as a colour if type is "color" or the name is Cs/Os."""
    out = [Channel("Ci", 3, 0, KIND_OVER), Channel("Oi", 3, 3, KIND_OVER)]
    seen = set(RESERVED)
    col = 6
    for entry in channels:
        if len(entry) not in (2, 3):
            raise ValueError(f"Framebuffer: channel {entry!r} is not (name, width[, type])")
        name, width = str(entry[0]), int(entry[1])
        if name in seen:
            continue
        if width not in (1, 3):
            raise ValueError(f'Framebuffer: channel "{name}" has width {width} (1 or 3 expected)')
        colour = width == 3 and ((len(entry) == 3 and entry[2] == "color") or name in COLOR_AOVS)
        out.append(Channel(name, width, col, KIND_COLOR if colour else KIND_NEAREST))
        seen.add(name)
        col += width
    return out


class Framebuffer:
    """Jittered subpixel samples of one frame (or crop window) and their resolution to pixels.

    Pre: ``camera`` is a :class:`runtime.ri.state.Camera`; ``device`` a Warp device string.
    Invariant: the z-buffer and opaque buffers hold, per subpixel, the nearest opaque hit of
    every batch added so far; the records hold every non-opaque hit."""

    def __init__(self, camera, channels, device: str = "cpu", seed: int = 0,
                 zthreshold: float = 0.996) -> None:
        load_kernels()
        self.camera = camera
        self.device = str(wp.get_device(device))
        self.seed = int(seed)
        self.zthreshold = float(zthreshold)
        self.channels = _layout(channels)
        self.ncols = sum(c.width for c in self.channels)
        x0, x1, y0, y1 = camera.crop_pixels()
        if x1 < x0 or y1 < y0:
            raise ValueError(f"Framebuffer: the crop window {camera.crop_window} has no pixels")
        self.crop = (x0, y0, x1 - x0 + 1, y1 - y0 + 1)
        xs, ys = (max(1, int(round(float(s)))) for s in camera.pixel_samples)
        self.table = filter_table(camera.filter, float(camera.filter_widths[0]),
                                  float(camera.filter_widths[1]), self.device)
        mx, my = (max(0, math.ceil(0.5 * float(w) - 0.5 - 1e-9)) for w in camera.filter_widths)
        width, height = (self.crop[2] + 2 * mx) * xs, (self.crop[3] + 2 * my) * ys
        if width * height >= 2 ** 31:
            raise ValueError(f"Framebuffer: {width} x {height} subpixels exceed 2^31")
        self.region = smp.region_struct(width, height, (x0 - mx) * xs, (y0 - my) * ys, xs, ys,
                                        self.seed)
        self.nsub = width * height
        if camera.projection not in ("perspective", "orthographic"):
            raise ValueError(f'Framebuffer: projection "{camera.projection}" is not supported')
        # A few float32 ulps of the (global) subpixel coordinates, the same for every region
        # of a frame, so any schedule visits the same candidate subpixels.
        eps = 1e-3 + 2.5e-7 * max((camera.xres + 2 * mx) * xs, (camera.yres + 2 * my) * ys)
        # near >= RI_EPSILON keeps every depth positive, so its float bits order as integers
        self.sampling = smp.sampling_struct(max(float(camera.near), 1e-10),
                                            min(float(camera.far), 3.0e38), eps,
                                            camera.projection == "perspective")
        self.to_raster = wp.mat44(*np.asarray(camera.camera_to_raster(), np.float64).T.reshape(-1))
        kinds = [c.kind for c in self.channels for _ in range(c.width)]
        comps = [k if c.width == 3 else 0 for c in self.channels for k in range(c.width)]
        self.kinds, self.comps = column_tables(kinds, comps, self.device)
        expose = [int(c.name == "Ci" or c.kind == KIND_COLOR) for c in self.channels
                  for _ in range(c.width)]
        self.expose = wp.array(np.asarray(expose, np.int32), dtype=wp.int32, device=self.device)
        d, k, s = self.device, self.ncols, self.nsub
        self.zbuf = wp.full(s, value=np.int64(2 ** 63 - 1), dtype=wp.int64, device=d)
        self.opaque_z = wp.full(s, value=float("inf"), dtype=wp.float32, device=d)
        self.opaque_attr = wp.zeros((s, k), dtype=wp.float32, device=d)
        self.opaque_matte = wp.zeros(s, dtype=wp.int32, device=d)
        self.overflow = wp.zeros(1, dtype=wp.int32, device=d)   # hits past a count (a bug)
        self.nrec = 0
        self._alloc_records(0)
        self.micropolygons = 0
        self.stats = {"sample_slots": 0, "records": 0, "subpixels": s}

    # -- records --------------------------------------------------------------------------
    def _alloc_records(self, capacity: int) -> None:
        d, k = self.device, self.ncols
        cap = max(1, capacity)
        sub = wp.empty(cap, dtype=wp.int32, device=d)
        z = wp.empty(cap, dtype=wp.float32, device=d)
        matte = wp.empty(cap, dtype=wp.int32, device=d)
        attr = wp.empty(cap * k, dtype=wp.float32, device=d)
        if self.nrec:
            n = self.nrec
            wp.copy(sub, self.rec_sub, count=n)
            wp.copy(z, self.rec_z, count=n)
            wp.copy(matte, self.rec_matte, count=n)
            wp.copy(attr, self.rec_attr_flat, count=n * k)
        self.rec_sub, self.rec_z, self.rec_matte, self.rec_attr_flat = sub, z, matte, attr
        self.capacity = cap

    def _rec_attr(self):
        return self.rec_attr_flat.reshape((self.capacity, self.ncols))

    def _pack(self, batch: ShadedBatch, n: int):
        attr = wp.zeros((n, self.ncols), dtype=wp.float32, device=self.device)
        for c in self.channels:
            a = batch.arrays.get(c.name)
            if a is None:                       # an AOV this batch's shader lacks: 0
                continue
            if (a.dtype == wp.vec3) != (c.width == 3):
                raise ValueError(f'ShadedBatch: "{c.name}" has the wrong type for width {c.width}')
            kernel = smp.pack_vec3_kernel if c.width == 3 else smp.pack_float_kernel
            wp.launch(kernel, n, inputs=[a, c.offset], outputs=[attr], device=self.device)
        return attr

    # -- sampling -------------------------------------------------------------------------
    def add(self, batch: ShadedBatch) -> None:
        """Sample every micropolygon of ``batch`` (paper 5.3; see :mod:`runtime.sampling.sample`).
        Post: opaque hits are in the z-buffer, other hits appended to the records."""
        n = batch.validate(wp.get_device(self.device), ["P", "Ng"] + [c.name for c in self.channels])
        per_grid = (batch.nu.astype(np.int64) - 1) * (batch.nv - 1)
        nmp = int(per_grid.sum())
        if nmp == 0:
            return
        if nmp >= 2 ** 31 or self.micropolygons + nmp >= 2 ** 32:
            raise ValueError("Framebuffer: too many micropolygons (ids are 32-bit)")
        d = self.device
        ints = lambda a: wp.array(np.ascontiguousarray(a, np.int32), dtype=wp.int32, device=d)  # noqa: E731
        first = np.concatenate([[0], np.cumsum(per_grid)])
        mp_start = ints(first)
        ids = (self.micropolygons + first[:-1]) if batch.ids is None else batch.ids
        if ids.size and (ids.min() < 0 or np.max(ids + per_grid) > 2 ** 32):
            raise ValueError("ShadedBatch: micropolygon ids must lie in [0, 2**32)")
        grid_ids = wp.array(np.ascontiguousarray(ids, np.int64), dtype=wp.int64, device=d)
        vstart, nu = ints(batch.start), ints(batch.nu)
        flags = ints(smp.grid_flags(batch.matte, batch.sides, batch.smooth))
        attr = self._pack(batch, n)
        P = batch.arrays["P"]
        Ng = batch.arrays.get("Ng", P)
        r = self.region
        if batch.motion is not None:
            self._add_moving(batch, n, nmp, attr, Ng, mp_start, vstart, nu, flags, grid_ids)
            return
        rast = wp.empty(n, dtype=wp.vec3, device=d)
        wp.launch(smp.project_kernel, n, inputs=[P, self.to_raster, float(r.xs), float(r.ys),
                                                 0.0, 0.0],
                  outputs=[rast], device=d)
        common = [rast, P, attr, Ng, mp_start, vstart, nu, flags, len(batch.nu), r, self.sampling]
        counts = wp.empty(nmp, dtype=wp.int32, device=d)
        wp.launch(smp.count_kernel, nmp, inputs=common, outputs=[counts], device=d)
        offsets, slots = exclusive_scan(counts)
        b_sub, b_z, b_attr, b_matte = self._record_buffers(slots)
        for mode in (0, 1):
            wp.launch(smp.write_kernel, nmp,
                      inputs=common + [mode, grid_ids, offsets, counts],
                      outputs=[b_sub, b_z, b_attr, b_matte, self.zbuf, self.opaque_attr,
                               self.opaque_z, self.opaque_matte, self.overflow], device=d)
        self.micropolygons += nmp
        self._append(b_sub, b_z, b_attr, b_matte, slots)

    def _record_buffers(self, slots: int):
        """Sample-record arrays for ``slots`` records (subpixel, depth, attributes, matte),
        written by the sampling kernels' second pass."""
        d, n = self.device, max(1, slots)
        return (wp.empty(n, dtype=wp.int32, device=d), wp.empty(n, dtype=wp.float32, device=d),
                wp.empty((n, self.ncols), dtype=wp.float32, device=d), wp.empty(n, dtype=wp.int32, device=d))

    def _add_moving(self, batch, n, nmp, attr, Ng, mp_start, vstart, nu, flags, grid_ids) -> None:
        """Sample a moving / defocused batch (:mod:`runtime.sampling.motion_sample`)."""
        from . import motion_sample as ms
        mv, d, r = batch.motion, self.device, self.region
        slot, values = self._pattern_arrays(mv.pattern)
        knot_t = wp.array(np.asarray(mv.knots, np.float32), dtype=wp.float32, device=d)
        M = self.to_raster
        lens = ms.lens_struct(mv.lens_radius, mv.focal_distance or 1.0, len(mv.knots))
        common = [mv.P, n, knot_t, M, attr, Ng, mp_start, vstart, nu, flags, len(batch.nu), r,
                  self.sampling, lens]
        counts = wp.empty(nmp, dtype=wp.int32, device=d)
        wp.launch(ms.motion_count_kernel, nmp, inputs=common + [slot, values, int(mv.only)],
                  outputs=[counts], device=d)
        offsets, slots = exclusive_scan(counts)
        b_sub, b_z, b_attr, b_matte = self._record_buffers(slots)
        for mode in (0, 1):
            wp.launch(ms.motion_write_kernel, nmp,
                      inputs=common + [slot, values, int(mv.only), mode, grid_ids, offsets, counts],
                      outputs=[b_sub, b_z, b_attr, b_matte, self.zbuf, self.opaque_attr,
                               self.opaque_z, self.opaque_matte, self.overflow], device=d)
        self.micropolygons += nmp
        self._append(b_sub, b_z, b_attr, b_matte, slots)

    def _pattern_arrays(self, pattern):
        """The per-subpixel value index and the value table of ``pattern`` (cached)."""
        cached = getattr(self, "_pattern_cache", None)
        if cached is not None and cached[0] is pattern:
            return cached[1], cached[2]
        r = self.region
        slot = wp.array(pattern.slots(r.gx0, r.gy0, r.width, r.height), dtype=wp.int32,
                        device=self.device)
        values = wp.array(np.asarray(pattern.values, np.float32), dtype=wp.vec3, device=self.device)
        self._pattern_cache = (pattern, slot, values)
        return slot, values

    def _append(self, b_sub, b_z, b_attr, b_matte, slots: int) -> None:
        """Keep the hit slots of one batch's record buffers (flag, scan, compact)."""
        d = self.device
        self.stats["sample_slots"] += slots
        if slots == 0:
            return
        valid = wp.empty(slots, dtype=wp.int32, device=d)
        wp.launch(smp.valid_kernel, slots, inputs=[b_sub], outputs=[valid], device=d)
        pos, hits = exclusive_scan(valid)
        if self.nrec + hits > self.capacity:
            self._alloc_records(max(self.nrec + hits, 2 * self.capacity))
        wp.launch(smp.compact_kernel, slots, inputs=[pos, b_sub, b_z, b_attr, b_matte, self.nrec],
                  outputs=[self.rec_sub, self.rec_z, self._rec_attr(), self.rec_matte], device=d)
        self.nrec += hits
        self.stats["records"] = self.nrec

    # -- resolve ----------------------------------------------------------------------------
    def resolve(self, depth_filter: str = "min") -> dict[str, np.ndarray]:
        """Composite, filter and expose (paper 5.4; :mod:`runtime.composite`).

        Post: a dict of (crop height, crop width, width) float32 images: "Ci" (premultiplied,
        exposed), "Oi", "a" (mean of Oi), "z" (depth filter of the subpixel depths, +inf where
        nothing), and each AOV.  The framebuffer is unchanged (resolve may be called again)."""
        sub, sub_z, info = composite(
            self.rec_sub, self.rec_z, self._rec_attr(), self.rec_matte, self.nrec, self.opaque_z,
            self.opaque_attr, self.opaque_matte, self.kinds, self.comps, self.zthreshold)
        self.stats["covered_subpixels"] = info["segments"]
        self.stats["overflow"] = int(self.overflow.numpy()[0])
        pix, z = filter_pixels(sub, sub_z, self.region, self.crop, self.table, self.expose,
                               float(self.camera.gain), float(self.camera.gamma), depth_filter)
        images = {c.name: np.ascontiguousarray(pix[:, :, c.offset:c.offset + c.width])
                  for c in self.channels}
        images["a"] = images["Oi"].mean(axis=2, keepdims=True).astype(np.float32)
        images["z"] = z[:, :, None]
        return images
