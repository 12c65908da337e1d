"""A frame rendered region by region under a device-memory budget (paper 4).

The whole frame is bounded and split once (``split_and_bound``: cheap, a few arrays per
record); then the *dicing scheduler* (Listing 1, :func:`runtime.schedulers.dicing_regions`)
cuts the crop window by BSP -- the middle of the longer axis, the half with fewer records
first, depth-first -- until a region's estimated peak (its records' diced grids, their
shading and sample records, plus the region's subpixel framebuffer) fits the free memory
minus the reserve C.  Each dispatched region:

1. gathers its records (``record_bounds.take``) and dices them (records overlapping several
   regions are diced again in each, as the paper does);
2. shades them per primitive in sublists that fit (the *shading scheduler*,
   :func:`runtime.schedulers.iter_sublists`);
3. samples them into a framebuffer whose crop window is the region (the framebuffer widens
   its sample area by the filter half-width, and the jitter is a hash of absolute subpixel
   coordinates), resolves it and pastes the pixels into the frame.

Because every record whose bound reaches the widened region is included, the pasted image
is the image of the unscheduled frame (the tests compare them bit for bit).  The per-device
state is one :class:`RegionPlan` (:func:`plan_regions`) and the per-region work one function,
:func:`render_region`, shared by this single-device loop (:func:`render_rect`), the
work-stealing threads of :mod:`runtime.multidevice` and the Ray tasks.  The static
*bucketing* baseline runs the same loop over fixed buckets in scanline order.

Memory accounting: the grid arrays of each region and the framebuffer arrays are tracked by
one :class:`runtime.schedulers.Accountant` (peak in ``--stats``); the scheduler's estimates
use :mod:`runtime.schedulers.model`.  The sampling scheduler of paper 4 (a BSP inside the
dicing region by the sampling peak) is not used yet: the dicing region is the sampling
region, and its framebuffer is part of the dicing estimate.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from runtime.ri.decl import COMPONENTS


def _primvar_widths(patches) -> list[tuple[str, int]]:
    """The diced per-vertex primitive variables (name, float width) beyond the fixed set."""
    out = []
    for name, (rsl_type, size) in patches.types.items():
        if rsl_type == "string" or name in ("st",):
            continue
        out.append((name, COMPONENTS[rsl_type] * (size or 1)))
    return out


def _opaque_by_attribute(prim) -> bool:
    return tuple(prim.attributes.opacity) == (1.0, 1.0, 1.0) and "Os" not in prim.primvars


def _empty_images(frame, crop) -> dict[str, np.ndarray]:
    """Pixels of a region no record reaches, as the framebuffer resolves them (colour and
    alpha 0, depth +inf)."""
    x0, x1, y0, y1 = crop
    h, w = y1 - y0, x1 - x0
    images = {"Ci": np.zeros((h, w, 3), np.float32), "Oi": np.zeros((h, w, 3), np.float32),
              "a": np.zeros((h, w, 1), np.float32), "z": np.full((h, w, 1), np.inf, np.float32)}
    for name, width in frame.channels:
        images.setdefault(name, np.zeros((h, w, width), np.float32))
    return images


def _shaded_bounds(shaded, camera, samples, records):
    """Per shaded grid (in the order of the dicing region's grids): raster bound of its
    shaded (possibly displaced) P, micropolygon counts, and the sample cap of its record."""
    from runtime.ri import transforms as xf
    total = sum(len(idx) for _, idx in shaded)
    bounds = np.zeros((total, 4))
    gnu = np.ones(total, np.int64)
    gnv = np.ones(total, np.int64)
    to_raster = np.asarray(camera.camera_to_raster())
    for batch, idx in shaded:
        starts = np.asarray(batch.start, np.int64)      # grids packed in order (select())
        order = np.argsort(starts)
        cuts = starts[order]
        if getattr(batch, "motion", None) is not None:  # swept over the knots, grown by the CoC
            from runtime.motion.render import swept_extents
            x0, x1, y0, y1 = swept_extents(batch, camera, cuts)
        else:
            P = batch.arrays["P"].numpy().astype(np.float64)
            R = xf.transform_points(P, to_raster)
            x0 = np.minimum.reduceat(R[:, 0], cuts)
            x1 = np.maximum.reduceat(R[:, 0], cuts)
            y0 = np.minimum.reduceat(R[:, 1], cuts)
            y1 = np.maximum.reduceat(R[:, 1], cuts)
        g = np.asarray(idx)[order]
        bounds[g] = np.stack([x0, x1, y0, y1], 1)
        gnu[g] = np.asarray(batch.nu, np.int64)[order] - 1
        gnv[g] = np.asarray(batch.nv, np.int64)[order] - 1
    return bounds, gnu, gnv, np.asarray(samples)[np.asarray(records)]


@dataclasses.dataclass
class RegionPlan:
    """What every region of one frame shares on one device (paper 4): the memory budget and
    its accountant, the records' widened raster bounds and estimated bytes, the shading costs
    and the sample estimates.  Built once per device by :func:`plan_regions`; read by
    :func:`render_region` for any region of the crop (so a region stolen by another device,
    paper 6, needs only its rectangle: the records are recomputed from the full list)."""

    frame: object
    dice_list: object
    budget: object
    acc: object
    fbc: object
    widened: np.ndarray
    per_record: np.ndarray
    samples: np.ndarray
    costs: dict
    shading_peak: int
    crop: tuple[int, int, int, int]
    sampling_count: int = 0
    # The frame's texture reservation: held here because the accountant counts an object
    # only while it lives (a weakref finaliser); dropping it would free its bytes.
    texture_memory: object = None

    def records_in(self, rect) -> np.ndarray:
        """primInQuad: the records (ascending) whose widened bound overlaps ``rect``."""
        from runtime.schedulers.regions import overlapping
        return np.flatnonzero(overlapping(self.widened, *rect)).astype(np.int64)

    def region_bytes(self, rect, records) -> int:
        """memoryUse(r, l) of the dicing scheduler (as :func:`dicing_regions` is called below:
        the diced grids plus the largest grid's shading; the framebuffer is the sampling
        scheduler's)."""
        return int(self.per_record[records].sum()) + self.shading_peak

    def regions(self, scheduler: str, bucket_size=None, crop=None):
        """The dispatch order of ``crop`` (default the frame's): Listing 1 or the buckets."""
        from runtime.schedulers import bucket_regions, dicing_regions, largest_bucket_size
        crop = self.crop if crop is None else tuple(int(v) for v in crop)
        if scheduler == "bucket":
            if bucket_size is None:   # the baseline at the same budget: the largest size that fits
                with_samples = self.per_record + self.fbc.sample_bytes(self.samples)
                bucket_size = largest_bucket_size(crop, self.widened, with_samples, self.fbc.bytes_per_pixel,
                                                  self.acc.free, self.shading_peak, self.fbc.margin)
            self.frame.counters["bucket_size"] = int(bucket_size)
            return bucket_regions(crop, int(bucket_size), self.widened, self.per_record,
                                  self.fbc.bytes_per_pixel, self.fbc.margin)
        return dicing_regions(crop, self.widened, self.per_record, 0, self.acc.free,
                              self.budget.reserve_bytes, self.fbc.margin, self.shading_peak)

    def record_counters(self, regions: int, estimated_peak: int) -> None:
        self.frame.counters.update(regions=regions, sampling_regions=self.sampling_count,
                                   estimated_region_peak=estimated_peak,
                                   memory_budget=self.budget.limit_bytes,
                                   memory_reserve=self.budget.reserve_bytes, tracked_peak=self.acc.peak)


def plan_regions(frame, dice_list, displacement_bound, memory_mb=None) -> RegionPlan:
    """The per-device state of region rendering (module docstring): budget, bounds, costs.
    Pre: ``dice_list`` (non-empty) lives on ``frame.device``."""
    from runtime.geometry.record_bounds import raster_bounds
    from runtime.schedulers import (Accountant, FramebufferCost, MemoryBudget, ShadingCost, crop_rect,
                                    estimate_samples, record_peak_bytes, vertex_bytes)
    from runtime.textures import texture_reservation

    scene, camera = frame.scene, frame.scene.camera
    limits = dict(scene.limits) if scene.limits else {}
    reserve = limits.get("schedulerreserve")
    budget = MemoryBudget.for_device(frame.device, memory_mb, limits, reserve)
    acc = Accountant(budget)
    texture_memory = texture_reservation(getattr(frame, "textures", None))   # live for the frame
    if texture_memory is not None:
        acc.track(texture_memory, texture_memory.tag)
    fbc = FramebufferCost.of(frame.channels, camera.pixel_samples, camera.filter_widths)
    t0 = time.perf_counter()
    geometry = raster_bounds(dice_list, camera, displacement_bound)
    mx, my = fbc.margin
    widened = geometry + np.array([-mx, mx, -my, my], np.float64)
    nu, nv = dice_list.nu.numpy(), dice_list.nv.numpy()
    primvars = _primvar_widths(frame.patches)
    per_vertex_extra = vertex_bytes(primvars)
    costs = {k: ShadingCost.of(p.artifact, per_vertex_extra) for k, p in frame.pipelines.items()}
    worst = max(costs.values(), key=lambda c: (c.per_vertex, c.per_grid, c.fixed))
    samples = estimate_samples(geometry, nu, nv, camera.pixel_samples, method="area")
    # A record's bound overstates thin or slanted geometry (a curve's box, not its area):
    # cap it by its micropolygons, each at most ShadingRate pixels (edges <= 1.1 sqrt(rate),
    # the dicer's guarantee) times the subpixels per pixel.
    record_prim = frame.patches.prim[dice_list.patch.numpy()]
    rate = np.array([p.attributes.shading_rate for p in scene.primitives], np.float64)[record_prim]
    xs, ys = (max(1, int(round(float(v)))) for v in camera.pixel_samples)
    per_micropolygon = np.ceil(1.21 * rate * xs * ys).astype(np.int64) + 1
    samples = np.minimum(samples, nu.astype(np.int64) * nv * per_micropolygon)
    # Opaque micropolygons write no sample record (paper 5.3: they go to the z-buffer, which
    # the framebuffer cost counts).  Before shading, opacity is known from the Opacity
    # attribute and an "Os" primitive variable: objects opaque by both are estimated with no
    # records (a shader that makes them transparent anyway exceeds the estimate).
    opaque = np.array([_opaque_by_attribute(p) for p in scene.primitives], bool)
    samples = np.where(opaque[record_prim], 0, samples)
    # Paper 4: the dicing scheduler sizes regions by what stays live for the whole region,
    # the diced grids (exact from nu, nv), plus the largest single grid's shading (shading
    # runs one sublist at a time); the reserve C is left for the shading and sampling
    # schedulers, which cut their own work to what is free when they run.
    per_record = record_peak_bytes(nu, nv, primvars)
    largest = int((np.max(nu) + 1) * (np.max(nv) + 1)) if nu.size else 0
    shading_peak = int(worst.bytes(largest, 1))
    plan = RegionPlan(frame, dice_list, budget, acc, fbc, widened, per_record, samples, costs,
                      shading_peak, crop_rect(camera), texture_memory=texture_memory)
    frame.add_time("schedule", t0)
    return plan


def paste(images: dict, crop, rect, pixels: dict) -> None:
    """Copy a region's ``pixels`` (each ``(h, w, c)`` of ``rect``) into the crop's ``images``."""
    x0, x1, y0, y1 = rect
    ys, xs = slice(y0 - crop[2], y1 - crop[2]), slice(x0 - crop[0], x1 - crop[0])
    for name, values in pixels.items():
        if name in images:
            images[name][ys, xs] = values


def render_region(plan: RegionPlan, region) -> dict[str, np.ndarray]:
    """Dice, shade, sample and resolve one dicing region (its records must be every record
    overlapping it, as :meth:`RegionPlan.records_in` gives); returns its pixels, each
    ``(h, w, c)`` of the region's rectangle.  The sampling scheduler cuts the region further
    by what is free; the pixels are those of the unscheduled frame (module docstring)."""
    from runtime.geometry.record_bounds import take
    from runtime.sampling.framebuffer import Framebuffer
    from runtime.schedulers import iter_sublists, sampling_regions

    frame, acc, camera = plan.frame, plan.acc, plan.frame.scene.camera
    rect = (region.x0, region.x1, region.y0, region.y1)
    images = _empty_images(frame, rect)
    if region.records.size == 0:
        return images
    with acc.scope("region"):
        grids = frame.dice(take(plan.dice_list, region.records))
        for array in grids.arrays.values():
            acc.track(array, "grids")

        def sublists(prim_index, group, grids=grids):
            counts = (grids.nu[group] * grids.nv[group]).astype(np.int64)
            name = frame.scene.primitives[prim_index].attributes.surface
            return iter_sublists(group, counts, plan.costs[prim_index], acc.free, 0,
                                 name.name if name is not None else "defaultsurface")

        shaded = []
        for batch, idx in frame.shade(grids, sublists, region.records):
            for array in batch.arrays.values():
                acc.track(array, "shaded")
            shaded.append((batch, idx))
        del grids
        bounds, gnu, gnv, cap = _shaded_bounds(shaded, camera, plan.samples, region.records)
        for part in sampling_regions(region, bounds, gnu, gnv, plan.fbc, acc.free, 0, cap, "area"):
            plan.sampling_count += 1
            if part.records.size == 0:
                continue
            wanted = np.zeros(len(cap), bool)
            wanted[part.records] = True
            part_camera = dataclasses.replace(camera, crop_window=part.crop_window(camera.xres, camera.yres))
            with acc.scope("sampling"):
                fb = Framebuffer(part_camera, frame.channels, frame.device, seed=0)
                for value in vars(fb).values():
                    if hasattr(value, "ptr") and hasattr(value, "capacity"):
                        acc.track(value, "framebuffer")
                t1 = time.perf_counter()
                for batch, idx in shaded:
                    if wanted[idx].any():
                        fb.add(batch)
                frame.add_time("sample", t1)
                t1 = time.perf_counter()
                pixels = fb.resolve()
                frame.add_time("resolve", t1)
                for key, value in getattr(fb, "stats", {}).items():
                    if isinstance(value, (int, np.integer)):
                        frame.counters[key] = frame.counters.get(key, 0) + int(value)
            paste(images, rect, (part.x0, part.x1, part.y0, part.y1), pixels)
        del shaded
    return images


def render_rect(plan: RegionPlan, scheduler: str, bucket_size=None, crop=None) -> tuple[dict, int, int]:
    """The regions of ``crop`` (default the frame's crop) scheduled and rendered in turn on
    one device; returns ``(images of crop, regions, largest estimate)``."""
    crop = plan.crop if crop is None else tuple(int(v) for v in crop)
    images = _empty_images(plan.frame, crop)
    count = estimated_peak = 0
    for region in plan.regions(scheduler, bucket_size, crop):
        count += 1
        estimated_peak = max(estimated_peak, int(region.bytes))
        if region.records.size:
            paste(images, crop, (region.x0, region.x1, region.y0, region.y1), render_region(plan, region))
    return images, count, estimated_peak


def render_regions(frame, dice_list, displacement_bound, scheduler: str, memory_mb=None,
                   bucket_size=None) -> dict[str, np.ndarray]:
    """Render ``frame`` region by region (module docstring); returns the frame's images and
    updates ``frame.counters`` (regions, estimated and tracked peaks).

    Raises MemoryError subclasses (OutOfBudget, RegionTooLarge, GridTooLarge) with one-line
    messages when the budget cannot hold even one pixel or one grid."""
    plan = plan_regions(frame, dice_list, displacement_bound, memory_mb)
    images, count, estimated_peak = render_rect(plan, scheduler, bucket_size)
    plan.record_counters(count, estimated_peak)
    return images
