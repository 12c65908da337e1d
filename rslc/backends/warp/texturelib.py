"""Texture, environment and shadow lookups of the Warp backend over the texture atlas arrays.

The layout and the filtering rules are :mod:`rslc.backends.texture_source`'s docstring (the
float64 oracle is ``reference/textures.py``, the OpenCL twin ``opencl/cl/texture.cl``; the three
follow the same steps): trilinear mipmapping (Williams 1983) with the level from the footprint
in texels; RISpec lat-long environments; percentage-closer shadow filtering (Reeves, Salesin,
Cook 1987) with a fixed stratified pattern and bilinear-weighted depth comparisons.

Every stage kernel takes the atlas as ``tex_tokens``, ``tex_header``, ``tex_texels``
(:data:`KERNEL_ARGS`, after ``perm``); :func:`rsl_texture_lookup` receives them from the call
the emitter writes.  Only functions live here (no kernels), so this module adds no Warp build
of its own: its functions are compiled into each artifact's module that calls them.
"""

from __future__ import annotations

import math

import warp as wp

from .. import texture_cache as tc
from .. import texture_source as ts
from .library import vec12

wp.set_module_options({"enable_backward": False})

vec8 = wp.types.vector(length=8, dtype=float)   # the resolved option slots (texture_source.OPTION_SLOTS)
KERNEL_ARGS = ("tex_tokens: wp.array(dtype=wp.int32)", "tex_header: wp.array(dtype=wp.int32)",
               "tex_texels: wp.array(dtype=float)")
TEXTURE_KINDS = ts.KINDS

TEX_HEADER_BASE = wp.constant(ts.HEADER_BASE)
TEX_ENTRY_STRIDE = wp.constant(ts.ENTRY_STRIDE)
TEX_LEVEL_STRIDE = wp.constant(ts.LEVEL_STRIDE)
TEX_MAX_SAMPLES = wp.constant(ts.MAX_SAMPLES)
TEX_SHADOW = wp.constant(ts.KINDS["shadow"])
TEX_TEXTURE = wp.constant(ts.KINDS["texture"])
WRAP_PERIODIC = wp.constant(ts.WRAPS["periodic"])
WRAP_BLACK = wp.constant(ts.WRAPS["black"])
WRAP_CLAMP = wp.constant(ts.WRAPS["clamp"])
OPT_SBLUR = wp.constant(ts.OPTION_INDEX["sblur"])
OPT_TBLUR = wp.constant(ts.OPTION_INDEX["tblur"])
OPT_SWIDTH = wp.constant(ts.OPTION_INDEX["swidth"])
OPT_TWIDTH = wp.constant(ts.OPTION_INDEX["twidth"])
OPT_SAMPLES = wp.constant(ts.OPTION_INDEX["samples"])
OPT_FILL = wp.constant(ts.OPTION_INDEX["fill"])
OPT_BIAS = wp.constant(ts.OPTION_INDEX["bias"])
# the tile cache block (texture_cache module doc)
TEX_BLOCK_TILE = wp.constant(tc.BLOCK_TILE)
TEX_BLOCK_POOL_BASE = wp.constant(tc.BLOCK_POOL_BASE)
TEX_BLOCK_STRIDE = wp.constant(tc.BLOCK_STRIDE)
TEX_BLOCK_COUNT = wp.constant(tc.BLOCK_COUNT)
TEX_BLOCK_CAPACITY = wp.constant(tc.BLOCK_CAPACITY)
TEX_BLOCK_FIELDS = wp.constant(tc.BLOCK_FIELDS)
TEX_CUBE_FOV_SCALE = wp.constant(float(ts.CUBE_FOV_SCALE))
TWO_PI = wp.constant(2.0 * math.pi)
PI = wp.constant(math.pi)


@wp.func
def tex_wrap(x0: float, size: int, mode: int) -> wp.vec2i:
    """(texel index, valid) of integer-valued x0 on an axis of ``size`` texels."""
    n = float(size)
    if mode == WRAP_PERIODIC:
        m = x0 - n * wp.floor(x0 / n)
        if m >= 0.0 and m < n:
            return wp.vec2i(int(m), 1)
        return wp.vec2i(0, 1)   # float rounding at huge |x0|
    valid = 1
    if mode == WRAP_BLACK and not (x0 >= 0.0 and x0 <= n - 1.0):
        valid = 0
    return wp.vec2i(int(wp.min(wp.max(x0, 0.0), n - 1.0)), valid)


