"""The float32 LLVM shadeop library: math, geometry, matrices, colour, splines, filterstep.

A transcription of the Warp library (:mod:`rslc.backends.warp.library`, itself the formulas and
operation orders of the reference modules ``mathops``, ``geometry``, ``color``, ``splines``),
written in :mod:`.values`' embedded language, so every function emits LLVM IR.  Branches of the
Warp functions are selects here (both arms are computed; none has side effects).  Matrices
are lists of 16 ``F``, row-major (row vectors: ``p' = p * M``, translation in row 3).
Noise lives in :mod:`.noiselib`.
"""

from __future__ import annotations

import math

from ..reference import color as ref_color
from ..reference import mathops as ref_math
from .values import (F, V3, fabs, floor, fl, fmax, fmin, irfunc, isfinite, pow_, sqrt, trunc, v3,
                     where)

FILTERS = ref_math.FILTERSTEP_FILTERS
COLOR_SPACES = ref_color.SPACES
NAN = float("nan")
SQRT2 = math.sqrt(2.0)
ERF_SQRT2 = math.erf(math.sqrt(2.0))
TWO_OVER_SQRT_PI = 2.0 / math.sqrt(math.pi)


# ---------------------------------------------------------------------------------- math

def rsl_min(a, b):
    a, b = fl(a), fl(b)
    return where((a != a) | (b != b), NAN, fmin(a, b))


def rsl_max(a, b):
    a, b = fl(a), fl(b)
    return where((a != a) | (b != b), NAN, fmax(a, b))


def rsl_clamp(a, lo, hi):
    return rsl_min(rsl_max(a, lo), hi)


def rsl_min3(a: V3, b: V3) -> V3:
    return v3(*(rsl_min(p, q) for p, q in zip(a, b)))


def rsl_max3(a: V3, b: V3) -> V3:
    return v3(*(rsl_max(p, q) for p, q in zip(a, b)))


def rsl_clamp3(a, lo, hi):
    return rsl_min3(rsl_max3(a, lo), hi)


def wp_clamp(x, lo, hi):
    """Warp's clamp: max(lo, min(x, hi)) by comparisons."""
    return fmax(fmin(x, hi), lo)


def rsl_asin(x):
    from .values import asin
    return where(fabs(x) > 1.0, NAN, asin(x))


def rsl_acos(x):
    from .values import acos
    return where(fabs(x) > 1.0, NAN, acos(x))


def rsl_mod(a, b):
    return a - b * floor(a / b)


def rsl_sign(x):
    return where(x > 0.0, 1.0, 0.0) - where(x < 0.0, 1.0, 0.0)


def rsl_round(x):
    t = trunc(x)
    return where(fabs(x - t) >= 0.5, t + where(x < 0.0, -1.0, 1.0), t)


def rsl_step(edge, value):
    return where(fl(value) < edge, 0.0, 1.0)


def rsl_smoothstep(lo, hi, v):
    t = (v - lo) / (hi - lo)
    ramp = t * t * (3.0 - 2.0 * t)
    return where(v < lo, 0.0, where(v >= hi, 1.0, ramp))


@irfunc("f", "f")
def rsl_erf(z):
    z2 = z * z
    term = z
    total = z
    for n in range(1, 16):
        term = term * (-z2) / float(n)
        total = total + term / float(2 * n + 1)
    return total * TWO_OVER_SQRT_PI


def cr_cdf(x):
    a = fmin(fabs(x), 2.0)
    inner = ((0.375 * a - 5.0 / 6.0) * a * a + 1.0) * a
    outer = (((-0.125 * a + 5.0 / 6.0) * a - 2.0) * a + 2.0) * a - 1.0 / 6.0
    h = where(a < 1.0, inner, where(a < 2.0, outer, 0.5))
    return 0.5 + rsl_sign(x) * h


