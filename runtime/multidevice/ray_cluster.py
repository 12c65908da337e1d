"""Rendering beyond one machine: screen regions of a frame, or whole frames of a sequence, as
Ray tasks (``renderants scene.rib --ray ADDRESS``; ADDRESS "local" starts a local cluster).

The paper's multi-GPU rule carries over (paper 6: make a task cheap to describe and let each
worker recompute what it needs): a task is the pickled Scene (put once in the object store)
and a rectangle.  Each worker process prepares the scene once (parse result unpickled,
convert, compile, split, its own Frame and :class:`runtime.scheduled.RegionPlan`; cached per
process by the scene's hash) and renders its rectangle with
:func:`runtime.scheduled.render_rect` -- the dicing scheduler inside the rectangle and
:func:`runtime.scheduled.render_region` per region, the one-machine code -- and returns the
pixels; the driver pastes them exactly as on one machine, so the image is the one-machine
image bit for bit.  Tasks have ``max_retries``: a task whose worker process dies (killed,
out of memory, a crashed node) is run again on another worker, so no region is lost.

Load balance comes from over-decomposition: by default four rectangles per cluster CPU,
dispatched dynamically by Ray as workers free up (the role stealing plays between devices).
"""

from __future__ import annotations

import hashlib
import os
import time

import numpy as np

_CACHE: dict = {}            # per worker process: scene hash -> (frame, plan or None)


def _ray():
    from runtime.renderer import RenderError
    try:
        import ray
    except ImportError:
        raise RenderError("--ray needs Ray: pip install 'renderants[cluster]' (or pip install ray)") from None
    return ray


def connect(address: str | None = "local", num_cpus: int | None = None):
    """Ray, initialised: a local cluster (``address`` None or "local": ``num_cpus`` worker
    slots, no dashboard; workers get this checkout on PYTHONPATH) or the cluster at
    ``address`` (whose workers must have renderants installed).  An already initialised
    Ray is reused as it is."""
    ray = _ray()
    if ray.is_initialized():
        return ray
    env = {"WARP_CACHE_PATH": os.environ.get("WARP_CACHE_PATH") or
           os.path.join(os.path.expanduser("~"), ".cache", "renderants", "warp")}
    if address in (None, "local"):
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)
        ray.init(num_cpus=num_cpus, include_dashboard=False, runtime_env={"env_vars": env},
                 log_to_driver=False)
    else:
        ray.init(address=address, runtime_env={"env_vars": env}, log_to_driver=False)
    return ray


def pack_scene(scene_or_path) -> bytes:
    """The scene as bytes for the object store: the parsed Scene pickled (``cloudpickle``:
    the Ri state holds mapping proxies, which plain pickle refuses)."""
    from ray import cloudpickle

    from runtime.renderer import _load_scene
    return cloudpickle.dumps(_load_scene(scene_or_path))


def screen_tiles(crop, count: int) -> list[tuple[int, int, int, int]]:
    """``crop`` cut by BSP (the middle of the longer axis, the largest rectangle first) into
    ``count`` rectangles (fewer if pixels run out), in scanline order of their corners."""
    from runtime.schedulers.regions import bsp_split
    rects = [tuple(int(v) for v in crop)]
    while len(rects) < count:
        rects.sort(key=lambda r: (r[1] - r[0]) * (r[3] - r[2]))
        big = rects[-1]
        if (big[1] - big[0]) * (big[3] - big[2]) < 2:
            break
        rects[-1:] = list(bsp_split(*big))
    return sorted(rects, key=lambda r: (r[2], r[0]))


def _worker_state(key: str, blob: bytes, options: dict):
    """This worker's prepared frame of the scene ``key`` (built on first use, the last scene
    kept): prepare, split, frame_for, plan_regions on the worker's default device."""
    if key in _CACHE:
        return _CACHE[key]
    import pickle

    from runtime.renderer import frame_for, prepare, split
    from runtime.scheduled import plan_regions
    scene = pickle.loads(blob)
    prepared = prepare(scene, options["backend"], None, motion=options.get("motion"))
    if prepared.motion is not None and prepared.motion.method == "accumulate":
        from runtime.renderer import RenderError
        raise RenderError('--ray: the "accumulate" motion method renders whole frames; use '
                          '"stochastic" (or render_sequence_on_ray)')
    dice_list, disp = split(prepared, max_grid=options["max_grid"])
    frame = frame_for(prepared)
    plan = None
    if dice_list is not None and dice_list.count:
        plan = plan_regions(frame, dice_list, disp, options["memory_mb"])
    _CACHE.clear()
    _CACHE[key] = (frame, plan)
    return frame, plan


def _int_counters(counters: dict) -> dict:
    return {k: int(v) for k, v in counters.items() if isinstance(v, (int, np.integer)) and not isinstance(v, bool)}


def render_tile(key: str, blob: bytes, options: dict, rect, before=None):
    """The Ray task body: render ``rect`` of the scene; returns ``(rect, pixels, stats)``
    (stats: this task's counter and stage-time increments, regions, the worker's pid).
    ``before(rect)``, if given, runs first (fault injection in tests)."""
    if before is not None:
        before(rect)
    from runtime.scheduled import _empty_images, render_rect
    fresh = key not in _CACHE                   # this task pays the worker's preparation
    frame, plan = _worker_state(key, blob, options)
    counters0, times0 = _int_counters(frame.counters), ({} if fresh else dict(frame.times))
    memory = {}
    if plan is None:
        images, regions = _empty_images(frame, rect), 0
    else:
        images, regions, peak = render_rect(plan, options["scheduler"], options["bucket_size"], rect)
        memory = {"memory_budget": plan.budget.limit_bytes, "memory_reserve": plan.budget.reserve_bytes,
                  "estimated_region_peak": peak, "tracked_peak": plan.acc.peak}
    counters = {k: v - counters0.get(k, 0) for k, v in _int_counters(frame.counters).items()
                if k not in ("memory_budget", "memory_reserve", "tracked_peak", "estimated_region_peak",
                             "bucket_size", "primitives", "patches")}
    times = {k: v - times0.get(k, 0.0) for k, v in frame.times.items()}
    return tuple(rect), images, {"counters": counters, "times": times, "regions": regions, "pid": os.getpid(),
                                 "memory": memory, "scene": {k: frame.counters.get(k, 0)
                                                             for k in ("primitives", "patches")}}