@wp.func
def tex_tile_address(header: wp.array(dtype=wp.int32), pt: int, w: int, channels: int, x: int, y: int) -> int:
    """Index in ``texels`` of channel 0 of texel (x, y) of a tiled level (texture_cache's
    layout: page table at ``pt``), or -1 for a tile not in the pool.  A hit marks its slot
    used; a miss requests the tile once a pass (the batch is re-run until no request
    remains, so a miss never reaches a final result)."""
    block = header[pt]
    tile = header[block + TEX_BLOCK_TILE]
    across = (w + tile - 1) // tile
    cell = pt + 1 + (y // tile) * across + x // tile
    slot = header[cell]
    if slot >= 0:
        header[block + TEX_BLOCK_FIELDS + header[block + TEX_BLOCK_CAPACITY] + slot] = 1
        base = header[block + TEX_BLOCK_POOL_BASE] + slot * header[block + TEX_BLOCK_STRIDE]
        return base + ((y % tile) * tile + x % tile) * channels
    old = wp.atomic_min(header, cell, -2)
    if old == -1:
        k = wp.atomic_add(header, block + TEX_BLOCK_COUNT, 1)
        if k < header[block + TEX_BLOCK_CAPACITY]:
            header[block + TEX_BLOCK_FIELDS + k] = cell
    return -1


@wp.func
def tex_address(header: wp.array(dtype=wp.int32), offset: int, w: int, channels: int, x: wp.vec2i,
                y: wp.vec2i) -> int:
    """Index of channel 0 of a texel of the level at ``offset`` (resident), or of a tiled
    level (offset < 0: -(pt + 1)); -1: the texel reads 0 (outside a black map, or a miss)."""
    if x[1] != 0 and y[1] != 0:
        if offset < 0:
            return tex_tile_address(header, -offset - 1, w, channels, x[0], y[0])
        return offset + (y[0] * w + x[0]) * channels
    return -1


@wp.func
def tex_read(texels: wp.array(dtype=float), address: int, c: int) -> float:
    if address >= 0:
        return texels[address + c]
    return 0.0


@wp.func
def tex_fetch(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), offset: int, w: int, channels: int,
              x: wp.vec2i, y: wp.vec2i, c: int) -> float:
    """Channel c of a texel (tex_address); 0 outside a black map."""
    return tex_read(texels, tex_address(header, offset, w, channels, x, y), c)


@wp.func
def tex_bilinear(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), table: int, channels: int,
                 swrap: int, twrap: int, level: int, s: float, t: float, c0: int) -> wp.vec3:
    """Channels c0..c0+2 (clamped into the map; the caller substitutes fill) at (s, t)."""
    row = table + TEX_LEVEL_STRIDE * level
    offset = header[row]
    w = header[row + 1]
    h = header[row + 2]
    x = s * float(w) - 0.5
    y = t * float(h) - 0.5
    x0 = wp.floor(x)
    y0 = wp.floor(y)
    fx = x - x0
    fy = y - y0
    ix0 = tex_wrap(x0, w, swrap)
    ix1 = tex_wrap(x0 + 1.0, w, swrap)
    iy0 = tex_wrap(y0, h, twrap)
    iy1 = tex_wrap(y0 + 1.0, h, twrap)
    a00 = tex_address(header, offset, w, channels, ix0, iy0)
    a10 = tex_address(header, offset, w, channels, ix1, iy0)
    a01 = tex_address(header, offset, w, channels, ix0, iy1)
    a11 = tex_address(header, offset, w, channels, ix1, iy1)
    r = wp.vec3(0.0)
    for k in range(3):
        c = wp.max(wp.min(c0 + k, channels - 1), 0)
        top = (1.0 - fx) * tex_read(texels, a00, c) + fx * tex_read(texels, a10, c)
        bottom = (1.0 - fx) * tex_read(texels, a01, c) + fx * tex_read(texels, a11, c)
        r[k] = (1.0 - fy) * top + fy * bottom
    return r


@wp.func
def tex_trilinear(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), table: int, channels: int,
                  levels: int, swrap: int, twrap: int, s: float, t: float, texels_wide: float, c0: int) -> wp.vec3:
    """Mipmapped lookup: level log2 of the footprint (level-0 texels), lerp of two levels."""
    lam = float(0.0)
    if texels_wide > 1.0:
        lam = wp.log2(texels_wide)
    if lam > float(levels - 1):
        lam = float(levels - 1)
    l0 = wp.floor(lam)
    frac = lam - l0
    level = int(l0)
    value = tex_bilinear(header, texels, table, channels, swrap, twrap, level, s, t, c0)
    if level + 1 < levels and frac > 0.0:
        upper = tex_bilinear(header, texels, table, channels, swrap, twrap, level + 1, s, t, c0)
        value = (1.0 - frac) * value + frac * upper
    return value


