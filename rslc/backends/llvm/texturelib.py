"""Texture, environment and shadow lookups over the texture atlas buffers, in LLVM IR.

The layout and filtering rules are :mod:`rslc.backends.texture_source`'s docstring; this is a
transcription of the Warp ``texturelib`` (same steps, same float32 operation order): trilinear
mipmapping, RISpec lat-long and cube-face environments, percentage-closer shadow filtering.
Branches are selects wherever both sides are safe to compute (every load index is kept in
bounds); the lookup of a name the atlas lacks is a real branch (its header row does not
exist).  Each stage function receives the atlas as its ``tex_tokens``, ``tex_header`` and
``tex_texels`` arguments (codegen ``LAYOUT``).  The number of coordinates and footprint values
is known when the call is generated, so each (kind, coordinates, footprint) form is its own
internal function.  Tiled levels (the out-of-core tile cache, ``offset < 0``) read 0: the
LLVM device shades from a resident atlas (a TileCache's ``atlas``).
"""

from __future__ import annotations

import math

from ...ssa.types import Kind
from .. import texture_source as ts
from .values import (F32, I32, V3, F, I, atan2, cond, fabs, floor, fl, fmax, fmin, irfunc, isfinite, it, load,
                     log2, loop, sqrt, tan, v3, where)

TWO_PI = 2.0 * math.pi
PI = math.pi
O = ts.OPTION_INDEX
BLACK, CLAMP, PERIODIC = ts.WRAPS["black"], ts.WRAPS["clamp"], ts.WRAPS["periodic"]


def wclamp(x, lo, hi):
    return fmax(fmin(x, hi), lo)


def tex_wrap(x0: F, size: I, mode: I):
    """(texel index, valid) of the integer-valued x0 on an axis of ``size`` texels."""
    n = size.tof()
    m = x0 - n * floor(x0 / n)
    periodic = where((m >= 0.0) & (m < n), m, 0.0)
    clamped = fmin(fmax(x0, 0.0), n - 1.0)
    clamped = where(clamped != clamped, 0.0, clamped)
    index = where(mode == PERIODIC, periodic, clamped).toi()
    valid = ~((mode == BLACK) & ~((x0 >= 0.0) & (x0 <= n - 1.0)))
    return index, valid


def tex_address(offset: I, w: I, channels: I, x, y) -> I:
    ok = x[1] & y[1] & (offset >= 0)
    return where(ok, offset + (y[0] * w + x[0]) * channels, -1)


def tex_read(texels, address: I, c: I) -> F:
    value = load(texels, where(address >= 0, address + c, 0), F32)
    return where(address >= 0, value, 0.0)


def tex_bilinear(header, texels, table, channels, swrap, twrap, level, s, t, c0) -> V3:
    row = table + ts.LEVEL_STRIDE * level
    offset, w, h = load(header, row, I32), load(header, row + 1, I32), load(header, row + 2, I32)
    x = s * w.tof() - 0.5
    y = t * h.tof() - 0.5
    x0, y0 = floor(x), floor(y)
    fx, fy = x - x0, y - y0
    ix0, ix1 = tex_wrap(x0, w, swrap), tex_wrap(x0 + 1.0, w, swrap)
    iy0, iy1 = tex_wrap(y0, h, twrap), tex_wrap(y0 + 1.0, h, twrap)
    a00 = tex_address(offset, w, channels, ix0, iy0)
    a10 = tex_address(offset, w, channels, ix1, iy0)
    a01 = tex_address(offset, w, channels, ix0, iy1)
    a11 = tex_address(offset, w, channels, ix1, iy1)
    out = []
    for k in range(3):
        c = c0 + k
        c = where(c < channels - 1, c, channels - 1)
        c = where(c > 0, c, 0)
        top = (1.0 - fx) * tex_read(texels, a00, c) + fx * tex_read(texels, a10, c)
        bottom = (1.0 - fx) * tex_read(texels, a01, c) + fx * tex_read(texels, a11, c)
        out.append((1.0 - fy) * top + fy * bottom)
    return v3(*out)


