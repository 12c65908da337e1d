"""Multi-device scaling by work stealing (paper 6, Table 1's 1/2/4-GPU columns).

    python -m bench.multidevice [--scenes grass,hair,character] [--scale 0.01]
                                [--counts 1,2,4] [--devices cpu | cuda:0,cuda:1,cuda:2,cuda:3]
                                [--memory MB] [--n-min N] [--repeat 1] [--check]

For each scene (the procedural Table 1 classes of ``bench/scenes``) and each device count k
of ``--counts``: the first k entries of ``--devices`` (a single entry is repeated: ``cpu``
means k scheduling threads over Warp cpu).  Each configuration is rendered once to warm the
kernels, then ``--repeat`` times; printed per run: the wall time of the region phase (after
the shared preparation, which is the same for every k) and of the whole render, the speedup
over k = 1, the micropolygons diced (records crossing region edges are diced again in every
region, paper 4), and per device its regions, steals, records and busy seconds (and the busy
ratio min/max).  ``--check`` also compares each image with the k = 1 image (bit for bit).

On a multi-GPU machine pass ``--devices cuda:0,cuda:1,cuda:2,cuda:3``.  With Warp cpu
devices the threads share the host's cores (and the GIL between kernel launches), so the
speedup is bounded by the free cores: expect little on a small shared machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def device_lists(devices: str, counts) -> list[list[str]]:
    """The device list of each count: the first k of ``devices`` (one entry: repeated)."""
    names = [d.strip() for d in devices.split(",") if d.strip()]
    out = []
    for k in counts:
        if len(names) == 1:
            out.append(names * k)
        elif k <= len(names):
            out.append(names[:k])
        else:
            raise SystemExit(f"--devices lists {len(names)} devices, fewer than the count {k}")
    return out


def run_scene(name: str, scale: float, lists, memory_mb, n_min, repeat: int, check: bool) -> list[dict]:
    from bench.scenes import make
    from runtime.multidevice import render_multidevice
    from runtime.renderer import render
    from runtime.ri import parse_rib_string
    scene = parse_rib_string(make(name, scale), f"{name}.rib")
    rows, base_image, base_wall = [], None, None
    for devices in lists:
        def once():
            if len(devices) == 1:
                return render(scene, device=devices[0], write=False, memory_mb=memory_mb)
            return render_multidevice(scene, devices, write=False, memory_mb=memory_mb, n_min=n_min)
        once()                                    # warm-up: kernel builds, texture loads
        walls, totals, result = [], [], None
        for _ in range(max(1, repeat)):
            t0 = time.perf_counter()
            result = once()
            totals.append(time.perf_counter() - t0)
            s = result.stats
            walls.append(s.get("regions_wall_s") or sum(s["times"].get(k, 0.0) for k in
                                                         ("schedule", "dice", "shade", "sample", "resolve")))
        s = result.stats
        per = s.get("devices") or [{"device": devices[0], "regions": s.get("regions", 0), "steals": 0,
                                    "records": None, "busy_s": statistics.median(walls)}]
        wall = statistics.median(walls)
        if base_wall is None:
            base_wall, base_image = wall, result.image
        same = bool(np.array_equal(base_image, result.image)) if check else None
        busy = [d["busy_s"] for d in per]
        rows.append({"scene": name, "devices": ",".join(devices), "count": len(devices), "wall_s": wall,
                     "total_s": statistics.median(totals), "speedup": base_wall / wall if wall else None,
                     "steals": sum(d["steals"] for d in per), "per_device": per,
                     "busy_ratio": min(busy) / max(busy) if max(busy) > 0 else 1.0, "same_image": same,
                     "micropolygons": s.get("micropolygons"), "n_min": s.get("n_min")})
    return rows


def report(row: dict) -> str:
    head = (f"{row['scene']:<10} {row['count']} dev  regions wall {row['wall_s']:7.3f} s  total "
            f"{row['total_s']:7.3f} s  speedup {row['speedup']:5.2f}  steals {row['steals']:3d}  "
            f"busy min/max {row['busy_ratio']:.2f}  micropolygons {row['micropolygons']}")
    if row["same_image"] is not None:
        head += "  same image" if row["same_image"] else "  IMAGE DIFFERS"
    lines = [head]
    for d in row["per_device"]:
        rec = "" if d.get("records") is None else f"  records {d['records']:6d}"
        lines.append(f"    {d['device']:<8} regions {d['regions']:4d}  steals {d['steals']:3d}{rec}  "
                     f"busy {d['busy_s']:7.3f} s")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="grass,hair,character")
    parser.add_argument("--scale", type=float, default=0.01)
    parser.add_argument("--counts", default="1,2,4")
    parser.add_argument("--devices", default="cpu", help="cpu (repeated) or cuda:0,cuda:1,...")
    parser.add_argument("--memory", type=float, default=None, metavar="MB", help="per-device budget")
    parser.add_argument("--n-min", type=int, default=None, help="adaptive split threshold (records)")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--check", action="store_true", help="compare each image with the 1-device one")
    args = parser.parse_args(argv)
    counts = [int(c) for c in args.counts.split(",")]
    lists = device_lists(args.devices, counts)
    from runtime.devices.warp_device import init
    init()
    for name in args.scenes.split(","):
        for row in run_scene(name.strip(), args.scale, lists, args.memory, args.n_min, args.repeat, args.check):
            print(report(row), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
