"""Out-of-core texture overhead (paper 5.2 and Table 2): a scene whose textures are RATIO x the
device tile pool, rendered through the streaming tile cache, against the same scene fully
resident.

    python -m bench.texture_cache [--backend warp|opencl] [--device cpu|cuda:0] [--repeat 3]
                                  [--textures 4] [--size 512] [--res 128] [--ratio 10]
                                  [--out F.json]

The scene: ``--textures`` tiled float RGB .tx files of ``--size``^2 texels (made once with
txmake in a temporary folder), each on a plane of a 2 x N row, tilted so that the planes read
several MIP levels.  The resident run sets ``Option "limits" "texturememory"`` above the
atlas (every level in device memory); the streamed run sets it to the atlas' bytes / RATIO,
so the renderer builds the file-backed tile cache (tiles read from the files on a miss).
Both are rendered once as a warm-up (kernel builds), then ``--repeat`` times, interleaved;
the record holds the median totals and shade times, the streamed run's counters (device tile
fetches, re-run passes, evictions, host file-tile reads and host LRU hits, against the files'
tile count) and whether the images are bit-identical.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time

import numpy as np

PLANE = """  AttributeBegin
    Translate {x} {y} 6
    Rotate {angle} 1 0 0
    Surface "paintedplastic" "texturename" "{name}" "Ka" 1 "Kd" 0 "Ks" 0
    Polygon "P" [-0.9 0.9 0  0.9 0.9 0  0.9 -0.9 0  -0.9 -0.9 0] "st" [0 0  1 0  1 1  0 1]
  AttributeEnd
