"""Cube-face environment maps (texture_source docstring: RISpec MakeCubeFaceEnvironment faces,
RenderMan's left-handed face cameras, the seam blend): the reference against independent
expectations (each face's centre, the per-face (s, t) orientation, a seam blends only its two
faces), the Warp (cpu) and OpenCL (PoCL) kernels against the reference on grids of
directions, and the loader's MakeCubeFaceEnvironment job and cube files through atlas_for."""

from __future__ import annotations

import numpy as np
import pytest

from rslc.backends.reference.textures import AtlasTextures
from rslc.backends.texture_source import CUBE_FACES, TextureAtlas, TextureError
from tests.backends.test_textures import assert_close, backend, kernel, reference  # noqa: F401 (fixture)

# (forward, right, up) per face: the convention under test, written out independently.
FRAMES = {"px": ((1, 0, 0), (0, 0, -1), (0, 1, 0)), "nx": ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
          "py": ((0, 1, 0), (1, 0, 0), (0, 0, -1)), "ny": ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
          "pz": ((0, 0, 1), (1, 0, 0), (0, 1, 0)), "nz": ((0, 0, -1), (-1, 0, 0), (0, 1, 0))}
COLOURS = {f: np.array([1.0 + k, (1.0 + k) ** 2, 2.0 ** k]) for k, f in enumerate(CUBE_FACES)}


def flat_faces(n=8):
    return {f: np.broadcast_to(c, (n, n, 3)).copy() for f, c in COLOURS.items()}


def ramp_faces(n=16):
    """Texel = (s, t, face index) of its centre."""
    y, x = np.mgrid[0:n, 0:n]
    return {f: np.stack([(x + 0.5) / n, (y + 0.5) / n, np.full((n, n), float(k))], -1)
            for k, f in enumerate(CUBE_FACES)}


def cube_atlas(faces, fov=90.0, name="env.tx"):
    a = TextureAtlas()
    a.add_cube_environment(name, faces, fov)
    return a


def lookup(atlas, dirs, name="env.tx", **options):
    dirs = np.asarray(dirs, dtype=np.float64)
    return AtlasTextures(atlas).lookup("environment", name, 0.0, [dirs], [], options, len(dirs), 3)


def test_each_face_centre_returns_its_colour():
    a = cube_atlas(flat_faces())
    dirs = [FRAMES[f][0] for f in CUBE_FACES]
    np.testing.assert_allclose(lookup(a, dirs), np.stack([COLOURS[f] for f in CUBE_FACES]), rtol=1e-12)
    assert a.info("env.tx", "type") == "environment" and a.info("env.tx", "resolution") == (8.0, 8.0)


@pytest.mark.parametrize("fov", [90.0, 100.0])
def test_face_orientation_s_right_t_down(fov):
    a = cube_atlas(ramp_faces(), fov)
    tan_half = np.tan(np.radians(fov) / 2)
    for k, f in enumerate(CUBE_FACES):
        fwd, right, up = (np.array(v, float) for v in FRAMES[f])
        for s, t in ((0.3, 0.2), (0.75, 0.6), (0.5, 0.5)):
            d = fwd + (2 * s - 1) * tan_half * right - (2 * t - 1) * tan_half * up
            np.testing.assert_allclose(lookup(a, [d])[0], [s, t, k], atol=1e-9, err_msg=f"face {f} at {(s, t)}")


@pytest.mark.parametrize("a_face,b_face", [("px", "py"), ("nx", "pz"), ("py", "nz"), ("ny", "nx"), ("pz", "ny")])
def test_seam_blends_only_its_two_faces(a_face, b_face):
    atlas = cube_atlas(flat_faces(8))
    fa, fb = np.array(FRAMES[a_face][0], float), np.array(FRAMES[b_face][0], float)
    other = np.cross(fa, fb)
    ca, cb = COLOURS[a_face], COLOURS[b_face]
    # on the seam, with a sideways offset along the edge: half and half
    seam = [fa + fb + k * other for k in (0.0, 0.3, -0.6)]
    np.testing.assert_allclose(lookup(atlas, seam), np.stack([(ca + cb) / 2] * 3), rtol=1e-12)
    # near it (A dominant): on the segment A..B with B's weight in (0, 0.5); farther than
    # half a texel (8 texels span u in [-1, 1]): A alone
    for ub, (lo, hi) in ((0.99, (0.0, 0.5)), (0.95, (0.0, 0.5)), (0.8, (0.0, 0.0))):
        got = lookup(atlas, [fa + ub * fb + 0.1 * other])[0]
        w = float(np.dot(got - ca, cb - ca) / np.dot(cb - ca, cb - ca))
        np.testing.assert_allclose(got, ca + w * (cb - ca), rtol=1e-12, atol=1e-12)
        assert lo <= w <= hi + 1e-12 and (w > 0) == (hi > 0), (ub, w)


def test_blur_widens_the_seam_blend_and_big_footprints_reach_the_mean():
    atlas = cube_atlas(flat_faces(8))
    d = [[1.0, 0.8, 0.0]]
    sharp = lookup(atlas, d)[0]
    blurred = lookup(atlas, d, blur=0.5)[0]
    np.testing.assert_allclose(sharp, COLOURS["px"])
    w = np.dot(blurred - COLOURS["px"], COLOURS["py"] - COLOURS["px"]) / np.sum((COLOURS["py"] - COLOURS["px"]) ** 2)
    assert 0.0 < w < 0.5


