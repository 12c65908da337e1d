"""The Python RenderMan Interface (RISpec 3.2 chapters 4 and 5, the C binding made Pythonic).

Usage from code::

    ri = Ri()                       # error policy "print" (RISpec default)
    ri.Begin()
    ri.Format(320, 240, 1)
    ri.Projection("perspective", {"fov": 40})
    ri.Translate(0, 0, 5)
    ri.WorldBegin()
    light = ri.LightSource("pointlight", None, {"intensity": 10})
    ri.Surface("plastic", {"Kd": 0.8})
    ri.Sphere(1, -1, 1, 360, {"uniform color Cs": [1, 0, 0]})
    scene = ri.WorldEnd()           # -> Scene
    ri.End()

Conventions: a request with a parameter list takes it as the last positional argument (a
dict ``token -> value``; tokens may carry inline declarations) and/or as keyword arguments.
Every request goes through :meth:`Ri._call`, which reports failures to the error handler
instead of raising (``print``: message on stderr, the request is skipped; ``abort``: the
:class:`RibError` propagates).  Requests the renderer does not implement yet are recorded and
warn once per request name.  Geometry, object, motion, archive and texture-making
requests live in :mod:`api_geometry`.
"""

from __future__ import annotations

import os
from dataclasses import replace
from types import MappingProxyType
from typing import Callable, Mapping, TextIO

import numpy as np

from . import transforms as xf
from .api_geometry import GeometryRequests
from .dispatch import ri_request
from .basis import FILTERS, basis_matrix, canonical_basis_name, canonical_filter_name
from .decl import Declaration, DeclarationTable, PrimVar, infer_declaration, make_primvar
from .errors import ErrorCode, ErrorHandler, RibError, Span, UserHandler, warning
from .state import (Camera, Display, GraphicsState, Handle, LightSource,
                    Quantize, RI_INFINITY, Scene, ShaderInstance, searchpath_dirs)

#: Requests that may run before Begin (they configure the context, not the scene).
_NO_CONTEXT = {"Begin", "ErrorHandler", "Declare", "version"}
#: Options: only outside WorldBegin/WorldEnd (RISpec 4.1: options are frozen at WorldBegin).
_OPTIONS = {"Format", "FrameAspectRatio", "ScreenWindow", "CropWindow", "Projection", "Clipping",
            "ClippingPlane", "DepthOfField", "Shutter", "PixelVariance", "PixelSamples",
            "PixelFilter", "Exposure", "Imager", "Quantize", "Display", "Hider",
            "ColorSamples", "RelativeDetail"}
SEARCHPATH_CATEGORIES = ("archive", "shader", "texture", "display", "procedural", "resource")

#: ``shader_params(kind, name) -> {param: Declaration}`` supplied by the renderer (e.g. from
#: compiled shader metadata) to type parameters that RIB leaves undeclared.
ShaderParamLookup = Callable[[str, str], "Mapping[str, Declaration] | None"]


