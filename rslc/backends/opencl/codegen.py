"""OpenCL C code generation from a :class:`~rslc.backends.plan.KernelPlan`.

One kernel per stage of the plan (paper 5.2: one work item per grid vertex), all with the
same signature::

    __kernel void NAME_stageK(const int n, __global const int* vgrid, __global const int* gstart,
                              __global const int* gnu, __global const int* gnv, const uint seed,
                              __global const int* tex_tokens, __global int* tex_header,
                              __global const float* tex_texels,
                              <input buffers>, <output buffers>, <temporary buffers>,
                              <grid temporary buffers>, __global int* rsl_loop_flags)

Work item ``i < n`` finds its grid (``g = vgrid[i]``) and its column and row in it, loads the
inputs and temporaries its stage uses, runs the stage's ops (``if`` -> if/else assigning the
result variables, ``while`` -> a loop over the carried variables, ``select`` -> ``?:``),
stores the temporaries later stages read and, in the last stage, the outputs.  Derivative ops
read their operand's buffer (an input slot or a temporary) at the neighbour vertex.  The
``tex_*`` buffers are the texture atlas (``texture_source.TextureAtlas.buffers``, one-element
buffers without an atlas) that ``cl/texture.cl`` reads.

Beside the stages (``Artifact.kernels``, launched in order; ``meta["loops"]``: the stage
ranges the host runs again while ``rsl_loop_flags[k]`` is set, see plan.Loop), the same
source holds ``NAME_prologue`` (``meta["prologue"]``: the plan's per-grid prologue, launched
first over ``n = G`` work items, writing the grid temporaries the stages read at index
``g``) and, for a plan with barriers or loops, ``NAME_fused`` (``meta["workgroup"]``: all
stages in one kernel, one work-group per grid, separated by work-group barriers; see
:mod:`.workgroup` for its shape and the cost model that ``device.run`` applies).

Liveness: ops whose results no output or temporary needs are not emitted.  ``printf`` writes
nothing in this backend, so a string built only for printing (``format`` of a run-time value)
costs nothing and is no reason to refuse a shader.

Source mapping (Warp line directives): every line of an op is preceded, where needed, by
``#line N "file.sl"`` from ``Op.loc``; other generated lines are renumbered in the generated
file's own name, and ``Artifact.line_map`` maps each generated line of an op to its RSL
``file:line``, so a build log line can be traced back (:func:`.device.build_error`).

Slots beyond the plan's (documented for the runtime in ``Artifact.meta``): ``state:near``,
``state:far`` (``depth()``'s clipping planes) and ``state:shadername`` (a string token), added
to the inputs when used.  Temporaries are always per vertex (a uniform value may differ
between the grids of a batch, e.g. a uniform ``random()``); grid temporaries (role "grid")
hold ``G * width`` elements.
"""

from __future__ import annotations

from ...ssa.ir import Block, Loc, Op, Value
from ...ssa.types import Detail, Kind, SType
from ..base import Artifact, BuildError, SlotInfo, UnsupportedOp
from ..plan import KernelPlan, Slot, Stage
from . import lang, library
from .emit import BACKEND, emitter_for

STATE_SLOTS = {
    "near": (SType(Kind.FLOAT, Detail.UNIFORM), 1e-4),
    "far": (SType(Kind.FLOAT, Detail.UNIFORM), 1e30),
    "shadername": (SType(Kind.INT, Detail.UNIFORM), None),
}
STRING_TABLES = {"colorspace": library.color_space_code, "basis": library.basis_code,
                 "filter": library.filter_code}
WORK_GROUP_SIZE = 64


def liveness(block: Block, live: set, ops: set) -> None:
    """Mark (in ``ops``, by id) the ops of ``block`` whose results are in ``live``, and their
    operands live, walking backwards; a live region op makes its regions' terminators live.
    Pre: ``live`` holds what is needed after the block (for the entry: the returned values)."""
    for op in reversed(block.ops[:-1]):
        if not any(r in live for r in op.results):
            continue
        ops.add(id(op))
        live.update(op.operands)
        for region in op.regions:
            for nested in region.blocks:
                live.update(nested.terminator.operands)
                liveness(nested, live, ops)


