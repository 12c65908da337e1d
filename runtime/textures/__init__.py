"""The texture stage: texture files (txmake), the frame's atlas (loader) and shadow passes.

``atlas_for(scene, strings, camera)`` -> the :class:`rslc.backends.texture_source.TextureAtlas`
the kernels take as ``textures=``; see :mod:`runtime.textures.loader`;
``texture_bytes``/``texture_reservation`` (:mod:`runtime.textures.budget`) put them in the
scheduler's memory budget.  Names are imported
lazily so ``python -m runtime.textures.txmake`` runs its module once."""

_NAMES = {"atlas_for": "loader", "read_image": "loader", "read_header": "loader", "TextureInfo": "info", "write_shadow_map": "loader",
          "write_cube_environment": "loader", "render_shadow_map": "shadows", "make_texture": "txmake",
          "texture_bytes": "budget", "texture_reservation": "budget"}
__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        import importlib
        return getattr(importlib.import_module(f"{__name__}.{_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
