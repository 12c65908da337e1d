"""A primitive's motion evaluated at a shutter time (piecewise linear, clamped).

RISpec 4.2.8: the samples of a motion block are positions at the given times; between two
times the renderer interpolates.  Here transforms are interpolated entry-wise (a linear
blend of the matrices, as transform blur in PRMan) and primitive variables value-wise;
outside ``[times[0], times[-1]]`` the nearest sample is held.
"""

from __future__ import annotations

from dataclasses import replace
from types import MappingProxyType

import numpy as np

from runtime.ri.decl import PrimVar


def weights(times, t: float) -> tuple[int, int, float]:
    """``(i, j, w)``: value at ``t`` = ``(1 - w) * sample[i] + w * sample[j]`` (clamped)."""
    times = [float(x) for x in times]
    if t <= times[0]:
        return 0, 0, 0.0
    if t >= times[-1]:
        n = len(times) - 1
        return n, n, 0.0
    j = int(np.searchsorted(times, t, side="right"))
    i = j - 1
    return i, j, (t - times[i]) / (times[j] - times[i])


def interpolate_matrix(times, mats, t: float) -> np.ndarray:
    i, j, w = weights(times, t)
    return (1.0 - w) * np.asarray(mats[i], np.float64) + w * np.asarray(mats[j], np.float64)


def _lerp_primvar(a: PrimVar, b: PrimVar, w: float) -> PrimVar:
    if w == 0.0 or a.type == "string":
        return a
    va, vb = np.asarray(a.values, np.float64), np.asarray(b.values, np.float64)
    out = (1.0 - w) * va + w * vb
    out.setflags(write=False)
    return PrimVar(a.name, a.storage, a.type, a.array_size, out)


def is_moving(prim) -> bool:
    """True when the primitive's geometry differs between two of its motion samples (a
    MotionBegin block with identical samples is static: bit-identical to no block)."""
    m = prim.motion
    if m is None or len(m.times) < 2:
        return False
    if m.xforms is not None and any(not np.array_equal(x, m.xforms[0]) for x in m.xforms[1:]):
        return True
    if m.primvars is not None:
        first = m.primvars[0]
        for pv in m.primvars[1:]:
            for name, value in pv.items():
                if value.type != "string" and not np.array_equal(value.values, first[name].values):
                    return True
    return False


def at_time(prim, t: float):
    """The static primitive ``prim`` is at time ``t`` (``motion`` None).  Pre: any prim."""
    m = prim.motion
    if m is None:
        return prim
    changes = {"motion": None}
    if m.xforms is not None:
        changes["object_to_camera"] = interpolate_matrix(m.times, m.xforms, t)
        changes["object_to_camera"].setflags(write=False)
    if m.primvars is not None:
        i, j, w = weights(m.times, t)
        a, b = m.primvars[i], m.primvars[j]
        changes["primvars"] = MappingProxyType({n: _lerp_primvar(a[n], b[n], w) for n in a})
    return replace(prim, **changes)


def shutter(camera) -> tuple[float, float]:
    open_, close = (float(v) for v in camera.shutter)
    return open_, max(open_, close)


def knots(scene) -> tuple[float, ...]:
    """The scene's time knots: shutter open and close and every moving primitive's motion
    time strictly inside the shutter; between two knots every primitive moves linearly.
    A single knot (shutter open) when nothing moves or the shutter is closed."""
    open_, close = shutter(scene.camera)
    moving = [p for p in scene.primitives if is_moving(p)]
    if not moving or close <= open_:
        return (open_,)
    inside = {float(t) for p in moving for t in p.motion.times if open_ < t < close}
    return tuple(sorted({open_, close} | inside))
