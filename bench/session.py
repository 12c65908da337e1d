"""Interactive re-rendering benchmark (paper 7): edit-to-frame latency of a :class:`runtime.Session`.

    python -m bench.session [--scale small|medium|paper|FLOAT] [--device cpu|cuda:0]
                            [--backend warp|opencl] [--repeat 5] [--no-specialise]

Scene: the character (:mod:`bench.scenes.character`) plus one shadowed key light
(``shadowspot`` with an automatic shadow map, handle 90) and its body named "body", so every
kind of edit has something to skip.  The session is made (parse, convert, compile) and
renders one warm-up frame (kernel builds, the shadow pass); then each edit kind runs
``--repeat`` times, alternating between two values, timed from the edit call to the frame
(``Session.render`` returned); printed: median latency, fps (1 / latency), and what was re-run
(shadow maps rendered, compiles).  "from scratch" is ``runtime.render`` of the same RIB in the
same process (shader compiles and kernels already cached: a lower bound of a cold render).

Specialised vs argument parameters (``--no-specialise`` skips it): the plastic sphere of
``examples/spheres.rib`` rendered with its numeric surface parameters as kernel arguments (the
runtime's choice) and with them compiled in as constants (rslc's specialize pass, as strings
are); printed: the shade-stage time of a frame, and what an edit costs under each (argument:
one frame; specialised: a compile and a cold kernel build -- the edited value is made unique
so no kernel cache holds it -- then the frame).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

SCALES = {"small": 0.02, "medium": 0.1, "paper": 1.0}
KEY_LIGHT = ('  LightSource "shadowspot" 90 "from" [3 7 -6] "to" [0 0 0] "coneangle" 0.5 "intensity" 40 '
             '"shadowname" "key.shad" "samples" 4 "bias" 0.05\n')
EXAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "examples")


def scene_text(scale: float) -> str:
    """The character RIB with the shadowed key light and the body named "body"."""
    from bench.scenes import make
    text = make("character", scale)
    text = text.replace("WorldBegin\n", "WorldBegin\n" + KEY_LIGHT, 1)
    return text.replace('    Surface "layered_paint"', '    Attribute "identifier" "name" "body"\n    Surface "layered_paint"', 1)


def edits():
    """(label, what is re-run, [edit A, edit B]) -- each edit a function of the session."""
    return [
        ("camera orbit", "split..resolve", [lambda s: s.set_camera(orbit=(4, 0)), lambda s: s.set_camera(orbit=(-4, 0))]),
        ("camera pan", "split..resolve", [lambda s: s.set_camera(pan=(0.05, 0)), lambda s: s.set_camera(pan=(-0.05, 0))]),
        ("camera zoom", "split..resolve", [lambda s: s.set_camera(zoom=1.05), lambda s: s.set_camera(zoom=1 / 1.05)]),
        ("light intensity", "dice..resolve", [lambda s: s.set_light(90, intensity=50), lambda s: s.set_light(90, intensity=40)]),
        ("light position", "1 shadow map + dice..resolve",
         [lambda s: s.set_light(90, **{"from": [3, 7, -5]}), lambda s: s.set_light(90, **{"from": [3, 7, -6]})]),
        ("material", "dice..resolve", [lambda s: s.set_surface("body", mottling=0.5),
                                       lambda s: s.set_surface("body", mottling=0.3)]),
    ]


def time_edits(session, repeat: int) -> list[dict]:
    rows = []
    for label, rerun, pair in edits():
        pair[0](session)
        session.render()                        # warm-up of this edit kind
        pair[1](session)
        session.render()
        before = dict(session.stats)
        times, shade = [], []
        for k in range(repeat):
            t0 = time.perf_counter()
            pair[k % 2](session)
            shade.append(session.render().stats["times"].get("shade", 0.0))
            times.append(time.perf_counter() - t0)
        median = statistics.median(times)
        rows.append({"edit": label, "rerun": rerun, "ms": median * 1e3, "fps": 1.0 / median,
                     "shade": statistics.median(shade) * 1e3,
                     "maps": (session.stats["shadow_maps"] - before["shadow_maps"]) / repeat,
                     "compiles": session.stats["compiles"] - before["compiles"]})
    session.render(samples=1, coarse=4)         # the viewer's preview: 1 sample, ShadingRate x 4
    times, shade = [], []
    for k in range(repeat):
        t0 = time.perf_counter()
        session.set_camera(orbit=(4 if k % 2 == 0 else -4, 0))
        shade.append(session.render(samples=1, coarse=4).stats["times"].get("shade", 0.0))
        times.append(time.perf_counter() - t0)
    median = statistics.median(times)
    rows.append({"edit": "camera orbit, preview", "rerun": "split..resolve (1x1, rate x4)", "ms": median * 1e3,
                 "fps": 1.0 / median, "shade": statistics.median(shade) * 1e3, "maps": 0.0, "compiles": 0})
    return rows


def specialised_pipeline(session, index: int):
    """Primitive ``index``'s pipeline with its numeric surface parameters compiled in as
    constants (the values it has now, else the shader defaults).  Returns (pipeline, compile s)."""
    import runtime.shading.pipeline as P
    prim, base = session.scene.primitives[index], session.prepared.pipelines[index]
    art, inst = base.artifact, prim.attributes.surface
    defaults = art.meta.get("defaults", {})
    values = {}
    for slot in art.inputs:
        if slot.role == "param" and slot.name.startswith("surface:"):
            name = slot.name.split(":", 1)[1]
            if inst is not None and name in inst.camera_params:
                values[slot.name] = P.python_value(inst.camera_params[name])
            elif slot.name in defaults:
                values[slot.name] = defaults[slot.name]
    string_defaults, cache = P.string_defaults, P._PIPELINES
    P.string_defaults = lambda module: {**string_defaults(module), **values}
    P._PIPELINES = {}
    try:
        t0 = time.perf_counter()
        pipeline = P.pipeline_for(prim, session.scene, session.backend)
        return pipeline, time.perf_counter() - t0
    finally:
        P.string_defaults, P._PIPELINES = string_defaults, cache


def time_specialisation(backend: str, device: str | None, repeat: int) -> dict:
    from runtime.session import Session
    session = Session(os.path.join(EXAMPLES, "spheres.rib"), backend=backend, device=device)
    session.render()
    shade = []
    for _ in range(repeat):
        shade.append(session.render().stats["times"]["shade"])
    argument = statistics.median(shade)
    t0 = time.perf_counter()
    session.set_surface(0, Ks=0.5)
    session.render()
    edit_argument = time.perf_counter() - t0
    kept = dict(session.prepared.pipelines)
    t0 = time.perf_counter()
    session.set_surface(0, Ks=0.5 + (time.time_ns() % 997) * 1e-7)   # a value no kernel cache holds
    special, compile_s = specialised_pipeline(session, 0)
    session.prepared.pipelines[0] = special
    session.render()                            # its kernel build
    edit_special = time.perf_counter() - t0
    shade = []
    for _ in range(repeat):
        shade.append(session.render().stats["times"]["shade"])
    specialised = statistics.median(shade)
    session.prepared.pipelines.update(kept)
    return {"shade_argument_ms": argument * 1e3, "shade_specialised_ms": specialised * 1e3,
            "edit_argument_ms": edit_argument * 1e3, "edit_specialised_ms": edit_special * 1e3,
            "compile_specialised_ms": compile_s * 1e3}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.session", description=__doc__.splitlines()[0])
    parser.add_argument("--scale", default="small", help="small (0.02), medium (0.1), paper (1) or a number")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--backend", default="warp", choices=("warp", "opencl", "llvm"))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-specialise", action="store_true", help="skip the specialised-parameter comparison")
    args = parser.parse_args(argv)
    scale = SCALES.get(args.scale)
    scale = float(args.scale) if scale is None else scale
    import runtime
    from runtime.session import Session
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "character.rib")
        with open(path, "w") as f:
            f.write(scene_text(scale))
        t0 = time.perf_counter()
        session = Session(path, backend=args.backend, device=args.device)
        made = time.perf_counter() - t0
        t0 = time.perf_counter()
        first = session.render()
        first_s = time.perf_counter() - t0
        cam = session.scene.camera
        scratch, scratch_shade = [], []
        for _ in range(max(1, min(args.repeat, 3))):
            t0 = time.perf_counter()
            r = runtime.render(path, backend=args.backend, device=args.device, write=False)
            scratch.append(time.perf_counter() - t0)
            scratch_shade.append(r.stats["times"].get("shade", 0.0))
        rows = time_edits(session, args.repeat)
    print(f"# bench.session: character scale {scale} ({cam.xres}x{cam.yres}, {int(cam.pixel_samples[0])}x"
          f"{int(cam.pixel_samples[1])} samples, {len(session.scene.primitives)} primitives, "
          f"{first.stats.get('micropolygons', 0)} micropolygons), {args.backend} on {args.device}, "
          f"median of {args.repeat}")
    print(f"# session made (parse+convert+compile) {made:.2f} s; first frame {first_s:.2f} s "
          f"(kernel builds + shadow pass); from scratch (warm caches) {statistics.median(scratch) * 1e3:.0f} ms, "
          f"of which shade {statistics.median(scratch_shade) * 1e3:.0f} ms (the shadow pass's shading included)")
    print(f"| {'edit':<22} | {'re-run':<29} | {'latency ms':>10} | {'shade ms':>8} | {'fps':>6} | "
          f"{'maps/edit':>9} | {'compiles':>8} |")
    print(f"|{'-' * 24}|{'-' * 31}|{'-' * 12}|{'-' * 10}|{'-' * 8}|{'-' * 11}|{'-' * 10}|")
    for r in rows:
        print(f"| {r['edit']:<22} | {r['rerun']:<29} | {r['ms']:>10.0f} | {r['shade']:>8.0f} | {r['fps']:>6.2f} | "
              f"{r['maps']:>9.1f} | {r['compiles']:>8} |")
    if not args.no_specialise:
        s = time_specialisation(args.backend, args.device, args.repeat)
        print("# specialised vs argument parameters: the plastic sphere of examples/spheres.rib "
              "(shade: the whole frame's shade stage, two matte objects included)")
        print(f"| {'parameters':<12} | {'shade ms/frame':>14} | {'edit-to-frame ms':>16} |")
        print(f"|{'-' * 14}|{'-' * 16}|{'-' * 18}|")
        print(f"| {'argument':<12} | {s['shade_argument_ms']:>14.1f} | {s['edit_argument_ms']:>16.0f} |")
        print(f"| {'specialised':<12} | {s['shade_specialised_ms']:>14.1f} | {s['edit_specialised_ms']:>16.0f} |")
        print(f"# specialised: {s['compile_specialised_ms']:.0f} ms of rslc compile per edit, the rest its kernel build")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
