"""Running a Warp :class:`~rslc.backends.base.Artifact` on a Warp device ("cpu", "cuda:N").

Each artifact's source is written to ``<cache>/rslc_warp/rslc_warp_<content_hash>.py`` (Warp
compiles functions from files: it needs ``inspect.getsource``, so ``exec`` of a string will not
do) and imported with importlib, once per process; ``<cache>`` is ``$WARP_CACHE_PATH`` when set,
else Warp's kernel cache directory, which Warp itself keys by module content.  A failed
build is a :class:`~rslc.backends.base.BuildError` whose message starts with the RSL
``file:line`` of the generated line Warp complained about (via ``Artifact.line_map``).

``run(artifact, inputs, batch, seed, device)`` shades a batch of grids (plan.py's layout):
``batch`` lists ``(nu, nv)`` per grid; vertex arrays are the grids' vertices concatenated.
Inputs are keyed by slot name, shaped as the reference interpreter's values: varying ``(N,)``,
``(N, 3)``, ``(N, 4, 4)`` (arrays ``(N, L, ...)``), or a uniform value broadcast to every
vertex; uniform slots take scalars/tuples/``(4, 4)``.  String-token slots accept text, turned
into tokens of ``strings`` (default: a copy of ``artifact.strings``; pass a list to see the
strings a run added).  Missing parameters take their defaults (``meta["defaults"]``), missing
``space:X:X`` matrices the identity.  Results: varying outputs ``(N, ...)``; uniform outputs
``(G, ...)`` per grid, or the bare value for one grid.  Float values come back as float64,
bools as bool, string tokens as float64 (as the interpreter gives them).  ``textures`` (a
:class:`~rslc.backends.texture_source.TextureAtlas`) is what texture/environment/shadow lookups
read, as the kernels' ``tex_*`` arrays with its names mapped to the run's string tokens; without
one, every lookup returns its "fill" option.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import sys
from typing import Any

import numpy as np

from ...ssa.types import Kind, parse_type
from ..base import Artifact, BuildError, SlotInfo
from ..host_buffers import default_value, host_array, merge_objects, split_outputs  # noqa: F401 (runner API)
from ..host_buffers import element_shape as _element_shape
from ..host_buffers import result as _result
from ..plan import run_stages
from ..texture_cache import TileCache, shade_with_cache
from ..texture_source import TextureAtlas, buffers_for

_MODULES: dict[str, Any] = {}
_BUILT: set[tuple] = set()
_OPTIONS: dict[str, Any] = {}


def configure(**options) -> None:
    """Warp module options for the artifacts loaded from now on (e.g. ``optimization_level=0``:
    CPU builds about three times faster, for tests).  Options are part of Warp's module hash."""
    _OPTIONS.update(options)


def _warp():
    import warp as wp
    if not getattr(_warp, "ready", False):
        wp.config.log_level = wp.LOG_WARNING
        wp.init()
        _warp.ready = True
    return wp


def devices() -> list[str]:
    """The Warp devices present: "cpu", then "cuda:0".. when CUDA is available."""
    wp = _warp()
    return ["cpu"] + [f"cuda:{k}" for k in range(wp.get_cuda_device_count())]


def cache_dir() -> str:
    wp = _warp()
    base = os.environ.get("WARP_CACHE_PATH") or wp.config.kernel_cache_dir
    path = os.path.join(os.path.realpath(base), "rslc_warp")
    os.makedirs(path, exist_ok=True)
    return path


def module_path(artifact: Artifact) -> str:
    return os.path.join(cache_dir(), f"rslc_warp_{artifact.content_hash}.py")


