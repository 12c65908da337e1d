"""RenderAnts runtime: scene input (ri), geometry, shading, sampling, compositing, output.

``runtime.render(scene_or_rib_path, backend="auto", device="cpu", output=None)`` renders one
frame and returns a :class:`runtime.renderer.RenderResult` (``.image`` is RGBA float32);
``runtime.Session(scene_or_rib_path)`` keeps a scene ready for interactive re-rendering
(:mod:`runtime.session`).
"""


def render(scene_or_path, **kwargs):
    """Render a RIB file or an Ri-built Scene; see :func:`runtime.renderer.render`."""
    from .renderer import render as _render
    return _render(scene_or_path, **kwargs)


def Ri(error_handler="print", **kwargs):
    """A :class:`runtime.ri.Ri` context whose undeclared shader parameters are typed from the
    shaders themselves (found by name, as the RIB parser does for ``renderants``)::

        ri = runtime.Ri()
        ri.Begin(); ri.Format(320, 240, 1); ri.Projection("perspective", {"fov": 40})
        ...
        image = runtime.render(ri.scenes[-1]).image
    """
    from .ri import Ri as _Ri
    from .shading.library import ri_param_lookup
    ri = _Ri(error_handler, **kwargs)
    if ri.shader_params is None:
        ri.shader_params = ri_param_lookup(ri)
    return ri


def __getattr__(name):
    if name == "Session":                 # lazy: importing runtime stays cheap
        from .session import Session
        return Session
    raise AttributeError(f"module 'runtime' has no attribute {name!r}")
