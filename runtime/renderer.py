"""Render a scene: the Reyes stages of the paper (5.1-5.4) from a RIB file or an Ri-built Scene.

    image = runtime.render("scene.rib")                 # -> RenderResult; .image is (h, w, 4)
    runtime.render(scene, backend="opencl", output="out.exr", stats=True)

Stages, each over device arrays (of the whole frame with ``scheduler="none"``, else of each
region the memory-bounded schedulers of :mod:`runtime.scheduled` choose):

1. convert -- every primitive to canonical patches (host, once per primitive);
2. split  -- data-parallel bound/cull/split of the whole frame until every record can be diced;
3. dice   -- grids of at most 31x31 micropolygons sized by ShadingRate;
4. shade  -- per primitive, the grids through its compiled pipeline (displacement, surface,
   atmosphere, lights) on the chosen backend (Warp cpu/cuda or OpenCL);
5. sample -- jittered stochastic sampling into the framebuffer (opaque z-buffer + records);
6. resolve -- composite, filter, exposure, and each Display written (quantized) to its file.

``backend`` is "auto" (default: "llvm" when the device is the CPU, else "warp"), "llvm" (the
llvmlite JIT, CPU only), "warp" or "opencl"; ``device`` is a Warp device ("cpu", "cuda",
"cuda:N"; default "cpu") used by the geometry and sampling stages and by Warp shading; OpenCL
shading uses the first OpenCL platform with a GPU, else PoCL.  Errors in the input are
:class:`RenderError` with one line (file:line:col where known); nothing is written for a
failed frame.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from runtime.ri.state import Display, Scene


class RenderError(Exception):
    """A scene, shader or option problem that stops the render (one line)."""


@dataclass
class RenderResult:
    images: dict                 # channel name -> (h, w, width) float32 (after filtering)
    written: list                # paths (or messages) of the displays written
    stats: dict = field(default_factory=dict)

    @property
    def image(self) -> np.ndarray:
        """RGBA (h, w, 4) float32 of the primary output."""
        ci = self.images["Ci"]
        return np.concatenate([ci, self.images["a"]], axis=-1)


MICROPOLYGON_ID_STRIDE = 1024   # ids per grid: at most 31 x 31 micropolygons
BUILTIN_MODES = {"rgb", "rgba", "rgbz", "rgbaz", "z", "a", "az"}
GEOMETRIC_AOVS = {"N": 3, "P": 3, "Cs": 3, "Os": 3, "Ng": 3, "s": 1, "t": 1, "u": 1, "v": 1}


def _load_scene(scene_or_path) -> Scene:
    """The Scene to render.  A RIB with errors is not rendered (each error was printed with
    its file:line; the render fails with a summary), as a partial scene is rarely wanted."""
    if isinstance(scene_or_path, Scene):
        return scene_or_path
    return parse_rib_file(str(scene_or_path))


def parse_rib_file(path: str, hook=None) -> Scene:
    """The last frame of the RIB file ``path`` (errors: :class:`RenderError`, one line).
    ``hook(ri)`` may wrap requests of the Ri instance before parsing (the session holds the
    camera transform aside at WorldBegin)."""
    import os

    from runtime.ri import Ri
    from runtime.ri.errors import RibError
    from runtime.shading.library import ri_param_lookup
    if not os.path.isfile(path):
        raise RenderError(f"{path}: no such file")
    ri = Ri("print", base_dir=os.path.dirname(os.path.abspath(path)))
    ri.shader_params = ri_param_lookup(ri)
    if hook is not None:
        hook(ri)
    try:
        from runtime.ri.parser import parse_rib_scenes
        scenes = parse_rib_scenes(path, ri=ri)
    except RibError as error:
        raise RenderError(str(error)) from None
    except OSError as error:
        raise RenderError(f"{path}: {error.strerror or error}") from None
    errors = ri.handler.errors
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise RenderError(f"{errors[0].format()}{more}; nothing rendered")
    if not scenes:
        raise RenderError(f"{path}: no WorldBegin/WorldEnd block: nothing to render")
    return scenes[-1]


def _displays(scene: Scene, output: str | None) -> list[Display]:
    displays = list(scene.camera.displays) or [Display("ri.tif", "file", "rgba")]
    if output:
        first = displays[0]
        displays[0] = Display(output, "file" if first.type == "framebuffer" else first.type,
                              first.mode, first.params)
    return displays


def _aov_channels(displays, pipelines) -> list[tuple[str, int]]:
    wanted = []
    for d in displays:
        for mode in d.mode.split(","):
            mode = mode.strip()
            if mode and mode not in BUILTIN_MODES and mode not in wanted:
                wanted.append(mode)
    widths = {}
    for p in pipelines:
        for slot in p.artifact.outputs:
            widths.setdefault(slot.name, slot.width)
    channels = []
    for name in wanted:
        width = widths.get(name, GEOMETRIC_AOVS.get(name))
        if width is None:
            warnings.warn(f'display mode "{name}": no shader output or geometric variable of '
                          f"that name; the channel is black", stacklevel=3)
            width = 3
        channels.append((name, width))
    return channels


def render(scene_or_path, backend: str = "auto", device: str | list | None = None, output: str | None = None,
           progress: bool = False, stats: bool = False, write: bool = True, scheduler: str = "memory",
           memory_mb: float | None = None, bucket_size: int | None = None,
           max_grid: int = 31, motion: str | None = None, post=None) -> RenderResult:
    """Render one frame; see the module docstring.  Returns the filtered images and stats.

    ``scheduler``: "memory" (default: the dicing/shading schedulers of paper 4 keep every
    region inside the device-memory budget, ``memory_mb`` or ``Option "limits"
    "devicememory"``, else the device's free memory), "bucket" (static buckets of
    ``bucket_size`` pixels, the baseline the paper compares against; default size: the
    largest power of two whose worst bucket fits the same budget) or "none" (the whole
    frame at once).  Every scheduler gives the same image.  ``max_grid``: the largest grid
    side diced (micropolygons per axis; split.split_and_bound's, default 31).  ``device``
    a list (``["cpu", "cpu"]``) or "cuda:0,cuda:1": one frame on several devices by work
    stealing (:func:`runtime.multidevice.render_multidevice`; the same image).

    The phases are public for callers that re-run only part of a frame (an interactive
    session, several devices): :func:`prepare` (parse, convert, compile), :func:`split`,
    :func:`frame_for` and :func:`render_frame`."""
    check_options(backend, scheduler, bucket_size)
    backend = resolve_backend(backend, device)
    if device is not None and (not isinstance(device, str) or "," in device):
        from runtime.multidevice import parse_devices, render_multidevice
        devices = parse_devices(device)      # several devices: work stealing (paper 6)
        if len(devices) > 1:
            return render_multidevice(scene_or_path, devices, backend, output, progress, stats, write,
                                      scheduler, memory_mb, bucket_size, max_grid, motion=motion, post=post)
        device = devices[0] if devices else None
    prepared = prepare(scene_or_path, backend, device, progress=progress, motion=motion)
    dice_list, disp = split(prepared, max_grid=max_grid)
    frame = frame_for(prepared)
    return render_frame(frame, dice_list, disp, _displays(prepared.scene, output), scheduler=scheduler,
                        memory_mb=memory_mb, bucket_size=bucket_size, write=write, post=post)


BACKENDS = ("warp", "opencl", "llvm")
BATCHING = ("warp", "llvm")   # backends that shade several objects of one pipeline per call


def resolve_backend(backend: str, device=None) -> str:
    """``backend``, with "auto" resolved: the llvm JIT backend when every device is the CPU
    (the fastest CPU backend measured, BENCHMARKS.md "LLVM CPU backend"), else Warp."""
    if backend != "auto":
        return backend
    from runtime.devices.warp_device import default_device
    names = [device] if device is None or isinstance(device, str) else list(device)
    names = [n.strip() for name in names for n in (name or default_device()).split(",")]
    return "llvm" if all(n == "cpu" for n in names) else "warp"


def check_options(backend: str, scheduler: str = "memory", bucket_size: int | None = None) -> None:
    """Raise :class:`RenderError` for an unknown backend or scheduler or a bad bucket size."""
    if backend not in BACKENDS and backend != "auto":
        raise RenderError(f'unknown backend "{backend}" (expected {" or ".join(BACKENDS)})')
    if scheduler not in ("memory", "bucket", "none"):
        raise RenderError(f'unknown scheduler "{scheduler}" (expected memory, bucket or none)')
    if scheduler == "bucket" and bucket_size is not None and int(bucket_size) < 1:
        raise RenderError("the bucket size must be at least 1 pixel")


@dataclass
class Prepared:
    """A scene made ready to render: its canonical patches and compiled pipelines (per
    primitive index), the output channels, and the running stage times and counters.
    Postcondition of :func:`prepare`: every primitive with patches has a pipeline."""
    scene: Scene
    patches: object
    pipelines: dict
    backend: str
    device: str
    channels: list
    times: dict
    counters: dict
    progress: bool = False
    motion: object = None        # runtime.motion.render.MotionSetup, None for a static frame


def prepare(scene_or_path, backend: str = "auto", device: str | None = None,
            progress: bool = False, output: str | None = None,
            motion: str | None = None) -> Prepared:
    """Parse (a path), convert every primitive to patches and compile every object's
    pipeline (errors surface before any device work).  ``output`` only chooses the AOV
    channels of the displays (the first display's file name)."""
    from runtime.devices.warp_device import default_device, init
    from runtime.geometry.convert import GeometryError, to_patches
    from runtime.geometry.patches import concat
    from runtime.shading.library import ShaderError
    from runtime.shading.pipeline import pipeline_for

    check_options(backend)
    backend = resolve_backend(backend, device)
    times: dict[str, float] = {}
    t0 = time.perf_counter()
    scene = _load_scene(scene_or_path)
    times["parse"] = time.perf_counter() - t0
    device = device or default_device()
    init()

    t0 = time.perf_counter()
    sets = []
    for index, prim in enumerate(scene.primitives):
        try:
            sets.append(to_patches(prim, index))
        except GeometryError as error:
            where = f"{prim.span}: " if prim.span is not None else ""
            warnings.warn(f"{where}{prim.kind}: {error}; primitive skipped", stacklevel=3)
    patches = concat(sets)
    from runtime.motion.render import MotionError, setup
    try:       # motion blur / depth of field (paper 5.5): None for a static frame
        motion_setup = setup(scene, sets, motion)
    except (MotionError, GeometryError) as error:
        raise RenderError(str(error)) from None
    times["convert"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    pipelines = {}
    try:
        for index in sorted(set(patches.prim.tolist())):
            pipelines[index] = pipeline_for(scene.primitives[index], scene, backend)
    except ShaderError as error:
        raise RenderError(str(error)) from None
    times["compile"] = time.perf_counter() - t0

    channels = _aov_channels(_displays(scene, output), pipelines.values())
    counters = {"primitives": len(scene.primitives), "patches": patches.n, "grids": 0,
                "micropolygons": 0, "shaded_vertices": 0}
    return Prepared(scene, patches, pipelines, backend, device, channels, times, counters, progress,
                    motion_setup)


def split(prepared: Prepared, max_grid: int = 31):
    """Bound, cull and split the prepared patches for the scene's camera (paper 5.1).
    Returns ``(dice_list, displacement_bounds)``; both None when there are no patches."""
    from runtime.geometry.split import split_and_bound
    patches, scene = prepared.patches, prepared.scene
    if not patches.n:
        return None, None
    t0 = time.perf_counter()
    camera = scene.camera
    rates = np.array([scene.primitives[i].attributes.shading_rate for i in patches.prim], np.float64)
    disp = np.array([_displacement_bound(scene.primitives[i]) for i in patches.prim], np.float64)
    margin = max(camera.filter_widths) * 0.5 + 1.0
    lens = None
    if prepared.motion is not None:     # bounds hold the sweep and the circle of confusion
        from runtime.motion.render import motion_pads
        disp = disp + motion_pads(prepared.motion, patches)
        lens = prepared.motion.lens
    dice_list = split_and_bound(patches, camera, rates, prepared.device, displacement_bound=disp,
                                margin_pixels=margin, max_grid=max_grid, lens=lens)
    prepared.times["split"] = prepared.times.get("split", 0.0) + time.perf_counter() - t0
    return dice_list, disp


def frame_for(prepared: Prepared, device: str | None = None, textures=None) -> "Frame":
    """The per-frame shared state of the region renderer (textures loaded or, given
    ``textures``, reused).  ``device`` overrides the prepared device (several devices)."""
    from runtime.textures import atlas_for
    p = prepared
    device = device or p.device
    frame = Frame(p.scene, p.patches, p.pipelines, p.backend, device, p.channels, p.times,
                  p.counters, p.progress)
    frame.motion = p.motion
    t0 = time.perf_counter()
    if textures is None:
        strings = sorted({s for q in p.pipelines.values() for s in q.artifact.strings})
        textures = _texture_source(atlas_for(p.scene, strings, p.scene.camera, backend=p.backend,
                                             device=device), p.scene, p.backend, p.counters)
    frame.textures = textures
    frame.add_time("textures", t0)
    return frame


def render_frame(frame: "Frame", dice_list, disp, displays, scheduler: str = "memory",
                 memory_mb: float | None = None, bucket_size: int | None = None,
                 write: bool = True, post=None) -> RenderResult:
    """Dice, shade, sample and resolve ``dice_list`` with ``scheduler`` and write ``displays``.
    The scene's Imager shader, then ``post(images) -> images`` (the paper's post-processing
    function), run on the filtered pixels before they are written."""
    from runtime.sampling.framebuffer import Framebuffer
    check_options(frame.backend, scheduler, bucket_size)
    camera, times, counters = frame.scene.camera, frame.times, frame.counters
    motion = getattr(frame, "motion", None)
    if motion is not None and motion.method == "accumulate" and dice_list is not None:
        from runtime.motion.render import render_accumulate
        images = render_accumulate(frame)
    elif scheduler == "none" or dice_list is None or dice_list.count == 0:
        fb = Framebuffer(camera, frame.channels, frame.device, seed=0)
        if dice_list is not None and dice_list.count:
            frame.dice_shade_sample(dice_list, fb)
        t0 = time.perf_counter()
        images = fb.resolve()
        times["resolve"] = times.get("resolve", 0.0) + time.perf_counter() - t0
        counters.update(getattr(fb, "stats", {}))
    else:
        from runtime.scheduled import render_regions
        try:
            images = render_regions(frame, dice_list, disp, scheduler, memory_mb, bucket_size)
        except MemoryError as error:      # OutOfBudget, RegionTooLarge, GridTooLarge: one line
            raise RenderError(str(error)) from None
    return finish_frame(frame, images, displays, write, post)


def finish_frame(frame: "Frame", images: dict, displays, write: bool = True, post=None) -> RenderResult:
    """The filtered ``images`` of ``frame`` through the Imager shader and ``post``, the
    ``displays`` written, and the RenderResult with ``frame``'s times and counters (shared by
    :func:`render_frame` and the multi-device and cluster renders)."""
    camera, times, counters = frame.scene.camera, frame.times, frame.counters
    if frame.bar is not None:
        frame.bar.close()
        frame.bar = None
    cache = counters.pop("_texture_cache", None)
    if cache is not None:
        counters.update({f"texture_{k}": v for k, v in cache.stats.items()})
    if camera.imager is not None:
        from runtime.composite.imager import ImagerError, run_imager
        t0 = time.perf_counter()
        try:
            images = run_imager(frame.scene, images, frame.backend, frame.device)
        except ImagerError as error:
            raise RenderError(str(error)) from None
        times["imager"] = time.perf_counter() - t0
    if post is not None:
        images = post(images)
    written = write_displays(displays, images, camera, times) if write else []
    info = {"times": dict(times), **counters}
    return RenderResult(images, written, info)


def write_displays(displays, images: dict, camera, times: dict) -> list:
    """Write each display of ``images`` (quantized per its mode); the paths written.  The
    time taken goes to ``times["output"]``; a write error is a :class:`RenderError`."""
    from runtime.output.images import OutputError, write_display
    t0 = time.perf_counter()
    written = []
    for display in displays:
        try:
            written.append(write_display(display, images, camera))
        except OutputError as error:
            raise RenderError(str(error)) from None
    times["output"] = time.perf_counter() - t0
    return written


def _texture_source(atlas, scene, backend: str, counters: dict):
    """The frame's texture source: the resident atlas when it fits ``Option "limits"
    "texturememory" [KB]`` (default 8192, as PRMan; its file levels are read then), else a
    device tile cache of that size over it (Warp and OpenCL) (paper 5.2: out-of-core
    textures; results are identical, misses cost re-runs).  The cache reads the tiles it
    needs from the texture files (no whole level is loaded) through a host LRU of
    ``Option "limits" "hosttexturememory" [KB]`` (default 65536)."""
    if atlas is None:
        return None
    limits = scene.limits or {}
    limit = limits.get("texturememory")
    # The llvm backend shades in host memory: a device pool would only add copies.
    if limit is None or backend == "llvm" or atlas.resident_bytes() <= float(limit) * 1024:
        atlas.materialize()
        return atlas
    from rslc.backends.texture_cache import HOST_BYTES, TILE, TileCache
    channels = max([e.levels[0].shape[2] for e in atlas.entries.values()], default=1)
    tile_bytes = TILE * TILE * channels * 4
    host = limits.get("hosttexturememory")
    host_bytes = HOST_BYTES if host is None else int(float(host) * 1024)
    cache = TileCache(atlas, max(1, int(float(limit) * 1024) // tile_bytes), host_bytes=host_bytes)
    counters["_texture_cache"] = cache
    return cache


def _displacement_bound(prim) -> float:
    """``Attribute "displacementbound" "sphere"`` in camera units (object space scaled)."""
    pv = prim.attributes.attribute("displacementbound", "sphere")
    if pv is None:
        return 0.0
    radius = float(np.asarray(pv.values).reshape(-1)[0])
    scale = np.abs(np.linalg.det(np.asarray(prim.object_to_camera)[:3, :3])) ** (1.0 / 3.0)
    return radius * scale


class Frame:
    """What every region of one frame shares: the scene, its patches and compiled pipelines,
    the backend/device, the output channels, and the running stage times and counters."""

    def __init__(self, scene, patches, pipelines, backend, device, channels, times, counters, progress):
        import importlib
        self.scene, self.patches, self.pipelines = scene, patches, pipelines
        self.backend, self.device, self.channels = backend, device, channels
        self.times, self.counters, self.progress = times, counters, progress
        self.runner = importlib.import_module(f"rslc.backends.{backend}.device")
        self.bar = None
        self.textures = None          # the frame's TextureAtlas (runtime.textures.atlas_for)
        self.motion = None            # runtime.motion.render.MotionSetup (None: static)

    def add_time(self, stage: str, t0: float) -> None:
        self.times[stage] = self.times.get(stage, 0.0) + time.perf_counter() - t0

    def dice(self, dice_list):
        from runtime.geometry.dice import dice
        t0 = time.perf_counter()
        grids = dice(self.patches, dice_list, self.device)
        if self.motion is not None:
            grids = self.motion.dice_knots(grids, dice_list, self.device)
        self.add_time("dice", t0)
        self.counters["grids"] += grids.grids
        self.counters["micropolygons"] += int(np.sum((grids.nu - 1) * (grids.nv - 1)))
        return grids

    def dice_shade_sample(self, dice_list, fb, sublists=None) -> None:
        """Dice ``dice_list``, shade its grids per primitive and sample them into ``fb``.
        ``sublists(prim_index, grid_indices) -> iterable of index arrays`` splits a
        primitive's grids into shading batches (the shading scheduler); default: one batch."""
        self.sample_grids(self.dice(dice_list), fb, sublists, np.arange(dice_list.count))

    def shade_groups(self, grids, among=None):
        """Grid indices (of ``among``, default all) grouped by primitive, in primitive order:
        kernel inputs are uniform per primitive.  Without ``among``, on Warp and llvm, the primitives
        sharing a compiled pipeline form one group (shaded together, see :meth:`shade`)."""
        index = np.arange(grids.grids) if among is None else np.asarray(among)
        prim = grids.prim[index]
        key = prim
        if among is None and self.backend in BATCHING:
            pipeline_of, codes = {}, {}
            for p in np.unique(prim).tolist():
                pipeline_of[p] = codes.setdefault(self.pipelines[p].artifact.content_hash, len(codes))
            key = np.array([pipeline_of[p] for p in prim.tolist()], np.int64)
        order = np.lexsort((prim, key))
        cuts = np.flatnonzero(np.diff(key[order])) + 1
        return [index[part] for part in np.split(order, cuts)] if order.size else []

    def sample_grids(self, grids, fb, sublists=None, records=None) -> None:
        """Shade ``grids`` and sample them into ``fb`` (see :meth:`shade`)."""
        for shaded, _ in self.shade(grids, sublists, records):
            t0 = time.perf_counter()
            fb.add(shaded)
            self.add_time("sample", t0)

    def shade(self, grids, sublists=None, records=None):
        """Shade ``grids``; yields ``(ShadedBatch, grid indices)`` per primitive and shading
        batch.  ``records`` (per grid) are the grids' indices in the frame's dice list, which
        fix their micropolygon ids (depth-tie order) whatever the schedule.

        On Warp and llvm, the grids of every primitive sharing a compiled pipeline are shaded by one
        launch per batch (each primitive its own row of uniform inputs and its own seed; a
        frame of 1,900 small objects is a handful of launches, not 1,900 round trips); the
        other backends shade per primitive.  The values are the same either way."""
        records = np.arange(grids.grids) if records is None else np.asarray(records, np.int64)
        if self.progress and self.bar is None:
            from tqdm import tqdm
            self.bar = tqdm(unit="vtx", desc="shading", leave=False)
        for group in self.shade_groups(grids):
            first = int(grids.prim[group[0]])
            batches = sublists(first, group) if sublists is not None else [group]
            for batch in batches:
                batch = np.asarray(batch)
                pieces = self.shade_groups(grids, batch) if self.backend in BATCHING else [batch]
                t0 = time.perf_counter()
                shaded = self._shade_pieces(grids, pieces, records)
                self.add_time("shade", t0)
                yield from shaded

    def _shade_pieces(self, grids, pieces, records) -> list:
        """Shade ``pieces`` (grid indices of one primitive each, one pipeline): one launch."""
        from runtime.sampling.framebuffer import ShadedBatch
        from runtime.shading.bind import BindError, shading_inputs
        work = []
        for piece in pieces:
            prim_index = int(grids.prim[piece[0]])
            prim = self.scene.primitives[prim_index]
            sub = grids.select(piece)
            host = {name: sub.numpy(name) for name in sub.arrays}
            try:
                inputs = shading_inputs(self.pipelines[prim_index], host, prim, self.scene)
            except BindError as error:
                raise RenderError(f"{prim.span}: {error}" if prim.span else str(error)) from None
            work.append((piece, prim_index, prim, sub, host, inputs))
        artifact = self.pipelines[work[0][1]].artifact
        kwargs = {"device": self.device} if self.backend == "warp" else {}
        merged = self.runner.merge_objects(artifact, [(w[5], w[3].batch()) for w in work]) \
            if len(work) > 1 else None
        if merged is not None:
            inputs, batch, rows, grid_rows = merged
            seeds = np.concatenate([np.full(len(w[0]), w[1], np.int64) for w in work])
            out = self.runner.run(artifact, inputs, batch, textures=self.textures, rows=rows,
                                  grid_rows=grid_rows, grid_seeds=seeds, **kwargs)
            outs = self.runner.split_outputs(artifact, out, [(w[3].size, len(w[0])) for w in work])
        else:
            outs = [self.runner.run(self.pipelines[w[1]].artifact, w[5], w[3].batch(), seed=w[1],
                                    textures=self.textures, **kwargs) for w in work]
        result = []
        for (piece, prim_index, prim, sub, host, _), out in zip(work, outs):
            bad = _sanitize(out, host)
            if bad:
                self.counters["nonfinite_vertices"] = self.counters.get("nonfinite_vertices", 0) + bad
            shaded = _shaded_batch(ShadedBatch, sub, host, out, prim, self.channels, self.device)
            shaded.ids = records[piece].astype(np.int64) * MICROPOLYGON_ID_STRIDE
            if self.motion is not None:
                self.motion.attach(shaded, host, out, self.device)
            self.counters["shaded_vertices"] += sub.size
            if self.bar is not None:
                self.bar.update(sub.size)
            result.append((shaded, np.asarray(piece)))
        return result


def _sanitize(out: dict, host: dict) -> int:
    """The non-finite policy: a vertex whose shaded Ci, Oi or displaced P is NaN or infinite
    (a division by zero, sqrt/log of a negative, pow overflow in a shader) gets Ci = 0,
    Oi = 1 and its undisplaced P, so it renders as an opaque black point of its own
    micropolygons and never spreads to other pixels through compositing or the filter.
    Returns how many vertices were repaired (``--stats``: non-finite vertices)."""
    repaired = 0
    for name, value in list(out.items()):          # AOV outputs: non-finite values become 0
        if name in ("Ci", "Oi", "P") or np.ndim(value) == 0:
            continue
        value = np.asarray(value)
        if value.dtype.kind == "f" and not np.isfinite(value).all():
            rows = ~np.isfinite(value).reshape(value.shape[0], -1).all(axis=1)
            repaired += int(rows.sum())
            out[name] = np.where(np.isfinite(value), value, 0.0)
    bad = None
    for name in ("Ci", "Oi", "P"):
        value = out.get(name)
        if value is None or np.ndim(value) == 0:
            continue
        value = np.asarray(value)
        rows = ~np.isfinite(value).reshape(value.shape[0], -1).all(axis=1)
        bad = rows if bad is None else (bad | rows) if bad.shape == rows.shape else bad
    if bad is None or not bad.any():
        return repaired
    for name, fill in (("Ci", 0.0), ("Oi", 1.0)):
        value = out.get(name)
        if value is not None and np.ndim(value) and np.asarray(value).shape[0] == bad.shape[0]:
            value = np.array(value, dtype=np.float64)
            value[bad] = fill
            out[name] = value
    if "P" in out and np.ndim(out["P"]) and np.asarray(out["P"]).shape[0] == bad.shape[0]:
        P = np.array(out["P"], dtype=np.float64)
        finite = np.isfinite(P).all(axis=1)
        P[~finite] = np.asarray(host["P"], np.float64)[~finite]
        out["P"] = P
    return int(bad.sum()) + repaired


def _shaded_batch(ShadedBatch, sub, host, out, prim, channels, device):
    import warp as wp
    attrs = prim.attributes

    def vec3(a):
        return wp.array(np.ascontiguousarray(np.asarray(a, np.float32).reshape(-1, 3)), dtype=wp.vec3, device=device)

    n = sub.size
    P = out.get("P", host["P"])
    ci, oi = _per_vertex(out["Ci"], n, 3), _per_vertex(out["Oi"], n, 3)
    arrays = {"P": vec3(P), "Ci": vec3(ci), "Oi": vec3(oi), "Ng": vec3(host["Ng"])}
    for name, width in channels:
        value = out.get(name, host.get(name))
        if name == "N" and "N" in out:
            value = out["N"]
        if value is None:
            value = np.zeros((n, width))
        value = _per_vertex(value, n, width)
        arrays[name] = vec3(value) if width == 3 else wp.array(
            np.ascontiguousarray(np.asarray(value, np.float32).reshape(n, width)[:, 0] if width == 1
                                 else np.asarray(value, np.float32).reshape(n, width)), dtype=wp.float32,
            device=device)
    grids = sub.grids
    return ShadedBatch(sub.nu, sub.nv, sub.start, arrays,
                       matte=np.full(grids, int(attrs.matte), np.int32),
                       sides=np.full(grids, int(attrs.sides), np.int32),
                       smooth=np.full(grids, int(attrs.shading_interpolation == "smooth"), np.int32))


def _per_vertex(value, n: int, width: int) -> np.ndarray:
    value = np.asarray(value, np.float64)
    if value.shape[:1] != (n,):
        value = np.broadcast_to(value.reshape(-1)[:width] if value.size >= width else value, (n, width))
    return value.reshape(n, width) if width > 1 else value.reshape(n)
