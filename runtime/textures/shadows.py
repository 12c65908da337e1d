"""Shadow maps rendered by the renderer itself (Williams 1978 depth maps, Reeves et al. 1987).

:func:`render_shadow_map` renders a scene's depth from a light (spotlight/shadowspot: a
perspective view from "from" towards "to" with the cone as field of view; distantlight: an
orthographic view along "from" -> "to" framing the scene's bound; shadowpoint: six 90-degree
perspective views (widened by FACE_MARGIN texels a side, so filters at a seam read real
depths) from "from" along the light's shader-space axes, one per face map named by
its sfpx, sfnx, sfpy, sfny, sfpz, sfnz, with texture_source's cube-face orientation: the
shader picks the face by the major axis of L in "shader" space) with ``runtime.render`` on a
copy of the scene whose camera is the light's.  Primitives keep their world placement:
``object_to_light = object_to_camera @ camera_to_world @ world_to_light``, as do their
shaders' and the named coordinate systems' transforms; lights and atmospheres are dropped (a
depth pass needs neither, and without lights a depth pass never asks for another).

Depth is the light camera's z of the nearest surface per pixel (the framebuffer's "min"
depth filter); empty pixels hold FAR (a finite "nothing here": the atlas takes finite texels).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

FAR = 1.0e30
DEFAULT_RESOLUTION = 256
SHADOW_LIGHTS = ("shadowspot", "spotlight", "shadowdistant", "distantlight", "shadowpoint")


FACE_MARGIN = 4           # texels a shadowpoint face map reaches past its 90-degree frustum
POINT_FACES = ("sfpx", "sfnx", "sfpy", "sfny", "sfpz", "sfnz")
# face -> (forward, right, up) in the light's shader space (texture_source's cube faces).
FACE_AXES = {"sfpx": ((1, 0, 0), (0, 0, -1), (0, 1, 0)), "sfnx": ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             "sfpy": ((0, 1, 0), (1, 0, 0), (0, 0, -1)), "sfny": ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             "sfpz": ((0, 0, 1), (1, 0, 0), (0, 1, 0)), "sfnz": ((0, 0, -1), (-1, 0, 0), (0, 1, 0))}


class ShadowError(ValueError):
    """A light a shadow map cannot be rendered for (one line)."""


def _param(light, name, default=None):
    pv = light.shader.camera_params.get(name)
    if pv is None:
        return default
    return np.asarray(pv.values, dtype=np.float64).reshape(-1) if pv.type != "string" else pv.scalar()


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """World -> a left-handed camera at ``eye`` looking at ``target`` (row vectors)."""
    z = target - eye
    n = np.linalg.norm(z)
    if not n > 0:
        raise ShadowError("the light's from and to are the same point")
    z = z / n
    up = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    camera_to_world = np.eye(4)
    camera_to_world[0, :3], camera_to_world[1, :3], camera_to_world[2, :3] = x, y, z
    camera_to_world[3, :3] = eye
    return np.linalg.inv(camera_to_world)


def _light_geometry(scene, light):
    """(from, to) in world space, the light's shader defaults filled in (0,0,0 -> 0,0,1 in shader space)."""
    camera_to_world = np.linalg.inv(np.asarray(scene.world_to_camera))
    m = np.asarray(light.shader.transform) @ camera_to_world
    defaults = {"from": np.array([0.0, 0.0, 0.0, 1.0]) @ m, "to": np.array([0.0, 0.0, 1.0, 1.0]) @ m}
    out = []
    for name in ("from", "to"):
        value = _param(light, name)
        if value is None:
            p = defaults[name]
            out.append(p[:3] / p[3])
        else:
            p = np.append(value[:3], 1.0) @ camera_to_world
            out.append(p[:3] / p[3])
    return out


def point_face(light, name: str) -> str | None:
    """The face parameter (sfpx ... sfnz) of ``light`` whose value is ``name``, or None."""
    if not name:
        return None
    for face in POINT_FACES:
        pv = light.shader.params.get(face)
        if pv is not None and pv.type == "string" and pv.scalar() == name:
            return face
    return None


