"""LLVM IR generation for a :class:`~rslc.backends.plan.KernelPlan`: one function per stage,
each shading a range of grids of the batch (plan.py's execution model, run on CPU threads).

Function shape.  Every stage function (and ``prologue``) is::

    void stageK(ptr gstart, ptr gnu, ptr gnv, ptr grow, ptr gseed, ptr tex_tokens, ptr tex_header,
                ptr tex_texels, ptr flags, ptr scratch, i32 g0, i32 g1, i32 seed,
                ptr <one per meta["args"] slot>...)

(``grow[g]``: grid g's row of uniform inputs, ``gseed[g]`` its random seed -- one call may
shade the grids of several objects sharing the pipeline; the ``seed`` argument is unused.)

with every pointer ``noalias`` (each buffer is its own allocation), so LLVM may keep values in
registers and vectorise.  It loops over the grids ``g0 <= g < g1`` and, per grid, over rows and
columns (``i = gstart[g] + row * nu + col``, the batch layout of plan.py); the column loop is
the innermost, the one LLVM's loop vectoriser works on (a stage's top-level uniform loops are
hoisted out of it, :mod:`.pieces`, so it has no inner loop there).  Per vertex it loads the
inputs and temporaries the stage's ops read, at their first use, in the vertex body's first
block (varying slots at ``i``, uniform ones at the grid's row ``grow[g]``, grid temporaries at ``g``;
:meth:`StageGen.val`), runs the ops and stores the temporaries later stages read and, in the last stage,
the outputs (uniform outputs once per grid, at ``g``, by its first vertex).  Loads of uniform
values are loop-invariant; LLVM hoists them out of the vertex loops.  ``flags[k]`` is set where
a vertex of a host-driven loop is still active (plan.Loop); the host (``device.run``) runs a
chunk of grids' stages again while it is set; ``prologue`` runs the plan's per-grid prologue
for the grid's first vertex (``i = gs``, ``col = row = 0``).

Buffers are flat float32 (int32 for int/bool/string slots): element ``k`` of a value of
``width`` w of vertex i at ``i * w + k`` (arrays: ``(i * length + e) * w + k``), the layout of
the Warp backend's host arrays.  Varying control flow is per vertex: an ``if`` is a branch with
phis, a ``while`` a loop with phis (LLVM if-converts what it can).  The IR text (before
optimisation) is ``Artifact.source``.  Line map (conventions 11): the instructions made for an
op are named ``rsl<k>`` after the op's RSL location (k indexes the module's location table),
and ``Artifact.line_map`` maps each IR line defining such a value to that ``file.sl:LINE``.

The op emitters live in :mod:`.emit`; values are :mod:`.values` wrappers.
"""

from __future__ import annotations

import re

from llvmlite import ir

from ...ssa.ir import Block, Op, Value
from ...ssa.types import Kind, SType
from ..base import Artifact, BuildError, SlotInfo, UnsupportedOp
from ..plan import KernelPlan, Slot
from ..warp.codegen import STATE_SLOTS, needed_ops
from . import values as X
from .pieces import Pieces
from .values import F, I, I32, PTR, VOID, Bo, Ctx, V3, F32, leaves

BACKEND = "llvm"
_TAG = re.compile(r'%"rsl(\d+)(?:\.\d+)?" =')
LAYOUT = ("gstart", "gnu", "gnv", "grow", "gseed", "tex_tokens", "tex_header", "tex_texels", "flags", "scratch")
STATE_OPS = {"depth": ("state:near", "state:far"), "shadername": ("state:shadername",)}


def _element(t: SType, load):
    """A value of element type ``t`` from ``load(k, ir_type)`` of its k-th scalar."""
    if t.kind is Kind.FLOAT:
        return F(load(0, F32))
    if t.kind in (Kind.INT, Kind.STRING):
        return I(load(0, I32))
    if t.kind is Kind.BOOL:
        return Bo(X.bld().icmp_signed("!=", load(0, I32), ir.Constant(I32, 0)))
    if t.kind is Kind.MATRIX:
        return [F(load(k, F32)) for k in range(16)]
    if t.is_triple or t.kind in (Kind.POINT, Kind.VECTOR, Kind.NORMAL, Kind.COLOR):
        return V3(*(F(load(k, F32)) for k in range(3)))
    raise UnsupportedOp(BACKEND, f"values of type {t}")


