"""The CDR codec's code generators (edl_ros.cdr): Python source for one message type's
encoder and decoder, nested types inlined and runs of fixed-size fields merged into one
``struct`` call, plus the error type and the located errors of the checked variant. The
wire format and the value forms are documented in edl_ros.cdr."""

from __future__ import annotations

import keyword
import struct
import types

import numpy as np

from .msgdef import PRIMITIVES, Field

_TIME, _HEADER = "builtin_interfaces/msg/Time", "std_msgs/msg/Header"
_VECTORS = {"geometry_msgs/msg/Vector3": 3, "geometry_msgs/msg/Point": 3}
_VECTORS["geometry_msgs/msg/Quaternion"] = 4
_NS = 1_000_000_000
_BYTES = ("uint8", "byte", "char")  # element types whose sequences decode to bytes


class CdrError(ValueError):
    """Data that is not a valid CDR payload of the type, or a value that cannot be encoded.

    ``type_name``, ``field`` (a path such as ``bodies[2].name``) and ``offset`` (from the
    start of the data, header included) locate the problem when known.
    """

    def __init__(self, message: str, *, type_name=None, field=None, offset=None):
        super().__init__(message)
        self.type_name, self.field, self.offset = type_name, field, offset


def _located(type_name: str, field: str, offset: int, exc: BaseException, decoding: bool):
    if isinstance(exc, (struct.error, IndexError)) and decoding:
        reason = f"truncated data ({exc})"
    elif isinstance(exc, UnicodeDecodeError):
        reason = f"string is not valid UTF-8 ({exc})"
    else:
        reason = str(exc) if type(exc) is ValueError else f"{type(exc).__name__}: {exc}"
    where = f"field {field!r}" if field else "the message"
    msg = f"{type_name}: {where} at byte offset {offset}: {reason}"
    return CdrError(msg, type_name=type_name, field=field or None, offset=offset)


def _bad_string(data: bytes, p: int, end: int) -> str:
    if end <= p:
        return "string length 0 (a CDR string holds at least its NUL terminator)"
    if end > len(data):
        return f"string of length {end - p} runs past the end of the data ({len(data)} bytes)"
    return "string is not NUL-terminated"


def _bad_count(n: int, size: int, left: int) -> str:
    return f"sequence count {n} needs at least {n * size} bytes, only {left} remain"


def _pack_f8(q) -> bytes:
    if q.__class__ is np.ndarray and q.ndim == 1:
        return q.astype("<f8", copy=False).tobytes()
    return struct.pack(f"<{len(q)}d", *q)


def is_header(f: Field, top: bool) -> bool:
    return top and f.name == "header" and f.base == _HEADER and not f.array


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


_NAMESPACE = {
    "_Z": tuple(bytes(k) for k in range(8)), "_nd": np.ndarray, "_fb": np.frombuffer,
    "_unpack_from": struct.unpack_from, "_pack": struct.pack, "_pack_f8": _pack_f8,
    "_bad_string": _bad_string, "_bad_count": _bad_count, "_located": _located,
}  # fmt: skip