def rsl_filterstep(edge, s, w, width, kind: int):
    """reference ``mathops.filterstep``; ``kind`` (a Python int) indexes FILTERS."""
    fw = fabs(w * width)
    x = (s - edge) / where(fw > 0.0, fw, 1.0)
    if kind == 0:
        r = wp_clamp(x + 0.5, 0.0, 1.0)
    elif kind == 1:
        xc = wp_clamp(x, -1.0, 1.0)
        r = where(xc <= 0.0, 0.5 * (1.0 + xc) * (1.0 + xc), 1.0 - 0.5 * (1.0 - xc) * (1.0 - xc))
    elif kind == 2:
        r = cr_cdf(x)
    else:
        xc = wp_clamp(x, -1.0, 1.0)
        r = wp_clamp(0.5 + 0.5 * rsl_erf(SQRT2 * xc) / ERF_SQRT2, 0.0, 1.0)
    return where(fw > 0.0, r, rsl_step(edge, s))


def rsl_filterstep2(edge, s1, s2, width, kind: int):
    return rsl_filterstep(edge, 0.5 * (s1 + s2), fabs(s2 - s1), width, kind)


# ---------------------------------------------------------------------------------- components

def pick(items: list, k: F):
    """items[k] for a float index k already clamped to 0..len-1 (NaN: item 0)."""
    out = items[0]
    for j in range(1, len(items)):
        out = where(k == float(j), items[j], out)
    return out


def rsl_vget(v: V3, index):
    return pick(list(v), wp_clamp(floor(index), 0.0, 2.0))


def rsl_vset(v: V3, index, x):
    k = floor(index)
    return v3(*(where(k == float(j), x, v[j]) for j in range(3)))


def rsl_mget(m, row, col):
    r = wp_clamp(floor(row), 0.0, 3.0)
    c = wp_clamp(floor(col), 0.0, 3.0)
    return pick(m, r * 4.0 + c)


def rsl_comp(v, index):
    return pick(list(v), wp_clamp(trunc(index), 0.0, 2.0))


def rsl_mcomp(m, row, col):
    r = wp_clamp(trunc(row), 0.0, 3.0)
    c = wp_clamp(trunc(col), 0.0, 3.0)
    return pick(m, r * 4.0 + c)


def rsl_meq(a, b):
    same = a[0] == b[0]
    for k in range(1, 16):
        same = same & (a[k] == b[k])
    return same


# ---------------------------------------------------------------------------------- geometry

def rsl_dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def rsl_cross(a, b):
    return v3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def rsl_length(v):
    return sqrt(rsl_dot(v, v))


def rsl_normalize(v):
    n = rsl_length(v)
    scaled = v3(v[0] / n, v[1] / n, v[2] / n)
    return where(n > 0.0, scaled, where(n != n, V3(NAN), V3(0.0)))


def rsl_distance(p, q):
    return rsl_length(p - q)


def rsl_faceforward(n, i, nref):
    return where(rsl_dot(i, nref) > 0.0, -n, n)


def rsl_reflect(i, n):
    return i - (2.0 * rsl_dot(i, n)) * n


def rsl_refract(i, n, eta):
    c = rsl_dot(i, n)
    k = 1.0 - eta * eta * (1.0 - c * c)
    out = eta * i - (eta * c + sqrt(fmax(k, 0.0))) * n
    return where(k < 0.0, V3(0.0), out)


@irfunc("vvf", "ff")
def rsl_fresnel(i, n, eta):
    ci = fabs(rsl_dot(rsl_normalize(i), rsl_normalize(n)))
    k = 1.0 - eta * eta * (1.0 - ci * ci)
    ct = sqrt(fmax(k, 0.0))
    rs = (eta * ci - ct) / (eta * ci + ct)
    rp = (ci - eta * ct) / (ci + eta * ct)
    kr = where(k < 0.0, 1.0, 0.5 * (rs * rs + rp * rp))
    return kr, 1.0 - kr


def rsl_ptlined(p0, p1, q):
    d = p1 - p0
    dd = rsl_dot(d, d)
    t = where(dd > 0.0, rsl_clamp(rsl_dot(q - p0, d) / dd, 0.0, 1.0), 0.0)
    return rsl_length(q - (p0 + t * d))


@irfunc("vfv", "v")
def rodrigues(v, angle, axis):
    from .values import cos, sin
    k = rsl_normalize(axis)
    c = cos(angle)
    s = sin(angle)
    kv = rsl_dot(k, v)
    out = v * c + rsl_cross(k, v) * s + k * (kv * (1.0 - c))
    return where(rsl_length(axis) > 0.0, out, v)


def rsl_rotate(q, angle, p0, p1):
    return p0 + rodrigues(q - p0, angle, p1 - p0)


