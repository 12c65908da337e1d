"""The texture source shared by the renderer, the kernels and the reference interpreter.

A :class:`TextureAtlas` holds the texture, environment and shadow maps of a render in memory
(the runtime fills it; the paper's out-of-core tile cache, section 5.2, pages the same
layout: :mod:`rslc.backends.texture_cache`, where a level row's negative offset names a tiled
level).  :meth:`TextureAtlas.buffers` packs it, for one artifact's string table, into the three
flat buffers every kernel receives (paper appendix A: "texture information ... organized into
arrays indexed by these tokens and sent to the GPU prior to shading"):

``tokens`` (int32)
    ``tokens[0]`` = T, the number of string tokens; ``tokens[1 + k]`` = the atlas entry named
    by string token k, or -1 (a name the atlas lacks: the lookup returns ``fill``, as PRMan
    does for a missing map).
``header`` (int32)
    ``header[0]`` = E, the number of entries; entry e at ``HEADER_BASE + ENTRY_STRIDE * e``:
    ``kind`` (KINDS), ``channels``, ``levels``, ``swrap``, ``twrap`` (WRAPS), ``matrices``
    (offset of the shadow matrices in ``texels``, -1 for other kinds), ``level table`` (offset
    in ``header`` of ``levels`` rows of LEVEL_STRIDE ints: texel offset, width, height), 0.
``texels`` (float32)
    the shadow matrices (two row-major 4x4 per shadow map: current -> light NDC and current ->
    light camera) followed by every mip level, rows top to bottom, texels left to right,
    channels interleaved: channel c of texel (x, y) of a level at ``offset + (y*w + x)*C + c``.

With no atlas, :func:`empty_buffers` gives one-element buffers (every lookup returns fill).

A level is a float32 array or a :class:`FileLevel` (a MIP level of a texture file, known from
its header: the runtime's loader adds tiled .tx files and shadow files so).  :meth:`TextureAtlas.pack`
reads file levels whole (the resident path; :meth:`TextureAtlas.materialize` does it once);
:meth:`TextureAtlas.layout` and :meth:`TextureAtlas.resident_bytes` need only the shapes, so
the tile cache pages a file-backed atlas without reading a level whole.

Lookups (identical in ``reference/textures.py`` (float64), ``opencl/cl/texture.cl`` and
``warp/texturelib.py`` (float32); ``floor``/``atan2``/``log2`` as in C):

* Common.  The entry is ``tokens[1 + name]`` (a token outside [0, T) or an entry of another
  kind than the lookup's: fill).  Result channel k reads map channel ``floor(channel) + k``;
  a channel outside [0, channels) gives ``fill`` for that channel (RISpec 15.7: channels the
  map lacks).  A non-finite coordinate gives fill.  Options (:func:`option_sources`): "blur"
  sets both "sblur" and "tblur", "width" both "swidth" and "twidth" (the specific names win);
  defaults blur 0, width 1, samples 16, fill 0, bias 0; "filter", "label", "lerp" are accepted
  and ignored (the filter is always the one below).
* ``texture`` (RISpec 15.7.1): trilinear mipmapping (Williams 1983).  Footprint vectors
  ``a = (Du(s)du, Du(t)du)``, ``b = (Dv(s)dv, Dv(t)dv)``, each scaled by (swidth, twidth) and
  measured in level-0 texels: ``f = max(|a|, |b|) + max(sblur*W, tblur*H)``.  The four-corner
  form reads at the corners' mean with ``a = ((smax - smin) swidth W, 0)``, ``b = (0, (tmax -
  tmin) twidth H)``.  Level ``lambda = log2(f)`` for ``f > 1`` else 0 (NaN: 0), clamped to
  ``levels - 1``; the result is ``lerp(bilinear(l0), bilinear(l0 + 1), lambda - l0)`` with
  ``l0 = floor(lambda)`` (only l0 at the last level).  Bilinear at a level of w x h texels:
  ``x = s*w - 0.5, y = t*h - 0.5``, the four texels around (x, y) weighted by the fractions;
  a texel index outside the level wraps per axis: periodic (modulo), clamp (edge texel) or
  black (0).  Level k+1 is the area-weighted average of level k at ``max(1, size // 2)``, so
  every level's mean is the image mean and the 1x1 top level (a footprint of the whole map)
  is the mean.
* ``environment`` (RISpec 15.7.2): a lat-long map, RISpec's ``RiMakeLatLongEnvironment``
  convention: longitude 0 at the left edge to 360 degrees at the right, latitude +90 at the top
  row to -90 at the bottom, direction ``(cos lon cos lat, sin lon cos lat, sin lat)``, so for a
  direction D: ``s = atan2(Dy, Dx) / 2pi`` (+1 if negative), ``t = 0.5 - atan2(Dz, hypot(Dx,
  Dy)) / pi``.  D is used as given (shaders transform it to "world", where maps are made); a
  zero D gives fill.  Footprint: the angles ``|Du(D)du| / |D| * swidth`` (and the Dv, twidth
  ones), in texels ``max(angle_s * W / 2pi, angle_t * H / pi) + max(sblur*W, tblur*H)``; the
  four-direction form reads at the normalised sum of the normalised directions, angle = the
  longer diagonal ``max(|n1 - n3|, |n2 - n4|)``.  Then as texture, with s periodic and t clamped.
* ``environment`` of a cube-face map (RISpec ``RiMakeCubeFaceEnvironment(px, nx, py, ny, pz,
  nz, name, fov, ...)``): each face image is what a perspective camera of field of view
  ``fov`` at the origin sees looking along the face's axis, in RenderMan's left-handed camera
  space (x right, y up, z forward; right = up x forward): px, nx, pz, nz have up +y, py has up
  -z, ny up +z, so (forward; right, up) per face: px (+x; -z, +y), nx (-x; +z, +y), py (+y;
  +x, -z), ny (-y; +x, +z), pz (+z; +x, +y), nz (-z; -x, +y).  The unit direction u (formed
  as for lat-long, the four-direction form too) reads the face of axis i (p when ``u_i >=
  0``, else n) at ``s = 0.5 + 0.5 (u.right) / ((u.forward) T)``, ``t = 0.5 - 0.5 (u.up) /
  ((u.forward) T)``, ``T = tan(fov / 2)``, both clamped to [0, 1] (row 0 is the top of the
  face's picture; the forward component is taken >= 1e-20).  Footprint in texels: ``f =
  max(angle_s swidth, angle_t twidth) * N / (2T) + max(sblur, tblur) * N`` (N: the face
  width).  Seams: every axis i gets the weight ``g_i = max(0, 1 - 2 d_i / b)``, ``d_i = (1 -
  |u_i| / max_j |u_j|) N / (2T)`` (level-0 texels from the seam with the dominant face, 0 for
  that face itself: g = 1), ``b = min(max(1, f), N / T)``; the value is ``sum_i g_i F_i / sum_i
  g_i`` with ``F_i`` that face's trilinear lookup (clamped wraps).  So a direction on the edge
  of two faces is half and half, faces farther than half the footprint from it get nothing,
  a cube corner is a third each, and the result is continuous in u (b <= N / T keeps g = 0
  where ``u_i`` changes sign).  fov > 90 gives faces that overlap their neighbours (their
  texels past the seam are real), 90 <= fov < 180.
* ``shadow`` (RISpec 15.7.3): percentage-closer filtering (Reeves, Salesin, Cook 1987).  The
  point P (current space) maps to the light's NDC by ``h = (P, 1) * current_to_ndc``: ``s = hx
  / hw``, ``t = hy / hw`` (NDC: (0, 0) the top-left corner of the map, so row 0 is the top),
  its depth is ``z = ((P, 1) * current_to_light)_z`` (the light camera's z, which a shadow
  pass stores).  ``hw <= 0`` (behind the light) is unoccluded.  Filter region: ``ws =
  max(|s(P + Du(P)du) - s|, |s(P + Dv(P)dv) - s|) * swidth + sblur``, likewise wt; the
  four-point form uses the projected corners' extent, centred at the projection of their mean.
  Samples: a fixed stratified pattern, the centres of an ``nx x ny`` grid over the region with
  ``nx = ceil(sqrt(N))``, ``ny = ceil(N / nx)``, ``N = clamp(floor(samples + 0.5), 1, 256)``
  (no random state: the same result everywhere).  Each sample compares the four depth texels
  around it (bilinear weights, texels outside the map do not occlude): a texel occludes when
  ``depth < z - bias``.  Result: the occluded fraction, 0 (lit) to 1 (in shadow).

Camera.  Shaders give shadow points in "current" (camera) space, maps are made in world
space, so the atlas needs the eye's camera-to-world matrix (:meth:`TextureAtlas.set_camera`,
row vectors like the rest of rslc: ``p_world = p_camera * camera_to_world``) and every shadow
map needs both its ``world_to_ndc`` (projection) and ``world_to_camera`` (depth) matrices, as
PRMan shadow files store "NP" and "Nl"; the packed matrices are the products with the camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KINDS = {"texture": 0, "environment": 1, "shadow": 2}
WRAPS = {"periodic": 0, "clamp": 1, "black": 2}
HEADER_BASE = 1          # header[0] = entry count
ENTRY_STRIDE = 8         # kind, channels, levels, swrap, twrap, matrices, level table, 0
LEVEL_STRIDE = 3         # texel offset, width, height
MATRIX_FLOATS = 32       # current->NDC, current->light camera
MAX_SAMPLES = 256
MAX_LEVELS = 32
CUBE_FACES = ("px", "nx", "py", "ny", "pz", "nz")   # face f: axis f // 2, negative when f is odd
CUBE_FOV_SCALE = 1000    # header "layout" = round(fov * CUBE_FOV_SCALE) for a cube (millidegrees)

# The resolved option vector the kernels receive: slot -> (RSL names, most specific first; default).
OPTION_SLOTS = (
    ("sblur", ("sblur", "blur"), 0.0),
    ("tblur", ("tblur", "blur"), 0.0),
    ("swidth", ("swidth", "width"), 1.0),
    ("twidth", ("twidth", "width"), 1.0),
    ("samples", ("samples",), 16.0),
    ("fill", ("fill",), 0.0),
    ("bias", ("bias",), 0.0),
)
OPTION_INDEX = {slot: k for k, (slot, _, _) in enumerate(OPTION_SLOTS)}
IGNORED_OPTIONS = frozenset({"filter", "label", "lerp"})


class TextureError(ValueError):
    """Bad texture data given to the atlas (one-line message naming the map)."""


def option_sources(names) -> list[tuple[int | None, float]]:
    """For each OPTION_SLOTS slot: (index into ``names`` of the option that sets it, or None;
    the default).  Pre: ``names`` are the option names of one call, in call order (a repeated
    name: the last wins, as the reference's dict)."""
    names = list(names)
    out = []
    for _, keys, default in OPTION_SLOTS:
        index = None
        for key in keys:
            if key in names:
                index = len(names) - 1 - names[::-1].index(key)
                break
        out.append((index, default))
    return out


def resolve_options(options: dict) -> dict:
    """The OPTION_SLOTS values (slot -> option value or default) of an options dict."""
    names = list(options)
    out = {}
    for (slot, _, _), (index, default) in zip(OPTION_SLOTS, option_sources(names)):
        out[slot] = default if index is None else options[names[index]]
    return out


# ---------------------------------------------------------------------------------- mipmaps

def _area_weights(n_src: int, n_dst: int) -> np.ndarray:
    """(n_dst, n_src) box weights: destination texel i averages the source interval
    [i*n_src/n_dst, (i+1)*n_src/n_dst) by overlap, so every source texel counts equally."""
    scale = n_src / n_dst
    w = np.zeros((n_dst, n_src))
    for i in range(n_dst):
        lo, hi = i * scale, (i + 1) * scale
        for j in range(int(math.floor(lo)), min(n_src, int(math.ceil(hi)))):
            w[i, j] = (min(hi, j + 1) - max(lo, j)) / scale
    return w


def mip_chain(image: np.ndarray, mipmap: bool = True) -> list[np.ndarray]:
    """Levels of an (h, w, c) image, float64, from full size down to 1x1 (one level when not
    ``mipmap``).  Post: level k+1 has size max(1, size_k // 2) per axis and the same mean."""
    levels = [np.asarray(image, dtype=np.float64)]
    while mipmap and levels[-1].shape[:2] != (1, 1):
        h, w = levels[-1].shape[:2]
        nh, nw = max(1, h // 2), max(1, w // 2)
        wy, wx = _area_weights(h, nh), _area_weights(w, nw)
        levels.append(np.einsum("ij,jkc,lk->ilc", wy, levels[-1], wx))
    return levels


# ---------------------------------------------------------------------------------- file levels

class FileLevel:
    """One MIP level of an image file, read on demand (paper 5.2: the cache manager "reads the
    required tiles from the disk").  ``shape`` is (h, w, channels) of channels
    [chbegin, chbegin + channels) of (subimage, miplevel) of ``path``; ``tile`` the file's
    (tile width, tile height), or (w, ROWS) for a scanline file (a band of rows is its unit).

    :meth:`block` reads one file tile (OpenImageIO ``ImageInput.read_tiles``, or
    ``read_scanlines`` of a band), float32, clipped at the level's edge; ``np.asarray(level)``
    the whole level (``whole()`` when the loader gives one: its cached read, else the file).
    Texel values are the file's float texels, as a whole-image read gives them."""

    ROWS = 64

    def __init__(self, path: str, subimage: int, miplevel: int, shape, tile=(0, 0), chbegin: int = 0, whole=None,
                 stamp=None):
        self.path, self.subimage, self.miplevel = str(path), int(subimage), int(miplevel)
        self.stamp = stamp      # (mtime_ns, size) of the file the shape was read from, or None
        self.shape = tuple(int(x) for x in shape)
        h, w, _ = self.shape
        tw, th = (int(tile[0]), int(tile[1])) if tile and tile[0] > 0 and tile[1] > 0 else (0, 0)
        self.tiled = tw > 0
        self.tile = (tw, th) if self.tiled else (w, min(h, self.ROWS))
        self.chbegin = int(chbegin)
        self.whole = whole
        self.ndim, self.dtype = 3, np.dtype(np.float32)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def key(self, fx: int, fy: int) -> tuple:
        return (self.path, self.subimage, self.miplevel, self.chbegin, self.shape[2], fx, fy)

    def block(self, fx: int, fy: int) -> np.ndarray:
        """File tile (fx, fy): texels [fx*tw, min(w, (fx+1)*tw)) x [fy*th, ...) as (rows, cols, c)."""
        h, w, c = self.shape
        tw, th = self.tile
        x0, y0 = fx * tw, fy * th
        x1, y1 = min(w, x0 + tw), min(h, y0 + th)
        image = _reader(self.path, self.stamp)
        if self.tiled:
            data = image.read_tiles(self.subimage, self.miplevel, x0, x1, y0, y1, 0, 1,
                                    self.chbegin, self.chbegin + c, "float")
        else:
            data = image.read_scanlines(self.subimage, self.miplevel, y0, y1, 0, self.chbegin, self.chbegin + c, "float")
        if data is None:
            raise TextureError(f"{self.path}: cannot read level {self.miplevel} tile ({fx}, {fy}): {image.geterror()}")
        data = np.asarray(data, dtype=np.float32).reshape(y1 - y0, -1, c)
        return np.ascontiguousarray(data[:, :x1 - x0] if self.tiled else data[:, x0:x1])

    def __array__(self, dtype=None, copy=None):
        if self.whole is not None:
            data = np.asarray(self.whole(), dtype=np.float32)
        else:
            image = _reader(self.path, self.stamp)
            data = image.read_image(self.subimage, self.miplevel, self.chbegin, self.chbegin + self.shape[2], "float")
            if data is None:
                raise TextureError(f"{self.path}: cannot read level {self.miplevel}: {image.geterror()}")
        data = np.asarray(data, dtype=np.float32).reshape(self.shape)
        return data if dtype is None else data.astype(dtype)

    def __repr__(self) -> str:
        return f"FileLevel({self.path!r}, level {self.miplevel}, {self.shape}, tile {self.tile})"


_READERS: dict = {}     # path -> ((mtime_ns, size), open ImageInput); least recently used closed first
MAX_OPEN_FILES = 16


def _reader(path: str, stamp=None):
    """An open ImageInput of ``path`` (reopened when the file changed; a file that no longer
    matches ``stamp``, the header the level's shape came from, is a TextureError)."""
    import os

    import OpenImageIO as oiio
    try:
        st = os.stat(path)
    except OSError as error:
        raise TextureError(f"{path}: {error.strerror or error}") from None
    now = (st.st_mtime_ns, st.st_size)
    if stamp is not None and tuple(stamp) != now:
        raise TextureError(f"{path}: the texture file changed on disk during the render")
    held = _READERS.pop(path, None)
    image = None
    if held is not None:
        if held[0] == now:
            image = held[1]
        else:
            held[1].close()
    if image is None:
        image = oiio.ImageInput.open(path)
        if image is None:
            raise TextureError(f"{path}: cannot open the texture file: {oiio.geterror()}")
        while len(_READERS) >= MAX_OPEN_FILES:
            _READERS.pop(next(iter(_READERS)))[1].close()
    _READERS[path] = (now, image)
    return image


def close_files() -> None:
    """Close the open texture files (a file rewritten on disk is reopened on next use)."""
    while _READERS:
        _READERS.popitem()[1][1].close()


# ---------------------------------------------------------------------------------- the atlas

@dataclass
class Entry:
    name: str
    kind: str
    levels: list            # float32 (h, w, c) arrays, or FileLevels (read on demand)
    swrap: str
    twrap: str
    world_to_ndc: np.ndarray | None = None
    world_to_camera: np.ndarray | None = None
    fov: float = 0.0        # a cube-face environment's fov (degrees); 0 for other maps


@dataclass(frozen=True)
class Packed:
    header: np.ndarray      # int32
    texels: np.ndarray      # float32


def _matrix(value, what: str, name: str) -> np.ndarray:
    m = np.asarray(value, dtype=np.float64)
    if m.shape == (16,):
        m = m.reshape(4, 4)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise TextureError(f"shadow map '{name}': {what} must be a finite 4x4 matrix, got shape {m.shape}")
    return m


def _image(image, name: str, what: str) -> np.ndarray:
    try:
        a = np.asarray(image, dtype=np.float64)
    except (TypeError, ValueError):
        raise TextureError(f"{what} '{name}': the image is not an array of numbers") from None
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[0] < 1 or a.shape[1] < 1 or a.shape[2] < 1:
        raise TextureError(f"{what} '{name}': expected an (h, w) or (h, w, c) image, got shape {a.shape}")
    if a.shape[0] * a.shape[1] * a.shape[2] >= 2 ** 30:
        raise TextureError(f"{what} '{name}': {a.shape} is too large for the in-memory atlas")
    return a


class TextureAtlas:
    """In-memory texture, environment and shadow maps, packed for the kernels (module doc).

    Adding a map under an existing name replaces it (as re-making a texture file would)."""

    def __init__(self, camera_to_world=None):
        self.entries: dict[str, Entry] = {}
        self.camera_to_world = np.eye(4) if camera_to_world is None else _matrix(camera_to_world, "camera_to_world", "")
        self._packed: Packed | None = None
        self._layout: Packed | None = None

    # -- filling
    def add_texture(self, name: str, image, swrap: str = "periodic", twrap: str | None = None,
                    mipmap: bool = True) -> None:
        """A texture map: ``image`` (h, w) or (h, w, c), row 0 at t = 0 (the top)."""
        twrap = swrap if twrap is None else twrap
        for wrap in (swrap, twrap):
            if wrap not in WRAPS:
                raise TextureError(f"texture '{name}': wrap mode {wrap!r} is not one of {', '.join(WRAPS)}")
        self._add(Entry(self._name(name), "texture", self._levels(_image(image, name, "texture"), mipmap),
                        swrap, twrap))

    def add_environment(self, name: str, image, mipmap: bool = True) -> None:
        """A lat-long environment map (module doc: RISpec's latitude-longitude convention)."""
        self._add(Entry(self._name(name), "environment",
                        self._levels(_image(image, name, "environment map"), mipmap), "periodic", "clamp"))

    def add_cube_environment(self, name: str, faces: dict, fov: float = 90.0, mipmap: bool = True) -> None:
        """A cube-face environment map (module doc: RISpec MakeCubeFaceEnvironment's faces and
        orientation): ``faces`` maps each of px, nx, py, ny, pz, nz to an (h, w) or (h, w, c)
        image, all square and of one shape; ``fov`` the faces' full field of view in degrees,
        90 <= fov < 180.  Post: one entry whose levels are the six faces' chains, face-major
        (so the tile cache pages a face's level like any level)."""
        if not isinstance(faces, dict) or sorted(faces) != sorted(CUBE_FACES):
            got = sorted(faces) if isinstance(faces, dict) else type(faces).__name__
            raise TextureError(f"cube environment '{name}': faces must be a dict of {', '.join(CUBE_FACES)}, got {got}")
        try:
            fov = float(fov)
        except (TypeError, ValueError):
            raise TextureError(f"cube environment '{name}': fov {fov!r} is not a number") from None
        if not (90.0 <= fov < 180.0):
            raise TextureError(f"cube environment '{name}': fov must be in [90, 180) degrees, got {fov}")
        images = [_image(faces[f], name, "cube environment") for f in CUBE_FACES]
        if any(a.shape != images[0].shape for a in images) or images[0].shape[0] != images[0].shape[1]:
            raise TextureError(f"cube environment '{name}': the six faces must be square and of one shape, got "
                               f"{', '.join(f'{f} {a.shape}' for f, a in zip(CUBE_FACES, images))}")
        levels = [level for image in images for level in self._levels(image, mipmap)]
        self._add(Entry(self._name(name), "environment", levels, "clamp", "clamp", fov=fov))

    def add_shadow(self, name: str, depth, world_to_ndc, world_to_camera) -> None:
        """A depth map (h, w) of light-camera z, row 0 at the top of the light's view, with the
        light's world -> NDC projection and world -> light camera matrices (row vectors)."""
        d = _image(depth, name, "shadow map")
        if d.shape[2] != 1:
            raise TextureError(f"shadow map '{name}': a depth map has one channel, got {d.shape[2]}")
        self._add(Entry(self._name(name), "shadow", self._levels(d, False), "black", "black",
                        _matrix(world_to_ndc, "world_to_ndc", name), _matrix(world_to_camera, "world_to_camera", name)))

    def set_camera(self, camera_to_world) -> None:
        """The eye's camera -> world matrix (shadow points are in camera space)."""
        m = _matrix(camera_to_world, "camera_to_world", "")
        if not np.array_equal(m, self.camera_to_world):
            self.camera_to_world = m
            self.changed()

    def _name(self, name) -> str:
        if not isinstance(name, str) or not name:
            raise TextureError(f"a texture name must be a non-empty string, got {name!r}")
        return name

    def _levels(self, image: np.ndarray, mipmap: bool) -> list:
        if not np.all(np.isfinite(image)):
            raise TextureError("texture data must be finite (NaN or Inf texels)")
        return [np.ascontiguousarray(level, dtype=np.float32) for level in mip_chain(image, mipmap)]

    def add_file_map(self, name: str, kind: str, levels: list, swrap: str = "periodic", twrap: str | None = None,
                     world_to_ndc=None, world_to_camera=None) -> None:
        """A map whose levels are :class:`FileLevel` s (read on demand; the tile cache reads
        single tiles): ``kind`` texture, environment (lat-long) or shadow (one level of one
        channel, with its matrices).  Pre: the levels follow :func:`mip_chain`'s sizes."""
        twrap = swrap if twrap is None else twrap
        if kind not in KINDS or not levels:
            raise TextureError(f"file map '{name}': kind {kind!r} with {len(levels)} levels")
        for wrap in (swrap, twrap):
            if wrap not in WRAPS:
                raise TextureError(f"texture '{name}': wrap mode {wrap!r} is not one of {', '.join(WRAPS)}")
        if kind == "shadow":
            if len(levels) != 1 or levels[0].shape[2] != 1:
                raise TextureError(f"shadow map '{name}': one level of one channel, got {len(levels)} levels")
            self._add(Entry(self._name(name), kind, list(levels), "black", "black",
                            _matrix(world_to_ndc, "world_to_ndc", name), _matrix(world_to_camera, "world_to_camera", name)))
            return
        if kind == "environment":
            swrap, twrap = "periodic", "clamp"
        self._add(Entry(self._name(name), kind, list(levels), swrap, twrap))

    def changed(self) -> None:
        """Forget the packing (call after editing an entry's levels in place)."""
        self._packed = None
        self._layout = None

    def _add(self, entry: Entry) -> None:
        self.entries.pop(entry.name, None)
        self.entries[entry.name] = entry
        self.changed()

    # -- queries
    def __contains__(self, name) -> bool:
        return name in self.entries

    def __len__(self) -> int:
        return len(self.entries)

    def index(self, name: str) -> int:
        """The entry index of ``name`` in the packed header (-1: not in the atlas)."""
        return next((k for k, key in enumerate(self.entries) if key == name), -1)

    def info(self, name: str, field: str):
        """textureinfo() data (PRMan names): resolution, type ("texture", "environment" or
        "shadow"), channels, exists, viewingmatrix and projectionmatrix (shadow maps: world to
        light camera / NDC); None when unknown (runtime.textures.info answers the same from files)."""
        e = self.entries.get(name)
        if e is None:
            return None
        h, w, c = e.levels[0].shape
        values = {"resolution": (float(w), float(h)), "type": e.kind, "channels": float(c), "exists": 1.0}
        if e.kind == "shadow":
            values["viewingmatrix"] = tuple(float(x) for x in e.world_to_camera.reshape(-1))
            values["projectionmatrix"] = tuple(float(x) for x in e.world_to_ndc.reshape(-1))
        return values.get(field)

    def queries(self) -> dict:
        """The textureinfo answers for ``PassContext.queries["textureinfo"]`` ("name:field")."""
        out = {}
        for name in self.entries:
            for field in ("resolution", "type", "channels", "exists", "viewingmatrix", "projectionmatrix"):
                value = self.info(name, field)
                if value is not None:
                    out[f"{name}:{field}"] = value
        return out

    # -- packing
    def pack(self) -> Packed:
        """The header and texel buffers (module doc), cached until the atlas changes."""
        if self._packed is None:
            self._packed = self._pack()
        return self._packed

    def layout(self) -> Packed:
        """The header and the shadow matrices only (``texels`` holds just the matrices), from
        the levels' shapes: no pixel is read (the tile cache's layout over file levels).  The
        level rows' texel offsets are 0 (the cache replaces every one by its page table), so
        an atlas past int32 texel offsets can still be paged."""
        if self._layout is None:
            self._layout = self._pack(texels=False)
        return self._layout

    def resident_bytes(self) -> int:
        """Bytes of :meth:`pack`'s buffers, from the shapes (no pixel is read)."""
        floats = sum(int(np.prod(level.shape)) for e in self.entries.values() for level in e.levels)
        layout = self.layout()
        return int(layout.header.nbytes + 4 * (layout.texels.size + floats))

    def materialize(self) -> None:
        """Read every :class:`FileLevel` into memory (the resident path for small scenes)."""
        for e in self.entries.values():
            if any(isinstance(level, FileLevel) for level in e.levels):
                e.levels = [np.ascontiguousarray(np.asarray(level), dtype=np.float32) for level in e.levels]

    def _pack(self, texels: bool = True) -> Packed:
        entries = list(self.entries.values())
        shadows = [e for e in entries if e.kind == "shadow"]
        header = [len(entries)] + [0] * (ENTRY_STRIDE * len(entries))
        chunks = []
        cursor = MATRIX_FLOATS * len(shadows)
        for e in shadows:
            chunks.append((self.camera_to_world @ e.world_to_ndc).reshape(-1))
            chunks.append((self.camera_to_world @ e.world_to_camera).reshape(-1))
        shadow_k = 0
        for k, e in enumerate(entries):
            base = HEADER_BASE + ENTRY_STRIDE * k
            matrices = -1
            if e.kind == "shadow":
                matrices, shadow_k = MATRIX_FLOATS * shadow_k, shadow_k + 1
            per_face = len(e.levels) // len(CUBE_FACES) if e.fov else len(e.levels)
            header[base:base + ENTRY_STRIDE] = [KINDS[e.kind], e.levels[0].shape[2], per_face, WRAPS[e.swrap],
                                                WRAPS[e.twrap], matrices, len(header),
                                                int(round(e.fov * CUBE_FOV_SCALE))]
            for level in e.levels:
                h, w, c = level.shape
                header += [cursor if texels else 0, w, h]   # layout: the tile cache pages every level
                if texels:
                    chunks.append(np.asarray(level, dtype=np.float32).reshape(-1))
                cursor += h * w * c
        if cursor >= 2 ** 31 and texels:
            raise TextureError(f"the atlas holds {cursor} floats, more than int32 offsets address")
        texels = np.concatenate([np.asarray(c, dtype=np.float32) for c in chunks]) if chunks else np.zeros(1, np.float32)
        return Packed(np.asarray(header, dtype=np.int32), np.ascontiguousarray(texels, dtype=np.float32))

    def token_table(self, strings) -> np.ndarray:
        """tokens[0] = len(strings), tokens[1 + k] = the entry of ``strings[k]`` or -1."""
        index = {name: k for k, name in enumerate(self.entries)}
        return np.asarray([len(strings)] + [index.get(s, -1) for s in strings], dtype=np.int32)

    def buffers(self, strings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(tokens, header, texels) for a run whose string table is ``strings``."""
        packed = self.pack()
        return self.token_table(strings), packed.header, packed.texels


def empty_buffers() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The buffers of no atlas: no tokens, no entries (every lookup returns fill)."""
    return np.zeros(1, np.int32), np.zeros(1, np.int32), np.zeros(1, np.float32)


def buffers_for(textures: TextureAtlas | None, strings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel buffers of ``textures`` (None: :func:`empty_buffers`) for a string table."""
    if textures is None:
        return empty_buffers()
    if type(textures).__name__ == "TileCache":   # texture_cache.TileCache: pages through its own buffers
        raise TypeError("the texture tile cache (TileCache) is paged by the Warp and OpenCL device runners "
                        "(their run(textures=cache)); pass its .atlas here for the fully resident lookups")
    if not isinstance(textures, TextureAtlas):
        raise TypeError(f"textures must be a TextureAtlas or None, got {type(textures).__name__}")
    return textures.buffers(strings)
