"""JIT-compiling and running an LLVM :class:`~rslc.backends.base.Artifact` on the host CPU.

Compilation (:func:`load`).  The artifact's IR text is parsed, optimised by LLVM's new pass
manager at -O3 (loop and SLP vectorisation on) for a target machine of the host CPU's name and
features, and compiled by MCJIT.  Object code is cached twice, keyed by ``content_hash`` plus a
digest of the IR and of the host CPU: in-process (the compiled functions, :data:`_LOADED`) and
on disk (``$RSLC_LLVM_CACHE``, else ``~/.cache/rslc/llvm``: ``<key>.o``) through MCJIT's object
cache hooks, so an unchanged pipeline is neither optimised nor code-generated again.
:data:`STATS` counts the JIT compilations (``"jit"``), disk hits and memory hits.

Running (:func:`run`) has the contract of :func:`rslc.backends.warp.device.run`: ``inputs`` by
slot name (varying ``(N, ...)`` or broadcast, uniform values; text for string tokens),
``batch`` the ``(nu, nv)`` of each grid; outputs varying ``(N, ...)``, uniform ``(G, ...)`` (the
bare value for one grid), floats as float64, bools as bool.  The grids are cut into contiguous
chunks of about equal vertex counts, shaded in parallel on a thread pool (``threads``, default
``os.cpu_count()``); each chunk runs the prologue and the stages over its own grids, with its
own host-driven loop flags (plan.run_stages; a grid's result depends only on its own
vertices, so the results are the same for any thread count, bit for bit).  The per-vertex
scratch buffer of hoisted uniform loops (:mod:`.pieces`, ``meta["scratch"]`` floats per
vertex) is allocated per run; chunks touch disjoint vertices of it.  The functions are
called through ctypes, which releases the GIL; no Python runs per vertex.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import re
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ...ssa.types import Kind, parse_type
from ..base import Artifact, BuildError, SlotInfo
from ..host_buffers import default_value, host_array, merge_objects, split_outputs  # noqa: F401 (runner API)
from ..host_buffers import result as _result
from ..plan import run_stages
from ..texture_source import TextureAtlas, buffers_for


STATS = {"jit": 0, "disk_hits": 0, "memory_hits": 0}
_LOADED: dict[str, "Compiled"] = {}
_LOCK = threading.Lock()
_LLVM: dict = {}


def _llvm():
    """llvmlite.binding, initialised once, and the host target machine (-O3)."""
    if not _LLVM:
        import llvmlite.binding as llvm
        llvm.initialize_native_target()
        llvm.initialize_native_asmprinter()
        target = llvm.Target.from_default_triple()
        cpu, features = llvm.get_host_cpu_name(), llvm.get_host_cpu_features().flatten()
        _LLVM.update(llvm=llvm, tm=target.create_target_machine(cpu=cpu, features=features, opt=3),
                     host=f"{llvm.get_default_triple()}:{cpu}:{features}")
    return _LLVM["llvm"], _LLVM["tm"]


def cache_dir() -> str:
    path = os.environ.get("RSLC_LLVM_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "rslc", "llvm")
    os.makedirs(path, exist_ok=True)
    return path


def cache_key(artifact: Artifact) -> str:
    _llvm()
    digest = hashlib.sha256((artifact.source + _LLVM["host"]).encode()).hexdigest()[:16]
    return f"{artifact.content_hash}_{digest}"


def _build_error(artifact: Artifact, error: Exception) -> BuildError:
    """A BuildError starting with the RSL file:line of the IR line LLVM complained about."""
    text = str(error).strip()
    found = re.search(r"<string>:(\d+):", text)
    line = int(found.group(1)) if found else None
    where = artifact.rsl_location(line) if line else None
    prefix = f"{where}: " if where else ""
    at = f" (IR line {line})" if line else ""
    first = text.splitlines()[0] if text else type(error).__name__
    return BuildError(f"{prefix}llvm build failed{at}: {first}")


class Compiled:
    """An artifact's compiled functions (ctypes callables) and the engine that owns them."""

    def __init__(self, engine, stages: list, prologue):
        self.engine = engine
        self.stages = stages
        self.prologue = prologue


def _optimise(llvm, tm, module) -> None:
    pto = llvm.create_pipeline_tuning_options(speed_level=3)
    pto.loop_vectorization = True
    pto.slp_vectorization = True
    pto.loop_unrolling = True
    pb = llvm.create_pass_builder(tm, pto)
    pb.getModulePassManager().run(module, pb)


