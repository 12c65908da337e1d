/* Texture, environment and shadow lookups over the texture atlas buffers (float32).
 * The layout and the filtering rules are rslc/backends/texture_source.py's docstring; the
 * float64 oracle is rslc/backends/reference/textures.py, followed here step by step:
 *   texture      trilinear mipmapping (Williams 1983), level from the footprint in texels
 *   environment  RISpec lat-long map, then as texture (s periodic, t clamped)
 *   shadow       percentage-closer filtering (Reeves, Salesin, Cook 1987), fixed stratified
 *                sample pattern, bilinear-weighted depth comparisons
 * Arguments: kind (RSL_TEXKIND_*), name (string token), channel (first channel), coords[ncoords]
 * (s, t; four (s, t) corners; a direction; points), footprint[nfootprint] (Du(x)*du, Dv(x)*dv
 * per coordinate), options (the resolved RSL_TEXOPT_* vector), width (1 or 3 result channels),
 * and the atlas buffers tokens, header, texels (texture_source.TextureAtlas.buffers). */

typedef struct { int kind, channels, levels, swrap, twrap, matrices, table; } rsl_texmap;

RSL_FN rsl_texmap rsl_tex_map(__global int* header, int e)
{
    __global const int* h = header + RSL_TEX_HEADER_BASE + RSL_TEX_ENTRY_STRIDE * e;
    rsl_texmap m = {h[0], h[1], h[2], h[3], h[4], h[5], h[6]};
    return m;
}

/* The texel index of integer-valued x0 on an axis of size texels; *valid = 0 outside a black axis. */
RSL_FN int rsl_tex_wrap(float x0, int size, int mode, int* valid)
{
    float n = (float)size;
    *valid = 1;
    if (mode == RSL_TEX_WRAP_PERIODIC) {
        float m = x0 - n * floor(x0 / n);
        return (m >= 0.0f && m < n) ? (int)m : 0;   /* float rounding at huge |x0| */
    }
    if (mode == RSL_TEX_WRAP_BLACK) *valid = (x0 >= 0.0f && x0 <= n - 1.0f);
    return (int)rsl_clip(x0, 0.0f, n - 1.0f);
}

/* The tile cache block (rslc/backends/texture_cache.py module doc; BLOCK_* there, checked by
 * tests/backends/test_texture_cache_opencl.py). */
#define RSL_TEX_BLOCK_TILE 0
#define RSL_TEX_BLOCK_POOL_BASE 1
#define RSL_TEX_BLOCK_STRIDE 2
#define RSL_TEX_BLOCK_COUNT 3
#define RSL_TEX_BLOCK_CAPACITY 4
#define RSL_TEX_BLOCK_FIELDS 6

/* Index in texels of channel 0 of texel (x, y) of a tiled level (texture_cache's layout: page
 * table at pt), or -1 for a tile not in the pool.  A hit marks its slot used; a miss requests
 * the tile once a pass (the host re-runs the batch until no request remains, so a miss never
 * reaches a final result).  Mirrors warp/texturelib.py tex_tile_address.  The kernels receive
 * the header writable (codegen: ``__global int* tex_header``; a tile cache's header buffer is
 * created READ_WRITE; a resident atlas never takes this path, so its READ_ONLY buffer is never
 * written). */
RSL_FN int rsl_tex_tile_address(__global int* header, int pt, int w, int channels, int x, int y)
{
    __global int* hw = header;
    int block = header[pt];
    int tile = header[block + RSL_TEX_BLOCK_TILE];
    int across = (w + tile - 1) / tile;
    int cell = pt + 1 + (y / tile) * across + x / tile;
    int slot = header[cell];
    if (slot >= 0) {
        hw[block + RSL_TEX_BLOCK_FIELDS + header[block + RSL_TEX_BLOCK_CAPACITY] + slot] = 1;
        int base = header[block + RSL_TEX_BLOCK_POOL_BASE] + slot * header[block + RSL_TEX_BLOCK_STRIDE];
        return base + ((y % tile) * tile + x % tile) * channels;
    }
    int old = atomic_min((volatile __global int*)(hw + cell), -2);
    if (old == -1) {
        int k = atomic_add((volatile __global int*)(hw + block + RSL_TEX_BLOCK_COUNT), 1);
        if (k < header[block + RSL_TEX_BLOCK_CAPACITY]) hw[block + RSL_TEX_BLOCK_FIELDS + k] = cell;
    }
    return -1;
}

