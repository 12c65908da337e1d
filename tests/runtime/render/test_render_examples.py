"""The example scenes render as their golden images on every backend, and backends agree.

Tolerances: the golden images were rendered by Warp on the CPU.  Warp cpu reproduces them to
float rounding (max 1e-5).  Another backend or device evaluates the same float32 shader code
with different instruction selection (fused multiply-add, transcendental implementations), so
a shading value may move by ~1e-6 relative; where such a value decides a sample's coverage or
a depth order the pixel changes by up to a whole micropolygon's share, so OpenCL vs Warp is
compared by the mean absolute difference (< 2e-4) and the fraction of pixels off by more than
1/255 (< 0.5 %).
"""

import numpy as np
import pytest

from tests.runtime.render.golden_images import SCENES, load, path_of, render_rgba


@pytest.mark.parametrize("name", SCENES)
def test_warp_cpu_matches_golden_image(name):
    got = render_rgba(name, "warp", "cpu")
    want = load(path_of(name))
    assert got.shape == want.shape
    np.testing.assert_allclose(got, want, atol=1e-5)


@pytest.mark.parametrize("name", SCENES)
def test_opencl_agrees_with_warp(name):
    pytest.importorskip("pyopencl")
    got = render_rgba(name, "opencl", "cpu")
    want = load(path_of(name))
    diff = np.abs(got - want)
    assert diff.mean() < 2e-4, diff.mean()
    assert np.mean(np.max(diff, axis=-1) > 1 / 255) < 0.005


@pytest.mark.parametrize("name", SCENES)
def test_llvm_cpu_matches_golden_image(name):
    """The llvm JIT (the CPU default) compiles the same float32 shader code through LLVM:
    measured identical to Warp cpu on every example; held to Warp's own tolerance."""
    got = render_rgba(name, "llvm", "cpu")
    want = load(path_of(name))
    np.testing.assert_allclose(got, want, atol=1e-5)