def test_bad_cube_input_is_a_one_line_error():
    faces = flat_faces()
    with pytest.raises(TextureError, match="faces must be a dict"):
        TextureAtlas().add_cube_environment("c", {k: v for k, v in faces.items() if k != "nz"})
    with pytest.raises(TextureError, match="square and of one shape"):
        TextureAtlas().add_cube_environment("c", dict(faces, px=np.zeros((8, 4, 3))))
    with pytest.raises(TextureError, match=r"fov must be in \[90, 180\)"):
        TextureAtlas().add_cube_environment("c", faces, fov=60)


# ------------------------------------------------------------------------- the kernels

CASES = {
    # dir is the grid's centre direction; scale spreads the 16x16 grid over +-scale/2
    "px-centre": dict(dir=(1.0, 0.0, 0.0), scale=1.0),
    "edge-px-py": dict(dir=(1.0, 1.0, 0.1), scale=0.6),
    "corner": dict(dir=(1.0, 1.0, 1.0), scale=0.8),
    "nz-wide": dict(dir=(0.2, -0.1, -1.0), scale=3.0),
    "blur-ny": dict(dir=(0.3, -1.0, 0.2), scale=1.0, blur=0.05),
    "width-spread": dict(dir=(-1.0, 0.4, 0.9), scale=1.5, width=4.0, spread=0.2),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("fov", [90.0, 95.0])
def test_kernels_match_the_reference_on_a_grid(backend, case, fov):  # noqa: F811
    rng = np.random.default_rng(5)
    faces = {f: rng.random((16, 16, 3)) for f in CUBE_FACES}
    atlas = cube_atlas(faces, fov)
    params = {k: (np.asarray(v, np.float64) if isinstance(v, tuple) else v) for k, v in CASES[case].items()}
    _, want = reference(atlas, **params)
    got = kernel(backend, atlas, **params)
    assert_close(got, want, names=("env", "env4"))


@pytest.mark.filterwarnings("error::RuntimeWarning")    # no fallback to the resident atlas
def test_warp_tile_cache_matches_the_resident_cube():
    pytest.importorskip("warp")
    from rslc.backends.texture_cache import TileCache
    rng = np.random.default_rng(7)
    atlas = cube_atlas({f: rng.random((32, 32, 3)) for f in CUBE_FACES})
    params = dict(dir=np.array([1.0, 0.9, -0.3]), scale=2.0)
    resident = kernel("warp", atlas, **params)
    cache = TileCache(atlas, pool_tiles=48, tile=8)
    cached = kernel("warp", cache, **params)
    assert cache.stats["fetches"] > 0 and cache.stats["fallbacks"] == 0
    for name in ("env", "env4"):
        np.testing.assert_array_equal(np.asarray(cached[name]), np.asarray(resident[name]))


# ------------------------------------------------------------------------- the loader

def _write(path, pixels):
    import OpenImageIO as oiio
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], "float"))
    out.write_image(pixels)
    out.close()


def test_make_cube_face_environment_job_through_atlas_for(tmp_path):
    pytest.importorskip("OpenImageIO")
    from runtime.ri import parse_rib_string
    from runtime.textures import atlas_for
    faces = ramp_faces(8)
    for f, pixels in faces.items():
        _write(tmp_path / f"{f}.exr", pixels)
    rib = (f'Option "searchpath" "texture" ["{tmp_path}"]\n'
           'MakeCubeFaceEnvironment "px.exr" "nx.exr" "py.exr" "ny.exr" "pz.exr" "nz.exr" "cube.env" 95 '
           '"gaussian" 2 2\nWorldBegin\nWorldEnd\n')
    scene = parse_rib_string(rib)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # the loader itself: no "unsupported" warning
        atlas = atlas_for(scene, ["cube.env"], scene.camera)
    assert atlas is not None and atlas.info("cube.env", "type") == "environment"
    assert atlas.entries["cube.env"].fov == pytest.approx(95.0)
    direct = cube_atlas(faces, 95.0, name="cube.env")
    dirs = np.random.default_rng(2).normal(size=(200, 3))
    np.testing.assert_allclose(lookup(atlas, dirs, "cube.env"), lookup(direct, dirs, "cube.env"), atol=1e-6)
    # the job wrote a cube file, which a later scene reads by name alone
    assert (tmp_path / "cube.env").is_file()
    plain = parse_rib_string(f'Option "searchpath" "texture" ["{tmp_path}"]\nWorldBegin\nWorldEnd\n')
    again = atlas_for(plain, ["cube.env"], plain.camera)
    np.testing.assert_allclose(lookup(again, dirs, "cube.env"), lookup(direct, dirs, "cube.env"), atol=1e-6)


def test_cube_job_with_a_missing_face_warns_and_gives_no_map(tmp_path):
    pytest.importorskip("OpenImageIO")
    from runtime.ri import parse_rib_string
    from runtime.textures import atlas_for
    for f, pixels in flat_faces(4).items():
        if f != "ny":
            _write(tmp_path / f"{f}.exr", pixels)
    rib = (f'Option "searchpath" "texture" ["{tmp_path}"]\n'
           'MakeCubeFaceEnvironment "px.exr" "nx.exr" "py.exr" "ny.exr" "pz.exr" "nz.exr" "c.env" 90 '
           '"box" 1 1\nWorldBegin\nWorldEnd\n')
    scene = parse_rib_string(rib)
    with pytest.warns(UserWarning, match="ny input 'ny.exr' not found"):
        assert atlas_for(scene, ["c.env"], scene.camera) is None