@wp.func
def tex_norm(x: float, y: float, z: float) -> float:
    return wp.sqrt(x * x + y * y + z * z)


@wp.func
def tex_project(texels: wp.array(dtype=float), mx: int, px: float, py: float, pz: float) -> wp.vec4:
    """(s, t, light-camera z, hw > 0) of a current-space point in a shadow map's light view."""
    hx = px * texels[mx + 0] + py * texels[mx + 4] + pz * texels[mx + 8] + texels[mx + 12]
    hy = px * texels[mx + 1] + py * texels[mx + 5] + pz * texels[mx + 9] + texels[mx + 13]
    hw = px * texels[mx + 3] + py * texels[mx + 7] + pz * texels[mx + 11] + texels[mx + 15]
    z = px * texels[mx + 18] + py * texels[mx + 22] + pz * texels[mx + 26] + texels[mx + 30]
    front = float(0.0)
    wq = float(1.0)
    if hw > 0.0:
        front = 1.0
        wq = hw
    return wp.vec4(hx / wq, hy / wq, z, front)


@wp.func
def tex_pcf(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), table: int, s: float, t: float,
            z: float, ws: float, wt: float, samples: float, bias: float) -> float:
    """Percentage-closer filtering over the stratified pattern (texture_source docstring)."""
    offset = header[table]
    w = header[table + 1]
    h = header[table + 2]
    count = wp.floor(samples + 0.5)
    n = int(1)
    if count >= 1.0:
        n = int(wp.min(count, float(TEX_MAX_SAMPLES)))
    nx = int(1)
    while nx * nx < n:   # ceil(sqrt(n)) in integers
        nx = nx + 1
    ny = (n + nx - 1) // nx
    total = nx * ny
    limit = z - bias
    occluded = float(0.0)
    for k in range(total):
        i = k % nx
        j = k // nx
        ss = s + ((float(i) + 0.5) / float(nx) - 0.5) * ws
        tt = t + ((float(j) + 0.5) / float(ny) - 0.5) * wt
        x = ss * float(w) - 0.5
        y = tt * float(h) - 0.5
        x0 = wp.floor(x)
        y0 = wp.floor(y)
        fx = x - x0
        fy = y - y0
        ix0 = tex_wrap(x0, w, WRAP_BLACK)
        ix1 = tex_wrap(x0 + 1.0, w, WRAP_BLACK)
        iy0 = tex_wrap(y0, h, WRAP_BLACK)
        iy1 = tex_wrap(y0 + 1.0, h, WRAP_BLACK)
        o00 = wp.where(tex_fetch(header, texels, offset, w, 1, ix0, iy0, 0) < limit and ix0[1] * iy0[1] != 0, 1.0, 0.0)
        o10 = wp.where(tex_fetch(header, texels, offset, w, 1, ix1, iy0, 0) < limit and ix1[1] * iy0[1] != 0, 1.0, 0.0)
        o01 = wp.where(tex_fetch(header, texels, offset, w, 1, ix0, iy1, 0) < limit and ix0[1] * iy1[1] != 0, 1.0, 0.0)
        o11 = wp.where(tex_fetch(header, texels, offset, w, 1, ix1, iy1, 0) < limit and ix1[1] * iy1[1] != 0, 1.0, 0.0)
        occluded = occluded + ((1.0 - fy) * ((1.0 - fx) * o00 + fx * o10) + fy * ((1.0 - fx) * o01 + fx * o11))
    return occluded / float(total)


