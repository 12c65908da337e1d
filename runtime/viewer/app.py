"""The viewer's HTTP application (Starlette) and render thread.

Endpoints:

=================  ==========================================================================
``GET /``          the page (static HTML + JS, ``runtime/viewer/static/index.html``)
``GET /frame.png`` the latest frame (8-bit RGB PNG; headers ``X-Frame-Version`` and
                   ``X-Frame-Samples``)
``GET /status``    ``{"version", "final", "samples", "frame_ms", "fps", "busy", "error"}``
``GET /params``    the editable parameters (:meth:`runtime.Session.parameters`)
``POST /edit``     one JSON object with any of ``{"camera": {"orbit": [dyaw, dpitch]} | {"pan":
                   [dx, dy]} | {"zoom": f} | {"matrix": [16 floats]}}``, ``{"light": {"handle":
                   h, "params": {...}}}``, ``{"surface": {"object": name-or-index, "params":
                   {...}}}``; answers ``{"ok": true, "version": v}`` (frames after ``v`` show
                   the edit) or HTTP 400 ``{"error": message}`` (bad JSON, unknown names or
                   values: the session is left as it was)
=================  ==========================================================================

Renders run in one worker thread (:class:`Viewer`): an edit marks the frame stale and the
worker renders it -- progressively, first ``preview_samples`` per axis, then the scene's own
samples unless another edit arrived meanwhile (edits coalesce); the preview also dices
``preview_coarse`` times coarser (ShadingRate x 4 by default: a quarter of the shading).  Requests never wait for a
render except an edit, which waits for the session lock (the frame in flight) to apply.
"""

from __future__ import annotations

import json
import threading
import time
from importlib import resources

from .png import encode_png, frame_rgb