/* Index of channel 0 of texel (x, y) of the level at offset (resident), or of a tiled level
 * (offset < 0: -(pt + 1)); -1: the texel reads 0 (not valid: outside a black map; or a miss). */
RSL_FN int rsl_tex_address(__global int* header, int offset, int w, int channels, int x, int y, int valid)
{
    if (!valid) return -1;
    if (offset < 0) return rsl_tex_tile_address(header, -offset - 1, w, channels, x, y);
    return offset + (y * w + x) * channels;
}

RSL_FN float rsl_tex_read(__global const float* texels, int address, int c)
{
    return address >= 0 ? texels[address + c] : 0.0f;
}

/* Channels c0, c0+1, c0+2 (clamped into the map; the caller substitutes fill) at (s, t). */
RSL_FN float3 rsl_tex_bilinear(rsl_texmap m, int level, float s, float t, int c0,
                               __global int* header, __global const float* texels)
{
    __global const int* lv = header + m.table + RSL_TEX_LEVEL_STRIDE * level;
    int offset = lv[0], w = lv[1], h = lv[2];
    float x = s * (float)w - 0.5f, y = t * (float)h - 0.5f;
    float x0 = floor(x), y0 = floor(y);
    float fx = x - x0, fy = y - y0;
    int vx0, vx1, vy0, vy1;
    int ix0 = rsl_tex_wrap(x0, w, m.swrap, &vx0), ix1 = rsl_tex_wrap(x0 + 1.0f, w, m.swrap, &vx1);
    int iy0 = rsl_tex_wrap(y0, h, m.twrap, &vy0), iy1 = rsl_tex_wrap(y0 + 1.0f, h, m.twrap, &vy1);
    int a00 = rsl_tex_address(header, offset, w, m.channels, ix0, iy0, vx0 && vy0);
    int a10 = rsl_tex_address(header, offset, w, m.channels, ix1, iy0, vx1 && vy0);
    int a01 = rsl_tex_address(header, offset, w, m.channels, ix0, iy1, vx0 && vy1);
    int a11 = rsl_tex_address(header, offset, w, m.channels, ix1, iy1, vx1 && vy1);
    float r[3];
    for (int k = 0; k < 3; ++k) {
        int c = c0 + k < m.channels ? c0 + k : m.channels - 1;
        c = c < 0 ? 0 : c;
        float top = (1.0f - fx) * rsl_tex_read(texels, a00, c) + fx * rsl_tex_read(texels, a10, c);
        float bottom = (1.0f - fx) * rsl_tex_read(texels, a01, c) + fx * rsl_tex_read(texels, a11, c);
        r[k] = (1.0f - fy) * top + fy * bottom;
    }
    return (float3)(r[0], r[1], r[2]);
}

/* Mipmapped lookup: level log2 of the footprint (level-0 texels), lerp of two levels. */
RSL_FN float3 rsl_tex_trilinear(rsl_texmap m, float s, float t, float texels_wide, int c0,
                                __global int* header, __global const float* texels)
{
    float lam = texels_wide > 1.0f ? log2(texels_wide) : 0.0f;
    if (lam > (float)(m.levels - 1)) lam = (float)(m.levels - 1);
    float l0 = floor(lam), frac = lam - l0;
    int level = (int)l0;
    float3 value = rsl_tex_bilinear(m, level, s, t, c0, header, texels);
    if (level + 1 < m.levels && frac > 0.0f) {
        float3 upper = rsl_tex_bilinear(m, level + 1, s, t, c0, header, texels);
        value = (1.0f - frac) * value + frac * upper;
    }
    return value;
}

RSL_FN float rsl_tex_norm(float x, float y, float z) { return sqrt(x * x + y * y + z * z); }

