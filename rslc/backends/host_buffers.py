"""Host-side buffers of a kernel artifact, shared by the device runners (Warp, LLVM).

The layout is the one rslc's backends generate for (``plan.py`` slots): a varying slot holds
``n`` elements, a uniform one a single element; array slots ``length`` elements per vertex;
an element is a scalar, a triple (3) or a 4x4 matrix (16, row-major).  Ints, bools and string
tokens are int32, everything else float32.  Results come back as the reference interpreter
gives them: float64 (bools as bool), varying ``(N, ...)``, uniform ``(G, ...)`` per grid or
the bare value for one grid.
"""

from __future__ import annotations

import numpy as np

from ..ssa.types import Kind, parse_type
from .base import Artifact, SlotInfo


def element_shape(t) -> tuple:
    """The shape of one element of a slot of SSA type ``t``."""
    if t.kind is Kind.MATRIX:
        return (4, 4)
    if t.kind in (Kind.POINT, Kind.VECTOR, Kind.NORMAL, Kind.COLOR):
        return (3,)
    return ()


def tokens(value, strings: list[str]):
    """``value`` with every string replaced by its index in ``strings`` (appended if new)."""
    if isinstance(value, str):
        if value not in strings:
            strings.append(value)
        return strings.index(value)
    if isinstance(value, (tuple, list)) or (isinstance(value, np.ndarray) and value.dtype.kind in "OUS"):
        return [tokens(v.item() if isinstance(v, np.ndarray) else v, strings) for v in value]
    return value


def host_array(info: SlotInfo, value, n: int, strings: list[str]) -> np.ndarray:
    """An input value as the host buffer of its slot: ``(count,) + element shape`` with
    count = n x length (varying; a uniform-shaped value is broadcast) or length (uniform)."""
    t = parse_type(info.type)
    elem = element_shape(t)
    shape = ((t.length,) if t.length else ()) + elem
    if t.kind in (Kind.INT, Kind.STRING):
        value = tokens(value, strings)
    host = np.asarray(value, dtype=np.float64)
    if t.kind is Kind.MATRIX and host.shape[-1:] == (16,):
        host = host.reshape(host.shape[:-1] + (4, 4))
    if info.varying:
        if host.shape != (n,) + shape:
            host = np.broadcast_to(host, (n,) + shape)
        host = host.reshape((n * (t.length or 1),) + elem)
    else:
        host = host.reshape(((t.length or 1),) + elem)
    dtype = np.int32 if t.kind in (Kind.INT, Kind.BOOL, Kind.STRING) else np.float32
    return np.ascontiguousarray(host.astype(dtype))


def default_value(artifact: Artifact, name: str, backend: str):
    """The value of an input the caller did not give: the parameter's default, or the
    identity for a space slot from a space to itself; KeyError otherwise."""
    defaults = artifact.meta.get("defaults", {})
    if name in defaults:
        return defaults[name]
    space = artifact.meta.get("spaces", {}).get(name)
    if space is not None and space[0] == space[1]:
        return np.eye(4)
    raise KeyError(f"{backend} run: no value for input '{name}'")


def result(info: SlotInfo, data: np.ndarray, n: int, grids: int) -> np.ndarray:
    """An output buffer as the interpreter's value (module docstring)."""
    t = parse_type(info.type)
    elem = element_shape(t)
    lead = (n,) if info.varying else (grids,)
    shape = lead + ((t.length,) if t.length else ()) + elem
    data = data[: int(np.prod(shape))].reshape(shape)
    data = data.astype(bool) if t.kind is Kind.BOOL else data.astype(np.float64)
    return data[0] if not info.varying and grids == 1 else data


def merge_objects(artifact: Artifact, pieces: list[tuple[dict, list[tuple[int, int]]]]):
    """One launch's arguments for several objects sharing ``artifact``: ``pieces`` lists each
    object's ``(inputs, batch)``.  Returns ``(inputs, batch, rows, grid_rows)`` for :func:`run`
    (varying inputs concatenated by vertex, uniform ones as one row per object), or None when
    a varying input is not numeric (strings: shade those objects one by one)."""
    varying = {s.name: s for s in artifact.inputs if s.varying}
    merged: dict[str, list] = {name: [] for name in varying}
    batch, grid_rows = [], []
    for k, (inputs, grids) in enumerate(pieces):
        n = sum(nu * nv for nu, nv in grids)
        for name, info in varying.items():
            value = inputs[name] if name in inputs else default_value(artifact, name, artifact.backend)
            array = np.asarray(value)
            if array.dtype.kind in "OUS":
                return None
            t = parse_type(info.type)
            shape = (n,) + ((t.length,) if t.length else ()) + element_shape(t)
            if t.kind is Kind.MATRIX and array.shape[-1:] == (16,):
                array = array.reshape(array.shape[:-1] + (4, 4))
            merged[name].append(np.broadcast_to(array, shape) if array.shape != shape else array)
        batch += list(grids)
        grid_rows += [k] * len(grids)
    inputs = {name: np.concatenate(parts) for name, parts in merged.items()}
    rows = [{name: v for name, v in p.items() if name not in varying} for p, _ in pieces]
    return inputs, batch, rows, np.asarray(grid_rows, np.int32)


def split_outputs(artifact: Artifact, out: dict, sizes: list[tuple[int, int]]) -> list[dict]:
    """:func:`run`'s outputs of a merged launch, back per object: ``sizes`` gives each
    object's (vertices, grids); uniform outputs are per grid (bare for a one-grid object)."""
    varying = {s.name: s.varying for s in artifact.outputs}
    parts, v0, g0 = [], 0, 0
    for nv, ng in sizes:
        part = {}
        for name, value in out.items():
            if varying[name]:
                part[name] = value[v0:v0 + nv]
            else:
                rows = value[g0:g0 + ng]
                part[name] = rows[0] if ng == 1 else rows
        parts.append(part)
        v0, g0 = v0 + nv, g0 + ng
    return parts
