"""One LLVM emitter per SSA op: ``EMITTERS[op.name](gen, op, args)``.

``args`` are the operands' values (:mod:`.values` wrappers; a list for arrays and matrices).
An emitter returns the op's results (a list, one per result) or None when it bound them itself
(control flow).  An op without an emitter is an :class:`~rslc.backends.base.UnsupportedOp`
naming the op and "llvm" (raised by the generator); an emitter raises one for forms it cannot
run (strings computed at run time).  Semantics, overloads and attributes are the reference
interpreter's, as in the Warp emitters (:mod:`rslc.backends.warp.emit`) these mirror.
"""

from __future__ import annotations

import numpy as np

from ...ssa.types import Kind
from ..base import UnsupportedOp
from ..reference import color as ref_color
from ..reference import splines as ref_splines
from ..reference import strings as ref_strings
from . import library as L
from . import noiselib as N
from . import values as X
from .codegen import BACKEND
from .values import F, I, V3, fl, it, leaves, rebuild, where

EMITTERS: dict = {}


def emitter(*names):
    def register(fn):
        for name in names:
            if name in EMITTERS:
                raise ValueError(f"two LLVM emitters for op {name}")
            EMITTERS[name] = fn
        return fn
    return register


def _unsupported(op, what: str) -> UnsupportedOp:
    return UnsupportedOp(BACKEND, f"{op.name} ({what})", f"{op.loc}: " if op.loc is not None else "")


def _triple(t) -> bool:
    return t.is_triple


def constant(value, t):
    if t.is_array:
        return [constant(v, t.element()) for v in value]
    k = t.kind
    if k is Kind.FLOAT:
        return fl(float(value))
    if k in (Kind.INT, Kind.STRING):
        return it(int(value))
    if k is Kind.BOOL:
        return X.bo(bool(value))
    if k is Kind.MATRIX:
        return [fl(float(v)) for v in value]
    values = value if isinstance(value, (tuple, list)) else (value,) * 3
    return V3(*(float(v) for v in values))


# ---------------------------------------------------------------------------------- core ops

@emitter("const")
def _const(g, op, a):
    if op.result.type.kind is Kind.STRING:
        raise _unsupported(op, "string constant before the string-token pass")
    return [constant(op.attrs["value"], op.result.type)]


def _elementwise(fn):
    def apply(x, y):
        if isinstance(x, list) and isinstance(y, list):
            return [fn(p, q) for p, q in zip(x, y)]
        if isinstance(x, list):
            return [fn(p, y) for p in x]
        if isinstance(y, list):
            return [fn(x, q) for q in y]
        return fn(x, y)
    return apply


_add = _elementwise(lambda x, y: x + y)
_sub = _elementwise(lambda x, y: x - y)


@emitter("add")
def _add_op(g, op, a):
    return [_add(a[0], a[1])]


@emitter("sub")
def _sub_op(g, op, a):
    return [_sub(a[0], a[1])]


@emitter("mul")
def _mul(g, op, a):
    if op.result.type.kind is Kind.MATRIX:
        if isinstance(a[0], list) and isinstance(a[1], list):
            return [L.rsl_mmul(a[0], a[1])]
        return [_elementwise(lambda x, y: x * y)(a[0], a[1])]
    return [a[0] * a[1]]