@irfunc("ppiiiiifffi", "v", inline=False)
def tex_trilinear(header, texels, table, channels, levels, swrap, twrap, s, t, wide, c0):
    lam = where(wide > 1.0, log2(wide), 0.0)
    top = (levels - 1).tof()
    lam = where(lam > top, top, lam)
    l0 = floor(lam)
    frac = lam - l0
    level = l0.toi()
    value = tex_bilinear(header, texels, table, channels, swrap, twrap, level, s, t, c0)
    more = (level + 1 < levels) & (frac > 0.0)
    upper = tex_bilinear(header, texels, table, channels, swrap, twrap,
                         where(more, level + 1, level), s, t, c0)
    return where(more, (1.0 - frac) * value + upper * frac, value)


trilinear = tex_trilinear


def tex_norm(x, y, z):
    return sqrt(x * x + y * y + z * z)


def tex_project(texels, mx: I, px, py, pz):
    m = [load(texels, mx + k, F32) for k in range(32)]
    hx = px * m[0] + py * m[4] + pz * m[8] + m[12]
    hy = px * m[1] + py * m[5] + pz * m[9] + m[13]
    hw = px * m[3] + py * m[7] + pz * m[11] + m[15]
    z = px * m[18] + py * m[22] + pz * m[26] + m[30]
    front = hw > 0.0
    wq = where(front, hw, 1.0)
    return hx / wq, hy / wq, z, front


@irfunc("ppifffffff", "f", inline=False)
def tex_pcf(header, texels, table, s, t, z, ws, wt, samples, bias):
    offset, w, h = load(header, table, I32), load(header, table + 1, I32), load(header, table + 2, I32)
    count = floor(samples + 0.5)
    n = where(count >= 1.0, fmin(count, float(ts.MAX_SAMPLES)), 1.0).toi()
    nx = it(1)
    for k in range(1, 16):   # ceil(sqrt(n)) for n <= 256
        nx = nx + where(it(k * k) < n, 1, 0)
    ny = (n + nx - 1) // nx
    total = nx * ny
    limit = z - bias
    wf, hf = w.tof(), h.tof()

    def sample(k, occluded):
        i, j = k % nx, k // nx
        ss = s + ((i.tof() + 0.5) / nx.tof() - 0.5) * ws
        tt = t + ((j.tof() + 0.5) / ny.tof() - 0.5) * wt
        x, y = ss * wf - 0.5, tt * hf - 0.5
        x0, y0 = floor(x), floor(y)
        fx, fy = x - x0, y - y0
        black = it(BLACK)
        ix0, ix1 = tex_wrap(x0, w, black), tex_wrap(x0 + 1.0, w, black)
        iy0, iy1 = tex_wrap(y0, h, black), tex_wrap(y0 + 1.0, h, black)

        def occ(ix, iy):
            depth = tex_read(texels, tex_address(offset, w, it(1), ix, iy), it(0))
            return where((depth < limit) & ix[1] & iy[1], 1.0, 0.0)
        o00, o10, o01, o11 = occ(ix0, iy0), occ(ix1, iy0), occ(ix0, iy1), occ(ix1, iy1)
        return occluded + ((1.0 - fy) * ((1.0 - fx) * o00 + fx * o10) + fy * ((1.0 - fx) * o01 + fx * o11))

    occluded = loop(total, fl(0.0), sample)
    return occluded / total.tof()


def texture_request(header, table, c, fp, o):
    w, h = load(header, table + 1, I32).tof(), load(header, table + 2, I32).tof()
    sw, tw = o[O["swidth"]] * w, o[O["twidth"]] * h
    la = lb = fl(0.0)
    if len(c) == 2:
        s, t = c[0], c[1]
        if len(fp) >= 4:
            la = sqrt((fp[0] * sw) * (fp[0] * sw) + (fp[2] * tw) * (fp[2] * tw))
            lb = sqrt((fp[1] * sw) * (fp[1] * sw) + (fp[3] * tw) * (fp[3] * tw))
    else:
        smin = smax = c[0]
        tmin = tmax = c[1]
        s = t = fl(0.0)
        for k in range(4):
            smin, smax = fmin(smin, c[2 * k]), fmax(smax, c[2 * k])
            tmin, tmax = fmin(tmin, c[2 * k + 1]), fmax(tmax, c[2 * k + 1])
            s, t = s + c[2 * k], t + c[2 * k + 1]
        s, t = s / 4.0, t / 4.0
        la, lb = fabs((smax - smin) * sw), fabs((tmax - tmin) * tw)
    f = where(la > lb, la, lb) + fmax(o[O["sblur"]] * w, o[O["tblur"]] * h)
    return s, t, f, isfinite(s) & isfinite(t)


