"""Warp source generation for a :class:`~rslc.backends.plan.KernelPlan`: one ``@wp.kernel`` per
stage, in one Python module per artifact.

Kernel shape (plan.py's execution model).  Every stage kernel takes, in this order::

    n, vgrid, gstart, gnu, gnv, gseed, grow, perm, tex_tokens, tex_header, tex_texels,
    a_uf, a_ui, u_gf, u_gi, <one array per other slot in Artifact.meta["args"]>

(``gseed[g]`` is grid g's random seed and ``grow[g]`` its row of uniform inputs: one launch
may shade the grids of several objects that share the pipeline, each with its own parameter
values, spaces and seed.)

Packed buffers: every uniform input lives in ``a_uf`` (float data: floats, triples and
matrices as 1/3/16 scalars, row-major) or ``a_ui`` (ints, bools, string tokens) at the offset
``meta["packed"]`` gives, and every grid temporary in ``u_gf``/``u_gi`` at ``g * stride +
offset`` (stride ``meta["packed_size"]``); the uniform buffers hold one row per object
(``grow[g] * stride + offset``).  A long pipeline has hundreds of uniform inputs
(12 lights' parameters and spaces); one array each overflowed CUDA's 32 KB kernel-parameter
space (measured on the H100: a 617-argument character pipeline needed 35,032 bytes) and cost
one upload each per shading batch.  Only slots some kernel reads are packed.

(``perm`` is the noise permutation table, :mod:`.noiselib`; ``tex_*`` the texture atlas,
:mod:`.texturelib`).  Thread ``i < n`` finds its grid
``g = vgrid[i]``, column ``col`` and row ``row``; loads the inputs and temporaries its ops read
(``a[i]`` for varying slots, ``a[0]`` for uniform ones), runs the stage's ops, stores the
temporaries later stages read and, in the last stage, the outputs (uniform outputs once per
grid, at index g, by the grid's first vertex).  Buffers: float slots ``wp.array(dtype=float)``,
int/bool/string-token slots ``wp.array(dtype=wp.int32)``, triples ``wp.vec3``, matrices
``wp.mat44``; arrays are flattened (element k of vertex i at ``i * length + k``).  Temporaries
are stored per vertex whatever their detail (and read at ``i``); grid temporaries (group
"grid") per grid, at ``g``; group "flags" is one int per host-driven loop (plan.Loop: the
loop's last stage sets it where a vertex is still active, ``device.run`` goes back over the
loop's stages while it is set).  Kernel ``prologue`` (``meta["prologue"]``) is the plan's
per-grid prologue, launched first over ``n = G`` threads.

No work-group barrier variant (``meta["workgroup"]`` is None): Warp's SIMT kernels have no
block barrier outside the tile API.  There, ``wp.launch_tiled`` with one block per grid and a
cooperative ``wp.tile(x)`` + ``wp.tile_extract(t, neighbour)`` does express a derivative
behind a barrier (checked on Warp 1.19 with ``config.enable_cpu_blocks``), but the block
size is a compile-time tile shape (a module per grid size), every derivative operand must
become a tile, tile ops must be reached by all lanes (loops included), and on the CPU the
blocks run as fibers: a two-stage toy derivative took 5.5 ms fused vs 0.085 ms as two
split kernels (64 grids of 256).  So Warp keeps kernel splits.

SSA values become Python locals named ``v<k>_<hint>`` (an array value is a list of locals, one
per element).  Structured control flow keeps Warp's rules: the results of an ``if`` and the
carried values of a ``while`` are declared before the statement with a typed constructor
(dynamic variables) and reassigned inside.  Ops whose results only feed ``printf`` (a no-op
here) are not emitted.  Every generated line made for an op carries a ``# file.sl:LINE``
comment where the op's location changes, and ``Artifact.line_map`` maps generated lines to
RSL locations, so a Warp build error points at the shader line.

The op emitters live in :mod:`.emit` (one per op, a dict); this module owns the structure.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ...ssa.ir import Block, Op, Value
from ...ssa.types import U, Kind, SType
from ..base import Artifact, BuildError, SlotInfo, UnsupportedOp
from ..plan import KernelPlan, Slot

BACKEND = "warp"
LAYOUT_ARGS = ("n: int", "vgrid: wp.array(dtype=int)", "gstart: wp.array(dtype=int)",
               "gnu: wp.array(dtype=int)", "gnv: wp.array(dtype=int)", "gseed: wp.array(dtype=int)",
               "grow: wp.array(dtype=int)",
               "perm: wp.array(dtype=wp.int32)",
               # the texture atlas (texture_source.TextureAtlas.buffers; texturelib.KERNEL_ARGS)
               "tex_tokens: wp.array(dtype=wp.int32)", "tex_header: wp.array(dtype=wp.int32)",
               "tex_texels: wp.array(dtype=float)")

# Runtime state a shader may read besides its parameters: slot name -> (SSA type, default).
STATE_SLOTS = {
    "state:near": (SType(Kind.FLOAT, U), 1e-4),      # GridContext.near
    "state:far": (SType(Kind.FLOAT, U), 1e30),       # GridContext.far
    "state:shadername": (SType(Kind.INT, U), ""),    # the shader's name, as a string token
}


# ---------------------------------------------------------------------------------- types

LOCAL = re.compile(r"[vcfr]\d+(_\w*)?")


def wtype(t: SType) -> str:
    """The Warp scalar/vector type of one element."""
    if t.kind is Kind.FLOAT:
        return "float"
    if t.kind in (Kind.INT, Kind.STRING):
        return "int"
    if t.kind is Kind.BOOL:
        return "bool"
    if t.kind is Kind.MATRIX:
        return "wp.mat44"
    if t.is_triple or t.kind in (Kind.POINT, Kind.VECTOR, Kind.NORMAL, Kind.COLOR):
        return "wp.vec3"
    raise UnsupportedOp(BACKEND, f"values of type {t}")


def dtype(t: SType) -> str:
    """The element dtype of a slot buffer."""
    if t.kind in (Kind.INT, Kind.BOOL, Kind.STRING):
        return "wp.int32"
    return wtype(t)


def zero(t: SType) -> str:
    return {"float": "float(0.0)", "int": "int(0)", "bool": "bool(False)", "wp.vec3": "wp.vec3(0.0)",
            "wp.mat44": "wp.mat44(0.0)"}[wtype(t)]


def fmt_float(x) -> str:
    x = float(x)
    if x != x:
        return "wp.nan"
    if x in (float("inf"), float("-inf")):
        return "wp.inf" if x > 0 else "-wp.inf"
    return repr(x)


def literal(value, t: SType):
    """Source text of a constant of type t (a list of element texts for arrays)."""
    if t.is_array:
        return [literal(v, t.element()) for v in value]
    k = wtype(t)
    if k == "float":
        return f"float({fmt_float(value)})"
    if k == "int":
        return f"int({int(value)})"
    if k == "bool":
        return f"bool({bool(value)})"
    if k == "wp.vec3":
        values = value if isinstance(value, (tuple, list)) else (value,) * 3
        return "wp.vec3(" + ", ".join(fmt_float(v) for v in values) + ")"
    values = list(value)
    return "wp.mat44(" + ", ".join(fmt_float(v) for v in values) + ")"


def sanitize(name: str) -> str:
    return re.sub(r"\W", "_", name)


@dataclass
class Multi:
    """An emitter result: one call returning several values (``a, b = call``)."""

    expr: str


# ---------------------------------------------------------------------------------- liveness

def needed_ops(block: Block, roots=()) -> set[int]:
    """ids of the ops whose results reach a terminator other than through printf (a no-op in
    Warp): the backward slice of ``block``'s return and of ``roots`` (plan.roots: a loop's
    carried values), through region terminators."""
    needed: set[int] = set()
    stack: list[Op] = [block.terminator] + [v.owner for v in roots if isinstance(v.owner, Op)]
    while stack:
        op = stack.pop()
        if id(op) in needed:
            continue
        needed.add(id(op))
        for v in op.operands:
            if isinstance(v.owner, Op):
                stack.append(v.owner)
            elif isinstance(v.owner, Block) and v.owner.parent is not None:
                owner = v.owner.parent.parent
                if isinstance(owner, Op):
                    stack.append(owner)
        for region in op.regions:
            for block in region.blocks:
                if block.terminator is not None:
                    stack.append(block.terminator)
        parent = op.parent.parent.parent if op.parent is not None and op.parent.parent is not None else None
        if isinstance(parent, Op):
            stack.append(parent)
    return needed


# ---------------------------------------------------------------------------------- generator

@dataclass
class Line:
    indent: int
    text: str
    loc: str | None


@dataclass
class SlotArg:
    slot: Slot
    arg: str
    packed: tuple | None = None    # (buffer argument, offset, element width) of a packed slot


# Packed buffers (module docstring): uniform inputs and grid temporaries share four arrays.
PACKED_BUFFERS = {("in", False): "a_uf", ("in", True): "a_ui", ("grid", False): "u_gf", ("grid", True): "u_gi"}


def _is_int(t: SType) -> bool:
    return t.kind in (Kind.INT, Kind.BOOL, Kind.STRING)


def element_width(t: SType) -> int:
    """Scalars per element of a slot: 16 for a matrix, 3 for a triple, else 1."""
    return {(4, 4): 16, (3,): 3}.get(_element(t), 1)


def _element(t: SType) -> tuple:
    if t.kind is Kind.MATRIX:
        return (4, 4)
    if t.kind in (Kind.POINT, Kind.VECTOR, Kind.NORMAL, Kind.COLOR):
        return (3,)
    return ()


class Gen:
    """Writes one stage kernel; the op emitters call back into it."""

    def __init__(self, module: "ModuleGen", stage_index: int):
        self.module = module
        self.plan = module.plan
        self.stage = stage_index
        self.lines: list[Line] = []
        self.indent = 1
        self.names: dict[Value, object] = {}
        self.loc: str | None = None
        self.counter = 0

    # -- lines and names
    def line(self, text: str) -> None:
        self.lines.append(Line(self.indent, text, self.loc))

    def fresh(self, hint: str = "") -> str:
        self.counter += 1
        hint = sanitize(hint)[:16].strip("_")
        return f"v{self.counter}_{hint}" if hint else f"v{self.counter}"

    def val(self, v: Value):
        try:
            return self.names[v]
        except KeyError:
            raise BuildError(f"{BACKEND}: value {v!r} used before it was generated") from None

    def bind(self, v: Value, name) -> None:
        self.names[v] = name

    def assign(self, v: Value, expr) -> None:
        """Bind result ``v`` to a new local holding ``expr`` (a list for arrays)."""
        if isinstance(expr, list):
            names = []
            for k, e in enumerate(expr):
                names.append(self._assign_one(f"{v.name}{k}", e))
            self.names[v] = names
        else:
            self.names[v] = self._assign_one(v.name, expr)

    def _assign_one(self, hint: str, expr: str) -> str:
        if LOCAL.fullmatch(expr):
            return expr  # already a local: alias it (SSA locals are never reassigned)
        name = self.fresh(hint)
        self.line(f"{name} = {expr}")
        return name

    def declare(self, t: SType, hint: str, prefix: str, init=None):
        """A dynamic local (or list of locals for arrays) of type t, for reassignment."""
        if t.is_array:
            inits = init if init is not None else [None] * t.length
            return [self.declare(t.element(), f"{hint}{k}", prefix, inits[k]) for k in range(t.length)]
        self.counter += 1
        name = f"{prefix}{self.counter}_{sanitize(hint)[:12]}"
        text = zero(t) if init is None else f"{wtype(t)}({init})"
        self.line(f"{name} = {text}")
        return name

    def reassign(self, target, source, t: SType) -> None:
        """``target = T(source)``: always a copy, so that Warp's end-of-loop assignments of
        mutated locals (done one after another) never read a local already overwritten."""
        if isinstance(target, list):
            for a, b in zip(target, source):
                self.line(f"{a} = {wtype(t.element())}({b})")
        else:
            self.line(f"{target} = {wtype(t)}({source})")

    # -- strings and constants
    def const_value(self, v: Value):
        d = v.defining_op
        if d is not None and d.name == "const":
            return d.attrs.get("value")
        return None

    def const_string(self, v: Value) -> str | None:
        value = self.const_value(v)
        if v.type.kind is Kind.INT and isinstance(value, (int, float)) and not isinstance(value, bool):
            index = int(value)
            table = self.module.strings
            return table[index] if 0 <= index < len(table) else None
        return value if isinstance(value, str) else None

    def token(self, text: str) -> int:
        """The token of ``text``, adding it to the artifact's string table if new."""
        table = self.module.strings
        if text not in table:
            table.append(text)
        return table.index(text)

    # -- slots
    def slot_arg(self, name: str, group: str = "in") -> SlotArg:
        """The kernel argument of slot ``name`` in ``group`` ("in", "out" or "temp")."""
        return self.module.slot_args[(group, name)]

    def state(self, name: str) -> str:
        """Read a runtime state slot (uniform), registering it as an artifact input."""
        self.module.use_state(name)
        return self.load(self.slot_arg(name), name.split(":")[-1])

    def uniform(self, name: str) -> str:
        """A local holding uniform input slot ``name`` (a space matrix, say)."""
        return self.load(self.slot_arg(name), "m")

    def neighbour_array(self, v: Value) -> SlotArg | None:
        """The buffer holding every vertex's ``v`` (for derivatives); None for uniform values."""
        if v.type.uniform:
            return None
        plan = self.plan
        if v in plan.temps:
            return self.slot_arg(plan.temps[v].name, "temp")
        for name, value in plan.input_values.items():
            if value is v:
                return self.slot_arg(name)
        raise BuildError(f"{self.loc or ''}: {BACKEND}: a derivative's operand is not in a buffer")

    # -- loading and storing
    def load(self, sa: SlotArg, hint: str, at: str | None = None):
        """Load a slot: at ``i`` (varying), ``0`` (uniform) or the index ``at`` (a temporary:
        ``i``, whatever its detail; a grid temporary: ``g``).  Uniform inputs and grid
        temporaries come from their packed buffer (module docstring)."""
        slot = sa.slot
        length = slot.type.length
        sa = self.module.packed_arg(sa)
        if sa.packed is not None:
            if length is None:
                return self._load_packed(sa, 0, hint, slot.type)
            return [self._load_packed(sa, k, f"{hint}{k}", slot.type.element()) for k in range(length)]
        base = at or ("i" if slot.varying else "0")
        if length is None:
            return self._load_one(sa, base, hint, slot.type)
        names = []
        for k in range(length):
            index = f"{base} * {length} + {k}" if slot.varying or at else str(k)
            names.append(self._load_one(sa, index, f"{hint}{k}", slot.type.element()))
        return names

    def _load_one(self, sa: SlotArg, index: str, hint: str, t: SType) -> str:
        name = self.fresh(hint)
        expr = f"{sa.arg}[{index}]"
        if t.kind is Kind.BOOL:
            expr = f"({expr} != 0)"
        self.line(f"{name} = {expr}")
        return name

    def _packed_at(self, sa: SlotArg, element: int) -> str:
        """Index of the first scalar of array element ``element`` of a packed slot: a fixed
        offset in the uniform buffers, ``g * stride + offset`` in the per-grid ones."""
        buffer, offset, width = sa.packed
        offset += element * width
        if buffer.startswith("u_"):
            return f"g * {self.module.packed_stride(buffer)} + {offset}"
        return f"ug * {self.module.packed_stride(buffer)} + {offset}"

    def _load_packed(self, sa: SlotArg, element: int, hint: str, t: SType) -> str:
        name = self.fresh(hint)
        buffer, at = sa.packed[0], self._packed_at(sa, element)
        width = element_width(t)
        if width == 1:
            expr = f"{buffer}[{at}]"
            expr = f"({expr} != 0)" if t.kind is Kind.BOOL else expr
        else:
            expr = f"{wtype(t)}(" + ", ".join(f"{buffer}[{at} + {j}]" for j in range(width)) + ")"
        self.line(f"{name} = {expr}")
        return name

    def store(self, sa: SlotArg, value, t: SType, per_grid: bool = False) -> None:
        length = t.length
        values = value if isinstance(value, list) else [value]
        element = t.element()
        sa = self.module.packed_arg(sa)
        if sa.packed is not None:       # a grid temporary: scalar by scalar into its row
            width = element_width(element)
            for k, v in enumerate(values):
                at = self._packed_at(sa, k)
                if width == 1:
                    expr = f"wp.where({v}, 1, 0)" if element.kind is Kind.BOOL else v
                    self.line(f"{sa.packed[0]}[{at}] = {expr}")
                    continue
                local = self.fresh("pk")
                self.line(f"{local} = {v}")
                parts = [f"{local}[{j}]" for j in range(3)] if width == 3 else \
                        [f"{local}[{r}, {c}]" for r in range(4) for c in range(4)]
                for j, part in enumerate(parts):
                    self.line(f"{sa.packed[0]}[{at} + {j}] = {part}")
            return
        for k, v in enumerate(values):
            if per_grid:
                index = f"g * {length} + {k}" if length else "g"
            else:
                index = f"i * {length} + {k}" if length else "i"
            expr = f"wp.where({v}, 1, 0)" if element.kind is Kind.BOOL else v
            self.line(f"{sa.arg}[{index}] = {expr}")

    # -- blocks and ops
    def block(self, block: Block) -> list:
        """Emit a block's ops (not its terminator); returns the terminator's operand names."""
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
        args = [self.val(v) for v in op.operands]
        result = emitter(self, op, args)
        if result is not None:
            if isinstance(result, Multi):
                names = [self.fresh(r.name) for r in op.results]
                self.line(", ".join(names) + f" = {result.expr}")
                for r, name in zip(op.results, names):
                    self.bind(r, name)
            else:
                for r, expr in zip(op.results, result):
                    self.assign(r, expr)
        self.loc = str(op.loc) if op.loc is not None else previous


