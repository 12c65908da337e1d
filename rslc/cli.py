"""``rslc``: the RenderAnts shading-language compiler command line (in the style of oslc/aqsl).

Exit status: 0 when every file compiled, 1 when any file had errors, 2 for an internal
compiler error or a bad command line.  Diagnostics go to stderr as ``file:line:col: error:``
followed by the source line and a caret.
"""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__
from .driver import FrontendOptions, FrontendResult, frontend_file
from .frontend import diagnostics
from .frontend.diagnostics import render
from .frontend.dump import dump

WARNING_NAMES = ("unused-variable", "shadow", "implicit-conversion", "unused-value",
                 "unknown-option", "no-shader", "cpp")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rslc",
        description="Compile RenderMan Shading Language (RISpec 3.2) shaders.",
        epilog="Warnings: " + ", ".join(WARNING_NAMES) + " (-Wno-NAME disables one, -w all).\n"
               "Examples:\n  rslc --check plastic.sl matte.sl\n  rslc -I include -D QUALITY=2 "
               "--emit ast wood.sl",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+", metavar="FILE.sl", help="shader source files")
    parser.add_argument("--check", action="store_true",
                        help="only check: parse and type check every file and report each")
    parser.add_argument("--emit", choices=("ast", "ssa"),
                        help="print an intermediate form to stdout (or -o): the typed AST, or the "
                             "SSA after the optimisation pipeline")
    parser.add_argument("--target", choices=("opencl", "warp", "llvm"),
                        help="generate kernels for a backend: writes the kernel source (stdout or -o "
                             "FILE) and, with -o, a JSON sidecar FILE.json (entry points, buffers, "
                             "strings, line map, content hash)")
    parser.add_argument("--light", action="append", default=[], metavar="LIGHT.sl",
                        help="with --target: compose the shader with this light shader (repeatable)")
    parser.add_argument("-O0", dest="no_opt", action="store_true",
                        help="with --emit ssa: the SSA as lowered, before any pass")
    parser.add_argument("--print-after", action="append", default=[], metavar="PASS",
                        help="print the SSA after each run of PASS (repeatable; see --list-passes)")
    parser.add_argument("--debug-passes", action="store_true",
                        help="log every rewrite the passes make, with its reason")
    parser.add_argument("--list-passes", action="store_true", help="list the pipeline's passes and exit")
    parser.add_argument("-o", dest="output", metavar="FILE", help="write the output to FILE")
    parser.add_argument("-I", dest="include", action="append", default=[], metavar="DIR",
                        help="add DIR to the #include search path")
    parser.add_argument("-D", dest="define", action="append", default=[], metavar="NAME[=VALUE]",
                        help="define a preprocessor macro")
    parser.add_argument("-U", dest="undefine", action="append", default=[], metavar="NAME",
                        help="undefine a preprocessor macro")
    parser.add_argument("-W", dest="warning", action="append", default=[], metavar="no-NAME|error",
                        help="-Wno-NAME disables a warning; -Werror turns warnings into errors")
    parser.add_argument("-w", dest="no_warnings", action="store_true", help="disable all warnings")
    parser.add_argument("--max-errors", type=int, default=100, metavar="N",
                        help="stop reporting after N errors per file (default 100)")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    parser.add_argument("--version", action="version", version=f"rslc (RenderAnts) {__version__}")
    return parser


def options_from(args: argparse.Namespace) -> FrontendOptions:
    disabled = set()
    werror = False
    for item in args.warning:
        if item == "error":
            werror = True
        elif item.startswith("no-"):
            disabled.add(item[3:])
        else:
            raise SystemExit(f"rslc: error: unknown warning option -W{item}")
    if args.no_warnings:
        disabled.add("all")
    return FrontendOptions(tuple(args.include), tuple(args.define), tuple(args.undefine),
                           werror, frozenset(disabled), max(1, args.max_errors))


def report(result: FrontendResult, stream) -> None:
    for d in result.sink.sorted():
        print(render(d, result.sources), file=stream)


def compile_one(path: str, args, options: FrontendOptions, out) -> int:
    result = frontend_file(path, options)
    report(result, sys.stderr)
    if not result.ok:
        errors = len(result.sink.errors)
        print(f"{path}: {errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
        return 1
    if args.target:
        return emit_target(path, result, args, options, out)
    if args.emit == "ast":
        print(dump(result.unit, result.checked), file=out)
    elif args.emit == "ssa":
        from .driver import lower, optimise
        from .passes.manager import PassContext
        from .ssa.printer import print_module
        module = lower(result)
        if not args.no_opt:
            ctx = PassContext(print_after=frozenset(args.print_after), debug=args.debug_passes,
                              printer=lambda text: print(text, file=out))
            optimise(module, ctx)
        print(print_module(module), file=out)
    elif not args.quiet:
        warnings = len(result.sink.warnings)
        extra = f" ({warnings} warning{'s' if warnings != 1 else ''})" if warnings else ""
        print(f"{path}: ok{extra}", file=sys.stderr if args.emit else sys.stdout)
    return 0


def emit_target(path: str, result, args, options: FrontendOptions, out) -> int:
    """``--target``: compose, optimise, plan and generate; errors are one line with a location."""
    from .backends.base import BuildError, UnsupportedOp
    from .backends.plan import PlanError
    from .driver import artifact, compose_standalone, lower
    lights = []
    for light_path in args.light:
        light = frontend_file(light_path, options)
        report(light, sys.stderr)
        if not light.ok:
            return 1
        lights.append(lower(light))
    try:
        art = artifact(compose_standalone(lower(result), lights), args.target)
    except (PlanError, UnsupportedOp, BuildError) as error:
        print(f"{path}: error: {error}", file=sys.stderr)
        return 1
    print(art.source, file=out)
    if args.output:
        with open(args.output + ".json.tmp", "w", encoding="utf-8") as handle:
            handle.write(art.sidecar())
        os.replace(args.output + ".json.tmp", args.output + ".json")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    if argv is None:
        argv = sys.argv[1:]
    if "--list-passes" in argv:
        from .passes.pipeline import default_pipeline, pass_names
        print("\n".join(pass_names(default_pipeline())))
        return 0
    args = parser.parse_args(argv)
    if args.print_after:
        from .passes import REGISTRY
        unknown = [p for p in args.print_after if p not in REGISTRY]
        if unknown:
            parser.error(f"unknown pass {unknown[0]!r} for --print-after (see --list-passes)")
    options = options_from(args)
    if args.output and len(args.files) > 1:
        parser.error("-o needs exactly one input file")
    status = 0
    out = sys.stdout
    tmp_path = None
    try:
        if args.output:
            tmp_path = args.output + ".tmp"
            out = open(tmp_path, "w", encoding="utf-8")
        for path in args.files:
            diagnostics.location_hint = path
            status = max(status, compile_one(path, args, options, out))
    except KeyboardInterrupt:
        return 130
    except Exception as error:  # noqa: BLE001 - the one place an internal failure is caught
        where = diagnostics.location_hint or "rslc"
        print(f"{where}: internal compiler error: {type(error).__name__}: {error}", file=sys.stderr)
        status = 2
    finally:
        if tmp_path is not None:
            out.close()
            if status == 0:
                os.replace(tmp_path, args.output)  # never leave a half-written output behind
            else:
                os.unlink(tmp_path)
    return status


if __name__ == "__main__":
    sys.exit(main())
