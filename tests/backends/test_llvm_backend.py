"""The LLVM CPU backend beyond the corpus (``test_llvm_corpus``): barriers in nested uniform
control flow (flattened ifs, host-driven loops), divergent varying ``if``/``while``, both
derivative schemes, texture/environment/shadow lookups, bit-identical results for any thread
count, the object-code cache, the CLI's IR output and the unsupported-op error.

Numbers are compared with the float64 reference interpreter with the corpus tolerance
(RTOL 2e-4, ATOL 2e-5 of the output's magnitude), reusing the other backends' test helpers.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("llvmlite")

from rslc.backends import llvm  # noqa: E402
from rslc.backends.base import UnsupportedOp  # noqa: E402
from rslc.backends.llvm import device  # noqa: E402
from rslc.backends.plan import plan  # noqa: E402
from tests.backends import kernel_corpus  # noqa: E402
from tests.backends import test_barriers as B  # noqa: E402
from tests.backends import test_derivative_scheme as D  # noqa: E402
from tests.backends import test_textures as T  # noqa: E402


@pytest.fixture(autouse=True, scope="module")
def _cache_dir(tmp_path_factory):
    """A private object cache for this module (the tests count compilations)."""
    import os
    old = os.environ.get("RSLC_LLVM_CACHE")
    os.environ["RSLC_LLVM_CACHE"] = str(tmp_path_factory.mktemp("llvm-cache"))
    yield
    if old is None:
        os.environ.pop("RSLC_LLVM_CACHE", None)
    else:
        os.environ["RSLC_LLVM_CACHE"] = old


# ---------------------------------------------------------------------------------- barriers
@pytest.mark.parametrize("batch", list(B.BATCHES))
@pytest.mark.parametrize("name", B.NESTED)
def test_nested_barriers_match_the_reference(name, batch):
    c = B.nested_case(name)
    kernel, ref = B.OVERRIDES.get(name, (None, None))
    inputs, expected = B.reference(c, B.BATCHES[batch], kernel, ref)
    got = device.run(llvm.generate(c.plan), inputs, B.BATCHES[batch])
    B.check(name, got, expected, batch)


# ---------------------------------------------------------------------------------- varying control flow
DIVERGENT = """surface t() { float acc = 0, k = 0;
  while (k < s * 10) { k += 1; if (mod(k, 3) == 0) { acc += k * t; } else { acc -= 0.5; } }
  float j = 0;
  while (j < 4) { j += 1; if (t > j / 5) { break; } acc += noise(P * j); }
  if (t > 0.5) { Ci = color(acc, k, j); } else { Ci = color(sin(acc), 0, k); } }"""


def test_divergent_varying_if_and_while_match_the_reference():
    module = B.compose_source("divergent", DIVERGENT)
    ops = list(module.functions[module.entry].walk())
    loops = [op for op in ops if op.name == "while"]
    assert loops and all(op.regions[0].block.terminator.operands[0].type.varying for op in loops)
    assert any(op.name == "if" and op.operands[0].type.varying for op in ops)
    c = B.case_of("divergent", module)
    art = llvm.generate(c.plan)
    for batch_name, batch in B.BATCHES.items():
        inputs, expected = B.reference(c, batch)
        got = device.run(art, inputs, batch)
        B.check("divergent", got, expected, batch_name)
        trips = np.asarray(got["Ci"])[:, 1]
        assert len(np.unique(trips)) > 2   # the vertices really diverged


# ---------------------------------------------------------------------------------- derivatives
@pytest.mark.parametrize("batch", list(D.BATCHES))
@pytest.mark.parametrize("scheme", D.SCHEMES)
@pytest.mark.parametrize("name", D.KERNEL_SHADERS)
def test_derivative_schemes_match_the_reference(name, scheme, batch):
    c = D._case(name, scheme)
    art = llvm.generate(c.plan)
    assert art.meta["loops"] == [] or art.kernels
    inputs, expected = kernel_corpus.reference(c, D.BATCHES[batch])
    got = device.run(art, inputs, D.BATCHES[batch], strings=list(art.strings), textures=kernel_corpus.textures())
    D._check(c, got, expected)


def test_schemes_generate_different_code():
    forward, centered = (llvm.generate(D._case("derivatives", s).plan) for s in ("forward", "centered"))
    assert forward.content_hash != centered.content_hash
    assert forward.source.split("\n", 1)[1] != centered.source.split("\n", 1)[1]


# ---------------------------------------------------------------------------------- textures
@pytest.mark.parametrize("wrap", ["periodic", "clamp", "black"])
@pytest.mark.parametrize("case", list(T.CASES))
def test_texture_lookups_match_the_reference(case, wrap):
    art = llvm.generate(T.probe_module()[1])
    a = T.atlas(wrap)
    for grid in T.GRIDS.values():
        _, want = T.reference(a, grid, **T.CASES[case])
        inputs, _ = T._grid(grid, T.CASES[case])
        T.assert_close(device.run(art, inputs, [grid], textures=a), want)


def test_missing_maps_give_fill():
    art = llvm.generate(T.probe_module()[1])
    inputs, _ = T._grid((16, 16), {"fill": 0.5})
    got = device.run(art, inputs, [(16, 16)], textures=None)
    assert np.all(got["tex"] == 0.5) and np.all(got["env"] == 0.5) and np.all(got["shd"] == 0.0)


# ---------------------------------------------------------------------------------- threads
@pytest.mark.parametrize("name", ["wood", "uberlight", "loops_break_n"])
def test_results_do_not_depend_on_the_thread_count(name):
    c = kernel_corpus.case(name)
    art = llvm.generate(c.plan)
    batch = [(7, 5), (16, 16), (1, 1), (3, 9), (12, 4), (2, 2), (9, 9), (5, 1)] * 3
    inputs, _ = kernel_corpus.reference(c, batch)
    one = device.run(art, inputs, batch, threads=1, textures=kernel_corpus.textures())
    four = device.run(art, inputs, batch, threads=4, textures=kernel_corpus.textures())
    assert device._chunks([nu * nv for nu, nv in batch], 16) != [(0, len(batch))]
    for key in one:
        assert np.array_equal(one[key], four[key], equal_nan=True), key


def test_chunks_cover_every_grid_once():
    sizes = [5, 1, 256, 3, 3, 70, 1, 1, 1, 40]
    for count in (1, 2, 3, 7, 10, 40):
        chunks = device._chunks(sizes, count)
        assert chunks[0][0] == 0 and chunks[-1][1] == len(sizes) and len(chunks) <= count
        assert all(a[1] == b[0] for a, b in zip(chunks, chunks[1:])) and all(lo < hi for lo, hi in chunks)


# ---------------------------------------------------------------------------------- cache
def test_unchanged_pipeline_is_not_jit_compiled_again():
    module = B.compose_source("cached", "surface t(float k = 0.123456) { Ci = color(s * k, noise(P), t); }")
    c = B.case_of("cached", module)
    art = llvm.generate(c.plan)
    batch = [(4, 4)]
    inputs, _ = B.reference(c, batch)
    jit = device.STATS["jit"]
    first = device.run(art, inputs, batch)
    assert device.STATS["jit"] == jit + 1            # compiled once ...
    again = llvm.generate(plan(B.compose_source("cached", "surface t(float k = 0.123456) "
                                                          "{ Ci = color(s * k, noise(P), t); }")))
    assert again.content_hash == art.content_hash
    device.run(again, inputs, batch)
    assert device.STATS["jit"] == jit + 1            # ... not again in this process,
    device.clear_memory_cache()
    hits = device.STATS["disk_hits"]
    second = device.run(again, inputs, batch)
    assert device.STATS["jit"] == jit + 1            # nor after a restart: the object comes from disk
    assert device.STATS["disk_hits"] == hits + 1
    assert np.array_equal(first["Ci"], second["Ci"])
    other = llvm.generate(plan(B.compose_source("cached", "surface t(float k = 0.5) { Ci = s * k; }")))
    device.run(other, inputs, batch)
    assert device.STATS["jit"] == jit + 2            # a changed pipeline is compiled


# ---------------------------------------------------------------------------------- CLI, errors
def test_cli_writes_the_ir(tmp_path, capsys):
    from rslc.cli import main
    source = tmp_path / "shade.sl"
    source.write_text("surface shade(float Kd = 0.5) { Ci = Kd * color(s, t, noise(P)); Oi = Os; }\n")
    out = tmp_path / "shade.ll"
    assert main([str(source), "--target", "llvm", "-o", str(out)]) == 0
    text = out.read_text()
    assert "define void @\"stage0\"" in text or "define void @stage0" in text
    assert "rslc's llvm backend" in text
    sidecar = json.loads((tmp_path / "shade.ll.json").read_text())
    assert sidecar["backend"] == "llvm" and sidecar["kernels"] == ["stage0"]
    import llvmlite.binding as binding
    device._llvm()
    binding.parse_assembly(text).verify()


def test_unsupported_op_names_the_op_and_the_backend(monkeypatch):
    from rslc.backends.llvm import emit
    c = kernel_corpus.case("plastic")
    monkeypatch.delitem(emit.EMITTERS, "normalize")
    with pytest.raises(UnsupportedOp) as error:
        llvm.generate(c.plan)
    assert error.value.backend == "llvm" and error.value.op_name == "normalize"
    assert "llvm backend: no emitter for op 'normalize'" in str(error.value)


def test_runtime_strings_are_unsupported():
    module = kernel_corpus.compose("strings")
    with pytest.raises(UnsupportedOp, match=r"llvm backend: no emitter for op 'format \(strings computed"):
        llvm.generate(plan(module))


def test_line_map_points_at_the_shader():
    c = kernel_corpus.case("plastic")
    art = llvm.generate(c.plan)
    assert art.line_map and all(where.startswith("shaders_corpus/") for where in art.line_map.values())
    assert any("plastic.sl" in where for where in art.line_map.values())
    lines = art.source.split("\n")
    line = next(k for k, where in art.line_map.items() if "plastic.sl" in where)
    assert '%"rsl' in lines[line - 1]


def test_broken_ir_is_a_build_error_at_the_rsl_line():
    import dataclasses
    from rslc.backends.base import BuildError
    c = kernel_corpus.case("plastic")
    art = llvm.generate(c.plan)
    line = next(k for k, where in art.line_map.items() if "plastic.sl" in where)
    lines = art.source.split("\n")
    lines[line - 1] = lines[line - 1].split("=")[0] + "= fadd float %undefined_value, 1.0"
    broken = dataclasses.replace(art, source="\n".join(lines), content_hash="broken" + art.content_hash)
    with pytest.raises(BuildError, match=r"plastic\.sl:\d+: llvm build failed \(IR line"):
        device.load(broken)


def test_the_vertex_loop_is_vectorised():
    """plastic's column loop has no inner loop: LLVM's loop vectoriser makes a vector body of it."""
    text = device.optimised_ir(llvm.generate(kernel_corpus.case("plastic").plan))
    assert "vector.body" in text
    assert any(f"<{w} x float>" in text for w in (4, 8, 16))


@pytest.mark.parametrize("name", ["noise_family", "wood", "arrays", "compound_assign"])
def test_hoisted_uniform_loops_change_nothing(name, monkeypatch):
    """pieces.py: a uniform loop run at grid level around vertex loops computes, per vertex,
    what the loop inside the vertex loop computes, bit for bit."""
    from rslc.backends.llvm import pieces
    c = kernel_corpus.case(name)
    hoisted = llvm.generate(c.plan)
    assert hoisted.meta["scratch"] > 0            # the shader has a hoisted loop
    monkeypatch.setattr(pieces, "HOIST_UNIFORM_LOOPS", False)
    inline = llvm.generate(c.plan)
    assert inline.meta["scratch"] == 0 and inline.source != hoisted.source
    batch = [(16, 16), (3, 5), (1, 1)]
    inputs, _ = kernel_corpus.reference(c, batch)
    a = device.run(hoisted, inputs, batch, textures=kernel_corpus.textures())
    b = device.run(inline, inputs, batch, textures=kernel_corpus.textures())
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key


def test_a_noise_octave_loop_is_vectorised():
    """The bench's fBm surface: its uniform octave loop is hoisted, so the vertex loops inside
    it vectorise."""
    from bench.shading_llvm import noise_module
    from rslc.driver import artifact
    art = artifact(noise_module(), "llvm")
    assert art.meta["scratch"] > 0
    assert "vector.body" in device.optimised_ir(art)


def test_every_stage_uses_one_scratch_stride():
    """wood hoists loops in two stages needing 28 and 12 scratch floats per vertex: both must
    index scratch with the artifact's stride (28), since one thread's chunk may run stage 1
    while another's runs stage 0 over the same buffer."""
    import re
    from rslc.backends.llvm.codegen import ModuleGen
    c = kernel_corpus.case("wood")
    widths = [p.width for p in ModuleGen(c.plan, llvm.VERSION, "probe").pieces]
    assert len({w for w in widths if w}) == 2
    art = llvm.generate(c.plan)
    stride = art.meta["scratch"]
    assert stride == max(widths)
    for k, width in enumerate(widths):
        body = art.source.split(f'define void @"stage{k}"')[1].split("\ndefine ")[0]
        factors = set(re.findall(r'mul i32 %"[^"]+", (\d+)', body))
        if width:
            assert str(stride) in factors and (width == stride or str(width) not in factors)


def test_hoisted_stages_on_many_threads_match_one_thread():
    c = kernel_corpus.case("wood")
    art = llvm.generate(c.plan)
    batch = [(16, 16), (3, 5), (1, 1), (8, 8)]
    inputs, _ = kernel_corpus.reference(c, batch)
    one = device.run(art, inputs, batch, threads=1, textures=kernel_corpus.textures())
    for _ in range(20):
        many = device.run(art, inputs, batch, threads=4, textures=kernel_corpus.textures())
        assert np.array_equal(one["Ci"], many["Ci"], equal_nan=True)