class ProgramWriter:
    """The state of one program: names, slots, strings, types and tables in use."""

    def __init__(self, plan: KernelPlan, version: str):
        self.plan = plan
        self.version = version
        self.fn = plan.function
        self.base = lang.identifier(self.fn.name.rsplit("/", 1)[-1])
        self.generated_file = f"{self.base}.cl"
        self.strings = list(plan.strings)
        self.names: dict[Value, str] = {}
        self.counter = 0
        self.array_types: dict[str, SType] = {}
        self.tables: set[str] = set()
        self.inputs: list[Slot] = list(plan.inputs)
        self.input_names = [f"in{k}_{lang.identifier(s.name)}" for k, s in enumerate(self.inputs)]
        self.arg_buffer: dict[Value, tuple[str, Slot]] = {}
        for k, slot in enumerate(self.inputs):
            if slot.role != "space":
                self.arg_buffer[plan.input_values[slot.name]] = (self.input_names[k], slot)
        self.temp_names = {v: f"tmp_{lang.identifier(s.name)}" for v, s in plan.temps.items()}
        self.grid_names = {v: f"grid_{lang.identifier(s.name)}" for v, s in plan.grid_temps.items()}
        self.output_names = [f"out{k}_{lang.identifier(s.name)}" for k, s in enumerate(plan.outputs)]
        self.live_values: set = set(plan.roots)
        self.live_ops: set = set()
        liveness(plan.body, self.live_values, self.live_ops)

    # ------------------------------------------------------------------ names and slots
    def name(self, value: Value) -> str:
        if value not in self.names:
            if value in self.arg_buffer:
                self.names[value] = "a_" + lang.identifier(value.name or f"arg{self.counter}")
            else:
                hint = lang.identifier(value.name)[:20].strip("_") if value.name else ""
                self.names[value] = f"v{self.counter}" + (f"_{hint}" if hint else "")
                self.counter += 1
        return self.names[value]

    def fresh(self, prefix: str) -> str:
        self.counter += 1
        return f"{prefix}{self.counter}"

    def input_slot(self, name: str, stype: SType, role: str) -> str:
        """The C buffer of input slot ``name`` (added if new)."""
        for k, slot in enumerate(self.inputs):
            if slot.name == name:
                return self.input_names[k]
        self.inputs.append(Slot(name, stype, role))
        self.input_names.append(f"in{len(self.inputs) - 1}_{lang.identifier(name)}")
        return self.input_names[-1]

    def new_string(self, text: str) -> int:
        if text not in self.strings:
            self.strings.append(text)
        return self.strings.index(text)

    # ------------------------------------------------------------------ the program
    def generate(self) -> Artifact:
        plan = self.plan
        bodies = [StageWriter(self, stage).write() for stage in plan.stages]
        kernels = [f"{self.base}_stage{stage.index}" for stage in plan.stages]
        extra: dict[str, list] = {}
        if plan.prologue is not None:
            extra[f"{self.base}_prologue"] = PrologueWriter(self).write()
        if fused_worthwhile(plan):
            from .workgroup import FusedWriter
            extra[f"{self.base}_fused"] = FusedWriter(self).write()
        entries: list[tuple[str, Loc | None]] = [(text, None) for text in self._preamble()]
        for kernel, body in list(zip(kernels, bodies)) + list(extra.items()):
            entries.append((f"__kernel void {kernel}({self._signature()})", None))
            entries.append(("{", None))
            entries.extend(body)
            entries.append(("}", None))
            entries.append(("", None))
        source, line_map = self._assemble(entries)
        temps = [SlotInfo(s.name, str(s.type.with_detail(Detail.VARYING)), "temp", s.width, True, s.integer)
                 for s in self.plan.temps.values()]
        temps += [SlotInfo(s.name, str(s.type.with_detail(Detail.UNIFORM)), "grid", s.width, False, s.integer)
                  for s in self.plan.grid_temps.values()]
        meta = {"work_group_size": WORK_GROUP_SIZE, "generated_file": self.generated_file,
                "library_file": library.LIBRARY_FILE, "defaults": self._defaults(),
                "state_defaults": {f"state:{k}": d for k, (_, d) in STATE_SLOTS.items() if d is not None},
                "stages": len(kernels), **launch_meta(plan, self.base, extra)}
        return Artifact(BACKEND, source, kernels, [SlotInfo.of(s) for s in self.inputs],
                        [SlotInfo.of(s) for s in self.plan.outputs], temps, list(self.strings), line_map,
                        self.plan.content_hash(BACKEND, self.version), self.plan.barriers, meta)

    def _signature(self) -> str:
        params = ["const int n", "__global const int* vgrid", "__global const int* gstart",
                  "__global const int* gnu", "__global const int* gnv", "const uint seed",
                  "__global const int* tex_tokens", "__global int* tex_header",   # texture atlas (the tile
                  "__global const float* tex_texels"]       # cache writes requests into tex_header)
        params += [f"__global const {lang.buffer_elem(s.type)}* {c}" for s, c in zip(self.inputs, self.input_names)]
        params += [f"__global {lang.buffer_elem(s.type)}* {c}" for s, c in zip(self.plan.outputs, self.output_names)]
        params += [f"__global {lang.buffer_elem(s.type)}* {self.temp_names[v]}" for v, s in self.plan.temps.items()]
        params += [f"__global {lang.buffer_elem(s.type)}* {self.grid_names[v]}" for v, s in self.plan.grid_temps.items()]
        params.append("__global int* rsl_loop_flags")  # one per host-driven loop (plan.Loop)
        return ",\n    ".join(params)

    def _preamble(self) -> list[str]:
        lines = [f"/* RenderAnts OpenCL kernels for {self.fn.name} ({len(self.plan.stages)} stages) */"]
        lines += [lang.array_typedef(t) for t in sorted(self.array_types.values(), key=str)]
        count = max(1, len(self.strings))
        lines.append(f"#define RSL_NSTRINGS {len(self.strings)}")
        for table in sorted(self.tables):
            codes = [STRING_TABLES[table](text) for text in self.strings] or [-1]
            upper = table.upper()
            lines.append(f"__constant int RSL_STR_{upper}_TABLE[{count}] = {{{', '.join(map(str, codes))}}};")
            lines.append(f"#define RSL_STR_{upper}(tok) (((tok) >= 0 && (tok) < RSL_NSTRINGS) ? "
                         f"RSL_STR_{upper}_TABLE[(tok)] : -1)")
        return lines

    def _assemble(self, entries) -> tuple[str, dict[int, str]]:
        """Library + kernels with #line directives; the line map of every op line."""
        out = [f'#line 1 "{library.LIBRARY_FILE}"'] + library.source().rstrip("\n").split("\n")
        line_map: dict[int, str] = {}
        virtual = None  # (file, line) the next physical line is reported as
        entries = [(part, loc) for text, loc in entries for part in text.split("\n")]
        for text, loc in entries:
            want = (loc.file, loc.line) if loc is not None else (self.generated_file, len(out) + 1)
            if virtual != want:
                if loc is None:
                    want = (self.generated_file, len(out) + 2)
                out.append(f'#line {want[1]} "{_escape(want[0])}"')
            out.append(text)
            if loc is not None:
                line_map[len(out)] = f"{loc.file}:{loc.line}"
            virtual = (want[0], want[1] + 1)
        return "\n".join(out) + "\n", line_map

    def _defaults(self) -> dict:
        """Instance parameter defaults (JSON values; string tokens for strings)."""
        out = {}
        for param in self.fn.params:
            if param.default is None or param.role not in ("param", "param_flag"):
                continue
            out[param.name] = self._json(param.default, param.type)
        return out

    def _json(self, value, stype: SType):
        if isinstance(value, (tuple, list)) and stype.is_array:
            return [self._json(v, stype.element()) for v in value]
        if isinstance(value, str):
            return self.new_string(value)
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, (tuple, list)):
            return [float(v) for v in value]
        return value if isinstance(value, int) else float(value)


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