def environment_direction(c, fp):
    """(direction d (not normalised), footprint angle, valid) of environment()'s coordinates."""
    if len(c) == 3:
        d = v3(c[0], c[1], c[2])
        length = tex_norm(c[0], c[1], c[2])
        du = dv = fl(0.0)
        if len(fp) >= 6:
            du, dv = tex_norm(fp[0], fp[1], fp[2]), tex_norm(fp[3], fp[4], fp[5])
        angle = fmax(du, dv) / length
        ok = length > 0.0
    else:
        u, ok, d = [], None, V3(0.0)
        for k in range(4):
            length = tex_norm(c[3 * k], c[3 * k + 1], c[3 * k + 2])
            ok = (length > 0.0) if ok is None else ok & (length > 0.0)
            u += [c[3 * k + a] / length for a in range(3)]
            d = d + v3(u[3 * k], u[3 * k + 1], u[3 * k + 2])
        angle = fmax(tex_norm(u[0] - u[6], u[1] - u[7], u[2] - u[8]), tex_norm(u[3] - u[9], u[4] - u[10], u[5] - u[11]))
        ok = ok & (tex_norm(d[0], d[1], d[2]) > 0.0)
    ok = ok & isfinite(d[0]) & isfinite(d[1]) & isfinite(d[2])
    return d, angle, ok


def environment_request(header, table, c, fp, o):
    w, h = load(header, table + 1, I32).tof(), load(header, table + 2, I32).tof()
    d, angle, ok = environment_direction(c, fp)
    length = tex_norm(d[0], d[1], d[2])
    ux, uy, uz = d[0] / length, d[1] / length, d[2] / length
    s = atan2(uy, ux) / TWO_PI
    s = where(s < 0.0, s + 1.0, s)
    t = 0.5 - atan2(uz, sqrt(ux * ux + uy * uy)) / PI
    s, t = where(ok, s, 0.0), where(ok, t, 0.0)
    fs = angle * o[O["swidth"]] * w / TWO_PI
    ft = angle * o[O["twidth"]] * h / PI
    f = where(fs > ft, fs, ft) + fmax(o[O["sblur"]] * w, o[O["tblur"]] * h)
    return s, t, f, ok


def cube_face_st(u: V3, axis: int, tan_half):
    face_neg = u[axis] < 0.0
    forms = {0: (u[0], -u[2], u[1]), 1: (-u[0], u[2], u[1]), 2: (u[1], u[0], -u[2]), 3: (-u[1], u[0], u[2]),
             4: (u[2], u[0], u[1]), 5: (-u[2], -u[0], u[1])}
    pos, neg = forms[2 * axis], forms[2 * axis + 1]
    fwd, right, up = (where(face_neg, b, a) for a, b in zip(pos, neg))
    z = fmax(fwd, 1.0e-20) * tan_half
    s = fmin(fmax(0.5 + 0.5 * right / z, 0.0), 1.0)
    t = fmin(fmax(0.5 - 0.5 * up / z, 0.0), 1.0)
    return where(face_neg, 2 * axis + 1, 2 * axis), s, t


