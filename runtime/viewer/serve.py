"""``renderants view scene.rib [--port 8642] [--host 127.0.0.1] [--backend warp|opencl]
[--device cpu|cuda|cuda:N] [--no-progressive]``: serve the interactive viewer.

Exit status: 0 after Ctrl-C; 1 for a scene that cannot be loaded (one line) or a missing
viewer extra (``pip install -e '.[viewer]'``); 2 for bad usage.
"""

from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="renderants view", description="Interactive viewer of a RIB file in the browser.")
    parser.add_argument("scene", help="RIB file")
    parser.add_argument("--port", type=int, default=8642, help="TCP port (default 8642)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    parser.add_argument("--backend", default="auto", choices=("auto", "warp", "opencl", "llvm"),
                        help="shading backend (default auto: llvm on the CPU, warp on CUDA)")
    parser.add_argument("--device", default=None, help="cpu (default), cuda or cuda:N")
    parser.add_argument("--no-progressive", action="store_true",
                        help="render every frame at the scene's samples (default: a 1x1-sample preview first)")
    args = parser.parse_args(argv)
    if not 0 < args.port < 65536:
        parser.error("--port: expected 1..65535")
    try:
        import uvicorn
    except ImportError:
        print("renderants: error: the viewer needs starlette and uvicorn: pip install -e '.[viewer]'", file=sys.stderr)
        return 1
    from runtime.renderer import RenderError
    from runtime.session import Session

    from .app import create_app
    from runtime.cli import _init_warp_quietly
    try:
        _init_warp_quietly()
        session = Session(args.scene, backend=args.backend, device=args.device)
    except RenderError as error:
        print(f"renderants: error: {error}", file=sys.stderr)
        return 1
    app = create_app(session, progressive=not args.no_progressive)
    print(f"renderants: viewing {args.scene} at http://{args.host}:{args.port}/ (Ctrl-C stops)", file=sys.stderr)
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    return 0


if __name__ == "__main__":
    sys.exit(main())