def load(artifact: Artifact, device: str = "cpu"):
    """The imported Python module of ``artifact``, its kernels built for ``device``."""
    wp = _warp()
    digest = hashlib.sha256(artifact.source.encode()).hexdigest()[:8]
    key = f"{artifact.content_hash}_{digest}"
    module = _MODULES.get(key)
    path = module_path(artifact)
    if module is None:
        existing = None
        if os.path.exists(path):
            with open(path, encoding="utf-8") as handle:
                existing = handle.read()
        if existing != artifact.source:
            tmp = f"{path}.{os.getpid()}.tmp"
            with open(tmp, "w", encoding="utf-8") as handle:
                handle.write(artifact.source)
            os.replace(tmp, path)
        name = f"rslc_warp_{key}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as error:  # a generated-source bug: point at the RSL line
            del sys.modules[name]
            raise _build_error(artifact, path, error) from error
        _MODULES[key] = module
    if _OPTIONS:
        wp.set_module_options(dict(_OPTIONS), module)
    built = (key, str(device), tuple(sorted(_OPTIONS.items())))
    if built not in _BUILT:
        try:
            wp.load_module(module, device=device)
        except Exception as error:
            raise _build_error(artifact, path, error) from error
        _BUILT.add(built)
    return module


def _build_error(artifact: Artifact, path: str, error: Exception) -> BuildError:
    text = str(error)
    line = getattr(error, "lineno", None)
    found = re.search(re.escape(os.path.basename(path)) + r":(\d+)", text)
    if found:
        line = int(found.group(1))
    where = artifact.rsl_location(line) if line else None
    prefix = f"{where}: " if where else ""
    at = f" (generated line {line} of {path})" if line else f" ({path})"
    first = text.strip().splitlines()[0] if text.strip() else type(error).__name__
    return BuildError(f"{prefix}warp build failed{at}: {first}")


# ---------------------------------------------------------------------------------- buffers

def _host_array(info: SlotInfo, value, n: int, strings: list[str]) -> np.ndarray:
    """The slot's host buffer (host_buffers.host_array)."""
    return host_array(info, value, n, strings)


def _default(artifact: Artifact, name: str):
    return default_value(artifact, name, "warp")


def _wp_dtype(wp, t):
    if t.kind in (Kind.INT, Kind.BOOL, Kind.STRING):
        return wp.int32
    return {(): wp.float32, (3,): wp.vec3, (4, 4): wp.mat44}[_element_shape(t)]


def _packed_host(artifact: Artifact, buffer: str, rows: list[dict], infos: dict, n: int, grids: int,
                 strings: list[str]) -> np.ndarray:
    """The host array of packed buffer ``buffer``: one row of uniform inputs at their offsets
    per object ("a_uf"/"a_ui", len(rows) x stride), or zeros for the grid temporaries
    ("u_gf"/"u_gi", G x stride)."""
    size = int(artifact.meta["packed_size"][buffer])
    dtype = np.int32 if buffer.endswith("i") else np.float32
    if buffer.startswith("u_"):
        return np.zeros(max(1, size * grids), dtype)
    host = np.zeros(max(1, size * len(rows)), dtype)
    for r, values in enumerate(rows):
        base = r * size
        for name, offset, width in artifact.meta["packed"][buffer]:
            value = values[name] if name in values else _default(artifact, name)
            host[base + offset:base + offset + width] = \
                _host_array(infos[("in", name)], value, n, strings).reshape(-1)[:width]
    return host


