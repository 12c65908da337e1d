"""``renderants view scene.rib``: a local web viewer over a :class:`runtime.Session`.

:func:`create_app` makes the ASGI (Starlette) application; :class:`Viewer` owns the render
thread.  See :mod:`runtime.viewer.app` for the endpoints and :mod:`runtime.viewer.serve`
for the command line.
"""

from .app import Viewer, create_app

__all__ = ["Viewer", "create_app"]
