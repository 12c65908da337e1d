"""The paper's accumulate method and the shade-once stochastic sampler converge together.

Both use one prototype pattern of (time, lens) values, so with shading that does not depend
on time (a constant surface) they sample the same scene function at the same points: they
agree closely at every sample count, and both approach the analytic image as the number of
subpixels grows (the error at 8 x 8 is below the error at 2 x 2).
"""

import numpy as np

from runtime.ri import parse_rib_string
from tests.runtime.motion.motion_scenes import moving_square, render, trapezoid


def _error(ps, method):
    profile = render(moving_square(ps), motion=method).images["a"][..., 0].mean(axis=0)
    return np.abs(profile - trapezoid()).mean(), profile


def test_both_methods_agree_and_their_error_decreases():
    errors = {}
    for ps in (2, 8):
        e_s, p_s = _error(ps, "stochastic")
        e_a, p_a = _error(ps, "accumulate")
        assert np.max(np.abs(p_s - p_a)) < 1e-3, (ps, np.round(p_s - p_a, 4))
        errors[ps] = (e_s, e_a)
    assert errors[8][0] < errors[2][0] and errors[8][1] < errors[2][1], errors


def test_both_methods_agree_with_depth_of_field_and_motion():
    text = """
Format 24 24 1
PixelSamples 4 4
PixelFilter "box" 1 1
Projection "perspective" "fov" 40
Shutter 0 1
DepthOfField 2 1 5
WorldBegin
  Surface "constant"
  Color [1 0.5 0.25]
  Translate 0 0 3
  MotionBegin [0 1]
    Translate -0.2 0 0
    Translate 0.2 0 0
  MotionEnd
  Sphere 0.4 -0.4 0.4 360
WorldEnd"""
    a = render(parse_rib_string(text), motion="accumulate").image
    s = render(parse_rib_string(text), motion="stochastic").image
    assert np.abs(a - s).max() < 2e-2
    assert a[..., 3].sum() > 0


def test_the_motion_option_selects_the_method():
    scene = moving_square(2, extra='Option "render" "string motionmethod" ["accumulate"]\n')
    result = render(scene)
    assert result.stats["shaded_vertices"] == 4 * render(moving_square(2)).stats["shaded_vertices"]


def test_cli_motion_option(tmp_path, capsys):
    from runtime.cli import main
    rib = tmp_path / "m.rib"
    rib.write_text('Format 16 8 1\nPixelSamples 2 2\nProjection "orthographic"\nShutter 0 1\n'
                   'WorldBegin\nTranslate 0 0 5\nMotionBegin [0 1]\nTranslate -0.5 0 0\n'
                   'Translate 0.5 0 0\nMotionEnd\nPolygon "P" [-0.2 -0.5 0 0.2 -0.5 0 0.2 0.5 0 -0.2 0.5 0]\n'
                   'WorldEnd\n')
    out = tmp_path / "m.tif"
    assert main([str(rib), "-o", str(out), "--motion", "accumulate", "--scheduler", "none"]) == 0
    assert out.exists()
    import pytest
    with pytest.raises(SystemExit):
        main([str(rib), "-o", str(out), "--motion", "sideways"])
    assert "invalid choice" in capsys.readouterr().err
