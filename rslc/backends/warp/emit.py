"""One Warp emitter per SSA op: ``EMITTERS[op.name](gen, op, args)``.

``args`` are the operands' generated names (a list of names for an array operand).  An emitter
returns the expressions of the op's results (a list, one per result; a list of element
expressions for an array result), a :class:`~.codegen.Multi` for a call returning several
values, or None when it bound the results itself (control flow).  It may write helper lines
through ``gen.line`` and ``gen.fresh``.  An op without an emitter is an
:class:`~rslc.backends.base.UnsupportedOp` naming the op and "warp" (raised by the generator);
an emitter raises one too for forms it cannot run (strings computed at run time).

Semantics are the reference interpreter's (``reference/interpreter.py`` and
``reference/shadeop_impl.py``): operand orders, overload selection by operand types and the
``sig``/``fixed``/``options``/``footprint`` attributes, as there.
"""

from __future__ import annotations

import numpy as np

from ...ssa.types import Kind, SType
from ..base import UnsupportedOp
from ..reference import color as ref_color
from ..reference import splines as ref_splines
from ..reference import strings as ref_strings
from .codegen import BACKEND, Multi, fmt_float, literal, wtype
from .. import texture_source
from .library import FILTERS
from .texturelib import TEXTURE_KINDS

EMITTERS: dict = {}


def emitter(*names):
    def register(fn):
        for name in names:
            if name in EMITTERS:
                raise ValueError(f"two Warp emitters for op {name}")
            EMITTERS[name] = fn
        return fn
    return register


def _where(op) -> str:
    return f"{op.loc}: " if op.loc is not None else ""


def _unsupported(op, what: str) -> UnsupportedOp:
    return UnsupportedOp(BACKEND, f"{op.name} ({what})", _where(op))


def _is_triple(t: SType) -> bool:
    return t.is_triple


def _kind(op, i: int) -> Kind:
    return op.operands[i].type.kind


# ---------------------------------------------------------------------------------- core ops

@emitter("const")
def _const(g, op, a):
    if op.result.type.kind is Kind.STRING:
        raise _unsupported(op, "string constant before the string-token pass")
    return [literal(op.attrs["value"], op.result.type)]


@emitter("add")
def _add(g, op, a):
    return [f"({a[0]} + {a[1]})"]


@emitter("sub")
def _sub(g, op, a):
    return [f"({a[0]} - {a[1]})"]


@emitter("mul")
def _mul(g, op, a):
    t = op.result.type
    if t.kind is Kind.MATRIX:
        return [f"rsl_mmul({a[0]}, {a[1]})"]
    if _is_triple(op.operands[0].type) and _is_triple(op.operands[1].type):
        return [f"wp.cw_mul({a[0]}, {a[1]})"]
    return [f"({a[0]} * {a[1]})"]


@emitter("div")
def _div(g, op, a):
    t = op.result.type
    if t.kind is Kind.MATRIX:
        return [f"rsl_mmul({a[0]}, rsl_inverse({a[1]}))"]
    if _is_triple(op.operands[0].type) and _is_triple(op.operands[1].type):
        return [f"wp.cw_div({a[0]}, {a[1]})"]
    return [f"({a[0]} / {a[1]})"]


@emitter("neg")
def _neg(g, op, a):
    return [f"(-{a[0]})"]


@emitter("dot")
def _dot(g, op, a):
    return [f"rsl_dot({a[0]}, {a[1]})"]


@emitter("cross")
def _cross(g, op, a):
    return [f"rsl_cross({a[0]}, {a[1]})"]


def _relation(symbol):
    return lambda g, op, a: [f"({a[0]} {symbol} {a[1]})"]


for _name, _symbol in (("lt", "<"), ("le", "<="), ("gt", ">"), ("ge", ">=")):
    emitter(_name)(_relation(_symbol))


@emitter("eq", "ne")
def _equality(g, op, a):
    t = op.operands[0].type
    same = op.name == "eq"
    if t.is_array:
        raise _unsupported(op, "comparison of arrays")
    if t.kind is Kind.MATRIX:
        return [f"rsl_meq({a[0]}, {a[1]})" if same else f"(not rsl_meq({a[0]}, {a[1]}))"]
    if _is_triple(t):
        if same:
            return ["(" + " and ".join(f"{a[0]}[{k}] == {a[1]}[{k}]" for k in range(3)) + ")"]
        return ["(" + " or ".join(f"{a[0]}[{k}] != {a[1]}[{k}]" for k in range(3)) + ")"]
    return [f"({a[0]} {'==' if same else '!='} {a[1]})"]