def _assemble(crop, results) -> tuple[dict, dict]:
    x0, x1, y0, y1 = crop
    first = results[0][1]
    images = {n: np.zeros((y1 - y0, x1 - x0) + v.shape[2:], v.dtype) for n, v in first.items()}
    from runtime.scheduled import paste
    counters: dict = dict.fromkeys(("memory_budget", "memory_reserve", "estimated_region_peak", "tracked_peak"), 0)
    times: dict = {}
    pids = set()
    regions = 0
    for rect, pixels, stats in results:
        paste(images, crop, rect, pixels)
        for k, v in stats["counters"].items():
            counters[k] = counters.get(k, 0) + v
        for k, v in stats["times"].items():
            times[k] = times.get(k, 0.0) + v
        regions += stats["regions"]
        pids.add(stats["pid"])
        for k, v in stats["memory"].items():        # per worker: the largest
            counters[k] = max(counters.get(k, 0), v)
        counters.update(stats["scene"])
    counters.update(regions=regions, ray_tasks=len(results), ray_workers=len(pids), times=times)
    return images, counters


def render_on_ray(scene_or_path, address: str | None = "local", tiles: int | None = None,
                  backend: str = "auto", output: str | None = None, write: bool = True,
                  scheduler: str = "memory", memory_mb: float | None = None,
                  bucket_size: int | None = None, max_grid: int = 31, max_retries: int = 3,
                  num_cpus: int | None = None, before_tile=None, motion: str | None = None, post=None):
    """Render one frame as Ray tasks of ``tiles`` screen rectangles (default four per
    cluster CPU); returns a :class:`runtime.renderer.RenderResult` equal to the one-machine
    render's, its stats adding ``ray_tasks`` and ``ray_workers``.  The displays are written
    by the driver, after the Imager shader and ``post`` ran on the assembled image (as
    :func:`runtime.renderer.finish_frame` does on one machine).  ``before_tile(rect)`` runs
    in the task before rendering (tests)."""
    from runtime.renderer import _displays, _load_scene, check_options, finish_frame, resolve_backend
    from runtime.schedulers import crop_rect
    check_options(backend, scheduler, bucket_size)
    ray = connect(address, num_cpus)
    scene = _load_scene(scene_or_path)
    blob = pack_scene(scene)
    key = hashlib.sha256(blob).hexdigest()
    options = {"backend": backend, "scheduler": scheduler, "memory_mb": memory_mb,
               "bucket_size": bucket_size, "max_grid": max_grid, "motion": motion}
    crop = crop_rect(scene.camera)
    if tiles is None:
        tiles = 4 * max(1, int(ray.cluster_resources().get("CPU", 1)))
    task = ray.remote(max_retries=max_retries)(render_tile)
    ref = ray.put(blob)
    t0 = time.perf_counter()
    results = ray.get([task.remote(key, ref, options, rect, before_tile) for rect in screen_tiles(crop, tiles)])
    images, info = _assemble(crop, results)
    info["ray_wall_s"] = time.perf_counter() - t0
    driver = _DriverFrame(scene, resolve_backend(backend, "cpu"), info.pop("times"), info)
    return finish_frame(driver, images, _displays(scene, output), write, post)


class _DriverFrame:
    """What :func:`runtime.renderer.finish_frame` reads of a Frame, on the driver (the
    Imager shader, if any, runs there on the CPU)."""

    def __init__(self, scene, backend: str, times: dict, counters: dict) -> None:
        self.scene, self.backend, self.device = scene, backend, "cpu"
        self.times, self.counters, self.bar = times, counters, None


def render_frame_task(blob: bytes, options: dict, before=None):
    """The Ray task body of a whole frame: ``(images, stats)`` of the unpickled scene."""
    import pickle

    import runtime
    scene = pickle.loads(blob)
    if before is not None:
        before(scene)
    result = runtime.render(scene, write=False, **options)
    stats = {k: v for k, v in result.stats.items() if isinstance(v, (int, float, dict, str))}
    stats["pid"] = os.getpid()
    return result.images, stats


def render_sequence_on_ray(scenes, address: str | None = "local", backend: str = "auto",
                           write: bool = True, scheduler: str = "memory", memory_mb: float | None = None,
                           max_retries: int = 3, num_cpus: int | None = None, before_frame=None,
                           motion: str | None = None, post=None) -> list:
    """Render each scene (RIB path or Scene) of a sequence as one Ray task; returns their
    RenderResults in order, each frame's displays written by the driver."""
    from runtime.renderer import _displays, _load_scene, check_options

    from .render import _finish
    check_options(backend, scheduler)
    ray = connect(address, num_cpus)
    loaded = [_load_scene(s) for s in scenes]
    options = {"backend": backend, "scheduler": scheduler, "memory_mb": memory_mb, "motion": motion,
               "post": post}
    task = ray.remote(max_retries=max_retries)(render_frame_task)
    refs = [task.remote(ray.put(pack_scene(s)), options, before_frame) for s in loaded]
    out = []
    for scene, (images, stats) in zip(loaded, ray.get(refs)):
        out.append(_finish(images, _displays(scene, None), scene.camera, stats, write))
    return out
