"""A small embedded language over ``llvmlite.ir`` for writing the float32 shadeop library and
the op emitters as ordinary Python arithmetic.

Values wrap one LLVM SSA value each: :class:`F` (float), :class:`I` (i32, signed operators;
``lshr``/``ult``/``utof`` for the unsigned hash arithmetic), :class:`Bo` (i1), and :class:`V3`
(a triple as three ``F``); a matrix is a Python list of 16 ``F`` (row-major, the reference's
layout) and an RSL array a Python list of its elements.  Operators emit instructions on the
builder on top of the generation stack (:func:`push` / :func:`pop`), so library code reads like
the Warp library it mirrors, with ``if``s written as :func:`where` (both sides are computed;
no op of the library has side effects).  No fast-math flags: every operation is the IEEE
float32 one, in the written order (so results match the other float32 backends).

:func:`irfunc` turns a Python body into one internal LLVM function per module (defined on
first call, called afterwards): big helpers (noise, inverse, colour conversions) are shared
instead of inlined at every use; LLVM's inliner decides.
"""

from __future__ import annotations

import threading

from llvmlite import ir

F32 = ir.FloatType()
I32 = ir.IntType(32)
I64 = ir.IntType(64)
I1 = ir.IntType(1)
PTR = ir.PointerType()
VOID = ir.VoidType()
INF = float("inf")

_tls = threading.local()
INLINE = True   # library functions are always inlined: lets the loop vectoriser see through them


class Ctx:
    """One LLVM module under generation: its functions and declared externals."""

    def __init__(self, name: str):
        self.module = ir.Module(name=name)
        self.funcs: dict[str, ir.Function] = {}
        self.globals: dict[str, ir.GlobalVariable] = {}

    def declare(self, name: str, ret, args) -> ir.Function:
        fn = self.funcs.get(name)
        if fn is None:
            fn = ir.Function(self.module, ir.FunctionType(ret, list(args)), name=name)
            self.funcs[name] = fn
        return fn

    def constant_table(self, name: str, values, etype=I32) -> ir.GlobalVariable:
        """A private constant array (the noise permutation table)."""
        table = self.globals.get(name)
        if table is None:
            atype = ir.ArrayType(etype, len(values))
            table = ir.GlobalVariable(self.module, atype, name=name)
            table.global_constant = True
            table.linkage = "private"
            table.initializer = ir.Constant(atype, [int(v) if etype is I32 else float(v) for v in values])
            self.globals[name] = table
        return table


def push(ctx: Ctx, builder: ir.IRBuilder) -> None:
    if not hasattr(_tls, "stack"):
        _tls.stack = []
    _tls.stack.append((ctx, builder))


def pop() -> None:
    _tls.stack.pop()


def ctx() -> Ctx:
    return _tls.stack[-1][0]


def bld() -> ir.IRBuilder:
    return _tls.stack[-1][1]


# ---------------------------------------------------------------------------------- scalars

def fl(x) -> "F":
    if isinstance(x, F):
        return x
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        return F(ir.Constant(F32, float(x)))
    raise TypeError(f"not a float: {x!r}")


def it(x) -> "I":
    if isinstance(x, I):
        return x
    if isinstance(x, int) and not isinstance(x, bool):
        x = ((x + 2 ** 31) % 2 ** 32) - 2 ** 31
        return I(ir.Constant(I32, x))
    raise TypeError(f"not an int: {x!r}")


def bo(x) -> "Bo":
    if isinstance(x, Bo):
        return x
    if isinstance(x, bool):
        return Bo(ir.Constant(I1, int(x)))
    raise TypeError(f"not a bool: {x!r}")


