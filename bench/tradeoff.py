"""Speed versus accuracy of the renderer's quality knobs (issue "[measure]", part 3).

    python -m bench tradeoff SCENE [--scale s] [--res WxH] [--out DIR] [--repeat N]
                                   [--ref-samples N] [--ref-rate r] [--scheduler none|memory]

For one procedural scene (:mod:`bench.scenes`) at a fixed resolution, a *converged reference*
is rendered (``PixelSamples`` ``--ref-samples`` squared, default 16x16 -- more than any sweep
point, whose jitter pattern (seed 0) it would otherwise share --, ``ShadingRate``
``--ref-rate``, default 0.25, warp backend, float32), then one knob at a time is swept away
from the base point (ShadingRate 1, PixelSamples 4x4, max grid 31, warp):

* ``shading_rate`` in {4, 2, 1, 0.5, 0.25} (PixelSamples 4x4),
* ``pixel_samples`` in {1, 2, 3, 4, 6, 8} per axis (ShadingRate 1),
* ``max_grid`` in {8, 16, 31} (the largest diced grid side, ``split_and_bound``'s),
* ``backend`` in {warp, opencl} (both float32 shading).

Points shared between sweeps (the base point is in all four) are rendered once.  Each
backend is warmed up once before any timing (the warm-up pays shader compiles and kernel
builds; every later render hits the caches, and kernels do not depend on the grid size or
sample count), then each point is rendered ``--repeat`` times and the median wall time of
``runtime.renderer.render`` is kept.

Error vs the reference, on the display-referred image (``Ci`` clipped to [0, 1] and sRGB
encoded, which is also what FLIP expects): RMSE over all pixels and channels, PSNR =
``20 log10(1 / RMSE)`` dB (peak 1; ``inf`` for identical images) and the mean of the FLIP
error map (Andersson et al. 2020, "FLIP: A Difference Evaluator for Alternating Images",
LDR mode, via the ``flip-evaluator`` package).  Written to ``--out``: ``tradeoff_SCENE.csv``,
``tradeoff_SCENE.json`` and ``tradeoff_SCENE.png`` (error vs time, one series per knob, the
Pareto front -- the points no other point beats on both time and FLIP -- marked); a Markdown
table is printed.

Float64 shading is not a sweep point: the renderer has no float64 frame path (both kernel
backends shade in float32); the only float64 shading is the reference interpreter
(``rslc.backends.reference``), which the runtime does not drive.  :func:`shading_precision`
(``python -m bench tradeoff SCENE --precision``; needs the repo's ``tests`` package) measures
the float32 (Warp kernel) vs float64 (interpreter) difference of ``Ci`` on one grid batch of
corpus shaders instead.  Its times are not a speed comparison: the harness builds Warp at -O0.

matplotlib and flip-evaluator are the optional ``bench`` extra (``pip install .[bench]``);
without them the PNG / the FLIP column are skipped with a message.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import statistics
import time

import numpy as np

SHADING_RATES = (4.0, 2.0, 1.0, 0.5, 0.25)
PIXEL_SAMPLES = (1, 2, 3, 4, 6, 8)
MAX_GRIDS = (8, 16, 31)
BACKENDS = ("warp", "opencl", "llvm")
DERIVATIVES = ("forward", "centered")
BASE = {"shading_rate": 1.0, "pixel_samples": 4, "max_grid": 31, "backend": "warp", "derivatives": "forward"}
KNOBS = ("shading_rate", "pixel_samples", "max_grid", "backend", "derivatives")

FIELDS = ("knob", "value", "shading_rate", "pixel_samples", "max_grid", "backend", "derivatives", "time_s",
          "micropolygons", "rmse", "psnr_db", "flip_mean")


# ---------------------------------------------------------------------------- error metrics

def to_display(ci) -> np.ndarray:
    """Linear ``Ci`` (h, w, >=3) -> sRGB-encoded float32 in [0, 1] (NaN -> 0, clipped)."""
    x = np.clip(np.nan_to_num(np.asarray(ci, np.float64)[..., :3]), 0.0, 1.0)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return srgb.astype(np.float32)


def rmse(reference, test) -> float:
    """Root mean square difference over every pixel and channel (same shape required)."""
    a, b = np.asarray(reference, np.float64), np.asarray(test, np.float64)
    if a.shape != b.shape:
        raise ValueError(f"shape mismatch {a.shape} vs {b.shape}")
    return float(np.sqrt(np.mean((a - b) ** 2)))


def psnr(reference, test, peak: float = 1.0) -> float:
    """Peak signal-to-noise ratio in dB, ``20 log10(peak / RMSE)``; ``inf`` when identical."""
    e = rmse(reference, test)
    return math.inf if e == 0.0 else 20.0 * math.log10(peak / e)


def _flip_module():
    try:
        import flip_evaluator
    except ImportError:
        return None
    return flip_evaluator


def flip_mean(reference, test) -> float | None:
    """Mean LDR-FLIP error of two sRGB images in [0, 1]; None if flip-evaluator is missing."""
    flip = _flip_module()
    if flip is None:
        return None
    ref = np.ascontiguousarray(reference, np.float32)
    tst = np.ascontiguousarray(test, np.float32)
    _, mean, _ = flip.evaluate(ref, tst, "LDR")
    return float(mean)


def errors(reference, test) -> dict:
    """RMSE, PSNR (dB) and FLIP mean of display images ``test`` vs ``reference``."""
    return {"rmse": rmse(reference, test), "psnr_db": psnr(reference, test),
            "flip_mean": flip_mean(reference, test)}


# ---------------------------------------------------------------------------- scene variants

def with_settings(scene, width: int, height: int, samples: int, shading_rate: float,
                  derivatives: str = "forward"):
    """``scene`` resized to ``width`` x ``height``, ``PixelSamples samples samples``, every
    primitive's ShadingRate set to ``shading_rate`` and, for ``derivatives="centered"``,
    ``Attribute "derivatives" "centered" [1]`` (central differences inside grids)."""
    from bench.render import resized
    from runtime.ri.decl import PrimVar
    scene = resized(scene, width, height, samples)

    def attrs(a):
        a = dataclasses.replace(a, shading_rate=shading_rate)
        if derivatives == "centered":
            a = a.with_user("derivatives", {"centered": PrimVar("centered", "uniform", "integer", None,
                                                                np.array([[1]], np.int64))})
        return a
    prims = tuple(dataclasses.replace(p, attributes=attrs(p.attributes)) for p in scene.primitives)
    return dataclasses.replace(scene, primitives=prims)


def sweep_points(shading_rates=SHADING_RATES, pixel_samples=PIXEL_SAMPLES, max_grids=MAX_GRIDS,
                 backends=BACKENDS, derivatives=DERIVATIVES) -> list[tuple[str, object, dict]]:
    """(knob, value, full settings) for every sweep point, each knob varied from :data:`BASE`."""
    out = []
    for knob, values in zip(KNOBS, (shading_rates, pixel_samples, max_grids, backends, derivatives)):
        for v in values:
            out.append((knob, v, {**BASE, knob: v}))
    return out


def _key(settings: dict) -> tuple:
    return tuple(settings[k] for k in KNOBS)


def _render(scene, settings: dict, width: int, height: int, scheduler: str, device: str):
    from runtime.renderer import render
    s = with_settings(scene, width, height, settings["pixel_samples"], settings["shading_rate"],
                      settings.get("derivatives", "forward"))
    t0 = time.perf_counter()
    result = render(s, backend=settings["backend"], device=device, write=False, scheduler=scheduler,
                    max_grid=settings["max_grid"])
    return result, time.perf_counter() - t0


# ---------------------------------------------------------------------------- the sweep

def sweep(scene, width: int, height: int, points=None, repeat: int = 3, ref_samples: int = 16,
          ref_rate: float = 0.25, scheduler: str = "none", device: str = "cpu",
          log=print) -> dict:
    """Render the reference and every point of ``points`` (default :func:`sweep_points`);
    return ``{"reference": {...}, "rows": [one dict per point, fields :data:`FIELDS`]}``."""
    points = sweep_points() if points is None else points
    log = log or (lambda *a, **k: None)
    for backend in sorted({p[2]["backend"] for p in points} | {"warp"}):
        _render(scene, {**BASE, "backend": backend, "pixel_samples": 1}, width, height, scheduler, device)
    ref_settings = {**BASE, "shading_rate": ref_rate, "pixel_samples": ref_samples}
    ref, ref_time = _render(scene, ref_settings, width, height, scheduler, device)
    reference = to_display(ref.images["Ci"])
    log(f"reference {ref_samples}x{ref_samples} ShadingRate {ref_rate:g}: {ref_time:.2f} s, "
        f"{ref.stats.get('micropolygons')} micropolygons")
    done: dict[tuple, dict] = {}
    rows = []
    for knob, value, settings in points:
        key = _key(settings)
        if key not in done:
            times, result = [], None
            for _ in range(max(1, repeat)):
                result, t = _render(scene, settings, width, height, scheduler, device)
                times.append(t)
            done[key] = {"time_s": statistics.median(times),
                         "micropolygons": result.stats.get("micropolygons"),
                         **errors(reference, to_display(result.images["Ci"]))}
            m = done[key]
            log(f"  {knob}={value}: {m['time_s']:.3f} s, RMSE {m['rmse']:.4f}, "
                f"PSNR {m['psnr_db']:.2f} dB, FLIP {_fmt(m['flip_mean'], '.4f')}")
        rows.append({"knob": knob, "value": value, **settings, **done[key]})
    return {"reference": {**ref_settings, "time_s": ref_time,
                          "micropolygons": ref.stats.get("micropolygons")},
            "resolution": [width, height], "repeat": repeat, "scheduler": scheduler,
            "device": device, "rows": rows}


def pareto(rows: list[dict], error: str = "flip_mean") -> list[dict]:
    """The rows no other row beats on both ``time_s`` and ``error`` (ties kept once), by time."""
    pts = sorted({(r["time_s"], r[error]): r for r in rows if r.get(error) is not None}.values(),
                 key=lambda r: (r["time_s"], r[error]))
    front, best = [], math.inf
    for r in pts:
        if r[error] < best:
            front.append(r)
            best = r[error]
    return front


def gains(rows: list[dict], error: str = "flip_mean") -> list[dict]:
    """Per sweep point more accurate and slower than the base point: error removed per extra
    second, ``(base error - error) / (time - base time)``, best first ([] without a base row)."""
    base = next((r for r in rows if all(r[k] == BASE[k] for k in KNOBS)), None)
    out = []
    if base is None or base.get(error) is None:
        return out
    for r in rows:
        if r.get(error) is None or r is base:
            continue
        de, dt = base[error] - r[error], r["time_s"] - base["time_s"]
        if de > 0 and dt > 0:
            out.append({"knob": r["knob"], "value": r["value"], "error_drop": de, "extra_s": dt,
                        "per_s": de / dt})
    return sorted(out, key=lambda g: -g["per_s"])


# ---------------------------------------------------------------------------- outputs

def _fmt(v, spec: str) -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return format(v, spec)


def markdown(result: dict) -> str:
    """A Markdown table of the sweep (one row per point, shared points repeated)."""
    front = {_key(r) for r in pareto(result["rows"])}
    lines = ["| knob | value | SR | PS | grid | backend | time (s) | µpolys | RMSE | PSNR (dB) | FLIP | Pareto |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        lines.append(f"| {r['knob']} | {r['value']} | {r['shading_rate']:g} | {r['pixel_samples']} | "
                     f"{r['max_grid']} | {r['backend']} | {r['time_s']:.3f} | {r['micropolygons']} | "
                     f"{r['rmse']:.4f} | {_fmt(r['psnr_db'], '.2f')} | {_fmt(r['flip_mean'], '.4f')} | "
                     f"{'*' if _key(r) in front else ''} |")
    return "\n".join(lines)


def write_tables(result: dict, out_dir: str, stem: str) -> list[str]:
    """``stem.csv`` and ``stem.json`` in ``out_dir``; returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    csv_path, json_path = os.path.join(out_dir, stem + ".csv"), os.path.join(out_dir, stem + ".json")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(result["rows"])
    record = {**result, "pareto": [[r["knob"], r["value"]] for r in pareto(result["rows"])],
              "gains": gains(result["rows"])}
    with open(json_path, "w") as f:
        json.dump(record, f, indent=1, default=lambda v: v.item() if hasattr(v, "item") else str(v))
    return [csv_path, json_path]