/* Current-space point -> (s, t) of the light's NDC, light-camera z; returns hw > 0. */
RSL_FN int rsl_tex_project(__global const float* mx, float px, float py, float pz, float* s, float* t, float* z)
{
    float hx = px * mx[0] + py * mx[4] + pz * mx[8] + mx[12];
    float hy = px * mx[1] + py * mx[5] + pz * mx[9] + mx[13];
    float hw = px * mx[3] + py * mx[7] + pz * mx[11] + mx[15];
    *z = px * mx[16 + 2] + py * mx[16 + 6] + pz * mx[16 + 10] + mx[16 + 14];
    int front = hw > 0.0f;
    float wq = front ? hw : 1.0f;
    *s = hx / wq;
    *t = hy / wq;
    return front;
}

/* Percentage-closer filtering over the stratified pattern (texture_source docstring). */
RSL_FN float rsl_tex_pcf(rsl_texmap m, float s, float t, float z, float ws, float wt, float samples,
                         float bias, __global int* header, __global const float* texels)
{
    __global const int* lv = header + m.table;
    int offset = lv[0], w = lv[1], h = lv[2];
    float count = floor(samples + 0.5f);
    int n = count >= 1.0f ? (int)fmin(count, (float)RSL_TEX_MAX_SAMPLES) : 1;
    int nx = 1;
    while (nx * nx < n) ++nx;                      /* ceil(sqrt(n)) in integers */
    int ny = (n + nx - 1) / nx;
    int total = nx * ny;
    float limit = z - bias, occluded = 0.0f;
    for (int k = 0; k < total; ++k) {
        int i = k % nx, j = k / nx;
        float ss = s + (((float)i + 0.5f) / (float)nx - 0.5f) * ws;
        float tt = t + (((float)j + 0.5f) / (float)ny - 0.5f) * wt;
        float x = ss * (float)w - 0.5f, y = tt * (float)h - 0.5f;
        float x0 = floor(x), y0 = floor(y);
        float fx = x - x0, fy = y - y0;
        int vx0, vx1, vy0, vy1;
        int ix0 = rsl_tex_wrap(x0, w, RSL_TEX_WRAP_BLACK, &vx0), ix1 = rsl_tex_wrap(x0 + 1.0f, w, RSL_TEX_WRAP_BLACK, &vx1);
        int iy0 = rsl_tex_wrap(y0, h, RSL_TEX_WRAP_BLACK, &vy0), iy1 = rsl_tex_wrap(y0 + 1.0f, h, RSL_TEX_WRAP_BLACK, &vy1);
        int a00 = rsl_tex_address(header, offset, w, 1, ix0, iy0, vx0 && vy0);
        int a10 = rsl_tex_address(header, offset, w, 1, ix1, iy0, vx1 && vy0);
        int a01 = rsl_tex_address(header, offset, w, 1, ix0, iy1, vx0 && vy1);
        int a11 = rsl_tex_address(header, offset, w, 1, ix1, iy1, vx1 && vy1);
        float o00 = (a00 >= 0 && texels[a00] < limit) ? 1.0f : 0.0f;
        float o10 = (a10 >= 0 && texels[a10] < limit) ? 1.0f : 0.0f;
        float o01 = (a01 >= 0 && texels[a01] < limit) ? 1.0f : 0.0f;
        float o11 = (a11 >= 0 && texels[a11] < limit) ? 1.0f : 0.0f;
        occluded += (1.0f - fy) * ((1.0f - fx) * o00 + fx * o10) + fy * ((1.0f - fx) * o01 + fx * o11);
    }
    return occluded / (float)total;
}

/* s, t and the footprint (level-0 texels) of texture(); returns whether (s, t) is finite. */
RSL_FN int rsl_tex_texture_request(rsl_texmap m, __global int* header, const float* c, int nc,
                                   const float* fp, int nfp, const float* o, float* s, float* t, float* f)
{
    __global const int* lv = header + m.table;
    float sw = o[RSL_TEXOPT_SWIDTH] * (float)lv[1], tw = o[RSL_TEXOPT_TWIDTH] * (float)lv[2];
    float la, lb;
    if (nc == 2) {
        *s = c[0];
        *t = c[1];
        float a0 = nfp >= 4 ? fp[0] : 0.0f, b0 = nfp >= 4 ? fp[1] : 0.0f;
        float a1 = nfp >= 4 ? fp[2] : 0.0f, b1 = nfp >= 4 ? fp[3] : 0.0f;
        la = hypot(a0 * sw, a1 * tw);
        lb = hypot(b0 * sw, b1 * tw);
    } else {
        float smin = c[0], smax = c[0], tmin = c[1], tmax = c[1], ssum = 0.0f, tsum = 0.0f;
        for (int k = 0; k < 4; ++k) {
            smin = fmin(smin, c[2 * k]); smax = fmax(smax, c[2 * k]);
            tmin = fmin(tmin, c[2 * k + 1]); tmax = fmax(tmax, c[2 * k + 1]);
            ssum += c[2 * k];
            tsum += c[2 * k + 1];
        }
        *s = ssum / 4.0f;
        *t = tsum / 4.0f;
        la = fabs((smax - smin) * sw);
        lb = fabs((tmax - tmin) * tw);
    }
    *f = (la > lb ? la : lb) + fmax(o[RSL_TEXOPT_SBLUR] * (float)lv[1], o[RSL_TEXOPT_TBLUR] * (float)lv[2]);
    return isfinite(*s) && isfinite(*t);
}

