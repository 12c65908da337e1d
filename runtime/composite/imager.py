"""Imager shaders (RISpec 3.2 ch. 12): an RSL ``imager`` run over the final pixels.

``run_imager(scene, images, backend, device)`` compiles the Imager named by the scene's
camera with rslc (frontend, lowering, the shader passes, then the imager's own function as
the pipeline, as ``rslc x.sl`` does for a lone shader) for the frame's backend (Warp or
OpenCL; cached per shader, string parameters and backend) and runs it once over every pixel
of the filtered image (one grid of xres x yres "vertices").  ``reference=True`` runs rslc's
float64 reference interpreter instead (the oracle the tests compare with).  Globals: ``P``
the pixel's raster position (pixel centre x + 0.5, y + 0.5, z 0), ``Ci`` (premultiplied
colour), ``Oi``, ``alpha`` (the image's "a"), ``time`` = shutter open, ``dtime`` = shutter
length, ``ncomps`` = 3.  Instance parameters come from the Imager request, others take
their defaults; ``option("Format")`` and ``option("FrameAspectRatio")`` answer from the
camera (folded at compile time).

The imager runs before exposure and quantization: when ``Exposure`` is not (1, 1) the
exposed Ci is taken back to linear first and exposed again after (``(gain c)^(1/gamma)``).
Post: images "Ci", "Oi" and "a" replaced (float32, same shapes); other channels unchanged.
"""

from __future__ import annotations

import numpy as np


class ImagerError(Exception):
    """The imager shader could not be found, compiled or run (one line)."""


def _expose(c: np.ndarray, gain: float, gamma: float, inverse: bool) -> np.ndarray:
    if gain == 1.0 and gamma == 1.0:
        return c
    if inverse:
        return np.sign(c) * np.abs(c) ** gamma / gain
    c = c * gain
    return np.sign(c) * np.abs(c) ** (1.0 / gamma)


_ARTIFACTS: dict = {}


def _options(cam) -> dict:
    return {"Format": (float(cam.xres), float(cam.yres), float(cam.pixel_aspect)),
            "FrameAspectRatio": float(cam.frame_aspect)}


def _artifact(shader, inst, cam, backend: str):
    """The imager's compiled artifact for ``backend`` (cached)."""
    import copy

    from rslc.driver import artifact, compose_standalone, string_defaults
    from rslc.passes.manager import PassContext
    from runtime.shading.pipeline import python_value
    strings = {k: python_value(v) for k, v in inst.params.items() if v.type == "string"}
    key = (shader.path, backend, tuple(sorted(strings.items())), tuple(sorted(_options(cam).items())))
    if key not in _ARTIFACTS:
        module = compose_standalone(copy.deepcopy(shader.module))
        spec = string_defaults(module)
        spec.update(strings)
        ctx = PassContext(specialization=spec, queries={
            "attribute": {}, "option": _options(cam),
            "rendererinfo": {"renderer": "RenderAnts", "version": (0.0, 1.0, 0.0, 0.0)}})
        try:
            _ARTIFACTS[key] = artifact(module, backend, ctx)
        except Exception as error:     # a compiler limitation: one line, never a traceback
            raise ImagerError(f'Imager "{inst.name}": cannot compile for {backend}: {error}') from None
    return _ARTIFACTS[key]


def run_imager(scene, images: dict, backend: str = "warp", device: str = "cpu",
               reference: bool = False) -> dict:
    """``images`` after the scene's Imager shader (module docstring)."""
    import importlib

    from runtime.shading.library import ShaderError, load
    from runtime.shading.pipeline import python_value
    cam = scene.camera
    inst = cam.imager
    try:
        shader = load(inst.name, tuple(scene.searchpaths.get("shader", ())))
    except ShaderError as error:
        raise ImagerError(f"Imager: {error}") from None
    if shader.kind != "imager":
        raise ImagerError(f'{shader.path}: shader "{shader.name}" is a {shader.kind} shader, '
                          f"used as an imager")
    ci = np.asarray(images["Ci"], np.float64)
    h, w = ci.shape[:2]
    n = h * w
    gain, gamma = float(cam.gain), float(cam.gamma)
    x0, _, y0, _ = cam.crop_pixels()
    ys, xs = np.mgrid[0:h, 0:w]
    P = np.stack([xs.reshape(-1) + x0 + 0.5, ys.reshape(-1) + y0 + 0.5, np.zeros(n)], 1)
    open_, close = (float(v) for v in cam.shutter)
    glob = {"P": P, "Ci": _expose(ci, gain, gamma, True).reshape(n, 3),
            "Oi": np.asarray(images["Oi"], np.float64).reshape(n, 3),
            "alpha": np.asarray(images["a"], np.float64).reshape(n),
            "time": open_, "dtime": max(0.0, close - open_), "ncomps": 3.0}
    fn = shader.module.functions[shader.module.entry]
    inputs = {}
    for param in fn.params:
        if param.role == "global":
            if param.name not in glob:
                raise ImagerError(f'Imager "{inst.name}": global "{param.name}" is not '
                                  f"available to imagers")
            inputs[param.name] = glob[param.name]
        elif param.name in inst.params and inst.params[param.name].type != "string":
            inputs[param.name] = python_value(inst.params[param.name])
    if reference:
        from rslc.backends.reference.interpreter import GridContext, Interpreter, InterpreterError
        ctx = GridContext(w, h, options=_options(cam), shader_name=inst.name)
        try:
            out = Interpreter(shader.module, ctx).run(inputs=inputs)
        except (InterpreterError, ValueError, FloatingPointError) as error:
            raise ImagerError(f'Imager "{inst.name}": {error}') from None
    else:
        art = _artifact(shader, inst, cam, backend)
        names = {slot.name for slot in art.inputs}
        runner = importlib.import_module(f"rslc.backends.{backend}.device")
        kwargs = {"device": device} if backend == "warp" else {}
        out = runner.run(art, {k: v for k, v in inputs.items() if k in names}, [(w, h)], seed=0, **kwargs)
    result = dict(images)

    def grab(name, width, fallback):
        value = out.get(name, fallback)
        return np.broadcast_to(np.asarray(value, np.float64).reshape(-1, width) if np.size(value) != 1
                               else np.asarray(value, np.float64).reshape(1, 1), (n, width))

    result["Ci"] = _expose(grab("Ci", 3, glob["Ci"]), gain, gamma, False).reshape(h, w, 3).astype(np.float32)
    result["Oi"] = grab("Oi", 3, glob["Oi"]).reshape(h, w, 3).astype(np.float32)
    result["a"] = grab("alpha", 1, glob["alpha"]).reshape(h, w, 1).astype(np.float32)
    return result
