"""Data-parallel bound / cull / split (paper 5.1, after Patney and Owens 2008).

Every patch of a :class:`~runtime.geometry.patches.PatchSet` starts as one *record*
``(patch, a0, a1, b0, b1, level)``: the part ``[a0, a1] x [b0, b1]`` of its local domain.
Each iteration bounds all records of the queue in one kernel, then (scan and compact,
Harris et al. 2007) writes the two halves of every split record into the next queue and every
finished record into the dice list.  Python loops over iterations only (at most
``max_splits + 1``), never over patches or records.

The bound of a record (kernel ``bound_records``), on a K x K lattice of its domain (K = 5, or
degree + 2 up to 9 for Bezier patches of degree > 3) set 1 % inside the record's edges (an
edge may be singular: the paraboloid's dP/dv is infinite at its apex):

* **box**: camera-space box of the lattice points, padded by a *bulge* estimate, the strips
  outside the lattice, and the patch's displacement bound.  Bulge: between lattice
  neighbours h apart, a curve leaves its chord by at most ``h^2 max|P''| / 8 ~ h |T1 - T0| /
  8`` with T the record-scaled tangents at the two samples; the pad is twice the largest
  such value plus twice ``0.01 max |T|`` (the strips).
* **cull**: boxes wholly beyond ``far``, wholly nearer than ``near``, or wholly outside one
  plane of the viewing frustum (the crop window of the screen widened by ``margin_pixels``)
  are dropped.
* **eye split** (perspective): a box with ``z <= EYE_EPSILON`` somewhere and ``z > near``
  somewhere cannot be projected; it is split across the direction in which z changes most,
  and dropped at ``max_splits``.
* **size**: raster-space length along a is ``(a1 - a0) * max |d raster / da|`` over the
  lattice (the projected tangents: unlike chord lengths this sees arcs and perspective
  speed-up); ``nu = ceil(len_a / sqrt(shading_rate))`` micropolygons (>= 1), nv likewise.
  Grids of at most ``max_grid`` x ``max_grid`` are diced, larger records split in half across
  the longer direction; at ``max_splits`` they are diced with the counts clamped ("forced").

Guarantee (tests/runtime/dice/test_dice_split.py): a micropolygon edge is the chord of an
iso-line stretch of parametric length (a1 - a0) / nu, so it is at most
``sqrt(shading_rate)`` times (largest raster speed on the record) / (largest speed on its
lattice).  For smooth surfaces diced to <= 31 micropolygons that ratio is near 1: edges are
tested to stay within ``1.1 * sqrt(shading_rate)`` pixels (worst measured 1.03; the mean
edge is 0.65-0.95 of the bound, the price of sizing by the maximum speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from ..devices.warp_device import default_device, exclusive_scan, init
from . import patches as pt
from .surfaces import BEZIER, KERNEL_MODULE, PatchData, load, surface, upload

EYE_EPSILON = 1.0e-5      # camera-space z below which a point cannot be projected
MAX_LATTICE = 9
INSET = wp.constant(0.01)  # lattice samples this fraction inside the record's edges
CULL, DICE, SPLIT_A, SPLIT_B, DROP, FORCED = 0, 1, 2, 3, 4, 5     # actions = counter slots
EYE_SPLITS = 6                                                     # counter slot of eye splits
A_CULL = wp.constant(CULL)
A_DICE = wp.constant(DICE)
A_SPLIT_A = wp.constant(SPLIT_A)
A_SPLIT_B = wp.constant(SPLIT_B)
A_DROP = wp.constant(DROP)
A_FORCED = wp.constant(FORCED)
C_EYE_SPLITS = wp.constant(EYE_SPLITS)
mat_lattice = wp.types.matrix(shape=(MAX_LATTICE, 3), dtype=wp.float32)


@wp.struct
class View:
    """Camera -> raster and the culling frustum.  Raster: ``x_r = sx * x_s + ox`` with screen
    ``x_s = d x / z`` (perspective) or ``x`` (orthographic); frustum: screen x in [fl, fr],
    y in [fb, ft]."""

    persp: int
    d: float
    near: float
    far: float
    eps: float
    sx: float
    ox: float
    sy: float
    oy: float
    fl: float
    fr: float
    fb: float
    ft: float
    lens_r: float     # thin-lens radius (camera units; 0: pinhole), depth of field
    lens_zf: float    # focal distance


def make_view(camera, margin_pixels: float, lens: tuple[float, float] | None = None) -> View:
    """The :class:`View` of a :class:`runtime.ri.Camera` (its screen window, resolution, crop
    window, projection, near and far); the frustum is the crop window widened by
    ``margin_pixels`` raster pixels on every side.  ``lens`` = (radius, focal distance) of
    a thin lens (depth of field, runtime.motion): the frustum is then the union of the
    frusta seen from every lens point (see ``outside_frustum``)."""
    left, right, bottom, top = (float(v) for v in camera.screen_window)
    if right == left or top == bottom or camera.xres <= 0 or camera.yres <= 0:
        raise ValueError("camera has an empty screen window or resolution")
    v = View()
    v.persp = 1 if camera.projection == "perspective" else 0
    v.d = 1.0 / math.tan(math.radians(camera.fov) / 2.0) if v.persp else 1.0
    v.near, v.far, v.eps = float(camera.near), float(min(camera.far, 1e37)), min(EYE_EPSILON, 0.5 * float(camera.near))
    v.sx = camera.xres / (right - left)
    v.ox = -left * v.sx
    v.sy = -camera.yres / (top - bottom)
    v.oy = top * camera.yres / (top - bottom)
    x0, x1, y0, y1 = camera.crop_window
    mx, my = margin_pixels / abs(v.sx), margin_pixels / abs(v.sy)
    v.fl = left + x0 * (right - left) - mx
    v.fr = left + x1 * (right - left) + mx
    v.fb = top - y1 * (top - bottom) - my
    v.ft = top - y0 * (top - bottom) + my
    v.lens_r, v.lens_zf = (0.0, 1.0) if lens is None or not v.persp else (float(lens[0]), float(lens[1]))
    return v


@dataclass
class DiceList:
    """Records ready to dice (device arrays, one entry per grid): ``patch``, the local domain
    ``a0, a1, b0, b1`` and ``nu, nv`` micropolygons (1..max_grid).  ``stats``: ``culled``,
    ``splits`` (records split, eye splits included), ``eye_splits``, ``dropped`` (eye splits
    exhausted), ``forced`` (diced coarser than the shading rate at ``max_splits``),
    ``iterations``, ``records`` (records bounded in all)."""

    device: str
    patch: wp.array
    a0: wp.array
    a1: wp.array
    b0: wp.array
    b1: wp.array
    nu: wp.array
    nv: wp.array
    stats: dict = field(default_factory=dict)
    perspective: bool = True
    patch_data: PatchData | None = field(default=None, repr=False)    # reused by dice
    source: object = field(default=None, repr=False)                   # the PatchSet bounded
    lens: tuple | None = None        # (radius, focal distance) the records were culled with

    @property
    def count(self) -> int:
        return int(self.patch.shape[0])

    def numpy(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name).numpy() for name in
                ("patch", "a0", "a1", "b0", "b1", "nu", "nv")}


# ------------------------------------------------------------------------------ kernels

@wp.func
def raster_speed(view: View, P: wp.vec3, T: wp.vec3):
    """|d raster / dt| for a camera-space tangent T at P (Jacobian of the projection)."""
    if view.persp != 0:
        z = wp.max(P[2], view.eps)
        dx = view.sx * view.d * (T[0] * z - P[0] * T[2]) / (z * z)
        dy = view.sy * view.d * (T[1] * z - P[1] * T[2]) / (z * z)
        m = wp.max(wp.abs(dx), wp.abs(dy))
        if m == 0.0:
            return 0.0
        return m * wp.sqrt((dx / m) * (dx / m) + (dy / m) * (dy / m))
    return wp.sqrt(view.sx * view.sx * T[0] * T[0] + view.sy * view.sy * T[1] * T[1])


@wp.func
def outside_plane(cx: float, cz: float, lo: wp.vec3, hi: wp.vec3, axis: int, off: float):
    """Whether ``cx * p[axis] + cz * p.z + off < 0`` on the whole box [lo, hi]."""
    mx = wp.max(cx * lo[axis], cx * hi[axis]) + wp.max(cz * lo[2], cz * hi[2]) + off
    return mx < 0.0


@wp.func
def outside_side(view: View, cx: float, cz: float, lo: wp.vec3, hi: wp.vec3, axis: int):
    """Outside one side of the lens frustum: through lens point L (|L| <= R, focus zf) the
    side's plane ``cx p + cz z >= 0`` becomes ``cx p + cz z + |cx| R |z / zf - 1| >= 0``
    at best; a box wholly outside both linear planes ``... +- |cx| R (z / zf - 1)`` is outside
    for every L."""
    k = wp.abs(cx) * view.lens_r
    return (outside_plane(cx, cz + k / view.lens_zf, lo, hi, axis, -k)
            and outside_plane(cx, cz - k / view.lens_zf, lo, hi, axis, k))


@wp.func
def outside_frustum(view: View, lo: wp.vec3, hi: wp.vec3):
    if view.persp != 0 and view.lens_r > 0.0:
        return (outside_side(view, view.d, -view.fl, lo, hi, 0)
                or outside_side(view, -view.d, view.fr, lo, hi, 0)
                or outside_side(view, view.d, -view.fb, lo, hi, 1)
                or outside_side(view, -view.d, view.ft, lo, hi, 1))
    if view.persp != 0:     # inside: fl z <= d x <= fr z (and the same for y)
        return (outside_plane(view.d, -view.fl, lo, hi, 0, 0.0)
                or outside_plane(-view.d, view.fr, lo, hi, 0, 0.0)
                or outside_plane(view.d, -view.fb, lo, hi, 1, 0.0)
                or outside_plane(-view.d, view.ft, lo, hi, 1, 0.0))
    return (hi[0] < view.fl or lo[0] > view.fr or hi[1] < view.fb or lo[1] > view.ft)


@wp.func
def lattice_size(pd: PatchData, i: int):
    k = 5
    if pd.kind[i] == BEZIER:
        deg = pd.degree[i]
        k = wp.min(wp.max(wp.max(deg[0], deg[1]) + 2, 5), 9)
    return k


@wp.func
def record_lattice(pd: PatchData, view: View, i: int, a0: float, ea: float, b0: float, eb: float,
                   disp: float):
    """The record's padded camera-space box (lo, hi) and its largest raster speeds and z
    changes along a and b, from its K x K inset lattice (module docstring: box, size).
    Shared by ``bound_records`` and ``record_bounds.record_raster_bounds`` so the scheduler
    plans with exactly the box the splitter culled with."""
    K = lattice_size(pd, i)
    # Samples sit INSET inside the record's edges: a parametrisation may be singular on an
    # edge (paraboloid apex: dP/dv infinite), which would make every size estimate infinite.
    h = (1.0 - 2.0 * INSET) / float(K - 1)
    lo = wp.vec3(1.0e30)
    hi = wp.vec3(-1.0e30)
    tmax = wp.vec3(0.0)
    bul = wp.vec3(0.0)
    speed_a = float(0.0)
    speed_b = float(0.0)
    dz_a = float(0.0)
    dz_b = float(0.0)
    prev_tb = mat_lattice()
    for j in range(K):
        b = b0 + eb * (INSET + float(j) * h)
        prev_ta = wp.vec3(0.0)
        for k in range(K):
            P, pa, pb = surface(pd, i, a0 + ea * (INSET + float(k) * h), b)
            lo = wp.min(lo, P)
            hi = wp.max(hi, P)
            ta = pa * ea
            tb = pb * eb
            tmax = wp.max(tmax, wp.max(wp.vec3(wp.abs(ta[0]), wp.abs(ta[1]), wp.abs(ta[2])), wp.vec3(wp.abs(tb[0]), wp.abs(tb[1]), wp.abs(tb[2]))))
            speed_a = wp.max(speed_a, raster_speed(view, P, ta))
            speed_b = wp.max(speed_b, raster_speed(view, P, tb))
            dz_a = wp.max(dz_a, wp.abs(ta[2]))
            dz_b = wp.max(dz_b, wp.abs(tb[2]))
            if k > 0:
                dd = ta - prev_ta
                bul = wp.max(bul, h * wp.vec3(wp.abs(dd[0]), wp.abs(dd[1]), wp.abs(dd[2])))
            if j > 0:
                de = tb - prev_tb[k]
                bul = wp.max(bul, h * wp.vec3(wp.abs(de[0]), wp.abs(de[1]), wp.abs(de[2])))
            prev_ta = ta
            prev_tb[k] = tb
    # Per axis (a wide flat patch must not get a z pad as large as its width, or it reaches
    # past the eye and is eye-split forever): chord bulge (twice h |dT| / 8), the INSET
    # strips (twice INSET |T|), the displacement bound.
    pad = 0.25 * bul + 2.0 * INSET * tmax + wp.vec3(disp)
    lo = lo - pad
    hi = hi + pad
    return lo, hi, speed_a, speed_b, dz_a, dz_b


@wp.kernel(module=KERNEL_MODULE)
def bound_records(pd: PatchData, view: View,
                  rec_patch: wp.array(dtype=wp.int32), rec_a0: wp.array(dtype=wp.float32),
                  rec_a1: wp.array(dtype=wp.float32), rec_b0: wp.array(dtype=wp.float32),
                  rec_b1: wp.array(dtype=wp.float32), rec_level: wp.array(dtype=wp.int32),
                  rate: wp.array(dtype=wp.float32), disp: wp.array(dtype=wp.float32),
                  max_grid: int, max_splits: int,
                  action: wp.array(dtype=wp.int32), out_nu: wp.array(dtype=wp.int32),
                  out_nv: wp.array(dtype=wp.int32), n_children: wp.array(dtype=wp.int32),
                  n_dice: wp.array(dtype=wp.int32), stats: wp.array(dtype=wp.int32)):
    """One record: bound it and decide cull / dice / split / drop (module docstring)."""
    r = wp.tid()
    i = rec_patch[r]
    a0 = rec_a0[r]
    b0 = rec_b0[r]
    ea = rec_a1[r] - a0
    eb = rec_b1[r] - b0
    lo, hi, speed_a, speed_b, dz_a, dz_b = record_lattice(pd, view, i, a0, ea, b0, eb, disp[i])
    act = A_CULL
    nu = int(0)
    nv = int(0)
    level = rec_level[r]
    finite = wp.isfinite(lo) and wp.isfinite(hi) and wp.isfinite(speed_a) and wp.isfinite(speed_b)
    if not finite or hi[2] < view.near or lo[2] > view.far or outside_frustum(view, lo, hi):
        act = A_CULL
    elif view.persp != 0 and lo[2] <= view.eps:
        act = A_DROP
        if level < max_splits:
            wp.atomic_add(stats, C_EYE_SPLITS, 1)
            act = A_SPLIT_A
            if dz_b > dz_a:
                act = A_SPLIT_B
    else:
        nu = int(wp.ceil(wp.min(speed_a / rate[i], 1.0e6)))
        nv = int(wp.ceil(wp.min(speed_b / rate[i], 1.0e6)))
        nu = wp.max(nu, 1)
        nv = wp.max(nv, 1)
        if nu <= max_grid and nv <= max_grid:
            act = A_DICE
        elif level >= max_splits:
            act = A_FORCED
            nu = wp.min(nu, max_grid)
            nv = wp.min(nv, max_grid)
        elif speed_a >= speed_b:
            act = A_SPLIT_A
        else:
            act = A_SPLIT_B
    action[r] = act
    out_nu[r] = nu
    out_nv[r] = nv
    n_children[r] = 0
    n_dice[r] = 0
    if act == A_SPLIT_A or act == A_SPLIT_B:
        n_children[r] = 2
    if act == A_DICE or act == A_FORCED:
        n_dice[r] = 1
    wp.atomic_add(stats, act, 1)


@wp.kernel(module=KERNEL_MODULE)
def emit_records(rec_patch: wp.array(dtype=wp.int32), rec_a0: wp.array(dtype=wp.float32),
                 rec_a1: wp.array(dtype=wp.float32), rec_b0: wp.array(dtype=wp.float32),
                 rec_b1: wp.array(dtype=wp.float32), rec_level: wp.array(dtype=wp.int32),
                 action: wp.array(dtype=wp.int32), nu: wp.array(dtype=wp.int32),
                 nv: wp.array(dtype=wp.int32), child_off: wp.array(dtype=wp.int32),
                 dice_off: wp.array(dtype=wp.int32),
                 c_patch: wp.array(dtype=wp.int32), c_a0: wp.array(dtype=wp.float32),
                 c_a1: wp.array(dtype=wp.float32), c_b0: wp.array(dtype=wp.float32),
                 c_b1: wp.array(dtype=wp.float32), c_level: wp.array(dtype=wp.int32),
                 d_patch: wp.array(dtype=wp.int32), d_a0: wp.array(dtype=wp.float32),
                 d_a1: wp.array(dtype=wp.float32), d_b0: wp.array(dtype=wp.float32),
                 d_b1: wp.array(dtype=wp.float32), d_nu: wp.array(dtype=wp.int32),
                 d_nv: wp.array(dtype=wp.int32)):
    """Write the halves of split records and the finished records at their scanned offsets."""
    r = wp.tid()
    act = action[r]
    p = rec_patch[r]
    a0 = rec_a0[r]
    a1 = rec_a1[r]
    b0 = rec_b0[r]
    b1 = rec_b1[r]
    if act == A_SPLIT_A or act == A_SPLIT_B:
        o = child_off[r]
        for c in range(2):
            c_patch[o + c] = p
            c_level[o + c] = rec_level[r] + 1
            c_a0[o + c] = a0
            c_a1[o + c] = a1
            c_b0[o + c] = b0
            c_b1[o + c] = b1
        if act == A_SPLIT_A:
            m = 0.5 * (a0 + a1)
            c_a1[o] = m
            c_a0[o + 1] = m
        else:
            m = 0.5 * (b0 + b1)
            c_b1[o] = m
            c_b0[o + 1] = m
    elif act == A_DICE or act == A_FORCED:
        o = dice_off[r]
        d_patch[o] = p
        d_a0[o] = a0
        d_a1[o] = a1
        d_b0[o] = b0
        d_b1[o] = b1
        d_nu[o] = nu[r]
        d_nv[o] = nv[r]


# ------------------------------------------------------------------------------- driver

_RECORD = (("patch", wp.int32), ("a0", wp.float32), ("a1", wp.float32), ("b0", wp.float32),
           ("b1", wp.float32))


def _per_patch(values, n: int, name: str, default: float, positive: bool) -> np.ndarray:
    if values is None:
        return np.full(n, default, np.float32)
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} needs one finite value per patch ({n}), got shape {arr.shape}")
    if np.any(arr <= 0.0 if positive else arr < 0.0):
        raise ValueError(f"{name} must be {'positive' if positive else 'non-negative'}")
    return arr.astype(np.float32)


def split_and_bound(ps: pt.PatchSet, camera, shading_rate, device: str | None = None,
                    max_grid: int = 31, max_splits: int = 24, displacement_bound=None,
                    margin_pixels: float | None = None,
                    lens: tuple[float, float] | None = None) -> DiceList:
    """Bound, cull and split every patch of ``ps`` until each piece is a grid of at most
    ``max_grid`` x ``max_grid`` micropolygons no larger than ``shading_rate`` pixels.

    Pre: ``ps`` valid; ``shading_rate`` one positive value per patch (or a scalar);
    ``displacement_bound`` per patch, camera-space, >= 0 (default 0); ``margin_pixels``
    defaults to half the camera's larger filter width.  Post: a :class:`DiceList` on ``device``
    in a deterministic order, after at most ``max_splits + 1`` iterations (``device``: a
    Warp device, default :func:`~runtime.devices.default_device`).
    """
    wp = init()
    device = default_device(device)
    if max_grid < 1 or max_splits < 0:
        raise ValueError("max_grid must be >= 1 and max_splits >= 0")
    n = ps.n
    rate = np.sqrt(_per_patch(shading_rate, n, "shading_rate", 1.0, True))
    disp = _per_patch(displacement_bound, n, "displacement_bound", 0.0, False)
    if margin_pixels is None:
        margin_pixels = 0.5 * max(camera.filter_widths)
    view = make_view(camera, float(margin_pixels), lens)
    stats = {"culled": 0, "splits": 0, "eye_splits": 0, "dropped": 0, "forced": 0,
             "iterations": 0, "records": 0}
    if n == 0:
        return _empty(device, stats, bool(view.persp))
    load(device)
    pd = upload(ps, bool(view.persp), device)
    rate_d = wp.array(rate, dtype=wp.float32, device=device)
    disp_d = wp.array(disp, dtype=wp.float32, device=device)
    rec = [wp.array(np.arange(n, dtype=np.int32), dtype=wp.int32, device=device)]
    rec += [wp.full(n, v, dtype=wp.float32, device=device) for v in (0.0, 1.0, 0.0, 1.0)]
    rec.append(wp.zeros(n, dtype=wp.int32, device=device))
    counters = wp.zeros(8, dtype=wp.int32, device=device)
    pieces = []
    while rec[0].shape[0] and stats["iterations"] <= max_splits:
        m = rec[0].shape[0]
        stats["iterations"] += 1
        stats["records"] += m
        scratch = [wp.empty(m, dtype=wp.int32, device=device) for _ in range(5)]
        action, nu, nv, n_children, n_dice = scratch
        wp.launch(bound_records, dim=m, device=device,
                  inputs=[pd, view, *rec, rate_d, disp_d, int(max_grid), int(max_splits),
                          action, nu, nv, n_children, n_dice, counters])
        child_off, children = exclusive_scan(n_children)
        dice_off, diced = exclusive_scan(n_dice)
        nxt = [wp.empty(children, dtype=t, device=device) for _, t in _RECORD]
        nxt.append(wp.empty(children, dtype=wp.int32, device=device))
        out = [wp.empty(diced, dtype=t, device=device) for _, t in _RECORD]
        out += [wp.empty(diced, dtype=wp.int32, device=device) for _ in range(2)]
        wp.launch(emit_records, dim=m, device=device,
                  inputs=[*rec, action, nu, nv, child_off, dice_off, *nxt, *out])
        pieces.append(out)
        rec = nxt
    c = counters.numpy()
    stats.update(culled=int(c[CULL]), splits=int(c[SPLIT_A] + c[SPLIT_B]),
                 eye_splits=int(c[EYE_SPLITS]), dropped=int(c[DROP]), forced=int(c[FORCED]))
    return DiceList(device, *_concat(pieces, device), stats=stats,
                    perspective=bool(view.persp), patch_data=pd, source=ps, lens=lens)


def _concat(pieces: list[list], device: str) -> list:
    """Join the per-iteration dice arrays (device copies, one per iteration and field)."""
    total = sum(p[0].shape[0] for p in pieces)
    dtypes = [t for _, t in _RECORD] + [wp.int32, wp.int32]
    joined = [wp.empty(total, dtype=t, device=device) for t in dtypes]
    offset = 0
    for piece in pieces:
        count = piece[0].shape[0]
        if count:
            for dst, src in zip(joined, piece):
                wp.copy(dst, src, offset, 0, count)
        offset += count
    return joined


def _empty(device: str, stats: dict, perspective: bool) -> DiceList:
    z = [wp.empty(0, dtype=t, device=device) for _, t in _RECORD]
    return DiceList(device, *z, wp.empty(0, dtype=wp.int32, device=device),
                    wp.empty(0, dtype=wp.int32, device=device), stats=stats,
                    perspective=perspective)