@emitter("and")
def _and(g, op, a):
    return [f"({a[0]} and {a[1]})"]


@emitter("or")
def _or(g, op, a):
    return [f"({a[0]} or {a[1]})"]


@emitter("not")
def _not(g, op, a):
    return [f"(not {a[0]})"]


@emitter("select")
def _select(g, op, a):
    c, x, y = a
    if isinstance(x, list):
        return [[f"wp.where({c}, {p}, {q})" for p, q in zip(x, y)]]
    return [f"wp.where({c}, {x}, {y})"]


@emitter("ftob")
def _ftob(g, op, a):
    return [f"({a[0]} != 0.0)"]


@emitter("splat")
def _splat(g, op, a):
    return [f"wp.vec3({a[0]}, {a[0]}, {a[0]})"]


@emitter("tomatrix")
def _tomatrix(g, op, a):
    return [f"({a[0]} * wp.identity(n=4, dtype=float))"]


@emitter("retype")
def _retype(g, op, a):
    return [a[0]]


@emitter("triple")
def _triple(g, op, a):
    return [f"wp.vec3({a[0]}, {a[1]}, {a[2]})"]


@emitter("matrix16")
def _matrix16(g, op, a):
    return ["wp.mat44(" + ", ".join(a) + ")"]


@emitter("getcomp")
def _getcomp(g, op, a):
    return [f"rsl_vget({a[0]}, {a[1]})"]


@emitter("setcomp")
def _setcomp(g, op, a):
    return [f"rsl_vset({a[0]}, {a[1]}, {a[2]})"]


@emitter("mgetcomp")
def _mgetcomp(g, op, a):
    return [f"rsl_mget({a[0]}, {a[1]}, {a[2]})"]


@emitter("msetcomp")
def _msetcomp(g, op, a):
    m, row, col, x = a
    k = g.fresh("index")
    g.line(f"{k} = wp.floor({row}) * 4.0 + wp.floor({col})")
    parts = [f"wp.where({k} == {float(j)}, {x}, {m}[{j // 4}, {j % 4}])" for j in range(16)]
    return ["wp.mat44(" + ", ".join(parts) + ")"]


@emitter("array")
def _array(g, op, a):
    return [list(a)]


@emitter("aget")
def _aget(g, op, a):
    items, index = a
    k = g.fresh("index")
    g.line(f"{k} = wp.clamp(wp.floor({index}), 0.0, {float(len(items) - 1)})")
    chain = items[0]
    for j in range(1, len(items)):
        chain = f"wp.where({k} == {float(j)}, {items[j]}, {chain})"
    return [chain]


@emitter("aset")
def _aset(g, op, a):
    items, index, x = a
    k = g.fresh("index")
    g.line(f"{k} = wp.floor({index})")
    return [[f"wp.where({k} == {float(j)}, {x}, {item})" for j, item in enumerate(items)]]


@emitter("space")
def _space(g, op, a):
    return [g.uniform(g.plan.space_slots[id(op)])]


@emitter("printf")
def _printf(g, op, a):
    return None  # no output channel on the device (never emitted: nothing reads it)


# ---------------------------------------------------------------------------------- control flow

@emitter("if")
def _if(g, op, a):
    results = [g.declare(r.type, r.name or "r", "r") for r in op.results]
    g.line(f"if {a[0]}:")
    for region in op.regions:
        g.indent += 1
        mark = len(g.lines)
        values = g.block(region.block)
        for target, value, r in zip(results, values, op.results):
            g.reassign(target, value, r.type)
        if len(g.lines) == mark:
            g.line("pass")
        g.indent -= 1
        if region is op.regions[0]:
            g.line("else:")
    for r, name in zip(op.results, results):
        g.bind(r, name)
    return None


