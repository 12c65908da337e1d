"""RIB requests parsed from text, with their effect on the graphics state and Scene."""

import io
import os

import numpy as np
import pytest

from runtime.ri import REQUESTS, parse_rib, parse_rib_scenes, parse_rib_string
from runtime.ri import parse_rib_string_scenes
from runtime.ri.lexer import tokenize
from runtime.ri.transforms import rotate, translate, transform_points

DATA = os.path.join(os.path.dirname(__file__), "data")


def scene(text, **kw):
    return parse_rib_string(text, "t.rib", error_handler="abort", **kw)


def world(body, pre=""):
    return scene(f"{pre}\nWorldBegin\n{body}\nWorldEnd\n")


def prim(body, pre="", index=0):
    return world(body, pre).primitives[index]


def apply(m, p):
    return transform_points([p], m)[0]


# -- transformations -----------------------------------------------------------------------
def test_translate_then_rotate_composes_onto_the_front():
    p = prim("Translate 1 2 3\nRotate 90 0 0 1\nSphere 1 -1 1 360")
    # The newest transform (Rotate) applies to the point first: x -> y, then translated.
    np.testing.assert_allclose(apply(p.object_to_camera, (1, 0, 0)), (1, 3, 3), atol=1e-12)
    np.testing.assert_allclose(p.object_to_camera,
                               rotate(90, 0, 0, 1) @ translate(1, 2, 3), atol=1e-12)


def test_camera_transform_before_world_is_world_to_camera():
    s = world("Translate 1 0 0\nSphere 1 -1 1 360", pre="Translate 0 0 5")
    np.testing.assert_allclose(s.world_to_camera, translate(0, 0, 5))
    np.testing.assert_allclose(s.coordinate_systems["world"], translate(0, 0, 5))
    np.testing.assert_allclose(apply(s.primitives[0].object_to_camera, (0, 0, 0)), (1, 0, 5))


def test_scale_and_identity_inside_world_resets_to_world():
    s = world("Scale 2 3 4\nSphere 1 -1 1 360\nIdentity\nSphere 1 -1 1 360",
              pre="Translate 0 0 5")
    np.testing.assert_allclose(apply(s.primitives[0].object_to_camera, (1, 1, 1)), (2, 3, 9))
    np.testing.assert_allclose(s.primitives[1].object_to_camera, translate(0, 0, 5))


def test_transform_sets_relative_to_world_and_concat_multiplies():
    m = "[2 0 0 0 0 2 0 0 0 0 2 0 1 1 1 1]"
    s = world(f"Translate 9 9 9\nTransform {m}\nSphere 1 -1 1 360\n"
              f"ConcatTransform {m}\nSphere 1 -1 1 360", pre="Translate 0 0 5")
    m2 = np.diag([2.0, 2, 2, 1])
    m2[3, :3] = 1
    np.testing.assert_allclose(s.primitives[0].object_to_camera, m2 @ translate(0, 0, 5))
    np.testing.assert_allclose(s.primitives[1].object_to_camera,
                               m2 @ m2 @ translate(0, 0, 5))


def test_skew_shears_along_second_vector():
    p = prim("Skew 45 0 1 0 1 0 0\nSphere 1 -1 1 360")
    np.testing.assert_allclose(apply(p.object_to_camera, (0, 1, 0)), (1, 1, 0), atol=1e-12)
    np.testing.assert_allclose(apply(p.object_to_camera, (1, 0, 0)), (1, 0, 0), atol=1e-12)


def test_perspective_request_divides_by_z():
    p = prim("Perspective 90\nSphere 1 -1 1 360")
    np.testing.assert_allclose(apply(p.object_to_camera, (1, 1, 2)), (0.5, 0.5, 0.5))


def test_transform_and_attribute_blocks_restore():
    s = world("AttributeBegin\nColor [1 0 0]\nTranslate 1 0 0\nTransformBegin\n"
              "Translate 0 1 0\nTransformEnd\nSphere 1 -1 1 360\nAttributeEnd\n"
              "Sphere 1 -1 1 360")
    a, b = s.primitives
    np.testing.assert_allclose(a.object_to_camera, translate(1, 0, 0))
    assert a.attributes.color == (1, 0, 0)
    np.testing.assert_allclose(b.object_to_camera, np.eye(4))
    assert b.attributes.color == (1, 1, 1)