class StageWriter:
    """Writes one stage's kernel body; the API the emitters use (see :mod:`.emit`)."""

    def __init__(self, program: ProgramWriter, stage: Stage):
        self.program = program
        self.stage = stage
        self.entries: list[tuple[str, Loc | None]] = []
        self.indent = 1
        self.loc: Loc | None = None
        self.defined: set = set()  # values made in this stage (not readable at a neighbour)
        self.defined_args: set = set()  # entry arguments loaded so far

    # ------------------------------------------------------------------ the body
    def write(self) -> list[tuple[str, Loc | None]]:
        """A split stage kernel: work item ``i < n`` shades vertex ``i``."""
        self.line("const int i = get_global_id(0);")
        self.line("if (i >= n) return;")
        self.line("const int g = vgrid[i], gs = gstart[g], nu = gnu[g], nv = gnv[g];")
        self.line("const int col = (i - gs) % nu, row = (i - gs) / nu;")
        self.stage_body("")
        if self.stage.flag is not None:
            self.line(f"if ({self.program.name(self.stage.flag[1])}) rsl_loop_flags[{self.stage.flag[0]}] = 1;")
        return self.entries

    def stage_body(self, guard: str) -> None:
        """Load what the stage reads, run its ops, store its temporaries, carries and (last
        stage) the outputs; ``guard`` prefixes every store (the fused kernel's idle lanes)."""
        program, stage = self.program, self.stage
        last = stage.index == program.plan.stages[-1].index
        live_ops = [op for op in stage.ops if id(op) in program.live_ops]
        used = self._used(live_ops, last)
        self.load_args(used)
        for value in stage.loads:
            if value in used and value in program.temp_names:
                self.declare(value, lang.load(value.type, program.temp_names[value], "i"))
        self.load_grid(stage.grid_loads, used)
        for op in live_ops:
            self.emit(op)
        self.loc = None
        for value in stage.stores:
            if value in program.live_values:
                self.store_temp(value, value, guard)
        for phi, value in stage.carries:  # a loop's initial or next values (plan.Loop)
            self.store_temp(phi, value, guard)
        if last:
            self.store_outputs(guard)

    def load_args(self, used: set) -> None:
        for value in self.program.fn.args:
            if value in used and value not in self.defined_args:
                buffer, slot = self.program.arg_buffer[value]
                self.declare(value, lang.load(slot.type, buffer, "i" if slot.varying else None))
                self.defined_args.add(value)

    def load_grid(self, values, used: set) -> None:
        """Prologue values (per-grid temporaries, plan.grid_temps), read at index ``g``."""
        for value in values:
            if value in used:
                self.declare(value, lang.load(value.type, self.program.grid_names[value], "g"))

    def store_temp(self, slot_value: Value, value: Value, guard: str = "") -> None:
        """Store ``value`` into the per-vertex buffer of temporary ``slot_value``."""
        program = self.program
        for text in lang.store(slot_value.type, program.temp_names[slot_value], "i", program.name(value)):
            self.line(guard + text)

    def store_outputs(self, guard: str) -> None:
        program = self.program
        for slot, buffer, value in zip(program.plan.outputs, program.output_names, program.plan.output_values):
            if value not in program.names:
                raise BuildError(f"{BACKEND} backend: output '{slot.name}' has no value in the last stage")
            stores = lang.store(slot.type, buffer, "i" if slot.varying else None, program.name(value))
            for text in stores:
                self.line(guard + (text if slot.varying else f"if (i == 0) {text}"))

    def _used(self, ops: list[Op], last: bool) -> set:
        used = set()
        for op in ops:
            for nested in op.walk():
                if id(nested) in self.program.live_ops or nested.name in ("yield", "condition"):
                    used.update(nested.operands)
        if last:
            used.update(self.program.plan.output_values)
        used.update(v for v in self.stage.stores if v in self.program.live_values)
        used.update(v for _, v in self.stage.carries)
        if self.stage.flag is not None:
            used.add(self.stage.flag[1])
        return used

    def emit(self, op: Op) -> None:
        if id(op) not in self.program.live_ops:
            return
        saved = self.loc
        if op.loc is not None:
            self.loc = op.loc
        args = [self.program.name(v) for v in op.operands]
        expr = emitter_for(op)(self, op, args)
        if expr is not None:
            self.declare(op.result, expr)
        self.defined.update(op.results)
        self.loc = saved

    # ------------------------------------------------------------------ the emitters' API
    def line(self, text: str) -> None:
        self.entries.append(("    " * self.indent + text, self.loc))

    def tmp(self, prefix: str) -> str:
        return self.program.fresh(prefix)

    def declare(self, value: Value, expr: str) -> str:
        name = self.program.name(value)
        self.array_type(value.type)
        self.line(f"{lang.ctype(value.type)} {name} = {expr};")
        return name

    def declare_uninit(self, value: Value) -> str:
        name = self.program.name(value)
        self.array_type(value.type)
        self.line(f"{lang.ctype(value.type)} {name};")
        return name

    def assign(self, value: Value, expr: str) -> None:
        self.line(f"{self.program.name(value)} = {expr};")

    def array_type(self, stype: SType) -> None:
        if stype.is_array:
            self.program.array_types.setdefault(lang.array_type(stype), stype)

    def block_ops(self, block: Block) -> list[str]:
        """Emit a region's ops; the C names of its terminator's operands."""
        for op in block.ops[:-1]:
            self.emit(op)
        return [self.program.name(v) for v in block.ops[-1].operands]

    def region(self, block: Block, results: list[Value]) -> None:
        self.indent += 1
        for result, value in zip(results, self.block_ops(block)):
            self.assign(result, value)
        self.indent -= 1

    def const_value(self, value: Value):
        op = value.defining_op
        return op.attrs.get("value") if op is not None and op.name == "const" else None

    def string_text(self, value: Value) -> str | None:
        token = self.const_value(value)
        if isinstance(token, str):
            return token
        if isinstance(token, int) and 0 <= token < len(self.program.strings):
            return self.program.strings[token]
        return None

    def string_code(self, op: Op, value: Value, table: str) -> str:
        """The code (colour space, spline basis, filter) a string operand names."""
        text = self.string_text(value)
        if text is not None:
            code = STRING_TABLES[table](text)
            if code < 0:
                self.error(op, f"unknown {table} name \"{text}\"")
            return str(code)
        self.program.tables.add(table)
        return f"RSL_STR_{table.upper()}({self.program.name(value)})"

    def new_string(self, text: str) -> int:
        return self.program.new_string(text)

    def state(self, name: str) -> str:
        stype = STATE_SLOTS[name][0]
        return lang.load(stype, self.program.input_slot(f"state:{name}", stype, "state"), None)

    def space(self, op: Op) -> str:
        slot = self.program.plan.space_slots[id(op)]
        return lang.load(op.result.type, self.program.input_slot(slot, op.result.type, "space"), None)

    def grid_diff(self, op: Op, value: Value, axis: str) -> str | None:
        """The one-sided grid difference of ``value`` at this vertex (None: uniform, zero)."""
        if value.type.uniform:
            return None
        program = self.program
        if value in program.arg_buffer:
            buffer = program.arg_buffer[value][0]
        elif value in program.temp_names and value not in self.defined:
            buffer = program.temp_names[value]
        else:
            self.error(op, f"{op.name}: its operand is computed in the same stage (no barrier before it)")
        fn = "rsl_diff_3" if value.type.kind is not Kind.FLOAT else "rsl_diff_f"
        if axis == "u":
            return f"{fn}({buffer}, rsl_du_base(i, col, nu), 1, nu)"
        return f"{fn}({buffer}, rsl_dv_base(i, row, nu, nv), nu, nv)"

    def unsupported(self, op: Op, why: str) -> None:
        where = f"{op.loc}: " if op.loc else ""
        error = UnsupportedOp(BACKEND, op.name, where)
        error.args = (f"{where}{BACKEND} backend: op '{op.name}' is not supported: {why}",)
        raise error

    def error(self, op: Op, message: str) -> None:
        where = f"{op.loc}: " if op.loc else ""
        raise BuildError(f"{where}error: {message} ({BACKEND} backend)")


