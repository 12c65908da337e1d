"""The two motion blur / depth of field methods on top of the Reyes stages.

``accumulate`` (paper 5.5, after Haeberli and Akeley 1990): for each of the T distinct values
``(t, lens)`` of the prototype pattern the primitives are interpolated at ``t``, converted,
split, diced, shaded and sampled through lens position ``lens``, writing only the
subpixels whose value is that one; then the usual composite and filter.  Exact for any
shading, T times the work.

``stochastic`` (the default; Apodaca 2000, PRMan): each grid is diced at every time knot of
the frame (same records, so vertex i of every knot is the same surface point), shaded once at
shutter open, and sampled in (x, y, t, u, v) by :mod:`runtime.sampling.motion_sample`;
displacement is carried to the other knots as the shutter-open offset.  The bounds the
splitter culls with and the schedulers plan with include the sweep and the circle of
confusion (:func:`motion_pads`, :func:`swept_extents`).

Both use the same pattern, so for shading that does not depend on time they converge to the
same image.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from . import evaluate
from .pattern import MAX_VALUES, Pattern, pattern_for

METHODS = ("stochastic", "accumulate")


class MotionError(ValueError):
    """A bad motion option (one line)."""


@dataclass
class MovingSamples:
    """What a :class:`ShadedBatch` carries to be sampled in (x, y, t, lens): ``P`` the
    camera positions at every knot (Warp vec3, knot-major), ``knots`` their times, the
    ``pattern``, the thin lens (``lens_radius`` 0: pinhole) and ``only`` (value index the
    batch may write, -1: all)."""

    P: object
    knots: tuple
    pattern: Pattern
    lens_radius: float
    focal_distance: float
    only: int = -1


@dataclass
class MotionSetup:
    """A frame's motion: method, time knots, pattern, lens, and (stochastic) the patch sets at
    every knot (index 0: the prepared, shutter-open patches)."""

    method: str
    knots: tuple
    pattern: Pattern
    lens_radius: float
    focal_distance: float
    sets: list = field(default_factory=list)          # per primitive-set, per knot (stochastic)
    knot_patches: list = field(default_factory=list)
    moving: bool = False
    only: int = -1            # accumulate: the value being rendered (-1: all)

    @property
    def lens(self) -> tuple[float, float] | None:
        """(radius, focal distance) for the splitter's lens frustum, None for a pinhole."""
        return (self.lens_radius, self.focal_distance) if self.lens_radius > 0 else None

    # -- stochastic hooks (Frame.dice / Frame.shade) ---------------------------------------
    def dice_knots(self, grids, dice_list, device):
        """Add the grids' P at knots 1.. as arrays "__P1", "__P2", ... (gathered with the
        grids by select()).  Nothing for accumulate or a single knot."""
        if self.method != "stochastic" or len(self.knots) < 2 or not grids.grids:
            return grids
        from runtime.geometry.dice import dice
        for k in range(1, len(self.knots)):
            grids.arrays[f"__P{k}"] = dice(self.knot_patches[k], dice_list, device).arrays["P"]
        return grids

    def attach(self, shaded, host: dict, out: dict, device) -> None:
        """Give a shaded batch its per-knot positions: knot 0 the shaded (displaced) P, knot
        k the diced P at k plus the shutter-open displacement."""
        import warp as wp
        P0 = np.asarray(out.get("P", host["P"]), np.float64).reshape(-1, 3)
        rows = [P0]
        if self.method == "stochastic":
            offset = P0 - np.asarray(host["P"], np.float64).reshape(-1, 3)
            for k in range(1, len(self.knots)):
                rows.append(np.asarray(host[f"__P{k}"], np.float64).reshape(-1, 3) + offset)
        Pm = np.ascontiguousarray(np.concatenate(rows).astype(np.float32))
        knots = self.knots if self.method == "stochastic" else (self.knots[0],)
        P = wp.array(Pm, dtype=wp.vec3, device=device)
        shaded.arrays["__Pm"] = P          # with the batch's arrays: the schedulers' accounting sees it
        shaded.motion = MovingSamples(P, knots, self.pattern, self.lens_radius,
                                      self.focal_distance, self.only)


def method_of(scene, requested: str | None) -> str:
    """The motion method: ``requested`` (render(motion=...), --motion), else ``Option
    "render" "string motionmethod"``, else "stochastic"."""
    if requested is None:
        pv = (scene.options or {}).get(("render", "motionmethod"))
        if pv is not None:
            requested = str(np.asarray(pv.values, dtype=object).reshape(-1)[0])
    requested = requested or "stochastic"
    if requested not in METHODS:
        raise MotionError(f'unknown motion method "{requested}" (expected stochastic or accumulate)')
    return requested