def test_coordinate_system_and_coordsystransform():
    s = world("AttributeBegin\nTranslate 0 3 0\nCoordinateSystem \"lamp\"\nAttributeEnd\n"
              "Rotate 30 1 0 0\nCoordSysTransform \"lamp\"\nSphere 1 -1 1 360")
    np.testing.assert_allclose(s.coordinate_systems["lamp"], translate(0, 3, 0))
    np.testing.assert_allclose(s.primitives[0].object_to_camera, translate(0, 3, 0))


def test_single_array_for_numeric_arguments():
    p = prim("Translate [1 2 3]\nSphere [2] -1 1 360")
    np.testing.assert_allclose(p.object_to_camera, translate(1, 2, 3))
    assert p.args["radius"] == 2.0


# -- camera and options --------------------------------------------------------------------
def test_format_and_default_screen_window():
    wide = world("", pre="Format 640 480 1").camera
    assert (wide.xres, wide.yres, wide.pixel_aspect) == (640, 480, 1.0)
    np.testing.assert_allclose(wide.screen_window, (-4 / 3, 4 / 3, -1, 1))
    tall = world("", pre="Format 100 200 1").camera
    np.testing.assert_allclose(tall.screen_window, (-1, 1, -2, 2))


def test_frame_aspect_ratio_and_explicit_windows():
    cam = world("", pre="Format 100 100 1\nFrameAspectRatio 2\nCropWindow 0.25 0.75 0 0.5"
                        "\nClipping 0.5 100").camera
    np.testing.assert_allclose(cam.screen_window, (-2, 2, -1, 1))
    assert cam.crop_window == (0.25, 0.75, 0, 0.5)
    assert cam.crop_pixels() == (25, 74, 0, 49)
    assert (cam.near, cam.far) == (0.5, 100)
    cam = world("", pre="ScreenWindow -1 1 -0.5 0.5").camera
    assert cam.screen_window == (-1, 1, -0.5, 0.5)


def test_projection_perspective_fov_and_raster_mapping():
    cam = world("", pre='Format 200 100 1\nProjection "perspective" "fov" [90]').camera
    assert cam.projection == "perspective" and cam.fov == 90
    # A point on the screen window's top-left corner direction lands on raster (0, 0).
    np.testing.assert_allclose(apply(cam.camera_to_raster(), (-2, 1, 1))[:2], (0, 0),
                               atol=1e-9)
    np.testing.assert_allclose(apply(cam.camera_to_raster(), (0, 0, 7))[:2], (100, 50))
    ortho = world("", pre='Projection "orthographic"').camera
    assert ortho.projection == "orthographic"


def test_projection_resets_the_current_transform():
    s = world("", pre='Translate 5 5 5\nProjection "perspective"\nTranslate 0 0 1')
    np.testing.assert_allclose(s.world_to_camera, translate(0, 0, 1))


def test_defaults_follow_rispec():
    cam = world("").camera
    assert cam.projection == "orthographic" and cam.pixel_samples == (2, 2)
    assert cam.filter_name == "gaussian" and cam.filter_widths == (2, 2)
    q = cam.quantize["rgba"]
    assert (q.one, q.min, q.max, q.dither) == (255, 0, 255, 0.5)
    assert (cam.gain, cam.gamma) == (1, 1) and cam.shutter == (0, 0)
    assert not cam.depth_of_field


@pytest.mark.parametrize("name", ["box", "triangle", "catmull-rom", "gaussian", "sinc",
                                  "separable-catmull-rom", "disk"])
def test_pixel_filters_with_widths(name):
    cam = world("", pre=f'PixelFilter "{name}" 3 2').camera
    assert cam.filter_name == name and cam.filter_widths == (3, 2)
    assert float(cam.filter(np.array(0.0), np.array(0.0), 3, 2)) > 0
    assert float(cam.filter(np.array(5.0), np.array(0.0), 3, 2)) == 0


def test_sampling_exposure_quantize_shutter_dof():
    cam = world("", pre="PixelSamples 4 3\nExposure 2 2.2\nQuantize \"rgba\" 65535 0 65535 0"
                        "\nShutter 0.25 0.75\nDepthOfField 2.8 0.05 3").camera
    assert cam.pixel_samples == (4, 3) and (cam.gain, cam.gamma) == (2, 2.2)
    assert cam.quantize["rgba"].one == 65535 and cam.quantize["rgba"].dither == 0
    assert cam.shutter == (0.25, 0.75)
    assert cam.depth_of_field and (cam.fstop, cam.focal_length, cam.focal_distance) == (
        2.8, 0.05, 3)