@emitter("div")
def _div(g, op, a):
    if op.result.type.kind is Kind.MATRIX:
        if isinstance(a[0], list) and isinstance(a[1], list):
            return [L.rsl_mmul(a[0], L.rsl_inverse(a[1]))]
        return [_elementwise(lambda x, y: x / y)(a[0], a[1])]
    x, y = a
    if isinstance(x, I) and isinstance(y, I):   # integer division; x / 0 is 0, never a trap
        return [where(y == 0, 0, x // where(y == 0, 1, y))]
    return [x / y]


@emitter("neg")
def _neg(g, op, a):
    return [[-x for x in a[0]] if isinstance(a[0], list) else -a[0]]


@emitter("dot")
def _dot(g, op, a):
    return [L.rsl_dot(a[0], a[1])]


@emitter("cross")
def _cross(g, op, a):
    return [L.rsl_cross(a[0], a[1])]


_RELATIONS = {"lt": lambda x, y: x < y, "le": lambda x, y: x <= y, "gt": lambda x, y: x > y,
              "ge": lambda x, y: x >= y}
for _name, _rel in _RELATIONS.items():
    emitter(_name)((lambda r: lambda g, op, a: [r(a[0], a[1])])(_rel))


@emitter("eq", "ne")
def _equality(g, op, a):
    t = op.operands[0].type
    same = op.name == "eq"
    if t.is_array:
        raise _unsupported(op, "comparison of arrays")
    if t.kind is Kind.MATRIX:
        r = L.rsl_meq(a[0], a[1])
        return [r if same else ~r]
    if _triple(t):
        if same:
            return [(a[0][0] == a[1][0]) & (a[0][1] == a[1][1]) & (a[0][2] == a[1][2])]
        return [(a[0][0] != a[1][0]) | (a[0][1] != a[1][1]) | (a[0][2] != a[1][2])]
    return [a[0] == a[1] if same else a[0] != a[1]]


@emitter("and")
def _and(g, op, a):
    return [a[0] & a[1]]


@emitter("or")
def _or(g, op, a):
    return [a[0] | a[1]]


@emitter("not")
def _not(g, op, a):
    return [~a[0]]


@emitter("select")
def _select(g, op, a):
    return [where(a[0], a[1], a[2])]


@emitter("ftob")
def _ftob(g, op, a):
    return [a[0] != 0.0]


@emitter("splat")
def _splat(g, op, a):
    return [V3(a[0])]


@emitter("tomatrix")
def _tomatrix(g, op, a):
    return [L.identity_scaled(a[0])]


@emitter("retype")
def _retype(g, op, a):
    return [a[0]]


@emitter("triple")
def _triple_op(g, op, a):
    return [V3(a[0], a[1], a[2])]


@emitter("matrix16")
def _matrix16(g, op, a):
    return [list(a)]


@emitter("getcomp")
def _getcomp(g, op, a):
    return [L.rsl_vget(a[0], a[1])]


@emitter("setcomp")
def _setcomp(g, op, a):
    return [L.rsl_vset(a[0], a[1], a[2])]


@emitter("mgetcomp")
def _mgetcomp(g, op, a):
    return [L.rsl_mget(a[0], a[1], a[2])]


@emitter("msetcomp")
def _msetcomp(g, op, a):
    m, row, col, x = a
    k = X.floor(row) * 4.0 + X.floor(col)
    return [[where(k == float(j), x, m[j]) for j in range(16)]]


@emitter("array")
def _array(g, op, a):
    return [list(a)]


@emitter("aget")
def _aget(g, op, a):
    items, index = a
    k = L.wp_clamp(X.floor(index), 0.0, float(len(items) - 1))
    return [L.pick(items, k)]


@emitter("aset")
def _aset(g, op, a):
    items, index, x = a
    k = X.floor(index)
    return [[where(k == float(j), x, item) for j, item in enumerate(items)]]


@emitter("space")
def _space(g, op, a):
    name = g.plan.space_slots[id(op)]
    return [g.load_slot("in", g.module.slot(("in", name)), g.urow)]


@emitter("printf")
def _printf(g, op, a):
    return None


# ---------------------------------------------------------------------------------- control flow

def _phis(b, templates, incoming):
    """Phis shaped like ``templates`` with the (values, block) pairs of ``incoming``."""
    flat = [leaves(v) for v, _ in incoming]
    phis = []
    for k, first in enumerate(flat[0]):
        phi = b.phi(first.type)
        for values, (_, block) in zip(flat, incoming):
            phi.add_incoming(values[k], block)
        phis.append(phi)
    return rebuild(templates, list(phis))


@emitter("if")
def _if(g, op, a):
    b = X.bld()
    then_bb = g.fn.append_basic_block("then")
    else_bb = g.fn.append_basic_block("else")
    join = g.fn.append_basic_block("endif")
    b.cbranch(a[0].v, then_bb, else_bb)
    arms = []
    for region, bb in zip(op.regions, (then_bb, else_bb)):
        b.position_at_end(bb)
        values = g.block(region.block)
        arms.append((values, b.block))
        b.branch(join)
    b.position_at_end(join)
    for k, r in enumerate(op.results):
        g.bind(r, _phis(b, arms[0][0][k], [(values[k], block) for values, block in arms]))
    return None


@emitter("while")
def _while(g, op, a):
    before, after = op.regions[0].block, op.regions[1].block
    b = X.bld()
    pre = b.block
    head = g.fn.append_basic_block("while")
    body = g.fn.append_basic_block("while.body")
    done = g.fn.append_basic_block("while.end")
    b.branch(head)
    b.position_at_end(head)
    phis = []
    for arg, init in zip(before.args, a):
        flat = leaves(init)
        nodes = [b.phi(v.type) for v in flat]
        for node, v in zip(nodes, flat):
            node.add_incoming(v, pre)
        phis.append(nodes)
        g.bind(arg, rebuild(init, list(nodes)))
    cond, *forwarded = g.block(before)
    b.cbranch(cond.v, body, done)
    b.position_at_end(body)
    for arg, value in zip(after.args, forwarded):
        g.bind(arg, value)
    nexts = g.block(after)
    end = b.block
    for nodes, value in zip(phis, nexts):
        for node, v in zip(nodes, leaves(value)):
            node.add_incoming(v, end)
    b.branch(head)
    b.position_at_end(done)
    for r, value in zip(op.results, forwarded):
        g.bind(r, value)
    return None


@emitter("gather")
def _gather(g, op, a):
    values = g.block(op.regions[1].block)   # no ray tracer: the miss region runs
    for r, value in zip(op.results, values):
        g.bind(r, value)
    return None


# ---------------------------------------------------------------------------------- math

def _unary(fn):
    def apply(g, op, a):
        x = a[0]
        return [V3(*(fn(c) for c in x)) if isinstance(x, V3) else fn(x)]
    return apply


def _fabs_any(x):
    if isinstance(x, I):
        return where(x < 0, -x, x)
    return X.fabs(x)


for _name, _fn in (("sin", X.sin), ("cos", X.cos), ("tan", X.tan), ("exp", X.exp), ("sqrt", X.sqrt),
                   ("floor", X.floor), ("ceil", X.ceil), ("abs", _fabs_any), ("asin", L.rsl_asin),
                   ("acos", L.rsl_acos), ("sign", L.rsl_sign), ("round", L.rsl_round),
                   ("radians", lambda x: x * float(np.float32(L.ref_math.DEG_TO_RAD))),
                   ("degrees", lambda x: x * float(np.float32(L.ref_math.RAD_TO_DEG))),
                   ("inversesqrt", lambda x: 1.0 / X.sqrt(x))):
    emitter(_name)(_unary(_fn))


def _binary(fn):
    def apply(g, op, a):
        x, y = a[0], a[1]
        if isinstance(x, V3) or isinstance(y, V3):
            x = x if isinstance(x, V3) else V3(x)
            y = y if isinstance(y, V3) else V3(y)
            return [V3(*(fn(p, q) for p, q in zip(x, y)))]
        return [fn(x, y)]
    return apply


emitter("mod")(_binary(L.rsl_mod))
emitter("step")(_binary(L.rsl_step))
emitter("pow")(_binary(X.pow_))


@emitter("smoothstep")
def _smoothstep(g, op, a):
    return [L.rsl_smoothstep(a[0], a[1], a[2])]


@emitter("atan")
def _atan(g, op, a):
    return [X.atan(a[0]) if len(a) == 1 else X.atan2(a[0], a[1])]


@emitter("log")
def _log(g, op, a):
    return [X.log(a[0]) if len(a) == 1 else X.log(a[0]) / X.log(a[1])]


@emitter("min", "max")
def _minmax(g, op, a):
    if _triple(op.result.type):
        fn = L.rsl_min3 if op.name == "min" else L.rsl_max3
        args = [x if isinstance(x, V3) else V3(x) for x in a]
    else:
        fn = L.rsl_min if op.name == "min" else L.rsl_max
        args = a
    out = fn(args[0], args[1])
    for more in args[2:]:
        out = fn(out, more)
    return [out]


@emitter("clamp")
def _clamp(g, op, a):
    if _triple(op.result.type):
        return [L.rsl_clamp3(*(x if isinstance(x, V3) else V3(x) for x in a))]
    return [L.rsl_clamp(a[0], a[1], a[2])]


@emitter("mix")
def _mix(g, op, a):
    x, y, t = a
    if _triple(op.result.type) and _triple(op.operands[2].type):
        return [x * (V3(1.0) - t) + y * t]
    return [x * (1.0 - t) + y * t]


@emitter("filterstep")
def _filterstep(g, op, a):
    footprint = op.attrs.get("footprint", 0)
    fixed = op.attrs.get("fixed", len(a) - footprint)
    names = list(op.attrs.get("options", []))
    options = dict(zip(names, a[fixed:len(a) - footprint]))
    width = options.get("width", options.get("swidth", fl(1.0)))
    kind = L.FILTERS.index("catmull-rom")
    if "filter" in names:
        text = g.const_string(op.operands[fixed + names.index("filter")])
        if text is None:
            raise _unsupported(op, "a filter name computed at run time")
        if text not in L.FILTERS:
            raise _unsupported(op, f"unknown filter {text!r}")
        kind = L.FILTERS.index(text)
    if fixed == 3:
        return [L.rsl_filterstep2(a[0], a[1], a[2], width, kind)]
    du, dv = a[len(a) - 2], a[len(a) - 1]
    return [L.rsl_filterstep(a[0], a[1], X.fabs(du) + X.fabs(dv), width, kind)]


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
    seg, t = L.spline_segment(x, nseg)
    w = L.spline_weights(matrix, float(div), t)
    total = None
    for k in range(4):
        q = values[k]
        for s in range(1, nseg):
            q = where(seg == float(s), values[s * step + k], q)
        term = w[k] * q if not isinstance(q, V3) else q * w[k]
        total = term if total is None else total + term
    return [total]


# ---------------------------------------------------------------------------------- noise, random

def _noise(g, op, a):
    prefix = op.name
    point_first = _triple(op.operands[0].type)
    triple = _triple(op.result.type)
    if prefix == "cellnoise":
        return [N.cellnoise(a, triple)]
    channels = range(3) if triple else range(1)
    if prefix == "pnoise":
        dim = (3 if len(a) == 2 else 4) if point_first else (1 if len(a) == 2 else 2)
        values = [N.pnoise(a, dim, ch) for ch in channels]
    else:
        values = [N.noise(a, ch) for ch in channels]
    return [V3(*values) if triple else values[0]]


for _prefix in ("noise", "pnoise", "cellnoise"):
    emitter(_prefix)(_noise)


@emitter("random")
def _random(g, op, a):
    site = int(op.attrs.get("site", 0))
    index = g.vertex["gs"] if op.result.type.uniform else g.vertex["i"]
    return [N.random(index, site, g.seed, _triple(op.result.type))]


# ---------------------------------------------------------------------------------- geometry

for _k, _name in enumerate(("xcomp", "ycomp", "zcomp")):
    emitter(_name)((lambda k: lambda g, op, a: [a[0][k]])(_k))
for _k, _name in enumerate(("setxcomp", "setycomp", "setzcomp")):
    emitter(_name)((lambda k: lambda g, op, a: [V3(*(a[1] if j == k else a[0][j] for j in range(3)))])(_k))


@emitter("comp")
def _comp(g, op, a):
    if op.operands[0].type.kind is Kind.MATRIX:
        return [L.rsl_mcomp(a[0], a[1], a[2])]
    return [L.rsl_comp(a[0], a[1])]


for _name, _fn in (("length", L.rsl_length), ("normalize", L.rsl_normalize), ("distance", L.rsl_distance),
                   ("ptlined", L.rsl_ptlined), ("reflect", L.rsl_reflect), ("refract", L.rsl_refract),
                   ("determinant", L.rsl_determinant), ("translate", L.rsl_translate),
                   ("scale", L.rsl_scale), ("specularbrdf", L.rsl_specularbrdf),
                   ("transform", L.rsl_transform), ("vtransform", L.rsl_vtransform),
                   ("ntransform", L.rsl_ntransform)):
    emitter(_name)((lambda f: lambda g, op, a: [f(*a)])(_fn))


@emitter("faceforward")
def _faceforward(g, op, a):
    return [L.rsl_faceforward(a[0], a[1], a[2] if len(a) == 3 else a[0])]


@emitter("rotate")
def _rotate(g, op, a):
    if op.operands[0].type.kind is Kind.MATRIX:
        return [L.rsl_rotate_m(a[0], a[1], a[2])]
    fn = L.rsl_rotate if op.operands[0].type.kind is Kind.POINT else L.rsl_rotate_vector
    return [fn(a[0], a[1], a[2], a[3])]


@emitter("fresnel")
def _fresnel(g, op, a):
    i, n, eta = a[0], a[1], a[2]
    kr, kt = L.rsl_fresnel(i, n, eta)
    if len(op.results) == 4:
        return [kr, kt, L.rsl_reflect(i, n), L.rsl_refract(i, n, eta)]
    return [kr, kt]


@emitter("depth")
def _depth(g, op, a):
    return [L.rsl_depth(a[0], g.state("state:near"), g.state("state:far"))]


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
    return [L.rsl_ctransform(src, dst, a[-1])]


# ---------------------------------------------------------------------------------- derivatives

def _at(ptr, width: int, index: I, triple: bool):
    b = X.bld()
    def one(k):
        at = index * width + k
        return F(b.load(b.gep(ptr, [at.v], inbounds=True, source_etype=X.F32), typ=X.F32))
    return V3(one(0), one(1), one(2)) if triple else one(0)


def _diff(g, op, index: int, axis: str):
    """The grid difference (no division) of operand ``index`` along ``axis``, in the plan's
    scheme (the Warp backend's ``diff_u_*``/``diff_v_*`` and centered differences)."""
    v = op.operands[index]
    triple = _triple(v.type)
    found = g.neighbour(v)
    zero = V3(0.0) if triple else fl(0.0)
    if found is None:
        return zero
    ptr, width = found
    vx = g.vertex
    i = vx["i"]
    pos, size, step = (vx["col"], vx["nu"], it(1)) if axis == "u" else (vx["row"], vx["nv"], vx["nu"])
    if g.plan.options.get("derivatives", "forward") == "centered":
        hi = i + where(pos < size - 1, step, 0)
        lo = i - where(pos > 0, step, 0)
        weight = where(pos > 0, where(pos < size - 1, 0.5, 1.0), 1.0)
        return (_at(ptr, width, hi, triple) - _at(ptr, width, lo, triple)) * weight
    inside = pos < size - 1
    small = size < 2
    hi = where(small, i, where(inside, i + step, i))
    lo = where(small, i, where(inside, i, i - step))
    d = _at(ptr, width, hi, triple) - _at(ptr, width, lo, triple)
    return where(small, zero, d)


def _step_div(d, step):
    if isinstance(d, V3) and isinstance(step, V3):
        return V3(*(_step_div(p, q) for p, q in zip(d, step)))
    return where(step != 0.0, d / step, V3(0.0) if isinstance(d, V3) else 0.0)


@emitter("Du")
def _du(g, op, a):
    return [_step_div(_diff(g, op, 0, "u"), a[1])]


@emitter("Dv")
def _dv(g, op, a):
    return [_step_div(_diff(g, op, 0, "v"), a[1])]


@emitter("Deriv")
def _deriv(g, op, a):
    terms = [_step_div(_diff(g, op, 0, axis), _diff(g, op, 1, axis)) for axis in ("u", "v")]
    return [terms[0] + terms[1]]


@emitter("area")
def _area(g, op, a):
    return [L.rsl_length(L.rsl_cross(_diff(g, op, 0, "u"), _diff(g, op, 0, "v")))]


@emitter("calculatenormal")
def _calculatenormal(g, op, a):
    return [L.rsl_cross(_step_div(_diff(g, op, 0, "u"), a[1]), _step_div(_diff(g, op, 0, "v"), a[2]))]


# ---------------------------------------------------------------------------------- strings

def _constant_texts(g, op) -> list:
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
    return [it(g.token(ref_strings.concat(*_constant_texts(g, op))))]


@emitter("format")
def _format(g, op, a):
    pattern, *values = _constant_texts(g, op)
    return [it(g.token(ref_strings.format(pattern, *values)))]


@emitter("match")
def _match(g, op, a):
    pattern, subject = _constant_texts(g, op)
    return [fl(float(ref_strings.match(pattern, subject)))]


@emitter("shadername")
def _shadername(g, op, a):
    if a:
        raise _unsupported(op, "the name of another shader")
    return [g.state("state:shadername")]


@emitter("arraylength")
def _arraylength(g, op, a):
    return [fl(float(op.operands[0].type.length or 0))]


# ---------------------------------------------------------------------------------- rays, textures

@emitter("trace", "indirectdiffuse")
def _black(g, op, a):
    return [V3(0.0)]


@emitter("transmission")
def _unoccluded(g, op, a):
    return [V3(1.0)]


@emitter("occlusion")
def _occlusion(g, op, a):
    return [fl(0.0)]


@emitter("texture", "environment", "shadow")
def _texture(g, op, a):
    """texturelib.lookup over the stage's atlas arguments (options resolved to OPTION_SLOTS)."""
    from .texturelib import lookup
    return [lookup(g, op, a)]


__all__ = ["EMITTERS", "emitter", "constant"]