def _face_to_light(scene, light, face: str) -> np.ndarray:
    """World -> the camera at the light's "from" looking along ``face``'s axis (shader space)."""
    camera_to_world = np.linalg.inv(np.asarray(scene.world_to_camera))
    shader_to_world = np.asarray(light.shader.transform) @ camera_to_world
    eye, _ = _light_geometry(scene, light)
    rows = []
    for axis in FACE_AXES[face]:
        v = np.asarray(axis, np.float64) @ shader_to_world[:3, :3]
        n = np.linalg.norm(v)
        if not n > 0:
            raise ShadowError(f'light "{light.shader.name}": its shader space is degenerate')
        rows.append(v / n)
    forward, right, up = rows
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3], m[3, :3] = right, up, forward, eye
    return np.linalg.inv(m)


def _prim_corners(prim) -> np.ndarray:
    """Object-space points bounding a primitive: its "P" if any, else a cube of its largest
    numeric argument (radius, height, ...) -- conservative for quadrics."""
    pv = prim.primvars.get("P") or prim.primvars.get("Pw")
    if pv is not None:
        p = np.asarray(pv.values, dtype=np.float64)
        width = 4 if pv.name == "Pw" else 3
        p = p.reshape(-1, width)
        return p[:, :3] / p[:, 3:4] if width == 4 else p
    r = 1.0
    for value in prim.args.values():
        try:
            a = np.asarray(value, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            continue
        if a.size:
            r = max(r, float(np.max(np.abs(a))))
    return np.array([[sx, sy, sz] for sx in (-r, r) for sy in (-r, r) for sz in (-r, r)])


def _scene_bound_in(scene, to_light: np.ndarray):
    camera_to_world = np.linalg.inv(np.asarray(scene.world_to_camera))
    points = []
    for prim in scene.primitives:
        p = _prim_corners(prim)
        h = np.hstack([p, np.ones((len(p), 1))]) @ (np.asarray(prim.object_to_camera) @ camera_to_world @ to_light)
        points.append(h[:, :3] / h[:, 3:4])
    if not points:
        return np.zeros(3), np.ones(3)
    allp = np.vstack(points)
    return allp.min(axis=0), allp.max(axis=0)


def _reexpress(scene, light_camera, world_to_light):
    """The scene as seen from the light camera (module doc)."""
    from types import MappingProxyType

    from runtime.ri.state import ShaderInstance
    cam_to_light = np.linalg.inv(np.asarray(scene.world_to_camera)) @ world_to_light

    def shader(s):
        if s is None:
            return None
        return ShaderInstance.create(s.kind, s.name, s.params, np.asarray(s.transform) @ cam_to_light)

    prims = []
    for prim in scene.primitives:
        a = prim.attributes
        attrs = dataclasses.replace(a, surface=shader(a.surface), displacement=shader(a.displacement),
                                    atmosphere=None, interior=None, exterior=None,
                                    area_light=None, illuminated=frozenset())
        m = np.asarray(prim.object_to_camera) @ cam_to_light
        m.setflags(write=False)
        prims.append(dataclasses.replace(prim, object_to_camera=m, attributes=attrs, lights=()))
    systems = {}
    for name, m in scene.coordinate_systems.items():
        m = np.asarray(m) @ cam_to_light
        m.setflags(write=False)
        systems[name] = m
    return dataclasses.replace(scene, camera=light_camera, primitives=tuple(prims), lights=(),
                               coordinate_systems=MappingProxyType(systems), texture_jobs=())


def light_camera(scene, light, resolution: int = DEFAULT_RESOLUTION, name: str = ""):
    """(Camera, world_to_light) of the light's view (module doc; ``name``: the map, which
    picks a shadowpoint face).  Raises ShadowError."""
    from runtime.ri.basis import FILTERS
    base = scene.camera
    face = point_face(light, name)
    if face is not None:
        world_to_light = _face_to_light(scene, light, face)
    else:
        eye, target = _light_geometry(scene, light)
        world_to_light = _look_at(eye, target)
    common = dict(xres=int(resolution), yres=int(resolution), pixel_aspect=1.0, frame_aspect=1.0,
                  crop_window=(0.0, 1.0, 0.0, 1.0), pixel_samples=(2.0, 2.0), pixel_variance=None,
                  filter_name="box", filter=FILTERS["box"], filter_widths=(1.0, 1.0), gain=1.0,
                  gamma=1.0, displays=(), imager=None, shutter=(0.0, 0.0), fstop=math.inf,
                  focal_length=0.0, focal_distance=0.0, hider="hidden", world_to_camera=world_to_light)
    is_distant = face is None and ("distant" in light.shader.name or _param(light, "coneangle") is None)
    if face is not None:
        # 90 degrees plus FACE_MARGIN texels per side, so the filter of a point near a face's
        # edge (its major axis changes there) still reads depths of that face.
        margin = min(FACE_MARGIN, int(resolution) // 8)
        k = 1.0 / (1.0 - 2.0 * margin / int(resolution))
        camera = dataclasses.replace(base, projection="perspective", fov=90.0, screen_window=(-k, k, -k, k),
                                     **common)
    elif not is_distant:
        cone = float(_param(light, "coneangle")[0])
        fov = math.degrees(2.0 * cone)
        if not 0.0 < fov < 179.0:
            raise ShadowError(f'light "{light.shader.name}": coneangle {cone} gives no usable shadow-map field of view')
        camera = dataclasses.replace(base, projection="perspective", fov=fov, screen_window=(-1.0, 1.0, -1.0, 1.0),
                                     **common)
    else:
        lo, hi = _scene_bound_in(scene, world_to_light)
        half = max(float(np.max(np.abs(lo[:2]))), float(np.max(np.abs(hi[:2]))), 1e-6) * 1.01
        # Move the eye back so the whole scene is in front of it.
        shift = np.eye(4)
        shift[3, 2] = -min(float(lo[2]), 0.0) + 1.0
        world_to_light = world_to_light @ shift
        common["world_to_camera"] = world_to_light
        camera = dataclasses.replace(base, projection="orthographic", screen_window=(-half, half, -half, half),
                                     near=base.near, far=base.far, **common)
    frozen = np.array(world_to_light)
    frozen.setflags(write=False)
    camera = dataclasses.replace(camera, world_to_camera=frozen)
    return camera, world_to_light


def _world_to_ndc(camera, world_to_light) -> np.ndarray:
    raster_to_ndc = np.diag([1.0 / camera.xres, 1.0 / camera.yres, 1.0, 1.0])
    return world_to_light @ camera.camera_to_screen() @ camera.screen_to_raster() @ raster_to_ndc


def shadow_camera_for(scene, light, resolution: int = DEFAULT_RESOLUTION, name: str = ""):
    """(world_to_ndc, world_to_camera) of the map ``name`` that a pass from ``light`` would
    render (textureinfo's matrices at compile time), or None when the light has no usable view."""
    try:
        camera, world_to_light = light_camera(scene, light, resolution, name)
    except ShadowError:
        return None
    return _world_to_ndc(camera, world_to_light), world_to_light


def render_shadow_map(scene, light, resolution: int = DEFAULT_RESOLUTION, name: str = "",
                      backend: str = "warp", device: str | None = None):
    """Depth of ``scene`` from ``light``: ``(depth (h, w) float32, world_to_ndc, world_to_camera)``
    for :meth:`TextureAtlas.add_shadow` (NDC (0, 0) the top-left corner, row 0 the top row).
    ``name`` is the map's name (a shadowpoint light renders the face that names it)."""
    import runtime
    camera, world_to_light = light_camera(scene, light, resolution, name)
    shadow_scene = _reexpress(scene, camera, world_to_light)
    result = runtime.render(shadow_scene, backend=backend, device=device, write=False, scheduler="none")
    depth = np.asarray(result.images["z"], dtype=np.float64)[:, :, 0]
    depth = np.where(np.isfinite(depth) & (depth < FAR), depth, FAR).astype(np.float32)
    return depth, _world_to_ndc(camera, world_to_light), world_to_light