class Viewer:
    """The render thread and the latest frame of one :class:`runtime.Session`."""

    def __init__(self, session, progressive: bool = True, preview_samples: int = 1, preview_coarse: float = 4.0):
        self.session = session
        self.progressive, self.preview_samples = progressive, int(preview_samples)
        self.preview_coarse = float(preview_coarse)
        self._cond = threading.Condition()
        self._stale = True
        self._stop = False
        self._thread = None
        self.version = 0                  # edits applied
        self.frame = {"version": -1, "png": None, "final": False, "samples": 0, "frame_ms": None,
                      "fps": None, "error": None, "busy": False}
        self._history = []                # completion times of recent frames (fps)

    # -- thread --------------------------------------------------------------------------
    def start(self) -> "Viewer":
        if self._thread is None:
            self._stop = False
            self._thread = threading.Thread(target=self._loop, name="renderants-view", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join(timeout=60)
            self._thread = None

    def touch(self) -> int:
        """Mark the frame stale (after an edit); returns the new edit version."""
        with self._cond:
            self.version += 1
            self._stale = True
            self._cond.notify_all()
            return self.version

    def snapshot(self) -> dict:
        """A consistent copy of the latest frame record."""
        with self._cond:
            return dict(self.frame)

    def wait(self, version: int | None = None, final: bool = True, timeout: float = 120.0) -> dict:
        """Block until a frame of edit ``version`` (default: the current one) is published
        (and final, if asked); returns the frame record.  TimeoutError after ``timeout``."""
        end = time.monotonic() + timeout
        with self._cond:
            version = self.version if version is None else version
            while not (self.frame["version"] >= version and (self.frame["final"] or not final)
                       and self.frame["png"] is not None) and self.frame["error"] is None:
                left = end - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no frame of edit {version} after {timeout} s")
                self._cond.wait(left)
            return dict(self.frame)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._stale and not self._stop:
                    self._cond.wait()
                if self._stop:
                    return
                self._stale = False
                version = self.version
            full = int(max(self.session.scene.camera.pixel_samples))
            preview = self.progressive and (self.preview_samples < full or self.preview_coarse > 1)
            for samples in ([self.preview_samples, None] if preview else [None]):
                self._render(version, samples)
                with self._cond:
                    if self._stale or self._stop:
                        break

    def _render(self, version: int, samples) -> None:
        with self._cond:
            self.frame["busy"] = True
        try:
            if samples is None:
                result = self.session.render()
            else:
                result = self.session.render(samples=samples, coarse=self.preview_coarse)
            png = encode_png(frame_rgb(result, self.session.scene.camera))
            error = None
        except Exception as exc:          # shown on the page; the server keeps serving
            png, error, result = None, f"{type(exc).__name__}: {exc}", None
        now = time.monotonic()
        with self._cond:
            self._history = [t for t in self._history if now - t < 2.0] + [now]
            frame_s = self.session.last_frame_s or 0.0
            if error is None:
                used = samples or int(max(self.session.scene.camera.pixel_samples))
                self.frame.update(version=version, png=png, final=samples is None, samples=used,
                                  frame_ms=round(frame_s * 1000.0, 2),
                                  fps=round(1.0 / frame_s, 2) if frame_s > 0 else None, error=None)
            else:
                self.frame.update(error=error)
            self.frame["busy"] = False
            self._cond.notify_all()

    # -- edits ---------------------------------------------------------------------------
    def apply(self, edit) -> int:
        """Apply one ``/edit`` body (module doc); ValueError for anything malformed."""
        if not isinstance(edit, dict) or not edit:
            raise ValueError('an edit is a JSON object with "camera", "light" or "surface"')
        unknown = set(edit) - {"camera", "light", "surface"}
        if unknown:
            raise ValueError(f"unknown edit {sorted(unknown)[0]!r} (expected camera, light or surface)")
        s = self.session
        if "camera" in edit:
            cam = edit["camera"]
            if not isinstance(cam, dict) or not cam or set(cam) - {"orbit", "pan", "zoom", "matrix"}:
                raise ValueError('camera: expected an object with "orbit", "pan", "zoom" or "matrix"')
            s.set_camera(**cam)
        if "light" in edit:
            handle, params = _target(edit["light"], "light", "handle")
            s.set_light(handle, **params)
        if "surface" in edit:
            obj, params = _target(edit["surface"], "surface", "object")
            s.set_surface(obj, **params)
        return self.touch()


def _target(body, what: str, key: str):
    if not isinstance(body, dict) or key not in body:
        raise ValueError(f'{what}: expected {{"{key}": ..., "params": {{...}}}}')
    params = body.get("params")
    if not isinstance(params, dict) or not params:
        raise ValueError(f'{what}: "params" must be a non-empty object')
    if set(body) - {key, "params"}:
        raise ValueError(f"{what}: unknown field {sorted(set(body) - {key, 'params'})[0]!r}")
    return body[key], params


def page_html() -> str:
    return resources.files("runtime.viewer").joinpath("static/index.html").read_text(encoding="utf-8")


def create_app(session, progressive: bool = True, preview_samples: int = 1, viewer: Viewer | None = None):
    """The Starlette app over ``session`` (module doc).  The render thread starts with the
    app's lifespan (uvicorn, or ``with TestClient(app)``) and stops with it; ``app.state.viewer``
    is the :class:`Viewer`."""
    from contextlib import asynccontextmanager

    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.responses import HTMLResponse, JSONResponse, Response
    from starlette.routing import Route

    from runtime.renderer import RenderError

    viewer = viewer or Viewer(session, progressive, preview_samples)

    async def index(request):
        return HTMLResponse(page_html())

    async def frame_png(request):
        frame = viewer.snapshot()
        if frame["png"] is None:
            try:
                frame = await run_in_threadpool(viewer.wait, 0, False, 120.0)
            except TimeoutError:
                return JSONResponse({"error": "no frame yet"}, status_code=503)
            if frame["png"] is None:
                return JSONResponse({"error": frame["error"] or "no frame yet"}, status_code=503)
        return Response(frame["png"], media_type="image/png",
                        headers={"Cache-Control": "no-store", "X-Frame-Version": str(frame["version"]),
                                 "X-Frame-Samples": str(frame["samples"])})

    async def status(request):
        frame = viewer.snapshot()
        return JSONResponse({k: frame[k] for k in ("version", "final", "samples", "frame_ms", "fps", "busy", "error")}
                            | {"edits": viewer.version})

    async def params(request):
        data = await run_in_threadpool(session.parameters)
        camera = session.scene.camera
        data["camera"] = {"projection": camera.projection, "resolution": [camera.xres, camera.yres],
                          "samples": list(camera.pixel_samples),
                          "world_to_camera": [float(v) for v in session.world_to_camera.reshape(-1)]}
        return JSONResponse(data)

    async def edit(request):
        try:
            body = json.loads(await request.body())
        except (ValueError, UnicodeDecodeError) as error:
            return JSONResponse({"error": f"bad JSON: {error}"}, status_code=400)
        try:
            version = await run_in_threadpool(viewer.apply, body)
        except (ValueError, TypeError, RenderError) as error:
            return JSONResponse({"error": str(error)}, status_code=400)
        return JSONResponse({"ok": True, "version": version})

    @asynccontextmanager
    async def lifespan(app):
        viewer.start()
        try:
            yield
        finally:
            await run_in_threadpool(viewer.stop)

    app = Starlette(routes=[Route("/", index), Route("/frame.png", frame_png), Route("/status", status),
                            Route("/params", params), Route("/edit", edit, methods=["POST"])],
                    lifespan=lifespan)
    app.state.viewer = viewer
    return app