def run(artifact: Artifact, inputs: dict[str, Any], batch: list[tuple[int, int]], seed: int = 0,
        device: str = "cpu", strings: list[str] | None = None, timings: list | None = None,
        repeat: int = 0, textures: TextureAtlas | TileCache | None = None,
        rows: list[dict] | None = None, grid_rows=None, grid_seeds=None) -> dict[str, np.ndarray]:
    """Shade the grids of ``batch`` (see the module docstring); returns outputs by name.

    ``textures`` is the atlas the texture/environment/shadow lookups read (its names mapped to
    the run's string tokens); None: every lookup returns its "fill" option.  A
    :class:`~rslc.backends.texture_cache.TileCache` pages tiles into its fixed pool instead:
    the batch is re-run (state reset) until no lookup misses (texture_cache module doc).

    Several objects in one launch: ``rows`` lists each object's uniform inputs (a dict per
    object; default ``[inputs]``), ``grid_rows`` (G ints) names each grid's row and
    ``grid_seeds`` (G ints) its seed (default ``seed``); varying inputs are the objects'
    vertices concatenated in grid order, in ``inputs``.

    With ``timings`` (a list) and ``repeat`` > 0, the stage kernels are launched ``repeat`` more
    times on the uploaded arrays and the wall time of each launch sequence (device synchronised)
    is appended: kernel time without transfers, for benchmarks."""
    wp = _warp()
    from .noiselib import perm_array
    module = load(artifact, device)
    strings = list(artifact.strings) if strings is None else strings
    sizes = [nu * nv for nu, nv in batch]
    n, grids = sum(sizes), len(batch)
    starts = np.cumsum([0] + sizes[:-1]).astype(np.int32)
    vgrid = np.repeat(np.arange(grids, dtype=np.int32), sizes)
    seed32 = int(np.uint32(seed & 0xFFFFFFFF).astype(np.int32))
    seeds = np.full(grids, seed32, np.int32) if grid_seeds is None else \
        np.asarray(grid_seeds, np.int64).astype(np.uint32).astype(np.int32)
    grow = np.zeros(grids, np.int32) if grid_rows is None else np.asarray(grid_rows, np.int32)
    rows = [inputs] if rows is None else rows
    layout = [wp.array(a, dtype=wp.int32, device=device) for a in
              (vgrid, starts, np.array([b[0] for b in batch], np.int32), np.array([b[1] for b in batch], np.int32),
               seeds, grow)]
    infos = {(group, s.name): s for group, slots in (("in", artifact.inputs), ("out", artifact.outputs),
                                                     ("temp", artifact.temps)) for s in slots}
    infos.update({("grid", s.name): s for s in artifact.temps if s.role == "grid"})
    loops = artifact.meta.get("loops", [])
    buffers = []
    hosts = []   # the host copy of each input buffer (None: zeroed), to reset a re-run
    outputs = {}
    flags = None
    for group, name in artifact.meta["args"]:
        if group == "packed":  # uniform inputs / grid temporaries in one buffer (codegen docstring)
            host = _packed_host(artifact, name, rows, infos, n, grids, strings)
            dtype = wp.int32 if name.endswith("i") else wp.float32
            hosts.append(host if name.startswith("a_") else None)
            buffers.append(wp.array(host, dtype=dtype, device=device))
            continue
        if group == "flags":  # one int per host-driven loop (plan.Loop)
            flags = wp.zeros(max(1, len(loops)), dtype=wp.int32, device=device)
            buffers.append(flags)
            hosts.append(None)
            continue
        info = infos[(group, name)]
        t = parse_type(info.type)
        dtype = _wp_dtype(wp, t)
        count = (t.length or 1) * (grids if group == "grid" else n if info.varying or group == "temp"
                                   else grids if group == "out" else 1)
        if group == "in":
            value = inputs[name] if name in inputs else _default(artifact, name)
            hosts.append(_host_array(info, value, n, strings))
            buffers.append(wp.array(hosts[-1], dtype=dtype, device=device))
        else:
            hosts.append(None)
            buffers.append(wp.zeros(max(count, 1), dtype=dtype, device=device))
            if group == "out":
                outputs[name] = buffers[-1]
    if n:
        cached = isinstance(textures, TileCache)
        if cached:
            atlas = list(textures.device_arrays(wp, device, strings))
        else:
            atlas = _resident_arrays(wp, textures, strings, device)   # tex_tokens, tex_header, tex_texels
        launch_args = [n, *layout, perm_array(device), *atlas, *buffers]
        launch = _launcher(artifact, module, launch_args, grids, device, flags)
        if cached:
            rerun = _cached_batch(artifact, inputs, batch, seed, device, strings, textures, launch, atlas[1],
                                  buffers, hosts, infos, (rows, grow, seeds))
            if rerun is not None:   # split or shaded resident: the halves' results
                return rerun
        else:
            launch()
        wp.synchronize_device(device)
        if timings is not None and repeat > 0:
            import time
            for _ in range(repeat):
                start = time.perf_counter()
                launch()
                wp.synchronize_device(device)
                timings.append(time.perf_counter() - start)
    return {name: _result(infos[("out", name)], buf.numpy(), n, grids) for name, buf in outputs.items()}


_UPLOADED: dict[tuple, tuple] = {}   # (device, id of a host buffer) -> (weakref to it, device array)


