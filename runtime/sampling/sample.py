"""Micropolygons to sample points: the two-pass sampler of paper 5.3, as Warp kernels.

Per batch of shaded grids (all on one device, all kernels parallel over micropolygons):

1. :data:`project_kernel` takes every vertex to region subpixel coordinates (camera ->
   raster with the perspective divide, times PixelSamples, minus the region origin).
2. :data:`count_kernel` bounds each *transparent* micropolygon with the scan-line bound of
   paper 5.3 (Fig. 6): for each subpixel row ``i`` the x-extent ``[L_i, R_i]`` of the
   micropolygon inside the strip ``y in [i, i+1]`` (its five edges -- outline and diagonal --
   clipped to the strip), giving ``floor(R_i) - floor(L_i) + 1`` candidate subpixels.  Opaque
   micropolygons (every vertex ``Oi >= 1``) and culled ones count 0: they write no records.
3. ``wp.utils.array_scan`` gives each micropolygon its first record slot.
4. :data:`write_kernel` (mode 0) walks the same candidates, places each subpixel's jittered
   sample (Cook 1986, :mod:`jitter`), tests it, and for a hit either writes a record
   (subpixel index, camera depth, the K packed channels, matte) or, for opaque micropolygons,
   does a 64-bit ``atomic_min`` of ``depth_bits << 32 | micropolygon id`` into the z-buffer.
   Mode 1, launched after mode 0, re-tests the opaque micropolygons and the one whose key won
   a subpixel writes its channels there (so the opaque colour buffer is exact and
   independent of thread order; the id breaks depth ties, deterministically).
5. :data:`compact_kernel` keeps the slots that got a hit (flag, scan, scatter).

Coverage test: the quad (v00, v10, v11, v01) is two triangles split on the diagonal
v00-v11, tested in that order (a sample taken by the first is not tested against the second,
so even a bow-tie quad yields one record per sample).  Edge functions are evaluated with the
edge's endpoints in a canonical order (lower y, then lower x, first) and float64 products of
float32 differences (exact, so FMA contraction cannot change them): the two micropolygons of
a shared edge compute bit-identical values of opposite sign.  A sample exactly on an edge
belongs to the triangle for which the edge, oriented with the interior on its left, points
up (or left when horizontal): a consistent top-left rule, so shared edges and vertices give
no gaps and no double hits.  Values are interpolated perspective-correctly over the hit
triangle (Gouraud) for ``smooth`` grids, or are the mean of the four vertices
(ShadingInterpolation "constant").  Depth is always interpolated; samples with depth
outside [near, far] are dropped.  Micropolygons with a vertex on or behind the eye plane
(w <= 0), or a NaN position, are culled whole (the splitter should have clipped them).
"""

from __future__ import annotations

import numpy as np

from runtime.devices.warp_device import init

from .jitter import KERNEL_MODULE, Region, jitter

wp = init()

INT64_MAX = wp.constant(wp.int64(0x7FFFFFFFFFFFFFFF))
FLAG_MATTE = wp.constant(1)
FLAG_ONE_SIDED = wp.constant(2)
FLAG_SMOOTH = wp.constant(4)
STATUS_CULLED = wp.constant(0)
STATUS_TRANSPARENT = wp.constant(1)
STATUS_OPAQUE = wp.constant(2)
_BIG = wp.constant(1.0e30)


@wp.struct
class Sampling:
    """Per-frame sampling constants: depth range, bound slack, projection kind."""

    near: wp.float32
    far: wp.float32
    eps: wp.float32          # slack added to scan-line bounds (subpixels), see count_rows
    perspective: wp.int32


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def project_kernel(P: wp.array(dtype=wp.vec3), to_raster: wp.mat44, xs: wp.float32,
                   ys: wp.float32, gx0: wp.float32, gy0: wp.float32,
                   rast: wp.array(dtype=wp.vec3)):
    """rast[i] = (x, y, w): GLOBAL subpixel coordinates and the homogeneous w (camera z in
    perspective, 1 in orthographic).  Sampling works in global coordinates (sample positions
    ``j + jitter``, edge functions, interpolation), so a micropolygon samples to the same
    bits in any framebuffer region (region-scheduled frames equal the whole frame); only the
    subpixel index written is region-local.  ``gx0``, ``gy0`` are kept as a shift (0).  ``to_raster`` is camera_to_raster transposed (column
    vectors)."""
    i = wp.tid()
    p = P[i]
    h = to_raster * wp.vec4(p[0], p[1], p[2], 1.0)
    w = h[3]
    if w > 0.0:
        rast[i] = wp.vec3(h[0] / w * xs - gx0, h[1] / w * ys - gy0, w)
    else:
        rast[i] = wp.vec3(0.0, 0.0, w)