RSL_FN int rsl_tex_environment_direction(const float* c, int nc, const float* fp, int nfp, float* u,
                                         float* angle);

/* s, t and the footprint of environment() (lat-long, RISpec convention); returns validity. */
RSL_FN int rsl_tex_environment_request(rsl_texmap m, __global int* header, const float* c, int nc,
                                       const float* fp, int nfp, const float* o, float* s, float* t, float* f)
{
    __global const int* lv = header + m.table;
    float u[3], angle;
    int ok = rsl_tex_environment_direction(c, nc, fp, nfp, u, &angle);
    float ss = atan2(u[1], u[0]) / (2.0f * M_PI_F);
    *s = ok ? (ss < 0.0f ? ss + 1.0f : ss) : 0.0f;
    *t = ok ? 0.5f - atan2(u[2], hypot(u[0], u[1])) / M_PI_F : 0.0f;
    float fs = angle * o[RSL_TEXOPT_SWIDTH] * (float)lv[1] / (2.0f * M_PI_F);
    float ft = angle * o[RSL_TEXOPT_TWIDTH] * (float)lv[2] / M_PI_F;
    *f = (fs > ft ? fs : ft) + fmax(o[RSL_TEXOPT_SBLUR] * (float)lv[1], o[RSL_TEXOPT_TBLUR] * (float)lv[2]);
    return ok;
}

/* The occluded fraction of shadow(); *ok = whether the point is finite. */
RSL_FN float rsl_tex_shadow(rsl_texmap m, __global int* header, __global const float* texels,
                            const float* c, int nc, const float* fp, int nfp, const float* o, int* ok)
{
    __global const float* mx = texels + m.matrices;
    float px, py, pz, s, t, z, ds = 0.0f, dt = 0.0f;
    int front;
    if (nc == 3) {
        px = c[0]; py = c[1]; pz = c[2];
        front = rsl_tex_project(mx, px, py, pz, &s, &t, &z);
        if (nfp >= 6) {
            float su, tu, sv, tv, zz;
            int fu = rsl_tex_project(mx, px + fp[0], py + fp[1], pz + fp[2], &su, &tu, &zz);
            int fv = rsl_tex_project(mx, px + fp[3], py + fp[4], pz + fp[5], &sv, &tv, &zz);
            ds = fmax(fu ? fabs(su - s) : 0.0f, fv ? fabs(sv - s) : 0.0f);
            dt = fmax(fu ? fabs(tu - t) : 0.0f, fv ? fabs(tv - t) : 0.0f);
        }
    } else {
        px = (c[0] + c[3] + c[6] + c[9]) / 4.0f;
        py = (c[1] + c[4] + c[7] + c[10]) / 4.0f;
        pz = (c[2] + c[5] + c[8] + c[11]) / 4.0f;
        front = rsl_tex_project(mx, px, py, pz, &s, &t, &z);
        float smin = 0.0f, smax = 0.0f, tmin = 0.0f, tmax = 0.0f, zz;
        int inside = 1;
        for (int k = 0; k < 4; ++k) {
            float sk, tk;
            inside = rsl_tex_project(mx, c[3 * k], c[3 * k + 1], c[3 * k + 2], &sk, &tk, &zz) && inside;
            smin = k ? fmin(smin, sk) : sk; smax = k ? fmax(smax, sk) : sk;
            tmin = k ? fmin(tmin, tk) : tk; tmax = k ? fmax(tmax, tk) : tk;
        }
        ds = inside ? smax - smin : 0.0f;
        dt = inside ? tmax - tmin : 0.0f;
    }
    float ws = ds * o[RSL_TEXOPT_SWIDTH] + o[RSL_TEXOPT_SBLUR];
    float wt = dt * o[RSL_TEXOPT_TWIDTH] + o[RSL_TEXOPT_TBLUR];
    ws = isfinite(ws) ? ws : 0.0f;
    wt = isfinite(wt) ? wt : 0.0f;
    *ok = isfinite(px) && isfinite(py) && isfinite(pz);
    if (!(*ok && front)) return 0.0f;
    return rsl_tex_pcf(m, s, t, z, ws, wt, o[RSL_TEXOPT_SAMPLES], o[RSL_TEXOPT_BIAS], header, texels);
}

