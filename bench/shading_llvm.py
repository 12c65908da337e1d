"""LLVM CPU backend throughput beside Warp cpu and PoCL OpenCL, one process, same inputs.

    python -m bench.shading_llvm [--grids 256] [--grid 16] [--repeat 7] [--threads N]
                                 [--backends llvm,warp:cpu,opencl] [--workloads plastic12,noise]

Workloads: ``plastic12`` is bench/shading.py's (corpus plastic lit by 12 point lights);
``noise`` a long noise-heavy surface (an 8-octave fBm of 3D noise with a vector-noise domain
warp, a pnoise and a cellnoise term, one point light).  For every backend the kernel time of
the shading alone (``run(..., timings=, repeat=)``: no uploads for the GPU-style backends, no
buffer set-up for LLVM) is the median of ``--repeat`` launches after a warm-up that builds;
vertices/s = vertices / that median.  ``run()`` wall time (with inputs packed, outputs read
back) is printed beside it.  LLVM uses ``--threads`` (default: every core).
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import tempfile
import time

from bench.shading import batch_inputs, pipeline_module
from rslc.driver import artifact

NOISE_SURFACE = """surface noisy(float Ks = .5, roughness = .1, octaves = 8)
{
    point PP = transform("shader", P) * 3;
    vector warp = vector noise(PP * 0.5) - 0.5;
    PP += warp * 0.8;
    float sum = 0, amp = 1, freq = 1;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * (noise(PP * freq) - 0.5);
        amp *= 0.5; freq *= 2.03;
    }
    float cells = float cellnoise(PP * 4);
    float ring = pnoise(PP, point (4, 4, 4));
    color base = mix(color (0.2, 0.3, 0.6), color (0.9, 0.8, 0.5), clamp(sum + 0.5, 0, 1));
    base = mix(base, color (cells, ring, 1 - cells), 0.2);
    normal Nf = faceforward(normalize(N), I);
    Oi = Os;
    Ci = Os * (base * diffuse(Nf) + Ks * specular(Nf, -normalize(I), roughness));
}
"""


def noise_module():
    from rslc.compose import ShaderInstance, assemble
    from rslc.driver import FrontendOptions, frontend, frontend_file, lower
    options = FrontendOptions(include_dirs=("shaders_corpus/include",))
    surface = frontend(NOISE_SURFACE, "noisy.sl")
    assert surface.ok, [d.header() for d in surface.sink.errors]
    light = lower(frontend_file("shaders_corpus/pointlight.sl", options))
    return assemble(surface=ShaderInstance(lower(surface), {}),
                    lights=[ShaderInstance(light, {"intensity": 4.0, "from": (1.0, 2.0, -3.0), "__set_from": True},
                                           handle="0")])


WORKLOADS = {"plastic12": lambda: pipeline_module(12, "plastic"), "noise": noise_module}


def measure(workload: str, target: str, device: str, grids: int, size: int, repeat: int, threads: int) -> dict:
    make = WORKLOADS[workload]
    t0 = time.perf_counter()
    art = artifact(make(), target)
    generate = time.perf_counter() - t0
    inputs, batch = batch_inputs(make(), grids, size, art)
    dev = importlib.import_module(f"rslc.backends.{target}.device")
    kwargs = {"warp": {"device": device}, "opencl": {}, "llvm": {"threads": threads}}[target]
    small, one = batch_inputs(make(), 1, size, art)
    t0 = time.perf_counter()
    dev.run(art, small, one, **kwargs)                  # build (first use)
    build = time.perf_counter() - t0
    dev.run(art, inputs, batch, **kwargs)               # warm-up on the full batch
    runs = []
    for _ in range(max(1, repeat // 2)):
        t0 = time.perf_counter()
        dev.run(art, inputs, batch, **kwargs)
        runs.append(time.perf_counter() - t0)
    kernel: list = []
    dev.run(art, inputs, batch, timings=kernel, repeat=repeat, **kwargs)
    n = grids * size * size
    return {"workload": workload, "backend": f"{target}:{device}" if device else target, "vertices": n,
            "kernel_s": statistics.median(kernel), "run_s": statistics.median(runs), "generate_s": generate,
            "build_s": build, "kernels": len(art.kernels)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, default=256)
    parser.add_argument("--grid", type=int, default=16)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--backends", default="llvm,warp:cpu,opencl")
    parser.add_argument("--workloads", default="plastic12,noise")
    args = parser.parse_args()
    os.environ.setdefault("WARP_CACHE_PATH", tempfile.mkdtemp(prefix="warp-bench-"))
    os.environ.setdefault("POCL_CACHE_DIR", tempfile.mkdtemp(prefix="pocl-bench-"))
    os.environ.setdefault("RSLC_LLVM_CACHE", tempfile.mkdtemp(prefix="llvm-bench-"))
    print(f"{args.grids} grids of {args.grid}x{args.grid}, median of {args.repeat}; llvm threads {args.threads}; "
          f"{os.cpu_count()} cores")
    for workload in args.workloads.split(","):
        for item in args.backends.split(","):
            target, _, device = item.partition(":")
            try:
                r = measure(workload, target, device, args.grids, args.grid, args.repeat, args.threads)
            except Exception as error:   # noqa: BLE001 - a missing device must not stop the others
                print(f"{workload:10s} {item:10s} unavailable: {type(error).__name__}: {error}")
                continue
            print(f"{workload:10s} {r['backend']:10s} {r['kernel_s'] * 1e3:9.2f} ms  "
                  f"{r['vertices'] / r['kernel_s'] / 1e6:8.2f} Mvertices/s   run() {r['run_s'] * 1e3:8.2f} ms  "
                  f"generate {r['generate_s'] * 1e3:6.0f} ms  build {r['build_s'] * 1e3:7.0f} ms  "
                  f"{r['kernels']} kernel(s)")


if __name__ == "__main__":
    main()