@emitter("while")
def _while(g, op, a):
    before, after = op.regions[0].block, op.regions[1].block
    carried = [g.declare(v.type, v.name or "c", "c", init) for v, init in zip(before.args, a)]
    forwarded = [g.declare(r.type, r.name or "f", "f") for r in op.results]
    go = g.declare(SType(Kind.BOOL), "go", "c", "True")
    g.line(f"while {go}:")
    g.indent += 1
    for v, name in zip(before.args, carried):
        g.bind(v, name)
    cond, *values = g.block(before)
    for target, value, r in zip(forwarded, values, op.results):
        g.reassign(target, value, r.type)
    g.line(f"{go} = bool({cond})")
    g.line(f"if {go}:")
    g.indent += 1
    for v, name in zip(after.args, forwarded):
        g.bind(v, name)
    mark = len(g.lines)
    nexts = g.block(after)
    for target, value, v in zip(carried, nexts, before.args):
        g.reassign(target, value, v.type)
    if len(g.lines) == mark:
        g.line("pass")
    g.indent -= 2
    for r, name in zip(op.results, forwarded):
        g.bind(r, name)
    return None


@emitter("gather")
def _gather(g, op, a):
    # No ray tracer: every ray misses, so the miss region runs (as the reference interpreter).
    values = g.block(op.regions[1].block)
    for r, value in zip(op.results, values):
        g.bind(r, value)
    return None


# ---------------------------------------------------------------------------------- math

for _name in ("sin", "cos", "tan", "exp", "sqrt", "floor", "ceil", "abs"):
    emitter(_name)((lambda n: lambda g, op, a: [f"wp.{n}({a[0]})"])(_name))
for _name, _fn in (("asin", "rsl_asin"), ("acos", "rsl_acos"), ("mod", "rsl_mod"), ("sign", "rsl_sign"),
                   ("round", "rsl_round"), ("step", "rsl_step"), ("smoothstep", "rsl_smoothstep"),
                   ("pow", "wp.pow")):
    emitter(_name)((lambda f: lambda g, op, a: [f"{f}(" + ", ".join(a) + ")"])(_fn))


@emitter("radians")
def _radians(g, op, a):
    return [f"({a[0]} * DEG_TO_RAD)"]


@emitter("degrees")
def _degrees(g, op, a):
    return [f"({a[0]} * RAD_TO_DEG)"]


@emitter("inversesqrt")
def _inversesqrt(g, op, a):
    return [f"(1.0 / wp.sqrt({a[0]}))"]


@emitter("atan")
def _atan(g, op, a):
    return [f"wp.atan({a[0]})" if len(a) == 1 else f"wp.atan2({a[0]}, {a[1]})"]


@emitter("log")
def _log(g, op, a):
    return [f"wp.log({a[0]})" if len(a) == 1 else f"(wp.log({a[0]}) / wp.log({a[1]}))"]


@emitter("min", "max")
def _minmax(g, op, a):
    fn = f"rsl_{op.name}" + ("3" if _is_triple(op.result.type) else "")
    expr = f"{fn}({a[0]}, {a[1]})"
    for more in a[2:]:
        expr = f"{fn}({expr}, {more})"
    return [expr]


@emitter("clamp")
def _clamp(g, op, a):
    fn = "rsl_clamp3" if _is_triple(op.result.type) else "rsl_clamp"
    return [f"{fn}({a[0]}, {a[1]}, {a[2]})"]


@emitter("mix")
def _mix(g, op, a):
    x, y, t = a
    if _is_triple(op.result.type) and _is_triple(op.operands[2].type):
        return [f"(wp.cw_mul({x}, wp.vec3(1.0, 1.0, 1.0) - {t}) + wp.cw_mul({y}, {t}))"]
    return [f"({x} * (1.0 - {t}) + {y} * {t})"]


@emitter("filterstep")
def _filterstep(g, op, a):
    footprint = op.attrs.get("footprint", 0)
    fixed = op.attrs.get("fixed", len(a) - footprint)
    names = list(op.attrs.get("options", []))
    options = dict(zip(names, a[fixed:len(a) - footprint]))
    width = options.get("width", options.get("swidth", "1.0"))
    kind = FILTERS.index("catmull-rom")
    if "filter" in names:
        text = g.const_string(op.operands[fixed + names.index("filter")])
        if text is None:
            raise _unsupported(op, "a filter name computed at run time")
        if text not in FILTERS:
            raise _unsupported(op, f"unknown filter {text!r}")
        kind = FILTERS.index(text)
    if fixed == 3:
        return [f"rsl_filterstep2({a[0]}, {a[1]}, {a[2]}, {width}, {kind})"]
    du, dv = a[len(a) - 2], a[len(a) - 1]
    return [f"rsl_filterstep({a[0]}, {a[1]}, wp.abs({du}) + wp.abs({dv}), {width}, {kind})"]