@wp.func
def find_grid(mp_start: wp.array(dtype=wp.int32), ngrids: wp.int32, m: wp.int32) -> wp.int32:
    """Largest g with mp_start[g] <= m (binary search over the grids' first micropolygon)."""
    lo = wp.int32(0)
    hi = ngrids - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if mp_start[mid] <= m:
            lo = mid
        else:
            hi = mid - 1
    return lo


@wp.func
def corners(m: wp.int32, g: wp.int32, mp_start: wp.array(dtype=wp.int32),
            vstart: wp.array(dtype=wp.int32), nu: wp.array(dtype=wp.int32)) -> wp.vec4i:
    """Vertex indices (v00, v10, v01, v11) of micropolygon m of grid g."""
    local = m - mp_start[g]
    n = nu[g]
    c = local % (n - 1)
    r = local // (n - 1)
    v00 = vstart[g] + r * n + c
    return wp.vec4i(v00, v00 + 1, v00 + n, v00 + n + 1)


@wp.func
def depth_side_opacity(v: wp.vec4i, flags: wp.int32, zmin: wp.float32, zmax: wp.float32,
                       P: wp.array(dtype=wp.vec3), attr: wp.array2d(dtype=wp.float32),
                       Ng: wp.array(dtype=wp.vec3), sp: Sampling) -> wp.int32:
    """The status of a micropolygon whose corners project (see :func:`classify`): culled when
    its depth range [zmin, zmax] misses [near, far] or it faces away with Sides 1 (normal sum
    against the corner sum of ``P``), else opaque or transparent by its corners' Oi."""
    if zmax < sp.near or zmin > sp.far:
        return STATUS_CULLED
    if (flags & FLAG_ONE_SIDED) != 0:
        n = Ng[v[0]] + Ng[v[1]] + Ng[v[2]] + Ng[v[3]]
        if sp.perspective != 0:
            centre = P[v[0]] + P[v[1]] + P[v[2]] + P[v[3]]
            if wp.dot(n, centre) > 0.0:
                return STATUS_CULLED
        elif n[2] > 0.0:
            return STATUS_CULLED
    for k in range(4):
        for c in range(3):
            if attr[v[k], 3 + c] < 1.0:
                return STATUS_TRANSPARENT
    return STATUS_OPAQUE


@wp.func
def classify(v: wp.vec4i, flags: wp.int32, rast: wp.array(dtype=wp.vec3),
             P: wp.array(dtype=wp.vec3), attr: wp.array2d(dtype=wp.float32),
             Ng: wp.array(dtype=wp.vec3), sp: Sampling) -> wp.int32:
    """STATUS_CULLED (behind the eye, NaN, wholly outside [near, far], back-facing with
    Sides 1), STATUS_OPAQUE (every vertex Oi >= 1) or STATUS_TRANSPARENT."""
    zmin = float(_BIG)
    zmax = -float(_BIG)
    for k in range(4):
        q = rast[v[k]]
        if not (q[2] > 0.0) or q[0] != q[0] or q[1] != q[1]:
            return STATUS_CULLED
        z = P[v[k]][2]
        zmin = wp.min(zmin, z)
        zmax = wp.max(zmax, z)
    return depth_side_opacity(v, flags, zmin, zmax, P, attr, Ng, sp)


@wp.func
def clip_edge(a: wp.vec3, b: wp.vec3, ylo: wp.float32, yhi: wp.float32,
              span: wp.vec2) -> wp.vec2:
    """Grow span (L, R) by the x-extent of segment a-b inside the strip ylo <= y <= yhi."""
    y0 = wp.min(a[1], b[1])
    y1 = wp.max(a[1], b[1])
    if y1 < ylo or y0 > yhi:
        return span
    if a[1] == b[1]:
        return wp.vec2(wp.min(span[0], wp.min(a[0], b[0])), wp.max(span[1], wp.max(a[0], b[0])))
    inv = 1.0 / (b[1] - a[1])
    t0 = wp.clamp((wp.max(ylo, y0) - a[1]) * inv, 0.0, 1.0)
    t1 = wp.clamp((wp.min(yhi, y1) - a[1]) * inv, 0.0, 1.0)
    xa = a[0] + (b[0] - a[0]) * t0
    xb = a[0] + (b[0] - a[0]) * t1
    return wp.vec2(wp.min(span[0], wp.min(xa, xb)), wp.max(span[1], wp.max(xa, xb)))


