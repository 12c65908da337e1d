"""Resolve renderer queries (attribute, option, rendererinfo, textureinfo, incident, opposite,
rayinfo) to constants from ``ctx.queries`` (kind -> {name: value}), as the runtime knows them
for an object; a name it does not know gives found = 0 and leaves the variable unchanged
(RISpec 15.8).  Kernel backends need every ``message`` resolved; the reference interpreter can
also answer them at run time, so the pass does nothing when ``ctx.queries`` is None.

A name may be a constant or an instance parameter of the entry function that
``ctx.specialization`` fixes (this pass runs before ``specialize``; ``textureinfo(texname,
...)`` names its map by a parameter).  ``ctx.queries[kind]`` needs only ``get(key)`` (the
runtime's textureinfo table reads file headers on demand).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ssa.ir import Module, Op
from ..ssa.types import Detail, Kind, SType
from .util import UseMap


@dataclass(frozen=True)
class ResolveQueries:
    name: str = "resolve-queries"

    def run(self, module: Module, ctx) -> bool:
        queries = getattr(ctx, "queries", None)
        if queries is None:
            return False
        changed = False
        for fn in module.functions.values():
            uses = None
            params = _specialized(module, fn, ctx) if fn.name == module.entry else {}
            for op in [o for o in fn.walk() if o.name == "message"]:
                if uses is None:
                    uses = UseMap(fn)
                kind = op.attrs.get("kind")
                names = [_const(module, v, params) for v in op.operands[:-1]]
                if None in names:
                    continue
                table = queries.get(kind, {})
                key = names[0] if kind != "textureinfo" else f"{names[0]}:{names[1]}"
                value = table.get(key)
                self.replace(op, value, uses)
                ctx.log(self.name, f"{kind}(\"{key}\") => {'found' if value is not None else 'not found'}")
                changed = True
        return changed

    def replace(self, op: Op, value, uses: UseMap) -> None:
        block = op.parent
        at = block.ops.index(op)
        target = op.results[1].type
        if target.is_array and not (isinstance(value, tuple) and len(value) == target.length):
            value = None  # an array variable takes a value of its own length only
        found = Op("const", [], [SType(Kind.FLOAT, Detail.UNIFORM)], {"value": 1.0 if value is not None else 0.0}, loc=op.loc)
        block.insert(at, found)
        uses.replace(op.results[0], found.result)
        if value is not None:
            if target.is_array:
                value = tuple(float(x) if isinstance(x, (int, float)) else x for x in value)
            elif target.kind in (Kind.POINT, Kind.VECTOR, Kind.NORMAL, Kind.COLOR) and not isinstance(value, tuple):
                value = (float(value),) * 3
            elif target.kind is Kind.FLOAT and isinstance(value, tuple):
                value = float(value[0])
            elif target.kind is Kind.FLOAT:
                value = float(value)
            const = Op("const", [], [target.with_detail(Detail.UNIFORM)], {"value": value}, loc=op.loc)
            block.insert(at + 1, const)
            uses.replace(op.results[1], const.result)
        else:
            uses.replace(op.results[1], op.operands[-1])
        uses.forget(op)
        block.ops.remove(op)


def _specialized(module: Module, fn, ctx) -> dict:
    """id(entry argument) -> the string value ``ctx.specialization`` gives its parameter."""
    spec = getattr(ctx, "specialization", None) or {}
    out = {}
    for param, arg in zip(getattr(fn, "params", ()), getattr(fn, "args", ())):
        value = spec.get(param.name)
        if getattr(param, "role", None) == "param" and isinstance(value, str):
            out[id(arg)] = value
    return out


def _const(module: Module, v, params=None):
    d = v.defining_op
    if d is None and params and id(v) in params:
        return params[id(v)]
    if d is None or d.name != "const":
        return None
    value = d.attrs.get("value")
    if v.type.kind is Kind.INT and isinstance(value, int) and 0 <= value < len(module.strings):
        return module.strings[value]
    return value if isinstance(value, str) else None