class Ri(GeometryRequests):
    """One RenderMan context.  ``scenes`` collects a :class:`Scene` per ``WorldEnd``.

    ``base_dir`` anchors relative searchpath entries (default: the current directory; the RIB
    parser sets it to the top-level file's directory).
    """

    def __init__(self, error_handler: str | UserHandler = "print", *,
                 stream: TextIO | None = None, base_dir: str | None = None,
                 shader_params: ShaderParamLookup | None = None,
                 unsupported: frozenset[str] = frozenset()) -> None:
        self.handler = ErrorHandler(error_handler, stream)
        self.decls = DeclarationTable()
        self.state: GraphicsState | None = None
        self.scenes: list[Scene] = []
        self.base_dir = os.path.abspath(base_dir or os.getcwd())
        self.shader_params = shader_params
        # Request names the renderer cannot render yet (beyond the ones this module knows):
        # each warns once, so a scene never silently loses what it asked for.
        self.unsupported = frozenset(unsupported)
        self.version_number: float | None = None
        self.structure_comments: list[tuple[str, Span | None]] = []
        self.span: Span | None = None                 # span of the request being executed
        self.param_spans: dict[str, Span] = {}        # parameter token -> span (from RIB)
        self.unimplemented: list[str] = []            # request names warned about, in order
        self.archive_stack: list[str] = []            # open archives (recursion guard)
        self._warned: set = set()

    # -- machinery ------------------------------------------------------------------------
    def _call(self, name: str, fn, args: tuple, kwargs: dict):
        """Run one request; post: returns its result, or None after reporting an error."""
        try:
            st = self.state
            if st is None and name not in _NO_CONTEXT:
                raise RibError(f"{name} before Begin (no active RenderMan context)",
                               code=ErrorCode.NOTSTARTED)
            if st is not None and st.motion is not None and name != "MotionEnd":
                if not self._motion_sample(name, args, kwargs):
                    return None
            if name in _OPTIONS and st is not None and st.in_world:
                raise RibError(f"{name} is an option and cannot be given inside WorldBegin/"
                               f"WorldEnd", code=ErrorCode.NOTOPTIONS)
            result = fn(self, *args, **kwargs)
            if name in self.unsupported:
                self._unimplemented(name)
            return result
        except RibError as err:
            if getattr(err, "reported", False):
                raise  # already handled by a nested request (abort policy)
            self._report(err)
        except (TypeError, ValueError, IndexError) as exc:
            self._report(RibError(f"{name}: bad argument: {exc}", code=ErrorCode.BADTOKEN))
        except (np.linalg.LinAlgError, ZeroDivisionError, OverflowError) as exc:
            self._report(RibError(f"{name}: {exc}", code=ErrorCode.MATH))
        except RecursionError:
            self._report(RibError(f"{name}: nesting too deep", code=ErrorCode.NESTING))
        return None

    def _report(self, err: RibError) -> None:
        if err.span is None and err.param is not None:
            err.span = self.param_spans.get(err.param)
        err.with_span(self.span)
        err.reported = True
        self.handler.report(err)

    def _warn(self, message: str, code: ErrorCode = ErrorCode.UNIMPLEMENT,
              key: object = None, param: str | None = None) -> None:
        """Report a warning (once per ``key`` when given); never raises."""
        if key is not None:
            if key in self._warned:
                return
            self._warned.add(key)
        w = warning(message, None, code)
        w.param = param
        self._report(w)

    def _unimplemented(self, request: str, detail: str = "") -> None:
        if request not in self.unimplemented:
            self.unimplemented.append(request)
        self._warn(f"{request} is not implemented by the renderer yet; "
                   f"{detail or 'it is recorded but does not affect the image'}",
                   key=("unimplemented", request))

    def _st(self) -> GraphicsState:
        assert self.state is not None  # _call guarantees it
        return self.state

    def _motion_sample(self, name: str, args: tuple, kwargs: dict) -> bool:
        """Inside MotionBegin: record the request; only the first sample is executed."""
        times, requests, _ = self._st().motion
        if name == "MotionBegin":
            raise RibError("MotionBegin inside a motion block", code=ErrorCode.NESTING)
        if requests and requests[0][0] != name:
            raise RibError(f"{name} inside a motion block of {requests[0][0]} requests "
                           f"(all samples must be the same request)", code=ErrorCode.BADMOTION)
        if len(requests) >= len(times):
            raise RibError(f"too many motion samples: MotionBegin gave {len(times)} times",
                           code=ErrorCode.BADMOTION)
        requests.append((name, args, dict(kwargs)))
        return len(requests) == 1

    def _params(self, params: Mapping | None, kw: Mapping, *, what: str,
                geometry: bool = False, scope: str = "",
                shader: tuple[str, str] | None = None) -> dict[str, PrimVar]:
        """Turn a parameter list into PrimVars.  Geometry requires declarations; options,
        attributes and shaders infer undeclared ones (with a warning) unless the renderer's
        ``shader_params`` lookup knows them.  Non-geometry parameters take exactly one
        value (of the declared width)."""
        items = list((params or {}).items()) + list(kw.items())
        out: dict[str, PrimVar] = {}
        for token, value in items:
            if not isinstance(token, str):
                raise RibError(f"{what}: parameter names must be strings, got {token!r}",
                               code=ErrorCode.BADTOKEN)
            try:
                name, decl = self.decls.resolve(token, scope=scope)
            except RibError as err:
                err.param = token
                raise
            if decl is None and shader is not None and self.shader_params is not None:
                decl = (self.shader_params(*shader) or {}).get(name)
            if decl is None:
                if geometry:
                    raise RibError(
                        f"{what}: undeclared primitive variable '{name}' (use Declare or an "
                        f"inline declaration such as \"varying float {name}\")",
                        code=ErrorCode.BADTOKEN, param=token)
                decl = infer_declaration(name, value)
                self._warn(f"{what}: parameter '{name}' is not declared; assuming "
                           f"'{decl.text()}'", ErrorCode.BADTOKEN, key=("undeclared", what, name),
                           param=token)
            if decl.name != name:
                decl = replace(decl, name=name)
            try:
                pv = make_primvar(decl, value)
            except RibError as err:
                err.param = token
                err.message = f"{what}: {err.message}"
                raise
            if not geometry and pv.count != 1:
                raise RibError(f"{what}: parameter '{name}' ({decl.text()}) takes "
                               f"{decl.width} number{'s' if decl.width > 1 else ''}, got "
                               f"{pv.values.size}", code=ErrorCode.CONSISTENCY, param=token)
            self.param_spans.setdefault(name, self.param_spans.get(token))
            out[name] = pv
        return out

    def _shader(self, kind: str, name: str, params, kw) -> ShaderInstance:
        if not isinstance(name, str) or not name:
            raise RibError(f"{kind} shader name must be a non-empty string",
                           code=ErrorCode.BADTOKEN)
        pvs = self._params(params, kw, what=f'{kind} "{name}"', shader=(kind, name))
        return ShaderInstance.create(kind, name, pvs, self._st().ctm)

    def _set_attr(self, **changes) -> None:
        st = self._st()
        st.attributes = replace(st.attributes, **changes)

    @property
    def diagnostics(self) -> list[RibError]:
        return self.handler.diagnostics

    # -- context --------------------------------------------------------------------------
    @ri_request
    def Begin(self, name: str | None = None) -> None:
        if self.state is not None:
            raise RibError("Begin inside an active context (nested Begin)",
                           code=ErrorCode.NESTING)
        self.state = GraphicsState()
        default = {c: [self.base_dir] for c in SEARCHPATH_CATEGORIES}
        self.state.options.searchpaths = default
        self._default_searchpaths = {c: list(v) for c, v in default.items()}

    @ri_request
    def End(self) -> None:
        """Close the context; blocks still open are reported and closed (a world still open
        is ended so its Scene is kept)."""
        st = self._st()
        try:
            if len(st.blocks) > 1:
                open_blocks = ", ".join(f"{b.kind} ({b.span})" if b.span else b.kind
                                        for b in st.blocks[1:])
                # Point at the innermost unclosed block: that is the one missing its End.
                self._report(RibError(f"{st.blocks[-1].kind} is never closed (open at the "
                                      f"end: {open_blocks})", st.blocks[-1].span,
                                      ErrorCode.NESTING))
                st.motion = None
                st.defining = None
                while len(st.blocks) > 1:
                    if st.innermost() == "WorldBegin":
                        self.scenes.append(st.end_world(tuple(self.unimplemented)))
                    else:
                        st.pop(st.innermost())
        finally:
            self.state = None

    @ri_request
    def ErrorHandler(self, handler: str | UserHandler) -> None:
        self.handler.set(handler)

    @ri_request
    def Declare(self, name: str, declaration: str) -> str:
        if not isinstance(name, str) or not name.strip() or " " in name.strip():
            raise RibError(f"Declare: bad parameter name {name!r}", code=ErrorCode.BADTOKEN)
        self.decls.declare(name.strip(), declaration)
        return name.strip()

    @ri_request
    def version(self, number: float) -> None:
        """RIB ``version`` (e.g. 3.03/3.04): accepted and recorded."""
        self.version_number = float(number)

    @ri_request
    def ArchiveRecord(self, type: str, text: str) -> None:
        """Comments and ``##`` structure records; kept for tools, no effect on the scene."""
        self.structure_comments.append((f"{type}:{text}", self.span))

    # -- frames and world ---------------------------------------------------------------
    @ri_request
    def FrameBegin(self, number: int | None = None) -> None:
        st = self._st()
        if st.in_world or any(b.kind == "FrameBegin" for b in st.blocks):
            raise RibError("FrameBegin inside a frame or world block", code=ErrorCode.NESTING)
        st.push("FrameBegin", self.span, options=True, scoped=True)
        st.frame = int(number) if number is not None else None

    @ri_request
    def FrameEnd(self) -> None:
        st = self._st()
        st.pop("FrameBegin")
        st.frame = None

    @ri_request
    def WorldBegin(self) -> None:
        st = self._st()
        if st.in_world:
            raise RibError("WorldBegin inside a world block", code=ErrorCode.NESTING)
        st.begin_world(self.span)

    @ri_request
    def WorldEnd(self) -> Scene:
        st = self._st()
        if st.defining is not None:
            raise RibError("WorldEnd inside an ObjectBegin block", code=ErrorCode.NESTING)
        if st.innermost() != "WorldBegin":
            st.pop("WorldBegin")  # raises the nesting error naming the open block
        scene = st.end_world(tuple(self.unimplemented))
        self.scenes.append(scene)
        return scene

    # -- options ----------------------------------------------------------------------
    @ri_request
    def Format(self, xres: int, yres: int, pixel_aspect: float = 1.0) -> None:
        xres, yres, pixel_aspect = int(xres), int(yres), float(pixel_aspect)
        if xres < 1 or yres < 1:
            raise RibError(f"Format resolution {xres}x{yres} must be positive",
                           code=ErrorCode.RANGE)
        if pixel_aspect <= 0:
            pixel_aspect = 1.0  # RISpec: a non-positive aspect means "device default" (square)
        o = self._st().options
        o.xres, o.yres, o.pixel_aspect = xres, yres, pixel_aspect

    @ri_request
    def FrameAspectRatio(self, aspect: float) -> None:
        if float(aspect) <= 0:
            raise RibError("FrameAspectRatio must be positive", code=ErrorCode.RANGE)
        self._st().options.frame_aspect = float(aspect)

    @ri_request
    def ScreenWindow(self, left: float, right: float, bottom: float, top: float) -> None:
        w = tuple(float(v) for v in (left, right, bottom, top))
        if w[0] == w[1] or w[2] == w[3]:
            raise RibError(f"ScreenWindow {w} is empty", code=ErrorCode.RANGE)
        self._st().options.screen_window = w

    @ri_request
    def CropWindow(self, xmin: float, xmax: float, ymin: float, ymax: float) -> None:
        w = tuple(float(v) for v in (xmin, xmax, ymin, ymax))
        if not (0 <= w[0] < w[1] <= 1 and 0 <= w[2] < w[3] <= 1):
            raise RibError(f"CropWindow {w} must satisfy 0 <= min < max <= 1",
                           code=ErrorCode.RANGE)
        self._st().options.crop_window = w

    @ri_request
    def Projection(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        """``perspective`` (parameter ``fov``, default 90) or ``orthographic``.  RISpec: the
        current transformation is reset to the identity, so what follows is the camera
        transformation."""
        st = self._st()
        if name not in ("perspective", "orthographic"):
            raise RibError(f'unknown projection "{name}" (expected "perspective" or '
                           f'"orthographic")', code=ErrorCode.BADTOKEN)
        pvs = self._params(params, kw, what=f'Projection "{name}"')
        fov = 90.0
        if "fov" in pvs:
            fov = float(pvs["fov"].scalar())
            if not 0 < fov < 180:
                raise RibError(f"Projection fov {fov} must be in (0, 180)",
                               code=ErrorCode.RANGE, param="fov")
        st.options.projection, st.options.fov = name, fov
        st.options.projection_params = pvs
        st.ctm = xf.identity()

    @ri_request
    def Clipping(self, near: float, far: float) -> None:
        near, far = float(near), float(far)
        if not 0 < near < far:
            raise RibError(f"Clipping {near} {far} must satisfy 0 < near < far",
                           code=ErrorCode.RANGE)
        o = self._st().options
        o.near, o.far = near, far

    @ri_request
    def ClippingPlane(self, x: float, y: float, z: float, nx: float, ny: float,
                      nz: float) -> None:
        st = self._st()
        p = xf.transform_points([[x, y, z]], st.ctm)[0]
        n = np.array([nx, ny, nz], float) @ np.linalg.inv(st.ctm[:3, :3]).T
        st.options.clipping_planes.append((tuple(p), tuple(n)))
        self._unimplemented("ClippingPlane")

    @ri_request
    def DepthOfField(self, fstop: float | None = None, focal_length: float | None = None,
                     focal_distance: float | None = None) -> None:
        """No arguments (or an infinite fstop) turns depth of field off (pinhole)."""
        o = self._st().options
        if fstop is None:
            o.fstop, o.focal_length, o.focal_distance = RI_INFINITY, 0.0, 0.0
            return
        vals = (float(fstop), float(focal_length), float(focal_distance))
        if vals[0] <= 0 or vals[1] <= 0 or vals[2] <= 0:
            raise RibError("DepthOfField fstop, focallength and focaldistance must be > 0",
                           code=ErrorCode.RANGE)
        o.fstop, o.focal_length, o.focal_distance = vals

    @ri_request
    def Shutter(self, open_time: float, close_time: float) -> None:
        if float(close_time) < float(open_time):
            raise RibError("Shutter close time is before open time", code=ErrorCode.RANGE)
        self._st().options.shutter = (float(open_time), float(close_time))

    @ri_request
    def PixelVariance(self, variance: float) -> None:
        self._st().options.pixel_variance = float(variance)
        self._unimplemented("PixelVariance", "adaptive sampling is off; PixelSamples is used")

    @ri_request
    def PixelSamples(self, xsamples: float, ysamples: float) -> None:
        xs, ys = float(xsamples), float(ysamples)
        if xs < 1 or ys < 1:
            raise RibError(f"PixelSamples {xs} {ys} must be >= 1", code=ErrorCode.RANGE)
        self._st().options.pixel_samples = (xs, ys)

    @ri_request
    def PixelFilter(self, filter, xwidth: float, ywidth: float) -> None:
        """A filter name (box, triangle, catmull-rom, gaussian, sinc, separable-catmull-rom,
        disk) or, from Python, a callable ``f(x, y, xwidth, ywidth)``."""
        if callable(filter):
            name, fn = getattr(filter, "__name__", "custom"), filter
        else:
            name = canonical_filter_name(filter)
            fn = FILTERS.get(name)
        if fn is None:
            raise RibError(f'unknown pixel filter "{filter}" (known: {", ".join(FILTERS)})',
                           code=ErrorCode.BADTOKEN)
        xw, yw = float(xwidth), float(ywidth)
        if xw <= 0 or yw <= 0:
            raise RibError(f"PixelFilter widths {xw} {yw} must be > 0", code=ErrorCode.RANGE)
        o = self._st().options
        o.filter_name, o.filter_fn, o.filter_widths = name, fn, (xw, yw)

    @ri_request
    def Exposure(self, gain: float, gamma: float) -> None:
        if float(gamma) <= 0:
            raise RibError("Exposure gamma must be > 0", code=ErrorCode.RANGE)
        o = self._st().options
        o.gain, o.gamma = float(gain), float(gamma)

    @ri_request
    def Imager(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._st().options.imager = self._shader("imager", name, params, kw)

    @ri_request
    def Quantize(self, type: str, one: int, min: int, max: int, dither: float) -> None:
        if type not in ("rgba", "z"):
            raise RibError(f'Quantize type must be "rgba" or "z", got "{type}"',
                           code=ErrorCode.BADTOKEN)
        q = Quantize(float(one), float(min), float(max), float(dither))
        if q.one != 0 and q.min > q.max:
            raise RibError("Quantize min is greater than max", code=ErrorCode.RANGE)
        self._st().options.quantize[type] = q

    @ri_request
    def Display(self, name: str, type: str, mode: str, params: Mapping | None = None, /,
                **kw) -> None:
        """A name starting with ``+`` adds a display; otherwise the list is replaced."""
        pvs = self._params(params, kw, what=f'Display "{name}"', scope="display")
        o = self._st().options
        d = Display(name[1:] if name.startswith("+") else name, type, mode, pvs)
        o.displays = (o.displays + [d]) if name.startswith("+") else [d]

    @ri_request
    def Hider(self, type: str, params: Mapping | None = None, /, **kw) -> None:
        o = self._st().options
        o.hider, o.hider_params = type, self._params(params, kw, what=f'Hider "{type}"')
        if type != "hidden":
            self._unimplemented("Hider", f'hider "{type}" is not available; "hidden" is used')

    @ri_request
    def ColorSamples(self, nrgb, rgbn) -> None:
        n = len(list(nrgb)) // 3
        self._st().options.color_samples = n
        if n != 3:
            self._unimplemented("ColorSamples", "colors stay RGB (3 samples)")

    @ri_request
    def RelativeDetail(self, relative_detail: float) -> None:
        self._st().options.relative_detail = float(relative_detail)

    @ri_request
    def Option(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        """``searchpath`` (with ``&`` and ``@`` expansion), ``limits`` and user options."""
        st = self._st()
        if st.in_world and name != "searchpath":
            raise RibError(f'Option "{name}" inside WorldBegin/WorldEnd',
                           code=ErrorCode.NOTOPTIONS)
        pvs = self._params(params, kw, what=f'Option "{name}"', scope=name)
        o = st.options
        for pname, pv in pvs.items():
            if name == "searchpath":
                if pv.type != "string":
                    raise RibError(f'searchpath "{pname}" must be a string', param=pname,
                                   code=ErrorCode.BADTOKEN)
                o.searchpaths[pname] = searchpath_dirs(
                    str(pv.scalar()), o.searchpaths.get(pname, []),
                    self._default_searchpaths.get(pname, [self.base_dir]), self.base_dir)
            elif name == "limits":
                vals = pv.values.reshape(-1).tolist()
                o.limits[pname] = tuple(vals) if len(vals) > 1 else vals[0]
            o.user[(name, pname)] = pv

    # -- attributes ---------------------------------------------------------------------
    @ri_request
    def AttributeBegin(self) -> None:
        self._st().push("AttributeBegin", self.span)

    @ri_request
    def AttributeEnd(self) -> None:
        self._st().pop("AttributeBegin")

    @ri_request
    def Attribute(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        st = self._st()
        pvs = self._params(params, kw, what=f'Attribute "{name}"', scope=name)
        st.attributes = st.attributes.with_user(name, pvs)

    @ri_request
    def Color(self, *rgb) -> None:
        c = _triple("Color", rgb)
        self._set_attr(color=c)

    @ri_request
    def Opacity(self, *rgb) -> None:
        self._set_attr(opacity=_triple("Opacity", rgb))

    @ri_request
    def TextureCoordinates(self, s1, t1, s2, t2, s3, t3, s4, t4) -> None:
        self._set_attr(texture_coordinates=tuple(float(v) for v in
                                                 (s1, t1, s2, t2, s3, t3, s4, t4)))

    @ri_request
    def LightSource(self, name: str, handle: Handle | None = None,
                    params: Mapping | None = None, /, **kw) -> Handle:
        """Declare a light in the current space and turn it on in the current attributes.
        Returns its handle (auto-numbered when None)."""
        return self._light(name, handle, params, kw, area=False)

    @ri_request
    def AreaLightSource(self, name: str, handle: Handle | None = None,
                        params: Mapping | None = None, /, **kw) -> Handle:
        self._unimplemented("AreaLightSource", "it is treated as a light without area")
        return self._light(name, handle, params, kw, area=True)

    def _light(self, name, handle, params, kw, *, area: bool) -> Handle:
        st = self._st()
        if handle is None:
            handle = st.next_light
        if isinstance(handle, float) and handle.is_integer():
            handle = int(handle)
        if not isinstance(handle, (int, str)):
            raise RibError(f"light handle must be an integer or a string, got {handle!r}",
                           code=ErrorCode.BADHANDLE)
        if isinstance(handle, int):
            st.next_light = max(st.next_light, handle + 1)
        shader = self._shader("arealight" if area else "light", name, params, kw)
        st.lights[handle] = LightSource(handle, shader, area)
        self._set_attr(illuminated=st.attributes.illuminated | {handle},
                       **({"area_light": shader} if area else {}))
        return handle

    @ri_request
    def Illuminate(self, handle: Handle, on: int | bool) -> None:
        st = self._st()
        if isinstance(handle, float) and handle.is_integer():
            handle = int(handle)
        if handle not in st.lights:
            raise RibError(f"Illuminate: unknown light handle {handle!r}",
                           code=ErrorCode.BADHANDLE)
        ill = st.attributes.illuminated
        self._set_attr(illuminated=(ill | {handle}) if on else (ill - {handle}))

    @ri_request
    def Surface(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(surface=self._shader("surface", name, params, kw))

    @ri_request
    def Displacement(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(displacement=self._shader("displacement", name, params, kw))

    @ri_request
    def Atmosphere(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(atmosphere=self._shader("atmosphere", name, params, kw))

    @ri_request
    def Interior(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(interior=self._shader("interior", name, params, kw))

    @ri_request
    def Exterior(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(exterior=self._shader("exterior", name, params, kw))

    @ri_request
    def Deformation(self, name: str, params: Mapping | None = None, /, **kw) -> None:
        self._set_attr(deformation=self._shader("deformation", name, params, kw))
        self._unimplemented("Deformation")

    @ri_request
    def ShadingRate(self, rate: float) -> None:
        if not float(rate) > 0:
            raise RibError(f"ShadingRate {rate} must be > 0", code=ErrorCode.RANGE)
        self._set_attr(shading_rate=float(rate))

    @ri_request
    def ShadingInterpolation(self, type: str) -> None:
        if type not in ("constant", "smooth"):
            raise RibError(f'ShadingInterpolation must be "constant" or "smooth", got '
                           f'"{type}"', code=ErrorCode.BADTOKEN)
        self._set_attr(shading_interpolation=type)

    @ri_request
    def Matte(self, onoff: int | bool) -> None:
        self._set_attr(matte=bool(onoff))

    @ri_request
    def Bound(self, bound) -> None:
        self._set_attr(bound=_floats("Bound", bound, 6))

    @ri_request
    def Detail(self, bound) -> None:
        self._set_attr(detail=_floats("Detail", bound, 6))
        self._unimplemented("Detail", "level-of-detail selection is off")

    @ri_request
    def DetailRange(self, minvisible, lowertransition, uppertransition, maxvisible) -> None:
        r = _floats("DetailRange", (minvisible, lowertransition, uppertransition,
                                    maxvisible), 4)
        if not r[0] <= r[1] <= r[2] <= r[3]:
            raise RibError("DetailRange values must be non-decreasing", code=ErrorCode.RANGE)
        self._set_attr(detail_range=r)
        self._unimplemented("DetailRange", "level-of-detail selection is off")

    @ri_request
    def GeometricApproximation(self, type: str, value: float) -> None:
        ga = dict(self._st().attributes.geometric_approximation)
        ga[type] = float(value)
        self._set_attr(geometric_approximation=MappingProxyType(ga))

    @ri_request
    def Orientation(self, orientation: str) -> None:
        if orientation not in ("outside", "inside", "lh", "rh"):
            raise RibError(f'Orientation must be "outside", "inside", "lh" or "rh", got '
                           f'"{orientation}"', code=ErrorCode.BADTOKEN)
        current = "lh" if xf.is_left_handed(self._st().ctm) else "rh"
        if orientation == "outside":
            orientation = current
        elif orientation == "inside":
            orientation = "rh" if current == "lh" else "lh"
        self._set_attr(orientation=orientation)

    @ri_request
    def ReverseOrientation(self) -> None:
        o = self._st().attributes.orientation
        self._set_attr(orientation="rh" if o == "lh" else "lh")

    @ri_request
    def Sides(self, sides: int) -> None:
        if int(sides) not in (1, 2):
            raise RibError(f"Sides must be 1 or 2, got {sides}", code=ErrorCode.RANGE)
        self._set_attr(sides=int(sides))

    @ri_request
    def Basis(self, ubasis, ustep: int, vbasis, vstep: int) -> None:
        """Bases by name (bezier, b-spline, catmull-rom, hermite, power) or 4x4 matrices."""
        um, un = _basis("u", ubasis)
        vm, vn = _basis("v", vbasis)
        if int(ustep) < 1 or int(vstep) < 1:
            raise RibError("Basis steps must be >= 1", code=ErrorCode.RANGE)
        self._set_attr(ubasis=um, ubasis_name=un, ustep=int(ustep), vbasis=vm,
                       vbasis_name=vn, vstep=int(vstep))

    # -- transformations ------------------------------------------------------------------
    @ri_request
    def Identity(self) -> None:
        self._st().set_transform(xf.identity())

    @ri_request
    def Transform(self, matrix) -> None:
        self._st().set_transform(xf.from_flat(matrix))

    @ri_request
    def ConcatTransform(self, matrix) -> None:
        self._st().concat(xf.from_flat(matrix))

    @ri_request
    def Perspective(self, fov: float) -> None:
        self._st().concat(xf.perspective(float(fov)))

    @ri_request
    def Translate(self, dx: float, dy: float, dz: float) -> None:
        self._st().concat(xf.translate(float(dx), float(dy), float(dz)))

    @ri_request
    def Rotate(self, angle: float, dx: float, dy: float, dz: float) -> None:
        self._st().concat(xf.rotate(float(angle), float(dx), float(dy), float(dz)))

    @ri_request
    def Scale(self, sx: float, sy: float, sz: float) -> None:
        self._st().concat(xf.scale(float(sx), float(sy), float(sz)))

    @ri_request
    def Skew(self, angle: float, dx1: float, dy1: float, dz1: float, dx2: float, dy2: float,
             dz2: float) -> None:
        self._st().concat(xf.skew(float(angle), (dx1, dy1, dz1), (dx2, dy2, dz2)))

    @ri_request
    def TransformBegin(self) -> None:
        self._st().push("TransformBegin", self.span, attributes=False)

    @ri_request
    def TransformEnd(self) -> None:
        self._st().pop("TransformBegin")

    @ri_request
    def CoordinateSystem(self, space: str) -> None:
        st = self._st()
        m = st.ctm.copy()
        m.setflags(write=False)
        st.coordinate_systems[str(space)] = m

    @ri_request
    def CoordSysTransform(self, space: str) -> None:
        self._st().ctm = self._space_to_camera(space).copy()

    def _space_to_camera(self, space: str) -> np.ndarray:
        st = self._st()
        if space in ("current", "object"):
            return st.ctm
        if space in ("screen", "raster", "NDC"):
            cam = Camera.from_options(st.options, xf.identity())
            m = {"screen": cam.camera_to_screen(), "raster": cam.camera_to_raster()}.get(space)
            if m is None:
                m = cam.camera_to_raster() @ xf.scale(1 / cam.xres, 1 / cam.yres, 1)
            return np.linalg.inv(m)
        if space not in st.coordinate_systems:
            raise RibError(f'unknown coordinate system "{space}"', code=ErrorCode.BADTOKEN)
        return st.coordinate_systems[space]

    @ri_request
    def TransformPoints(self, fromspace: str, tospace: str, points) -> np.ndarray:
        """C binding's RiTransformPoints: (n, 3) points from one named space to another."""
        m = self._space_to_camera(fromspace) @ np.linalg.inv(self._space_to_camera(tospace))
        return xf.transform_points(points, m)


def _triple(what: str, values: tuple) -> tuple[float, float, float]:
    vals = list(values[0]) if len(values) == 1 and not isinstance(values[0], (int, float)) \
        else list(values)
    return _floats(what, vals, 3)  # type: ignore[return-value]


def _floats(what: str, values, n: int) -> tuple[float, ...]:
    vals = [float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)]
    if len(vals) != n:
        raise RibError(f"{what} needs {n} numbers, got {len(vals)}", code=ErrorCode.CONSISTENCY)
    return tuple(vals)


def _basis(axis: str, spec) -> tuple[np.ndarray, str | None]:
    if isinstance(spec, str):
        m = basis_matrix(spec)
        if m is None:
            raise RibError(f'unknown {axis} basis "{spec}" (known: bezier, b-spline, '
                           f'catmull-rom, hermite, power)', code=ErrorCode.BADTOKEN)
        return m, canonical_basis_name(spec)
    m = xf.from_flat(spec)
    m.setflags(write=False)
    return m, None
