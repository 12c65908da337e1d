"""One frame rendered on several devices by work stealing (paper 6, Fig. 9).

Preparation (paper 6: "all scene data is sent to all GPUs; each GPU performs the
bounding/splitting stage once to compute the complete primitive list"): the scene is parsed,
converted and compiled once on the host (:func:`runtime.renderer.prepare`); each distinct
device splits it (``split``: the complete record list on that device), and each device entry
gets its own :class:`runtime.renderer.Frame` (``frame_for(prepared, device=d)``: its own
textures and kernels) and its own :class:`runtime.scheduled.RegionPlan` (its memory budget
and accountant).  The regions are then scheduled by :class:`.steal.WorkStealing` and each is
rendered by :func:`runtime.scheduled.render_region`, the single-device code, so the image is
the one-device image bit for bit (jitter hashes absolute subpixels; micropolygon ids come
from the record indices, the same on every device).

``devices`` may repeat an entry: ``["cpu", "cpu"]`` is two scheduling threads over Warp
cpu (they share one split, and the host memory budget is divided between them).
"""

from __future__ import annotations

import dataclasses
import threading
import time

import numpy as np

_LOAD_LOCK = threading.RLock()


def parse_devices(device) -> list[str]:
    """The device list of ``device``: None, "cpu", "cpu,cpu", "cuda:0,cuda:1" or a list
    or tuple of such names.  Raises RenderError (one line) for an empty entry."""
    from runtime.renderer import RenderError
    if device is None:
        return []
    items = device.split(",") if isinstance(device, str) else list(device)
    names = [str(d).strip() for d in items]
    if any(not n for n in names):
        raise RenderError(f"device list {device!r} has an empty entry")
    return names


def install_load_lock() -> None:
    """Serialize Warp's lazy module build/load (``Module.load``, run by the first launch
    of a kernel on a device): Warp does not lock it, and two scheduling threads launching
    the same kernel for the first time would build it twice at once.  A loaded module's
    check is a dictionary look-up, so the lock costs little once warm.  Idempotent."""
    try:      # a private Warp class: without it (another Warp layout) threads build kernels unlocked
        from warp._src import context
        load = context.Module.load
    except (ImportError, AttributeError):
        return
    if getattr(load, "_renderants_locked", False):
        return

    def locked(self, *args, **kwargs):
        with _LOAD_LOCK:
            return load(self, *args, **kwargs)

    locked._renderants_locked = True
    context.Module.load = locked


@dataclasses.dataclass
class PlanWork:
    """A device of the work-stealing scheduler over a :class:`RegionPlan`."""

    device: str
    plan: object

    @property
    def bounds(self) -> np.ndarray:
        return self.plan.widened

    def region_bytes(self, rect, records) -> int:
        return self.plan.region_bytes(rect, records)

    def free_bytes(self) -> int:
        return int(self.plan.acc.free()) - int(self.plan.budget.reserve_bytes)

    def render(self, region) -> dict:
        from runtime.scheduled import render_region
        return render_region(self.plan, region)

    def bind_thread(self):
        """For the scheduling thread's lifetime: the device's CUDA context made current on
        that thread (CUDA contexts are per thread; Warp's default device is global, so it is
        left alone and every stage passes its device explicitly)."""
        import contextlib

        import warp as wp
        device = wp.get_device(self.device)
        return device.context_guard if device.is_cuda else contextlib.nullcontext()


def _device_memory_mb(devices: list[str], scene, memory_mb):
    """Per-device budget: as given, else the scene's limit, else (for "cpu" entries, which
    share the host) the host's free memory divided by the number of "cpu" entries."""
    if memory_mb is not None or (scene.limits or {}).get("devicememory") is not None:
        return memory_mb
    cpus = devices.count("cpu")
    if cpus <= 1:
        return None
    from runtime.schedulers import device_free_memory
    return device_free_memory("cpu") / cpus / 2 ** 20


def _device_prepared(prepared, device: str, first: bool):
    counters = dict(prepared.counters, grids=0, micropolygons=0, shaded_vertices=0)
    return dataclasses.replace(prepared, device=device, times={}, counters=counters,
                               progress=prepared.progress and first)


def _prewarm(frames) -> None:
    """Build every shading pipeline's kernels for every distinct device on this thread."""
    seen = set()
    for frame in frames:
        load = getattr(frame.runner, "load", None)
        if frame.backend not in ("warp", "llvm") or load is None or frame.device in seen:
            continue
        seen.add(frame.device)
        for pipeline in frame.pipelines.values():   # llvm: one JIT per process, no device
            load(pipeline.artifact, frame.device) if frame.backend == "warp" else load(pipeline.artifact)


