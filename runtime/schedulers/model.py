"""The memory model of the schedulers (paper 4 and 5.3): bytes of each stage's data.

Every size here is derived from what the stage modules actually allocate, so that a region,
sublist or sampling region the schedulers dispatch really fits:

* dicing (runtime/geometry/dice.py): per vertex the vec3 P, dPdu, dPdv, Ng, N and the float
  u, v, du, dv, s, t, plus one float32 column per primitive-variable component, retained
  until the end of the region (paper 4: "micropolygons ... need to be retained until the
  end of the Reyes pipeline"); while dicing also la, lb (float32) and vpatch (int32) per
  vertex and the count/offset int32 pair per grid;
* shading (rslc/backends/{warp,opencl}/device.py): one buffer per kernel slot of the
  compiled :class:`~rslc.backends.base.Artifact` -- varying inputs and outputs and temps per
  vertex, "grid"-role temps and uniform outputs per grid, uniform inputs once -- plus the
  runner's layout (vertex -> grid int32; start, nu, nv int32 per grid);
* sampling (runtime/sampling/framebuffer.py and runtime/composite/): per subpixel the 64-bit
  z-buffer key, the opaque depth, matte and K packed channel columns, and at compositing the
  per-subpixel first/count, the composited K columns and depth; per sample record the
  subpixel, depth, matte and K columns (the record arrays grow by doubling: see
  ``FramebufferCost.per_sample``) and the sort's int64 keys, int32 order, heads, segments.

All functions are vectorised over records (numpy int64 results, no Python loops over items).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

FLOAT = 4                        # float32 / int32 bytes
GEOMETRY_CHANNELS = (("P", 3), ("dPdu", 3), ("dPdv", 3), ("Ng", 3), ("N", 3),
                     ("u", 1), ("v", 1), ("du", 1), ("dv", 1), ("s", 1), ("t", 1))
# Primitive variables the dicer folds into the geometric channels (dice.py: "N" replaces the
# copy of Ng, "s"/"t" and "st" become s, t) or never interpolates (the surface itself).
FOLDED_PRIMVARS = frozenset({"N", "s", "t", "st", "P", "Pw", "Ng", "dPdu", "dPdv", "u", "v",
                             "du", "dv"})
DICE_SCRATCH_PER_VERTEX = 3 * FLOAT      # la, lb, vpatch: live only while dicing
DICE_PER_GRID = 2 * FLOAT                # vertex counts and offsets (exclusive scan)
Z_KEY = 8                                # 64-bit depth << 32 | micropolygon id
# The sampling kernels widen every micropolygon by eps = 1e-3 + 2.5e-7 * region size in
# subpixels (framebuffer.py); 0.05 covers regions up to 2e5 subpixels across.
SAMPLE_EPS = 0.05


def _widths(primvars: Sequence[tuple[str, int]]) -> int:
    total, seen = 0, set()
    for entry in primvars:
        if not isinstance(entry, (tuple, list)) or len(entry) != 2:
            raise ValueError(f"primitive variable {entry!r} is not (name, width)")
        name, width = entry
        if not isinstance(width, (int, np.integer)) or isinstance(width, bool) or width <= 0:
            raise ValueError(f'primitive variable "{name}": width {width!r} must be a positive integer')
        if name in seen:
            raise ValueError(f'primitive variable "{name}" listed twice')
        seen.add(name)
        if name not in FOLDED_PRIMVARS:
            total += int(width)
    return total


def vertex_bytes(primvars: Sequence[tuple[str, int]] = ()) -> int:
    """Bytes per diced vertex retained after dicing: the geometric channels (84 bytes) plus
    4 per component of each primitive variable not folded into them (``FOLDED_PRIMVARS``).
    ``primvars``: (name, components) pairs, e.g. ``[("Cs", 3), ("st", 2)]``."""
    return FLOAT * (sum(w for _, w in GEOMETRY_CHANNELS) + _widths(primvars))


def _counts(nu, nv, what: str) -> tuple[np.ndarray, np.ndarray]:
    nu = np.asarray(nu, dtype=np.int64).reshape(-1)
    nv = np.asarray(nv, dtype=np.int64).reshape(-1)
    if nu.shape != nv.shape:
        raise ValueError(f"{what}: nu has {nu.size} entries, nv {nv.size}")
    if nu.size and (nu.min() < 1 or nv.min() < 1):
        raise ValueError(f"{what}: grids need at least 1 x 1 micropolygons")
    return nu, nv


def grid_vertices(nu, nv) -> np.ndarray:
    """Vertices of each diced grid: (nu + 1) (nv + 1).  ``nu``, ``nv``: micropolygons per
    row / column (the DiceList convention; GridBatch stores vertices, nu + 1)."""
    nu, nv = _counts(nu, nv, "grid_vertices")
    return (nu + 1) * (nv + 1)


def grid_bytes(nu, nv, primvars: Sequence[tuple[str, int]] = ()) -> np.ndarray:
    """Exact retained bytes of each diced grid (int64 per record): vertices x vertex_bytes."""
    return grid_vertices(nu, nv) * vertex_bytes(primvars)


def dice_peak_bytes(nu, nv, primvars: Sequence[tuple[str, int]] = ()) -> np.ndarray:
    """Bytes of each record while its region is diced: the retained grid plus the dicer's
    scratch (la, lb, vpatch per vertex; count and offset per grid).  A primvar "st" adds
    its transient 2-column buffer (dice.py splits it into s and t)."""
    verts = grid_vertices(nu, nv)
    st = sum(int(w) for name, w in primvars if name == "st")
    return verts * (vertex_bytes(primvars) + DICE_SCRATCH_PER_VERTEX + FLOAT * st) + DICE_PER_GRID


@dataclass(frozen=True)
class ShadingCost:
    """Bytes one shader execution allocates: ``per_vertex`` x vertices + ``per_grid`` x grids
    + ``fixed`` (paper 4: "the temporary data size is always linear to the number of
    micropolygons ... the exact coefficients are different for different shaders")."""

    per_vertex: int
    per_grid: int = 0
    fixed: int = 0

    def __post_init__(self) -> None:
        for name in ("per_vertex", "per_grid", "fixed"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value < 0:
                raise ValueError(f"ShadingCost: {name} must be an integer >= 0, not {value!r}")

    def bytes(self, vertices, grids=1):
        """Bytes to shade ``vertices`` in ``grids`` grids at once (scalars or arrays)."""
        return (np.asarray(vertices, np.int64) * self.per_vertex
                + np.asarray(grids, np.int64) * self.per_grid + self.fixed)

    @staticmethod
    def of(artifact, extra_per_vertex: int = 0) -> "ShadingCost":
        """The cost of running ``artifact`` (a compiled :class:`rslc.backends.base.Artifact`)
        as the Warp and OpenCL runners allocate it (module docstring).  ``extra_per_vertex``
        adds what the caller keeps live per shaded vertex besides the kernel buffers (e.g.
        the gathered grid copy of ``GridBatch.select``: ``vertex_bytes(primvars)``)."""
        # layout arrays (vgrid per vertex; gstart, gnu, gnv, seed, uniform row per grid); loop flags
        per_vertex, per_grid, fixed = FLOAT, 5 * FLOAT, FLOAT
        packed = (getattr(artifact, "meta", None) or {}).get("packed_size")
        if packed is not None:   # Warp: uniform inputs and grid temporaries in four buffers
            for buffer, size in packed.items():
                if buffer.startswith("u_") and size:
                    per_grid += FLOAT * int(size)
                else:
                    fixed += FLOAT * max(1, int(size))
        for group in ("inputs", "outputs", "temps"):
            for slot in getattr(artifact, group):
                width = int(slot.width)
                if width < 0:
                    raise ValueError(f'artifact slot "{slot.name}" has width {width}')
                if packed is not None and ((group == "inputs" and not slot.varying)
                                           or (group == "temps" and slot.role == "grid")):
                    continue
                if group == "temps":
                    if slot.role == "grid":
                        per_grid += FLOAT * width
                    else:                      # temps are per vertex even when uniform
                        per_vertex += FLOAT * width
                elif slot.varying:
                    per_vertex += FLOAT * width
                elif group == "outputs":
                    per_grid += FLOAT * width
                else:
                    fixed += FLOAT * max(1, width)
        return ShadingCost(per_vertex + int(extra_per_vertex), per_grid, fixed)


def _bounds(bounds, what: str) -> np.ndarray:
    b = np.asarray(bounds, dtype=np.float64)
    if b.ndim != 2 or b.shape[1] != 4:
        raise ValueError(f"{what}: bounds must be (n, 4) x0, x1, y0, y1, not shape {b.shape}")
    if not np.isfinite(b).all():
        raise ValueError(f"{what}: bounds must be finite")
    if (b[:, 1] < b[:, 0]).any() or (b[:, 3] < b[:, 2]).any():
        k = int(np.flatnonzero((b[:, 1] < b[:, 0]) | (b[:, 3] < b[:, 2]))[0])
        raise ValueError(f"{what}: record {k} has an inverted bound {b[k].tolist()}")
    return b


def estimate_samples(bounds, nu, nv, pixel_samples, clip=None, method: str = "bound") -> np.ndarray:
    """Estimated sample points of each record (int64), paper 5.3.

    ``bounds``: (n, 4) raster bounds x0, x1, y0, y1 in pixels of the record's geometry (no
    filter margin); ``nu`` x ``nv`` micropolygons per record; ``pixel_samples`` (xs, ys).
    The record's micropolygons are taken to tile its bound evenly, each ``w/nu`` x ``h/nv``
    pixels.  ``method``:

    * "bound" (the conservative variant of 5.3: a micropolygon's bounding box): the row scan
      of the sampling stage (sample.py ``row_range``/``row_span``, widened by its eps) visits
      at most ``(floor(wm + 2 eps) + 2) (floor(hm + 2 eps) + 2)`` subpixels of a
      micropolygon whose box is wm x hm subpixels (floor(R) - floor(L) + 1 per row), so a
      record gets about ``nu nv (w xs / nu + 2) (h ys / nv + 2)``;
    * "area": ``w h xs ys``, the subpixels under the bound (a flat, unfolded grid).

    ``clip`` (x0, x1, y0, y1): the sampling region (already widened by the filter margin);
    only micropolygons that can reach it count: ``min(nu, iw nu / w + 1)`` columns of them
    for an intersection iw pixels wide (likewise rows), each at most ``iw xs + 2`` subpixels
    wide (the row scan clamps to the region).  Records missing the clip get 0."""
    b = _bounds(bounds, "estimate_samples")
    nu, nv = _counts(nu, nv, "estimate_samples")
    if nu.shape[0] != b.shape[0]:
        raise ValueError(f"estimate_samples: {b.shape[0]} bounds but {nu.shape[0]} grids")
    xs, ys = (int(s) for s in pixel_samples)
    if xs < 1 or ys < 1:
        raise ValueError(f"estimate_samples: pixel samples {pixel_samples!r} must be >= 1")
    if method not in ("bound", "area"):
        raise ValueError(f'estimate_samples: unknown method "{method}" (bound or area)')
    w, h = b[:, 1] - b[:, 0], b[:, 3] - b[:, 2]
    cols, rows = nu.astype(np.float64), nv.astype(np.float64)
    iw, ih, hit = w, h, np.ones(b.shape[0], bool)
    if clip is not None:
        cx0, cx1, cy0, cy1 = (float(c) for c in clip)
        iw = np.minimum(b[:, 1], cx1) - np.maximum(b[:, 0], cx0)
        ih = np.minimum(b[:, 3], cy1) - np.maximum(b[:, 2], cy0)
        hit = (iw >= 0) & (ih >= 0)
        iw, ih = np.maximum(iw, 0.0), np.maximum(ih, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            cols = np.where(w > 0, np.minimum(cols, np.ceil(iw * nu / np.where(w > 0, w, 1)) + 1), cols)
            rows = np.where(h > 0, np.minimum(rows, np.ceil(ih * nv / np.where(h > 0, h, 1)) + 1), rows)
    if method == "area":
        est = np.ceil(iw * xs) * np.ceil(ih * ys)
    else:
        # Subpixels across the record's clipped columns: each micropolygon at most its box
        # + 2, and together at most the clipped width + 2 per column (row_span clips them
        # to the region).  The sum form keeps the estimate of a clip no larger than its
        # two halves' (a BSP split never loses samples).
        across = np.minimum(cols * (np.floor(w / nu * xs + 2 * SAMPLE_EPS) + 2.0),
                            np.floor(iw * xs + cols * 2 * SAMPLE_EPS) + 2.0 * cols)
        down = np.minimum(rows * (np.floor(h / nv * ys + 2 * SAMPLE_EPS) + 2.0),
                          np.floor(ih * ys + rows * 2 * SAMPLE_EPS) + 2.0 * rows)
        est = across * down
    return np.where(hit, np.ceil(est), 0).astype(np.int64)


@dataclass(frozen=True)
class FramebufferCost:
    """Bytes of the sampling, compositing and filtering stages of one region (paper 4:
    "this peak ... is caused by the subpixel framebuffer and the list of sample points").

    ``ncols``: packed float32 columns per sample (6 for Ci, Oi, plus each AOV's width);
    ``pixel_samples``: subpixels per pixel (xs, ys); ``margin``: pixels the framebuffer adds
    on each side of its crop (``ceil(filter width / 2 - 1/2)``, framebuffer.py)."""

    ncols: int
    pixel_samples: tuple[int, int] = (1, 1)
    margin: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        if int(self.ncols) < 6:
            raise ValueError(f"FramebufferCost: {self.ncols} columns (Ci and Oi need 6)")
        if min(self.pixel_samples) < 1 or min(self.margin) < 0:
            raise ValueError(f"FramebufferCost: bad pixel samples {self.pixel_samples} or "
                             f"margin {self.margin}")

    @staticmethod
    def of(channels, pixel_samples, filter_widths) -> "FramebufferCost":
        """From the Framebuffer's arguments: AOV ``channels`` [(name, width[, type])], the
        camera's PixelSamples and filter widths (rounded as the framebuffer rounds them)."""
        cols, seen = 6, {"Ci", "Oi", "z", "a"}
        for entry in channels:
            name, width = str(entry[0]), int(entry[1])
            if name not in seen:
                seen.add(name)
                cols += width
        xs, ys = (max(1, int(round(float(s)))) for s in pixel_samples)
        mx, my = (max(0, math.ceil(0.5 * float(w) - 0.5 - 1e-9)) for w in filter_widths)
        return FramebufferCost(cols, (xs, ys), (mx, my))

    @property
    def per_subpixel(self) -> int:
        """z-buffer key, opaque depth and matte, K opaque columns; at compositing the segment
        first/count, K composited columns and the depth."""
        k = int(self.ncols)
        return Z_KEY + 2 * FLOAT + FLOAT * k + 2 * FLOAT + FLOAT * k + FLOAT

    @property
    def per_sample(self) -> int:
        """Peak bytes per sample record (subpixel, depth, matte, K columns = one record).
        ``Framebuffer.add`` grows the record arrays to ``max(needed, 2 x capacity)`` while
        the old arrays and the batch's scratch slots (a record plus valid and position int32
        each) are live: at most 4 records + 8 bytes per sample; compositing holds the
        capacity (<= 2x) plus the sort's int64 keys and int32 order at twice the count,
        heads and segment starts.  The larger of the two."""
        record = FLOAT * (3 + int(self.ncols))
        return max(4 * record + 2 * FLOAT, 2 * record + 2 * Z_KEY + 2 * FLOAT + 2 * FLOAT)

    @property
    def bytes_per_pixel(self) -> int:
        """Per pixel of the widened framebuffer: its subpixels plus the filtered K + depth
        (counted over the margin as well: conservative)."""
        xs, ys = self.pixel_samples
        return xs * ys * self.per_subpixel + FLOAT * (int(self.ncols) + 1)

    def region_bytes(self, width: int, height: int) -> int:
        """Framebuffer bytes of a region of ``width`` x ``height`` pixels (margin added)."""
        mx, my = self.margin
        return (int(width) + 2 * mx) * (int(height) + 2 * my) * self.bytes_per_pixel

    def sample_bytes(self, samples) -> np.ndarray:
        """Peak bytes of ``samples`` sample records (scalar or array)."""
        return np.asarray(samples, np.int64) * self.per_sample


def record_peak_bytes(nu, nv, primvars: Sequence[tuple[str, int]], shading: ShadingCost | None = None,
                      samples=None, framebuffer: FramebufferCost | None = None) -> np.ndarray:
    """The per-record bytes the dicing scheduler sums (int64 per record): the grid while
    diced (:func:`dice_peak_bytes`, retained for the whole region), plus, if given, the
    per-vertex and per-grid part of its shading (``shading``: the largest of the region's
    shaders) and its sample records (``samples`` from :func:`estimate_samples` at the
    ``framebuffer``'s per-sample bytes).  The shading ``fixed`` part and the framebuffer are
    per region, not per record: the scheduler adds them once."""
    total = dice_peak_bytes(nu, nv, primvars)
    if shading is not None:
        total = total + shading.bytes(grid_vertices(nu, nv), 1) - shading.fixed
    if samples is not None:
        if framebuffer is None:
            raise ValueError("record_peak_bytes: samples need the framebuffer cost")
        s = np.asarray(samples, np.int64).reshape(-1)
        if s.shape != total.shape:
            raise ValueError(f"record_peak_bytes: {s.size} sample counts for {total.size} records")
        total = total + framebuffer.sample_bytes(s)
    return total