def cube(header, texels, table, channels, levels, layout, c, fp, o, c0):
    d, angle, ok = environment_direction(c, fp)
    length = tex_norm(d[0], d[1], d[2])
    u = v3(d[0] / length, d[1] / length, d[2] / length)
    u = where(ok, u, v3(1.0, 0.0, 0.0))
    angle = where(ok, angle, 0.0)
    tan_half = tan(layout.tof() / float(ts.CUBE_FOV_SCALE) * PI / 360.0)
    size = load(header, table + 1, I32).tof()
    per_radian = size / (2.0 * tan_half)
    f = fmax(angle * o[O["swidth"]], angle * o[O["twidth"]]) * per_radian + fmax(o[O["sblur"]], o[O["tblur"]]) * size
    top = fmax(fmax(fabs(u[0]), fabs(u[1])), fabs(u[2]))
    band = fmin(fmax(fl(1.0), f), size / tan_half)
    value, total = V3(0.0), fl(0.0)
    for axis in range(3):
        g = fmax(fl(0.0), 1.0 - 2.0 * (1.0 - fabs(u[axis]) / top) * per_radian / band)
        total = total + g
        face, s, t = cube_face_st(u, axis, tan_half)
        looked = trilinear(header, texels, table + ts.LEVEL_STRIDE * levels * face, channels, levels,
                           it(CLAMP), it(CLAMP), s, t, f, c0)
        value = value + where(g > 0.0, looked * g, V3(0.0))
    return value / total, ok


def shadow(header, texels, table, mx, c, fp, o):
    if len(c) == 3:
        p = v3(c[0], c[1], c[2])
    else:
        p = v3(*((c[a] + c[3 + a] + c[6 + a] + c[9 + a]) / 4.0 for a in range(3)))
    cs, ct, cz, cfront = tex_project(texels, mx, p[0], p[1], p[2])
    ds = dt = fl(0.0)
    if len(c) == 3:
        if len(fp) >= 6:
            pu = tex_project(texels, mx, p[0] + fp[0], p[1] + fp[1], p[2] + fp[2])
            pv = tex_project(texels, mx, p[0] + fp[3], p[1] + fp[4], p[2] + fp[5])
            ds = fmax(where(pu[3], fabs(pu[0] - cs), 0.0), where(pv[3], fabs(pv[0] - cs), 0.0))
            dt = fmax(where(pu[3], fabs(pu[1] - ct), 0.0), where(pv[3], fabs(pv[1] - ct), 0.0))
    else:
        first = tex_project(texels, mx, c[0], c[1], c[2])
        smin = smax = first[0]
        tmin = tmax = first[1]
        inside = first[3]
        for k in range(1, 4):
            q = tex_project(texels, mx, c[3 * k], c[3 * k + 1], c[3 * k + 2])
            inside = inside & q[3]
            smin, smax = fmin(smin, q[0]), fmax(smax, q[0])
            tmin, tmax = fmin(tmin, q[1]), fmax(tmax, q[1])
        ds, dt = where(inside, smax - smin, 0.0), where(inside, tmax - tmin, 0.0)
    ws = ds * o[O["swidth"]] + o[O["sblur"]]
    wt = dt * o[O["twidth"]] + o[O["tblur"]]
    ws, wt = where(isfinite(ws), ws, 0.0), where(isfinite(wt), wt, 0.0)
    ok = isfinite(p[0]) & isfinite(p[1]) & isfinite(p[2])
    occluded = tex_pcf(header, texels, table, where(ok & cfront, cs, 0.0), where(ok & cfront, ct, 0.0), cz, ws,
                       wt, o[O["samples"]], o[O["bias"]])
    return where(ok & cfront, occluded, 0.0), ok


_FORMS: dict = {}


def _form(kind: int, nc: int, nfp: int):
    """The internal function of one lookup form: (tokens, header, texels, name, channel,
    nc coordinates, nfp footprint values, 8 options) -> the three channels."""
    key = (kind, nc, nfp)
    if key in _FORMS:
        return _FORMS[key]

    def body(tokens, header, texels, name, channel, *rest):
        c, fp, o = list(rest[:nc]), list(rest[nc:nc + nfp]), list(rest[nc + nfp:])
        fill = o[O["fill"]]
        count = load(tokens, it(0), I32)
        known = (name >= 0) & (name < count)
        e = load(tokens, where(known, name + 1, 0), I32)
        e = where(known, e, -1)
        present = (e >= 0) & (e < load(header, it(0), I32))
        return cond(present, lambda: _lookup(kind, c, fp, o, header, texels, e, channel, fill),
                    lambda: V3(fill))
    body.__name__ = f"tex{kind}_{nc}_{nfp}"
    _FORMS[key] = irfunc("pppif" + "f" * (nc + nfp + 8), "v", inline=False)(body)
    return _FORMS[key]


