"""runtime.Session: a re-render after each kind of edit equals a from-scratch render of the
edited RIB (bit for bit), and re-runs only what the edit invalidates (paper 7)."""

import numpy as np
import pytest

import runtime
from runtime.session import Session

from tests.runtime.session.session_scenes import rib, transform


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _fresh(path):
    return runtime.render(path, write=False).image


@pytest.fixture
def counters(monkeypatch):
    """Counts of shadow passes and shader compiles (build_artifact calls) in this test."""
    import runtime.shading.pipeline as pipeline
    import runtime.textures.shadows as shadows
    counts = {"shadow": 0, "compile": 0}
    render_map, build = shadows.render_shadow_map, pipeline.build_artifact

    def counting_map(*args, **kwargs):
        counts["shadow"] += 1
        return render_map(*args, **kwargs)

    def counting_build(*args, **kwargs):
        counts["compile"] += 1
        return build(*args, **kwargs)

    monkeypatch.setattr(shadows, "render_shadow_map", counting_map)
    monkeypatch.setattr(pipeline, "build_artifact", counting_build)
    return counts


@pytest.fixture
def session(tmp_path):
    s = Session(_write(tmp_path, "scene.rib", rib()))
    s.render()
    return s


def test_first_frame_equals_render(tmp_path, session):
    assert np.array_equal(session.render().image, _fresh(_write(tmp_path, "same.rib", rib())))
    assert session.stats["parses"] == 1 and session.stats["shadow_maps"] == 1


def test_camera_edits_equal_from_scratch_and_keep_shadow_maps(tmp_path, session, counters):
    initial = session.render().image
    for edit in ({"orbit": (25, 10)}, {"pan": (0.3, -0.2)}, {"zoom": 1.3}):
        w2c = session.set_camera(**edit)
        image = session.render().image
        assert not np.array_equal(image, initial)
        assert np.array_equal(image, _fresh(_write(tmp_path, "edited.rib", rib(camera=transform(w2c))))), edit
    assert counters["shadow"] == 3               # the three from-scratch renders only
    assert session.stats["shadow_maps"] == 1 and session.stats["parses"] == 1 and session.stats["converts"] == 1


def test_camera_matrix_edit(tmp_path, session, counters):
    m = runtime.ri.transforms.rotate(-10, 1, 0, 0) @ runtime.ri.transforms.translate(0, 0.5, 7)
    session.set_camera(matrix=m.reshape(-1).tolist())
    image = session.render().image
    assert counters == {"shadow": 0, "compile": 0}
    assert np.array_equal(image, _fresh(_write(tmp_path, "m.rib", rib(camera=transform(m)))))


def test_light_intensity_edit_renders_no_shadow_map(tmp_path, session, counters):
    session.set_light(2, intensity=45)
    image = session.render().image
    assert counters == {"shadow": 0, "compile": 0}
    assert np.array_equal(image, _fresh(_write(tmp_path, "l.rib", rib(key=45))))


def test_light_position_edit_renders_only_its_shadow_map(tmp_path, session, counters):
    session.set_light(3, **{"from": [2, 4, -3]})       # no shadow map: no pass
    session.render()
    assert counters == {"shadow": 0, "compile": 0}
    session.set_light("2", **{"from": [-1, 4, -3]})     # the shadowed spot: its map only
    image = session.render().image
    assert counters == {"shadow": 1, "compile": 0}
    expected = _fresh(_write(tmp_path, "l.rib", rib(light_from="[-1 4 -3]").replace(
        '"pointlight" 3 "from" [3 3 -3]', '"pointlight" 3 "from" [2 4 -3]')))
    assert np.array_equal(image, expected)


def test_material_edit_compiles_nothing(tmp_path, session, counters):
    session.set_surface("ball", Kd=0.9)
    session.set_surface(1, Kd=0.3)                      # the floor by primitive index
    image = session.render().image
    assert counters == {"shadow": 0, "compile": 0}
    expected = rib(kd=0.9).replace('Surface "matte" "Kd" 0.8', 'Surface "matte" "Kd" 0.3')
    assert np.array_equal(image, _fresh(_write(tmp_path, "m.rib", expected)))


