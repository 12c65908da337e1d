"""Uniform loops hoisted out of the vertex loop, so that LLVM's loop vectoriser sees vertex
loops without inner loops.

A top-level ``while`` of a stage whose condition is uniform (an fBm octave loop, a light
loop) runs the same number of iterations on every vertex of a grid.  Left inside the vertex
loop it is an inner loop, and LLVM vectorises innermost loops only.  So a stage is cut into
*pieces*: plain runs of ops, each emitted as its own vertex loop, and hoisted loops, each a
grid-level loop around two vertex loops::

    for each grid:
        for each vertex: plain ops; store the loop's initial values in its carried slots C
        loop:
            for each vertex: "before" region (loads C) -> store cond, forwarded values F
            if not cond (read at the grid's first vertex): break
            for each vertex: "after" region (loads F) -> store the next values in C
        for each vertex: plain ops (the loop's results read from F) ...

Values crossing pieces live in a per-vertex *scratch* buffer (``meta["scratch"]`` floats per
vertex, ``i * scratch + offset``; int and bool values stored as i32 bit patterns), which
``device.run`` allocates per batch: grids of one batch touch disjoint vertices, so chunks on
different threads never share scratch.  The stride is the largest of any stage's, the same
for every stage (one chunk may be at stage 1 while another is at stage 2).  Each vertex computes exactly what the per-vertex loop
computed, in the same order, so results are bit for bit the same as without hoisting.
:class:`Pieces` is the analysis (which values cross, their slots); the emission is
:meth:`Pieces.emit`.
"""

from __future__ import annotations

from llvmlite import ir

from ...ssa.ir import Op, Value
from ...ssa.types import Kind
from . import values as X
from .values import F32, I32, Bo, F, I, V3

HOIST_UNIFORM_LOOPS = True


def _count(t) -> int:
    return t.width * (t.length or 1)


def hoistable(op: Op, needed: set[int]) -> bool:
    return (HOIST_UNIFORM_LOOPS and op.name == "while" and id(op) in needed
            and op.regions[0].block.terminator.operands[0].type.uniform)


