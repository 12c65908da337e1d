"""Objects sharing a compiled pipeline are shaded in one call (Warp and llvm: each object its
own row of uniform inputs -- parameters, spaces -- and its own seed); the image equals the one
shaded object by object, bit for bit.  The objects differ in parameters (Kd, roughness, a
string-free colour), in their object space (spaces are uniform inputs: the "object"-space
stripes of the shader below) and in primitive variables.

Not covered: random(), whose value depends on the vertex's index in its shading batch (the
interpreter's definition), so it changes with any batching or schedule."""

import numpy as np
import pytest

import runtime
from runtime import renderer
from runtime.ri import parse_rib_string

SCENE = """
Format 48 32 1
PixelSamples 2 2
Projection "perspective" "fov" 40
WorldBegin
  LightSource "pointlight" 1 "from" [0 2 -2] "intensity" 8
  Surface "plastic" "Kd" 0.9
  AttributeBegin Translate -1.2 0 5 Sphere 0.5 -0.5 0.5 360 AttributeEnd
  AttributeBegin Surface "plastic" "Kd" 0.2 "roughness" 0.3 Translate 0 0 5 Rotate 40 0 1 0
    Sphere 0.5 -0.5 0.5 360 AttributeEnd
  AttributeBegin Color [0.2 0.8 0.3] Translate 1.2 0 5 Scale 1 1.5 1 Sphere 0.5 -0.5 0.5 360
  AttributeEnd
  AttributeBegin Surface "random_mix" "freq" 3 Translate 0 1.1 5 Sphere 0.4 -0.4 0.4 360 AttributeEnd
  AttributeBegin Surface "random_mix" "freq" 7 "tint" [1 0.5 0.2] Translate 0 -1.1 5 Rotate 30 0 0 1
    Sphere 0.4 -0.4 0.4 360 AttributeEnd
WorldEnd
"""

SHADER = """surface random_mix(float freq = 4; color tint = 1) {
  point Po = transform("object", P);
  Ci = tint * color(mod(floor(xcomp(Po) * freq), 2), t, 0.5) * (0.5 + 0.5 * s); Oi = 1; }"""


@pytest.fixture(scope="module")
def scene_text(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batching")
    (folder / "random_mix.sl").write_text(SHADER)
    return f'Option "searchpath" "shader" ["{folder}:&"]\n' + SCENE


@pytest.mark.parametrize("backend", ["warp", "llvm"])
def test_batched_objects_equal_object_by_object(scene_text, backend, monkeypatch):
    calls = []
    runner = __import__(f"rslc.backends.{backend}.device", fromlist=["run"])
    original = runner.run

    def counting(*args, **kwargs):
        calls.append(kwargs.get("grid_rows") is not None)
        return original(*args, **kwargs)

    monkeypatch.setattr(runner, "run", counting)
    batched = runtime.render(parse_rib_string(scene_text), backend=backend, write=False, scheduler="none")
    assert any(calls), "no call shaded several objects"
    merged_calls = len(calls)
    calls.clear()
    monkeypatch.setattr(renderer, "BATCHING", ())
    single = runtime.render(parse_rib_string(scene_text), backend=backend, write=False, scheduler="none")
    assert not any(calls) and len(calls) > merged_calls
    for name in batched.images:
        assert np.array_equal(batched.images[name], single.images[name]), name