def test_string_edit_recompiles_and_renders_the_new_map(tmp_path, session, counters):
    session.set_light(2, shadowname="other.shad")
    image = session.render().image
    assert counters["shadow"] == 1 and counters["compile"] >= 1
    assert np.array_equal(image, runtime.render(session.scene, write=False).image)


@pytest.mark.parametrize("call, message", [
    (lambda s: s.set_light(9, intensity=1), "unknown light handle 9"),
    (lambda s: s.set_light(2, intensty=1), 'no parameter "intensty"'),
    (lambda s: s.set_light(2, intensity="bright"), "needs numbers"),
    (lambda s: s.set_light(2, lightcolor=[1, 0]), "needs 3 numbers"),
    (lambda s: s.set_surface("teapot", Kd=1), "unknown object 'teapot'"),
    (lambda s: s.set_surface(7, Kd=1), "no primitive 7"),
    (lambda s: s.set_surface("ball", Kd=float("nan")), "must be finite"),
    (lambda s: s.set_surface("ball", shadowname="x"), 'no parameter "shadowname"'),
    (lambda s: s.set_camera(orbit=(1,)), "two numbers"),
    (lambda s: s.set_camera(zoom=0), "must be positive"),
    (lambda s: s.set_camera(matrix=[1, 2, 3]), "16 numbers"),
    (lambda s: s.set_camera(matrix=np.diag([1.0, 1, -1, 1])), "handedness"),
    (lambda s: s.render(samples=0), "samples"),
])
def test_bad_edits_are_value_errors_and_change_nothing(session, call, message):
    before = session.render().image
    with pytest.raises(ValueError, match=message):
        call(session)
    assert np.array_equal(session.render().image, before)


def test_ri_built_scene(tmp_path):
    from runtime.ri.parser import parse_rib_string
    scene = parse_rib_string(rib())
    s = Session(scene)
    np.testing.assert_allclose(s.render().image, runtime.render(scene, write=False).image, atol=1e-5)
    s.set_surface("ball", Ks=0.1)
    assert np.array_equal(s.render().image, runtime.render(s.scene, write=False).image)


def test_parameters_lists_lights_and_surfaces(session):
    params = session.parameters()
    assert [l["handle"] for l in params["lights"]] == [1, 2, 3]
    spot = {p["name"]: p for p in params["lights"][1]["params"]}
    assert spot["intensity"]["value"] == 30.0 and spot["shadowname"]["specialised"]
    assert spot["coneangle"]["type"] == "float" and spot["lightcolor"]["value"] == [1.0, 1.0, 1.0]
    objects = {s["object"]: s for s in params["surfaces"]}
    assert set(objects) == {"ball", "floor"}
    ball = {p["name"]: p for p in objects["ball"]["params"]}
    assert ball["Kd"]["value"] == 0.5 and ball["roughness"]["value"] == pytest.approx(0.1)


def test_preview_is_coarser_and_leaves_the_full_frame_alone(tmp_path, session):
    full = session.render()
    preview = session.render(samples=1, coarse=4)
    assert preview.stats["shaded_vertices"] < full.stats["shaded_vertices"]
    assert preview.image.shape == full.image.shape
    session.set_camera(orbit=(10, 0))
    session.render(samples=1, coarse=4)
    w2c = session.world_to_camera
    assert np.array_equal(session.render().image, _fresh(_write(tmp_path, "o.rib", rib(camera=transform(w2c)))))


def test_camera_edit_of_a_moving_object(tmp_path):
    from runtime.ri.state import Primitive
    if "motion" not in Primitive.__dataclass_fields__:
        pytest.skip("this tree has no transform motion blur (runtime.motion)")
    moving = rib().replace("Format 48 36 1", "Format 48 36 1\nShutter 0 1").replace(
        "    Translate 0.3 0 0\n", "    MotionBegin [0 1]\n    Translate 0.3 0 0\n    Translate 0.6 0 0\n    MotionEnd\n")
    s = Session(_write(tmp_path, "moving.rib", moving))
    assert np.array_equal(s.render().image, _fresh(_write(tmp_path, "same.rib", moving)))
    w2c = s.set_camera(orbit=(15, 5))
    edited = moving.replace("Translate 0 0.2 6\nRotate -15 1 0 0", transform(w2c))
    assert np.array_equal(s.render().image, _fresh(_write(tmp_path, "edited.rib", edited)))