class Generator:
    """What the encoder and decoder generators share: source lines, names, static layout.

    The layout is known as ``position = phase (mod self.mod)``: ``mod`` is 8 at the start of
    the body and drops to what is still known after variable-length data. A primitive whose
    alignment is at most ``mod`` gets its padding now, as ``x`` bytes in the current
    ``struct`` format (a run); otherwise the run ends and the code aligns at run time. The
    ``checked`` variant ends a run at every field and records the field path and offset.
    """

    pos = ALIGN = None  # the position expression, and how to align it at run time

    def __init__(self, defs, classes, checked: bool):
        self.defs, self.classes, self.checked = defs, classes, checked
        self.lines: list[str] = []
        self.ind = 2 if checked else 1
        self.count = 0
        self.mod, self.phase, self.fmt = 8, 0, ""
        self.ns = dict(_NAMESPACE)

    def tmp(self, prefix: str) -> str:
        self.count += 1
        return f"{prefix}{self.count}"

    def const(self, value, prefix: str) -> str:
        name = self.tmp(prefix)
        self.ns[name] = value
        return name

    def emit(self, line: str) -> None:
        self.lines.append("    " * self.ind + line)

    def unknown(self, mod: int = 1) -> None:
        self.mod, self.phase = mod, 0

    def place(self, size: int, count: int) -> None:
        if size > self.mod:
            self.flush()
            self.emit(self.ALIGN[size])
            if self.checked:  # errors then point at the value itself, after its padding
                self.emit(f"_p = {self.pos}")
            self.unknown(size)
        pad = -self.phase % size
        self.fmt += "x" * pad
        self.phase = (self.phase + pad + size * count) % self.mod

    def label(self, path: str) -> None:
        if self.checked:
            self.flush()
            self.emit(f"_f = f{path!r}")
            self.emit(f"_p = {self.pos}")

    def kind(self, f: Field) -> str:
        if f.array:
            return "array" if f.array == "fixed" and f.base in PRIMITIVES else "seq"
        if f.base in PRIMITIVES or f.base == "string":
            return "prim" if f.base in PRIMITIVES else "string"
        if f.base == "wstring":
            raise CdrError(f"field {f.name!r}: wstring is not supported")
        if f.base in self.classes or (f.base != _TIME and f.base not in _VECTORS):
            return "struct"
        return "time" if f.base == _TIME else "vector"

    def min_size(self, f: Field) -> int:
        """The fewest bytes a value can take (bounds a sequence count by the data left)."""
        if f.array == "fixed":
            return f.size * self.min_size(f.element)
        if f.array or f.base == "string":
            return 4 if f.array else 5
        if f.base in PRIMITIVES:
            return PRIMITIVES[f.base][1]
        return sum(self.min_size(g) for g in self.defs[f.base].fields) or 1

    def compile(self, type_name: str, head: str, tail: str):
        self.flush()
        body = [*self.lines, "    " * self.ind + tail]
        if self.checked:
            exc = f"_located({type_name!r}, _f, _p, exc, {isinstance(self, Decoder)})"
            body = ["    _f, _p = '', 4", "    try:", *body, "    except Exception as exc:"]
            body.append(f"        raise {exc} from exc")
        src = "\n".join([head, *body])
        exec(compile(src, f"<cdr {type(self).__name__} {type_name}>", "exec"), self.ns)
        fn = self.ns[head.split("(", 1)[0][4:]]
        fn.source = src
        return fn


