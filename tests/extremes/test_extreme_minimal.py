"""Model only what a scene requires ([measure] part 5).

Measured: an opaque scene samples into the z-buffer only (stats records == 0, sample_slots
== 0, and the record arrays are never grown past their 1-entry placeholder), a half-opaque
one does (the control); a "constant" surface lit by 3 lights compiles a kernel whose body
never reads a light input (matte, the control, does); an AOV display adds exactly its own
channel and nothing else; an object without displacement has no displacement inputs (one
with a displacement shader, the control, does)."""

import re

import pytest

import runtime
from runtime.ri import parse_rib_string
from runtime.sampling.framebuffer import Framebuffer
from runtime.shading.pipeline import pipeline_for

LIGHTS = """
    LightSource "pointlight" 1 "from" [1 2 -1] "intensity" 10
    LightSource "distantlight" 2 "from" [0 0 0] "to" [0 0 1]
    LightSource "pointlight" 3 "from" [-1 2 -1] "intensity" 10
"""


def scene(body: str, displays: str = ""):
    return parse_rib_string(f"""
        Format 32 32 1
        PixelSamples 2 2
        PixelFilter "box" 1 1
        Projection "perspective" "fov" 40
        {displays}
        WorldBegin
          {LIGHTS}
          {body}
        WorldEnd""")


OPAQUE = 'Surface "plastic" Translate 0 0 5 Sphere 1 -1 1 360'
HALF = 'Surface "plastic" Opacity [0.5 0.5 0.5] Translate 0 0 5 Sphere 1 -1 1 360'


@pytest.mark.parametrize("body, transparent", [(OPAQUE, False), (HALF, True)])
def test_only_transparent_scenes_allocate_sample_records(monkeypatch, body, transparent):
    grown = []
    original = Framebuffer._alloc_records

    def spy(self, capacity):
        grown.append(capacity)
        return original(self, capacity)

    monkeypatch.setattr(Framebuffer, "_alloc_records", spy)
    result = runtime.render(scene(body), write=False, scheduler="none")
    assert float(result.images["a"].sum()) > 50
    if transparent:
        assert result.stats["records"] > 0 and result.stats["sample_slots"] > 0
        assert max(grown) >= result.stats["records"]
    else:
        assert result.stats["records"] == 0 and result.stats["sample_slots"] == 0
        assert grown == [0]            # the placeholder only (capacity max(1, 0))


def kernel_bodies(artifact) -> str:
    """The generated source without the kernels' signatures (the arguments are always there;
    the question is whether the body reads them)."""
    return "\n".join(line for line in artifact.source.splitlines()
                     if not line.lstrip().startswith("def "))


@pytest.mark.parametrize("surface, lit", [("constant", False), ("matte", True)])
def test_constant_surface_compiles_no_light_loop(surface, lit):
    s = scene(f'Surface "{surface}" Translate 0 0 5 Sphere 1 -1 1 360')
    pipeline = pipeline_for(s.primitives[0], s, "warp")
    assert pipeline.light_count == 3
    body = kernel_bodies(pipeline.artifact)
    # Varying light inputs are kernel arguments; uniform ones live in the packed buffers,
    # which list only the slots some kernel reads (warp codegen docstring).
    packed = [name for slots in pipeline.artifact.meta["packed"].values() for name, _, _ in slots]
    light_reads = re.findall(r"\ba_light\d+_\w+", body) + [n for n in packed if n.startswith("light")]
    if lit:
        assert light_reads, "control: matte must read its lights"
    else:
        assert light_reads == [], sorted(set(light_reads))
        assert "illuminance" not in body


def test_an_unused_aov_costs_nothing_and_a_used_one_adds_only_itself():
    plain = runtime.render(scene(OPAQUE), write=False, scheduler="none")
    with_n = runtime.render(scene(OPAQUE, 'Display "+n.tif" "file" "N"'), write=False, scheduler="none")
    assert set(plain.images) == {"Ci", "Oi", "a", "z"}
    assert set(with_n.images) - set(plain.images) == {"N"}
    assert with_n.images["N"].shape == (32, 32, 3)
    for name in plain.images:            # the extra channel changes nothing else
        assert with_n.images[name].tobytes() == plain.images[name].tobytes(), name


@pytest.mark.parametrize("displacement", [None, "displace_noise"])
def test_no_displacement_means_no_displacement_inputs(displacement):
    disp = f'Displacement "{displacement}" ' if displacement else ""
    s = scene(f'{disp}Surface "matte" Translate 0 0 5 Sphere 1 -1 1 360')
    pipeline = pipeline_for(s.primitives[0], s, "warp")
    names = [slot.name for slot in pipeline.artifact.inputs]
    disp_inputs = [n for n in names if n.startswith("displacement:")]
    if displacement:
        assert "displacement" in pipeline.roles and disp_inputs
    else:
        assert "displacement" not in pipeline.roles and disp_inputs == []
        assert "displacement" not in pipeline.artifact.source