def _parse(llvm, tm, artifact: Artifact):
    try:
        module = llvm.parse_assembly(artifact.source)
        module.triple = tm.triple
        module.data_layout = str(tm.target_data)
        module.verify()
    except RuntimeError as error:
        raise _build_error(artifact, error) from error
    return module


def optimised_ir(artifact: Artifact) -> str:
    """The artifact's IR after the -O3 pipeline for the host (what MCJIT compiles): to see
    what the loop vectoriser made of the vertex loops (``vector.body`` blocks)."""
    llvm, tm = _llvm()
    module = _parse(llvm, tm, artifact)
    _optimise(llvm, tm, module)
    return str(module)


def load(artifact: Artifact) -> Compiled:
    """The compiled functions of ``artifact`` (JIT-compiled at most once per cache key)."""
    key = cache_key(artifact)
    with _LOCK:
        found = _LOADED.get(key)
        if found is not None:
            STATS["memory_hits"] += 1
            return found
        llvm, tm = _llvm()
        path = os.path.join(cache_dir(), f"{key}.o")
        cached = None
        if os.path.exists(path):
            with open(path, "rb") as handle:
                cached = handle.read()
        module = _parse(llvm, tm, artifact)
        if cached is None:
            _optimise(llvm, tm, module)
        engine = llvm.create_mcjit_compiler(module, tm)

        def notify(_module, buffer: bytes) -> None:
            STATS["jit"] += 1
            tmp = f"{path}.{os.getpid()}.{threading.get_ident()}.tmp"
            with open(tmp, "wb") as handle:
                handle.write(buffer)
            os.replace(tmp, path)

        def getbuffer(_module):
            if cached is not None:
                STATS["disk_hits"] += 1
            return cached

        engine.set_object_cache(notify, getbuffer)
        engine.finalize_object()
        nslots = len(artifact.meta["args"])
        proto = ctypes.CFUNCTYPE(None, *([ctypes.c_void_p] * len(artifact.meta["layout"])),
                                 ctypes.c_int32, ctypes.c_int32, ctypes.c_int32, *([ctypes.c_void_p] * nslots))
        stages = [proto(engine.get_function_address(name)) for name in artifact.kernels]
        prologue = artifact.meta.get("prologue")
        compiled = Compiled(engine, stages, proto(engine.get_function_address(prologue)) if prologue else None)
        _LOADED[key] = compiled
        return compiled


_RETIRED: list = []


def clear_memory_cache() -> None:
    """Forget the in-process compiled artifacts, so the next load reads the disk cache (for
    tests).  The engines are kept alive, not freed: freeing an MCJIT engine whose object cache
    hooks have run crashes llvmlite 0.50, and their code is small."""
    with _LOCK:
        _RETIRED.extend(_LOADED.values())
        _LOADED.clear()


# ---------------------------------------------------------------------------------- buffers

def _host_array(info: SlotInfo, value, n: int, strings: list[str]) -> np.ndarray:
    """The slot's host buffer (host_buffers.host_array), flattened: the JIT code indexes scalars."""
    return host_array(info, value, n, strings).reshape(-1)


def _default(artifact: Artifact, name: str):
    return default_value(artifact, name, "llvm")


def _chunks(sizes: list[int], count: int) -> list[tuple[int, int]]:
    """Contiguous grid ranges of about equal vertex counts (at most ``count``)."""
    total = sum(sizes)
    if not sizes:
        return []
    count = max(1, min(count, len(sizes)))
    out, start, acc = [], 0, 0
    for k, size in enumerate(sizes):
        acc += size
        if acc * count >= total * (len(out) + 1) and len(out) < count - 1:
            out.append((start, k + 1))
            start = k + 1
    if start < len(sizes):
        out.append((start, len(sizes)))
    return out


_POOLS: dict[int, ThreadPoolExecutor] = {}


def _pool(threads: int) -> ThreadPoolExecutor:
    """One persistent pool per thread count (its workers idle between runs)."""
    with _LOCK:
        pool = _POOLS.get(threads)
        if pool is None:
            pool = _POOLS[threads] = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rslc-llvm")
        return pool


