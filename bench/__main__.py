"""Benchmark harness over the procedural scenes of :mod:`bench.scenes` (paper Table 1).

    python -m bench list
    python -m bench run SCENE [--scale s] [--device cpu|cuda:0] [--backend warp|opencl]
                              [--repeat N] [--scheduler memory|bucket|none] [--memory MB]
                              [--out F.json] [--image F.png]
    python -m bench table F1.json F2.json ...
    python -m bench tradeoff SCENE [--scale s] [--res WxH] [--out DIR] [--repeat N]
                                   (speed vs accuracy sweep: see bench/tradeoff.py)

``run`` generates and parses the scene once, renders it once as a warm-up (its ``compile``
stage is reported as the compile time: shader compiles and kernel builds; later renders hit
the caches), then ``--repeat`` times; the JSON record holds the medians of the total and of
each stage, and the counters of the last render.  "sample_points" is the framebuffers'
subpixels (sample positions, filter margins included), "transparent_slots" the
micropolygon-subpixel hits written as records (opaque hits go straight to the z-buffer and
are not counted by the runtime, so the paper's "sample points" -- every hit -- has no exact
counterpart), "records" the transparent records kept; all three are summed over every
framebuffer the renderer resolves (one per sampling region), read off the framebuffers'
``stats`` by a counting wrapper around ``Framebuffer.resolve`` while the harness renders.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import platform
import statistics
import sys
import time

from bench.scenes import NAMES, make, scene_module


@contextlib.contextmanager
def counting_framebuffers():
    """Yield a dict that accumulates each resolved framebuffer's ``stats`` (sample slots,
    records, subpixels) while the block runs; the class method is restored afterwards."""
    from runtime.sampling.framebuffer import Framebuffer
    totals: dict[str, int] = {}
    original = Framebuffer.resolve

    def resolve(self, *args, **kwargs):
        out = original(self, *args, **kwargs)
        for key in ("sample_slots", "records", "subpixels"):
            totals[key] = totals.get(key, 0) + int(self.stats.get(key, 0))
        return out

    Framebuffer.resolve = resolve
    try:
        yield totals
    finally:
        Framebuffer.resolve = original


def run(name: str, scale: float = 0.05, device: str = "cpu", backend: str = "warp", repeat: int = 1,
        scheduler: str = "memory", memory_mb: float | None = None, image: str | None = None) -> dict:
    """Render scene ``name`` (warm-up + ``repeat`` runs) and return its JSON record."""
    from runtime.renderer import render
    from runtime.ri import parse_rib_string
    t0 = time.perf_counter()
    rib = make(name, scale)
    generate = time.perf_counter() - t0
    t0 = time.perf_counter()
    scene = parse_rib_string(rib, f"{name}.rib")
    parse = time.perf_counter() - t0
    kw = dict(backend=backend, device=device, write=False, scheduler=scheduler, memory_mb=memory_mb)
    warm = render(scene, **kw)
    totals, stages, result, counted = [], {}, warm, {}
    for _ in range(max(1, repeat)):
        with counting_framebuffers() as counted:
            t0 = time.perf_counter()
            result = render(scene, **kw)
            totals.append(time.perf_counter() - t0)
        for stage, value in result.stats["times"].items():
            stages.setdefault(stage, []).append(value)
    if image:
        _write_png(result.image, image)
    s, cam = result.stats, scene.camera
    return {
        "scene": name, "scale": scale, "resolution": [cam.xres, cam.yres],
        "samples": [int(cam.pixel_samples[0]), int(cam.pixel_samples[1])],
        "lights": len(scene.lights), "primitives": s.get("primitives"),
        "device": device, "backend": backend, "scheduler": scheduler, "memory_mb": memory_mb,
        "repeat": len(totals), "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "host": platform.node(), "rib_bytes": len(rib), "generate_s": generate, "rib_parse_s": parse,
        "compile_s": warm.stats["times"].get("compile", 0.0),
        "warmup_total_s": sum(warm.stats["times"].values()),
        "stages_s": {k: statistics.median(v) for k, v in stages.items()},
        "total_s": statistics.median(totals),
        "micropolygons": s.get("micropolygons"), "grids": s.get("grids"),
        "shaded_vertices": s.get("shaded_vertices"),
        "sample_points": counted.get("subpixels", s.get("subpixels")),
        "transparent_slots": counted.get("sample_slots", s.get("sample_slots")),
        "records": counted.get("records", s.get("records")),
        "regions": s.get("regions"), "sampling_regions": s.get("sampling_regions"),
        "tracked_peak_bytes": s.get("tracked_peak"),
    }


def _write_png(rgba, path: str) -> None:
    """An 8-bit RGB PNG (gamma 2.2) with the standard library's zlib (no imaging package)."""
    import struct
    import zlib

    import numpy as np
    pixels = np.clip(np.nan_to_num(np.asarray(rgba)[..., :3]), 0, 1) ** (1 / 2.2)
    data = (pixels * 255 + 0.5).astype(np.uint8)
    h, w = data.shape[:2]
    raw = b"".join(b"\x00" + data[y].tobytes() for y in range(h))

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def _si(n) -> str:
    if n is None:
        return "-"
    for unit, div in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if abs(n) >= div:
            return f"{n / div:.1f}{unit}"
    return str(n)