@wp.func
def row_span(q00: wp.vec3, q10: wp.vec3, q01: wp.vec3, q11: wp.vec3, row: wp.int32,
             eps: wp.float32, x0: wp.int32, width: wp.int32) -> wp.vec2i:
    """Candidate global columns [j0, j1] of global subpixel row ``row`` (paper 5.3: L_i, R_i
    over the strip between scan lines i and i+1, widened by eps), clipped to the region's
    columns [x0, x0 + width); j0 > j1 if none."""
    ylo = float(row) - eps
    yhi = float(row) + 1.0 + eps
    span = wp.vec2(float(_BIG), -float(_BIG))
    span = clip_edge(q00, q10, ylo, yhi, span)
    span = clip_edge(q10, q11, ylo, yhi, span)
    span = clip_edge(q11, q01, ylo, yhi, span)
    span = clip_edge(q01, q00, ylo, yhi, span)
    span = clip_edge(q00, q11, ylo, yhi, span)
    if span[0] > span[1]:
        return wp.vec2i(1, 0)
    lo = wp.clamp(span[0] - eps, float(x0 - 1), float(x0 + width))
    hi = wp.clamp(span[1] + eps, float(x0 - 1), float(x0 + width))
    return wp.vec2i(wp.max(int(wp.floor(lo)), x0), wp.min(int(wp.floor(hi)), x0 + width - 1))


@wp.func
def row_range(q00: wp.vec3, q10: wp.vec3, q01: wp.vec3, q11: wp.vec3, eps: wp.float32,
              y0: wp.int32, height: wp.int32) -> wp.vec2i:
    """Global subpixel rows [i0, i1] the micropolygon's y-extent can reach, clipped to the
    region's rows [y0, y0 + height)."""
    ymin = wp.min(wp.min(q00[1], q10[1]), wp.min(q01[1], q11[1])) - eps
    ymax = wp.max(wp.max(q00[1], q10[1]), wp.max(q01[1], q11[1])) + eps
    ymin = wp.clamp(ymin, float(y0 - 1), float(y0 + height))
    ymax = wp.clamp(ymax, float(y0 - 1), float(y0 + height))
    return wp.vec2i(wp.max(int(wp.floor(ymin)), y0), wp.min(int(wp.floor(ymax)), y0 + height - 1))


@wp.func
def edge_fn(a: wp.vec3, b: wp.vec3, px: wp.float32, py: wp.float32) -> wp.float64:
    """Twice the signed area of (a, b, p), computed from the canonically ordered endpoints so
    that (a, b) and (b, a) give exactly opposite values (float64 products are exact)."""
    swap = b[1] < a[1] or (b[1] == a[1] and b[0] < a[0])
    lo = a
    hi = b
    if swap:
        lo = b
        hi = a
    dx = wp.float64(hi[0] - lo[0])
    dy = wp.float64(hi[1] - lo[1])
    e = dx * wp.float64(py - lo[1]) - dy * wp.float64(px - lo[0])
    if swap:
        return -e
    return e


@wp.func
def inside_edge(w: wp.float64, a: wp.vec3, b: wp.vec3, orient: wp.float64) -> bool:
    """Edge test with the top-left tie rule; ``w`` is already multiplied by ``orient``."""
    if w > wp.float64(0.0):
        return True
    if w < wp.float64(0.0):
        return False
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    if orient < wp.float64(0.0):
        dx = -dx
        dy = -dy
    return dy > 0.0 or (dy == 0.0 and dx < 0.0)