def run(artifact: Artifact, inputs: dict[str, Any], batch: list[tuple[int, int]], seed: int = 0,
        textures: TextureAtlas | None = None, threads: int | None = None, strings: list[str] | None = None,
        timings: list | None = None, repeat: int = 0, rows: list[dict] | None = None, grid_rows=None,
        grid_seeds=None, **ignored) -> dict[str, np.ndarray]:
    """Shade the grids of ``batch`` (module docstring); returns the outputs by name.

    Several objects in one call (as the Warp runner): ``rows`` lists each object's uniform
    inputs, ``grid_rows`` each grid's row and ``grid_seeds`` its seed (default ``seed``);
    varying inputs are the objects' vertices concatenated, in ``inputs``.

    With ``timings`` (a list) and ``repeat`` > 0 the shading is repeated ``repeat`` more times
    on the same buffers and each wall time appended (no transfers to time on a CPU)."""
    compiled = load(artifact)
    strings = list(artifact.strings) if strings is None else strings
    sizes = [nu * nv for nu, nv in batch]
    n, grids = sum(sizes), len(batch)
    starts = np.cumsum([0] + sizes[:-1]).astype(np.int32)
    gnu = np.array([b[0] for b in batch], np.int32)
    gnv = np.array([b[1] for b in batch], np.int32)
    seed32 = int(np.uint32(seed & 0xFFFFFFFF).astype(np.int32))
    grow = np.zeros(grids, np.int32) if grid_rows is None else np.ascontiguousarray(grid_rows, np.int32)
    gseed = np.full(grids, seed32, np.int32) if grid_seeds is None else \
        np.asarray(grid_seeds, np.int64).astype(np.uint32).astype(np.int32)
    rows = [inputs] if rows is None else rows
    infos = {(group, s.name): s for group, slots in (("in", artifact.inputs), ("out", artifact.outputs),
                                                     ("temp", artifact.temps)) for s in slots}
    infos.update({("grid", s.name): s for s in artifact.temps if s.role == "grid"})
    buffers, outputs = [], {}
    for group, name in artifact.meta["args"]:
        info = infos[(group, name)]
        t = parse_type(info.type)
        width = (t.length or 1) * t.width
        if group == "in" and info.varying:
            value = inputs[name] if name in inputs else _default(artifact, name)
            buffers.append(_host_array(info, value, n, strings))
            continue
        if group == "in":      # one row per object (codegen: uniform inputs at grow[g])
            buffers.append(np.concatenate([
                _host_array(info, row[name] if name in row else _default(artifact, name), n, strings)
                for row in rows]))
            continue
        count = width * (grids if group == "grid" or (group == "out" and not info.varying) else n)
        dtype = np.int32 if t.kind in (Kind.INT, Kind.BOOL, Kind.STRING) else np.float32
        buffers.append(np.zeros(max(count, 1), dtype=dtype))
        if group == "out":
            outputs[name] = buffers[-1]
    if isinstance(textures, TextureAtlas) or textures is None:
        atlas = buffers_for(textures, strings)
    else:   # a TileCache: read its resident atlas
        atlas = buffers_for(getattr(textures, "atlas", None), strings)
    atlas = [np.ascontiguousarray(a) for a in atlas]
    scratch = np.zeros(max(1, n * int(artifact.meta.get("scratch", 0))), np.float32)   # pieces.py
    keep = [starts, gnu, gnv, grow, gseed, scratch, *atlas, *buffers]
    pointers = [a.ctypes.data for a in buffers]
    head = [a.ctypes.data for a in (starts, gnu, gnv, grow, gseed)] + [a.ctypes.data for a in atlas]
    loops = artifact.meta.get("loops", [])
    threads = threads or os.cpu_count() or 1
    chunks = _chunks(sizes, threads * 4 if threads > 1 else 1)

    def shade(chunk: tuple[int, int]) -> None:
        g0, g1 = chunk
        flags = np.zeros(max(1, len(loops)), np.int32)
        args = head + [flags.ctypes.data, scratch.ctypes.data]
        if compiled.prologue is not None:
            compiled.prologue(*args, g0, g1, seed32, *pointers)
        run_stages(len(compiled.stages), loops,
                   lambda k: compiled.stages[k](*args, g0, g1, seed32, *pointers),
                   lambda: flags.fill(0), lambda index: bool(flags[index]))

    def shade_all() -> None:
        if threads == 1 or len(chunks) == 1:
            for chunk in chunks:
                shade(chunk)
        else:
            list(_pool(threads).map(shade, chunks))

    if n:
        shade_all()
        if timings is not None and repeat > 0:
            import time
            for _ in range(repeat):
                begin = time.perf_counter()
                shade_all()
                timings.append(time.perf_counter() - begin)
    del keep
    return {name: _result(infos[("out", name)], buf, n, grids) for name, buf in outputs.items()}


