"""``renderants scene.rib [-o out] [--backend warp|opencl|llvm] [--device cpu|cuda|cuda:N]
[--progress] [--stats]``: render a RIB file.

Exit status: 0 when every display was written; 1 for bad input (RIB, shader, options, files),
each reported as one line (``file:line:col: error: ...`` where known), never a traceback; 2
for bad command-line usage.  Nothing is written for a frame that fails: images are written
through a temporary file and renamed, so an existing file is never replaced by a partial one.
``--stats`` prints the frame statistics (like PRMan's): primitives, grids, micropolygons,
samples, per-stage times and peak memory.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import warnings


def _device_ok(device: str) -> bool:
    return device == "cpu" or device == "cuda" or (device.startswith("cuda:") and device[5:].isdigit())


def _print_stats(result, device: str) -> None:
    s = result.stats
    lines = ["RenderAnts statistics",
             f"  primitives      {s.get('primitives', 0)}",
             f"  patches         {s.get('patches', 0)}",
             f"  grids           {s.get('grids', 0)}",
             f"  micropolygons   {s.get('micropolygons', 0)}",
             f"  shaded vertices {s.get('shaded_vertices', 0)}"]
    labels = {"nonfinite_vertices": "non-finite vertices (set to black)", "subpixels": "sample points",
              "texture_fetches": "texture tiles fetched", "texture_reruns": "texture re-runs", "covered_subpixels": "covered samples",
              "records": "transparent sample records", "sample_slots": "record slots reserved"}
    for key, label in labels.items():
        if key in s:
            lines.append(f"  {label:<15} {s[key]}")
    if "regions" in s:
        lines.append(f"  regions         {s['regions']}")
        lines.append(f"  memory budget   {s['memory_budget'] / 2**20:.1f} MiB (reserve "
                     f"{s['memory_reserve'] / 2**20:.1f} MiB), largest region estimate "
                     f"{s['estimated_region_peak'] / 2**20:.1f} MiB, tracked peak {s['tracked_peak'] / 2**20:.1f} MiB")
    for d in s.get("devices", []):       # several devices (work stealing, paper 6)
        lines.append(f"  {d['device']:<8} regions {d['regions']} (steals {d['steals']}), "
                     f"records {d['records']}, busy {d['busy_s']:.3f} s, idle {d['idle_s']:.3f} s")
    times = s.get("times", {})
    total = sum(times.values())
    lines.append("  time per stage (s):")
    for name, value in times.items():
        lines.append(f"    {name:<10} {value:8.3f}")
    lines.append(f"    {'total':<10} {total:8.3f}")
    peak_host = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    lines.append(f"  peak host memory   {peak_host:.0f} MiB")
    if device.startswith("cuda"):
        try:
            import warp as wp
            lines.append(f"  peak device memory {wp.get_mempool_used_mem_high(device) / 2**20:.0f} MiB")
        except Exception:  # mempool statistics are optional in Warp builds
            pass
    print("\n".join(lines), file=sys.stderr)


def _init_warp_quietly() -> None:
    """Initialise Warp with its native missing-CUDA-driver notice (printed by C code on every
    machine without a GPU, and harmless there) kept off the user's terminal."""
    from runtime.devices.warp_device import init
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            init()
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["txmake"]:         # renderants txmake in.tif out.tx [--wrap ...]
        from runtime.textures.txmake import main as txmake_main
        return txmake_main(argv[1:])
    if argv[:1] == ["view"]:           # renderants view scene.rib [--port 8642] (runtime.viewer)
        from runtime.viewer.serve import main as view_main
        return view_main(argv[1:])
    parser = argparse.ArgumentParser(prog="renderants", description="Render a RenderMan RIB file.")
    parser.add_argument("scene", help="RIB file")
    parser.add_argument("-o", "--output", help="output image (overrides the first Display's file name)")
    parser.add_argument("--backend", default="auto", choices=("auto", "warp", "opencl", "llvm"),
                        help="shading backend (default auto: llvm on the CPU, warp on CUDA)")
    parser.add_argument("--device", default=None,
                        help="cpu (default), cuda or cuda:N: where geometry, sampling and Warp shading run; "
                             "a list (cuda:0,cuda:1 or cpu,cpu) renders on several devices by work stealing")
    parser.add_argument("--ray", default=None, metavar="ADDRESS",
                        help="render the frame's screen regions as Ray tasks on the cluster at ADDRESS "
                             "(local: start a local cluster); needs the 'cluster' extra (pip install ray)")
    parser.add_argument("--scheduler", default="memory", choices=("memory", "bucket", "none"),
                        help="memory: regions sized to the device-memory budget (default); bucket: "
                             "static buckets (--bucket-size); none: the whole frame at once")
    parser.add_argument("--memory", type=float, default=None, metavar="MB",
                        help='device-memory budget (default: Option "limits" "devicememory", else free memory)')
    parser.add_argument("--bucket-size", type=int, default=None, metavar="N",
                        help="bucket size in pixels for --scheduler bucket (default: the largest "
                             "power of two that fits the memory budget)")
    parser.add_argument("--motion", default=None, choices=("stochastic", "accumulate"),
                        help="motion blur / depth of field method (default: Option \"render\" "
                             "\"motionmethod\", else stochastic; the paper's is accumulate)")
    parser.add_argument("--progress", action="store_true", help="show a progress bar")
    parser.add_argument("--stats", action="store_true", help="print frame statistics")
    args = parser.parse_args(argv)
    device = args.device or "cpu"
    if args.memory is not None and args.memory <= 0:
        parser.error("--memory: the budget must be a positive number of MB")
    if args.bucket_size is not None and args.bucket_size < 1:
        parser.error("--bucket-size: N must be at least 1")
    devices = device.split(",")
    if not all(_device_ok(d.strip()) for d in devices):
        parser.error(f"--device: expected cpu, cuda or cuda:N (or a comma-separated list), not {device!r}")
    if args.output:
        folder = os.path.dirname(os.path.abspath(args.output))
        if not os.path.isdir(folder):
            print(f"renderants: error: {args.output}: directory {folder} does not exist", file=sys.stderr)
            return 1
    os.environ.setdefault("WARP_CACHE_PATH", os.path.join(os.path.expanduser("~"), ".cache", "renderants", "warp"))
    from runtime.renderer import RenderError, render

    def one_line_warning(message, category, filename, lineno, file=None, line=None):
        print(f"renderants: warning: {message}", file=sys.stderr)

    warnings.showwarning = one_line_warning
    try:
        _init_warp_quietly()
        if args.ray is not None:
            from runtime.multidevice.ray_cluster import render_on_ray
            result = render_on_ray(args.scene, address=args.ray, backend=args.backend, output=args.output,
                                   scheduler=args.scheduler, memory_mb=args.memory, bucket_size=args.bucket_size,
                                   motion=args.motion)
        elif "cuda" in device:
            import warp as wp
            if wp.get_cuda_device_count() == 0:
                print("renderants: error: --device cuda: no CUDA device on this machine", file=sys.stderr)
                return 1
        if args.ray is None:
            result = render(args.scene, backend=args.backend, device=device, output=args.output,
                            progress=args.progress, stats=args.stats, scheduler=args.scheduler,
                            memory_mb=args.memory, bucket_size=args.bucket_size, motion=args.motion)
    except RenderError as error:
        print(f"renderants: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("renderants: interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as error:  # a renderer bug, not bad input: one line unless debugging
        if os.environ.get("RENDERANTS_DEBUG"):
            raise
        print(f"renderants: internal error: {type(error).__name__}: {error} "
              f"(set RENDERANTS_DEBUG=1 for the traceback)", file=sys.stderr)
        return 2
    for path in result.written:
        print(f"renderants: wrote {path}", file=sys.stderr)
    if args.stats:
        _print_stats(result, device)
    return 0


if __name__ == "__main__":
    sys.exit(main())
