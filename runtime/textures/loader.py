"""The texture stage: a frame's :class:`TextureAtlas` from its scene and string tables.

    atlas = atlas_for(scene, strings, scene.camera)    # None when no string names a map
    runner.run(artifact, inputs, batch, textures=atlas)

A string names a map when it is (in this order)

1. the output of a recorded texture job: ``MakeTexture`` (made with :func:`txmake.make_texture`
   on first use, next to its input unless the name has a directory; its swrap/twrap),
   ``MakeLatLongEnvironment`` (an environment), ``MakeCubeFaceEnvironment`` (its six face
   pictures px, nx, py, ny, pz, nz and fov; written on first use as a cube file, below, then
   read back), ``MakeShadow`` (its input a depth image with
   "worldtocamera" and "worldtoNDC" or "worldtoscreen" matrices, as :func:`write_shadow_map`
   writes);
2. an image file in the "texture" searchpath (default: the RIB's directory, then the cwd),
   its kind from its "textureformat" ("LatLong Environment": environment, "CubeFace
   Environment": a cube file, "Shadow": shadow, else texture) and its wraps from "wrapmodes" (default periodic);
3. a light's "shadowname" (or a shadowpoint light's face map, sfpx ... sfnz) that neither of
   the above provides: an automatic shadow pass (:func:`shadows.render_shadow_map`; six
   90-degree cube-face passes for a point light) renders it, in memory.

A cube file (:func:`write_cube_environment`) is one image of 3 x 2 faces of N x N texels,
``px nx py`` over ``ny pz nz``, "textureformat" "CubeFace Environment" and a float "fov"
(degrees; 90 when absent); the faces' orientation is texture_source's (RISpec's cameras).

Only strings that end in an image/texture extension (IMAGE_EXTENSIONS), job outputs and
shadow names are considered (string tables also hold space and shader names).  A map that
is missing or unreadable gives one warning naming it, and its lookups return the fill.
Files are read once per process, cached by (path, mtime, size); all MIP levels of a tiled
file are used as they are, else the atlas builds the chain.

Streaming (paper 5.2).  A file whose own MIP chain the atlas uses (a txmake'd .tx) and a
shadow file are added from their header only (:func:`read_header`: shapes, tiling, metadata)
as :class:`~rslc.backends.texture_source.FileLevel` s: no pixel is read until the renderer
either materializes the atlas (it fits ``texturememory``: each level read whole, through
:func:`read_image`'s cache) or puts the tile cache in front of it (only the tiles a lookup
misses are read, by ``ImageInput.read_tiles``).  Other maps (an atlas-built chain, cube files)
are read into memory as before.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from rslc.backends.texture_source import TextureAtlas, TextureError

IMAGE_EXTENSIONS = (".tx", ".tex", ".tdl", ".tif", ".tiff", ".exr", ".png", ".jpg", ".jpeg", ".hdr",
                    ".tga", ".bmp", ".ppm", ".dpx", ".env", ".shad", ".sm", ".map", ".z", ".zfile")
FILE_WRAPS = {"periodic": "periodic", "clamp": "clamp", "black": "black", "default": "periodic",
              "mirror": "clamp"}
_CACHE: dict = {}           # (path, mtime_ns, size) -> _Image
_JOB_OUTPUT_ARG = {"MakeTexture": 1, "MakeLatLongEnvironment": 1, "MakeShadow": 1, "MakeCubeFaceEnvironment": 6}


class _Image:
    """One file as read: float32 (h, w, c) levels (one, or every MIP level) and its metadata."""

    def __init__(self, levels, meta):
        self.levels, self.meta = levels, meta


class LoadError(ValueError):
    """A map that cannot be read (one line naming the file)."""


_META_NAMES = ("textureformat", "wrapmodes", "worldtocamera", "worldtoNDC", "worldtoscreen", "fov")


def _file_key(path: str):
    """(absolute path, mtime_ns, size) of ``path``, the caches' key.  Raises LoadError."""
    try:
        st = os.stat(path)
    except OSError as error:
        raise LoadError(f"{path}: {error.strerror or error}") from None
    return os.path.abspath(path), st.st_mtime_ns, st.st_size


