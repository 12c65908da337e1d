"""Interactive re-rendering (paper 7): edit the camera, a light or a material and render again,
re-running only the stages the edit invalidates.

    session = runtime.Session("scene.rib")          # parse, convert, compile: once
    session.render()                                 # first frame (shadow passes included)
    session.set_camera(orbit=(10, 0))                # re-split, re-dice, re-shade; maps kept
    session.set_light(2, intensity=20)               # re-shade only (no shadow pass)
    session.set_light(2, **{"from": [0, 4, -3]})     # re-renders that light's shadow map only
    session.set_surface("teapot", Kd=0.8)            # re-shade: no compile, no shadow pass
    image = session.render().image

What each edit invalidates (the paper: "we do not need to re-render shadow maps if only the
viewpoint and materials are changed ... only the shadow map of this light"):

============  ============================================================================
edit          re-run
============  ============================================================================
camera        the scene is re-expressed for the new ``world_to_camera`` (object, shader,
              light and named-space matrices; the patches' ``xform``), then split, dice,
              shade, sample, resolve.  Not re-run: parse, convert, compile, shadow passes
              (shadow maps are stored in world space; only the atlas's camera_to_world moves).
light         numeric parameters: shade onwards (they are kernel inputs).  When the edit
              changes what the light's shadow map depends on (``from``, ``to``,
              ``coneangle``, ``shadowname``, or the light's transform) its map -- and only its
              map -- is rendered again.  ``samples``, ``width``, ``bias``, ``intensity`` ...
              are read at lookup time: no shadow pass.
surface       numeric parameters: shade onwards, with the same compiled kernel.
============  ============================================================================

Specialised parameters: *string* instance parameters (texture, shadow, space and category
names) are compiled into the kernel as tokens -- the texture atlas, space matrices and
light categories are resolved at compile time from them (:mod:`runtime.shading.pipeline`), so
editing one costs a compile of the pipelines that use it (counted in ``stats["compiles"]``).
Numeric parameters (float, color, point, vector, normal, matrix) are kernel arguments: an
edit re-binds them and recompiles nothing.  ``bench/session.py`` measures what
specialising the numeric ones as well would buy per frame against the compile it costs.

Exactness: the session keeps the scene in *world-relative* form -- a RIB is parsed once with
the camera transform held aside (every world-block matrix is then object-to-world, computed
by the RIB's own operations), and a camera-space scene is expressed as ``M_world @
world_to_camera`` with one product per matrix.  A frame after any edit is therefore the
frame ``runtime.render`` gives for the edited RIB (camera given as ``Transform [...]``) bit
for bit when each world-block object has one transform (and up to the last bit of float64
for chains of transforms, where the RIB's association order differs).  An Ri-built
:class:`Scene` is made world-relative with ``inv(world_to_camera)`` (exact to rounding).
Lights and ``CoordinateSystem`` spaces declared before ``WorldBegin`` stay fixed to the
camera (a camera-fixed light's shadow map is rendered again after a camera edit).  Moving
objects' per-time matrices are re-expressed with the rest; a moving camera is not (the
session's camera is the one at shutter open).
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from types import MappingProxyType

import numpy as np

from runtime.ri import transforms as xf
from runtime.ri.state import LightSource, Scene, ShaderInstance

SHADOW_MAP_PARAMS = ("from", "to", "coneangle", "shadowname")


def _frozen(m) -> np.ndarray:
    m = np.array(m, dtype=np.float64)
    m.setflags(write=False)
    return m


# -- world-relative scene --------------------------------------------------------------------

def _parse_world_relative(path: str):
    """Parse ``path`` with the camera transform held aside at ``WorldBegin``.  Returns
    ``(scene, world_to_camera, fixed_spaces, fixed_lights)``: the scene's world-block matrices
    are object-to-world; spaces and lights made before ``WorldBegin`` are camera-relative."""
    from runtime.renderer import parse_rib_file
    held = []

    def hook(ri):
        world_begin = ri.WorldBegin

        def hold_camera(*args, **kwargs):
            state = ri.state
            if state is not None and not state.in_world:
                held.append((_frozen(state.ctm), set(state.coordinate_systems), set(state.lights)))
                state.ctm = xf.identity()
            return world_begin(*args, **kwargs)

        ri.WorldBegin = hold_camera          # the parser dispatches by getattr(ri, name)

    scene = parse_rib_file(path, hook)
    w2c, spaces, lights = held[-1]
    return scene, w2c, spaces, lights


def express(scene: Scene, m: np.ndarray, camera=None, fixed_spaces=(), fixed_lights=()) -> Scene:
    """``scene`` with every placement matrix ``X`` (primitives, shader instances, lights,
    named spaces except ``fixed_*``) replaced by ``X @ m`` and point/vector/normal parameters
    transformed again (:meth:`ShaderInstance.create`); ``camera`` replaces the camera.
    Shared objects (instances, attribute snapshots, lights) stay shared."""
    m = np.asarray(m, np.float64)
    shaders, attrs, lights = {}, {}, {}

    def shader(s, fixed=False):
        if s is None:
            return None
        if id(s) not in shaders:
            shaders[id(s)] = (s, s if fixed else ShaderInstance.create(s.kind, s.name, s.params,
                                                                         np.asarray(s.transform) @ m))
        return shaders[id(s)][1]

    def light(l):
        if id(l) not in lights:
            lights[id(l)] = (l, LightSource(l.handle, shader(l.shader, l.handle in fixed_lights), l.area))
        return lights[id(l)][1]

    def attributes(a):
        if id(a) not in attrs:
            attrs[id(a)] = (a, dataclasses.replace(
                a, surface=shader(a.surface), displacement=shader(a.displacement),
                atmosphere=shader(a.atmosphere), interior=shader(a.interior),
                exterior=shader(a.exterior), deformation=shader(a.deformation),
                area_light=shader(a.area_light)))
        return attrs[id(a)][1]

    def moved(p):
        """Transform blur: the per-time object-to-camera matrices move with the rest."""
        motion = getattr(p, "motion", None)
        if motion is None or getattr(motion, "xforms", None) is None:
            return {}
        return {"motion": dataclasses.replace(motion, xforms=tuple(_frozen(np.asarray(x) @ m)
                                                                   for x in motion.xforms))}

    scene_lights = tuple(light(l) for l in scene.lights)
    prims = tuple(dataclasses.replace(p, object_to_camera=_frozen(np.asarray(p.object_to_camera) @ m),
                                      attributes=attributes(p.attributes),
                                      lights=tuple(light(l) for l in p.lights), **moved(p))
                  for p in scene.primitives)
    spaces = {name: (s if name in fixed_spaces else _frozen(np.asarray(s) @ m))
              for name, s in scene.coordinate_systems.items()}
    return dataclasses.replace(scene, camera=camera or scene.camera, primitives=prims, lights=scene_lights,
                               coordinate_systems=MappingProxyType(spaces))


def _replace_shaders(scene: Scene, new: dict) -> Scene:
    """``scene`` with the shader instances ``new`` maps (``id(old) -> (old, new)``) swapped."""
    def pick(s):
        return new[id(s)][1] if s is not None and id(s) in new else s
    lights, attrs = {}, {}

    def light(l):
        if id(l) not in lights:
            lights[id(l)] = (l, l if id(l.shader) not in new else LightSource(l.handle, pick(l.shader), l.area))
        return lights[id(l)][1]

    def attributes(a):
        if id(a) not in attrs:
            attrs[id(a)] = (a, dataclasses.replace(
                a, surface=pick(a.surface), displacement=pick(a.displacement), atmosphere=pick(a.atmosphere),
                interior=pick(a.interior), exterior=pick(a.exterior), deformation=pick(a.deformation),
                area_light=pick(a.area_light)))
        return attrs[id(a)][1]

    prims = tuple(dataclasses.replace(p, attributes=attributes(p.attributes), lights=tuple(light(l) for l in p.lights))
                  for p in scene.primitives)
    return dataclasses.replace(scene, primitives=prims, lights=tuple(light(l) for l in scene.lights))


def _replace_surface(scene: Scene, indices, new: dict) -> Scene:
    """``scene`` with the surfaces of primitives ``indices`` swapped (``id(old) -> (old, new)``)."""
    prims = list(scene.primitives)
    for i in indices:
        p = prims[i]
        prims[i] = dataclasses.replace(p, attributes=dataclasses.replace(
            p.attributes, surface=new[id(p.attributes.surface)][1]))
    return dataclasses.replace(scene, primitives=tuple(prims))


def _coarser(scene: Scene, factor: float) -> Scene:
    """``scene`` with every ShadingRate multiplied by ``factor`` (a preview's dicing)."""
    attrs = {}

    def coarse(a):
        if id(a) not in attrs:
            attrs[id(a)] = (a, dataclasses.replace(a, shading_rate=a.shading_rate * factor))
        return attrs[id(a)][1]
    return dataclasses.replace(scene, primitives=tuple(dataclasses.replace(p, attributes=coarse(p.attributes))
                                                       for p in scene.primitives))


# -- parameter values ------------------------------------------------------------------------

def _declarations(inst, searchpath) -> dict:
    from runtime.shading.library import ShaderError, param_declarations
    try:
        return param_declarations(inst.name, searchpath)
    except ShaderError as error:
        raise ValueError(str(error)) from None


def _primvar(what: str, decl, value):
    from runtime.ri.decl import make_primvar
    from runtime.ri.errors import RibError
    if decl.is_string:
        if not isinstance(value, str):
            raise ValueError(f"{what}: parameter \"{decl.name}\" is a string, got {value!r}")
        raw = [value]
    else:
        if isinstance(value, bool) or isinstance(value, str):
            raise ValueError(f"{what}: parameter \"{decl.name}\" ({decl.type}) needs numbers, got {value!r}")
        raw = np.asarray(value, dtype=object).reshape(-1).tolist()
        if any(isinstance(v, (bool, str)) or not isinstance(v, (int, float, np.number)) for v in raw):
            raise ValueError(f"{what}: parameter \"{decl.name}\" ({decl.type}) needs numbers, got {value!r}")
        raw = [float(v) for v in raw]
        if not all(math.isfinite(v) for v in raw):
            raise ValueError(f"{what}: parameter \"{decl.name}\" must be finite, got {value!r}")
        width = decl.width
        if len(raw) != width:
            raise ValueError(f"{what}: parameter \"{decl.name}\" ({decl.type}) needs {width} "
                             f"number{'s' if width > 1 else ''}, got {len(raw)}")
    try:
        return make_primvar(decl, raw)
    except RibError as error:
        raise ValueError(f"{what}: {error}") from None


def _edited(inst, what: str, params: dict, searchpath):
    """A new ShaderInstance (same transform) with ``params`` set; the changed names."""
    if not params:
        raise ValueError(f"{what}: no parameters given")
    decls = _declarations(inst, searchpath)
    values = dict(inst.params)
    changed = set()
    for name, value in params.items():
        if name not in decls:
            raise ValueError(f"{what}: shader \"{inst.name}\" has no parameter \"{name}\" "
                             f"(parameters: {', '.join(sorted(decls)) or 'none'})")
        if decls[name].array_size is not None:
            raise ValueError(f"{what}: array parameter \"{name}\" cannot be edited")
        pv = _primvar(what, decls[name], value)
        old = values.get(name)
        if old is None or old.type != pv.type or not np.array_equal(np.asarray(old.values), np.asarray(pv.values)):
            changed.add(name)
        values[name] = pv
    return ShaderInstance.create(inst.kind, inst.name, values, inst.transform), changed


def _jsonable(pv, decl):
    if pv is None:
        return None
    values = np.asarray(pv.values).reshape(-1)
    if decl.is_string:
        return str(values[0])
    out = [float(v) for v in values[:decl.width]]
    return out[0] if decl.width == 1 else out


# -- camera edits ----------------------------------------------------------------------------

def _point(p, m) -> np.ndarray:
    h = np.append(np.asarray(p, np.float64)[:3], 1.0) @ m
    return h[:3] / h[3]


def _pair(name, value):
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"camera {name}: expected two numbers, got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"camera {name}: values must be finite, got {value!r}")
    return a, b


def _matrix(value) -> np.ndarray:
    try:
        m = np.asarray(value, dtype=np.float64).reshape(4, 4)
    except (TypeError, ValueError):
        raise ValueError(f"camera matrix: expected 16 numbers (row vectors, world -> camera), got {value!r}") from None
    if not np.all(np.isfinite(m)):
        raise ValueError("camera matrix: values must be finite")
    if abs(np.linalg.det(m[:3, :3])) < 1e-12 or abs(m[3, 3]) < 1e-12:
        raise ValueError("camera matrix: not invertible")
    return m


# -- the session -----------------------------------------------------------------------------

class Session:
    """A scene kept ready for re-rendering (module doc).  Every public method is thread-safe
    (one lock); edits raise ValueError naming the unknown handle, object or parameter and
    leave the session unchanged."""

    def __init__(self, scene_or_path, backend: str = "auto", device: str | None = None,
                 scheduler: str = "memory", memory_mb: float | None = None,
                 bucket_size: int | None = None, max_grid: int = 31):
        from runtime.renderer import check_options, prepare, resolve_backend
        from runtime.shading import pipeline as pipeline_module
        check_options(backend, scheduler, bucket_size)
        backend = resolve_backend(backend, device)
        self.backend, self.scheduler = backend, scheduler
        self.memory_mb, self.bucket_size, self.max_grid = memory_mb, bucket_size, max_grid
        self._lock = threading.RLock()
        self.stats = {"parses": 0, "converts": 0, "compiles": 0, "splits": 0, "shadow_maps": 0, "renders": 0}
        t0 = time.perf_counter()
        if isinstance(scene_or_path, Scene):
            w2c = _frozen(scene_or_path.world_to_camera)
            self._fixed_spaces, self._fixed_lights = {"camera"}, set()
            world = express(scene_or_path, np.linalg.inv(w2c), fixed_spaces=self._fixed_spaces)
        else:
            world, w2c, self._fixed_spaces, self._fixed_lights = _parse_world_relative(str(scene_or_path))
            self.stats["parses"] = 1
        self._world = world                  # source of truth: world-relative matrices
        self._w2c = w2c
        self._parse_time = time.perf_counter() - t0
        scene = self._expressed(w2c)
        before = len(pipeline_module._PIPELINES)
        self.prepared = prepare(scene, backend, device)
        self.stats["converts"] = 1
        self.stats["compiles"] += len(pipeline_module._PIPELINES) - before
        self.device = self.prepared.device
        self._splits = {}                    # shading-rate scale -> (dice list, displacement bounds)
        self._textures = None
        self._textures_ready = False
        self._pivot = self._scene_centre()
        self.last_frame_s = None

    # -- scene views ---------------------------------------------------------------------
    @property
    def scene(self) -> Scene:
        """The current (edited) scene in camera space: what ``runtime.render`` would take."""
        return self.prepared.scene

    @property
    def world_to_camera(self) -> np.ndarray:
        return self._w2c

    def _expressed(self, w2c) -> Scene:
        camera = dataclasses.replace(self._world.camera, world_to_camera=_frozen(w2c))
        return express(self._world, w2c, camera, self._fixed_spaces, self._fixed_lights)

    def _scene_centre(self) -> np.ndarray:
        from runtime.textures.shadows import _prim_corners
        points = []
        for prim in self._world.primitives:
            c = _prim_corners(prim)
            h = np.hstack([c, np.ones((len(c), 1))]) @ np.asarray(prim.object_to_camera)
            points.append(h[:, :3] / h[:, 3:4])
        if not points:
            return np.zeros(3)
        p = np.vstack(points)
        return 0.5 * (p.min(axis=0) + p.max(axis=0))

    def _searchpath(self):
        return tuple(self._world.searchpaths.get("shader", ()))

    # -- names ---------------------------------------------------------------------------
    def objects(self) -> dict:
        """Editable objects: name (``Attribute "identifier" "name"``) or index -> primitive
        indices, for primitives with a Surface shader."""
        out = {}
        for i, prim in enumerate(self._world.primitives):
            if prim.attributes.surface is None:
                continue
            pv = prim.attributes.attribute("identifier", "name")
            key = str(np.asarray(pv.values).reshape(-1)[0]) if pv is not None else i
            out.setdefault(key, []).append(i)
        return out

    def _object_indices(self, obj) -> list[int]:
        objects = self.objects()
        if isinstance(obj, str) and obj in objects:
            return objects[obj]
        if isinstance(obj, (int, np.integer)) and not isinstance(obj, bool):
            n = len(self._world.primitives)
            if not 0 <= int(obj) < n:
                raise ValueError(f"no primitive {obj} (the scene has {n})")
            if self._world.primitives[int(obj)].attributes.surface is None:
                raise ValueError(f"primitive {obj} has no Surface shader to edit")
            return [int(obj)]
        names = [k for k in objects if isinstance(k, str)]
        raise ValueError(f"unknown object {obj!r} (named objects: {', '.join(names) or 'none'}; "
                         f"or a primitive index 0..{len(self._world.primitives) - 1})")

    def _light(self, handle) -> LightSource:
        for light in self._world.lights:
            if light.handle == handle or str(light.handle) == str(handle):
                return light
        raise ValueError(f"unknown light handle {handle!r} (lights: "
                         f"{', '.join(str(l.handle) for l in self._world.lights) or 'none'})")

    # -- edits ---------------------------------------------------------------------------
    def set_camera(self, matrix=None, orbit=None, pan=None, zoom=None) -> np.ndarray:
        """Move the eye; returns the new world_to_camera.  ``matrix``: world -> camera (16
        numbers, row vectors, as RIB ``Transform``).  ``orbit=(yaw, pitch)`` degrees about
        the camera's vertical and horizontal axes through the scene centre; ``pan=(dx, dy)``
        moves the eye in camera units (the centre moves with it); ``zoom=f`` dollies towards
        the centre by ``f`` (perspective: its distance / f; orthographic: the screen window
        / f).  Applied in the order matrix, orbit, pan, zoom."""
        with self._lock:
            w2c = np.array(self._w2c)
            camera = self._world.camera
            if matrix is not None:
                w2c = _matrix(matrix)
            centre = _point(self._pivot, w2c)
            if orbit is not None:
                yaw, pitch = _pair("orbit", orbit)
                rot = xf.rotate(yaw, 0.0, 1.0, 0.0) @ xf.rotate(pitch, 1.0, 0.0, 0.0)
                w2c = w2c @ xf.translate(*(-centre)) @ rot @ xf.translate(*centre)
            if pan is not None:
                dx, dy = _pair("pan", pan)
                w2c = w2c @ xf.translate(-dx, -dy, 0.0)
            if zoom is not None:
                try:
                    f = float(zoom)
                except (TypeError, ValueError):
                    raise ValueError(f"camera zoom: expected a number, got {zoom!r}") from None
                if not (math.isfinite(f) and f > 0):
                    raise ValueError(f"camera zoom: the factor must be positive, got {zoom!r}")
                if camera.projection == "perspective":
                    z = float(centre[2])
                    w2c = w2c @ xf.translate(0.0, 0.0, z / f - z)
                else:
                    camera = dataclasses.replace(camera, screen_window=tuple(v / f for v in camera.screen_window))
            if np.linalg.det(w2c[:3, :3]) * np.linalg.det(np.asarray(self._w2c)[:3, :3]) <= 0:
                raise ValueError("camera: the new matrix changes the handedness of camera space")
            if pan is not None:                       # the centre follows the eye
                self._pivot = _point(centre, np.linalg.inv(w2c))
            self._world = dataclasses.replace(self._world, camera=camera)
            self._w2c = _frozen(w2c)
            scene = self._expressed(self._w2c)
            if getattr(self.prepared, "motion", None) is not None:
                # motion blur / depth of field: the motion set-up is made in camera space
                # from the patch sets, so the scene is prepared again (compiles are cached)
                from runtime.renderer import prepare
                self.prepared = prepare(scene, self.backend, self.device)
                self.stats["converts"] += 1
            else:
                self._set_scene(scene)
                mats = np.stack([np.asarray(p.object_to_camera) for p in scene.primitives]) \
                    if scene.primitives else np.zeros((0, 4, 4))
                patches = self.prepared.patches
                if patches.n:
                    patches.xform = mats[patches.prim]
            self._splits = {}
            if self._textures is not None:
                getattr(self._textures, "atlas", self._textures).set_camera(np.linalg.inv(self._w2c))
            for handle in self._fixed_lights:          # lights fixed to the eye move in the world
                names = self._shadow_names(handle)
                if names:
                    self._rerender_maps(handle, names)
            return np.array(self._w2c)

    def set_light(self, handle, **params) -> None:
        """Set instance parameters of light ``handle`` (RIB values: points in the light's
        shader space).  Re-renders the light's shadow map only when a parameter it depends
        on changes (module doc)."""
        with self._lock:
            light = self._light(handle)
            new, changed = _edited(light.shader, f"light {light.handle}", params, self._searchpath())
            if not changed:
                return
            old_names = self._shadow_names(light.handle)
            lit = [i for i, p in enumerate(self._world.primitives) if any(l is light for l in p.lights)]
            strings = any(self._is_string(light.shader, n) for n in changed)
            self._commit(_replace_shaders(self._world, {id(light.shader): (light.shader, new)}),
                         lit if strings else [])
            if changed & set(SHADOW_MAP_PARAMS):
                self._rerender_maps(light.handle, old_names | self._shadow_names(light.handle))

    def set_surface(self, obj, **params) -> None:
        """Set Surface instance parameters of object ``obj`` (its ``identifier`` name: every
        primitive of that name, or a primitive index).  Re-shades; compiles only when a
        string parameter changed."""
        with self._lock:
            indices = self._object_indices(obj)
            new, changed = {}, set()
            for i in indices:
                inst = self._world.primitives[i].attributes.surface
                if id(inst) not in new:
                    made, names = _edited(inst, f"object {obj!r}", params, self._searchpath())
                    new[id(inst)] = (inst, made)
                    changed |= names
            if not changed:
                return
            strings = any(self._is_string(old, n) for old, _ in new.values() for n in changed)
            self._commit(_replace_surface(self._world, indices, new), indices if strings else [])

    def _is_string(self, inst, name) -> bool:
        return _declarations(inst, self._searchpath())[name].is_string

    def _set_scene(self, scene: Scene) -> None:
        self.prepared.scene = scene

    def _commit(self, world: Scene, recompile) -> None:
        """Make ``world`` current and recompile the pipelines of primitives ``recompile`` (a
        string parameter changed).  A failed compile leaves everything as it was (ValueError)."""
        from runtime.shading import pipeline as pipeline_module
        from runtime.shading.library import ShaderError
        saved = self._world, self.prepared.scene
        self._world = world
        scene = self._expressed(self._w2c)
        before = len(pipeline_module._PIPELINES)
        pipelines = dict(self.prepared.pipelines)
        try:
            for i in recompile:
                if i in pipelines:
                    pipelines[i] = pipeline_module.pipeline_for(scene.primitives[i], scene, self.backend)
        except ShaderError as error:
            self._world, self.prepared.scene = saved
            raise ValueError(f"the edit needs a compile, which failed: {error}") from None
        finally:
            self.stats["compiles"] += len(pipeline_module._PIPELINES) - before
        self._set_scene(scene)
        self.prepared.pipelines = pipelines
        if recompile and self._missing_maps():
            self._textures_ready = False        # a new texture file or job: the atlas is rebuilt

    def _missing_maps(self) -> set:
        """Map names the pipelines now use that the atlas lacks, automatic shadow maps aside
        (those are rendered by :meth:`_rerender_maps`)."""
        from runtime.textures.loader import IMAGE_EXTENSIONS, _jobs, _shadow_lights
        jobs, shadows = _jobs(self.scene), _shadow_lights(self.scene)
        named = {n for n in self._strings() if isinstance(n, str) and n and
                 (n in jobs or n in shadows or n.lower().endswith(IMAGE_EXTENSIONS))}
        automatic = set().union(*(self._shadow_names(l.handle) for l in self.scene.lights)) if self.scene.lights else set()
        return named - self._atlas_names() - automatic

    # -- shadow maps ---------------------------------------------------------------------
    def _strings(self) -> set:
        return {s for q in self.prepared.pipelines.values() for s in q.artifact.strings}

    def _atlas_names(self) -> set:
        atlas = getattr(self._textures, "atlas", self._textures)
        return set(atlas.entries) if atlas is not None else set()

    def _shadow_names(self, handle) -> set:
        """The automatic shadow maps light ``handle`` provides (loader rule 3)."""
        from runtime.textures.loader import _find, _jobs, _shadow_lights, _texture_dirs
        scene = self.scene
        jobs, dirs, strings = _jobs(scene), _texture_dirs(scene), self._strings()
        return {name for name, light in _shadow_lights(scene).items()
                if light.handle == handle and name in strings and name not in jobs and _find(name, dirs) is None}

    def _rerender_maps(self, handle, names) -> None:
        from runtime.textures.loader import LoadError, _automatic_shadow, _shadow_lights
        if not self._textures_ready:
            return                              # the next render builds every map anyway
        atlas = getattr(self._textures, "atlas", self._textures)
        if atlas is None:
            self._textures_ready = False
            return
        owners = _shadow_lights(self.scene)
        for name in sorted(names):
            if name not in owners:
                atlas.entries.pop(name, None)
                atlas.changed()
                continue
            try:
                _automatic_shadow(atlas, self.scene, name, owners[name], None, self.backend, self.device)
            except LoadError as error:
                import warnings
                warnings.warn(f"texture '{name}': {error}; its lookups return the fill", stacklevel=3)
            self.stats["shadow_maps"] += 1

    # -- rendering -----------------------------------------------------------------------
    def render(self, samples: int | None = None, coarse: float = 1.0):
        """The current frame as a :class:`runtime.renderer.RenderResult` (nothing written).
        ``samples``: pixel samples per axis for this frame (default: the scene's), e.g. 1
        for a fast preview; ``coarse``: every ShadingRate multiplied by it (micropolygon
        area in pixels: 4 shades about a quarter of the vertices) for a preview.  With the
        defaults the frame equals ``runtime.render(self.scene)``."""
        from runtime.renderer import _displays, frame_for, render_frame, split
        from runtime.textures.loader import _shadow_lights
        if samples is not None:
            if isinstance(samples, bool) or not isinstance(samples, (int, float)) or not 1 <= samples <= 64:
                raise ValueError(f"samples: expected a number of pixel samples per axis in 1..64, got {samples!r}")
        if isinstance(coarse, bool) or not isinstance(coarse, (int, float)) or not 1 <= coarse <= 64:
            raise ValueError(f"coarse: expected a shading-rate factor in 1..64, got {coarse!r}")
        with self._lock:
            t0 = time.perf_counter()
            p = self.prepared
            p.times = {}
            p.counters = {"primitives": len(p.scene.primitives), "patches": p.patches.n, "grids": 0,
                          "micropolygons": 0, "shaded_vertices": 0}
            if not self._textures_ready:
                self._textures, self._textures_ready = frame_for(p).textures, True
                names = self._atlas_names() & set(_shadow_lights(p.scene))
                self.stats["shadow_maps"] += len(names)
            view = p if coarse == 1 else dataclasses.replace(p, scene=_coarser(p.scene, float(coarse)))
            if coarse not in self._splits:
                self._splits[coarse] = split(view, max_grid=self.max_grid)
                self.stats["splits"] += 1
            dice, disp = self._splits[coarse]
            frame = frame_for(view, textures=self._textures)
            if samples is not None:
                camera = dataclasses.replace(view.scene.camera, pixel_samples=(float(samples), float(samples)))
                frame.scene = dataclasses.replace(view.scene, camera=camera)
            result = render_frame(frame, dice, disp, _displays(p.scene, None), scheduler=self.scheduler,
                                  memory_mb=self.memory_mb, bucket_size=self.bucket_size, write=False)
            self.stats["renders"] += 1
            self.last_frame_s = time.perf_counter() - t0
            result.stats["frame_s"] = self.last_frame_s
            return result

    # -- what the viewer edits -----------------------------------------------------------
    def parameters(self) -> dict:
        """JSON-able editable parameters: ``{"lights": [...], "surfaces": [...]}``, each entry
        ``{"handle"|"object", "shader", "params": [{"name", "type", "value", "specialised"}]}``
        (values as given, else the shader default from the compiled artifact)."""
        with self._lock:
            lights = []
            for light in self._world.lights:
                if light.area:
                    continue
                defaults, role = self._light_slot(light)
                lights.append({"handle": light.handle, "shader": light.shader.name,
                               "params": self._param_list(light.shader, defaults, role)})
            surfaces = []
            for key, indices in self.objects().items():
                inst = self._world.primitives[indices[0]].attributes.surface
                q = self.prepared.pipelines.get(indices[0])
                own = q.artifact.meta.get("defaults", {}) if q is not None else {}
                surfaces.append({"object": key, "shader": inst.name, "primitives": len(indices),
                                 "params": self._param_list(inst, own, "surface")})
            return {"lights": lights, "surfaces": surfaces}

    def _light_slot(self, light):
        """(the artifact defaults, role ``lightK``) of a pipeline the light is composed into."""
        for i, prim in enumerate(self._world.primitives):
            q = self.prepared.pipelines.get(i)
            for k, l in enumerate(x for x in prim.lights if not x.area):
                if l is light and q is not None:
                    return q.artifact.meta.get("defaults", {}), f"light{k}"
        return {}, None

    def _param_list(self, inst, defaults, role) -> list:
        out = []
        for name, decl in _declarations(inst, self._searchpath()).items():
            if decl.array_size is not None or decl.type == "matrix":
                continue
            value = _jsonable(inst.params.get(name), decl)
            if value is None and role is not None:
                value = defaults.get(f"{role}:{name}")
            out.append({"name": name, "type": decl.type, "value": value, "specialised": decl.is_string})
        return out