def _scalars(t: SType, value) -> list:
    """The scalars stored for a value of element type ``t`` (bools as i32 0/1)."""
    if t.kind is Kind.BOOL:
        return [X.bld().zext(value.v, I32)]
    return leaves(value)


class StageGen:
    """Writes one LLVM function; the op emitters call back into it."""

    def __init__(self, module: "ModuleGen", name: str):
        self.module = module
        self.plan = module.plan
        c = module.ctx
        types = [PTR] * len(LAYOUT) + [I32, I32, I32] + [PTR] * len(module.arg_slots)
        self.fn = ir.Function(c.module, ir.FunctionType(VOID, types), name=name)
        self.fn.attributes.add("nounwind")
        args = list(self.fn.args)
        for k, a in enumerate(args):
            if isinstance(a.type, ir.PointerType):
                a.add_attribute("noalias")
        self.layout = dict(zip(LAYOUT, args[:len(LAYOUT)]))
        self.g0, self.g1, self.seed = (I(a) for a in args[len(LAYOUT):len(LAYOUT) + 3])
        self.ptrs = {key: a for key, a in zip(module.arg_slots, args[len(LAYOUT) + 3:])}
        self.names: dict[Value, object] = {}
        self.pieces = None          # the stage's pieces.Pieces (None: the prologue)
        self.entry_block = None     # the first block of the current vertex loop body
        self.loads: set = set()
        self.grid_loads: set = set()
        self.builder = ir.IRBuilder(self.fn.append_basic_block("entry"))
        self.loc = None

    # -- values
    def val(self, v: Value):
        """The value of ``v`` here: made by an op of this vertex loop, else loaded on first use
        (a scratch slot of an earlier piece, a kernel input, a temporary, a grid temporary) or
        remade (a constant)."""
        found = self.names.get(v)
        if found is not None:
            return found
        b = X.bld()
        here = b.block
        entry = self.entry_block if self.entry_block is not None else here
        if entry is not here:      # load where it dominates every later use of this vertex loop
            if entry.is_terminated:
                b.position_before(entry.terminator)
            else:
                b.position_at_end(entry)
        try:
            found = self.lazy(v)
        finally:
            b.position_at_end(here)
        if found is None:
            raise BuildError(f"{BACKEND}: value {v!r} used before it was generated")
        self.names[v] = found
        return found

    def lazy(self, v: Value):
        if self.pieces is not None and v in self.pieces.slots:
            return self.pieces.load(self, v)
        d = v.defining_op
        if d is not None and d.name == "const" and v.type.kind is not Kind.STRING:
            from .emit import constant
            return constant(d.attrs["value"], v.type)
        plan, vx = self.plan, self.vertex
        name = self.module.input_of.get(v)
        if name is not None:
            slot = self.module.slots[("in", name)]
            return self.load_slot("in", slot, vx["i"] if slot.varying else self.urow)
        if v in self.loads:
            return self.load_slot("temp", plan.temps[v], vx["i"])
        if v in self.grid_loads:
            return self.load_slot("grid", plan.grid_temps[v], vx["g"])
        return None

    def available(self, v: Value) -> bool:
        return v in self.names or (self.pieces is not None and v in self.pieces.slots)

    def enter(self, g, gs, nu, nv, row, col) -> None:
        """Start a vertex loop's body: the vertex, and no values made yet."""
        self.vertex = dict(g=g, gs=gs, nu=nu, nv=nv, row=row, col=col, i=gs + row * nu + col)
        self.names = {}
        self.entry_block = X.bld().block

    def bind(self, v: Value, x) -> None:
        self.names[v] = x

    def const_value(self, v: Value):
        d = v.defining_op
        return d.attrs.get("value") if d is not None and d.name == "const" else None

    def const_string(self, v: Value) -> str | None:
        value = self.const_value(v)
        if v.type.kind is Kind.INT and isinstance(value, (int, float)) and not isinstance(value, bool):
            index = int(value)
            table = self.module.strings
            return table[index] if 0 <= index < len(table) else None
        return value if isinstance(value, str) else None

    def token(self, text: str) -> int:
        table = self.module.strings
        if text not in table:
            table.append(text)
        return table.index(text)

    # -- buffers
    def ptr(self, group: str, name: str):
        return self.ptrs[(group, name)]

    def scalar_at(self, ptr, index: I, etype):
        b = X.bld()
        return b.load(b.gep(ptr, [index.v], inbounds=True, source_etype=etype), typ=etype)

    def load_slot(self, group: str, slot: Slot, index: I):
        """The value of ``slot`` at element index ``index`` (vertex, grid or 0)."""
        t = slot.type
        ptr = self.ptr(group, slot.name)
        width = t.width
        if t.length is None:
            return _element(t, lambda k, ty: self.scalar_at(ptr, index * width + k, ty))
        return [_element(t.element(), lambda k, ty, e=e: self.scalar_at(ptr, (index * t.length + e) * width + k, ty))
                for e in range(t.length)]

    def store_slot(self, group: str, slot: Slot, index: I, value, t: SType | None = None) -> None:
        t = t or slot.type
        ptr = self.ptr(group, slot.name)
        b = X.bld()
        elements = value if t.length is not None else [value]
        for e, x in enumerate(elements):
            for k, s in enumerate(_scalars(t.element(), x)):
                at = (index * (t.length or 1) + e) * t.width + k
                b.store(s, b.gep(ptr, [at.v], inbounds=True, source_etype=s.type))

    def state(self, name: str) -> F | I:
        slot = self.module.slot(("in", name))
        return self.load_slot("in", slot, self.urow)

    def neighbour(self, v: Value):
        """(pointer, width) of the buffer holding every vertex's ``v``; None for uniform values."""
        if v.type.uniform:
            return None
        if v in self.plan.temps:
            return self.ptr("temp", self.plan.temps[v].name), v.type.width
        for name, value in self.plan.input_values.items():
            if value is v:
                return self.ptr("in", name), v.type.width
        raise BuildError(f"{self.loc or ''}: {BACKEND}: a derivative's operand is not in a buffer")

    # -- ops
    def block(self, block: Block) -> list:
        for op in block.ops[:-1]:
            self.op(op)
        term = block.terminator
        return [self.val(v) for v in term.operands] if term is not None else []

    def op(self, op: Op) -> None:
        from .emit import EMITTERS
        if id(op) not in self.module.needed:
            return
        emitter = EMITTERS.get(op.name)
        where = f"{op.loc}: " if op.loc is not None else ""
        if emitter is None:
            raise UnsupportedOp(BACKEND, op.name, where)
        previous = self.loc
        if op.loc is not None:
            self.loc = str(op.loc)
        marks = {id(bb): len(bb.instructions) for bb in self.fn.blocks}
        result = emitter(self, op, [self.val(v) for v in op.operands])
        if result is not None:
            for r, x in zip(op.results, result):
                self.bind(r, x)
        if self.loc is not None:
            self.tag(marks, self.module.location(self.loc))
        self.loc = previous

    def tag(self, marks: dict, k: int) -> None:
        """Name the op's new unnamed instructions ``rsl<k>.N`` (k: its RSL location's index in
        the module's location table), from which the line map is read off the printed IR."""
        for bb in self.fn.blocks:
            for inst in bb.instructions[marks.get(id(bb), 0):]:
                if inst.name[:1] in ("", ".") and not isinstance(inst.type, ir.VoidType):
                    inst.name = f"rsl{k}"

    # -- loops
    def grid_loop(self, body) -> None:
        """for g in [g0, g1): body(g, gs, nu, nv); then return."""
        b = self.builder
        X.push(self.module.ctx, b)
        try:
            entry = b.block
            head = self.fn.append_basic_block("grid")
            work = self.fn.append_basic_block("grid.body")
            done = self.fn.append_basic_block("exit")
            b.branch(head)
            b.position_at_end(head)
            g = b.phi(I32, "g")
            g.add_incoming(self.g0.v, entry)
            b.cbranch(b.icmp_signed("<", g, self.g1.v), work, done)
            b.position_at_end(work)
            g_ = I(g)
            gs = I(self.scalar_at(self.layout["gstart"], g_, I32))
            nu = I(self.scalar_at(self.layout["gnu"], g_, I32))
            nv = I(self.scalar_at(self.layout["gnv"], g_, I32))
            # the grid's object: its row of uniform inputs and its seed (several objects
            # sharing the pipeline in one call, device.run)
            self.urow = I(self.scalar_at(self.layout["grow"], g_, I32))
            self.seed = I(self.scalar_at(self.layout["gseed"], g_, I32))
            body(g_, gs, nu, nv)
            nxt = b.add(g, ir.Constant(I32, 1))
            g.add_incoming(nxt, b.block)
            b.branch(head)
            b.position_at_end(done)
            b.ret_void()
        finally:
            X.pop()

    def counted(self, count: I, name: str, body) -> None:
        """for k in [0, count): body(k) (the builder ends after the loop)."""
        b = self.builder
        entry = b.block
        head = self.fn.append_basic_block(name)
        work = self.fn.append_basic_block(name + ".body")
        after = self.fn.append_basic_block(name + ".end")
        b.branch(head)
        b.position_at_end(head)
        k = b.phi(I32, name)
        k.add_incoming(ir.Constant(I32, 0), entry)
        b.cbranch(b.icmp_signed("<", k, count.v), work, after)
        b.position_at_end(work)
        body(I(k))
        k.add_incoming(b.add(k, ir.Constant(I32, 1), flags=["nsw", "nuw"]), b.block)
        b.branch(head)
        b.position_at_end(after)