def lens_of(camera) -> tuple[float, float]:
    """(lens radius, focal distance): RISpec radius = focallength / (2 fstop); (0, 1) for a
    pinhole or an orthographic camera."""
    if not camera.depth_of_field or camera.projection != "perspective" or camera.focal_length <= 0:
        return 0.0, 1.0
    return float(camera.focal_length) / (2.0 * float(camera.fstop)), float(camera.focal_distance)


def setup(scene, sets: list, requested: str | None = None) -> MotionSetup | None:
    """The frame's :class:`MotionSetup`, or None for a static frame (nothing moves inside an
    open shutter and no depth of field): such frames take the static path unchanged.
    ``sets``: the shutter-open PatchSet of every converted primitive (prepare's list)."""
    method = method_of(scene, requested)
    knots = evaluate.knots(scene)
    radius, zf = lens_of(scene.camera)
    if len(knots) < 2 and radius == 0.0:
        return None
    max_values = MAX_VALUES
    pv = (scene.options or {}).get(("render", "motionsamples"))
    if pv is not None:
        max_values = max(1, int(np.asarray(pv.values).reshape(-1)[0]))
    ms = MotionSetup(method, knots, pattern_for(scene.camera, max_values), radius, zf,
                     sets=list(sets), moving=len(knots) > 1)
    if method == "stochastic":
        from runtime.geometry.patches import concat
        ms.knot_patches = [None] + [concat([_set_at(scene, s, t) for s in sets]) for t in knots[1:]]
    return ms


def _set_at(scene, ps, t: float):
    """The PatchSet of the primitive of ``ps`` at time ``t`` (``ps`` itself when static)."""
    from runtime.geometry.convert import to_patches
    if not ps.n:
        return ps
    index = int(ps.prim[0])
    prim = scene.primitives[index]
    if not evaluate.is_moving(prim):
        return ps
    out = to_patches(evaluate.at_time(prim, t), index)
    if out.n != ps.n or out.cp.shape != ps.cp.shape:
        raise MotionError(f"{prim.kind}: its motion samples convert to different patches")
    return out


# -- bounds -------------------------------------------------------------------------------

def _camera_points(ps) -> tuple[np.ndarray, np.ndarray]:
    """Per patch a camera-space bounding sphere (centre (n, 3), radius (n,)) of its control
    points (Bezier, ribbons, points: hull of the control net; quadrics: a ball holding the
    quadric in object space, transformed)."""
    from runtime.geometry import patches as pt
    n = ps.n
    centre, radius = np.zeros((n, 3)), np.zeros(n)
    counts = pt.control_counts(ps.kind, ps.degree)
    for i in range(n):
        X = ps.xform[i]
        if counts[i]:
            cp = ps.cp[ps.cp_start[i]:ps.cp_start[i] + counts[i]]
            p = cp[:, :3] / cp[:, 3:4]
            q = np.hstack([p, np.ones((p.shape[0], 1))]) @ X
            q = q[:, :3] / q[:, 3:4]
            lo, hi = q.min(0), q.max(0)
            extra = float(np.max(np.abs(ps.quadric[i, :1]))) if ps.kind[i] in (pt.RIBBON, pt.POINT) else 0.0
            if ps.kind[i] == pt.RIBBON:
                extra = max(extra, float(np.max(np.abs(ps.vertex.get("width", np.ones((1, 1)))))))
            centre[i], radius[i] = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo)) + extra
        else:
            q = np.abs(ps.quadric[i])
            used = {pt.SPHERE: 3, pt.CONE: 2, pt.CYLINDER: 3, pt.HYPERBOLOID: 6,
                    pt.PARABOLOID: 3, pt.DISK: 2}.get(int(ps.kind[i]))
            r = float(q[0] + q[1]) if used is None else float(np.linalg.norm(q[:used]))
            centre[i] = X[3, :3]
            radius[i] = r * float(np.linalg.norm(X[:3, :3], 2))
    return centre, radius


def motion_pads(ms: MotionSetup, patches) -> np.ndarray:
    """Per patch the camera-space distance its surface may move from shutter open (added to
    its displacement bound: the splitter's box and the scheduler's record bounds then hold
    the sweep).  The circle of confusion is the split View's lens (``split.outside_frustum``,
    ``record_bounds``)."""
    pad = np.zeros(patches.n)
    if ms.method != "stochastic" or not ms.moving:
        return pad          # accumulate splits the patches at each value's own time
    c0, r0 = _camera_points(patches)
    for k in range(1, len(ms.knot_patches)):
        ck, rk = _camera_points(ms.knot_patches[k])
        pad = np.maximum(pad, np.linalg.norm(ck - c0, axis=1) + np.abs(rk - r0))
    return pad