def _merge(prepared, frames, plans, stats, regions_wall: float) -> dict:
    """The frame's counters and times: per-device sums (work), the host's preparation."""
    counters = dict(prepared.counters)
    for key in ("grids", "micropolygons", "shaded_vertices"):
        counters[key] = sum(int(f.counters.get(key, 0)) for f in frames)
    skip = set(prepared.counters) | {"memory_budget", "memory_reserve", "tracked_peak", "bucket_size"}
    for f in frames:
        cache = f.counters.pop("_texture_cache", None)
        if cache is not None:
            for k, v in cache.stats.items():
                counters[f"texture_{k}"] = counters.get(f"texture_{k}", 0) + v
        for key, value in f.counters.items():
            if key not in skip and isinstance(value, (int, np.integer)):
                counters[key] = counters.get(key, 0) + int(value)
    counters["regions"] = sum(s.regions for s in stats)
    counters["sampling_regions"] = sum(p.sampling_count for p in plans)
    counters["memory_budget"] = plans[0].budget.limit_bytes
    counters["memory_reserve"] = plans[0].budget.reserve_bytes
    counters["tracked_peak"] = max(p.acc.peak for p in plans)
    counters["estimated_region_peak"] = max(s.largest_estimate for s in stats)
    counters["steals"] = sum(s.steals for s in stats)
    counters["devices"] = [dataclasses.asdict(s) for s in stats]
    times = dict(prepared.times)
    for f in frames:
        for stage, value in f.times.items():
            times[stage] = times.get(stage, 0.0) + value
    counters["times"] = times
    counters["regions_wall_s"] = regions_wall
    return counters


def render_multidevice(scene_or_path, devices, backend: str = "auto", output: str | None = None,
                       progress: bool = False, stats: bool = False, write: bool = True,
                       scheduler: str = "memory", memory_mb: float | None = None,
                       bucket_size: int | None = None, max_grid: int = 31, n_min: int | None = None,
                       motion: str | None = None, post=None):
    """Render one frame on ``devices`` (a list or "a,b" string; module docstring) and return
    a :class:`runtime.renderer.RenderResult` whose stats add ``steals`` and ``devices`` (per
    device: regions, rendered, steals, balance/memory splits, records, busy_s, idle_s).
    ``scheduler`` "memory" and "none" both run the work-stealing dicing scheduler (with
    "none" the budget is simply what each device has); "bucket" steals whole buckets.
    ``motion`` and ``post`` as :func:`runtime.renderer.render` (the Imager shader and ``post``
    run once on the assembled image; the "accumulate" motion method renders on the first
    device alone)."""
    from runtime.renderer import (RenderError, _displays, check_options, finish_frame, frame_for,
                                  prepare, render_frame, resolve_backend, split)
    from runtime.scheduled import _empty_images, paste, plan_regions

    from .steal import Task, WorkStealing

    devices = parse_devices(devices)
    if not devices:
        raise RenderError("multi-device render: no devices given")
    check_options(backend, scheduler, bucket_size)
    backend = resolve_backend(backend, devices)
    from runtime.devices.warp_device import default_device
    try:
        devices = [default_device(d) for d in devices]
    except ValueError as error:
        raise RenderError(str(error)) from None
    prepared = prepare(scene_or_path, backend, devices[0], progress=progress, output=output, motion=motion)
    displays = _displays(prepared.scene, output)
    install_load_lock()
    splits, frames = {}, []
    for k, device in enumerate(devices):
        p = _device_prepared(prepared, device, k == 0)
        if device not in splits:                     # each device splits once (paper 6)
            splits[device] = split(p, max_grid=max_grid)
            prepared.times["split"] = prepared.times.get("split", 0.0) + p.times.pop("split", 0.0)
        frames.append((frame_for(p), splits[device]))
    dice_list, disp = frames[0][1]
    accumulate = prepared.motion is not None and prepared.motion.method == "accumulate"
    if dice_list is None or dice_list.count == 0 or accumulate:
        return render_frame(frames[0][0], dice_list, disp, displays, scheduler, memory_mb, bucket_size,
                            write=write, post=post)
    budget_mb = _device_memory_mb(devices, prepared.scene, memory_mb)
    try:
        plans = [plan_regions(f, dl, dp, budget_mb) for f, (dl, dp) in frames]
    except ValueError as error:
        raise RenderError(str(error)) from None
    frames = [f for f, _ in frames]
    _prewarm(frames)
    crop = plans[0].crop
    images = _empty_images(frames[0], crop)
    if scheduler == "bucket":
        tasks = [Task((r.x0, r.x1, r.y0, r.y1), r.path, r.records, fixed=True)
                 for r in plans[0].regions("bucket", bucket_size)]
        prepared.counters["bucket_size"] = frames[0].counters.get("bucket_size")
    else:
        tasks = [Task(crop)]
    stealing = WorkStealing([PlanWork(d, p) for d, p in zip(devices, plans)],
                            lambda rect, pixels: paste(images, crop, rect, pixels), n_min)
    t0 = time.perf_counter()
    try:
        device_stats = stealing.run(tasks)
    except MemoryError as error:      # OutOfBudget, RegionTooLarge, GridTooLarge: one line
        raise RenderError(str(error)) from None
    wall = time.perf_counter() - t0
    for f in frames:
        if f.bar is not None:
            f.bar.close()
            f.bar = None
    info = _merge(prepared, frames, plans, device_stats, wall)
    info["n_min"] = stealing.n_min
    frames[0].times = info.pop("times")
    frames[0].counters = info
    return finish_frame(frames[0], images, displays, write, post)


def _finish(images, displays, camera, info, write: bool):
    """Write ``displays`` (as :func:`runtime.renderer.render_frame` does) and wrap the result."""
    from runtime.renderer import RenderResult, write_displays
    written = write_displays(displays, images, camera, info["times"]) if write else []
    return RenderResult(images, written, info)
