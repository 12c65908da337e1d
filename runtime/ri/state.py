"""The RenderMan graphics state and the resulting :class:`Scene` (RISpec 3.2 chapter 4).

Model (what the renderer may rely on):

* **Transforms** use row vectors (``p' = p @ M``).  The current transformation ``ctm`` always
  maps *current* (object) space to *camera* space.  Before ``WorldBegin`` it accumulates the
  camera transformation; ``WorldBegin`` records it as ``world_to_camera`` and names the
  "world" coordinate system; inside the world ``Identity`` resets ``ctm`` to
  ``world_to_camera`` and ``Transform M`` sets ``ctm = M @ world_to_camera`` (so object
  transforms are relative to world space, as RISpec's object-to-world model says).  A
  primitive's ``object_to_camera`` is the ``ctm`` at the time it was declared.
* **Attributes** are an immutable :class:`Attributes` value; a request replaces it with a
  modified copy, so a primitive's snapshot is just a reference.  ``AttributeBegin`` pushes
  attributes and transform, ``TransformBegin`` the transform only.
* **Options** are mutable until ``WorldBegin`` freezes them into a :class:`Camera`;
  ``FrameBegin``/``FrameEnd`` save and restore them (RISpec: options are frame scoped).
* **Lights, named coordinate systems and object definitions** are global, but those made in
  a world (frame) block end with it.
* **Orientation** is stored resolved to "lh"/"rh": ``Orientation "outside"`` takes the
  handedness of the current coordinate system at the call (RISpec 4.2), ``"inside"`` the
  opposite, and ``ReverseOrientation`` flips it.  A primitive's surface normals should be
  flipped when :attr:`Primitive.reverse_normals` is true.
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping, Union

import numpy as np

from . import transforms as xf
from .basis import BASES, FILTERS, FilterFn
from .decl import PrimVar
from .errors import ErrorCode, RibError, Span

Handle = Union[int, str]
RI_EPSILON = 1e-10
RI_INFINITY = 1e38


def _empty() -> Mapping:
    return MappingProxyType({})


def _frozen(m: np.ndarray) -> np.ndarray:
    m = np.array(m, dtype=np.float64)
    m.setflags(write=False)
    return m


@dataclass(frozen=True, eq=False)
class ShaderInstance:
    """A shader bound by a request: ``kind`` is surface/displacement/atmosphere/interior/
    exterior/light/arealight/imager/deformation.  ``transform`` is shader-to-camera (the
    "shader" space of RSL).  ``camera_params`` has point/vector/normal parameters already
    transformed from shader space to camera space ("transformed to the current space when
    declared"); other parameters are the same objects as in ``params``."""

    kind: str
    name: str
    params: Mapping[str, PrimVar]
    transform: np.ndarray = field(repr=False)
    camera_params: Mapping[str, PrimVar] = field(repr=False, default_factory=_empty)

    @staticmethod
    def create(kind: str, name: str, params: Mapping[str, PrimVar],
               transform: np.ndarray) -> "ShaderInstance":
        m = _frozen(transform)
        return ShaderInstance(kind, name, MappingProxyType(dict(params)), m,
                              MappingProxyType({k: to_camera(v, m) for k, v in params.items()}))


def to_camera(pv: PrimVar, m: np.ndarray) -> PrimVar:
    """Transform a spatial PrimVar by ``m``: points with the full matrix (homogeneous
    divide), vectors with its 3x3 part, normals with the inverse transpose (pre: m is
    invertible for normals).  Non-spatial variables are returned unchanged."""
    if pv.type not in ("point", "vector", "normal"):
        return pv
    v = np.asarray(pv.values, dtype=np.float64).reshape(-1, 3)
    if pv.type == "point":
        out = xf.transform_points(v, m)
    elif pv.type == "vector":
        out = v @ m[:3, :3]
    else:
        out = v @ np.linalg.inv(m[:3, :3]).T
    out = out.reshape(pv.values.shape)
    out.setflags(write=False)
    return PrimVar(pv.name, pv.storage, pv.type, pv.array_size, out)


@dataclass(frozen=True, eq=False)
class LightSource:
    """A declared light: ``handle`` as given (RIB sequence number or string name)."""

    handle: Handle
    shader: ShaderInstance
    area: bool = False

    @property
    def light_to_camera(self) -> np.ndarray:
        return self.shader.transform


@dataclass(frozen=True, eq=False)
class Attributes:
    """One snapshot of the attribute state (RISpec 3.2 Table 4.2 defaults)."""

    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    opacity: tuple[float, float, float] = (1.0, 1.0, 1.0)
    texture_coordinates: tuple[float, ...] = (0, 0, 1, 0, 0, 1, 1, 1)
    surface: ShaderInstance | None = None
    displacement: ShaderInstance | None = None
    atmosphere: ShaderInstance | None = None
    interior: ShaderInstance | None = None
    exterior: ShaderInstance | None = None
    deformation: ShaderInstance | None = None
    area_light: ShaderInstance | None = None
    illuminated: frozenset = frozenset()
    shading_rate: float = 1.0
    shading_interpolation: str = "constant"
    sides: int = 2
    orientation: str = "lh"
    matte: bool = False
    ubasis: np.ndarray = field(default_factory=lambda: BASES["bezier"], repr=False)
    ubasis_name: str | None = "bezier"
    ustep: int = 3
    vbasis: np.ndarray = field(default_factory=lambda: BASES["bezier"], repr=False)
    vbasis_name: str | None = "bezier"
    vstep: int = 3
    bound: tuple[float, ...] | None = None
    detail: tuple[float, ...] | None = None
    detail_range: tuple[float, ...] = (0.0, 0.0, RI_INFINITY, RI_INFINITY)
    geometric_approximation: Mapping[str, float] = field(default_factory=_empty)
    trim_curves: tuple = ()
    user: Mapping[tuple[str, str], PrimVar] = field(default_factory=_empty)

    def with_user(self, category: str, params: Mapping[str, PrimVar]) -> "Attributes":
        user = dict(self.user)
        for name, pv in params.items():
            user[(category, name)] = pv
        return replace(self, user=MappingProxyType(user))

    def attribute(self, category: str, name: str, default=None):
        """``Attribute "category" "name"`` value as a PrimVar, or ``default``."""
        return self.user.get((category, name), default)


@dataclass(frozen=True)
class Display:
    name: str
    type: str
    mode: str
    params: Mapping[str, PrimVar] = field(default_factory=_empty)


@dataclass(frozen=True)
class Quantize:
    one: float
    min: float
    max: float
    dither: float


@dataclass
class Options:
    """Mutable options of the current frame (RISpec 3.2 Table 4.1 defaults)."""

    xres: int = 640
    yres: int = 480
    pixel_aspect: float = 1.0
    frame_aspect: float | None = None          # None: derived from Format
    screen_window: tuple[float, float, float, float] | None = None  # None: from aspect
    crop_window: tuple[float, float, float, float] = (0.0, 1.0, 0.0, 1.0)
    projection: str = "orthographic"
    projection_params: dict = field(default_factory=dict)
    fov: float = 90.0
    near: float = RI_EPSILON
    far: float = RI_INFINITY
    clipping_planes: list = field(default_factory=list)
    pixel_samples: tuple[float, float] = (2.0, 2.0)
    pixel_variance: float | None = None
    filter_name: str = "gaussian"
    filter_fn: FilterFn = field(default=FILTERS["gaussian"], repr=False)
    filter_widths: tuple[float, float] = (2.0, 2.0)
    gain: float = 1.0
    gamma: float = 1.0
    quantize: dict = field(default_factory=lambda: {
        "rgba": Quantize(255.0, 0.0, 255.0, 0.5), "z": Quantize(0.0, 0.0, 0.0, 0.0)})
    displays: list = field(default_factory=list)
    imager: ShaderInstance | None = None
    shutter: tuple[float, float] = (0.0, 0.0)
    fstop: float = RI_INFINITY
    focal_length: float = 0.0
    focal_distance: float = 0.0
    hider: str = "hidden"
    hider_params: dict = field(default_factory=dict)
    color_samples: int = 3
    relative_detail: float = 1.0
    searchpaths: dict = field(default_factory=dict)
    limits: dict = field(default_factory=lambda: {
        "bucketsize": (16, 16), "gridsize": 256, "texturememory": 8192, "eyesplits": 10})
    user: dict = field(default_factory=dict)

    def effective_frame_aspect(self) -> float:
        if self.frame_aspect is not None:
            return self.frame_aspect
        return self.xres * self.pixel_aspect / self.yres

    def effective_screen_window(self) -> tuple[float, float, float, float]:
        """RISpec: aspect >= 1 gives (-a, a, -1, 1), else (-1, 1, -1/a, 1/a)."""
        if self.screen_window is not None:
            return self.screen_window
        a = self.effective_frame_aspect()
        return (-a, a, -1.0, 1.0) if a >= 1.0 else (-1.0, 1.0, -1.0 / a, 1.0 / a)


def searchpath_dirs(value: str, previous: list[str], default: list[str],
                    base_dir: str) -> list[str]:
    """Expand a searchpath string: ``:``-separated (``;`` too), ``&`` is the previous path,
    ``@`` the default; relative entries are relative to ``base_dir`` (the top-level RIB's
    directory).  Post: absolute, normalised, duplicates removed, order kept."""
    out: list[str] = []
    for part in value.replace(";", ":").split(":"):
        part = part.strip()
        if not part:
            continue
        items = previous if part == "&" else default if part == "@" else [part]
        for item in items:
            item = os.path.normpath(os.path.join(base_dir, os.path.expanduser(item)))
            if item not in out:
                out.append(item)
    return out


@dataclass(frozen=True, eq=False)
class Camera:
    """The frozen camera and image description of one frame (made at ``WorldBegin``)."""

    xres: int
    yres: int
    pixel_aspect: float
    frame_aspect: float
    screen_window: tuple[float, float, float, float]
    crop_window: tuple[float, float, float, float]
    projection: str
    fov: float
    projection_params: Mapping[str, PrimVar]
    near: float
    far: float
    pixel_samples: tuple[float, float]
    pixel_variance: float | None
    filter_name: str
    filter: FilterFn = field(repr=False)
    filter_widths: tuple[float, float] = (2.0, 2.0)
    gain: float = 1.0
    gamma: float = 1.0
    quantize: Mapping[str, Quantize] = field(default_factory=_empty)
    displays: tuple[Display, ...] = ()
    imager: ShaderInstance | None = None
    shutter: tuple[float, float] = (0.0, 0.0)
    fstop: float = RI_INFINITY
    focal_length: float = 0.0
    focal_distance: float = 0.0
    hider: str = "hidden"
    world_to_camera: np.ndarray = field(default_factory=xf.identity, repr=False)

    @staticmethod
    def from_options(o: Options, world_to_camera: np.ndarray) -> "Camera":
        return Camera(
            o.xres, o.yres, o.pixel_aspect, o.effective_frame_aspect(),
            o.effective_screen_window(), o.crop_window, o.projection, o.fov,
            MappingProxyType(dict(o.projection_params)), o.near, o.far, o.pixel_samples,
            o.pixel_variance, o.filter_name, o.filter_fn, o.filter_widths, o.gain,
            o.gamma, MappingProxyType(dict(o.quantize)), tuple(o.displays), o.imager,
            o.shutter, o.fstop, o.focal_length, o.focal_distance, o.hider,
            _frozen(world_to_camera))

    @property
    def depth_of_field(self) -> bool:
        return math.isfinite(self.fstop) and self.fstop < RI_INFINITY

    def camera_to_screen(self) -> np.ndarray:
        """Camera -> screen (row vectors); screen depth is 0 at near and 1 at far."""
        if self.projection == "perspective":
            return xf.perspective_projection(self.fov, self.near, self.far)
        return xf.orthographic_projection(self.near, self.far)

    def screen_to_raster(self) -> np.ndarray:
        """Screen window -> raster: x in [0, xres] left to right, y in [0, yres] top down."""
        left, right, bottom, top = self.screen_window
        m = xf.identity()
        m[0, 0] = self.xres / (right - left)
        m[1, 1] = -self.yres / (top - bottom)
        m[3, 0] = -left * self.xres / (right - left)
        m[3, 1] = top * self.yres / (top - bottom)
        return m

    def camera_to_raster(self) -> np.ndarray:
        return self.camera_to_screen() @ self.screen_to_raster()

    def crop_pixels(self) -> tuple[int, int, int, int]:
        """RISpec crop rounding: ``ceil(res * min)`` .. ``ceil(res * max) - 1`` inclusive."""
        x0, x1, y0, y1 = self.crop_window
        return (math.ceil(self.xres * x0), math.ceil(self.xres * x1) - 1,
                math.ceil(self.yres * y0), math.ceil(self.yres * y1) - 1)


@dataclass(frozen=True, eq=False)
class Primitive:
    """One geometric primitive as declared: ``kind`` is the request name ("Sphere",
    "PointsPolygons", ...), ``args`` its positional arguments by RISpec name (numpy arrays
    for the integer/float lists), ``primvars`` its primitive variables by name."""

    kind: str
    args: Mapping[str, object]
    primvars: Mapping[str, PrimVar]
    object_to_camera: np.ndarray = field(repr=False)
    attributes: Attributes = field(repr=False)
    lights: tuple[LightSource, ...] = ()
    span: Span | None = None
    motion: "Motion | None" = None

    @property
    def handedness(self) -> str:
        """Handedness of the object coordinate system as seen in (left-handed) camera space."""
        return "lh" if xf.is_left_handed(self.object_to_camera) else "rh"

    @property
    def reverse_normals(self) -> bool:
        return self.attributes.orientation != self.handedness


@dataclass(frozen=True, eq=False)
class Scene:
    """One rendered frame: what ``WorldEnd`` hands to the renderer."""

    camera: Camera
    primitives: tuple[Primitive, ...]
    lights: tuple[LightSource, ...]
    coordinate_systems: Mapping[str, np.ndarray]
    frame: int | None = None
    options: Mapping[tuple[str, str], PrimVar] = field(default_factory=_empty)
    searchpaths: Mapping[str, tuple[str, ...]] = field(default_factory=_empty)
    limits: Mapping[str, object] = field(default_factory=_empty)
    texture_jobs: tuple = ()
    motion_blocks: tuple = ()
    unimplemented: tuple[str, ...] = ()

    @property
    def world_to_camera(self) -> np.ndarray:
        return self.camera.world_to_camera

    def light(self, handle: Handle) -> LightSource:
        for light in self.lights:
            if light.handle == handle:
                return light
        raise KeyError(handle)


@dataclass(frozen=True, eq=False)
class Motion:
    """A primitive's motion over ``times`` (strictly increasing, two or more): ``xforms`` the
    object-to-camera matrix at each time (transform blur; None: the primitive's own at every
    time), ``primvars`` its primitive variables at each time (deformation blur: MotionBegin
    around the primitive; None: the primitive's own).  Geometry between two times is the
    linear interpolation of its two neighbours; before the first or after the last time it
    is held (clamped).  :mod:`runtime.motion.evaluate` turns it into a static primitive."""

    times: tuple[float, ...]
    xforms: tuple | None = None
    primvars: tuple | None = None


@dataclass(frozen=True)
class MotionBlock:
    times: tuple[float, ...]
    requests: tuple[tuple[str, tuple], ...]
    span: Span | None = None


@dataclass(frozen=True)
class TextureJob:
    """A recorded MakeTexture / MakeShadow / MakeLatLongEnvironment / ... request."""

    request: str
    args: tuple
    params: Mapping[str, PrimVar]


@dataclass
class ObjectDef:
    """Primitives of an ``ObjectBegin`` block, with transforms relative to the block start
    (``object_to_camera = relative @ ctm_at_instance``)."""

    handle: Handle
    entries: list = field(default_factory=list)   # (kind, args, primvars, relative, attrs, span)
    begin_ctm: np.ndarray = field(default_factory=xf.identity)


@dataclass
class Block:
    """An open ``*Begin`` block and what its ``*End`` restores."""

    kind: str
    span: Span | None
    attributes: Attributes | None = None
    ctm: np.ndarray | None = None
    options: Options | None = None
    scoped: tuple | None = None   # (lights, coordinate systems, objects) for world/frame
    motion_ctm: tuple | None = None   # the moving transform restored with ctm


class GraphicsState:
    """The mutable state of one ``Begin``/``End`` context.  The API (api.py) is its only
    writer; every method keeps the invariants in the module docstring."""

    def __init__(self) -> None:
        self.options = Options()
        self.attributes = Attributes()
        self.ctm = xf.identity()
        self.blocks: list[Block] = [Block("Begin", None)]
        self.world_to_camera: np.ndarray | None = None
        self.coordinate_systems: dict[str, np.ndarray] = {"camera": _frozen(xf.identity())}
        self.lights: dict[Handle, LightSource] = {}
        self.objects: dict[Handle, ObjectDef] = {}
        self.defining: ObjectDef | None = None
        self.primitives: list[Primitive] = []
        self.motion: list | None = None      # [times, requests, span] while in MotionBegin
        self.motion_blocks: list[MotionBlock] = []
        # A moving current transform (transform blur): (times, per-time ctm) whose first
        # matrix is ``ctm``; concatenations apply to every time, a request that sets ``ctm``
        # outright (Transform, Identity, CoordSysTransform) ends it.
        self.motion_ctm: tuple | None = None
        self.motion_start: tuple | None = None   # state at MotionBegin (api_geometry)
        self.texture_jobs: list[TextureJob] = []
        self.frame: int | None = None
        self.scenes: list[Scene] = []
        self.next_light = 1

    # -- blocks -----------------------------------------------------------------------
    @property
    def in_world(self) -> bool:
        return self.world_to_camera is not None

    def innermost(self) -> str:
        return self.blocks[-1].kind

    def push(self, kind: str, span: Span | None, *, attributes: bool = True,
             options: bool = False, scoped: bool = False) -> None:
        self.blocks.append(Block(
            kind, span, self.attributes if attributes else None, self.ctm.copy(),
            copy.deepcopy(self.options) if options else None,
            (dict(self.lights), dict(self.coordinate_systems), dict(self.objects))
            if scoped else None, self.motion_ctm))

    def pop(self, kind: str) -> Block:
        """Close the innermost block, which must be a ``kind`` block (RIE_NESTING)."""
        top = self.blocks[-1]
        if top.kind != kind or len(self.blocks) == 1:
            opened = f"{top.kind} opened at {top.span}" if top.span else top.kind
            wanted = kind.replace("Begin", "End")
            raise RibError(f"{wanted} does not match the innermost open block ({opened})"
                           if len(self.blocks) > 1 else f"{wanted} without a matching {kind}",
                           code=ErrorCode.NESTING)
        self.blocks.pop()
        if top.attributes is not None:
            self.attributes = top.attributes
        if top.ctm is not None:
            self.ctm = top.ctm
            self.motion_ctm = top.motion_ctm
        if top.options is not None:
            self.options = top.options
        if top.scoped is not None:
            lights, spaces, objects = top.scoped
            self.lights, self.coordinate_systems, self.objects = lights, spaces, objects
        return top

    # -- transforms ---------------------------------------------------------------------
    def concat(self, m: np.ndarray) -> None:
        """RenderMan concatenation: the new transform applies first (``CTM = M @ CTM``)."""
        moving = self.current_motion()
        self.ctm = np.asarray(m, dtype=np.float64) @ self.ctm
        self.motion_ctm = None if moving is None else \
            (moving[0], tuple(np.asarray(m, dtype=np.float64) @ c for c in moving[1]))

    def current_motion(self) -> tuple | None:
        """The moving transform ``(times, ctms)`` if it still describes ``ctm`` (a request
        that set ``ctm`` directly has ended it), else None."""
        if self.motion_ctm is None or not np.array_equal(self.motion_ctm[1][0], self.ctm):
            return None
        return self.motion_ctm

    def motion_of(self, rel: np.ndarray | None = None) -> "Motion | None":
        moving = self.current_motion()
        if moving is None:
            return None
        rel = xf.identity() if rel is None else rel
        return Motion(tuple(moving[0]), tuple(_frozen(rel @ c) for c in moving[1]))

    def set_transform(self, m: np.ndarray) -> None:
        base = self.world_to_camera if self.in_world else xf.identity()
        self.ctm = np.asarray(m, dtype=np.float64) @ base
        self.motion_ctm = None

    def object_to_world(self) -> np.ndarray:
        """The current transform relative to world space (identity-based before world)."""
        if not self.in_world:
            return self.ctm.copy()
        return self.ctm @ np.linalg.inv(self.world_to_camera)

    # -- world --------------------------------------------------------------------------
    def begin_world(self, span: Span | None) -> None:
        self.push("WorldBegin", span, scoped=True)
        self.world_to_camera = _frozen(self.ctm)
        self.coordinate_systems["world"] = self.world_to_camera
        self.camera = Camera.from_options(self.options, self.world_to_camera)
        self.primitives = []
        self.motion_blocks = []

    def end_world(self, unimplemented: tuple[str, ...]) -> Scene:
        spaces = dict(self.coordinate_systems)
        lights = tuple(self.lights.values())
        self.pop("WorldBegin")
        scene = Scene(
            self.camera, tuple(self.primitives), lights, MappingProxyType(spaces), self.frame,
            MappingProxyType(dict(self.options.user)),
            MappingProxyType({k: tuple(v) for k, v in self.options.searchpaths.items()}),
            MappingProxyType(dict(self.options.limits)), tuple(self.texture_jobs),
            tuple(self.motion_blocks), unimplemented)
        self.world_to_camera = None
        self.primitives = []
        self.scenes.append(scene)
        return scene

    # -- primitives ---------------------------------------------------------------------
    def illuminating_lights(self, attrs: Attributes) -> tuple[LightSource, ...]:
        return tuple(l for h, l in self.lights.items() if h in attrs.illuminated)

    def add_primitive(self, kind: str, args: Mapping[str, object],
                      primvars: Mapping[str, PrimVar], span: Span | None) -> None:
        """Record a primitive (into the object being defined, if any)."""
        args = MappingProxyType(dict(args))
        primvars = MappingProxyType(dict(primvars))
        if self.defining is not None:
            rel = self.ctm @ np.linalg.inv(self.defining.begin_ctm)
            self.defining.entries.append((kind, args, primvars, _frozen(rel),
                                          self.attributes, span))
            return
        self.primitives.append(Primitive(kind, args, primvars, _frozen(self.ctm),
                                         self.attributes,
                                         self.illuminating_lights(self.attributes), span,
                                         self.motion_of()))

    def instance(self, handle: Handle, span: Span | None) -> None:
        """Place an object: its primitives get the transform relative to ``ObjectBegin``
        composed with the current transform, the *current* attributes (RISpec: instances
        take the graphics state at ``ObjectInstance``), but keep the basis that defined
        their geometry.  Primitive spans point at the definition (where the geometry is)."""
        obj = self.objects.get(handle)
        if obj is None:
            raise RibError(f"ObjectInstance: unknown object handle {handle!r}",
                           code=ErrorCode.BADHANDLE)
        if self.defining is not None:
            raise RibError("ObjectInstance inside an ObjectBegin block",
                           code=ErrorCode.ILLSTATE)
        attrs = self.attributes
        lights = self.illuminating_lights(attrs)
        for kind, args, primvars, rel, def_attrs, def_span in obj.entries:
            a = replace(attrs, ubasis=def_attrs.ubasis, ubasis_name=def_attrs.ubasis_name,
                        ustep=def_attrs.ustep, vbasis=def_attrs.vbasis,
                        vbasis_name=def_attrs.vbasis_name, vstep=def_attrs.vstep)
            self.primitives.append(Primitive(kind, args, primvars, _frozen(rel @ self.ctm),
                                             a, lights, def_span or span, self.motion_of(rel)))