def test_displays_replace_and_add():
    cam = world("", pre='Display "old.tif" "file" "rgb"\nDisplay "a.tif" "file" "rgba"\n'
                        'Display "+b.z" "zfile" "z" "string compression" "none"').camera
    assert [(d.name, d.type, d.mode) for d in cam.displays] == [
        ("a.tif", "file", "rgba"), ("b.z", "zfile", "z")]
    assert cam.displays[1].params["compression"].scalar() == "none"


def test_frame_block_restores_options():
    scenes = parse_rib_string_scenes("FrameBegin 1\nFormat 10 10 1\nWorldBegin\nWorldEnd\n"
                                     "FrameEnd\nFrameBegin 2\nWorldBegin\nWorldEnd\nFrameEnd",
                                     error_handler="abort")
    assert [(s.frame, s.camera.xres) for s in scenes] == [(1, 10), (2, 640)]


def test_options_limits_and_user_options():
    s = world("", pre='Option "limits" "bucketsize" [32 16] "gridsize" 64\n'
                      'Option "user" "uniform float quality" 0.5')
    assert s.limits["bucketsize"] == (32, 16) and s.limits["gridsize"] == 64
    assert s.options[("limits", "bucketsize")].type == "integer"
    assert s.options[("user", "quality")].scalar() == 0.5


# -- declarations, shaders, lights ---------------------------------------------------------
def test_declare_and_inline_declarations():
    p = prim('Declare "foo" "varying float[2]"\n'
             'Polygon "P" [0 0 0 1 0 0 1 1 0] "foo" [0 1 2 3 4 5] "uniform color Cs" [1 0 0]'
             ' "facevarying float s" [0 1 2] "vertex point Pref" [0 0 0 1 0 0 1 1 0]')
    foo, cs, s, pref = p.primvars["foo"], p.primvars["Cs"], p.primvars["s"], p.primvars["Pref"]
    assert (foo.storage, foo.type, foo.array_size, foo.values.shape) == ("varying", "float", 2,
                                                                       (3, 2))
    assert (cs.storage, cs.type, cs.count) == ("uniform", "color", 1)
    assert (s.storage, s.count) == ("facevarying", 3)
    assert (pref.storage, pref.type) == ("vertex", "point")
    assert p.primvars["P"].storage == "vertex"


def test_shader_parameters_have_declared_types():
    a = prim('Surface "plastic" "Kd" 0.5 "color specularcolor" [1 0 0] '
             '"string texturename" "grid.tx"\nDisplacement "bumpy" "float Km" [0.25]\n'
             'Atmosphere "fog" "distance" 5\nSphere 1 -1 1 360').attributes
    sp = a.surface.params
    assert a.surface.name == "plastic" and a.surface.kind == "surface"
    assert sp["Kd"].type == "float" and sp["Kd"].scalar() == 0.5
    assert sp["specularcolor"].type == "color"
    np.testing.assert_allclose(sp["specularcolor"].values, [[1, 0, 0]])
    assert sp["texturename"].scalar() == "grid.tx"
    assert a.displacement.params["Km"].scalar() == 0.25
    assert a.atmosphere.name == "fog"


def test_undeclared_shader_parameter_is_inferred_with_warning():
    out = io.StringIO()
    p = parse_rib_string('WorldBegin\nSurface "s" "weird" [1 2 3]\nSphere 1 -1 1 360\n'
                         'WorldEnd', "t.rib", stream=out).primitives[0]
    pv = p.attributes.surface.params["weird"]
    assert (pv.type, pv.array_size) == ("float", 3)
    assert "t.rib:2:13: warning: surface \"s\": parameter 'weird' is not declared" in \
        out.getvalue()


def test_light_illumination_sets():
    s = world('LightSource "pointlight" 1\nLightSource "distantlight" 2\n'
              'AttributeBegin\nIlluminate 1 0\nSphere 1 -1 1 360\nAttributeEnd\n'
              'Sphere 1 -1 1 360\nIlluminate 2 0\nSphere 1 -1 1 360')
    assert [sorted(l.handle for l in p.lights) for p in s.primitives] == [[2], [1, 2], [1]]
    assert sorted(l.handle for l in s.lights) == [1, 2]


