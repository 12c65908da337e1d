"""The LLVM CPU backend: a composed, optimised module's kernel plan becomes one LLVM IR module
(through ``llvmlite.ir``) of one function per stage, each shading a range of grids with the
vertices in an inner loop that LLVM's loop vectoriser works on, JIT-compiled by llvmlite's
MCJIT for the host CPU at -O3 and run on a thread pool through ctypes.

* :mod:`.values` -- the embedded IR language (float/int/bool/triple wrappers, ``irfunc``).
* :mod:`.codegen` -- function structure: slots, grid and vertex loops, loads/stores.
* :mod:`.pieces` -- uniform loops hoisted out of the vertex loops (so those vectorise).
* :mod:`.emit` -- one emitter per SSA op (``EMITTERS``).
* :mod:`.library`, :mod:`.noiselib`, :mod:`.texturelib` -- the float32 shadeop library
  (math, colour, splines, noise, texture/environment/shadow lookups), in LLVM IR.
* :mod:`.device` -- JIT, object-code cache and ``run(artifact, inputs, batch)``.

``Artifact.source`` is the textual LLVM IR before optimisation (``rslc --target llvm``).
"""

from __future__ import annotations

NAME = "llvm"
VERSION = "0.1.0"


def generate(plan):
    """The :class:`~rslc.backends.base.Artifact` of a kernel plan (raises UnsupportedOp for an
    op without an LLVM emitter)."""
    from .codegen import ModuleGen
    content_hash = plan.content_hash(NAME, VERSION)
    return ModuleGen(plan, VERSION, f"rslc_llvm_{content_hash}").generate(content_hash)


__all__ = ["NAME", "VERSION", "generate"]