def _lookup(kind, c, fp, o, header, texels, e, channel, fill):
    base = ts.HEADER_BASE + ts.ENTRY_STRIDE * e
    same = load(header, base, I32) == kind
    channels = load(header, base + 1, I32)
    levels = load(header, base + 2, I32)
    table = load(header, base + 6, I32)
    c0 = where(isfinite(channel), wclamp(floor(channel), -1.0e6, 1.0e6), -1.0e6).toi()
    if kind == ts.KINDS["shadow"]:
        occluded, ok = shadow(header, texels, table, load(header, base + 5, I32), c, fp, o)
        value = V3(occluded)
        channels = it(1)
    else:
        swrap, twrap = load(header, base + 3, I32), load(header, base + 4, I32)
        if kind == ts.KINDS["texture"]:
            s, t, f, ok = texture_request(header, table, c, fp, o)
            value = trilinear(header, texels, table, channels, levels, swrap, twrap,
                              where(ok, s, 0.0), where(ok, t, 0.0), f, c0)
        else:
            layout = load(header, base + 7, I32)
            s, t, f, ok_ll = environment_request(header, table, c, fp, o)
            flat = trilinear(header, texels, table, channels, levels, swrap, twrap, s, t, f, c0)
            is_cube = layout > 0
            cubed, ok_cube = cond(is_cube, lambda: list(cube(header, texels, table, channels, levels, layout,
                                                             c, fp, o, c0)),
                                  lambda: [V3(0.0), ok_ll])
            value = where(is_cube, cubed, flat)
            ok = where(is_cube, ok_cube, ok_ll)
    value = where(ok & same, value, V3(fill))
    return v3(*(where((c0 + k < 0) | (c0 + k >= channels), fill, value[k]) for k in range(3)))


def _flatten(g, op, a, start: int, stop: int, what: str) -> list:
    from .emit import _unsupported
    parts = []
    for v, x in zip(op.operands[start:stop], a[start:stop]):
        parts += list(x) if v.type.is_triple else [x]
    if len(parts) > 12:
        raise _unsupported(op, f"more than 12 {what} values")
    return parts


def lookup(g, op, a):
    """The emitter of texture/environment/shadow: options resolved to OPTION_SLOTS."""
    from .emit import _unsupported
    fixed = op.attrs.get("fixed", len(a))
    names = list(op.attrs.get("options", []))
    footprint = op.attrs.get("footprint", 0)
    has_channel = op.attrs.get("channel", False)
    first = 2 if has_channel else 1
    channel = a[1] if has_channel else fl(0.0)
    if isinstance(channel, I):
        channel = channel.tof()
    coords = _flatten(g, op, a, first, fixed, "coordinate")
    prints = _flatten(g, op, a, len(a) - footprint, len(a), "footprint")
    slots = []
    for index, default in ts.option_sources(names):
        if index is None:
            slots.append(fl(default))
            continue
        v, value = op.operands[fixed + index], a[fixed + index]
        if v.type.is_array or v.type.kind in (Kind.MATRIX, Kind.STRING):
            raise _unsupported(op, f"texture option {names[index]!r} of type {v.type}")
        slots.append(value[0] if v.type.is_triple else (value.tof() if isinstance(value, I) else value))
    slots += [fl(0.0)] * (8 - len(slots))
    fn = _form(ts.KINDS[op.name], len(coords), len(prints))
    lay = g.layout
    result = fn(lay["tex_tokens"], lay["tex_header"], lay["tex_texels"], a[0], channel, *coords, *prints, *slots)
    return result if op.result.type.is_triple else result[0]