@emitter("spline")
def _spline(g, op, a):
    basis = ref_splines.DEFAULT_BASIS
    operands, args = list(op.operands), list(a)
    if operands[0].type.kind in (Kind.STRING, Kind.INT):
        basis = g.const_string(operands[0])
        if basis is None:
            raise _unsupported(op, "a basis computed at run time")
        operands, args = operands[1:], args[1:]
    x, values = args[0], args[1:]
    if len(values) == 1 and isinstance(values[0], list):
        values = values[0]
    try:
        matrix, step, div = ref_splines.basis_info(basis)
        nseg = ref_splines.segment_count(basis, len(values))
    except ValueError as error:
        raise _unsupported(op, str(error)) from None
    seg, t = g.fresh("seg"), g.fresh("t")
    g.line(f"{seg}, {t} = spline_segment({x}, {nseg})")
    w = g.fresh("w")
    m = "wp.mat44(" + ", ".join(fmt_float(v) for row in matrix for v in row) + ")"
    g.line(f"{w} = spline_weights({m}, {float(div)}, {t})")
    terms = []
    for k in range(4):
        chain = values[k]
        for s in range(1, nseg):
            chain = f"wp.where({seg} == {s}, {values[s * step + k]}, {chain})"
        q = g.fresh(f"q{k}")
        g.line(f"{q} = {chain}")
        terms.append(f"{w}[{k}] * {q}")
    return [" + ".join(terms)]


# ---------------------------------------------------------------------------------- noise, random

def _noise_call(op, a, prefix: str) -> list:
    point_first = _is_triple(op.operands[0].type)
    if prefix == "pnoise":
        dim = (3 if len(a) == 2 else 4) if point_first else (1 if len(a) == 2 else 2)
    else:
        dim = (2 if point_first else 0) + len(a)
    args = ", ".join(a)
    if prefix == "cellnoise":
        suffix = "_v" if _is_triple(op.result.type) else ""
        return [f"rsl_cellnoise{dim}{suffix}({args})"]
    fn = f"rsl_{prefix}{dim}"
    if _is_triple(op.result.type):
        return ["wp.vec3(" + ", ".join(f"{fn}(perm, {args}, {ch})" for ch in range(3)) + ")"]
    return [f"{fn}(perm, {args}, 0)"]


for _prefix in ("noise", "pnoise", "cellnoise"):
    emitter(_prefix)((lambda p: lambda g, op, a: _noise_call(op, a, p))(_prefix))


@emitter("random")
def _random(g, op, a):
    # The point index is the batch vertex i (the interpreter's arange(n) + index_offset, with
    # index_offset = the grid's first vertex); a uniform random() uses the grid's first vertex.
    site = int(op.attrs.get("site", 0))
    index = "wp.uint32(gs)" if op.result.type.uniform else "wp.uint32(i)"
    fn = "rsl_random_v" if _is_triple(op.result.type) else "rsl_random_f"
    return [f"{fn}({index}, {site}, seed)"]


# ---------------------------------------------------------------------------------- geometry

for _k, _name in enumerate(("xcomp", "ycomp", "zcomp")):
    emitter(_name)((lambda k: lambda g, op, a: [f"{a[0]}[{k}]"])(_k))
for _k, _name in enumerate(("setxcomp", "setycomp", "setzcomp")):
    emitter(_name)((lambda k: lambda g, op, a: [
        "wp.vec3(" + ", ".join(a[1] if j == k else f"{a[0]}[{j}]" for j in range(3)) + ")"])(_k))


@emitter("comp")
def _comp(g, op, a):
    if _kind(op, 0) is Kind.MATRIX:
        return [f"rsl_mcomp({a[0]}, {a[1]}, {a[2]})"]
    return [f"rsl_comp({a[0]}, {a[1]})"]


for _name, _fn in (("length", "rsl_length"), ("normalize", "rsl_normalize"), ("distance", "rsl_distance"),
                   ("ptlined", "rsl_ptlined"), ("reflect", "rsl_reflect"), ("refract", "rsl_refract"),
                   ("determinant", "rsl_determinant"), ("translate", "rsl_translate"),
                   ("scale", "rsl_scale"), ("specularbrdf", "rsl_specularbrdf"),
                   ("transform", "rsl_transform"), ("vtransform", "rsl_vtransform"),
                   ("ntransform", "rsl_ntransform")):
    emitter(_name)((lambda f: lambda g, op, a: [f"{f}(" + ", ".join(a) + ")"])(_fn))