def rsl_rotate_vector(v, angle, p0, p1):
    return rodrigues(v, angle, p1 - p0)


def rsl_specularbrdf(l, n, v, roughness):
    h = rsl_normalize(l + v)
    k = pow_(rsl_max(0.0, rsl_dot(n, h)), 1.0 / roughness)
    return V3(k)


def rsl_depth(p, near, far):
    return (p[2] - near) / (far - near)


# ---------------------------------------------------------------------------------- matrices

def _m(m, r, c):
    return m[r * 4 + c]


def _minors(m):
    s = [_m(m, 0, 0) * _m(m, 1, 1) - _m(m, 1, 0) * _m(m, 0, 1),
         _m(m, 0, 0) * _m(m, 1, 2) - _m(m, 1, 0) * _m(m, 0, 2),
         _m(m, 0, 0) * _m(m, 1, 3) - _m(m, 1, 0) * _m(m, 0, 3),
         _m(m, 0, 1) * _m(m, 1, 2) - _m(m, 1, 1) * _m(m, 0, 2),
         _m(m, 0, 1) * _m(m, 1, 3) - _m(m, 1, 1) * _m(m, 0, 3),
         _m(m, 0, 2) * _m(m, 1, 3) - _m(m, 1, 2) * _m(m, 0, 3)]
    c = [_m(m, 2, 0) * _m(m, 3, 1) - _m(m, 3, 0) * _m(m, 2, 1),
         _m(m, 2, 0) * _m(m, 3, 2) - _m(m, 3, 0) * _m(m, 2, 2),
         _m(m, 2, 0) * _m(m, 3, 3) - _m(m, 3, 0) * _m(m, 2, 3),
         _m(m, 2, 1) * _m(m, 3, 2) - _m(m, 3, 1) * _m(m, 2, 2),
         _m(m, 2, 1) * _m(m, 3, 3) - _m(m, 3, 1) * _m(m, 2, 3),
         _m(m, 2, 2) * _m(m, 3, 3) - _m(m, 3, 2) * _m(m, 2, 3)]
    return s, c


@irfunc("m", "f")
def rsl_determinant(m):
    s, c = _minors(m)
    return s[0] * c[5] - s[1] * c[4] + s[2] * c[3] + s[3] * c[2] - s[4] * c[1] + s[5] * c[0]


@irfunc("m", "m")
def rsl_inverse(m):
    s, c = _minors(m)
    inv = 1.0 / (s[0] * c[5] - s[1] * c[4] + s[2] * c[3] + s[3] * c[2] - s[4] * c[1] + s[5] * c[0])
    g = lambda r, k: _m(m, r, k)  # noqa: E731
    adj = [
        g(1, 1) * c[5] - g(1, 2) * c[4] + g(1, 3) * c[3], -g(0, 1) * c[5] + g(0, 2) * c[4] - g(0, 3) * c[3],
        g(3, 1) * s[5] - g(3, 2) * s[4] + g(3, 3) * s[3], -g(2, 1) * s[5] + g(2, 2) * s[4] - g(2, 3) * s[3],
        -g(1, 0) * c[5] + g(1, 2) * c[2] - g(1, 3) * c[1], g(0, 0) * c[5] - g(0, 2) * c[2] + g(0, 3) * c[1],
        -g(3, 0) * s[5] + g(3, 2) * s[2] - g(3, 3) * s[1], g(2, 0) * s[5] - g(2, 2) * s[2] + g(2, 3) * s[1],
        g(1, 0) * c[4] - g(1, 1) * c[2] + g(1, 3) * c[0], -g(0, 0) * c[4] + g(0, 1) * c[2] - g(0, 3) * c[0],
        g(3, 0) * s[4] - g(3, 1) * s[2] + g(3, 3) * s[0], -g(2, 0) * s[4] + g(2, 1) * s[2] - g(2, 3) * s[0],
        -g(1, 0) * c[3] + g(1, 1) * c[1] - g(1, 2) * c[0], g(0, 0) * c[3] - g(0, 1) * c[1] + g(0, 2) * c[0],
        -g(3, 0) * s[3] + g(3, 1) * s[1] - g(3, 2) * s[0], g(2, 0) * s[3] - g(2, 1) * s[1] + g(2, 2) * s[0]]
    return [a * inv for a in adj]


