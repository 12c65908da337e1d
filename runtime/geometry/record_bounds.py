"""Raster bounds of dice records and record subsets: what the schedulers (paper 4) plan with.

``raster_bounds(dice_list, camera, displacement_bound)`` -> ``(n, 4)`` float64 pixels
``(x0, x1, y0, y1)`` per record: the camera-space box of the record from the same
``split.record_lattice`` as ``split.bound_records`` (so the box contains the record's surface, displaced by
at most its displacement bound), projected through its 8 corners (a dice record lies wholly
in front of the eye plane, so the perspective image of the box is the box of the images of
its corners).  Raster y grows downwards, as in ``Camera.screen_to_raster``.

``take(dice_list, indices)`` is the device gather of a subset of records (a dicing region's),
keeping their order.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import warp as wp

from ..devices.warp_device import init
from .split import DiceList, View, make_view, record_lattice
from .surfaces import KERNEL_MODULE, PatchData, surface


@wp.func
def project(view: View, P: wp.vec3):
    x = P[0]
    y = P[1]
    if view.persp != 0:
        z = wp.max(P[2], view.eps)
        x = view.d * P[0] / z
        y = view.d * P[1] / z
    return wp.vec2(view.sx * x + view.ox, view.sy * y + view.oy)


@wp.kernel(module=KERNEL_MODULE)
def record_raster_bounds(pd: PatchData, view: View,
                         rec_patch: wp.array(dtype=wp.int32), rec_a0: wp.array(dtype=wp.float32),
                         rec_a1: wp.array(dtype=wp.float32), rec_b0: wp.array(dtype=wp.float32),
                         rec_b1: wp.array(dtype=wp.float32), disp: wp.array(dtype=wp.float32),
                         out: wp.array(dtype=wp.vec4)):
    r = wp.tid()
    i = rec_patch[r]
    a0 = rec_a0[r]
    b0 = rec_b0[r]
    ea = rec_a1[r] - a0
    eb = rec_b1[r] - b0
    lo, hi, _sa, _sb, _za, _zb = record_lattice(pd, view, i, a0, ea, b0, eb, disp[i])
    x0 = float(1.0e30)
    x1 = float(-1.0e30)
    y0 = float(1.0e30)
    y1 = float(-1.0e30)
    for c in range(8):
        X = lo[0]
        Y = lo[1]
        Z = lo[2]
        if c % 2 == 1:
            X = hi[0]
        if (c // 2) % 2 == 1:
            Y = hi[1]
        if c >= 4:
            Z = hi[2]
        q = project(view, wp.vec3(X, Y, Z))
        x0 = wp.min(x0, q[0])
        x1 = wp.max(x1, q[0])
        y0 = wp.min(y0, q[1])
        y1 = wp.max(y1, q[1])
    if view.lens_r > 0.0:   # depth of field: grown by the largest circle of confusion of the box
        za = wp.max(lo[2], view.eps)
        zb = wp.max(hi[2], view.eps)
        coc = view.lens_r * view.d * wp.max(wp.abs(1.0 / view.lens_zf - 1.0 / za),
                                            wp.abs(1.0 / view.lens_zf - 1.0 / zb))
        gx = coc * wp.abs(view.sx) + 1.0
        gy = coc * wp.abs(view.sy) + 1.0
        x0 = x0 - gx
        x1 = x1 + gx
        y0 = y0 - gy
        y1 = y1 + gy
    out[r] = wp.vec4(x0, x1, y0, y1)


def raster_bounds(dice_list: DiceList, camera, displacement_bound=None) -> np.ndarray:
    """``(n, 4)`` raster boxes ``x0, x1, y0, y1`` of the records (see the module docstring).

    Pre: ``dice_list`` came from ``split_and_bound`` (its ``patch_data`` is set)."""
    init()
    n = dice_list.count
    if n == 0:
        return np.zeros((0, 4))
    ps = dice_list.source
    disp = np.zeros(ps.n, np.float32) if displacement_bound is None else \
        np.asarray(displacement_bound, np.float32).reshape(ps.n)
    device = dice_list.device
    out = wp.empty(n, dtype=wp.vec4, device=device)
    view = make_view(camera, 0.0, getattr(dice_list, "lens", None))
    wp.launch(record_raster_bounds, dim=n, device=device,
              inputs=[dice_list.patch_data, view, dice_list.patch, dice_list.a0, dice_list.a1,
                      dice_list.b0, dice_list.b1, wp.array(disp, dtype=wp.float32, device=device), out])
    return out.numpy().astype(np.float64)


def take(dice_list: DiceList, indices) -> DiceList:
    """The records ``indices`` (ascending ints) of ``dice_list``, on its device."""
    init()
    idx = np.ascontiguousarray(np.asarray(indices, dtype=np.int64))
    host = {name: getattr(dice_list, name).numpy()[idx] for name in ("patch", "a0", "a1", "b0", "b1", "nu", "nv")}
    device = dice_list.device
    arrays = {name: wp.array(v, dtype=getattr(dice_list, name).dtype, device=device) for name, v in host.items()}
    return replace(dice_list, **arrays, stats=dict(dice_list.stats))