@emitter("faceforward")
def _faceforward(g, op, a):
    nref = a[2] if len(a) == 3 else a[0]
    return [f"rsl_faceforward({a[0]}, {a[1]}, {nref})"]


@emitter("rotate")
def _rotate(g, op, a):
    if _kind(op, 0) is Kind.MATRIX:
        return [f"rsl_rotate_m({a[0]}, {a[1]}, {a[2]})"]
    fn = "rsl_rotate" if _kind(op, 0) is Kind.POINT else "rsl_rotate_vector"
    return [f"{fn}({a[0]}, {a[1]}, {a[2]}, {a[3]})"]


@emitter("fresnel")
def _fresnel(g, op, a):
    i, n, eta = a[0], a[1], a[2]
    kr, kt = g.fresh("Kr"), g.fresh("Kt")
    g.line(f"{kr}, {kt} = rsl_fresnel({i}, {n}, {eta})")
    if len(op.results) == 4:
        return [kr, kt, f"rsl_reflect({i}, {n})", f"rsl_refract({i}, {n}, {eta})"]
    return [kr, kt]


@emitter("depth")
def _depth(g, op, a):
    return [f"rsl_depth({a[0]}, {g.state('state:near')}, {g.state('state:far')})"]


@emitter("ctransform")
def _ctransform(g, op, a):
    names = [g.const_string(v) for v in op.operands[:-1]]
    if None in names:
        raise _unsupported(op, "a color space computed at run time")
    if len(names) == 1:
        names = ["rgb"] + names
    try:
        src, dst = (ref_color.SPACES.index(ref_color.canonical_space(s)) for s in names)
    except ValueError as error:
        raise _unsupported(op, str(error)) from None
    return [f"rsl_ctransform({src}, {dst}, {a[-1]})"]


# ---------------------------------------------------------------------------------- derivatives

def _diff(g, op, index: int, axis: str) -> str:
    """The grid difference (no division) of operand ``index`` along ``axis``."""
    v = op.operands[index]
    sa = g.neighbour_array(v)
    if sa is None:
        return "wp.vec3(0.0)" if _is_triple(v.type) else "float(0.0)"
    if g.plan.options.get("derivatives", "forward") == "centered":
        return _centered_diff(sa.arg, axis)
    suffix = "v" if _is_triple(v.type) else "f"
    if axis == "u":
        return f"diff_u_{suffix}({sa.arg}, i, col, nu)"
    return f"diff_v_{suffix}({sa.arg}, i, row, nu, nv)"


def _centered_diff(array: str, axis: str) -> str:
    """The "centered" grid difference (reference ``shadeop_impl.grid_diff``):
    ``(x[hi] - x[lo]) * w`` with hi = the next vertex along the axis (this one at the far
    edge), lo = the previous one (this one at the near edge), w = 1/2 inside the grid, 1 at an
    edge; both indices stay in the grid, and a grid one vertex wide gives x[i] - x[i] = 0."""
    pos, size, step = ("col", "nu", "1") if axis == "u" else ("row", "nv", "nu")
    hi = f"wp.where({pos} < {size} - 1, {step}, 0)"
    lo = f"wp.where({pos} > 0, {step}, 0)"
    weight = f"wp.where({pos} > 0, wp.where({pos} < {size} - 1, 0.5, 1.0), 1.0)"
    return f"(({array}[i + {hi}] - {array}[i - {lo}]) * {weight})"


def _step_div(op, diff: str, step: str, index: int = 0) -> str:
    return f"step_div_{'v' if _is_triple(op.operands[index].type) else 'f'}({diff}, {step})"


@emitter("Du")
def _du(g, op, a):
    return [_step_div(op, _diff(g, op, 0, "u"), a[1])]


@emitter("Dv")
def _dv(g, op, a):
    return [_step_div(op, _diff(g, op, 0, "v"), a[1])]


@emitter("Deriv")
def _deriv(g, op, a):
    terms = []
    for axis in ("u", "v"):
        dn, dd = _diff(g, op, 0, axis), _diff(g, op, 1, axis)
        if _is_triple(op.operands[1].type):
            terms.append(f"step_div_vv({dn}, {dd})")
        else:
            terms.append(_step_div(op, dn, dd))
    return [f"({terms[0]} + {terms[1]})"]


