"""Noise, cell noise and random numbers in LLVM IR (the Warp ``noiselib`` transcribed).

Definitions are :mod:`rslc.backends.reference.noise`'s: the integer parts bit for bit (i32
wrap-around arithmetic, logical shifts for the murmur3 finaliser), the floating-point parts to
float32 rounding in the same operation order.  The permutation table ``PERM`` is a private
constant array of each module (``@rsl.perm``), so no kernel argument carries it.

Gradient noise of d dimensions: ``gnoise{d}(coordinates, periods, periodic, channel)``, one
internal LLVM function per (d, periodic) with the channel an argument; entry points
``noise(dim, args, channel)`` / ``pnoise`` / ``cellnoise`` / ``random`` are what the emitters call.
"""

from __future__ import annotations

from ..reference.noise import CELL_SEEDS, CHANNEL_OFFSETS, PERM, RANDOM_SEED, SCALE
from .values import I, I32, F, V3, bld, ctx, floor, fmax, fmin, irfunc, isfinite, it, v3, where
from llvmlite import ir

INT_MIN_F = -2147483648.0
INT_MAX_F = 2147483520.0
UNIT_SCALE = 2.0 ** -24
FMIX_M1 = 0x85EBCA6B
FMIX_M2 = 0xC2B2AE35


def perm(index: I) -> I:
    table = ctx().constant_table("rsl.perm", [int(p) for p in PERM])
    ptr = bld().gep(table, [ir.Constant(I32, 0), (index & 255).v], inbounds=True,
                    source_etype=table.value_type)
    return I(bld().load(ptr, typ=I32))


def fmix32(h: I) -> I:
    h = h ^ h.lshr(16)
    h = h * FMIX_M1
    h = h ^ h.lshr(13)
    h = h * FMIX_M2
    return h ^ h.lshr(16)


def hash_to_unit(h: I) -> F:
    return h.lshr(8).utof() * UNIT_SCALE


def wclamp(x, lo, hi):
    return fmax(fmin(x, hi), lo)


def floor_int(c: F) -> I:
    fl_ = floor(c)
    safe = where(isfinite(fl_), wclamp(fl_, INT_MIN_F, INT_MAX_F), 0.0)
    return safe.toi()


def noise_period(p: F) -> I:
    q = floor(p)
    safe = where(isfinite(q), wclamp(q, INT_MIN_F, INT_MAX_F), 1.0)
    k = safe.toi()
    return where(k > 1, k, 1)


def lattice(c: I, period: I, periodic: bool) -> I:
    if not periodic:
        return c
    r = c % period
    return where(r < 0, r + period, r)


def channel_offset(ch: I) -> I:
    return where(ch == 1, CHANNEL_OFFSETS[1], where(ch == 2, CHANNEL_OFFSETS[2], CHANNEL_OFFSETS[0]))


def perm_step(h: I, l: I) -> I:
    return perm(h + l)


def fade(f):
    return f * f * f * (f * (f * 6.0 - 15.0) + 10.0)


def nlerp(t, a, b):
    return a + t * (b - a)


def grad1(h0: I, x: F) -> F:
    h = h0 & 15
    g = (1 + (h & 7)).tof()
    g = where((h & 8) != 0, -g, g)
    return g * x


def grad2(h0: I, x, y):
    h = h0 & 7
    u = where(h < 4, x, y)
    v = where(h < 4, y, x)
    return where((h & 1) != 0, -u, u) + where((h & 2) != 0, -2.0 * v, 2.0 * v)


def grad3(h0: I, x, y, z):
    h = h0 & 15
    u = where(h < 8, x, y)
    v = where(h < 4, y, where((h == 12) | (h == 14), x, z))
    return where((h & 1) != 0, -u, u) + where((h & 2) != 0, -v, v)


def grad4(h0: I, x, y, z, w):
    h = h0 & 31
    u = where(h < 24, x, y)
    v = where(h < 16, y, z)
    s = where(h < 8, z, w)
    return where((h & 1) != 0, -u, u) + where((h & 2) != 0, -v, v) + where((h & 4) != 0, -s, s)