def test_light_parameters_are_transformed_to_camera_space():
    s = world('AttributeBegin\nTranslate 0 0 3\nLightSource "spotlight" "key" '
              '"from" [0 0 0] "to" [0 0 1]\nAttributeEnd\nSphere 1 -1 1 360\n'
              'Illuminate "key" 1\nSphere 1 -1 1 360',
              pre="Translate 1 0 0")
    light = s.light("key")
    np.testing.assert_allclose(light.light_to_camera, translate(0, 0, 3) @ translate(1, 0, 0))
    np.testing.assert_allclose(light.shader.camera_params["from"].values, [[1, 0, 3]])
    np.testing.assert_allclose(light.shader.camera_params["to"].values, [[1, 0, 4]])
    np.testing.assert_allclose(light.shader.params["from"].values, [[0, 0, 0]])
    # The light outlives its attribute block but its "on" state is an attribute (RISpec 4.2).
    assert s.primitives[0].lights == ()
    assert s.primitives[1].lights[0].handle == "key"


# -- attributes -----------------------------------------------------------------------------
def test_color_opacity_rate_sides_matte_interpolation():
    a = prim("Color 0.1 0.2 0.3\nOpacity [0.5 0.5 0.5]\nShadingRate 4\nSides 1\nMatte 1\n"
             'ShadingInterpolation "smooth"\nTextureCoordinates 0 0 2 0 0 2 2 2\n'
             "Sphere 1 -1 1 360").attributes
    assert a.color == (0.1, 0.2, 0.3) and a.opacity == (0.5, 0.5, 0.5)
    assert (a.shading_rate, a.sides, a.matte, a.shading_interpolation) == (4, 1, True, "smooth")
    assert a.texture_coordinates == (0, 0, 2, 0, 0, 2, 2, 2)


def test_orientation_and_handedness():
    s = world('Sphere 1 -1 1 360\nReverseOrientation\nSphere 1 -1 1 360\n'
              'Orientation "outside"\nScale -1 1 1\nSphere 1 -1 1 360\n'
              'Orientation "rh"\nSphere 1 -1 1 360')
    p0, p1, p2, p3 = s.primitives
    assert (p0.attributes.orientation, p0.reverse_normals) == ("lh", False)
    assert (p1.attributes.orientation, p1.reverse_normals) == ("rh", True)
    assert (p2.handedness, p2.reverse_normals) == ("rh", True)
    assert (p3.attributes.orientation, p3.reverse_normals) == ("rh", False)


def test_basis_names_matrices_and_steps():
    s = world('Basis "catmull-rom" 1 "b-spline" 1\nPatchMesh "bicubic" 5 "nonperiodic" 4 '
              '"nonperiodic" "P" [' + " ".join(["0 0 0"] * 20) + "]\n"
              "Basis [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] 4 \"power\" 4\n"
              'Patch "bicubic" "P" [' + " ".join(["0 0 0"] * 16) + "]")
    a, b = s.primitives
    assert (a.attributes.ubasis_name, a.attributes.ustep) == ("catmull-rom", 1)
    np.testing.assert_allclose(a.attributes.vbasis[3], [1 / 6, 4 / 6, 1 / 6, 0])
    assert b.attributes.ubasis_name is None and b.attributes.vbasis_name == "power"
    np.testing.assert_allclose(b.attributes.ubasis, np.eye(4))


def test_user_attributes():
    a = prim('Attribute "identifier" "name" "hero"\nAttribute "user" "color tint" [1 0 1]\n'
             "Sphere 1 -1 1 360").attributes
    assert a.attribute("identifier", "name").scalar() == "hero"
    assert a.attribute("user", "tint").type == "color"


# -- geometry -------------------------------------------------------------------------------
def test_geometry_arguments_and_primvars():
    s = world('PointsPolygons [3 3] [0 1 2 0 2 3] "P" [0 0 0 1 0 0 1 1 0 0 1 0] '
              '"uniform float id" [7 8] "facevarying float[2] uv" [0 0 1 0 1 1 0 0 1 1 0 1]\n'
              'Curves "cubic" [4 7] "nonperiodic" "P" [' + " ".join(["0 0 0"] * 11) + '] '
              '"varying float width" [1 1 1 1 1]\n'
              'Hyperboloid 1 0 0 0 1 1 360\nTorus 1 0.2 0 360 180')
    pp, cv, hy, to = s.primitives
    np.testing.assert_array_equal(pp.args["nvertices"], [3, 3])
    assert pp.primvars["id"].count == 2 and pp.primvars["uv"].values.shape == (6, 2)
    assert cv.primvars["width"].count == 5  # (4-4)/3+2 + (7-4)/3+2 varying values
    np.testing.assert_allclose(hy.args["point2"], [0, 1, 1])
    assert to.args["thetamax"] == 180