def _scalar(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


class F:
    __slots__ = ("v",)

    def __init__(self, v):
        self.v = v

    def _bin(self, other, name, swap=False):
        if not (isinstance(other, F) or _scalar(other)):
            return NotImplemented
        a, b = (fl(other), self) if swap else (self, fl(other))
        return F(getattr(bld(), name)(a.v, b.v))

    def __add__(self, o): return self._bin(o, "fadd")
    def __radd__(self, o): return self._bin(o, "fadd", True)
    def __sub__(self, o): return self._bin(o, "fsub")
    def __rsub__(self, o): return self._bin(o, "fsub", True)
    def __mul__(self, o): return self._bin(o, "fmul")
    def __rmul__(self, o): return self._bin(o, "fmul", True)
    def __truediv__(self, o): return self._bin(o, "fdiv")
    def __rtruediv__(self, o): return self._bin(o, "fdiv", True)
    def __neg__(self): return F(bld().fneg(self.v))

    def _cmp(self, other, op):
        if not (isinstance(other, F) or _scalar(other)):
            return NotImplemented
        if op == "!=":
            return Bo(bld().fcmp_unordered("!=", self.v, fl(other).v))
        return Bo(bld().fcmp_ordered(op, self.v, fl(other).v))

    def __lt__(self, o): return self._cmp(o, "<")
    def __le__(self, o): return self._cmp(o, "<=")
    def __gt__(self, o): return self._cmp(o, ">")
    def __ge__(self, o): return self._cmp(o, ">=")
    def __eq__(self, o): return self._cmp(o, "==")
    def __ne__(self, o): return self._cmp(o, "!=")
    __hash__ = object.__hash__

    def toi(self) -> "I":
        """fptosi: only for values known to be in the int32 range."""
        return I(bld().fptosi(self.v, I32))


class I:
    __slots__ = ("v",)

    def __init__(self, v):
        self.v = v

    def _bin(self, other, name, swap=False):
        if not (isinstance(other, I) or (isinstance(other, int) and not isinstance(other, bool))):
            return NotImplemented
        a, b = (it(other), self) if swap else (self, it(other))
        return I(getattr(bld(), name)(a.v, b.v))

    def __add__(self, o): return self._bin(o, "add")
    def __radd__(self, o): return self._bin(o, "add", True)
    def __sub__(self, o): return self._bin(o, "sub")
    def __rsub__(self, o): return self._bin(o, "sub", True)
    def __mul__(self, o): return self._bin(o, "mul")
    def __rmul__(self, o): return self._bin(o, "mul", True)
    def __and__(self, o): return self._bin(o, "and_")
    def __rand__(self, o): return self._bin(o, "and_", True)
    def __or__(self, o): return self._bin(o, "or_")
    def __xor__(self, o): return self._bin(o, "xor")
    def __rxor__(self, o): return self._bin(o, "xor", True)
    def __lshift__(self, o): return self._bin(o, "shl")
    def __rshift__(self, o): return self._bin(o, "ashr")
    def __mod__(self, o): return self._bin(o, "srem")
    def __floordiv__(self, o): return self._bin(o, "sdiv")
    def __neg__(self): return I(bld().neg(self.v))

    def lshr(self, o) -> "I":
        return I(bld().lshr(self.v, it(o).v))

    def _cmp(self, other, op):
        if not (isinstance(other, I) or (isinstance(other, int) and not isinstance(other, bool))):
            return NotImplemented
        return Bo(bld().icmp_signed(op, self.v, it(other).v))

    def __lt__(self, o): return self._cmp(o, "<")
    def __le__(self, o): return self._cmp(o, "<=")
    def __gt__(self, o): return self._cmp(o, ">")
    def __ge__(self, o): return self._cmp(o, ">=")
    def __eq__(self, o): return self._cmp(o, "==")
    def __ne__(self, o): return self._cmp(o, "!=")
    __hash__ = object.__hash__

    def tof(self) -> F:
        return F(bld().sitofp(self.v, F32))

    def utof(self) -> F:
        return F(bld().uitofp(self.v, F32))


class Bo:
    __slots__ = ("v",)

    def __init__(self, v):
        self.v = v

    def __and__(self, o): return Bo(bld().and_(self.v, bo(o).v))
    def __rand__(self, o): return Bo(bld().and_(bo(o).v, self.v))
    def __or__(self, o): return Bo(bld().or_(self.v, bo(o).v))
    def __ror__(self, o): return Bo(bld().or_(bo(o).v, self.v))
    def __invert__(self): return Bo(bld().xor(self.v, ir.Constant(I1, 1)))

    def __eq__(self, o): return Bo(bld().icmp_unsigned("==", self.v, bo(o).v))
    def __ne__(self, o): return Bo(bld().icmp_unsigned("!=", self.v, bo(o).v))
    __hash__ = object.__hash__

    def toi(self) -> I:
        return I(bld().zext(self.v, I32))


class V3:
    """A triple: three F."""
    __slots__ = ("c",)

    def __init__(self, x, y=None, z=None):
        if y is None:
            x = fl(x)
            self.c = (x, x, x)
        else:
            self.c = (fl(x), fl(y), fl(z))

    def __getitem__(self, k):
        return self.c[k]

    def __iter__(self):
        return iter(self.c)

    def _map(self, other, fn):
        if isinstance(other, V3):
            return V3(*(fn(a, b) for a, b in zip(self.c, other.c)))
        if isinstance(other, F) or _scalar(other):
            return V3(*(fn(a, other) for a in self.c))
        return NotImplemented

    def __add__(self, o): return self._map(o, lambda a, b: a + b)
    def __radd__(self, o): return self._map(o, lambda a, b: b + a)
    def __sub__(self, o): return self._map(o, lambda a, b: a - b)
    def __rsub__(self, o): return self._map(o, lambda a, b: b - a)
    def __mul__(self, o): return self._map(o, lambda a, b: a * b)
    def __rmul__(self, o): return self._map(o, lambda a, b: b * a)
    def __truediv__(self, o): return self._map(o, lambda a, b: a / b)
    def __rtruediv__(self, o): return self._map(o, lambda a, b: b / a)
    def __neg__(self): return V3(*(-a for a in self.c))


def v3(x, y, z) -> V3:
    return V3(x, y, z)


def zero_like(x):
    if isinstance(x, F):
        return fl(0.0)
    if isinstance(x, I):
        return it(0)
    if isinstance(x, Bo):
        return bo(False)
    if isinstance(x, V3):
        return V3(0.0)
    return [zero_like(e) for e in x]


def where(c, a, b):
    """select(c, a, b) elementwise; Python numbers take the other side's type."""
    c = bo(c)
    if isinstance(a, V3) or isinstance(b, V3):
        a = a if isinstance(a, V3) else V3(a)
        b = b if isinstance(b, V3) else V3(b)
        return V3(*(where(c, p, q) for p, q in zip(a.c, b.c)))
    if isinstance(a, list):
        return [where(c, p, q) for p, q in zip(a, b)]
    if isinstance(a, I) or isinstance(b, I) or (type(a) is int and type(b) is int):
        a, b = it(a), it(b)
        return I(bld().select(c.v, a.v, b.v))
    if isinstance(a, Bo) or isinstance(b, Bo) or isinstance(a, bool):
        a, b = bo(a), bo(b)
        return Bo(bld().select(c.v, a.v, b.v))
    a, b = fl(a), fl(b)
    return F(bld().select(c.v, a.v, b.v))


# ---------------------------------------------------------------------------------- math functions

def _intrinsic(name: str, *xs: F) -> F:
    fn = ctx().declare(f"llvm.{name}.f32", F32, [F32] * len(xs))
    return F(bld().call(fn, [fl(x).v for x in xs]))


def _libm(name: str, *xs: F) -> F:
    fn = ctx().declare(name, F32, [F32] * len(xs))
    return F(bld().call(fn, [fl(x).v for x in xs]))


def floor(x): return _intrinsic("floor", x)
def ceil(x): return _intrinsic("ceil", x)
def trunc(x): return _intrinsic("trunc", x)
def sqrt(x): return _intrinsic("sqrt", x)
def fabs(x): return _intrinsic("fabs", x)
def sin(x): return _intrinsic("sin", x)
def cos(x): return _intrinsic("cos", x)
def exp(x): return _intrinsic("exp", x)
def log(x): return _intrinsic("log", x)
def pow_(x, y): return _intrinsic("pow", x, y)
def log2(x): return _intrinsic("log2", x)
def tan(x): return _libm("tanf", x)
def asin(x): return _libm("asinf", x)
def acos(x): return _libm("acosf", x)
def atan(x): return _libm("atanf", x)
def atan2(y, x): return _libm("atan2f", y, x)


def isfinite(x: F) -> Bo:
    return fabs(x) < INF


def isnan(x: F) -> Bo:
    x = fl(x)
    return Bo(bld().fcmp_unordered("uno", x.v, x.v))


def fmin(a, b):
    """``a < b ? a : b`` (Warp's wp.min; NaN handling is the callers')."""
    a, b = fl(a), fl(b)
    return where(a < b, a, b)


def fmax(a, b):
    a, b = fl(a), fl(b)
    return where(a > b, a, b)


def imax(a, b):
    a, b = it(a), it(b)
    return where(a > b, a, b)


# ---------------------------------------------------------------------------------- functions

_KINDS = {"f": (F32, 1), "i": (I32, 1), "b": (I1, 1), "v": (F32, 3), "m": (F32, 16), "p": (PTR, 1)}


def _flat(kind: str, x) -> list:
    if kind == "p":
        return [x]
    if kind == "f":
        return [fl(x).v]
    if kind == "i":
        return [it(x).v]
    if kind == "b":
        return [bo(x).v]
    if kind == "v":
        return [fl(c).v for c in x]
    return [fl(c).v for c in x]


def _wrap(kind: str, values: list):
    if kind == "p":
        return values[0]
    if kind == "f":
        return F(values[0])
    if kind == "i":
        return I(values[0])
    if kind == "b":
        return Bo(values[0])
    if kind == "v":
        return V3(*(F(v) for v in values))
    return [F(v) for v in values]


def _types(kinds: str) -> list:
    out = []
    for k in kinds:
        t, n = _KINDS[k]
        out += [t] * n
    return out


def irfunc(args: str, ret: str, inline: bool = True):
    """Decorator: the body becomes one internal LLVM function per module (``args``/``ret``:
    kind letters f, i, b, v (triple), m (matrix), p (pointer); several return letters return
    a tuple).  ``inline``: always inlined (when INLINE), so the loop vectoriser sees through
    it; big, branchy helpers (texture lookups) stay calls."""
    def deco(body):
        name = "rsl." + body.__name__

        def call(*xs):
            c = ctx()
            fn = c.funcs.get(name)
            if fn is None:
                fn = _define(c, name, args, ret, body, inline)
            flat = [v for k, x in zip(args, xs) for v in _flat(k, x)]
            r = bld().call(fn, flat)
            if len(ret) == 1 and ret not in "vm":
                return _wrap(ret, [r])
            values = [bld().extract_value(r, k) for k in range(len(_types(ret)))]
            out, pos = [], 0
            for k in ret:
                n = _KINDS[k][1]
                out.append(_wrap(k, values[pos:pos + n]))
                pos += n
            return out[0] if len(ret) == 1 else tuple(out)

        call.__name__ = body.__name__
        call.__doc__ = body.__doc__
        return call
    return deco


def _define(c: Ctx, name: str, args: str, ret: str, body, inline: bool = True) -> ir.Function:
    rtypes = _types(ret)
    scalar = len(ret) == 1 and ret not in "vm"
    rtype = rtypes[0] if scalar else ir.LiteralStructType(rtypes)
    fn = ir.Function(c.module, ir.FunctionType(rtype, _types(args)), name=name)
    fn.linkage = "internal"
    fn.attributes.add("nounwind")
    if INLINE and inline:
        fn.attributes.add("alwaysinline")
    c.funcs[name] = fn
    builder = ir.IRBuilder(fn.append_basic_block("entry"))
    push(c, builder)
    try:
        params, pos = [], 0
        for k in args:
            n = _KINDS[k][1]
            params.append(_wrap(k, list(fn.args[pos:pos + n])))
            pos += n
        result = body(*params)
        if scalar:
            builder.ret(_flat(ret, result)[0])
        else:
            results = (result,) if len(ret) == 1 else result
            flat = [v for k, x in zip(ret, results) for v in _flat(k, x)]
            agg = ir.Constant(rtype, ir.Undefined)
            for k, v in enumerate(flat):
                agg = builder.insert_value(agg, v, k)
            builder.ret(agg)
    finally:
        pop()
    return fn


# ---------------------------------------------------------------------------------- control flow, memory

def load(ptr, index: I, etype):
    """``ptr[index]`` of element type ``etype`` (F32 or I32), wrapped."""
    b = bld()
    value = b.load(b.gep(ptr, [it(index).v], inbounds=True, source_etype=etype), typ=etype)
    return F(value) if etype is F32 else I(value)


def leaves(x) -> list:
    """The LLVM values of a wrapped value (triples, matrices and arrays flattened)."""
    if isinstance(x, (F, I, Bo)):
        return [x.v]
    if isinstance(x, V3):
        return [c.v for c in x.c]
    return [v for e in x for v in leaves(e)]


def rebuild(template, values: list):
    """A value shaped like ``template`` from the flat list ``values`` (consumed)."""
    if isinstance(template, (F, I, Bo)):
        return type(template)(values.pop(0))
    if isinstance(template, V3):
        return V3(*(F(values.pop(0)) for _ in range(3)))
    return [rebuild(e, values) for e in template]


def cond(c, then_fn, else_fn):
    """A real branch (for code that must not run, e.g. out-of-bounds loads): both functions
    return values of the same shape, merged by phis."""
    b = bld()
    fn = b.function
    then_bb, else_bb, join = fn.append_basic_block("c.then"), fn.append_basic_block("c.else"), fn.append_basic_block("c.end")
    b.cbranch(bo(c).v, then_bb, else_bb)
    arms = []
    for bb, body in ((then_bb, then_fn), (else_bb, else_fn)):
        b.position_at_end(bb)
        value = body()
        arms.append((leaves(value), b.block, value))
        b.branch(join)
    b.position_at_end(join)
    phis = []
    for k, first in enumerate(arms[0][0]):
        phi = b.phi(first.type)
        for flat, block, _ in arms:
            phi.add_incoming(flat[k], block)
        phis.append(phi)
    return rebuild(arms[0][2], phis)


def loop(count, state, body):
    """``for k in range(count): state = body(k, state)``; returns the final state."""
    b = bld()
    fn = b.function
    entry = b.block
    head, work, done = fn.append_basic_block("l.head"), fn.append_basic_block("l.body"), fn.append_basic_block("l.end")
    b.branch(head)
    b.position_at_end(head)
    k = b.phi(I32)
    k.add_incoming(ir.Constant(I32, 0), entry)
    flat = leaves(state)
    phis = [b.phi(v.type) for v in flat]
    for phi, v in zip(phis, flat):
        phi.add_incoming(v, entry)
    b.cbranch(b.icmp_signed("<", k, it(count).v), work, done)
    b.position_at_end(work)
    current = rebuild(state, list(phis))
    nxt = body(I(k), current)
    end = b.block
    k.add_incoming(b.add(k, ir.Constant(I32, 1)), end)
    for phi, v in zip(phis, leaves(nxt)):
        phi.add_incoming(v, end)
    b.branch(head)
    b.position_at_end(done)
    return rebuild(state, list(phis))