def _walk_levels(path: str, per_level) -> dict:
    """Open ``path`` with OpenImageIO and call ``per_level(image, spec, level)`` for each MIP
    level of its first subimage; returns the metadata of level 0 (the names read_image
    documents, plus "channelnames").  Raises LoadError."""
    import OpenImageIO as oiio
    image = oiio.ImageInput.open(path)
    if image is None:
        raise LoadError(f"{path}: cannot read the image: {_first_line(oiio.geterror())}")
    meta, level = {}, 0
    try:
        while image.seek_subimage(0, level):
            spec = image.spec()
            if level == 0:
                for name in _META_NAMES:
                    value = spec.getattribute(name)
                    if value is not None:
                        meta[name] = value
                meta["channelnames"] = tuple(spec.channelnames)
            per_level(image, spec, level)
            level += 1
    finally:
        image.close()
    return meta


def read_image(path: str) -> _Image:
    """Every MIP level of ``path`` as float32 plus "textureformat", "wrapmodes" and the
    shadow matrices; cached per (path, mtime, size).  Raises LoadError."""
    key = _file_key(path)
    if key in _CACHE:
        return _CACHE[key]
    levels = []

    def read(image, spec, level):
        pixels = image.read_image(format="float")
        if pixels is None:
            raise LoadError(f"{path}: cannot read MIP level {level}: {_first_line(image.geterror())}")
        pixels = np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
        levels.append(np.ascontiguousarray(pixels))

    meta = _walk_levels(path, read)
    if not levels:
        raise LoadError(f"{path}: the file holds no image")
    if not _halving(levels):
        levels = levels[:1]
    for lv in levels:
        if not np.all(np.isfinite(lv)):
            raise LoadError(f"{path}: the image has NaN or infinite texels")
    result = _Image(levels, meta)
    _CACHE[key] = result
    return result


class _Header:
    """One file's spec as read without its pixels: per MIP level (h, w, c) and (tile width,
    tile height) (0, 0 untiled), and the metadata read_image gives."""

    def __init__(self, path, shapes, tiles, meta, stamp=None):
        self.path, self.shapes, self.tiles, self.meta, self.stamp = path, shapes, tiles, meta, stamp


_HEADERS: dict = {}         # (path, mtime_ns, size) -> _Header


def read_header(path: str) -> _Header:
    """The MIP level shapes, tilings and metadata of ``path`` (OpenImageIO ImageInput specs:
    no pixel is read); cached per (path, mtime, size).  Raises LoadError."""
    key = _file_key(path)
    if key in _HEADERS:
        return _HEADERS[key]
    shapes, tiles = [], []

    def spec_only(image, spec, level):
        shapes.append((spec.height, spec.width, spec.nchannels))
        tiled = spec.tile_width > 0 and spec.tile_height > 0
        tiles.append((spec.tile_width, spec.tile_height) if tiled else (0, 0))

    meta = _walk_levels(path, spec_only)
    if not shapes:
        raise LoadError(f"{path}: the file holds no image")
    result = _Header(key[0], shapes, tiles, meta, key[1:])
    _HEADERS[key] = result
    return result