class Pieces:
    """The pieces of one stage and the scratch slots of the values that cross them."""

    def __init__(self, stage_ops: list[Op], needed: set[int], final_uses: list[Value]):
        self.pieces: list = [[]]          # alternating: list of ops (plain), Op (hoisted while)
        for op in stage_ops:
            if hoistable(op, needed):
                self.pieces += [op, []]
            else:
                self.pieces[-1].append(op)
        self.width = 0
        self.slots: dict[Value, int] = {}   # value -> scratch offset (per vertex)
        self.cond: dict[int, int] = {}      # id(while) -> offset of its condition
        if len(self.pieces) == 1:
            return
        defs: dict[Value, object] = {}
        uses: dict[Value, set] = {}

        def use(v, key):
            uses.setdefault(v, set()).add(key)

        for p, piece in enumerate(self.pieces):
            if isinstance(piece, list):
                for op in piece:
                    for r in op.results:
                        defs[r] = p
                    for nested in op.walk():
                        for v in nested.operands:
                            use(v, p)
                continue
            before, after = piece.regions[0].block, piece.regions[1].block
            for v in piece.operands:
                use(v, p - 1)                           # stored into C by the piece before
            for key, block in (((p, "A"), before), ((p, "B"), after)):
                for op in block.ops:
                    for r in op.results:
                        defs[r] = key
                    for nested in op.walk():
                        for v in nested.operands:
                            use(v, key)
            for arg in before.args:                     # carried: C slots
                self._slot(arg)
            for arg, r in zip(after.args, piece.results):   # forwarded: F slots (results alias them)
                self.slots[r] = self._slot(arg)
            self.cond[id(piece)] = self._offset(1)
        for v in final_uses:
            use(v, len(self.pieces) - 1)
        for v, key in defs.items():
            d = v.defining_op
            if d is not None and d.name == "const":
                continue                                # remade where it is used
            if any(u != key for u in uses.get(v, ())):
                self._slot(v)

    def _offset(self, n: int) -> int:
        at = self.width
        self.width += n
        return at

    def _slot(self, v: Value) -> int:
        if v not in self.slots:
            self.slots[v] = self._offset(_count(v.type))
        return self.slots[v]

    # -- scratch access
    def _address(self, gen, offset: int, k: int, t):
        ptr = gen.layout["scratch"]
        at = gen.vertex["i"] * gen.module.scratch + (offset + k)   # one stride for every stage
        return X.bld().gep(ptr, [at.v], inbounds=True, source_etype=t)

    def store(self, gen, v: Value, value, offset: int | None = None) -> None:
        offset = self.slots[v] if offset is None else offset
        b = X.bld()
        for k, s in enumerate(X.leaves(value)):
            if s.type == ir.IntType(1):
                s = b.zext(s, I32)
            b.store(s, self._address(gen, offset, k, s.type))

    def store_all(self, gen, targets, values) -> None:
        """Store ``values`` into the slots of ``targets``, every value read before any store
        (a value may be read from a slot that is also a target: carried values swapped)."""
        read = [gen.val(v) for v in values]
        for target, value in zip(targets, read):
            self.store(gen, target, value)

    def load(self, gen, v: Value):
        offset = self.slots[v]
        b = X.bld()

        def one(k, t):
            return b.load(self._address(gen, offset, k, t), typ=t)
        return _shaped(v.type, one)

    # -- emission
    def emit(self, gen, grid_args, plain_body) -> None:
        """Per grid: every piece in order (``plain_body(ops, first, last)`` emits a plain
        piece's vertex body)."""
        g, gs, nu, nv = grid_args
        for p, piece in enumerate(self.pieces):
            if isinstance(piece, list):
                nxt = self.pieces[p + 1] if p + 1 < len(self.pieces) else None
                last = p == len(self.pieces) - 1

                def body(row, col, piece=piece, nxt=nxt, last=last):
                    gen.enter(g, gs, nu, nv, row, col)
                    plain_body(piece, self, last)
                    if nxt is not None:
                        self.store_all(gen, nxt.regions[0].block.args, nxt.operands)
                self.vertex_loop(gen, nu, nv, body)
            else:
                self.loop(gen, piece, g, gs, nu, nv)

    def vertex_loop(self, gen, nu, nv, body) -> None:
        gen.counted(nv, "row", lambda row: gen.counted(nu, "col", lambda col: body(row, col)))

    def ops(self, gen, ops) -> None:
        """Emit ops, storing the crossing values they make."""
        for op in ops:
            gen.op(op)
            for r in op.results:
                if r in self.slots and r in gen.names:
                    self.store(gen, r, gen.names[r])

    def loop(self, gen, w: Op, g, gs, nu, nv) -> None:
        before, after = w.regions[0].block, w.regions[1].block
        b = X.bld()
        fn = gen.fn
        head, body, done = fn.append_basic_block("uloop"), fn.append_basic_block("uloop.body"), \
            fn.append_basic_block("uloop.end")
        b.branch(head)
        b.position_at_end(head)

        def first(row, col):
            gen.enter(g, gs, nu, nv, row, col)
            self.ops(gen, before.ops[:-1])
            cond, *forwarded = before.terminator.operands
            self.store_all(gen, after.args, forwarded)
            self.store(gen, None, gen.val(cond), self.cond[id(w)])
        self.vertex_loop(gen, nu, nv, first)
        gen.vertex = dict(gen.vertex, i=gs)
        flag = X.bld().load(self._address(gen, self.cond[id(w)], 0, I32), typ=I32)
        b.cbranch(b.icmp_signed("!=", flag, ir.Constant(I32, 0)), body, done)
        b.position_at_end(body)

        def second(row, col):
            gen.enter(g, gs, nu, nv, row, col)
            self.ops(gen, after.ops[:-1])
            self.store_all(gen, before.args, after.terminator.operands)
        self.vertex_loop(gen, nu, nv, second)
        b.branch(head)
        b.position_at_end(done)


def _shaped(t, one):
    """A value of type ``t`` from ``one(k, ir type)`` of its k-th stored scalar."""
    def element(base: int, e):
        if e.kind is Kind.FLOAT:
            return F(one(base, F32))
        if e.kind in (Kind.INT, Kind.STRING):
            return I(one(base, I32))
        if e.kind is Kind.BOOL:
            return Bo(X.bld().icmp_signed("!=", one(base, I32), ir.Constant(I32, 0)))
        if e.kind is Kind.MATRIX:
            return [F(one(base + k, F32)) for k in range(16)]
        return V3(*(F(one(base + k, F32)) for k in range(3)))
    if t.length is None:
        return element(0, t)
    e = t.element()
    return [element(j * e.width, e) for j in range(t.length)]
