#!/usr/bin/env bash
# The GPU measurements of BENCHMARKS.md, as run on the lent NVIDIA machine (after the Warp and
# pyopencl wheels were installed into /tmp/site, see ../shared/hooks/device-wheels.sh).
#   bash bench/gpu_session.sh tests   # golden corpus + renders on cuda vs the CPU goldens
#   bash bench/gpu_session.sh bench   # shading, split+dice and render benchmarks
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD
export WARP_CACHE_PATH=/tmp/warpcache POCL_CACHE_DIR=/tmp/poclcache RENDERANTS_DEVICE=cuda:0
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
case "${1:-tests}" in
  tests)
    python3 -m pytest -q -p no:cacheprovider tests/backends/test_opencl_corpus.py \
      tests/backends/test_warp_corpus.py tests/backends/test_textures.py \
      tests/backends/test_barriers.py -k "not cpu" 2>&1 | tail -4
    python3 -m pytest -q -p no:cacheprovider tests/runtime/gpu 2>&1 | tail -4
    ;;
  bench)
    python3 -m bench.shading --grids 16384 --repeat 7 --backends warp:cuda:0,opencl:default --bandwidth 3350
    python3 -m bench.dice --patches 100000 --device cuda:0 --repeat 3
    python3 -m bench.render --device cuda:0 --res 640x480 --samples 4,8 --repeat 3
    ;;
  sched)
    python3 -m bench.scheduler --device cuda:0 --res 640x480 --memory 64,256 --repeat 3
    ;;
  scenes)      # Table 1 classes at (or towards) the paper's size; JSON records into $OUT
    for spec in character:1 ants:1 indoor:0.5 grass:0.25 hair:0.25; do
      name=${spec%%:*}; scale=${spec##*:}
      timeout 170 python3 -m bench run "$name" --scale "$scale" --device cuda:0 --repeat 2 \
        --out "${OUT:-/tmp}/scene_${name}.json" 2>&1 | grep -v "^Warp" | tail -3
    done
    ;;
  effects)     # textures out of core, motion/DOF methods, session edits, threads over one GPU
    timeout 120 python3 -m bench.texture_cache --device cuda:0 --res 512 --repeat 3 2>&1 | tail -6
    timeout 120 python3 -m bench.texture_cache --device cuda:0 --res 512 --repeat 3 --ratio 100 2>&1 | tail -6
    timeout 150 python3 -m bench.motion --device cuda:0 --repeat 3 2>&1 | tail -12
    timeout 150 python3 -m bench.session --device cuda:0 --repeat 5 2>&1 | tail -14
    timeout 120 python3 -m bench.multidevice --devices cuda:0,cuda:0 --counts 1,2 --scale 0.05 --check 2>&1 | tail -10
    ;;
esac