@wp.func
def tex_texture_request(header: wp.array(dtype=wp.int32), table: int, c: vec12, nc: int, fp: vec12, nfp: int,
                        o: vec8) -> wp.vec4:
    """(s, t, footprint in level-0 texels, finite) of texture()."""
    w = float(header[table + 1])
    h = float(header[table + 2])
    sw = o[OPT_SWIDTH] * w
    tw = o[OPT_TWIDTH] * h
    s = float(0.0)
    t = float(0.0)
    la = float(0.0)
    lb = float(0.0)
    if nc == 2:
        s = c[0]
        t = c[1]
        if nfp >= 4:
            la = wp.sqrt((fp[0] * sw) * (fp[0] * sw) + (fp[2] * tw) * (fp[2] * tw))
            lb = wp.sqrt((fp[1] * sw) * (fp[1] * sw) + (fp[3] * tw) * (fp[3] * tw))
    else:
        smin = c[0]
        smax = c[0]
        tmin = c[1]
        tmax = c[1]
        for k in range(4):
            smin = wp.min(smin, c[2 * k])
            smax = wp.max(smax, c[2 * k])
            tmin = wp.min(tmin, c[2 * k + 1])
            tmax = wp.max(tmax, c[2 * k + 1])
            s = s + c[2 * k]
            t = t + c[2 * k + 1]
        s = s / 4.0
        t = t / 4.0
        la = wp.abs((smax - smin) * sw)
        lb = wp.abs((tmax - tmin) * tw)
    f = wp.where(la > lb, la, lb) + wp.max(o[OPT_SBLUR] * w, o[OPT_TBLUR] * h)
    ok = wp.where(wp.isfinite(s) and wp.isfinite(t), 1.0, 0.0)
    return wp.vec4(s, t, f, ok)


@wp.func
def tex_environment_request(header: wp.array(dtype=wp.int32), table: int, c: vec12, nc: int, fp: vec12, nfp: int,
                            o: vec8) -> wp.vec4:
    """(s, t, footprint in level-0 texels, valid) of environment() (RISpec lat-long)."""
    w = float(header[table + 1])
    h = float(header[table + 2])
    u = tex_environment_direction(c, nc, fp, nfp)   # unit direction, footprint angle (-1: invalid)
    ok = u[3] >= 0.0
    angle = wp.max(u[3], 0.0)
    s = float(0.0)
    t = float(0.0)
    if ok:
        s = wp.atan2(u[1], u[0]) / TWO_PI
        if s < 0.0:
            s = s + 1.0
        t = 0.5 - wp.atan2(u[2], wp.sqrt(u[0] * u[0] + u[1] * u[1])) / PI
    fs = angle * o[OPT_SWIDTH] * w / TWO_PI
    ft = angle * o[OPT_TWIDTH] * h / PI
    f = wp.where(fs > ft, fs, ft) + wp.max(o[OPT_SBLUR] * w, o[OPT_TBLUR] * h)
    return wp.vec4(s, t, f, wp.where(ok, 1.0, 0.0))


@wp.func
def tex_shadow(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), table: int, mx: int, c: vec12,
               nc: int, fp: vec12, nfp: int, o: vec8) -> wp.vec2:
    """(occluded fraction, finite point) of shadow()."""
    p = wp.vec3(c[0], c[1], c[2])
    ds = float(0.0)
    dt = float(0.0)
    if nc != 3:
        p = wp.vec3((c[0] + c[3] + c[6] + c[9]) / 4.0, (c[1] + c[4] + c[7] + c[10]) / 4.0,
                    (c[2] + c[5] + c[8] + c[11]) / 4.0)
    centre = tex_project(texels, mx, p[0], p[1], p[2])
    if nc == 3:
        if nfp >= 6:
            pu = tex_project(texels, mx, p[0] + fp[0], p[1] + fp[1], p[2] + fp[2])
            pv = tex_project(texels, mx, p[0] + fp[3], p[1] + fp[4], p[2] + fp[5])
            ds = wp.max(wp.where(pu[3] > 0.0, wp.abs(pu[0] - centre[0]), 0.0),
                        wp.where(pv[3] > 0.0, wp.abs(pv[0] - centre[0]), 0.0))
            dt = wp.max(wp.where(pu[3] > 0.0, wp.abs(pu[1] - centre[1]), 0.0),
                        wp.where(pv[3] > 0.0, wp.abs(pv[1] - centre[1]), 0.0))
    else:
        first = tex_project(texels, mx, c[0], c[1], c[2])
        smin = first[0]
        smax = first[0]
        tmin = first[1]
        tmax = first[1]
        inside = first[3] > 0.0
        for k in range(1, 4):
            q = tex_project(texels, mx, c[3 * k], c[3 * k + 1], c[3 * k + 2])
            inside = inside and q[3] > 0.0
            smin = wp.min(smin, q[0])
            smax = wp.max(smax, q[0])
            tmin = wp.min(tmin, q[1])
            tmax = wp.max(tmax, q[1])
        if inside:
            ds = smax - smin
            dt = tmax - tmin
    ws = ds * o[OPT_SWIDTH] + o[OPT_SBLUR]
    wt = dt * o[OPT_TWIDTH] + o[OPT_TBLUR]
    if not wp.isfinite(ws):
        ws = 0.0
    if not wp.isfinite(wt):
        wt = 0.0
    ok = wp.isfinite(p[0]) and wp.isfinite(p[1]) and wp.isfinite(p[2])
    if not (ok and centre[3] > 0.0):
        return wp.vec2(0.0, wp.where(ok, 1.0, 0.0))
    occluded = tex_pcf(header, texels, table, centre[0], centre[1], centre[2], ws, wt, o[OPT_SAMPLES], o[OPT_BIAS])
    return wp.vec2(occluded, 1.0)