def _resident_arrays(wp, textures, strings, device: str) -> list:
    """The atlas's kernel buffers on ``device``.  The packed header and texels are the same
    host arrays until the atlas changes (TextureAtlas.pack caches them), so each is uploaded
    once per device, not once per shading batch (a frame shades hundreds of batches); an
    upload is dropped when its host array is freed.  The token table is small and per run."""
    import weakref
    out = []
    for b in buffers_for(textures, strings):
        dtype = wp.int32 if b.dtype == np.int32 else wp.float32
        if b.size < 4096:      # tokens, empty atlases: cheaper to upload than to track
            out.append(wp.array(b, dtype=dtype, device=device))
            continue
        key = (str(device), id(b))
        hit = _UPLOADED.get(key)
        if hit is None or hit[0]() is not b:
            hit = (weakref.ref(b), wp.array(b, dtype=dtype, device=device))
            _UPLOADED[key] = hit
            weakref.finalize(b, _UPLOADED.pop, key, None)
        out.append(hit[1])
    return out


def _cached_batch(artifact, inputs, batch, seed, device, strings, cache: TileCache, launch, header, buffers,
                  hosts, infos, objects):
    """Shade a batch through the tile cache (texture_cache.shade_with_cache): re-run with the
    buffers reset until no miss.  Returns None when this launch's buffers hold the result,
    else the outputs of the split halves or of the resident fallback."""
    wp = _warp()
    result = {}

    def launch_pass(again: bool) -> None:
        if again:
            for buf, host in zip(buffers, hosts):
                if host is None:
                    buf.zero_()
                else:
                    buf.assign(host)
        launch()
        wp.synchronize_device(device)

    def split() -> bool:
        if len(batch) < 2:
            return False
        result.update(_split_run(artifact, inputs, batch, seed, device, strings, cache, infos, objects))
        return True

    def resident() -> None:
        rows, grow, seeds = objects
        result.update(run(artifact, inputs, batch, seed, device, strings, textures=cache.atlas,
                          rows=rows, grid_rows=grow, grid_seeds=seeds))

    shade_with_cache(cache, launch_pass, header, lambda written: cache.device_update(wp, device, written),
                     split, resident)
    return result or None


def _split_run(artifact, inputs, batch, seed, device, strings, cache, infos, objects) -> dict:
    """The batch shaded as two batches of half its grids each (varying inputs sliced by
    vertex); outputs concatenated (uniform ones per grid)."""
    sizes = [nu * nv for nu, nv in batch]
    n, half = sum(sizes), len(batch) // 2
    cut = sum(sizes[:half])
    parts = []
    rows, grow, seeds = objects
    for lo, hi, g0, g1 in ((0, cut, 0, half), (cut, n, half, len(batch))):
        grids = batch[g0:g1]
        sub = {}
        for name, value in inputs.items():
            info = infos.get(("in", name))
            array = value if isinstance(value, np.ndarray) else None
            sliced = info is not None and info.varying and array is not None and array.ndim and array.shape[0] == n
            sub[name] = array[lo:hi] if sliced else value
        out = run(artifact, sub, grids, seed, device, strings, textures=cache, rows=rows,
                  grid_rows=grow[g0:g1], grid_seeds=seeds[g0:g1])
        parts.append({k: (v if infos[("out", k)].varying or len(grids) > 1 else np.asarray(v)[None])
                      for k, v in out.items()})
    return {k: np.concatenate([parts[0][k], parts[1][k]]) for k in parts[0]}


def _launcher(artifact: Artifact, module, launch_args: list, grids: int, device: str, flags):
    """One complete shading of the batch: the prologue over the grids (its ``n`` is G), then
    the stage kernels over the vertices with the plan's host-driven loops (plan.run_stages).
    Warp has no work-group barrier outside its tile API, so this is the only mode."""
    wp = _warp()
    stages = [getattr(module, name) for name in artifact.kernels]
    prologue = getattr(module, artifact.meta["prologue"]) if artifact.meta.get("prologue") else None
    n = launch_args[0]

    def launch():
        if prologue is not None:
            wp.launch(prologue, dim=grids, device=device, inputs=[grids, *launch_args[1:]])
        run_stages(len(stages), artifact.meta.get("loops", []),
                   lambda k: wp.launch(stages[k], dim=n, device=device, inputs=launch_args),
                   flags.zero_, lambda index: int(flags.numpy()[index]))
    return launch