class ModuleGen:
    """The whole LLVM module: slot arguments, one function per stage, the prologue."""

    def __init__(self, plan: KernelPlan, version: str, name: str):
        self.plan = plan
        self.version = version
        self.strings = list(plan.strings)
        self.needed = needed_ops(plan.body, plan.roots)
        self.ctx = Ctx(name)
        self.locations: dict[str, int] = {}
        self.state_used = [s for top in plan.body.ops for op in top.walk() if id(op) in self.needed
                           for s in STATE_OPS.get(op.name, ())]
        self.state_used = list(dict.fromkeys(self.state_used))
        self.slots: dict[tuple[str, str], Slot] = {}
        state = [Slot(n, STATE_SLOTS[n][0], "state") for n in self.state_used]
        self.arg_slots: list[tuple[str, str]] = []
        for group, slots in (("in", list(plan.inputs) + state), ("out", plan.outputs),
                             ("temp", list(plan.temps.values())), ("grid", list(plan.grid_temps.values()))):
            for s in slots:
                self.slots[(group, s.name)] = s
                self.arg_slots.append((group, s.name))
        self.input_of = {value: name for name, value in plan.input_values.items()}
        # Every stage's pieces first: the scratch stride (floats per vertex) is one for the
        # whole artifact, since chunks of grids on other threads may be at another stage.
        self.pieces = []
        for k, stage in enumerate(plan.stages):
            finals = [v for _, v in stage.carries] + ([stage.flag[1]] if stage.flag else []) + list(stage.stores)
            finals += list(plan.output_values) if k == len(plan.stages) - 1 else []
            self.pieces.append(Pieces(stage.ops, self.needed, finals))
        self.scratch = max([p.width for p in self.pieces], default=0)

    def slot(self, key) -> Slot:
        return self.slots[key]

    def location(self, loc: str) -> int:
        """The index of RSL location ``loc`` in the location table (instruction names)."""
        if loc not in self.locations:
            self.locations[loc] = len(self.locations)
        return self.locations[loc]

    def stage(self, index: int) -> StageGen:
        """One stage function: its pieces (:mod:`.pieces`: uniform loops hoisted out of the
        vertex loops), each plain piece a vertex loop; the stage's stores in the last one."""
        plan = self.plan
        stage = plan.stages[index]
        gen = StageGen(self, f"stage{index}")
        last = index == len(plan.stages) - 1
        gen.pieces = self.pieces[index]
        gen.loads, gen.grid_loads = set(stage.loads), set(stage.grid_loads)

        def plain(ops, pieces, final):
            pieces.ops(gen, ops)
            if final:
                self.stage_end(gen, stage, last)

        def grid(g, gs, nu, nv):
            if len(gen.pieces.pieces) == 1:
                gen.pieces.emit(gen, (g, gs, nu, nv), plain)
                return
            with X.bld().if_then((nu * nv > 0).v):   # a grid of no vertex has no loop condition
                gen.pieces.emit(gen, (g, gs, nu, nv), plain)

        gen.grid_loop(grid)
        return gen

    def stage_end(self, gen: StageGen, stage, last: bool) -> None:
        """The stores of a stage's last vertex loop: temporaries, loop carries and flags, and
        in the last stage the outputs."""
        plan, vx = self.plan, gen.vertex
        i = vx["i"]
        # every value is read before any store: a carry may read a phi another carry writes
        writes = [(plan.temps[v], gen.val(v), v.type) for v in stage.stores if gen.available(v)]
        writes += [(plan.temps[phi], gen.val(v), phi.type) for phi, v in stage.carries]
        flag = gen.val(stage.flag[1]) if stage.flag is not None else None
        outputs = [(slot, gen.val(value)) for slot, value in zip(plan.outputs, plan.output_values)] if last else []
        for slot, value, t in writes:
            gen.store_slot("temp", slot, i, value, t)
        b = X.bld()
        if flag is not None:
            with b.if_then(flag.v):
                p = b.gep(gen.layout["flags"], [ir.Constant(I32, stage.flag[0])], source_etype=I32)
                b.store(ir.Constant(I32, 1), p)
        first = None
        for slot, x in outputs:
            if slot.varying:
                gen.store_slot("out", slot, i, x)
            else:
                first = first if first is not None else (vx["row"] == 0) & (vx["col"] == 0)
                with b.if_then(first.v):
                    gen.store_slot("out", slot, vx["g"], x)

    def prologue(self) -> StageGen:
        plan = self.plan
        gen = StageGen(self, "prologue")
        ops = plan.prologue.ops

        def grid(g, gs, nu, nv):
            gen.vertex = dict(g=g, gs=gs, nu=nu, nv=nv, row=X.it(0), col=X.it(0), i=gs)
            gen.names = {}
            gen.entry_block = X.bld().block
            for op in ops:
                gen.op(op)
            for v in plan.prologue.stores:
                if v in gen.names:
                    gen.store_slot("grid", plan.grid_temps[v], g, gen.val(v), v.type)

        gen.grid_loop(grid)
        return gen

    def space_names(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for op in (nested for top in self.plan.body.ops for nested in top.walk()):
            slot = self.plan.space_slots.get(id(op))
            if slot is not None and slot not in out:
                out[slot] = [self.plan.strings[int(v.defining_op.attrs["value"])]
                             if v.type.kind is Kind.INT else v.defining_op.attrs["value"] for v in op.operands]
        return out

    def generate(self, content_hash: str) -> Artifact:
        plan = self.plan
        names = [self.stage(k).fn.name for k in range(len(plan.stages))]
        prologue = self.prologue() if plan.prologue is not None else None
        head = (f"; Generated by rslc's {BACKEND} backend {self.version}: artifact {content_hash}.\n"
                f"; Entry {plan.function.name}; {len(plan.stages)} stage(s), {plan.barriers} barrier(s).\n")
        source = head + str(self.ctx.module)
        table = list(self.locations)
        line_map = {}
        for number, text in enumerate(source.split("\n"), start=1):
            found = _TAG.search(text)
            if found:
                line_map[number] = table[int(found.group(1))]
        defaults = {p.name: p.default for p in plan.function.params if p.default is not None and p.role == "param"}
        for name in self.state_used:
            defaults[name] = STATE_SLOTS[name][1]
        slots = self.slots
        return Artifact(
            backend=BACKEND, source=source, kernels=names,
            inputs=[SlotInfo.of(slots[k]) for k in self.arg_slots if k[0] == "in"],
            outputs=[SlotInfo.of(s) for s in plan.outputs],
            temps=[SlotInfo.of(s) for s in plan.temps.values()] + [SlotInfo.of(s) for s in plan.grid_temps.values()],
            strings=self.strings, line_map=line_map, content_hash=content_hash, barriers=plan.barriers,
            meta={"args": [list(k) for k in self.arg_slots], "layout": list(LAYOUT),
                  "defaults": {k: list(v) if isinstance(v, tuple) else v for k, v in defaults.items()},
                  "spaces": self.space_names(), "entry": plan.function.name,
                  "prologue": "prologue" if prologue else None, "scratch": self.scratch,
                  "loops": [{"first": l.first, "last": l.last, "flag": l.index} for l in plan.loops],
                  "workgroup": None})


__all__ = ["ModuleGen", "StageGen", "BACKEND", "LAYOUT"]