# ------------------------------------------------------------------ cube-face environments

@wp.func
def tex_environment_direction(c: vec12, nc: int, fp: vec12, nfp: int) -> wp.vec4:
    """(unit direction, footprint angle) of environment()'s coordinates, as the lat-long
    request forms them; an angle of -1 marks an invalid request (zero or non-finite)."""
    d = wp.vec3(0.0)
    angle = float(0.0)
    ok = bool(True)
    if nc == 3:
        d = wp.vec3(c[0], c[1], c[2])
        length = tex_norm(c[0], c[1], c[2])
        du = float(0.0)
        dv = float(0.0)
        if nfp >= 6:
            du = tex_norm(fp[0], fp[1], fp[2])
            dv = tex_norm(fp[3], fp[4], fp[5])
        angle = wp.max(du, dv) / length
        ok = length > 0.0
    else:
        u = vec12(0.0)
        for k in range(4):
            length = tex_norm(c[3 * k], c[3 * k + 1], c[3 * k + 2])
            ok = ok and length > 0.0
            for a in range(3):
                u[3 * k + a] = c[3 * k + a] / length
            d = d + wp.vec3(u[3 * k], u[3 * k + 1], u[3 * k + 2])
        angle = wp.max(tex_norm(u[0] - u[6], u[1] - u[7], u[2] - u[8]), tex_norm(u[3] - u[9], u[4] - u[10], u[5] - u[11]))
        ok = ok and tex_norm(d[0], d[1], d[2]) > 0.0
    ok = ok and wp.isfinite(d[0]) and wp.isfinite(d[1]) and wp.isfinite(d[2])
    if not ok:
        return wp.vec4(1.0, 0.0, 0.0, -1.0)
    length = tex_norm(d[0], d[1], d[2])
    return wp.vec4(d[0] / length, d[1] / length, d[2] / length, angle)


@wp.func
def tex_cube_face_st(u: wp.vec3, axis: int, tan_half: float) -> wp.vec3:
    """(face, s, t) of the unit direction u on the face of ``axis`` (texture_source doc:
    forward; right, up per face), s and t clamped to [0, 1]."""
    face = 2 * axis
    if u[axis] < 0.0:
        face = face + 1
    fwd = float(0.0)
    right = float(0.0)
    up = float(0.0)
    if face == 0:
        fwd = u[0]
        right = -u[2]
        up = u[1]
    elif face == 1:
        fwd = -u[0]
        right = u[2]
        up = u[1]
    elif face == 2:
        fwd = u[1]
        right = u[0]
        up = -u[2]
    elif face == 3:
        fwd = -u[1]
        right = u[0]
        up = u[2]
    elif face == 4:
        fwd = u[2]
        right = u[0]
        up = u[1]
    else:
        fwd = -u[2]
        right = -u[0]
        up = u[1]
    z = wp.max(fwd, 1.0e-20) * tan_half
    s = wp.min(wp.max(0.5 + 0.5 * right / z, 0.0), 1.0)
    t = wp.min(wp.max(0.5 - 0.5 * up / z, 0.0), 1.0)
    return wp.vec3(float(face), s, t)