@wp.func
def triangle_hit(a: wp.vec3, b: wp.vec3, c: wp.vec3, px: wp.float32, py: wp.float32) -> wp.vec4:
    """(hit, ba, bb, bc): hit = 1 if (px, py) is covered, with screen barycentrics."""
    orient = edge_fn(a, b, c[0], c[1])
    if orient == wp.float64(0.0):
        return wp.vec4(0.0)
    s = wp.float64(1.0)
    if orient < wp.float64(0.0):
        s = wp.float64(-1.0)
    wc = edge_fn(a, b, px, py) * s
    wa = edge_fn(b, c, px, py) * s
    wb = edge_fn(c, a, px, py) * s
    if not (inside_edge(wc, a, b, s) and inside_edge(wa, b, c, s) and inside_edge(wb, c, a, s)):
        return wp.vec4(0.0)
    total = wa + wb + wc
    return wp.vec4(1.0, wp.float32(wa / total), wp.float32(wb / total), wp.float32(wc / total))


@wp.func
def count_rows(q00: wp.vec3, q10: wp.vec3, q01: wp.vec3, q11: wp.vec3, eps: wp.float32,
               region: Region) -> wp.int32:
    rows = row_range(q00, q10, q01, q11, eps, region.gy0, region.height)
    total = int(0)
    for i in range(rows[0], rows[1] + 1):
        cols = row_span(q00, q10, q01, q11, i, eps, region.gx0, region.width)
        if cols[0] <= cols[1]:
            total += cols[1] - cols[0] + 1
    return total


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def count_kernel(rast: wp.array(dtype=wp.vec3), P: wp.array(dtype=wp.vec3),
                 attr: wp.array2d(dtype=wp.float32), Ng: wp.array(dtype=wp.vec3),
                 mp_start: wp.array(dtype=wp.int32), vstart: wp.array(dtype=wp.int32),
                 nu: wp.array(dtype=wp.int32), flags: wp.array(dtype=wp.int32),
                 ngrids: wp.int32, region: Region, sp: Sampling,
                 counts: wp.array(dtype=wp.int32)):
    m = wp.tid()
    g = find_grid(mp_start, ngrids, m)
    v = corners(m, g, mp_start, vstart, nu)
    if classify(v, flags[g], rast, P, attr, Ng, sp) != STATUS_TRANSPARENT:
        counts[m] = 0
        return
    counts[m] = count_rows(rast[v[0]], rast[v[1]], rast[v[2]], rast[v[3]], sp.eps, region)


