"""Exact, fast CDR codec for ROS 2 messages, generic over ``.msg`` definitions (ROS-free).

API: ``codec(type_name, classes=None, share_roots=None) -> Codec`` (cached), ``Codec`` with
``type_name``, ``fields``, ``constants``, ``has_header``, ``encode(obj, *, stamp_ns=0,
frame_id="") -> bytes``, ``decode(data)``, ``decode_with_header(data) -> (obj, stamp_ns,
frame_id)``; ``normalize_padding(type_name, data)``; ``message_fields(type_name)``;
``CdrError`` (a ValueError) for bad data or unencodable values.

Wire format (what rmw_fastrtps in ROS 2 Jazzy puts on the wire and rosbag2 stores; plain
CDR / XCDR1, little endian): a 4-byte encapsulation header ``00 01 00 00``, then the body.
Every primitive is aligned to its own size (1, 2, 4, 8) counted from the start of the body
(byte 4 of the data). A string is a uint32 length that counts the terminating NUL, the UTF-8
bytes, the NUL. A sequence is a uint32 count, then its elements (an empty sequence adds no
padding for its element type). A fixed array ``T[N]`` has no count. A nested message is its
fields inline, with no alignment of its own beyond its first member's; a message without
fields is one uint8 0 (rosidl's ``structure_needs_at_least_one_member``). Constants and
default values never reach the wire. Every padding byte is zero.

Length rule: the exact body length, with *no* trailing padding to a multiple of 4. Evidence
(rosbags 0.11.9, mcap-ros2-support 0.6.0, rclpy 7.1 with rmw_fastrtps_cpp): rosbags'
``Typestore.serialize_cdr`` (the reference this codec is byte-identical to) gives 17 bytes for
a ``std_msgs/Header`` with an empty frame_id and 5 for a ``std_msgs/UInt8``; the
mcap-ros2-support writer gives the same, and so do messages taken raw from a live Fast DDS
subscription (what ``ros2 bag record`` stores). Only ``rclpy.serialization.serialize_message``
differs: for fixed-size types it returns its worst-case buffer rounded up to 4 (8 bytes for
UInt8) and it leaves padding bytes uninitialised. rosbags' ``deserialize_cdr`` accepts at
most 3 bytes after the body; the mcap-ros2-support reader ignores what follows the body.
:meth:`Codec.decode` accepts up to 3 trailing zero bytes (padding to a multiple of 4) and
rejects anything else; :func:`normalize_padding` drops whatever follows the body.

Python value forms (the project's plain contract dataclasses use them):

* ``geometry_msgs/Vector3`` and ``Point``: any sequence of 3 floats; ``Quaternion``: 4, in
  the order x, y, z, w. Decoded as numpy float64 arrays of shape (3,) / (4,); the vectors of
  one run of fixed-size fields are writable views into one new array (never shared between
  messages, never overlapping).
* ``builtin_interfaces/Time``: int nanoseconds (sec = ns // 10**9, nanosec = ns % 10**9).
* a top-level ``std_msgs/Header header`` is not part of the Python object: pass ``stamp_ns``
  and ``frame_id`` to :meth:`Codec.encode` (ignored for a type without one), get them back
  from :meth:`Codec.decode_with_header`. Anywhere else a Header is an ordinary message.
* any other message: an object whose attributes are named like its fields; decoded by
  calling the class bound to its type in ``classes`` with one keyword argument per field
  (dataclasses work; other fields need defaults), else as a ``types.SimpleNamespace``.
  Binding a class to Vector3, Point, Quaternion or Time replaces their special form.
* bool, integers (``char`` and ``byte`` are unsigned 8-bit; rosbags reads ``byte`` as int8),
  float32/float64, string: Python bool, int, float, str. float64 round-trips bit for bit,
  NaN payloads included; float32 is IEEE single. ``string<=N`` bounds the UTF-8 bytes, and
  ``T[<=N]`` the count, on encode.
* sequences and fixed arrays: any sequence (list, tuple, 1-D ndarray; ``bytes`` for uint8)
  on encode; decoded as ``bytes`` for uint8, byte and char elements and as a ``list`` of the
  element's form for all others.

Speed: a codec compiles one encoder and one decoder from generated Python source, nested
types inlined. Runs of fixed-size fields whose relative alignment is known when the code is
generated (from the start of the body, or from a run-time alignment point, up to the next
string or sequence) become one ``struct`` call. Errors are located by an unmerged variant of
the code that tracks the field path; it is built only when the fast path fails.
"""

from __future__ import annotations

import dataclasses

from .cdr_gen import CdrError, Decoder, Encoder, Generator, is_header
from .msgdef import MessageDefinitionError, load, normalize_type
from .msgdef import share_roots as _share_roots

__all__ = ["CdrError", "Codec", "MessageDefinitionError", "codec", "message_fields"]
__all__ += ["normalize_padding"]