@emitter("area")
def _area(g, op, a):
    return [f"rsl_length(rsl_cross({_diff(g, op, 0, 'u')}, {_diff(g, op, 0, 'v')}))"]


@emitter("calculatenormal")
def _calculatenormal(g, op, a):
    du = _step_div(op, _diff(g, op, 0, "u"), a[1])
    dv = _step_div(op, _diff(g, op, 0, "v"), a[2])
    return [f"rsl_cross({du}, {dv})"]


# ---------------------------------------------------------------------------------- strings

def _constant_texts(g, op) -> list:
    """Each operand as a Python value for the string built-ins: text for string tokens, the
    constant otherwise; UnsupportedOp when one is computed at run time."""
    values = []
    for v in op.operands:
        if v.type.kind is Kind.INT:
            value = g.const_string(v)
        else:
            value = g.const_value(v)
            value = None if value is None else np.asarray(value, dtype=np.float64)
        if value is None:
            raise _unsupported(op, "strings computed from run-time values")
        values.append(value)
    return values


@emitter("concat")
def _concat(g, op, a):
    return [f"int({g.token(ref_strings.concat(*_constant_texts(g, op)))})"]


@emitter("format")
def _format(g, op, a):
    pattern, *values = _constant_texts(g, op)
    return [f"int({g.token(ref_strings.format(pattern, *values))})"]


@emitter("match")
def _match(g, op, a):
    pattern, subject = _constant_texts(g, op)
    return [f"float({ref_strings.match(pattern, subject)})"]


@emitter("shadername")
def _shadername(g, op, a):
    if a:
        raise _unsupported(op, "the name of another shader")
    return [g.state("state:shadername")]


@emitter("arraylength")
def _arraylength(g, op, a):
    return [f"float({float(op.operands[0].type.length or 0)})"]


# ---------------------------------------------------------------------------------- rays, textures

@emitter("trace", "indirectdiffuse")
def _black(g, op, a):
    return ["wp.vec3(0.0, 0.0, 0.0)"]   # no ray tracer: nothing is hit


@emitter("transmission")
def _unoccluded(g, op, a):
    return ["wp.vec3(1.0, 1.0, 1.0)"]


@emitter("occlusion")
def _occlusion(g, op, a):
    return ["float(0.0)"]


def _flatten(op, a, start: int, stop: int, what: str) -> tuple[str, int]:
    parts = []
    for v, name in zip(op.operands[start:stop], a[start:stop]):
        parts += [f"{name}[{k}]" for k in range(3)] if _is_triple(v.type) else [name]
    if len(parts) > 12:
        raise _unsupported(op, f"more than 12 {what} values")
    return "vec12(" + ", ".join(parts + ["0.0"] * (12 - len(parts))) + ")", len(parts)


@emitter("texture", "environment", "shadow")
def _texture(g, op, a):
    """texturelib.rsl_texture_lookup over the kernel's atlas arrays, the options resolved to
    texture_source.OPTION_SLOTS ("blur" -> sblur/tblur, "width" -> swidth/twidth, defaults)."""
    fixed = op.attrs.get("fixed", len(a))
    names = list(op.attrs.get("options", []))
    footprint = op.attrs.get("footprint", 0)
    has_channel = op.attrs.get("channel", False)
    first = 2 if has_channel else 1
    channel = a[1] if has_channel else "0.0"
    coords, ncoords = _flatten(op, a, first, fixed, "coordinate")
    prints, nprints = _flatten(op, a, len(a) - footprint, len(a), "footprint")
    slots = []
    for index, default in texture_source.option_sources(names):
        if index is None:
            slots.append(fmt_float(default))
            continue
        v, value = op.operands[fixed + index], a[fixed + index]
        if v.type.is_array or v.type.kind in (Kind.MATRIX, Kind.STRING):
            raise _unsupported(op, f"texture option {names[index]!r} of type {v.type}")
        slots.append(f"{value}[0]" if _is_triple(v.type) else f"float({value})")
    options = "vec8(" + ", ".join(slots + ["0.0"] * (8 - len(slots))) + ")"
    call = (f"rsl_texture_lookup({TEXTURE_KINDS[op.name]}, {a[0]}, float({channel}), {coords}, {ncoords}, "
            f"{prints}, {nprints}, {options}, tex_tokens, tex_header, tex_texels)")
    return [call if _is_triple(op.result.type) else f"{call}[0]"]


__all__ = ["EMITTERS", "emitter", "wtype"]