"""


def make_scene(folder: str, textures: int, size: int, res: int) -> tuple[str, list[str]]:
    """Write the texture files; return (RIB text without the texturememory option, names)."""
    import OpenImageIO as oiio

    from runtime.textures import make_texture
    names = []
    rng = np.random.default_rng(1)
    for k in range(textures):
        name = f"bench{k}.tx"
        path = os.path.join(folder, name)
        if not os.path.isfile(path):
            y, x = np.mgrid[0:size, 0:size] / size
            image = np.stack([0.5 + 0.5 * np.sin(2 * np.pi * (k + 3) * x), 0.5 + 0.5 * np.cos(2 * np.pi * (k + 2) * y),
                              rng.random((size, size))], -1).astype(np.float32)
            src = os.path.join(folder, f"bench{k}.exr")
            spec = oiio.ImageSpec(size, size, 3, "float")
            out = oiio.ImageOutput.create(src)
            out.open(src, spec)
            out.write_image(np.ascontiguousarray(image))
            out.close()
            make_texture(src, path)
        names.append(name)
    across = (textures + 1) // 2
    planes = "".join(PLANE.format(x=2.0 * (k % across) - (across - 1), y=1.0 - 2.0 * (k // across),
                                  angle=15 + 50 * k / max(1, textures - 1), name=name)
                     for k, name in enumerate(names))
    rib = (f'Option "searchpath" "texture" ["{folder}"]\nFormat {res} {res // 2 if textures > 1 else res} 1\n'
           f'PixelSamples 2 2\nProjection "orthographic"\nScreenWindow {-across} {across} {-1 if textures > 1 else -across} '
           f'{1 if textures > 1 else across}\nWorldBegin\n  LightSource "ambientlight" 1 "intensity" 1\n{planes}WorldEnd\n')
    return rib, names


def _render(rib: str, limit_kb: float, backend: str, device: str):
    import runtime
    from runtime.ri import parse_rib_string
    scene = parse_rib_string(f'Option "limits" "texturememory" [{int(limit_kb)}]\n' + rib)
    t0 = time.perf_counter()
    result = runtime.render(scene, backend=backend, device=device, write=False)
    return time.perf_counter() - t0, result


def run(backend: str = "warp", device: str = "cpu", repeat: int = 3, textures: int = 4, size: int = 512,
        res: int = 128, ratio: float = 10.0, folder: str | None = None) -> dict:
    from runtime.ri import parse_rib_string
    from runtime.textures import atlas_for
    folder = folder or tempfile.mkdtemp(prefix="bench_texture_cache_")
    os.makedirs(folder, exist_ok=True)
    rib, names = make_scene(folder, textures, size, res)
    scene = parse_rib_string(rib)
    atlas = atlas_for(scene, names, scene.camera)
    resident_bytes = atlas.resident_bytes()
    file_tiles = sum(-(-lv.shape[0] // lv.tile[1]) * -(-lv.shape[1] // lv.tile[0])
                     for e in atlas.entries.values() for lv in e.levels)
    resident_kb = resident_bytes / 1024 + 1024
    pool_kb = resident_bytes / 1024 / ratio
    times = {"resident": [], "streamed": []}
    shade = {"resident": [], "streamed": []}
    last = {}
    for k in range(repeat + 1):          # k = 0: the warm-up (kernel builds)
        for what, kb in (("resident", resident_kb), ("streamed", pool_kb)):
            seconds, result = _render(rib, kb, backend, device)
            last[what] = result
            if k:
                times[what].append(seconds)
                shade[what].append(result.stats["times"].get("shade", 0.0))
    stats = last["streamed"].stats
    identical = all(np.array_equal(last["resident"].images[n], last["streamed"].images[n])
                    for n in last["resident"].images)
    med = {w: statistics.median(v) for w, v in times.items()}
    return {
        "benchmark": "texture_cache", "backend": backend, "device": device, "repeat": repeat,
        "host": platform.node(), "textures": textures, "size": size, "res": res, "ratio": ratio,
        "resident_bytes": resident_bytes, "pool_bytes": int(pool_kb * 1024), "file_tiles": file_tiles,
        "median_total_s": med, "median_shade_s": {w: statistics.median(v) for w, v in shade.items()},
        "overhead": med["streamed"] / med["resident"] - 1.0,
        "all_total_s": times, "identical": identical,
        "counters": {k: stats.get(f"texture_{k}", 0) for k in (
            "fetches", "requests", "evictions", "passes", "reruns", "batches", "splits", "fallbacks",
            "host_tile_reads", "host_cache_hits", "host_evictions")},
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.texture_cache", description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="warp", choices=("warp", "opencl", "llvm"))
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--textures", type=int, default=4)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--res", type=int, default=128)
    parser.add_argument("--ratio", type=float, default=10.0, help="atlas bytes / device pool bytes")
    parser.add_argument("--dir", default=None, help="where the texture files are made (default: a temp folder)")
    parser.add_argument("--out", default=None, help="write the JSON record here")
    args = parser.parse_args(argv)
    record = run(args.backend, args.device, args.repeat, args.textures, args.size, args.res, args.ratio, args.dir)
    c = record["counters"]
    print(f"{args.backend}:{args.device}  textures {record['resident_bytes'] / 2**20:.1f} MiB, pool "
          f"{record['pool_bytes'] / 2**10:.0f} KiB (1/{args.ratio:g}), {record['file_tiles']} file tiles")
    print(f"  resident  {record['median_total_s']['resident']:.3f} s  (shade {record['median_shade_s']['resident']:.3f} s)")
    print(f"  streamed  {record['median_total_s']['streamed']:.3f} s  (shade {record['median_shade_s']['streamed']:.3f} s)"
          f"  overhead {100 * record['overhead']:+.1f}%  identical={record['identical']}")
    print(f"  fetches {c['fetches']}  reruns {c['reruns']}/{c['passes']} passes  evictions {c['evictions']}  "
          f"splits {c['splits']}  fallbacks {c['fallbacks']}  host tile reads {c['host_tile_reads']}  "
          f"host hits {c['host_cache_hits']}")
    if args.out:
        with open(args.out, "w") as f:
            json.dump(record, f, indent=1)
    return 0 if record["identical"] else 1


if __name__ == "__main__":
    sys.exit(main())