/* ---- cube-face environments (texture_source docstring: RISpec MakeCubeFaceEnvironment faces,
 * RenderMan's left-handed face cameras, each face weighted by its distance to the
 * seam with the dominant face). */
#define RSL_TEX_CUBE_FOV_SCALE 1000.0f   /* = texture_source.CUBE_FOV_SCALE (header "layout") */

/* The unit direction and footprint angle of environment()'s coordinates (as the lat-long
 * request forms them); returns validity. */
RSL_FN int rsl_tex_environment_direction(const float* c, int nc, const float* fp, int nfp, float* u, float* angle)
{
    float dx, dy, dz;
    int ok;
    if (nc == 3) {
        dx = c[0]; dy = c[1]; dz = c[2];
        float length = rsl_tex_norm(dx, dy, dz);
        float du = nfp >= 6 ? rsl_tex_norm(fp[0], fp[1], fp[2]) : 0.0f;
        float dv = nfp >= 6 ? rsl_tex_norm(fp[3], fp[4], fp[5]) : 0.0f;
        *angle = fmax(du, dv) / length;
        ok = length > 0.0f;
    } else {
        float v[12];
        ok = 1;
        dx = dy = dz = 0.0f;
        for (int k = 0; k < 4; ++k) {
            float length = rsl_tex_norm(c[3 * k], c[3 * k + 1], c[3 * k + 2]);
            ok = ok && length > 0.0f;
            for (int a = 0; a < 3; ++a) v[3 * k + a] = c[3 * k + a] / length;
            dx += v[3 * k]; dy += v[3 * k + 1]; dz += v[3 * k + 2];
        }
        *angle = fmax(rsl_tex_norm(v[0] - v[6], v[1] - v[7], v[2] - v[8]),
                      rsl_tex_norm(v[3] - v[9], v[4] - v[10], v[5] - v[11]));
        ok = ok && rsl_tex_norm(dx, dy, dz) > 0.0f;
    }
    ok = ok && isfinite(dx) && isfinite(dy) && isfinite(dz);
    float length = ok ? rsl_tex_norm(dx, dy, dz) : 1.0f;
    u[0] = ok ? dx / length : 1.0f;
    u[1] = ok ? dy / length : 0.0f;
    u[2] = ok ? dz / length : 0.0f;
    return ok;
}

/* The face of axis (its sign from u) and (s, t) on it, clamped to [0, 1]. */
RSL_FN int rsl_tex_cube_face_st(const float* u, int axis, float tan_half, float* s, float* t)
{
    int face = 2 * axis + (u[axis] < 0.0f);
    float fwd, right, up;
    switch (face) {
    case 0: fwd = u[0]; right = -u[2]; up = u[1]; break;
    case 1: fwd = -u[0]; right = u[2]; up = u[1]; break;
    case 2: fwd = u[1]; right = u[0]; up = -u[2]; break;
    case 3: fwd = -u[1]; right = u[0]; up = u[2]; break;
    case 4: fwd = u[2]; right = u[0]; up = u[1]; break;
    default: fwd = -u[2]; right = -u[0]; up = u[1]; break;
    }
    float z = fmax(fwd, 1.0e-20f) * tan_half;
    *s = rsl_clip(0.5f + 0.5f * right / z, 0.0f, 1.0f);
    *t = rsl_clip(0.5f - 0.5f * up / z, 0.0f, 1.0f);
    return face;
}