def rsl_transform(m, p):
    x = p[0] * _m(m, 0, 0) + p[1] * _m(m, 1, 0) + p[2] * _m(m, 2, 0) + _m(m, 3, 0)
    y = p[0] * _m(m, 0, 1) + p[1] * _m(m, 1, 1) + p[2] * _m(m, 2, 1) + _m(m, 3, 1)
    z = p[0] * _m(m, 0, 2) + p[1] * _m(m, 1, 2) + p[2] * _m(m, 2, 2) + _m(m, 3, 2)
    w = p[0] * _m(m, 0, 3) + p[1] * _m(m, 1, 3) + p[2] * _m(m, 2, 3) + _m(m, 3, 3)
    return v3(x / w, y / w, z / w)


def rsl_vtransform(m, v):
    return v3(*(v[0] * _m(m, 0, k) + v[1] * _m(m, 1, k) + v[2] * _m(m, 2, k) for k in range(3)))


def rsl_ntransform(m, n):
    b = rsl_inverse(m)
    return v3(*(n[0] * _m(b, k, 0) + n[1] * _m(b, k, 1) + n[2] * _m(b, k, 2) for k in range(3)))


def rsl_mmul(a, b):
    out = []
    for r in range(4):
        for c in range(4):
            acc = _m(a, r, 0) * _m(b, 0, c)
            for k in range(1, 4):
                acc = acc + _m(a, r, k) * _m(b, k, c)
            out.append(acc)
    return out


def _const_matrix(values):
    return [fl(v) if not isinstance(v, F) else v for v in values]


def rsl_translate(m, v):
    t = _const_matrix([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, v[0], v[1], v[2], 1.0])
    return rsl_mmul(t, m)


def rsl_scale(m, s):
    t = _const_matrix([s[0], 0.0, 0.0, 0.0, 0.0, s[1], 0.0, 0.0, 0.0, 0.0, s[2], 0.0, 0.0, 0.0, 0.0, 1.0])
    return rsl_mmul(t, m)


def rsl_rotate_m(m, angle, axis):
    r0 = rodrigues(V3(1.0, 0.0, 0.0), angle, axis)
    r1 = rodrigues(V3(0.0, 1.0, 0.0), angle, axis)
    r2 = rodrigues(V3(0.0, 0.0, 1.0), angle, axis)
    t = _const_matrix([r0[0], r0[1], r0[2], 0.0, r1[0], r1[1], r1[2], 0.0, r2[0], r2[1], r2[2], 0.0,
                       0.0, 0.0, 0.0, 1.0])
    return rsl_mmul(t, m)


def identity_scaled(x):
    return [x if r == c else fl(0.0) * x for r in range(4) for c in range(4)]


# ---------------------------------------------------------------------------------- colour

def apply3(m, c):
    return v3(*(float(m[r][0]) * c[0] + float(m[r][1]) * c[1] + float(m[r][2]) * c[2] for r in range(3)))


def _f32(x: float) -> float:
    import numpy as np
    return float(np.float32(x))


def _mat(m):
    return [[_f32(x) for x in row] for row in m]


XYZ_FROM_RGB = _mat(ref_color.XYZ_FROM_RGB)
RGB_FROM_XYZ = _mat(ref_color.RGB_FROM_XYZ)
YIQ_FROM_RGB = _mat(ref_color.YIQ_FROM_RGB)
RGB_FROM_YIQ = _mat(ref_color.RGB_FROM_YIQ)


def hue(r, g, b, mx, delta):
    h = where(r == mx, (g - b) / delta, where(g == mx, 2.0 + (b - r) / delta, 4.0 + (r - g) / delta))
    h = h / 6.0
    h = h - floor(h)
    h = where(h >= 1.0, 0.0, h)
    return where(delta > 0.0, h, 0.0)


@irfunc("v", "v")
def rgb_to_hsv(c):
    mx = rsl_max(rsl_max(c[0], c[1]), c[2])
    mn = rsl_min(rsl_min(c[0], c[1]), c[2])
    delta = mx - mn
    s = where(mx > 0.0, delta / mx, 0.0)
    return v3(hue(c[0], c[1], c[2], mx, delta), s, mx)