class PrologueWriter(StageWriter):
    """The per-grid prologue kernel (plan.Prologue): work item ``g < n`` (n = G here) runs the
    uniform ops once for grid ``g``, as its first vertex would, and stores the values the
    stages read into the grid temporaries."""

    def __init__(self, program: ProgramWriter):
        super().__init__(program, Stage(-1, list(program.plan.prologue.ops)))

    def write(self) -> list[tuple[str, Loc | None]]:
        self.line("const int g = get_global_id(0);")
        self.line("if (g >= n) return;")
        self.line("const int gs = gstart[g], nu = gnu[g], nv = gnv[g];")
        self.line("const int i = gs, col = 0, row = 0;")
        self.body()
        return self.entries

    def body(self) -> None:
        program = self.program
        live_ops = [op for op in self.stage.ops if id(op) in program.live_ops]
        self.load_args(self._used(live_ops, False))
        for op in live_ops:
            self.emit(op)
        self.loc = None
        for value in program.plan.prologue.stores:
            if value in program.live_values:
                for text in lang.store(value.type, program.grid_names[value], "g", program.name(value)):
                    self.line(text)


def fused_worthwhile(plan: KernelPlan) -> bool:
    """Whether to generate the work-group variant: only a plan with barriers or loops gains
    from it (a one-stage plan is one kernel either way), and it costs build time."""
    return len(plan.stages) > 1 or bool(plan.loops)


def launch_meta(plan: KernelPlan, base: str, extra: dict) -> dict:
    """What ``device.run`` needs besides the stage kernels: the prologue kernel, the fused
    work-group kernel and the host-driven loops (stage ranges, flag index)."""
    prologue = f"{base}_prologue"
    fused = f"{base}_fused"
    return {"prologue": prologue if prologue in extra else None,
            "workgroup": {"kernel": fused} if fused in extra else None,
            "loops": [{"first": l.first, "last": l.last, "flag": l.index} for l in plan.loops]}