/* Channels c0..c0+2 of environment() on a cube map (layout = fov in millidegrees); *ok validity. */
RSL_FN float3 rsl_tex_cube(rsl_texmap m, int layout, const float* c, int nc, const float* fp, int nfp,
                           const float* o, int c0, __global int* header, __global const float* texels,
                           int* ok)
{
    float u[3], angle;
    *ok = rsl_tex_environment_direction(c, nc, fp, nfp, u, &angle);
    if (!*ok) return (float3)(0.0f);
    float tan_half = tan((float)layout / RSL_TEX_CUBE_FOV_SCALE * M_PI_F / 360.0f);
    float size = (float)header[m.table + 1];
    float per_radian = size / (2.0f * tan_half);
    float f = fmax(angle * o[RSL_TEXOPT_SWIDTH], angle * o[RSL_TEXOPT_TWIDTH]) * per_radian
              + fmax(o[RSL_TEXOPT_SBLUR], o[RSL_TEXOPT_TBLUR]) * size;
    float top = fmax(fmax(fabs(u[0]), fabs(u[1])), fabs(u[2]));
    float band = fmin(fmax(1.0f, f), size / tan_half);
    rsl_texmap face = m;
    face.swrap = face.twrap = RSL_TEX_WRAP_CLAMP;
    float3 value = (float3)(0.0f);
    float total = 0.0f;
    for (int axis = 0; axis < 3; ++axis) {
        float g = fmax(0.0f, 1.0f - 2.0f * (1.0f - fabs(u[axis]) / top) * per_radian / band);
        total += g;
        if (g > 0.0f) {
            float s, t;
            int k = rsl_tex_cube_face_st(u, axis, tan_half, &s, &t);
            face.table = m.table + RSL_TEX_LEVEL_STRIDE * m.levels * k;
            value += g * rsl_tex_trilinear(face, s, t, f, c0, header, texels);
        }
    }
    value = value / total;
    return value;
}

RSL_FN float3 rsl_texture_lookup(int kind, int name, float channel, const float* coords, int ncoords,
                                 const float* footprint, int nfootprint, const float* options, int width,
                                 __global const int* tokens, __global int* header,
                                 __global const float* texels)
{
    float fill = options[RSL_TEXOPT_FILL];
    int e = (name >= 0 && name < tokens[0]) ? tokens[1 + name] : -1;
    if (e < 0 || e >= header[0]) return (float3)(fill);
    rsl_texmap m = rsl_tex_map(header, e);
    if (m.kind != kind) return (float3)(fill);   /* a map of another kind: missing */
    int c0 = isfinite(channel) ? (int)floor(channel) : -1000000;
    int ok;
    float3 value;
    int layout = header[RSL_TEX_HEADER_BASE + RSL_TEX_ENTRY_STRIDE * e + 7];
    if (kind == RSL_TEXKIND_SHADOW) {
        value = (float3)(rsl_tex_shadow(m, header, texels, coords, ncoords, footprint, nfootprint, options, &ok));
    } else if (kind == RSL_TEXKIND_ENVIRONMENT && layout > 0) {
        value = rsl_tex_cube(m, layout, coords, ncoords, footprint, nfootprint, options, c0, header, texels, &ok);
    } else {
        float s, t, f;
        if (kind == RSL_TEXKIND_TEXTURE)
            ok = rsl_tex_texture_request(m, header, coords, ncoords, footprint, nfootprint, options, &s, &t, &f);
        else
            ok = rsl_tex_environment_request(m, header, coords, ncoords, footprint, nfootprint, options, &s, &t, &f);
        value = rsl_tex_trilinear(m, ok ? s : 0.0f, ok ? t : 0.0f, f, c0, header, texels);
    }
    if (!ok) return (float3)(fill);
    int channels = kind == RSL_TEXKIND_SHADOW ? 1 : m.channels;
    value.x = (c0 >= 0 && c0 < channels) ? value.x : fill;
    value.y = (c0 + 1 >= 0 && c0 + 1 < channels) ? value.y : fill;
    value.z = (c0 + 2 >= 0 && c0 + 2 < channels) ? value.z : fill;
    return value;
}