@wp.func
def tex_cube(header: wp.array(dtype=wp.int32), texels: wp.array(dtype=float), table: int, channels: int,
             levels: int, layout: int, c: vec12, nc: int, fp: vec12, nfp: int, o: vec8, c0: int) -> wp.vec4:
    """(channels c0..c0+2, valid) of environment() on a cube-face map: the faces weighted
    by their distance to the seam with the dominant face (texture_source docstring)."""
    q = tex_environment_direction(c, nc, fp, nfp)
    if q[3] < 0.0:
        return wp.vec4(0.0, 0.0, 0.0, 0.0)
    u = wp.vec3(q[0], q[1], q[2])
    angle = q[3]
    tan_half = wp.tan(float(layout) / TEX_CUBE_FOV_SCALE * PI / 360.0)
    size = float(header[table + 1])
    per_radian = size / (2.0 * tan_half)
    f = wp.max(angle * o[OPT_SWIDTH], angle * o[OPT_TWIDTH]) * per_radian + wp.max(o[OPT_SBLUR], o[OPT_TBLUR]) * size
    top = wp.max(wp.max(wp.abs(u[0]), wp.abs(u[1])), wp.abs(u[2]))
    band = wp.min(wp.max(1.0, f), size / tan_half)
    value = wp.vec3(0.0)
    total = float(0.0)
    for axis in range(3):
        g = wp.max(0.0, 1.0 - 2.0 * (1.0 - wp.abs(u[axis]) / top) * per_radian / band)
        total = total + g
        if g > 0.0:
            fst = tex_cube_face_st(u, axis, tan_half)
            value = value + g * tex_trilinear(header, texels, table + TEX_LEVEL_STRIDE * levels * int(fst[0]),
                                              channels, levels, WRAP_CLAMP, WRAP_CLAMP, fst[1], fst[2], f, c0)
    value = value / total
    return wp.vec4(value[0], value[1], value[2], 1.0)


@wp.func
def rsl_texture_lookup(kind: int, name: int, channel: float, coords: vec12, ncoords: int, footprint: vec12,
                       nfootprint: int, options: vec8, tex_tokens: wp.array(dtype=wp.int32),
                       tex_header: wp.array(dtype=wp.int32), tex_texels: wp.array(dtype=float)) -> wp.vec3:
    """A texture/environment/shadow lookup (kind: TEXTURE_KINDS) of the map with string token
    ``name``: ``ncoords`` coordinates, ``nfootprint`` footprint values (Du(x)*du, Dv(x)*dv per
    coordinate), the resolved option slots; channels channel..channel+2 (fill where the map
    has none, or for a map the atlas lacks)."""
    fill = options[OPT_FILL]
    e = int(-1)
    if name >= 0 and name < tex_tokens[0]:
        e = tex_tokens[1 + name]
    if e < 0 or e >= tex_header[0]:
        return wp.vec3(fill, fill, fill)
    base = TEX_HEADER_BASE + TEX_ENTRY_STRIDE * e
    if tex_header[base] != kind:
        return wp.vec3(fill, fill, fill)   # a map of another kind: missing
    channels = tex_header[base + 1]
    levels = tex_header[base + 2]
    table = tex_header[base + 6]
    c0 = int(-1000000)
    if wp.isfinite(channel):
        c0 = int(wp.floor(channel))
    value = wp.vec3(0.0)
    ok = bool(False)
    if kind == TEX_SHADOW:
        r = tex_shadow(tex_header, tex_texels, table, tex_header[base + 5], coords, ncoords, footprint, nfootprint,
                       options)
        value = wp.vec3(r[0], r[0], r[0])
        ok = r[1] > 0.0
        channels = 1
    else:
        q = wp.vec4(0.0)
        layout = tex_header[base + 7]
        if kind != TEX_TEXTURE and layout > 0:    # a cube-face environment
            q = tex_cube(tex_header, tex_texels, table, channels, levels, layout, coords, ncoords, footprint,
                         nfootprint, options, c0)
            ok = q[3] > 0.0
            value = wp.vec3(q[0], q[1], q[2])
        else:
            if kind == TEX_TEXTURE:
                q = tex_texture_request(tex_header, table, coords, ncoords, footprint, nfootprint, options)
            else:
                q = tex_environment_request(tex_header, table, coords, ncoords, footprint, nfootprint, options)
            ok = q[3] > 0.0
            s = wp.where(ok, q[0], 0.0)
            t = wp.where(ok, q[1], 0.0)
            value = tex_trilinear(tex_header, tex_texels, table, channels, levels, tex_header[base + 3],
                                  tex_header[base + 4], s, t, q[2], c0)
    if not ok:
        return wp.vec3(fill, fill, fill)
    for k in range(3):
        if c0 + k < 0 or c0 + k >= channels:
            value[k] = fill
    return value


__all__ = ["KERNEL_ARGS", "TEXTURE_KINDS", "rsl_texture_lookup", "vec8"]