def _halving(levels) -> bool:
    """Whether ``levels`` follow the atlas' chain: each max(1, size // 2), down to 1x1."""
    shapes = [tuple(getattr(a, "shape", a)) for a in levels]
    for a, b in zip(shapes, shapes[1:]):
        if b != (max(1, a[0] // 2), max(1, a[1] // 2), a[2]):
            return False
    return len(shapes) == 1 or shapes[-1][:2] == (1, 1)


def _first_line(message) -> str:
    lines = [line for line in str(message).splitlines() if line.strip()]
    return lines[0] if lines else "unknown error"


def write_shadow_map(path: str, depth, world_to_ndc, world_to_camera) -> None:
    """Write a depth map (float, one "z" channel) with its matrices (module doc, rule 1) as
    OpenEXR, whatever the extension (TIFF drops "textureformat" and "worldtoNDC")."""
    import OpenImageIO as oiio
    d = np.asarray(depth, dtype=np.float32)
    d = np.ascontiguousarray(d[:, :, None] if d.ndim == 2 else d)   # OIIO 3.2 misreads a 2-D array
    spec = oiio.ImageSpec(d.shape[1], d.shape[0], 1, "float")
    spec.channelnames = ("z",)
    spec.attribute("textureformat", "Shadow")
    spec.attribute("worldtocamera", oiio.TypeMatrix, tuple(float(x) for x in np.asarray(world_to_camera).reshape(-1)))
    spec.attribute("worldtoNDC", oiio.TypeMatrix, tuple(float(x) for x in np.asarray(world_to_ndc).reshape(-1)))
    out = oiio.ImageOutput.create("openexr")    # any extension: EXR keeps the metadata
    if out is None or not out.open(path, spec):
        raise LoadError(f"{path}: cannot write the shadow map: {_first_line(oiio.geterror())}")
    out.write_image(d)
    out.close()


# ------------------------------------------------------------------------------ cube files

CUBE_LAYOUT = (("px", "nx", "py"), ("ny", "pz", "nz"))   # a cube file's faces, rows of 3


def write_cube_environment(path: str, faces: dict, fov: float = 90.0) -> None:
    """Write six (N, N, c) faces (px..nz) as a cube file (module doc) in OpenEXR, whatever
    the extension (EXR keeps "textureformat" and "fov").  Raises LoadError."""
    import OpenImageIO as oiio
    try:
        images = {f: np.asarray(faces[f], dtype=np.float32) for row in CUBE_LAYOUT for f in row}
    except KeyError as error:
        raise LoadError(f"{path}: a cube file needs the faces px, nx, py, ny, pz, nz (missing {error})") from None
    images = {f: a[:, :, None] if a.ndim == 2 else a for f, a in images.items()}
    shape = images["px"].shape
    if any(a.shape != shape for a in images.values()) or len(shape) != 3 or shape[0] != shape[1]:
        raise LoadError(f"{path}: the six cube faces must be square and of one shape, got "
                        f"{', '.join(f'{f} {a.shape}' for f, a in images.items())}")
    mosaic = np.ascontiguousarray(np.concatenate([np.concatenate([images[f] for f in row], 1) for row in CUBE_LAYOUT], 0))
    spec = oiio.ImageSpec(mosaic.shape[1], mosaic.shape[0], mosaic.shape[2], "float")
    spec.attribute("textureformat", "CubeFace Environment")
    spec.attribute("fov", float(fov))
    out = oiio.ImageOutput.create("openexr")
    if out is None or not out.open(path, spec):
        raise LoadError(f"{path}: cannot write the cube environment: {_first_line(oiio.geterror())}")
    out.write_image(mosaic)
    out.close()


def _cube_faces(img: "_Image", path: str) -> dict:
    """The six faces of a cube file's first level (module doc)."""
    data = img.levels[0]
    h, w = data.shape[:2]
    n = h // 2
    if n < 1 or h != 2 * n or w != 3 * n:
        raise LoadError(f"{path}: a cube file holds 3 x 2 square faces, got a {w} x {h} image")
    return {f: data[r * n:(r + 1) * n, c * n:(c + 1) * n] for r, row in enumerate(CUBE_LAYOUT) for c, f in enumerate(row)}


def _add_cube(atlas, name, img: "_Image", path: str) -> None:
    fov = img.meta.get("fov", 90.0)
    atlas.add_cube_environment(name, _cube_faces(img, path), float(fov))


def _run_cube_job(atlas, name, job, dirs, base_dir) -> None:
    """MakeCubeFaceEnvironment(px, nx, py, ny, pz, nz, name, fov, ...): read the six
    pictures, write the cube file ``name`` when it is missing or older than a picture, and
    add it (as read back) to the atlas."""
    from rslc.backends.texture_source import CUBE_FACES
    sources = {}
    for face, picture in zip(CUBE_FACES, job.args[:6]):
        src = _find(picture, dirs) if isinstance(picture, str) else None
        if src is None:
            raise LoadError(f"{name}: MakeCubeFaceEnvironment {face} input '{picture}' not found in the texture searchpath")
        sources[face] = src
    fov = float(job.args[7]) if len(job.args) > 7 else 90.0
    dst = name if os.path.isabs(name) else os.path.join(
        base_dir if os.path.dirname(name) else os.path.dirname(sources["px"]), name)
    if not os.path.isfile(dst) or any(os.path.getmtime(dst) < os.path.getmtime(s) for s in sources.values()):
        faces = {}
        for face, src in sources.items():
            faces[face] = read_image(src).levels[0]
        write_cube_environment(dst, faces, fov)
    _add_cube(atlas, name, read_image(dst), dst)


# ------------------------------------------------------------------------------ the stage

def _texture_dirs(scene) -> list[str]:
    dirs = list(scene.searchpaths.get("texture", ()))
    cwd = os.getcwd()
    if cwd not in dirs:
        dirs.append(cwd)
    return dirs


def _find(name: str, dirs) -> str | None:
    if os.path.isabs(name):
        return name if os.path.isfile(name) else None
    for d in dirs:
        path = os.path.join(d, name)
        if os.path.isfile(path):
            return path
    return None


def _jobs(scene) -> dict:
    out = {}
    for job in scene.texture_jobs:
        k = _JOB_OUTPUT_ARG.get(job.request)
        if k is not None and len(job.args) > k and isinstance(job.args[k], str):
            out[job.args[k]] = job
    return out


SHADOW_PARAMS = ("shadowname", "sfpx", "sfnx", "sfpy", "sfny", "sfpz", "sfnz")   # shadowpoint's six faces


def _shadow_lights(scene) -> dict:
    """shadow map name (a "shadowname", or a shadowpoint face sfpx ... sfnz) -> the first light
    that names it."""
    out = {}
    lights = list(scene.lights) + [light for prim in scene.primitives for light in prim.lights]
    for light in lights:
        for param in SHADOW_PARAMS:
            pv = light.shader.params.get(param)
            if pv is not None and pv.type == "string":
                name = pv.scalar()
                if isinstance(name, str) and name and name not in out:
                    out[name] = light
    return out


def _wraps(value) -> tuple[str, str]:
    parts = [p.strip().lower() for p in str(value or "periodic").split(",")]
    s = FILE_WRAPS.get(parts[0], "periodic")
    t = FILE_WRAPS.get(parts[1], s) if len(parts) > 1 else s
    return s, t


def _matrix(meta, key):
    value = meta.get(key)
    if value is None:
        return None
    m = np.asarray(value, dtype=np.float64).reshape(-1)
    return m.reshape(4, 4) if m.size == 16 else None


def _shadow_matrices(meta, path):
    w2c = _matrix(meta, "worldtocamera")
    w2ndc = _matrix(meta, "worldtoNDC")
    if w2ndc is None and _matrix(meta, "worldtoscreen") is not None:
        screen_to_ndc = np.array([[0.5, 0, 0, 0], [0, -0.5, 0, 0], [0, 0, 1, 0], [0.5, 0.5, 0, 1]], np.float64)
        w2ndc = _matrix(meta, "worldtoscreen") @ screen_to_ndc
    if w2c is None or w2ndc is None:
        raise LoadError(f"{path}: a shadow map needs worldtocamera and worldtoNDC (or worldtoscreen) matrices")
    return w2ndc, w2c


def _file_levels(path: str, head: _Header, chbegin: int = 0, channels: int | None = None, count: int | None = None):
    """FileLevels over the first ``count`` MIP levels of a file (channels [chbegin, +channels)),
    each read whole through read_image's cache when the atlas is resident."""
    from rslc.backends.texture_source import FileLevel
    out = []
    for k, (shape, tile) in enumerate(list(zip(head.shapes, head.tiles))[:count]):
        c = shape[2] if channels is None else channels
        whole = (lambda k=k, c0=chbegin, c=c: read_image(path).levels[k][:, :, c0:c0 + c])
        out.append(FileLevel(path, 0, k, (shape[0], shape[1], c), tile, chbegin, whole, head.stamp))
    return out


def _add_image(atlas, name, img, kind, swrap="periodic", twrap="periodic", path=""):
    """Add a file's map.  ``img`` is a :class:`_Header` (the map's own MIP chain, or a shadow
    map, streams: its levels are FileLevels) or an :class:`_Image` (pixels in memory)."""
    if isinstance(img, _Header) and kind in ("texture", "environment", "shadow"):
        if kind == "shadow":
            w2ndc, w2c = _shadow_matrices(img.meta, path)
            names = [c.lower() for c in img.meta.get("channelnames", ())]
            c = names.index("z") if "z" in names else 0
            atlas.add_file_map(name, "shadow", _file_levels(path, img, c, 1, 1), world_to_ndc=w2ndc, world_to_camera=w2c)
            return
        if len(img.shapes) > 1 and _halving(img.shapes):
            atlas.add_file_map(name, kind, _file_levels(path, img), swrap, twrap)
            return
    if isinstance(img, _Header):
        img = read_image(path)
    mip = len(img.levels) == 1
    if kind == "cube":
        _add_cube(atlas, name, img, path)
        return
    if kind == "shadow":
        w2ndc, w2c = _shadow_matrices(img.meta, path)
        names = [c.lower() for c in img.meta.get("channelnames", ())]
        c = names.index("z") if "z" in names else 0
        atlas.add_shadow(name, img.levels[0][:, :, c], w2ndc, w2c)
        return
    if kind == "environment":
        atlas.add_environment(name, img.levels[0], mipmap=mip)
    else:
        atlas.add_texture(name, img.levels[0], swrap, twrap, mipmap=mip)
    if not mip:
        # The file's own MIP levels (checked to follow the atlas' halving chain).
        atlas.entries[name].levels = list(img.levels)
        atlas.changed()


def _file_kind(img) -> str:
    fmt = str(img.meta.get("textureformat", "")).lower()
    if "latlong" in fmt.replace(" ", "").replace("-", ""):
        return "environment"
    if "shadow" in fmt:
        return "shadow"
    if "cube" in fmt:
        return "cube"
    return "texture"


def _job_input(job, dirs) -> str | None:
    picture = job.args[0] if job.args else None
    return _find(picture, dirs) if isinstance(picture, str) else None


def _run_job(atlas, name, job, dirs, base_dir):
    from .txmake import TxmakeError, make_texture
    picture = job.args[0] if job.args else None
    if job.request == "MakeCubeFaceEnvironment":
        _run_cube_job(atlas, name, job, dirs, base_dir)
        return
    src = _job_input(job, dirs)
    if src is None:
        raise LoadError(f"{name}: {job.request} input '{picture}' not found in the texture searchpath")
    if job.request == "MakeShadow":
        _add_image(atlas, name, read_header(src), "shadow", path=src)
        return
    dst = name if os.path.isabs(name) else os.path.join(
        base_dir if os.path.dirname(name) else os.path.dirname(src), name)
    if job.request == "MakeTexture":
        swrap, twrap = (str(job.args[2]), str(job.args[3])) if len(job.args) > 3 else ("periodic", "periodic")
        swrap, twrap = FILE_WRAPS.get(swrap, swrap), FILE_WRAPS.get(twrap, twrap)
        kind = "texture"
    else:
        swrap, twrap, kind = "periodic", "clamp", "latlong"
    if not os.path.isfile(dst) or os.path.getmtime(dst) < os.path.getmtime(src):
        try:
            make_texture(src, dst, swrap, twrap, kind)
        except TxmakeError as error:
            raise LoadError(str(error)) from None
    _add_image(atlas, name, read_header(dst), "environment" if kind == "latlong" else "texture", swrap, twrap, dst)


def atlas_for(scene, strings, camera=None, shadow_resolution: int | None = None,
              backend: str = "warp", device: str | None = None) -> TextureAtlas | None:
    """The atlas of every map that ``strings`` name (module doc); None when they name none.

    ``camera`` (default ``scene.camera``) gives the atlas its camera_to_world (shadow
    lookups are in the eye's camera space).  Warnings, one per missing or unreadable map."""
    camera = scene.camera if camera is None else camera
    atlas = TextureAtlas(camera_to_world=np.linalg.inv(np.asarray(camera.world_to_camera)))
    dirs = _texture_dirs(scene)
    base_dir = dirs[0]
    jobs, shadow_lights = _jobs(scene), _shadow_lights(scene)
    seen = set()
    for name in strings:
        if not isinstance(name, str) or not name or name in seen:
            continue
        seen.add(name)
        is_named = name in jobs or name in shadow_lights or name.lower().endswith(IMAGE_EXTENSIONS)
        if not is_named:
            continue
        try:
            if name in jobs:
                job = jobs[name]
                if job.request == "MakeShadow" and name in shadow_lights and not _job_input(job, dirs):
                    warnings.warn(f"shadow map '{name}': MakeShadow input '{job.args[0]}' not found; "
                                  f"rendering it from light \"{shadow_lights[name].shader.name}\" instead",
                                  stacklevel=2)
                    _automatic_shadow(atlas, scene, name, shadow_lights[name], shadow_resolution, backend, device)
                else:
                    _run_job(atlas, name, job, dirs, base_dir)
                continue
            path = _find(name, dirs)
            if path is not None:
                img = read_header(path)
                kind = _file_kind(img)
                _add_image(atlas, name, img, kind, *_wraps(img.meta.get("wrapmodes")), path=path)
            elif name in shadow_lights:
                _automatic_shadow(atlas, scene, name, shadow_lights[name], shadow_resolution, backend, device)
            else:
                raise LoadError(f"{name}: not found in the texture searchpath ({', '.join(dirs)})")
        except (LoadError, TextureError) as error:
            warnings.warn(f"texture '{name}': {error}; its lookups return the fill", stacklevel=2)
    return atlas if len(atlas) else None


def _automatic_shadow(atlas, scene, name, light, resolution, backend, device):
    """Render the shadow map ``name`` from ``light`` (LoadError when the pass fails)."""
    from runtime.renderer import RenderError

    from .shadows import DEFAULT_RESOLUTION, ShadowError, render_shadow_map
    res = resolution or _resolution_option(scene) or DEFAULT_RESOLUTION
    try:
        depth, w2ndc, w2c = render_shadow_map(scene, light, res, name, backend=backend, device=device)
    except (RenderError, ShadowError, MemoryError) as error:
        raise LoadError(f"the shadow pass failed: {error}") from None
    atlas.add_shadow(name, depth, w2ndc, w2c)


def _resolution_option(scene) -> int | None:
    """``Option "shadow" "int resolution" [n]`` (a RenderAnts option) when given."""
    pv = scene.options.get(("shadow", "resolution")) if hasattr(scene.options, "get") else None
    if pv is None:
        return None
    try:
        n = int(np.asarray(pv.values).reshape(-1)[0])
    except (TypeError, ValueError, IndexError):
        return None
    return n if 1 <= n <= 8192 else None
