"""Geometry, object, motion, archive and texture-making requests of the Ri API (RISpec 3.2
chapters 5 and 8).

Each geometric request checks its structural arguments and primitive-variable counts
(:mod:`geometry`) and records a :class:`Primitive` with the current transform and attribute
snapshot.  Geometry is only legal inside a world block or an ``ObjectBegin`` block
(RIE_NOTPRIMS otherwise).  This class is a mixin of :class:`api.Ri` and relies on its
``_params``, ``_st``, ``_warn``, ``_unimplemented`` helpers.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Mapping

import numpy as np

from . import geometry as g
from .archive import resolve_archive
from .dispatch import ri_request
from .errors import ErrorCode, RibError
from .state import Handle, Motion, MotionBlock, ObjectDef, TextureJob

_CSG_OPS = ("primitive", "intersection", "union", "difference")
_MAX_ARCHIVE_DEPTH = 64
_MOTION_TRANSFORMS = {"Translate", "Rotate", "Scale", "Skew", "ConcatTransform", "Transform",
                      "Perspective", "Identity"}
_MOTION_GEOMETRY = {"Sphere", "Cone", "Cylinder", "Hyperboloid", "Paraboloid", "Disk", "Torus",
                    "Polygon", "GeneralPolygon", "PointsPolygons", "PointsGeneralPolygons",
                    "Patch", "PatchMesh", "NuPatch", "SubdivisionMesh", "Curves", "Points"}


def _iarr(values) -> np.ndarray:
    arr = np.asarray(list(values) if not isinstance(values, np.ndarray) else values,
                     dtype=np.float64).reshape(-1)
    if arr.size and np.any(arr != np.round(arr)):
        raise RibError("integer array has non-integer values", code=ErrorCode.BADTOKEN)
    out = arr.astype(np.int64)
    out.setflags(write=False)
    return out


def _farr(values) -> np.ndarray:
    out = np.asarray(values, dtype=np.float64).reshape(-1).copy()
    out.setflags(write=False)
    return out


class GeometryRequests:
    """Mixin: geometric primitives, objects, motion blocks, solids, archives, MakeTexture."""

    def _geometry(self, kind: str, args: dict, params, kw, counts_fn) -> None:
        """Validate and record one primitive; ``counts_fn(primvars) -> Counts``."""
        st = self._st()
        if not st.in_world and st.defining is None:
            raise RibError(f"{kind} outside WorldBegin/WorldEnd (geometry needs a world or "
                           f"ObjectBegin block)", code=ErrorCode.NOTPRIMS)
        primvars = self._params(params, kw, what=kind, geometry=True)
        counts = counts_fn(primvars)
        g.check_primvars(kind, counts, primvars)
        st.add_primitive(kind, args, primvars, self.span)

    # -- quadrics (RISpec 5.4) ----------------------------------------------------------
    @ri_request
    def Sphere(self, radius, zmin, zmax, thetamax, params: Mapping | None = None, /, **kw):
        self._geometry("Sphere", dict(radius=float(radius), zmin=float(zmin),
                                      zmax=float(zmax), thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Cone(self, height, radius, thetamax, params: Mapping | None = None, /, **kw):
        self._geometry("Cone", dict(height=float(height), radius=float(radius),
                                    thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Cylinder(self, radius, zmin, zmax, thetamax, params: Mapping | None = None, /, **kw):
        self._geometry("Cylinder", dict(radius=float(radius), zmin=float(zmin),
                                        zmax=float(zmax), thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Hyperboloid(self, point1, point2, thetamax, params: Mapping | None = None, /, **kw):
        p1, p2 = _farr(point1), _farr(point2)
        if p1.size != 3 or p2.size != 3:
            raise RibError("Hyperboloid points need 3 numbers each", code=ErrorCode.CONSISTENCY)
        self._geometry("Hyperboloid", dict(point1=p1, point2=p2, thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Paraboloid(self, rmax, zmin, zmax, thetamax, params: Mapping | None = None, /, **kw):
        self._geometry("Paraboloid", dict(rmax=float(rmax), zmin=float(zmin),
                                          zmax=float(zmax), thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Disk(self, height, radius, thetamax, params: Mapping | None = None, /, **kw):
        self._geometry("Disk", dict(height=float(height), radius=float(radius),
                                    thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    @ri_request
    def Torus(self, majorradius, minorradius, phimin, phimax, thetamax,
              params: Mapping | None = None, /, **kw):
        self._geometry("Torus", dict(majorradius=float(majorradius),
                                     minorradius=float(minorradius), phimin=float(phimin),
                                     phimax=float(phimax), thetamax=float(thetamax)),
                       params, kw, lambda pv: g.quadric_counts())

    # -- polygons (RISpec 5.2) ------------------------------------------------------------
    @ri_request
    def Polygon(self, params: Mapping | None = None, /, **kw):
        self._geometry("Polygon", {}, params, kw, g.polygon_counts)

    @ri_request
    def GeneralPolygon(self, nvertices, params: Mapping | None = None, /, **kw):
        nv = _iarr(nvertices)
        self._geometry("GeneralPolygon", dict(nvertices=nv), params, kw,
                       lambda pv: g.general_polygon_counts(nv, pv))

    @ri_request
    def PointsPolygons(self, nvertices, vertices, params: Mapping | None = None, /, **kw):
        nv, vi = _iarr(nvertices), _iarr(vertices)
        self._geometry("PointsPolygons", dict(nvertices=nv, vertices=vi), params, kw,
                       lambda pv: g.points_polygons_counts(nv, vi, pv))

    @ri_request
    def PointsGeneralPolygons(self, nloops, nvertices, vertices,
                              params: Mapping | None = None, /, **kw):
        nl, nv, vi = _iarr(nloops), _iarr(nvertices), _iarr(vertices)
        self._geometry("PointsGeneralPolygons", dict(nloops=nl, nvertices=nv, vertices=vi),
                       params, kw, lambda pv: g.points_general_polygons_counts(nl, nv, vi, pv))

    # -- patches (RISpec 5.3) -------------------------------------------------------------
    @ri_request
    def Patch(self, type: str, params: Mapping | None = None, /, **kw):
        self._geometry("Patch", dict(type=type), params, kw,
                       lambda pv: g.patch_counts(type, pv))

    @ri_request
    def PatchMesh(self, type: str, nu, uwrap: str, nv, vwrap: str,
                  params: Mapping | None = None, /, **kw):
        nu, nv = int(nu), int(nv)
        attrs = self._st().attributes
        self._geometry("PatchMesh", dict(type=type, nu=nu, uwrap=uwrap, nv=nv, vwrap=vwrap),
                       params, kw,
                       lambda pv: g.patch_mesh_counts(type, nu, uwrap, nv, vwrap, attrs, pv))

    @ri_request
    def NuPatch(self, nu, uorder, uknot, umin, umax, nv, vorder, vknot, vmin, vmax,
                params: Mapping | None = None, /, **kw):
        a = dict(nu=int(nu), uorder=int(uorder), uknot=_farr(uknot), umin=float(umin),
                 umax=float(umax), nv=int(nv), vorder=int(vorder), vknot=_farr(vknot),
                 vmin=float(vmin), vmax=float(vmax))
        self._geometry("NuPatch", a, params, kw, lambda pv: g.nu_patch_counts(
            a["nu"], a["uorder"], a["uknot"], a["umin"], a["umax"], a["nv"], a["vorder"],
            a["vknot"], a["vmin"], a["vmax"], pv))

    @ri_request
    def TrimCurve(self, ncurves, order, knot, min, max, n, u, v, w):
        """Recorded in the attributes (trim curves apply to following NuPatches)."""
        nc, order_, n_ = _iarr(ncurves), _iarr(order), _iarr(n)
        ncv = int(nc.sum())
        if order_.size != ncv or n_.size != ncv or _farr(min).size != ncv \
                or _farr(max).size != ncv:
            raise RibError(f"TrimCurve: order, min, max and n need one value per curve "
                           f"({ncv})", code=ErrorCode.CONSISTENCY)
        if _farr(knot).size != int((n_ + order_).sum()):
            raise RibError("TrimCurve: knot needs sum(n + order) values",
                           code=ErrorCode.CONSISTENCY)
        npts = int(n_.sum())
        if not (_farr(u).size == _farr(v).size == _farr(w).size == npts):
            raise RibError(f"TrimCurve: u, v and w need sum(n) = {npts} values",
                           code=ErrorCode.CONSISTENCY)
        st = self._st()
        curve = dict(ncurves=nc, order=order_, knot=_farr(knot), min=_farr(min),
                     max=_farr(max), n=n_, u=_farr(u), v=_farr(v), w=_farr(w))
        st.attributes = replace(st.attributes,
                                trim_curves=st.attributes.trim_curves + (curve,))
        self._unimplemented("TrimCurve", "NuPatches are rendered untrimmed")

    # -- subdivision, curves, points, blobby (RISpec 5.5 - 5.7) --------------------------
    @ri_request
    def SubdivisionMesh(self, scheme: str, nvertices, vertices, tags=(), nargs=(),
                        intargs=(), floatargs=(), params: Mapping | None = None, /, **kw):
        nv, vi = _iarr(nvertices), _iarr(vertices)
        tags = [str(t) for t in tags]
        na, ia, fa = _iarr(nargs), _iarr(intargs), _farr(floatargs)
        warns: list[str] = []

        def counts(pv):
            c, w = g.subdivision_counts(scheme, nv, vi, tags, na, ia, fa, pv)
            warns.extend(w)
            return c

        self._geometry("SubdivisionMesh", dict(scheme=scheme, nvertices=nv, vertices=vi,
                                                tags=tuple(tags), nargs=na, intargs=ia,
                                                floatargs=fa), params, kw, counts)
        for w in warns:
            self._warn(w, key=("subdiv", w))

    @ri_request
    def Curves(self, type: str, nvertices, wrap: str, params: Mapping | None = None, /, **kw):
        nv = _iarr(nvertices)
        attrs = self._st().attributes
        self._geometry("Curves", dict(type=type, nvertices=nv, wrap=wrap), params, kw,
                       lambda pv: g.curves_counts(type, nv, wrap, attrs, pv))

    @ri_request
    def Points(self, params: Mapping | None = None, /, **kw):
        self._geometry("Points", {}, params, kw, g.points_counts)

    @ri_request
    def Blobby(self, nleaf, code, floats, strings, params: Mapping | None = None, /, **kw):
        nleaf = int(nleaf)
        self._geometry("Blobby", dict(nleaf=nleaf, code=_iarr(code), floats=_farr(floats),
                                      strings=tuple(str(s) for s in strings)), params, kw,
                       lambda pv: g.blobby_counts(nleaf))
        self._unimplemented("Blobby")

    @ri_request
    def Geometry(self, type: str, params: Mapping | None = None, /, **kw):
        self._params(params, kw, what=f'Geometry "{type}"')
        self._unimplemented("Geometry", f'Geometry "{type}" is ignored')

    # -- solids, objects, motion ----------------------------------------------------------
    @ri_request
    def SolidBegin(self, operation: str):
        if operation not in _CSG_OPS:
            raise RibError(f'SolidBegin operation must be one of {", ".join(_CSG_OPS)}, got '
                           f'"{operation}"', code=ErrorCode.BADTOKEN)
        self._st().push("SolidBegin", self.span)
        self._unimplemented("SolidBegin", "CSG is ignored; every solid's surfaces are drawn")

    @ri_request
    def SolidEnd(self):
        self._st().pop("SolidBegin")

    @ri_request
    def ObjectBegin(self, handle: Handle | None = None) -> Handle:
        """Start recording a retained object; returns its handle (auto-numbered if None)."""
        st = self._st()
        if st.defining is not None:
            raise RibError("ObjectBegin inside another ObjectBegin block",
                           code=ErrorCode.NESTING)
        if handle is None:
            handle = 1 + max([h for h in st.objects if isinstance(h, int)], default=0)
        if isinstance(handle, float) and handle.is_integer():
            handle = int(handle)
        st.push("ObjectBegin", self.span)
        st.defining = ObjectDef(handle, begin_ctm=st.ctm.copy())
        return handle

    @ri_request
    def ObjectEnd(self):
        st = self._st()
        st.pop("ObjectBegin")
        obj, st.defining = st.defining, None
        st.objects[obj.handle] = obj

    @ri_request
    def ObjectInstance(self, handle: Handle):
        st = self._st()
        if isinstance(handle, float) and handle.is_integer():
            handle = int(handle)
        if not st.in_world:
            raise RibError("ObjectInstance outside WorldBegin/WorldEnd",
                           code=ErrorCode.NOTPRIMS)
        st.instance(handle, self.span)

    @ri_request
    def MotionBegin(self, times):
        """Open a motion block: the next ``len(times)`` requests, all the same transform
        or geometric request, are its samples (RISpec 4.2.8).  A transform block makes the
        current transform move (transform blur), a geometric one records one primitive with
        per-time primitive variables (deformation blur); any other request keeps its first
        sample (warned once)."""
        st = self._st()
        t = [float(x) for x in np.asarray(times, dtype=np.float64).reshape(-1)]
        if not t:
            raise RibError("MotionBegin needs at least one time", code=ErrorCode.BADMOTION)
        if not all(np.isfinite(t)):
            raise RibError("MotionBegin times must be finite", code=ErrorCode.BADMOTION)
        if any(b >= a for a, b in zip(t[1:], t)):
            raise RibError("MotionBegin times must be increasing", code=ErrorCode.BADMOTION)
        st.motion = [tuple(t), [], self.span]
        entries = st.defining.entries if st.defining is not None else None
        st.motion_start = (st.ctm.copy(), st.current_motion(), len(st.primitives),
                           None if entries is None else len(entries))

    @ri_request
    def MotionEnd(self):
        st = self._st()
        if st.motion is None:
            raise RibError("MotionEnd without MotionBegin", code=ErrorCode.NESTING)
        times, requests, span = st.motion
        st.motion = None
        if len(requests) != len(times):
            raise RibError(f"motion block has {len(requests)} samples for {len(times)} times",
                           code=ErrorCode.BADMOTION)
        st.motion_blocks.append(MotionBlock(times, tuple(requests), span))
        name = requests[0][0]
        if len(times) < 2:
            return
        if name in _MOTION_TRANSFORMS:
            self._transform_motion(times, requests)
        elif name in _MOTION_GEOMETRY:
            self._geometry_motion(times, requests)
        else:
            self._warn(f"MotionBegin: motion of {name} is not supported; its first sample is "
                       f"used", key=("motion", name))

    def _replay(self, request: tuple):
        name, args, kwargs = request
        return getattr(type(self), name).__wrapped__(self, *args, **kwargs)

    def _transform_motion(self, times, requests) -> None:
        """Every sample from the transform at MotionBegin (itself evaluated at each time if
        it was moving): the current transform moves over ``times``."""
        st = self._st()
        start_ctm, start_motion, _, _ = st.motion_start
        from runtime.motion.evaluate import interpolate_matrix
        ctms = []
        for t, request in zip(times, requests):
            st.ctm = start_ctm.copy() if start_motion is None else \
                interpolate_matrix(start_motion[0], start_motion[1], t)
            st.motion_ctm = None
            self._replay(request)
            ctms.append(st.ctm.copy())
        st.ctm = ctms[0]
        st.motion_ctm = (tuple(times), tuple(ctms))

    def _geometry_motion(self, times, requests) -> None:
        """Replay each sample of a geometric request and merge them into one primitive
        whose primitive variables move (each sample must be the same primitive: kind,
        arguments and variable sizes; RIE_BADMOTION otherwise)."""
        st = self._st()
        _, _, n_prims, n_entries = st.motion_start
        target = st.primitives if n_entries is None else st.defining.entries
        first = n_prims if n_entries is None else n_entries
        if len(target) != first + 1:
            return                       # the first sample failed (already reported)
        del target[first:]
        samples = []
        for request in requests:
            self._replay(request)
            samples.append(target.pop())
        if n_entries is not None:
            self._warn("MotionBegin: deformation inside ObjectBegin is not supported; the "
                       "first sample is used", key=("motion", "object"))
            target.append(samples[0])
            return
        base = samples[0]
        for k, other in enumerate(samples[1:], 1):
            if set(other.primvars) != set(base.primvars) or any(
                    np.shape(other.primvars[n].values) != np.shape(base.primvars[n].values)
                    for n in base.primvars):
                raise RibError(f"MotionBegin: sample {k + 1} of {base.kind} has different "
                               f"primitive variables or sizes than the first",
                               code=ErrorCode.BADMOTION)
            for key, value in base.args.items():
                if not np.array_equal(np.asarray(value, dtype=object),
                                      np.asarray(other.args[key], dtype=object)):
                    raise RibError(f"MotionBegin: sample {k + 1} of {base.kind} changes "
                                   f"'{key}' (only primitive variables may move)",
                                   code=ErrorCode.BADMOTION)
        moving = base.motion
        xforms = None
        if moving is not None:
            from runtime.motion.evaluate import interpolate_matrix
            xforms = tuple(interpolate_matrix(moving.times, moving.xforms, t) for t in times)
        motion = Motion(tuple(times), xforms, tuple(s.primvars for s in samples))
        target.append(replace(base, motion=motion))

    # -- archives and procedurals --------------------------------------------------------
    @ri_request
    def ReadArchive(self, name: str):
        """Parse archive ``name`` (found in the "archive" searchpath, confined to it) into
        this context at the current point of the stream."""
        st = self._st()
        dirs = st.options.searchpaths.get("archive") or [self.base_dir]
        path = resolve_archive(name, dirs)
        if path in self.archive_stack:
            raise RibError(f'archive "{name}" includes itself', code=ErrorCode.NESTING)
        if len(self.archive_stack) >= _MAX_ARCHIVE_DEPTH:
            raise RibError(f"archives nested deeper than {_MAX_ARCHIVE_DEPTH}",
                           code=ErrorCode.NESTING)
        from .parser import RibParser  # late import: the parser depends on this module

        self.archive_stack.append(path)
        try:
            # Show archive positions relative to the top-level file when they are below it.
            shown = (os.path.relpath(path, self.base_dir)
                     if os.path.commonpath([path, self.base_dir]) == self.base_dir else path)
            RibParser(self).parse_file(path, display_name=shown)
        finally:
            self.archive_stack.pop()

    @ri_request
    def Procedural(self, name: str, args, bound):
        """``DelayedReadArchive`` is read at once (same result, no bound culling); the
        program and library procedurals are not supported."""
        args = [str(a) for a in args]
        if len(list(np.asarray(bound).reshape(-1))) != 6:
            raise RibError("Procedural bound needs 6 numbers", code=ErrorCode.CONSISTENCY)
        if name == "DelayedReadArchive":
            if len(args) < 1:
                raise RibError("DelayedReadArchive needs a file name", code=ErrorCode.BADTOKEN)
            self.ReadArchive(args[0])
            return
        if name not in ("RunProgram", "DynamicLoad"):
            raise RibError(f'unknown procedural "{name}" (expected DelayedReadArchive, '
                           f'RunProgram or DynamicLoad)', code=ErrorCode.BADTOKEN)
        self._unimplemented(f"Procedural {name}", "the procedural's geometry is missing")

    # -- texture making (recorded for the texture stage) ----------------------------------
    def _texture_job(self, request: str, args: tuple, params, kw) -> None:
        pvs = self._params(params, kw, what=request)
        self._st().texture_jobs.append(TextureJob(request, tuple(args), pvs))

    @ri_request
    def MakeTexture(self, picture: str, texture: str, swrap: str, twrap: str, filter: str,
                    swidth: float, twidth: float, params: Mapping | None = None, /, **kw):
        self._texture_job("MakeTexture", (picture, texture, swrap, twrap, filter,
                                          float(swidth), float(twidth)), params, kw)

    @ri_request
    def MakeBump(self, picture: str, texture: str, swrap: str, twrap: str, filter: str,
                 swidth: float, twidth: float, params: Mapping | None = None, /, **kw):
        self._texture_job("MakeBump", (picture, texture, swrap, twrap, filter,
                                       float(swidth), float(twidth)), params, kw)
        self._unimplemented("MakeBump")

    @ri_request
    def MakeLatLongEnvironment(self, picture: str, texture: str, filter: str, swidth: float,
                               twidth: float, params: Mapping | None = None, /, **kw):
        self._texture_job("MakeLatLongEnvironment", (picture, texture, filter, float(swidth),
                                                     float(twidth)), params, kw)

    @ri_request
    def MakeCubeFaceEnvironment(self, px: str, nx: str, py: str, ny: str, pz: str, nz: str,
                                texture: str, fov: float, filter: str, swidth: float,
                                twidth: float, params: Mapping | None = None, /, **kw):
        self._texture_job("MakeCubeFaceEnvironment", (px, nx, py, ny, pz, nz, texture,
                                                      float(fov), filter, float(swidth),
                                                      float(twidth)), params, kw)

    @ri_request
    def MakeShadow(self, picture: str, texture: str, params: Mapping | None = None, /, **kw):
        self._texture_job("MakeShadow", (picture, texture), params, kw)