def test_object_instancing_composes_transforms_and_takes_current_attributes():
    s = world('ObjectBegin 7\nTranslate 1 0 0\nSphere 1 -1 1 360\nObjectEnd\n'
              'AttributeBegin\nTranslate 0 5 0\nColor [1 0 0]\nObjectInstance 7\nAttributeEnd\n'
              'ObjectInstance 7')
    a, b = s.primitives
    np.testing.assert_allclose(apply(a.object_to_camera, (0, 0, 0)), (1, 5, 0))
    assert a.attributes.color == (1, 0, 0)
    np.testing.assert_allclose(apply(b.object_to_camera, (0, 0, 0)), (1, 0, 0))
    assert b.attributes.color == (1, 1, 1)


def test_motion_block_records_samples_and_uses_the_first():
    out = io.StringIO()
    s = parse_rib_string("WorldBegin\nMotionBegin [0 1]\nTranslate 1 0 0\nTranslate 2 0 0\n"
                         "MotionEnd\nSphere 1 -1 1 360\nWorldEnd", "t.rib", stream=out)
    np.testing.assert_allclose(s.primitives[0].object_to_camera, translate(1, 0, 0))
    (mb,) = s.motion_blocks
    assert mb.times == (0, 1) and [r[0] for r in mb.requests] == ["Translate", "Translate"]
    assert "MotionBegin is not implemented" not in out.getvalue()


def test_texture_requests_are_recorded():
    s = world("", pre='MakeTexture "a.tif" "a.tx" "periodic" "clamp" "gaussian" 2 2 '
                      '"string compression" "lzw"\nMakeShadow "d.z" "d.shd"')
    tex, shd = s.texture_jobs
    assert tex.request == "MakeTexture" and tex.args[:4] == ("a.tif", "a.tx", "periodic",
                                                             "clamp")
    assert tex.params["compression"].scalar() == "lzw" and shd.args == ("d.z", "d.shd")


def test_version_and_structure_comments_and_error_handler_request():
    out = io.StringIO()
    s = parse_rib_string('##RenderMan RIB\nversion 3.04\nErrorHandler "ignore"\nBogus 1\n'
                         'WorldBegin\nWorldEnd', "t.rib", error_handler="abort", stream=out)
    assert s.camera is not None and out.getvalue() == ""


# -- archives -------------------------------------------------------------------------------
def test_read_archive_with_searchpath_and_ampersand(tmp_path):
    path = os.path.join(DATA, "archive_scene.rib")
    s = parse_rib(path, error_handler="abort")
    kinds = [p.kind for p in s.primitives]
    assert kinds == ["Sphere", "Disk"]
    np.testing.assert_allclose(apply(s.primitives[0].object_to_camera, (0, 0, 0)), (0, 2, 0))
    assert s.searchpaths["archive"] == (os.path.join(DATA, "archives"), DATA)
    assert s.primitives[1].span.file.endswith("nested.rib")


def test_searchpath_at_expands_to_default(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "a.rib").write_text("Sphere 1 -1 1 360\n")
    (tmp_path / "s.rib").write_text('Option "searchpath" "archive" "lib:@"\nWorldBegin\n'
                                    'ReadArchive "a.rib"\nWorldEnd\n')
    s = parse_rib(str(tmp_path / "s.rib"), error_handler="abort")
    assert len(s.primitives) == 1
    assert s.searchpaths["archive"] == (str(tmp_path / "lib"), str(tmp_path))


def test_every_request_fixture_parses():
    path = os.path.join(DATA, "every_request.rib")
    with open(path) as handle:
        names = {t.value for t in tokenize(handle.read()) if t.kind == "NAME"}
    assert set(REQUESTS) <= names, set(REQUESTS) - names
    out = io.StringIO()
    scenes = parse_rib_scenes(path, error_handler="abort", stream=out)
    (s,) = scenes
    assert s.frame == 1 and len(s.primitives) == 25 and s.camera.xres == 64
    assert len(s.texture_jobs) == 5 and s.lights[1].area
    # One warning per unimplemented request name, each with file:line:col.
    warnings = [l for l in out.getvalue().splitlines() if ": warning: " in l]
    assert len(warnings) == len(set(s.unimplemented)) == len(s.unimplemented)
    assert all(l.startswith(path + ":") for l in warnings)
    assert "error" not in out.getvalue()
