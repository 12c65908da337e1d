"""Per-object shading pipelines (paper 5.2): compose, optimise and compile through rslc, cached.

An object's pipeline is its displacement, surface and atmosphere shaders plus the lights that
illuminate it, composed by :func:`rslc.compose.assemble` into one entry (displacement moves P
and recomputes N before the surface runs) and compiled for one backend.  What is baked into
the kernel, and so forms the cache key:

* which shaders (resolved file paths) fill each role, and the light shaders in order;
* every string-valued instance parameter (space, texture, category names: the kernels take
  strings as compile-time tokens), after the shader defaults;
* the derivative scheme (``Attribute "derivatives" "centered" [1]``: central differences
  inside grids, as PRMan; default forward differences);
* the backend.

Numeric instance parameters, primitive variables, light positions and spaces are kernel
*inputs* (bound per batch by :mod:`runtime.shading.bind`), so a thousand plastic spheres with
different colours and the same lights share one kernel.  Lights are composed under handles
``0..k-1`` (their shader space is the input ``space:shader:K:...``), so objects lit by different
lights of the same shader types also share a kernel.  Compiles are memoised per process; the
backend caches built kernels on disk by the artifact's content hash.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rslc.compose import ShaderInstance as ComposeInstance
from rslc.compose import assemble
from rslc.driver import artifact as build_artifact
from rslc.driver import string_defaults
from rslc.passes.manager import PassContext

from . import library
from .library import ShaderError

ROLES = ("displacement", "surface", "atmosphere")
DEFAULT_SURFACE = "defaultsurface"


def python_value(pv):
    """A RIB PrimVar as the plain value rslc takes: float, tuple, str, or a list for arrays."""
    values = np.asarray(pv.values)
    if pv.type == "string":
        flat = [str(v) for v in values.reshape(-1)]
        return flat[0] if pv.array_size is None else flat
    flat = values.astype(np.float64).reshape(-1)
    width = {"float": 1, "integer": 1, "color": 3, "point": 3, "vector": 3, "normal": 3,
             "hpoint": 4, "matrix": 16}[pv.type]
    count = max(1, pv.array_size or 1)
    items = [float(flat[k]) if width == 1 else tuple(float(y) for y in flat[k:k + width])
             for k in range(0, width * count, width)] if flat.size else [0.0]
    if pv.array_size is None:
        return items[0]
    return items


@dataclass
class CompiledPipeline:
    """One compiled pipeline, shared by every object with the same key (see module doc);
    ``roles`` lists the shader roles composed (binding reads the values from each object)."""

    key: tuple
    artifact: object
    roles: tuple
    light_count: int
    stats: dict = field(default_factory=dict)


_PIPELINES: dict[tuple, CompiledPipeline] = {}


def _strings(loaded, ri_instance) -> dict[str, str]:
    """String-valued parameters of one shader instance (given values; defaults come later)."""
    out = {}
    if ri_instance is None:
        return out
    for name, pv in ri_instance.params.items():
        if pv.type == "string":
            out[name] = python_value(pv)
    return out


def pipeline_for(prim, scene, backend: str) -> CompiledPipeline:
    """The compiled pipeline of primitive ``prim`` (cached).  Raises ShaderError."""
    attrs = prim.attributes
    searchpath = tuple(scene.searchpaths.get("shader", ()))
    role_ri = {"surface": attrs.surface, "displacement": attrs.displacement,
               "atmosphere": attrs.atmosphere}
    loaded = {}
    for role, inst in role_ri.items():
        if inst is not None:
            loaded[role] = library.load(inst.name, searchpath)
    if "surface" not in loaded:
        loaded["surface"] = library.load(DEFAULT_SURFACE)
    expected = {"surface": "surface", "displacement": "displacement", "atmosphere": "volume"}
    for role, shader in loaded.items():
        if shader.kind != expected[role]:
            raise ShaderError(f'{shader.path}: shader "{shader.name}" is a {shader.kind} shader, '
                              f"used as {role}")
    lights = tuple(light for light in prim.lights if not light.area)
    light_loaded = []
    for light in lights:
        shader = library.load(light.shader.name, searchpath)
        if shader.kind != "light":
            raise ShaderError(f'{shader.path}: shader "{shader.name}" is a {shader.kind} shader, '
                              f"used as a light")
        light_loaded.append(shader)
    strings = {role: _strings(loaded[role], role_ri.get(role)) for role in loaded}
    light_strings = [_strings(s, light.shader) for s, light in zip(light_loaded, lights)]
    pv = attrs.attribute("derivatives", "centered")
    scheme = "centered" if pv is not None and np.asarray(pv.values).size and \
        float(np.asarray(pv.values).flat[0]) != 0 else "forward"
    key = (backend, scheme, tuple((r, loaded[r].path, tuple(sorted(strings[r].items()))) for r in ROLES if r in loaded),
           tuple((s.path, tuple(sorted(ls.items()))) for s, ls in zip(light_loaded, light_strings)))
    cached = _PIPELINES.get(key)
    if cached is not None and still_valid(scene, cached.stats.get("textureinfo")):
        return cached
    instances = {role: ComposeInstance(loaded[role].module, dict(strings[role])) for role in loaded}
    light_instances = [ComposeInstance(s.module, dict(ls), handle=str(k))
                       for k, (s, ls) in enumerate(zip(light_loaded, light_strings))]
    module = assemble(surface=instances.get("surface"), displacement=instances.get("displacement"),
                      atmosphere=instances.get("atmosphere"), lights=light_instances)
    specialization = string_defaults(module)
    for role, values in strings.items():
        specialization.update({f"{role}:{k}": v for k, v in values.items()})
    for k, values in enumerate(light_strings):
        specialization.update({f"light{k}:{name}": v for name, v in values.items()})
    queries = _queries(scene, prim)
    ctx = PassContext(specialization=specialization, queries=queries)
    try:
        art = build_artifact(module, backend, ctx, derivatives=scheme)
    except ShaderError:
        raise
    except Exception as error:  # a compiler limitation: say which shaders, never a traceback
        names = ", ".join(f"{r} {loaded[r].name}" for r in loaded)
        raise ShaderError(f"cannot compile the shading pipeline ({names}) for {backend}: {error}") from None
    compiled = CompiledPipeline(key, art, tuple(loaded), len(lights))
    compiled.stats["textureinfo"] = dict(queries["textureinfo"].asked)   # the answers folded in
    _PIPELINES[key] = compiled
    return compiled


def still_valid(scene, asked) -> bool:
    """Whether a cached pipeline's folded textureinfo answers still hold (files unchanged)."""
    from runtime.textures.info import still_valid as unchanged
    return unchanged(scene, asked or {})


def _queries(scene, prim) -> dict:
    """Answers for attribute()/option()/rendererinfo() the passes may fold at compile time.

    Only values that are the same for every object sharing the kernel may be folded; the
    per-object ones (identifier:name, user attributes) are left to run time (empty here).
    textureinfo() is answered from the scene's texture files (:mod:`runtime.textures.info`);
    its answers are kept with the compiled pipeline and re-checked on reuse."""
    from runtime.textures.info import TextureInfo
    cam = scene.camera
    return {"attribute": {}, "rendererinfo": {"renderer": "RenderAnts", "version": (0.0, 1.0, 0.0, 0.0)},
            "option": {"Format": (float(cam.xres), float(cam.yres), float(cam.pixel_aspect))},
            "textureinfo": TextureInfo(scene)}
