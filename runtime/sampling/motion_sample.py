"""Stochastic sampling in (x, y, t, lens u, lens v): the moving / defocused sampler.

Micropolygons carry their vertices' camera positions at every time knot of the frame
(``Pm``, knot-major: ``Pm[m * n + i]``); every subpixel has one value ``(t, lu, lv)`` of the
prototype pattern (:mod:`runtime.motion.pattern`; ``slot[sub]`` indexes ``values``).

* per micropolygon and per value k of the table: the four corners at time t_k (linear
  between knots), sheared for lens position ``L = R (lu_k, lv_k)``: ``x += L.x (z / zf - 1)``
  (the point seen through lens point L focused at zf lands where the pinhole sees the
  sheared point; thin lens, R = focallength / (2 fstop)), projected; every subpixel of
  value k inside their box (plus eps) is tested with the two-triangle test of
  :mod:`runtime.sampling.sample` (same top-left rule, same perspective-correct
  interpolation of depth and channels).  The count pass counts the same candidates, so it
  is exact-conservative.  The union of these boxes over k is the swept, defocused bound
  the schedulers use (:func:`runtime.motion.render.swept_extents`);
* ``only`` >= 0 restricts writes to the subpixels of that value (the accumulate method).

Transparent hits become records (slots from the count pass), opaque ones go
through the 64-bit z-buffer keys in two modes exactly as the static sampler.  Culling: a
corner behind the eye at any knot, NaN, or all knots outside [near, far]; one-sided culling
uses the shutter-open position.  A separate Warp module (``renderants_motion``), so static
frames never build it.
"""

from __future__ import annotations

from runtime.devices.warp_device import init

from .jitter import Region, jitter
from .sample import (FLAG_MATTE, FLAG_SMOOTH, STATUS_CULLED, STATUS_OPAQUE,
                     STATUS_TRANSPARENT, Sampling, corners, depth_side_opacity, find_grid, shade_value,
                     triangle_hit)

wp = init()

MOTION_MODULE = "renderants_motion"
_BIG = wp.constant(1.0e30)


@wp.struct
class Lens:
    """Thin lens: ``radius`` (camera units, 0: pinhole), ``zf`` focal distance; ``knots``
    the number of time knots."""

    radius: wp.float32
    zf: wp.float32
    knots: wp.int32


@wp.func
def project(to_raster: wp.mat44, p: wp.vec3, xs: wp.float32, ys: wp.float32) -> wp.vec3:
    h = to_raster * wp.vec4(p[0], p[1], p[2], 1.0)
    w = h[3]
    if w > 0.0:
        return wp.vec3(h[0] / w * xs, h[1] / w * ys, w)
    return wp.vec3(0.0, 0.0, w)


@wp.func
def position(Pm: wp.array(dtype=wp.vec3), n: wp.int32, knot_t: wp.array(dtype=wp.float32),
             lens: Lens, i: wp.int32, t: wp.float32) -> wp.vec3:
    """Vertex i at time t (piecewise linear over the knots, held outside)."""
    if lens.knots == 1 or t <= knot_t[0]:
        return Pm[i]
    last = lens.knots - 1
    if t >= knot_t[last]:
        return Pm[last * n + i]
    k = int(0)
    while k < last - 1 and t >= knot_t[k + 1]:
        k += 1
    w = (t - knot_t[k]) / (knot_t[k + 1] - knot_t[k])
    a = Pm[k * n + i]
    b = Pm[(k + 1) * n + i]
    return a + w * (b - a)


@wp.func
def shear(p: wp.vec3, lx: wp.float32, ly: wp.float32, lens: Lens) -> wp.vec3:
    if lens.radius == 0.0:
        return p
    s = p[2] / lens.zf - 1.0
    return wp.vec3(p[0] + lx * s, p[1] + ly * s, p[2])


@wp.func
def classify_moving(v: wp.vec4i, flags: wp.int32, Pm: wp.array(dtype=wp.vec3), n: wp.int32,
                    to_raster: wp.mat44, attr: wp.array2d(dtype=wp.float32),
                    Ng: wp.array(dtype=wp.vec3), sp: Sampling, lens: Lens) -> wp.int32:
    zmin = float(_BIG)
    zmax = -float(_BIG)
    for m in range(lens.knots):
        for k in range(4):
            p = Pm[m * n + v[k]]
            q = project(to_raster, p, 1.0, 1.0)
            if not (q[2] > 0.0) or q[0] != q[0] or q[1] != q[1]:
                return STATUS_CULLED
            zmin = wp.min(zmin, p[2])
            zmax = wp.max(zmax, p[2])
    # facing and opacity at shutter open (the first knot's positions, Pm[0:n])
    return depth_side_opacity(v, flags, zmin, zmax, Pm, attr, Ng, sp)