def _check_classes(defs, classes, root: str) -> None:
    """A bound dataclass must take every field of its message and default all others."""
    for tn, cls in classes.items():
        if tn not in defs or not dataclasses.is_dataclass(cls):
            continue
        names = {f.name for f in defs[tn].fields if not is_header(f, tn == root)}
        init = {f.name: f for f in dataclasses.fields(cls) if f.init}
        nodefault = {n for n, f in init.items() if f.default is f.default_factory}  # both MISSING
        missing, extra = sorted(names - init.keys()), sorted(nodefault - names)
        if missing or extra:
            raise TypeError(
                f"{cls.__name__} cannot be bound to {tn}: it takes no {missing or '-'}, and "
                f"{extra or '-'} are not in the message and have no default"
            )


class Codec:
    """Encoder and decoder of one message type (see the module docstring for value forms).

    ``classes`` maps ``pkg/msg/Type`` (or ``pkg/Type``) to the class a decoded message of
    that type is built with; ``share_roots`` lists the directories holding ``<pkg>/msg/``
    (default ``<sys.prefix>/share``). Prefer :func:`codec`, which caches.
    """

    def __init__(self, type_name: str, classes=None, share_roots=None):
        self.type_name = normalize_type(type_name)
        self._defs = load(self.type_name, share_roots)
        self._classes = {normalize_type(k): v for k, v in (classes or {}).items()}
        d = self._defs[self.type_name]
        self.fields = [(f.name, f.type_str) for f in d.fields]
        self.constants = dict(d.constants)
        self.has_header = any(is_header(f, True) for f in d.fields)
        _check_classes(self._defs, self._classes, self.type_name)
        self._enc = Encoder(self._defs, self._classes, False).build(self.type_name)
        self._dec = Decoder(self._defs, self._classes, False).build(self.type_name)
        self._checked: dict = {}

    def __repr__(self) -> str:
        return f"Codec({self.type_name!r})"

    def _fail(self, gen: type[Generator], exc: Exception, *args):
        fn = self._checked.get(gen)
        if fn is None:
            fn = self._checked[gen] = gen(self._defs, self._classes, True).build(self.type_name)
        fn(*args)  # raises a located CdrError
        raise CdrError(f"{self.type_name}: {exc!r}", type_name=self.type_name) from exc

    def encode(self, obj, *, stamp_ns: int = 0, frame_id: str = "") -> bytes:
        """The canonical CDR bytes of ``obj`` (the header from ``stamp_ns``, ``frame_id``)."""
        try:
            return self._enc(obj, stamp_ns, frame_id)
        except Exception as exc:
            self._fail(Encoder, exc, obj, stamp_ns, frame_id)

    def decode(self, data) -> object:
        """The value of a CDR payload (without its top-level header)."""
        return self._decode(data, True)[0]

    def decode_with_header(self, data) -> tuple:
        """``(value, stamp_ns, frame_id)``; ``(value, 0, "")`` for a type without header."""
        return self._decode(data, True)

    def _decode(self, data, strict: bool) -> tuple:
        if data.__class__ is not bytes:
            data = bytes(data)
        if data[:2] != b"\x00\x01" or len(data) < 4 or data[2] or data[3] > 3:
            what = "big-endian CDR is not supported" if data[:2] == b"\x00\x00" else "not CDR_LE"
            msg = f"{self.type_name}: bad encapsulation header {data[:4].hex(' ')} ({what})"
            raise CdrError(msg, type_name=self.type_name, offset=0)
        try:
            obj, stamp, frame, p = self._dec(data, 4)
        except Exception as exc:
            self._fail(Decoder, exc, data, 4)
        if strict and p != len(data) and (len(data) - p > -p & 3 or data[p:].strip(b"\0")):
            msg = f"{self.type_name}: {len(data) - p} trailing byte(s) at byte offset {p}, after"
            msg += " the message (only zero padding to a multiple of 4 may follow it)"
            raise CdrError(msg, type_name=self.type_name, offset=p)
        return obj, stamp, frame


_CACHE: dict = {}


def codec(type_name: str, classes=None, share_roots=None) -> Codec:
    """The cached :class:`Codec` for ``type_name`` with that class binding and share roots."""
    bound = frozenset((normalize_type(k), v) for k, v in (classes or {}).items())
    key = (normalize_type(type_name), bound, _share_roots(share_roots))
    c = _CACHE.get(key)
    if c is None:
        c = _CACHE[key] = Codec(type_name, classes, share_roots)
    return c


def normalize_padding(type_name: str, data, share_roots=None) -> bytes:
    """The canonical bytes of a CDR payload of ``type_name`` produced elsewhere.

    Padding bytes become zero, bools 0/1, and whatever follows the body (rclpy's worst-case
    buffer tail, XCDR padding) is dropped; the values are unchanged.
    """
    c = codec(type_name, share_roots=share_roots)
    obj, stamp_ns, frame_id = c._decode(data, False)
    return c.encode(obj, stamp_ns=stamp_ns, frame_id=frame_id)


def message_fields(type_name: str, share_roots=None) -> list[tuple[str, str]]:
    """``(name, type)`` of every field of ``type_name``, in wire order (no constants)."""
    d = load(type_name, share_roots)[normalize_type(type_name)]
    return [(f.name, f.type_str) for f in d.fields]