def swept_extents(batch, camera, cuts: np.ndarray):
    """Raster (x0, x1, y0, y1) per grid of a shaded batch (grids starting at ``cuts``): of its
    P, or for a moving / defocused batch of every knot's P grown by the circle of confusion."""
    from runtime.ri import transforms as xf
    to_raster = np.asarray(camera.camera_to_raster())
    mv = getattr(batch, "motion", None)
    if mv is None:
        P = batch.arrays["P"].numpy().astype(np.float64)
        R = xf.transform_points(P, to_raster)
        return (np.minimum.reduceat(R[:, 0], cuts), np.maximum.reduceat(R[:, 0], cuts),
                np.minimum.reduceat(R[:, 1], cuts), np.maximum.reduceat(R[:, 1], cuts))
    Pm = mv.P.numpy().astype(np.float64)
    n = Pm.shape[0] // len(mv.knots)
    out = None
    for k in range(len(mv.knots)):
        P = Pm[k * n:(k + 1) * n]
        R = xf.transform_points(P, to_raster)
        grow = np.zeros(n)
        if mv.lens_radius > 0:
            z = np.maximum(P[:, 2], 1e-20)
            grow = mv.lens_radius * np.abs(1.0 / mv.focal_distance - 1.0 / z)
        gx, gy = grow * abs(to_raster[0, 0]), grow * abs(to_raster[1, 1])
        e = (np.minimum.reduceat(R[:, 0] - gx, cuts), np.maximum.reduceat(R[:, 0] + gx, cuts),
             np.minimum.reduceat(R[:, 1] - gy, cuts), np.maximum.reduceat(R[:, 1] + gy, cuts))
        out = e if out is None else (np.minimum(out[0], e[0]), np.maximum(out[1], e[1]),
                                     np.minimum(out[2], e[2]), np.maximum(out[3], e[3]))
    return out


# -- the accumulate method ------------------------------------------------------------------

def render_accumulate(frame, max_grid: int = 31) -> dict:
    """The paper's method over the whole frame (one framebuffer): per value k of the
    pattern, the scene at time t_k, through lens position k, sampled into value k's
    subpixels only.  Returns the resolved images."""
    from runtime.geometry.dice import dice
    from runtime.geometry.patches import concat
    from runtime.geometry.split import split_and_bound
    from runtime.sampling.framebuffer import Framebuffer
    ms, scene = frame.motion, frame.scene
    camera = scene.camera
    fb = Framebuffer(camera, frame.channels, frame.device, seed=0)
    rates_all = np.array([p.attributes.shading_rate for p in scene.primitives], np.float64)
    base_margin = max(camera.filter_widths) * 0.5 + 1.0
    from runtime.renderer import _displacement_bound
    for k in range(ms.pattern.count):
        t = float(ms.pattern.values[k, 0]) if ms.moving else ms.knots[0]
        t0 = _time.perf_counter()
        patches = concat([_set_at(scene, s, t) for s in ms.sets]) if ms.moving else frame.patches
        frame.add_time("convert", t0)
        if not patches.n:
            continue
        t0 = _time.perf_counter()
        disp = np.array([_displacement_bound(scene.primitives[i]) for i in patches.prim], np.float64)
        dl = split_and_bound(patches, camera, rates_all[patches.prim], frame.device,
                             displacement_bound=disp, margin_pixels=base_margin,
                             max_grid=max_grid, lens=ms.lens)
        frame.add_time("split", t0)
        if not dl.count:
            continue
        t0 = _time.perf_counter()
        grids = dice(patches, dl, frame.device)
        frame.add_time("dice", t0)
        frame.counters["grids"] += grids.grids
        frame.counters["micropolygons"] += grids.micropolygons
        ms.only = k
        try:
            for shaded, _ in frame.shade(grids, None, np.arange(dl.count)):
                shaded.motion.knots = (t,)
                t1 = _time.perf_counter()
                fb.add(shaded)
                frame.add_time("sample", t1)
        finally:
            ms.only = -1
    t0 = _time.perf_counter()
    images = fb.resolve()
    frame.add_time("resolve", t0)
    frame.counters.update(getattr(fb, "stats", {}))
    return images
