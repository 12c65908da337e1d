"""Imager shaders (RSL ``imager``, compiled by rslc, run over the filtered pixels) and the
Python post-processing hook of render()."""

import numpy as np
import pytest

import runtime
from runtime.ri import parse_rib_string

SCENE = """Format 16 16 1
PixelSamples 2 2
Projection "perspective" "fov" 40
{imager}
WorldBegin
  Surface "constant"
  Color [0 1 0]
  Translate 0 0 5
  Disk 0 1.0 360
WorldEnd"""


def _render(imager="", **kw):
    return runtime.render(parse_rib_string(SCENE.format(imager=imager)), write=False, **kw)


def test_background_imager_fills_empty_pixels():
    plain = _render()
    out = _render('Imager "background" "color background" [1 0 0]')
    a = plain.images["a"][..., 0]
    empty, full = a == 0, a == 1
    assert empty.sum() > 30 and full.sum() > 10
    np.testing.assert_allclose(out.images["Ci"][empty], np.broadcast_to([1, 0, 0], (empty.sum(), 3)))
    np.testing.assert_allclose(out.images["Ci"][full], plain.images["Ci"][full], atol=1e-6)
    assert np.all(out.images["a"] == 1.0)
    edge = (a > 0) & (a < 1)            # premultiplied composite over the background
    np.testing.assert_allclose(out.images["Ci"][edge][:, 0], 1 - a[edge], atol=1e-5)


def test_grade_imager_runs():
    out = _render('Imager "imager_grade" "float vignette" [0] "float grain" [0] '
                  '"color background" [0 0 1]')
    a = _render().images["a"][..., 0]
    np.testing.assert_allclose(out.images["Ci"][a == 0], np.broadcast_to([0, 0, 1], ((a == 0).sum(), 3)))


def test_a_non_imager_shader_is_an_error():
    from runtime.renderer import RenderError
    with pytest.raises(RenderError, match="used as an imager"):
        _render('Imager "matte"')


def test_post_hook_replaces_the_images():
    seen = {}

    def post(images):
        seen.update(images)
        return {**images, "Ci": 1.0 - images["Ci"]}

    plain = _render()
    out = _render(post=post)
    assert set(seen) >= {"Ci", "a", "z"}
    np.testing.assert_allclose(out.images["Ci"], 1.0 - plain.images["Ci"])


def test_backend_imager_matches_the_reference_interpreter():
    """The grade imager compiled for Warp equals rslc's float64 reference interpreter."""
    from runtime.composite.imager import run_imager
    scene = parse_rib_string(SCENE.format(imager='Imager "imager_grade" "float exposure" [0.5] '
                                                 '"float saturation" [0.7] "color background" [0.1 0.2 0.3]'))
    images = runtime.render(scene, write=False).images
    plain = _render().images
    warp_out = run_imager(scene, plain, "warp", "cpu")
    ref_out = run_imager(scene, plain, reference=True)
    for name in ("Ci", "Oi", "a"):
        np.testing.assert_allclose(warp_out[name], ref_out[name], atol=2e-4)
    np.testing.assert_allclose(images["Ci"], warp_out["Ci"], atol=1e-6)
    assert not np.allclose(warp_out["Ci"], plain["Ci"])