@irfunc("v", "v")
def hsv_to_rgb(c):
    h, s, v = c[0], c[1], c[2]
    h6 = (h - floor(h)) * 6.0
    fl_ = floor(h6)
    f = h6 - fl_
    i = where(isfinite(fl_), rsl_mod(fl_, 6.0), 0.0)
    i = trunc(i)
    p = v * (1.0 - s)
    q = v * (1.0 - s * f)
    t = v * (1.0 - s * (1.0 - f))
    out = v3(v, p, q)
    for k, cand in ((4, (t, p, v)), (3, (p, q, v)), (2, (p, v, t)), (1, (q, v, p)), (0, (v, t, p))):
        out = where(i == float(k), v3(*cand), out)
    return out


@irfunc("v", "v")
def rgb_to_hsl(c):
    mx = rsl_max(rsl_max(c[0], c[1]), c[2])
    mn = rsl_min(rsl_min(c[0], c[1]), c[2])
    delta = mx - mn
    total = mx + mn
    lum = total * 0.5
    s = where(lum <= 0.5, delta / total, delta / (2.0 - total))
    s = where(delta > 0.0, s, 0.0)
    return v3(hue(c[0], c[1], c[2], mx, delta), s, lum)


def hue_channel(p, q, t0):
    t = t0 - floor(t0)
    return where(t < 1.0 / 6.0, p + (q - p) * 6.0 * t,
                 where(t < 0.5, q, where(t < 2.0 / 3.0, p + (q - p) * (2.0 / 3.0 - t) * 6.0, p)))


@irfunc("v", "v")
def hsl_to_rgb(c):
    h, s, lum = c[0], c[1], c[2]
    q = where(lum < 0.5, lum * (1.0 + s), lum + s - lum * s)
    p = 2.0 * lum - q
    out = v3(hue_channel(p, q, h + 1.0 / 3.0), hue_channel(p, q, h), hue_channel(p, q, h - 1.0 / 3.0))
    return where(s == 0.0, V3(lum), out)


def xyz_to_xyy(c):
    s = c[0] + c[1] + c[2]
    return where(s != 0.0, v3(c[0] / s, c[1] / s, c[1]), v3(0.0, 0.0, c[1]))


def xyy_to_xyz(c):
    k = c[2] / c[1]
    return where(c[1] != 0.0, v3(c[0] * k, c[2], (1.0 - c[0] - c[1]) * k), V3(0.0))


def to_rgb(space: int, c):
    if space == 1:
        return hsv_to_rgb(c)
    if space == 2:
        return hsl_to_rgb(c)
    if space == 3:
        return apply3(RGB_FROM_XYZ, c)
    if space == 4:
        return apply3(RGB_FROM_XYZ, xyy_to_xyz(c))
    if space == 5:
        return apply3(RGB_FROM_YIQ, c)
    return c


def from_rgb(space: int, c):
    if space == 1:
        return rgb_to_hsv(c)
    if space == 2:
        return rgb_to_hsl(c)
    if space == 3:
        return apply3(XYZ_FROM_RGB, c)
    if space == 4:
        return xyz_to_xyy(apply3(XYZ_FROM_RGB, c))
    if space == 5:
        return apply3(YIQ_FROM_RGB, c)
    return c


def rsl_ctransform(src: int, dst: int, c):
    if src == dst:
        return c
    return from_rgb(dst, to_rgb(src, c))


# ---------------------------------------------------------------------------------- splines

def spline_segment(x, nseg: int):
    """(seg as a float, t): x clamped to [0, 1], seg = min(floor(x*nseg), nseg-1) (0 if not finite)."""
    xc = rsl_clamp(x, 0.0, 1.0)
    scaled = xc * float(nseg)
    seg = rsl_min(floor(scaled), float(nseg - 1))
    seg = where(isfinite(seg), seg, 0.0)
    return seg, scaled - seg


def spline_weights(m, div: float, t):
    out = []
    for k in range(4):
        w = ((fl(float(m[0][k])) * t + float(m[1][k])) * t + float(m[2][k])) * t + float(m[3][k])
        out.append(w / div if div != 1.0 else w)
    return out


__all__ = [name for name in dir() if name.startswith("rsl_")] + [
    "FILTERS", "COLOR_SPACES", "pick", "identity_scaled", "spline_segment", "spline_weights", "wp_clamp"]