class Encoder(Generator):
    """Builds ``_encode(o, stamp_ns, frame_id) -> bytes``, appending to a bytearray ``b``."""

    pos = "len(b)"  # the body starts at 4, so 8-byte alignment counts from there
    ALIGN = {2: "b += _Z[len(b) & 1]", 4: "b += _Z[-len(b) & 3]", 8: "b += _Z[(4 - len(b)) & 7]"}

    def __init__(self, defs, classes, checked):
        super().__init__(defs, classes, checked)
        self.args: list[str] = []  # the values packed by the current run
        self.pre: list[str] = []  # statements that must run before it

    def put(self, ch: str, size: int, arg: str, count: int = 1) -> None:
        self.place(size, count)
        self.fmt += ch * count
        self.args.append(arg)

    def flush(self) -> None:
        for line in self.pre:
            self.emit(line)
        self.pre = []
        if self.fmt:
            st = self.const(struct.Struct("<" + self.fmt), "_S")
            self.emit(f"b += {st}.pack({', '.join(self.args)})")
            self.fmt, self.args = "", []

    def local(self, expr: str, to_list: bool = False, n: int | None = None) -> str:
        q = self.tmp("q")
        self.pre.append(f"{q} = {expr}")
        if to_list:
            self.pre.append(f"if {q}.__class__ is _nd: {q} = {q}.tolist()")
        if n is not None:
            self.pre.append(f"if len({q}) != {n}: raise ValueError('expected {n} elements')")
        return q

    def value(self, f: Field, expr: str, path: str, top: bool = False) -> None:
        self.label(path)
        kind = self.kind(f)
        if kind == "prim":
            self.put(*PRIMITIVES[f.base], expr)
        elif kind == "string":
            s = self.tmp("s")
            self.pre.append(f"{s} = {expr}.encode()")
            if f.str_bound is not None:
                lim = f.str_bound
                self.pre.append(f"if len({s}) > {lim}: raise ValueError('over {lim} bytes')")
            self.put("I", 4, f"len({s}) + 1")
            self.flush()
            self.emit(f"b += {s}")
            self.emit("b.append(0)")
            self.unknown()
        elif kind == "time":
            d = self.tmp("d")
            self.pre.append(f"{d} = divmod({expr}, {_NS})")
            self.put("i", 4, f"{d}[0]")
            self.put("I", 4, f"{d}[1]")
        elif kind in ("vector", "array"):
            n = _VECTORS[f.base] if kind == "vector" else f.size
            v = self.local(expr, True, n)
            self.put(*(("d", 8) if kind == "vector" else PRIMITIVES[f.base]), f"*{v}", n)
        elif kind == "seq":
            self.seq(f, expr, path)
        else:
            o = self.local(expr)
            if not self.defs[f.base].fields:
                self.put("B", 1, "0")
            for g in self.defs[f.base].fields:
                gpath = _join(path, g.name)
                if is_header(g, top):
                    self.label(gpath)
                    self.value(Field("stamp", _TIME), "stamp_ns", _join(gpath, "stamp"))
                    self.value(Field("frame_id", "string"), "frame_id", _join(gpath, "frame_id"))
                elif keyword.iskeyword(g.name):
                    self.value(g, f"getattr({o}, {g.name!r})", gpath)
                else:
                    self.value(g, f"{o}.{g.name}", gpath)

    def seq(self, f: Field, expr: str, path: str) -> None:
        prim = f.base in PRIMITIVES
        q = self.local(expr, prim and f.base != "float64", f.size if f.array == "fixed" else None)
        if f.array == "bounded":
            self.pre.append(f"if len({q}) > {f.size}: raise ValueError('over {f.size} elements')")
        if f.array != "fixed":
            self.put("I", 4, f"len({q})")
        self.flush()
        if prim:
            ch, size = PRIMITIVES[f.base]
            self.emit(f"if len({q}):")
            if size == 8:
                self.emit(f"    {self.ALIGN[8]}")
            if ch == "d":
                self.emit(f"    b += _pack_f8({q})")
            elif f.base in _BYTES:
                self.emit(f"    b += bytes({q})")
            else:
                self.emit(f"    b += _pack(f'<{{len({q})}}{ch}', *{q})")
            self.unknown(min(size, 4))  # the count left it 4-aligned; elements keep theirs
            return
        i, e = self.tmp("i"), self.tmp("e")
        self.emit(f"for {i}, {e} in enumerate({q}):" if self.checked else f"for {e} in {q}:")
        self.ind += 1
        self.unknown()
        self.value(f.element, e, f"{path}[{{{i}}}]")
        self.flush()
        self.ind -= 1
        self.unknown()

    def build(self, type_name: str):
        self.emit("b = bytearray(b'\\x00\\x01\\x00\\x00')")
        self.value(Field("", type_name), "o", "", top=True)
        return self.compile(type_name, "def _encode(o, stamp_ns, frame_id):", "return bytes(b)")


