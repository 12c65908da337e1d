"""Motion blur and depth of field: the paper's accumulate method vs the shade-once sampler.

    python -m bench.motion [--scale 0.1] [--samples 4] [--objects 200] [--repeat 1]
                           [--device cpu] [--scenes ants,blur]

Scenes: "ants" (bench/scenes/ants.py with its depth-of-field flag: the paper's Fig. 7, scaled)
and "blur" (``--objects`` moving spheres and squares, transform and deformation blur, a
lit plastic surface).  Each scene is rendered with ``--motion accumulate`` (section 5.5:
T renders of the frame, one per distinct time/lens value) and ``stochastic`` (shade once
at shutter open, sample in (x, y, t, u, v)).  Printed: median wall time, shaded vertices,
micropolygons, the number T of distinct values, and the mean absolute pixel difference
between the two methods' images (they converge to the same image for shading that does not
depend on time; lit moving surfaces shade differently at each time under accumulate).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import runtime
from runtime.ri import parse_rib_string


def blur_rib(objects: int = 200, samples: int = 4, res=(320, 240), seed: int = 7) -> str:
    """Many moving objects: spheres with transform blur, squares with deformation blur."""
    rng = np.random.default_rng(seed)
    w, h = res
    parts = [f'Format {w} {h} 1\nPixelSamples {samples} {samples}\nProjection "perspective" "fov" 45\n'
             'Shutter 0 1\nWorldBegin\n'
             '  LightSource "ambientlight" 1 "intensity" 0.2\n'
             '  LightSource "distantlight" 2 "from" [1 2 -2] "to" [0 0 0] "intensity" 0.9\n'
             '  Surface "plastic"\n']
    for i in range(objects):
        x, y, z = rng.uniform(-4, 4), rng.uniform(-3, 3), rng.uniform(6, 14)
        dx, dy = rng.normal(0, 0.6, 2)
        c = rng.uniform(0.2, 1.0, 3)
        parts.append(f'  AttributeBegin\n  Color [{c[0]:.3f} {c[1]:.3f} {c[2]:.3f}]\n')
        if i % 2 == 0:
            parts.append(f'  MotionBegin [0 1]\n  Translate {x:.3f} {y:.3f} {z:.3f}\n'
                         f'  Translate {x + dx:.3f} {y + dy:.3f} {z:.3f}\n  MotionEnd\n'
                         '  Sphere 0.3 -0.3 0.3 360\n')
        else:
            s = 0.3

            def square(cx, cy):
                return (f'  Polygon "P" [{cx - s:.3f} {cy - s:.3f} {z:.3f}  {cx + s:.3f} {cy - s:.3f} {z:.3f}  '
                        f'{cx + s:.3f} {cy + s:.3f} {z:.3f}  {cx - s:.3f} {cy + s:.3f} {z:.3f}]\n')
            parts.append('  MotionBegin [0 1]\n' + square(x, y) + square(x + dx, y + dy) + '  MotionEnd\n')
        parts.append('  AttributeEnd\n')
    parts.append('WorldEnd\n')
    return "".join(parts)


def ants_rib(scale: float, samples: int) -> str:
    from bench.scenes import ants
    text = ants.make(scale, dof=True)
    lines = [f"PixelSamples {samples} {samples}" if ln.startswith("PixelSamples") else ln
             for ln in text.splitlines()]
    return "\n".join(lines) + "\n"


def run(name: str, text: str, device: str, repeat: int) -> list[dict]:
    rows, images = [], {}
    for method in ("accumulate", "stochastic"):
        walls, result = [], None
        for _ in range(repeat):
            scene = parse_rib_string(text)
            t0 = time.perf_counter()
            result = runtime.render(scene, device=device, write=False, motion=method)
            walls.append(time.perf_counter() - t0)
        images[method] = result.image
        from runtime.motion.pattern import pattern_for
        rows.append({"scene": name, "method": method, "seconds": statistics.median(walls),
                     "shaded": result.stats.get("shaded_vertices", 0),
                     "micropolygons": result.stats.get("micropolygons", 0),
                     "T": pattern_for(scene.camera).count})
    diff = float(np.abs(images["accumulate"] - images["stochastic"]).mean())
    for row in rows:
        row["diff"] = diff
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=0.1, help="ants scene scale (1 = paper)")
    parser.add_argument("--samples", type=int, default=4, help="PixelSamples per axis")
    parser.add_argument("--objects", type=int, default=200, help="moving objects of the blur scene")
    parser.add_argument("--res", default="320x240", help="blur scene resolution")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--scenes", default="ants,blur")
    args = parser.parse_args(argv)
    w, h = (int(v) for v in args.res.split("x"))
    scenes = {"ants": lambda: ants_rib(args.scale, args.samples),
              "blur": lambda: blur_rib(args.objects, args.samples, (w, h))}
    rows = []
    for name in args.scenes.split(","):
        rows += run(name, scenes[name](), args.device, args.repeat)
    print(f"{'scene':6} {'method':11} {'T':>3} {'seconds':>8} {'shaded verts':>13} "
          f"{'micropolys':>11} {'mean |diff|':>11}")
    for r in rows:
        print(f"{r['scene']:6} {r['method']:11} {r['T']:3d} {r['seconds']:8.2f} {r['shaded']:13,d} "
              f"{r['micropolygons']:11,d} {r['diff']:11.4f}")
    by = {(r["scene"], r["method"]): r for r in rows}
    for name in args.scenes.split(","):
        a, s = by[(name, "accumulate")], by[(name, "stochastic")]
        print(f"{name}: stochastic is {a['seconds'] / s['seconds']:.1f}x faster and shades "
              f"{a['shaded'] / max(1, s['shaded']):.1f}x fewer vertices")


if __name__ == "__main__":
    main()
