"""``textureinfo()`` answered at compile time from the scene's texture files (RISpec 15.8).

:class:`TextureInfo` is the ``PassContext.queries["textureinfo"]`` table of a scene: its
``get("name:field")`` finds the map as :func:`runtime.textures.loader.atlas_for` does (a
texture job's output, else its input; a file in the "texture" searchpath; a light's automatic
shadow map) and answers from the file's header (OpenImageIO ImageInput spec: no pixel is read)
or, for an automatic shadow map, from the light's shadow camera (no pass is rendered):

``"exists"``      1.0
``"resolution"``  (width, height) of level 0 (a cube file: one face, N x N)
``"channels"``    the number of channels (a shadow map: 1, the depth the lookups read)
``"type"``        "texture", "shadow" or "environment" (PRMan's names)
``"viewingmatrix"``, ``"projectionmatrix"``  shadow maps only: world -> light camera and
                  world -> light NDC (16 floats, row vectors; the file's "worldtocamera" and
                  "worldtoNDC", as :meth:`TextureAtlas.info`)

A name that is not a map, a missing file or an unknown field gives None (found = 0, the
variable unchanged).  ``asked`` records every answer given, so a cached pipeline can check that
its folded answers still hold (:func:`still_valid`).
"""

from __future__ import annotations

import os

import numpy as np

FIELDS = ("exists", "resolution", "channels", "type", "viewingmatrix", "projectionmatrix")


class TextureInfo:
    """The lazy textureinfo table of ``scene`` (module doc); a Mapping's ``get`` only."""

    def __init__(self, scene):
        self.scene = scene
        self.asked: dict[str, object] = {}
        self._maps: dict[str, dict | None] = {}

    def get(self, key, default=None):
        name, _, field = str(key).rpartition(":")
        value = None
        if name and field in FIELDS:
            values = self._maps.get(name, False)
            if values is False:
                try:
                    values = self._describe(name)
                except Exception:      # an unreadable file is a missing map (the loader warns later)
                    values = None
                self._maps[name] = values
            value = None if values is None else values.get(field)
        self.asked[key] = value
        return default if value is None else value

    def __contains__(self, key) -> bool:
        return self.get(key) is not None

    # -- finding the map
    def _describe(self, name: str) -> dict | None:
        from . import loader
        scene = self.scene
        dirs = loader._texture_dirs(scene)
        jobs, lights = loader._jobs(scene), loader._shadow_lights(scene)
        if name in jobs:
            job = jobs[name]
            if job.request == "MakeShadow":
                src = loader._job_input(job, dirs)
                if src is not None:
                    return _file_values(loader.read_header(src), "shadow")
                return self._automatic(name, lights) if name in lights else None
            out = loader._find(name, dirs) or (name if os.path.isabs(name) and os.path.isfile(name) else None)
            kind = {"MakeTexture": "texture", "MakeLatLongEnvironment": "environment",
                    "MakeCubeFaceEnvironment": "cube"}.get(job.request, "texture")
            if out is not None:
                return _file_values(loader.read_header(out), kind)
            src = loader._job_input(job, dirs)
            return _file_values(loader.read_header(src), kind, job_input=True) if src is not None else None
        if not (name in lights or name.lower().endswith(loader.IMAGE_EXTENSIONS)):
            return None
        path = loader._find(name, dirs)
        if path is not None:
            head = loader.read_header(path)
            return _file_values(head, loader._file_kind(head))
        return self._automatic(name, lights) if name in lights else None

    def _automatic(self, name, lights) -> dict | None:
        from . import loader, shadows
        res = loader._resolution_option(self.scene) or shadows.DEFAULT_RESOLUTION
        camera = shadows.shadow_camera_for(self.scene, lights[name], res, name)
        if camera is None:
            return None
        world_to_ndc, world_to_camera = camera
        return {"exists": 1.0, "resolution": (float(res), float(res)), "channels": 1.0, "type": "shadow",
                "viewingmatrix": _flat(world_to_camera), "projectionmatrix": _flat(world_to_ndc)}


def _flat(m) -> tuple:
    return tuple(float(x) for x in np.asarray(m, dtype=np.float64).reshape(-1))


def _file_values(head, kind: str, job_input: bool = False) -> dict:
    from . import loader
    h, w, c = head.shapes[0]
    if kind == "cube" and not job_input:
        n = h // 2
        h = w = n
    if kind == "shadow":
        w2ndc, w2c = loader._shadow_matrices(head.meta, head.path)
        return {"exists": 1.0, "resolution": (float(w), float(h)), "channels": 1.0, "type": "shadow",
                "viewingmatrix": _flat(w2c), "projectionmatrix": _flat(w2ndc)}
    return {"exists": 1.0, "resolution": (float(w), float(h)), "channels": float(c),
            "type": "texture" if kind == "texture" else "environment"}


def still_valid(scene, asked: dict) -> bool:
    """Whether every textureinfo answer in ``asked`` (a TextureInfo's record) is unchanged."""
    if not asked:
        return True
    fresh = TextureInfo(scene)
    return all(fresh.get(key) == value for key, value in asked.items())