class Decoder(Generator):
    """Builds ``_decode(data, p) -> (obj, stamp_ns, frame_id, end)`` reading at ``p``."""

    pos = "p"
    ALIGN = {2: "p += p & 1", 4: "p += -p & 3", 8: "p += (4 - p) & 7"}

    def __init__(self, defs, classes, checked):
        super().__init__(defs, classes, checked)
        self.nvals = 0  # values the current run's unpack returns so far
        self.tv: str | None = None  # the tuple they land in
        self.av: str | None = None  # the array holding the run's vectors
        self.header = ("0", "''")

    def put(self, ch: str, size: int, count: int = 1) -> tuple[str, int]:
        self.place(size, count)
        self.tv = self.tv or self.tmp("t")
        k, self.nvals, self.fmt = self.nvals, self.nvals + count, self.fmt + ch * count
        return self.tv, k

    def put_vector(self, n: int) -> str:
        """A vector's floats are skipped by the unpack and read by one array per run."""
        self.place(8, n)
        off = struct.calcsize("<" + self.fmt)
        if self.av is None:
            self.av, self.av0 = self.tmp("a"), off
        self.fmt += "x" * (8 * n)
        self.av1 = off + 8 * n
        k = (off - self.av0) // 8
        return f"{self.av}[{k}:{k + n}]"

    def flush(self) -> None:
        if self.fmt:
            st = struct.Struct("<" + self.fmt)
            self.emit(f"{self.tv or '_'} = {self.const(st, '_S')}.unpack_from(data, p)")
            if self.av:
                n = (self.av1 - self.av0) // 8
                self.emit(f"{self.av} = _fb(data, '<f8', {n}, p + {self.av0}).copy()")
            self.emit(f"p += {st.size}")
            self.fmt, self.nvals, self.tv, self.av = "", 0, None, None

    def value(self, f: Field, path: str, top: bool = False) -> str:
        """Emit the code that reads one field; return the expression of its value."""
        self.label(path)
        kind = self.kind(f)
        if kind == "prim":
            return "{}[{}]".format(*self.put(*PRIMITIVES[f.base]))
        if kind == "string":
            tv, k = self.put("I", 4)
            self.flush()
            e, s = self.tmp("e"), self.tmp("s")
            self.emit(f"{e} = p + {tv}[{k}]")
            self.emit(f"if {e} <= p or {e} > L or data[{e} - 1]:")
            self.emit(f"    raise ValueError(_bad_string(data, p, {e}))")
            self.emit(f"{s} = data[p:{e} - 1].decode()")
            self.emit(f"p = {e}")
            self.unknown()
            return s
        if kind == "time":
            (t1, k1), (t2, k2) = self.put("i", 4), self.put("I", 4)
            return f"{t1}[{k1}] * {_NS} + {t2}[{k2}]"
        if kind == "vector":
            return self.put_vector(_VECTORS[f.base])
        if kind == "array":
            tv, k = self.put(*PRIMITIVES[f.base], f.size)
            return f"{'bytes' if f.base in _BYTES else 'list'}({tv}[{k}:{k + f.size}])"
        if kind == "seq":
            return self.seq(f, path)
        if not self.defs[f.base].fields:
            self.put("B", 1)
        kws = []
        for g in self.defs[f.base].fields:
            gpath = _join(path, g.name)
            if is_header(g, top):
                self.label(gpath)
                hs = self.value(Field("stamp", _TIME), _join(gpath, "stamp"))
                self.header = (
                    hs,
                    self.value(Field("frame_id", "string"), _join(gpath, "frame_id")),
                )
                continue
            v = self.value(g, gpath)
            kws.append(f"**{{{g.name!r}: {v}}}" if keyword.iskeyword(g.name) else f"{g.name}={v}")
        cls = self.const(self.classes.get(f.base, types.SimpleNamespace), "_C")
        return f"{cls}({', '.join(kws)})"

    def seq(self, f: Field, path: str) -> str:
        n, q = self.tmp("n"), self.tmp("q")
        if f.array == "fixed":
            self.flush()
            self.emit(f"{n} = {f.size}")
        else:
            tv, k = self.put("I", 4)
            self.flush()
            self.emit(f"{n} = {tv}[{k}]")
        if f.base in PRIMITIVES:
            ch, size = PRIMITIVES[f.base]
            if size == 8:
                self.emit(f"if {n}: {self.ALIGN[8]}")
            self.emit(f"if {n} * {size} > L - p: raise ValueError(_bad_count({n}, {size}, L - p))")
            if f.base in _BYTES:
                self.emit(f"{q} = data[p:p + {n}]")
            else:
                self.emit(f"{q} = list(_unpack_from(f'<{{{n}}}{ch}', data, p))")
            self.emit(f"p += {n} * {size}")
            self.unknown(min(size, 4))
            return q
        m = self.min_size(f.element)
        self.emit(f"if {n} * {m} > L - p: raise ValueError(_bad_count({n}, {m}, L - p))")
        i = self.tmp("i")
        self.emit(f"{q} = []")
        self.emit(f"for {i} in range({n}):")
        self.ind += 1
        self.unknown()
        v = self.value(f.element, f"{path}[{{{i}}}]")
        self.flush()
        self.emit(f"{q}.append({v})")
        self.ind -= 1
        self.unknown()
        return q

    def build(self, type_name: str):
        expr = self.value(Field("", type_name), "", top=True)
        self.flush()
        tail = f"return {expr}, {self.header[0]}, {self.header[1]}, p"
        return self.compile(type_name, "def _decode(data, p):\n    L = len(data)", tail)