class ModuleGen:
    """Generates the whole module: slot arguments, one kernel per stage, the line map."""

    def __init__(self, plan: KernelPlan, version: str):
        self.plan = plan
        self.version = version
        self.strings = list(plan.strings)
        self.needed = needed_ops(plan.body, plan.roots)
        self.state_used: list[str] = []
        self.slot_args: dict[tuple[str, str], SlotArg] = {}
        self.packed_size: dict[str, int] = {}
        self.packed_slots: dict[str, list] = {}
        groups = [("in", s) for s in plan.inputs] + [("out", s) for s in plan.outputs]
        groups += [("temp", s) for s in plan.temps.values()] + [("grid", s) for s in plan.grid_temps.values()]
        groups += [("flags", Slot("loop_flags", SType(Kind.INT, U), "flags"))]
        groups += [("in", Slot(name, t, "state")) for name, (t, _) in STATE_SLOTS.items()]
        used = set()
        for group, slot in groups:
            arg = {"in": "a_", "out": "o_", "temp": "t_", "grid": "u_", "flags": "f_"}[group] + sanitize(slot.name)
            while arg in used:
                arg += "_"
            used.add(arg)
            self.slot_args[(group, slot.name)] = SlotArg(slot, arg)

    def space_names(self) -> dict[str, list[str]]:
        """space slot name -> [from, to] (names may contain ':', so the slot name is not parsed)."""
        out: dict[str, list[str]] = {}
        for op in (nested for top in self.plan.body.ops for nested in top.walk()):
            slot = self.plan.space_slots.get(id(op))
            if slot is not None and slot not in out:
                out[slot] = [self.plan.strings[int(v.defining_op.attrs["value"])]
                             if v.type.kind is Kind.INT else v.defining_op.attrs["value"] for v in op.operands]
        return out

    def packed_arg(self, sa: SlotArg) -> SlotArg:
        """``sa`` with its place in a packed buffer when it is a uniform input or a grid
        temporary (assigned at first use, so only what a kernel reads is packed)."""
        group = "in" if not sa.slot.varying and sa.arg.startswith("a_") else \
                "grid" if sa.arg.startswith("u_") else None
        if group is None or sa.slot.role == "flags":
            return sa
        if sa.packed is None:
            buffer = PACKED_BUFFERS[(group, _is_int(sa.slot.type))]
            width = (sa.slot.type.length or 1) * element_width(sa.slot.type)
            sa.packed = (buffer, self.packed_size.get(buffer, 0), element_width(sa.slot.type))
            self.packed_size[buffer] = sa.packed[1] + width
            self.packed_slots.setdefault(buffer, []).append([sa.slot.name, sa.packed[1], width])
        return sa

    def packed_stride(self, buffer: str) -> str:
        """A grid buffer's row stride, known only when every kernel is written: a placeholder
        that :meth:`generate` replaces."""
        return f"__STRIDE_{buffer}__"

    def use_state(self, name: str) -> None:
        if name not in self.state_used:
            self.state_used.append(name)

    def arg_slots(self) -> list[tuple[str, Slot]]:
        """(group, slot) of every kernel buffer argument, in argument order."""
        plan = self.plan
        state = [self.slot_args[("in", name)].slot for name in STATE_SLOTS if name in self.state_used]
        return ([("in", s) for s in list(plan.inputs) + state] + [("out", s) for s in plan.outputs]
                + [("temp", s) for s in plan.temps.values()] + [("grid", s) for s in plan.grid_temps.values()]
                + [("flags", self.slot_args[("flags", "loop_flags")].slot)])

    def stage_kernel(self, index: int) -> Gen:
        plan = self.plan
        stage = plan.stages[index]
        g = Gen(self, index)
        for line in ("i = wp.tid()", "if i >= n:", "    return", "g = vgrid[i]", "seed = gseed[g]", "ug = grow[g]",
                     "gs = gstart[g]",
                     "nu = gnu[g]", "nv = gnv[g]", "col = (i - gs) % nu", "row = (i - gs) // nu"):
            g.line(line)
        # inputs: the entry arguments the stage's needed ops read (and outputs that are inputs)
        last = index == len(plan.stages) - 1
        wanted = set()
        for op in stage.ops:
            for nested in op.walk():
                if id(nested) in self.needed:
                    wanted.update(nested.operands)
        if last:
            wanted.update(plan.output_values)
        wanted.update(v for _, v in stage.carries)
        if stage.flag is not None:
            wanted.add(stage.flag[1])
        for name, value in plan.input_values.items():
            if value in wanted and self.slot_args[("in", name)].slot.role != "space":
                g.bind(value, g.load(self.slot_args[("in", name)], name))
        for v in stage.loads:
            if v in wanted or any(v is o for o in plan.output_values):
                g.bind(v, g.load(self.slot_args[("temp", plan.temps[v].name)], v.name or "t", "i"))
        for v in stage.grid_loads:  # prologue values, per grid (plan.grid_temps)
            if v in wanted:
                g.bind(v, g.load(self.slot_args[("grid", plan.grid_temps[v].name)], v.name or "u", "g"))
        for op in stage.ops:
            g.op(op)
        g.loc = None
        for v in stage.stores:
            if v in g.names:
                g.store(self.slot_args[("temp", plan.temps[v].name)], g.val(v), v.type)
        for phi, v in stage.carries:  # a loop's initial or next values (plan.Loop)
            g.store(self.slot_args[("temp", plan.temps[phi].name)], g.val(v), phi.type)
        if stage.flag is not None:
            g.line(f"if {g.val(stage.flag[1])}:")
            g.line(f"    {self.slot_args[('flags', 'loop_flags')].arg}[{stage.flag[0]}] = 1")
        if last:
            for slot, value in zip(plan.outputs, plan.output_values):
                sa = self.slot_args[("out", slot.name)]
                if value not in g.names:
                    raise BuildError(f"{BACKEND}: output {slot.name} was not computed")
                if slot.varying:
                    g.store(sa, g.val(value), slot.type)
                else:
                    g.line("if i == gs:")
                    g.indent += 1
                    g.store(sa, g.val(value), slot.type, per_grid=True)
                    g.indent -= 1
        return g

    def prologue_kernel(self) -> Gen:
        """The per-grid prologue (plan.Prologue): thread ``g < n`` (n = G) runs the uniform ops
        as the grid's first vertex would and stores the grid temporaries the stages read."""
        plan = self.plan
        g = Gen(self, -1)
        for line in ("g = wp.tid()", "if g >= n:", "    return", "seed = gseed[g]", "ug = grow[g]",
                     "gs = gstart[g]", "nu = gnu[g]",
                     "nv = gnv[g]", "i = gs", "col = 0", "row = 0"):
            g.line(line)
        ops = plan.prologue.ops
        wanted = {v for op in ops for nested in op.walk() if id(nested) in self.needed for v in nested.operands}
        for name, value in plan.input_values.items():
            if value in wanted and self.slot_args[("in", name)].slot.role != "space":
                g.bind(value, g.load(self.slot_args[("in", name)], name))
        for op in ops:
            g.op(op)
        g.loc = None
        for v in plan.prologue.stores:
            if v in g.names:
                g.store(self.slot_args[("grid", plan.grid_temps[v].name)], g.val(v), v.type, per_grid=True)
        return g

    def generate(self, content_hash: str) -> Artifact:
        plan = self.plan
        kernels = [self.stage_kernel(k) for k in range(len(plan.stages))]
        prologue = self.prologue_kernel() if plan.prologue is not None else None
        head = [f"# Generated by rslc's {BACKEND} backend {self.version}: artifact {content_hash}.",
                f"# Entry {plan.function.name}; {len(plan.stages)} stage(s), {plan.barriers} barrier(s).",
                "import warp as wp",
                "from rslc.backends.warp.library import *",
                "from rslc.backends.warp.noiselib import *",
                "from rslc.backends.warp.texturelib import *",
                "",
                'wp.set_module_options({"enable_backward": False})']
        out: list[str] = list(head)
        line_map: dict[int, str] = {}
        arg_slots = self.arg_slots()
        kernel_slots = [(group, s) for group, s in arg_slots if self.slot_args[(group, s.name)].packed is None
                        and not (group == "in" and not s.varying) and group != "grid"]
        packed = [b for b in PACKED_BUFFERS.values()]
        args = list(LAYOUT_ARGS) + [f"{b}: wp.array(dtype={'wp.int32' if b.endswith('i') else 'float'})"
                                    for b in packed]
        args += [f"{self.slot_args[(group, s.name)].arg}: wp.array(dtype={dtype(s.type)})"
                 for group, s in kernel_slots]
        names = []
        for k, g in enumerate(kernels + ([prologue] if prologue else [])):
            name = f"stage{k}" if k < len(kernels) else "prologue"
            if k < len(kernels):
                names.append(name)
            out += ["", "", "@wp.kernel", f"def {name}(" + ", ".join(args) + "):"]
            last_loc = None
            for line in g.lines:
                text = "    " * line.indent + line.text
                if line.loc is not None and line.loc != last_loc:
                    text += f"  # {line.loc}"
                last_loc = line.loc
                out.append(text)
                if line.loc is not None:
                    line_map[len(out)] = line.loc
        source = "\n".join(out) + "\n"
        for buffer in PACKED_BUFFERS.values():
            source = source.replace(self.packed_stride(buffer), str(max(1, self.packed_size.get(buffer, 0))))
        defaults = {}
        fn = plan.function
        for param in fn.params:
            if param.default is not None and param.role in ("param",):
                defaults[param.name] = param.default
        for name in self.state_used:
            defaults[name] = STATE_SLOTS[name][1]
        return Artifact(
            backend=BACKEND, source=source, kernels=names,
            inputs=[SlotInfo.of(s) for group, s in arg_slots if group == "in"],
            outputs=[SlotInfo.of(s) for s in plan.outputs],
            temps=[SlotInfo.of(s) for s in plan.temps.values()] + [SlotInfo.of(s) for s in plan.grid_temps.values()],
            strings=self.strings, line_map=line_map, content_hash=content_hash,
            barriers=plan.barriers,
            meta={"args": [["packed", b] for b in packed] + [[group, s.name] for group, s in kernel_slots],
                  "packed": {b: self.packed_slots.get(b, []) for b in packed},
                  "packed_size": {b: self.packed_size.get(b, 0) for b in packed},
                  "defaults": _plain(defaults),
                  "spaces": self.space_names(),
                  "entry": fn.name, "prologue": "prologue" if prologue else None,
                  "loops": [{"first": l.first, "last": l.last, "flag": l.index} for l in plan.loops],
                  "workgroup": None})  # no block barrier outside Warp's tile API: kernel splits


def _plain(values: dict) -> dict:
    out = {}
    for k, v in values.items():
        out[k] = list(v) if isinstance(v, tuple) else v
    return out