@wp.func
def value_box(q00: wp.vec3, q10: wp.vec3, q01: wp.vec3, q11: wp.vec3, eps: wp.float32,
              region: Region) -> wp.vec4i:
    """Global subpixel columns/rows (j0, j1, i0, i1) of the box of four projected corners
    (one value's position), widened by eps and clipped to the region."""
    x0 = wp.min(wp.min(q00[0], q10[0]), wp.min(q01[0], q11[0])) - eps
    x1 = wp.max(wp.max(q00[0], q10[0]), wp.max(q01[0], q11[0])) + eps
    y0 = wp.min(wp.min(q00[1], q10[1]), wp.min(q01[1], q11[1])) - eps
    y1 = wp.max(wp.max(q00[1], q10[1]), wp.max(q01[1], q11[1])) + eps
    x0 = wp.clamp(x0, float(region.gx0 - 1), float(region.gx0 + region.width))
    x1 = wp.clamp(x1, float(region.gx0 - 1), float(region.gx0 + region.width))
    y0 = wp.clamp(y0, float(region.gy0 - 1), float(region.gy0 + region.height))
    y1 = wp.clamp(y1, float(region.gy0 - 1), float(region.gy0 + region.height))
    return wp.vec4i(wp.max(int(wp.floor(x0)), region.gx0),
                    wp.min(int(wp.floor(x1)), region.gx0 + region.width - 1),
                    wp.max(int(wp.floor(y0)), region.gy0),
                    wp.min(int(wp.floor(y1)), region.gy0 + region.height - 1))


@wp.func
def corner_at(Pm: wp.array(dtype=wp.vec3), n: wp.int32, knot_t: wp.array(dtype=wp.float32),
              lens: Lens, i: wp.int32, val: wp.vec3) -> wp.vec3:
    """Vertex i at the value's time, sheared for its lens position."""
    return shear(position(Pm, n, knot_t, lens, i, val[0]), val[1] * lens.radius,
                 val[2] * lens.radius, lens)


@wp.kernel(enable_backward=False, module=MOTION_MODULE)
def motion_count_kernel(Pm: wp.array(dtype=wp.vec3), n: wp.int32, knot_t: wp.array(dtype=wp.float32),
                        to_raster: wp.mat44, attr: wp.array2d(dtype=wp.float32),
                        Ng: wp.array(dtype=wp.vec3), mp_start: wp.array(dtype=wp.int32),
                        vstart: wp.array(dtype=wp.int32), nu: wp.array(dtype=wp.int32),
                        flags: wp.array(dtype=wp.int32), ngrids: wp.int32, region: Region,
                        sp: Sampling, lens: Lens, slot: wp.array(dtype=wp.int32),
                        values: wp.array(dtype=wp.vec3), only: wp.int32,
                        counts: wp.array(dtype=wp.int32)):
    m = wp.tid()
    g = find_grid(mp_start, ngrids, m)
    v = corners(m, g, mp_start, vstart, nu)
    if classify_moving(v, flags[g], Pm, n, to_raster, attr, Ng, sp, lens) != STATUS_TRANSPARENT:
        counts[m] = 0
        return
    xs = float(region.xs)
    ys = float(region.ys)
    total = int(0)
    for s in range(values.shape[0]):
        if only >= 0 and s != only:
            continue
        val = values[s]
        q00 = project(to_raster, corner_at(Pm, n, knot_t, lens, v[0], val), xs, ys)
        q10 = project(to_raster, corner_at(Pm, n, knot_t, lens, v[1], val), xs, ys)
        q01 = project(to_raster, corner_at(Pm, n, knot_t, lens, v[2], val), xs, ys)
        q11 = project(to_raster, corner_at(Pm, n, knot_t, lens, v[3], val), xs, ys)
        b = value_box(q00, q10, q01, q11, sp.eps, region)
        for i in range(b[2], b[3] + 1):
            for j in range(b[0], b[1] + 1):
                if slot[(i - region.gy0) * region.width + (j - region.gx0)] == s:
                    total += 1
    counts[m] = total