def plot(result: dict, path: str, title: str = "") -> str | None:
    """Error (FLIP, and RMSE) vs time, one series per knob, the Pareto front marked; PNG at
    ``path``.  Returns None (with a message) when matplotlib is not installed."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("bench tradeoff: matplotlib missing (pip install .[bench]); no plot written")
        return None
    rows = result["rows"]
    metrics = [m for m in ("flip_mean", "rmse") if any(r.get(m) is not None for r in rows)]
    fig, axes = plt.subplots(1, len(metrics), figsize=(6 * len(metrics), 4.5), squeeze=False)
    for ax, metric in zip(axes[0], metrics):
        for knob, marker in zip(KNOBS, "osD^v"):
            series = [r for r in rows if r["knob"] == knob]
            ax.plot([r["time_s"] for r in series], [r[metric] for r in series], marker=marker,
                    label=knob.replace("_", " "))
            for r in series:
                ax.annotate(str(r["value"]), (r["time_s"], r[metric]), fontsize=7,
                            textcoords="offset points", xytext=(3, 3))
        front = pareto(rows, metric)
        ax.step([r["time_s"] for r in front], [r[metric] for r in front], where="post", color="k",
                linestyle="--", linewidth=1, label="Pareto front")
        ax.scatter([r["time_s"] for r in front], [r[metric] for r in front], s=90, facecolors="none",
                   edgecolors="k")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time per frame (s)")
        ax.set_ylabel({"flip_mean": "mean FLIP vs reference", "rmse": "RMSE (sRGB) vs reference"}[metric])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run(name: str, scale: float, width: int, height: int, out_dir: str, repeat: int = 3,
        ref_samples: int = 16, ref_rate: float = 0.25, scheduler: str = "none",
        device: str = "cpu") -> dict:
    """The ``tradeoff`` subcommand: sweep scene ``name``, write CSV / JSON / PNG, print the table."""
    from bench.scenes import make
    from runtime.ri import parse_rib_string
    if _flip_module() is None:
        print("bench tradeoff: flip-evaluator missing (pip install .[bench]); FLIP column left empty")
    scene = parse_rib_string(make(name, scale), f"{name}.rib")
    print(f"# bench tradeoff {name} x{scale:g} {width}x{height}, {device}, median of {repeat}")
    result = sweep(scene, width, height, repeat=repeat, ref_samples=ref_samples, ref_rate=ref_rate,
                   scheduler=scheduler, device=device)
    result.update(scene=name, scale=scale)
    stem = f"tradeoff_{name}"
    paths = write_tables(result, out_dir, stem)
    png = plot(result, os.path.join(out_dir, stem + ".png"), f"{name} x{scale:g} {width}x{height}")
    print(markdown(result))
    for g in gains(result["rows"])[:5]:
        print(f"  {g['knob']}={g['value']}: FLIP -{g['error_drop']:.4f} for +{g['extra_s']:.3f} s "
              f"= {g['per_s']:.4f} per s")
    print("wrote " + ", ".join(paths + ([png] if png else [])))
    return result


def shading_precision(names=("plastic", "wood", "layered_paint", "shinymetal"), batch=((31, 31),) * 8,
                      device: str = "cpu") -> list[dict]:
    """Float32 vs float64 shading of ``Ci`` on one grid batch per corpus shader: the Warp
    kernel against the float64 reference interpreter, on the inputs of the backend corpus
    harness (``tests/backends/warp_support.py``: the shader composed with the standard corpus
    lights, inputs rounded to float32 so only the arithmetic differs).  Per shader: max and
    mean |difference|, the max in 8-bit sRGB levels of the display image, and both times."""
    from tests.backends import warp_support as S
    out = []
    for name in names:
        c = S.compiled(name)
        if c.skip:
            out.append({"shader": name, "skip": c.skip})
            continue
        grid = S.grid_case(c, list(batch))
        S.run_warp(c, grid, device)                     # warm-up: the kernel build
        t0 = time.perf_counter()
        got = S.run_warp(c, grid, device)
        t32 = time.perf_counter() - t0
        t0 = time.perf_counter()
        ref, _ = S.reference(c, grid)
        t64 = time.perf_counter() - t0
        a, b = np.asarray(ref["Ci"], np.float64), np.asarray(got["Ci"], np.float64)
        d = np.abs(a - b)
        levels = np.abs(to_display(a).astype(np.float64) - to_display(b)) * 255
        out.append({"shader": name, "vertices": int(a.shape[0]), "max_abs": float(d.max()),
                    "mean_abs": float(d.mean()), "max_ci": float(np.abs(a).max()),
                    "max_srgb_levels": float(levels.max()), "float32_s": t32, "float64_s": t64})
    return out



def precision_table(**kwargs) -> str:
    """:func:`shading_precision` as a Markdown table."""
    lines = ["| shader | vertices | max abs diff Ci | mean abs diff | max Ci | max sRGB 8-bit levels "
             "| float32 Warp (s) | float64 interpreter (s) |", "|---|---|---|---|---|---|---|---|"]
    for r in shading_precision(**kwargs):
        if "skip" in r:
            lines.append(f"| {r['shader']} | skipped: {r['skip']} |")
            continue
        lines.append(f"| {r['shader']} | {r['vertices']} | {r['max_abs']:.2e} | {r['mean_abs']:.2e} | "
                     f"{r['max_ci']:.3f} | {r['max_srgb_levels']:.3f} | {r['float32_s']:.4f} | "
                     f"{r['float64_s']:.4f} |")
    return "\n".join(lines)