def to_unit(n: F) -> F:
    return where(n != n, n, 0.5 + 0.5 * wclamp(n, -1.0, 1.0))


def _gnoise(dim: int, coords, periods, periodic: bool, ch: I) -> F:
    """d-dimensional gradient noise (reference ``noise._gradient``): corners in the order of
    the Warp noiselib (x fastest), lerped along x, then y, z, w."""
    L = [floor_int(c) for c in coords]
    f = [c - floor(c) for c in coords]
    off = channel_offset(ch)
    u = [fade(x) for x in f]
    grad = {1: grad1, 2: grad2, 3: grad3, 4: grad4}[dim]

    def corner(bits):
        h = perm(lattice(L[0] + bits[0], periods[0], periodic) & 255)
        for k in range(1, dim):
            h = perm_step(h, lattice(L[k] + bits[k], periods[k], periodic))
        h = perm_step(h, off)
        return grad(h, *(f[k] - float(bits[k]) for k in range(dim)))

    def level(k, bits):
        """Lerp over axis k with the higher axes fixed by ``bits``."""
        if k < 0:
            return corner(bits)
        lo = level(k - 1, bits[:k] + [0] + bits[k + 1:])
        hi = level(k - 1, bits[:k] + [1] + bits[k + 1:])
        return nlerp(u[k], lo, hi)

    if dim == 4:   # the Warp order: lerp_w over x, then y, then z, then w
        def lw(by, bz, bw):
            return nlerp(u[0], corner([0, by, bz, bw]), corner([1, by, bz, bw]))
        b00 = nlerp(u[1], lw(0, 0, 0), lw(1, 0, 0))
        b10 = nlerp(u[1], lw(0, 1, 0), lw(1, 1, 0))
        b01 = nlerp(u[1], lw(0, 0, 1), lw(1, 0, 1))
        b11 = nlerp(u[1], lw(0, 1, 1), lw(1, 1, 1))
        return float(SCALE[4]) * nlerp(u[3], nlerp(u[2], b00, b10), nlerp(u[2], b01, b11))
    return float(SCALE[dim]) * level(dim - 1, [0] * dim)


def _make(dim: int, periodic: bool):
    letters = "f" * dim + ("i" * dim if periodic else "") + "i"

    def body(*args):
        coords = list(args[:dim])
        periods = list(args[dim:2 * dim]) if periodic else [it(1)] * dim
        return to_unit(_gnoise(dim, coords, periods, periodic, args[-1]))
    body.__name__ = f"{'p' if periodic else ''}noise{dim}"
    return irfunc(letters, "f")(body)


_NOISE = {(d, p): _make(d, p) for d in (1, 2, 3, 4) for p in (False, True)}


def _coords(values) -> list:
    out = []
    for v in values:
        out += list(v) if isinstance(v, V3) else [v]
    return out


def noise(values, channel: int) -> F:
    coords = _coords(values)
    return _NOISE[(len(coords), False)](*coords, it(channel))


def pnoise(values, dim: int, channel: int) -> F:
    flat = _coords(values)
    coords, periods = flat[:dim], flat[dim:]
    return _NOISE[(dim, True)](*coords, *[noise_period(p) for p in periods], it(channel))


# ---------------------------------------------------------------------------------- cell noise, random

def word(c: F) -> I:
    return floor_int(c)


def cell_base(values) -> I:
    coords = _coords(values)
    h = it(CELL_SEEDS[len(coords)]) ^ word(coords[0])
    h = fmix32(h)
    for c in coords[1:]:
        h = fmix32(h ^ word(c))
    return h


def unit_channels(base: I) -> V3:
    return v3(*(hash_to_unit(fmix32(base ^ k)) for k in range(3)))


def cellnoise(values, triple: bool):
    base = cell_base(values)
    return unit_channels(base) if triple else hash_to_unit(fmix32(base))


def random(index: I, site: int, seed: I, triple: bool):
    h = fmix32(it(RANDOM_SEED) ^ seed)
    h = fmix32(h ^ it(site))
    base = fmix32(h ^ index)
    return unit_channels(base) if triple else hash_to_unit(fmix32(base))