@wp.func
def shade_value(attr: wp.array2d(dtype=wp.float32), k: wp.int32, v: wp.vec4i, t0: wp.int32,
                t1: wp.int32, t2: wp.int32, w: wp.vec3, smooth: wp.int32) -> wp.float32:
    """Channel k at the sample: Gouraud over triangle (t0, t1, t2) with weights w, or the mean
    of the 4 vertices (constant shading)."""
    if smooth != 0:
        a0 = attr[t0, k]     # a0 + w1 (a1 - a0) + ...: constants stay exactly constant
        return a0 + w[1] * (attr[t1, k] - a0) + w[2] * (attr[t2, k] - a0)
    return 0.25 * (attr[v[0], k] + attr[v[1], k] + attr[v[2], k] + attr[v[3], k])


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def write_kernel(rast: wp.array(dtype=wp.vec3), P: wp.array(dtype=wp.vec3),
                 attr: wp.array2d(dtype=wp.float32), Ng: wp.array(dtype=wp.vec3),
                 mp_start: wp.array(dtype=wp.int32), vstart: wp.array(dtype=wp.int32),
                 nu: wp.array(dtype=wp.int32), flags: wp.array(dtype=wp.int32),
                 ngrids: wp.int32, region: Region, sp: Sampling, mode: wp.int32,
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
    status = classify(v, fl, rast, P, attr, Ng, sp)
    if status == STATUS_CULLED or (mode == 1 and status != STATUS_OPAQUE):
        return
    matte = fl & FLAG_MATTE
    smooth = fl & FLAG_SMOOTH
    kcount = attr.shape[1]
    q00 = rast[v[0]]
    q10 = rast[v[1]]
    q01 = rast[v[2]]
    q11 = rast[v[3]]
    base = int(0)
    room = int(0)
    if status == STATUS_TRANSPARENT:
        base = offsets[m]
        room = counts[m]
    written = int(0)
    key_id = grid_ids[g] + wp.int64(m - mp_start[g])
    rows = row_range(q00, q10, q01, q11, sp.eps, region.gy0, region.height)
    for i in range(rows[0], rows[1] + 1):
        cols = row_span(q00, q10, q01, q11, i, sp.eps, region.gx0, region.width)
        for j in range(cols[0], cols[1] + 1):
            jit = jitter(j, i, region.seed)
            px = float(j) + jit[0]
            py = float(i) + jit[1]
            # triangle A = (v00, v10, v11), then B = (v00, v11, v01)
            t1 = v[1]
            t2 = v[3]
            hit = triangle_hit(q00, q10, q11, px, py)
            if hit[0] == 0.0:
                t1 = v[3]
                t2 = v[2]
                hit = triangle_hit(q00, q11, q01, px, py)
            if hit[0] == 0.0:
                continue
            # perspective-correct weights: screen barycentrics over w, renormalised
            w = wp.vec3(hit[1] / rast[v[0]][2], hit[2] / rast[t1][2], hit[3] / rast[t2][2])
            w = w / (w[0] + w[1] + w[2])
            z0 = P[v[0]][2]
            z = z0 + w[1] * (P[t1][2] - z0) + w[2] * (P[t2][2] - z0)
            if z < sp.near or z > sp.far:
                continue
            sub = (i - region.gy0) * region.width + (j - region.gx0)
            if status == STATUS_TRANSPARENT:
                if written < room:
                    slot = base + written
                    rec_sub[slot] = sub
                    rec_z[slot] = z
                    rec_matte[slot] = matte
                    for k in range(kcount):
                        rec_attr[slot, k] = shade_value(attr, k, v, v[0], t1, t2, w, smooth)
                    written += 1
                else:           # the count pass was not conservative: must never happen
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


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def valid_kernel(rec_sub: wp.array(dtype=wp.int32), flags: wp.array(dtype=wp.int32)):
    i = wp.tid()
    flags[i] = wp.where(rec_sub[i] >= 0, 1, 0)


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def compact_kernel(pos: wp.array(dtype=wp.int32), src_sub: wp.array(dtype=wp.int32),
                   src_z: wp.array(dtype=wp.float32), src_attr: wp.array2d(dtype=wp.float32),
                   src_matte: wp.array(dtype=wp.int32), dst_base: wp.int32,
                   dst_sub: wp.array(dtype=wp.int32), dst_z: wp.array(dtype=wp.float32),
                   dst_attr: wp.array2d(dtype=wp.float32), dst_matte: wp.array(dtype=wp.int32)):
    i = wp.tid()
    if src_sub[i] < 0:
        return
    d = dst_base + pos[i]
    dst_sub[d] = src_sub[i]
    dst_z[d] = src_z[i]
    dst_matte[d] = src_matte[i]
    for k in range(src_attr.shape[1]):
        dst_attr[d, k] = src_attr[i, k]


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def pack_vec3_kernel(src: wp.array(dtype=wp.vec3), col: wp.int32,
                     dst: wp.array2d(dtype=wp.float32)):
    i = wp.tid()
    v = src[i]
    dst[i, col] = v[0]
    dst[i, col + 1] = v[1]
    dst[i, col + 2] = v[2]


@wp.kernel(enable_backward=False, module=KERNEL_MODULE)
def pack_float_kernel(src: wp.array(dtype=wp.float32), col: wp.int32,
                      dst: wp.array2d(dtype=wp.float32)):
    i = wp.tid()
    dst[i, col] = src[i]


def region_struct(width: int, height: int, gx0: int, gy0: int, xs: int, ys: int,
                  seed: int) -> Region:
    r = Region()
    r.width, r.height, r.gx0, r.gy0, r.xs, r.ys, r.seed = width, height, gx0, gy0, xs, ys, seed
    return r


def sampling_struct(near: float, far: float, eps: float, perspective: bool) -> Sampling:
    s = Sampling()
    s.near, s.far, s.eps, s.perspective = near, far, eps, int(perspective)
    return s


def grid_flags(matte: np.ndarray, sides: np.ndarray, smooth: np.ndarray) -> np.ndarray:
    """Per-grid bit flags of the kernels (FLAG_MATTE | FLAG_ONE_SIDED | FLAG_SMOOTH)."""
    return ((matte != 0).astype(np.int32) * 1 + (sides == 1).astype(np.int32) * 2
            + (smooth != 0).astype(np.int32) * 4).astype(np.int32)