def summary(rec: dict) -> str:
    """The one-line summary printed by ``run``."""
    st = ", ".join(f"{k} {v * 1e3:.0f}" for k, v in rec["stages_s"].items() if v >= 5e-4)
    w, h = rec["resolution"]
    return (f"{rec['scene']} x{rec['scale']:g} {w}x{h} {rec['samples'][0]}x{rec['samples'][1]} "
            f"{rec['backend']}/{rec['device']}: total {rec['total_s']:.2f} s ({st} ms), compile "
            f"{rec['compile_s']:.2f} s, {_si(rec['micropolygons'])} micropolygons, "
            f"{_si(rec['sample_points'])} sample points, {_si(rec['transparent_slots'])} transparent "
            f"hits, {_si(rec['records'])} records, "
            f"{rec['regions']} regions, peak {_si(rec['tracked_peak_bytes'])}B")


def table(records: list[dict]) -> str:
    """A Markdown table, one column per record (rows as in the paper's Table 1)."""
    rows = [("Resolution", lambda r: "x".join(map(str, r["resolution"]))),
            ("Supersampling", lambda r: "x".join(map(str, r["samples"]))),
            ("Scale", lambda r: f"{r['scale']:g}"), ("Lights", lambda r: str(r["lights"])),
            ("Device / backend", lambda r: f"{r['device']} / {r['backend']}"),
            ("Scheduler", lambda r: r["scheduler"]),
            ("Total (median)", lambda r: f"{r['total_s']:.2f} s")]
    stages = []
    for r in records:
        stages += [k for k in r["stages_s"] if k not in stages]
    rows += [(f"  {k}", (lambda k: lambda r: f"{r['stages_s'].get(k, 0):.3f} s")(k)) for k in stages]
    rows += [("Shader compilation (warm-up)", lambda r: f"{r['compile_s']:.2f} s"),
             ("Micropolygons", lambda r: _si(r["micropolygons"])), ("Grids", lambda r: _si(r["grids"])),
             ("Sample points", lambda r: _si(r["sample_points"])),
             ("Transparent hits", lambda r: _si(r.get("transparent_slots"))),
             ("Transparent records", lambda r: _si(r["records"])),
             ("Regions", lambda r: str(r["regions"])),
             ("Peak memory tracked", lambda r: _si(r["tracked_peak_bytes"]) + "B")]
    head = "| | " + " | ".join(r["scene"] for r in records) + " |"
    sep = "|---|" + "---|" * len(records)
    body = ["| " + label + " | " + " | ".join(fn(r) for r in records) + " |" for label, fn in rows]
    return "\n".join([head, sep] + body)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the scenes")
    p = sub.add_parser("run", help="render one scene and write its JSON record")
    p.add_argument("scene", choices=NAMES)
    p.add_argument("--scale", type=float, default=0.05)
    p.add_argument("--device", default="cpu")
    p.add_argument("--backend", default="warp", choices=("warp", "opencl", "llvm"))
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--scheduler", default="memory", choices=("memory", "bucket", "none"))
    p.add_argument("--memory", type=float, default=None, help="device-memory budget in MB")
    p.add_argument("--out", default=None, help="JSON record path")
    p.add_argument("--image", default=None, help="also write the last render as a PNG")
    t = sub.add_parser("table", help="Markdown table of JSON records")
    t.add_argument("records", nargs="+")
    o = sub.add_parser("tradeoff", help="speed vs accuracy sweep of the quality knobs")
    o.add_argument("scene", choices=NAMES)
    o.add_argument("--scale", type=float, default=0.05)
    o.add_argument("--res", default="160x120", help="WxH of the reference and every sweep point")
    o.add_argument("--out", default="bench/results", help="directory for the CSV / JSON / PNG")
    o.add_argument("--repeat", type=int, default=3)
    o.add_argument("--ref-samples", type=int, default=16, help="reference PixelSamples per axis")
    o.add_argument("--ref-rate", type=float, default=0.25, help="reference ShadingRate")
    o.add_argument("--scheduler", default="none", choices=("memory", "bucket", "none"))
    o.add_argument("--device", default="cpu")
    o.add_argument("--precision", action="store_true",
                   help="only compare float32 (Warp) with float64 (interpreter) shading on one grid batch")
    args = parser.parse_args(argv)
    if args.command == "list":
        for name in NAMES:
            doc = (scene_module(name).__doc__ or "").strip().splitlines()[0]
            print(f"{name:10s} {doc}")
    elif args.command == "tradeoff":
        from bench.tradeoff import precision_table, run as tradeoff
        if args.precision:
            print(precision_table(device=args.device))
            return 0
        width, height = (int(x) for x in args.res.lower().split("x"))
        tradeoff(args.scene, args.scale, width, height, args.out, args.repeat, args.ref_samples,
                 args.ref_rate, args.scheduler, args.device)
    elif args.command == "run":
        rec = run(args.scene, args.scale, args.device, args.backend, args.repeat, args.scheduler,
                  args.memory, args.image)
        if args.out:
            with open(args.out, "w") as f:
                json.dump(rec, f, indent=1)
        print(summary(rec))
    else:
        recs = []
        for path in args.records:
            with open(path) as f:
                recs.append(json.load(f))
        print(table(recs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