@wp.kernel(enable_backward=False, module=MOTION_MODULE)
def motion_write_kernel(Pm: wp.array(dtype=wp.vec3), n: wp.int32, knot_t: wp.array(dtype=wp.float32),
                        to_raster: wp.mat44, attr: wp.array2d(dtype=wp.float32),
                        Ng: wp.array(dtype=wp.vec3), mp_start: wp.array(dtype=wp.int32),
                        vstart: wp.array(dtype=wp.int32), nu: wp.array(dtype=wp.int32),
                        flags: wp.array(dtype=wp.int32), ngrids: wp.int32, region: Region,
                        sp: Sampling, lens: Lens, slot: wp.array(dtype=wp.int32),
                        values: wp.array(dtype=wp.vec3), only: wp.int32, mode: wp.int32,
                        grid_ids: wp.array(dtype=wp.int64), offsets: wp.array(dtype=wp.int32),
                        counts: wp.array(dtype=wp.int32),
                        rec_sub: wp.array(dtype=wp.int32), rec_z: wp.array(dtype=wp.float32),
                        rec_attr: wp.array2d(dtype=wp.float32), rec_matte: wp.array(dtype=wp.int32),
                        zbuf: wp.array(dtype=wp.int64), opaque_attr: wp.array2d(dtype=wp.float32),
                        opaque_z: wp.array(dtype=wp.float32), opaque_matte: wp.array(dtype=wp.int32),
                        overflow: wp.array(dtype=wp.int32)):
    m = wp.tid()
    g = find_grid(mp_start, ngrids, m)
    v = corners(m, g, mp_start, vstart, nu)
    fl = flags[g]
    status = classify_moving(v, fl, Pm, n, to_raster, attr, Ng, sp, lens)
    if status == STATUS_CULLED or (mode == 1 and status != STATUS_OPAQUE):
        return
    matte = fl & FLAG_MATTE
    smooth = fl & FLAG_SMOOTH
    kcount = attr.shape[1]
    xs = float(region.xs)
    ys = float(region.ys)
    base = int(0)
    room = int(0)
    if status == STATUS_TRANSPARENT:
        base = offsets[m]
        room = counts[m]
    written = int(0)
    key_id = grid_ids[g] + wp.int64(m - mp_start[g])
    for s in range(values.shape[0]):
        if only >= 0 and s != only:
            continue
        val = values[s]
        p00 = corner_at(Pm, n, knot_t, lens, v[0], val)
        p10 = corner_at(Pm, n, knot_t, lens, v[1], val)
        p01 = corner_at(Pm, n, knot_t, lens, v[2], val)
        p11 = corner_at(Pm, n, knot_t, lens, v[3], val)
        q00 = project(to_raster, p00, xs, ys)
        q10 = project(to_raster, p10, xs, ys)
        q01 = project(to_raster, p01, xs, ys)
        q11 = project(to_raster, p11, xs, ys)
        b = value_box(q00, q10, q01, q11, sp.eps, region)
        for i in range(b[2], b[3] + 1):
            for j in range(b[0], b[1] + 1):
                sub = (i - region.gy0) * region.width + (j - region.gx0)
                if slot[sub] != s:
                    continue
                jit = jitter(j, i, region.seed)
                px = float(j) + jit[0]
                py = float(i) + jit[1]
                t1 = v[1]
                t2 = v[3]
                w1 = q10[2]
                w2 = q11[2]
                z1 = p10[2]
                z2 = p11[2]
                hit = triangle_hit(q00, q10, q11, px, py)
                if hit[0] == 0.0:
                    t1 = v[3]
                    t2 = v[2]
                    w1 = q11[2]
                    w2 = q01[2]
                    z1 = p11[2]
                    z2 = p01[2]
                    hit = triangle_hit(q00, q11, q01, px, py)
                if hit[0] == 0.0:
                    continue
                w = wp.vec3(hit[1] / q00[2], hit[2] / w1, hit[3] / w2)
                w = w / (w[0] + w[1] + w[2])
                z0 = p00[2]
                z = z0 + w[1] * (z1 - z0) + w[2] * (z2 - z0)
                if z < sp.near or z > sp.far:
                    continue
                if status == STATUS_TRANSPARENT:
                    if written < room:
                        rs = base + written
                        rec_sub[rs] = sub
                        rec_z[rs] = z
                        rec_matte[rs] = matte
                        for k in range(kcount):
                            rec_attr[rs, k] = shade_value(attr, k, v, v[0], t1, t2, w, smooth)
                        written += 1
                    else:
                        wp.atomic_add(overflow, 0, 1)
                else:
                    key = (wp.int64(wp.cast(z, wp.int32)) << wp.int64(32)) | key_id
                    if mode == 0:
                        wp.atomic_min(zbuf, sub, key)
                    elif zbuf[sub] == key:
                        opaque_z[sub] = z
                        opaque_matte[sub] = matte
                        for k in range(kcount):
                            opaque_attr[sub, k] = shade_value(attr, k, v, v[0], t1, t2, w, smooth)
    for k in range(written, room):
        rec_sub[base + k] = -1


def lens_struct(radius: float, zf: float, knots: int) -> Lens:
    s = Lens()
    s.radius, s.zf, s.knots = float(radius), float(zf), int(knots)
    return s
