"""Parameter declarations and primitive variables (RISpec 3.2 sections 3.1 and 5.1, RiDeclare).

A declaration is ``[class] type ['[' n ']']`` -- e.g. ``"uniform color"``, ``"varying
float[2]"``, ``"vertex point"`` -- and may be written inline in front of a parameter name
(``"uniform color Cs"``).  The class defaults to ``uniform`` (RISpec: "if the class is
omitted, uniform is assumed").  Standard variables (P, N, Cs, st, ...) and the parameters of
the standard shaders, options and attributes are predeclared.

:class:`PrimVar` is the value form used for primitive variables, shader parameters, options
and attributes: values are a numpy array of shape ``(n, width)`` where ``width`` is
``components(type) * array_size``; floats and the spatial types are float64, integers int64,
strings an object array.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np

from .errors import ErrorCode, RibError

STORAGE_CLASSES = ("constant", "uniform", "varying", "vertex", "facevarying")
COMPONENTS = {"float": 1, "integer": 1, "string": 1, "color": 3, "point": 3, "vector": 3,
              "normal": 3, "hpoint": 4, "matrix": 16}
_TYPE_ALIASES = {"int": "integer"}

_DECL_RE = re.compile(
    r"^\s*(?:(?P<cls>constant|uniform|varying|vertex|facevarying)\s+)?"
    r"(?P<type>float|integer|int|string|color|point|vector|normal|hpoint|matrix)"
    r"\s*(?:\[\s*(?P<n>\d+)\s*\])?\s*(?P<name>[A-Za-z_][\w:.]*)?\s*$")


@dataclass(frozen=True)
class Declaration:
    """``storage type[array_size] name``; ``array_size`` is None for a non-array."""

    name: str
    storage: str
    type: str
    array_size: int | None = None

    @property
    def width(self) -> int:
        """Number of scalars per value (components times array length)."""
        return COMPONENTS[self.type] * (self.array_size or 1)

    @property
    def is_string(self) -> bool:
        return self.type == "string"

    def text(self) -> str:
        arr = f"[{self.array_size}]" if self.array_size is not None else ""
        return f"{self.storage} {self.type}{arr}"


def parse_declaration(text: str, name: str | None = None) -> Declaration:
    """Parse ``"[class] type[n]"`` (``name`` given) or an inline ``"[class] type[n] name"``.

    Raises RibError (BADTOKEN) naming the text when it is not a declaration.
    """
    m = _DECL_RE.match(text)
    if m is None or (name is None and m.group("name") is None):
        raise RibError(f"bad declaration '{text}' (expected '[class] type[n]'"
                       f"{'' if name is not None else ' name'})", code=ErrorCode.BADTOKEN)
    if name is not None and m.group("name") is not None:
        raise RibError(f"bad declaration '{text}' for '{name}': unexpected name "
                       f"'{m.group('name')}'", code=ErrorCode.BADTOKEN)
    n = m.group("n")
    if n is not None and int(n) < 1:
        raise RibError(f"bad declaration '{text}': array size must be >= 1",
                       code=ErrorCode.BADTOKEN)
    typ = _TYPE_ALIASES.get(m.group("type"), m.group("type"))
    return Declaration(name if name is not None else m.group("name"),
                       m.group("cls") or "uniform", typ, int(n) if n is not None else None)


def split_inline(token: str) -> tuple[str, Declaration | None]:
    """``"uniform color Cs"`` -> ("Cs", decl); a plain name -> (name, None)."""
    if " " not in token.strip():
        return token.strip(), None
    decl = parse_declaration(token)
    return decl.name, decl


# Standard declarations (RISpec 3.2 Table 5.1 "Standard geometric primitive variables", plus
# the parameters of the standard shaders of Appendix A, so undeclared use in RIB works).
_STANDARD = """
vertex point P; vertex float Pz; vertex hpoint Pw; varying normal N; uniform normal Np;
varying color Cs; varying color Os; varying float s; varying float t; varying float[2] st;
varying float width; constant float constantwidth; varying normal Nf;
uniform float fov; uniform float Ka; uniform float Kd; uniform float Ks; uniform float Kr;
uniform float Km; uniform float roughness; uniform color specularcolor; uniform float intensity;
uniform color lightcolor; uniform point from; uniform point to; uniform float coneangle;
uniform float conedeltaangle; uniform float beamdistribution; uniform string texturename;
uniform string shadowname; uniform string mapname; uniform float amplitude;
uniform color background; uniform float distance; uniform float mindistance;
uniform float maxdistance; uniform point origin; uniform float samples; uniform float blur;
uniform float width; uniform float sblur; uniform float tblur; uniform float bias;
uniform float sides; uniform string name; uniform float sphere; uniform string coordinatesystem;
uniform string sense; uniform float binary; uniform float[2] bucketsize;
uniform float gridsize; uniform float texturememory; uniform float eyesplits;
uniform string archive; uniform string shader; uniform string texture; uniform string display;
uniform string procedural; uniform string resource; uniform float[4] crop;
uniform string compression; uniform float[2] resolution; uniform float pixelaspectratio;
uniform float[4] quantize; uniform float dither; uniform string filter;
uniform integer[2] limits:bucketsize; uniform integer limits:gridsize;
uniform integer limits:texturememory; uniform integer limits:eyesplits;
uniform float limits:devicememory; uniform float limits:schedulerreserve;
uniform integer limits:hosttexturememory;
uniform string searchpath:archive; uniform string searchpath:shader;
uniform string searchpath:texture; uniform string searchpath:display;
uniform string searchpath:procedural; uniform string searchpath:resource;
uniform string identifier:name; uniform float displacementbound:sphere;
uniform string displacementbound:coordinatesystem; uniform string trimcurve:sense;
uniform integer derivatives:centered;
uniform integer dice:binary; uniform float[3] camera:shutteropening;
"""


def standard_declarations() -> dict[str, Declaration]:
    out: dict[str, Declaration] = {}
    for item in _STANDARD.split(";"):
        item = " ".join(item.split())
        if item:
            d = parse_declaration(item)
            out.setdefault(d.name, d)  # first wins: "width" is the varying curve width
    return out


@dataclass(frozen=True, eq=False)
class PrimVar:
    """One named value list: ``values.shape == (n, width)``; see module docstring."""

    name: str
    storage: str
    type: str
    array_size: int | None
    values: np.ndarray = field(repr=False)

    @property
    def count(self) -> int:
        """Number of values (rows): e.g. vertices for a vertex variable."""
        return int(self.values.shape[0])

    @property
    def declaration(self) -> Declaration:
        return Declaration(self.name, self.storage, self.type, self.array_size)

    def scalar(self):
        """The single scalar of a one-value, one-component variable (option convenience)."""
        v = self.values.reshape(-1)
        return v[0] if v.size == 1 else v

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, PrimVar) and self.declaration == other.declaration
                and self.values.shape == other.values.shape
                and bool(np.all(self.values == other.values)))

    def __hash__(self) -> int:
        return hash(self.declaration)


def make_primvar(decl: Declaration, raw: object) -> PrimVar:
    """Build a PrimVar from a value (number, string, or flat list/array of them).

    Pre: ``raw`` is flat (RIB arrays are flat).  Post: the flat count is a multiple of
    ``decl.width`` and the values have the declared scalar kind; otherwise RibError
    (BADTOKEN for kind, CONSISTENCY for count) naming the parameter.
    """
    if isinstance(raw, np.ndarray) and raw.dtype.kind in "fiub" and not decl.is_string:
        flat = raw.reshape(-1)  # fast path: RIB numeric arrays and numpy input
    else:
        flat = _flatten(raw)
    if decl.is_string:
        if isinstance(flat, np.ndarray) or not all(isinstance(v, str) for v in flat):
            raise RibError(f"parameter '{decl.name}' is declared '{decl.text()}' but has "
                           f"non-string values", code=ErrorCode.BADTOKEN, param=decl.name)
        arr = np.array(flat, dtype=object)
    else:
        if not isinstance(flat, np.ndarray) and any(isinstance(v, str) for v in flat):
            raise RibError(f"parameter '{decl.name}' is declared '{decl.text()}' but has "
                           f"string values", code=ErrorCode.BADTOKEN, param=decl.name)
        dtype = np.int64 if decl.type == "integer" else np.float64
        try:
            arr = np.asarray(flat, dtype=np.float64)
        except (TypeError, ValueError):
            raise RibError(f"parameter '{decl.name}' has non-numeric values",
                           code=ErrorCode.BADTOKEN, param=decl.name) from None
        if dtype is np.int64:
            if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
                raise RibError(f"parameter '{decl.name}' is declared integer but has "
                               f"non-integer values", code=ErrorCode.BADTOKEN, param=decl.name)
            arr = arr.astype(np.int64)
    if arr.size == 0 or arr.size % decl.width:
        raise RibError(f"parameter '{decl.name}' ({decl.text()}) needs a multiple of "
                       f"{decl.width} values, got {arr.size}", code=ErrorCode.CONSISTENCY,
                       param=decl.name)
    arr = arr.reshape(-1, decl.width)
    arr.setflags(write=False)
    return PrimVar(decl.name, decl.storage, decl.type, decl.array_size, arr)


def _flatten(raw: object) -> list:
    if isinstance(raw, np.ndarray):
        return raw.reshape(-1).tolist()
    if isinstance(raw, (str, int, float, np.number)):
        return [raw]
    if isinstance(raw, Iterable):
        out: list = []
        for v in raw:  # one level of nesting is allowed from Python ([[x,y,z], ...])
            if isinstance(v, (list, tuple, np.ndarray)):
                out.extend(_flatten(v))
            else:
                out.append(v)
        return out
    raise RibError(f"bad parameter value {raw!r}", code=ErrorCode.BADTOKEN)


def infer_declaration(name: str, raw: object) -> Declaration:
    """A best-effort declaration for an undeclared shader parameter: strings -> string,
    numbers -> float (array when more than one)."""
    flat = _flatten(raw)
    if flat and all(isinstance(v, str) for v in flat):
        return Declaration(name, "uniform", "string", len(flat) if len(flat) > 1 else None)
    return Declaration(name, "uniform", "float", len(flat) if len(flat) > 1 else None)


class DeclarationTable:
    """The context's declarations: standard ones plus ``Declare``d ones (global scope, as
    RISpec: declarations are not part of the graphics state stack)."""

    def __init__(self) -> None:
        self._decls: dict[str, Declaration] = standard_declarations()

    def declare(self, name: str, text: str) -> Declaration:
        decl = parse_declaration(text, name)
        self._decls[name] = decl
        return decl

    def lookup(self, name: str) -> Declaration | None:
        return self._decls.get(name)

    def resolve(self, token: str, *, scope: str = "") -> tuple[str, Declaration | None]:
        """Resolve a parameter token: inline declaration first, then ``scope:name`` (for
        Option/Attribute categories), then the plain name.  Returns (name, decl or None)."""
        name, decl = split_inline(token)
        if decl is not None:
            return name, decl
        if scope and f"{scope}:{name}" in self._decls:
            return name, self._decls[f"{scope}:{name}"]
        return name, self._decls.get(name)

    def snapshot(self) -> Mapping[str, Declaration]:
        return dict(self._decls)
