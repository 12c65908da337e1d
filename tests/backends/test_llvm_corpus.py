"""Golden corpus for the LLVM CPU backend (conventions 8: check backends by behaviour): every
corpus shader that plans runs on the LLVM backend on grids 1x1, 2x7, 16x16 and a batch of two
grids (3x4 + 5x2), compared with the float64 reference interpreter run on each grid.

The composition, inputs, reference runs, tolerance (RTOL 2e-4, ATOL 2e-5 of the output's
magnitude), the discontinuity excuse (``warp_support.unstable``) and the ill-conditioned list
are the Warp corpus test's (``test_warp_corpus``): both backends are float32 against float64.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from rslc.backends.base import UnsupportedOp
from rslc.backends.plan import PlanError, plan
from rslc.ssa.types import Kind
from tests.backends import warp_support as S

pytest.importorskip("llvmlite")

# The Warp corpus test's constants (test_warp_corpus.py documents them; it skips without Warp,
# so they are repeated here rather than imported).
RTOL = 2e-4
ATOL = 2e-5
MAX_EXCUSED = 0.5
CASES = {"1x1": [(1, 1)], "2x7": [(2, 7)], "16x16": [(16, 16)], "3x4+5x2": [(3, 4), (5, 2)]}
ILL_CONDITIONED = {
    ("derivatives", "1x1"): (
        5e-3, "a 1x1 grid has zero derivatives, so filteredsquare() divides by its 1e-6 minimum "
              "filter width the difference of two square-wave integrals near 0.5 (test_warp_corpus)"),
}


def _describe(name, ref, got, bad, excused) -> str:
    ref, got = np.asarray(ref, dtype=np.float64), np.asarray(got, dtype=np.float64)
    where = np.argwhere(bad)[:4]
    samples = ", ".join(f"{tuple(int(i) for i in w)}: ref {ref[tuple(w)]:.7g} llvm {got[tuple(w)]:.7g}"
                        for w in where)
    return (f"{name}: {int(bad.sum())} of {bad.size} elements differ "
            f"({excused} excused as discontinuities); {samples}")


@functools.lru_cache(maxsize=None)
def compiled(name: str) -> S.Compiled:
    """Compose, plan and generate one corpus shader for the LLVM backend (once per process)."""
    from rslc.backends import llvm
    result = S.Compiled(name)
    module = S.compose(name)
    if module is None:
        result.skip = f"{name}: imager shaders are not composed into shading pipelines"
        return result
    result.module = module
    try:
        result.plan = plan(module)
        result.artifact = llvm.generate(result.plan)
    except (PlanError, UnsupportedOp) as error:
        result.skip = f"{name}: {error}"
    return result


def run_llvm(c: S.Compiled, case: S.GridCase, threads: int | None = None) -> dict:
    from rslc.backends.llvm import device
    strings = list(c.artifact.strings)
    out = device.run(c.artifact, case.warp_inputs, case.batch, seed=0, strings=strings,
                     textures=case.textures, threads=threads)
    for o in c.plan.function.outputs:
        if o.type.kind is Kind.INT:
            out[o.name] = [strings[int(t)] for t in np.atleast_1d(out[o.name])]
    return out


def compare(c: S.Compiled, grid: S.GridCase, got: dict, case: str) -> list[str]:
    """The failures of ``got`` against the reference (test_warp_corpus's rules)."""
    ref, _ = S.reference(c, grid)
    rtol = ILL_CONDITIONED.get((c.name, case), (RTOL, ""))[0]
    failures = []
    floats = [o.name for o in c.plan.function.outputs if o.type.kind is not Kind.INT]
    for o in c.plan.function.outputs:
        if o.name not in floats and got[o.name] != ref[o.name]:
            failures.append(f"{o.name}: strings {got[o.name]} != reference {ref[o.name]}")
    bad = {n: S.mismatches(ref[n], got[n], rtol, ATOL) for n in floats}
    if any(b.any() for b in bad.values()):
        shaky = S.unstable(c, grid, ref, [n for n in floats if bad[n].any()], rtol, ATOL)
        for n, vertices in shaky.items():
            excused = bad[n] & vertices.reshape(vertices.shape + (1,) * (bad[n].ndim - 1))
            still = bad[n] & ~excused
            count = excused.reshape(excused.shape[:1] + (-1,)).any(axis=1).sum() if excused.ndim else 0
            if still.any() or count > MAX_EXCUSED * max(vertices.size, 1):
                failures.append(_describe(n, ref[n], got[n], still if still.any() else bad[n],
                                          int(excused.sum())))
    return failures


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("name", S.CORPUS_NAMES)
def test_corpus_shader_matches_reference(name, case):
    c = compiled(name)
    if c.skip:
        pytest.skip(c.skip)
    grid = S.grid_case(c, CASES[case])
    failures = compare(c, grid, run_llvm(c, grid), case)
    assert not failures, f"{name} {case} on llvm:\n" + "\n".join(failures)
