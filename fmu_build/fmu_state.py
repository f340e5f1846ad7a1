"""The serialised FMU state of TireRing: a documented, versioned binary format that decodes no code.

``fmi2SerializeFMUstate`` writes, and ``fmi2DeSerializeFMUstate`` reads, this layout (all integers little-endian)::

    offset  size  field
    0       16    magic  b"TIRE-FMU-STATE\\0\\0"
    16      4     format version (u32), currently 1
    20      4     length G of the GUID (u32)
    24      G     GUID of the FMU build that wrote the state (ASCII, as in modelDescription.xml)
    24+G    8     length P of the payload (u64)
    32+G    32    SHA-256 of the payload
    64+G    P     payload: one tagged value (below)

A tagged value is one tag byte and its body:

    ``N`` None, ``T`` True, ``F`` False,
    ``i`` int (i64), ``I`` int beyond 64 bits (u32 length + ASCII decimal),
    ``f`` float (IEEE 754 binary64, bit-exact, NaN payloads included), ``c`` complex (two binary64),
    ``s`` str (u32 length + UTF-8), ``b`` bytes (u32 length + bytes),
    ``l`` list / ``t`` tuple / ``S`` set / ``R`` frozenset (u32 count + values),
    ``d`` dict (u32 count + key/value pairs),
    ``a`` numpy array (dtype string, u8 order 'C'/'F', u32 ndim, ndim x u64 shape, u64 byte count, raw bytes),
    ``g`` numpy scalar (dtype string + raw bytes),
    ``D`` dataclass instance (str: module relative to the FMU's package, ":" qualified name; then a dict of
          its attributes),
    ``P`` named tuple (``typing.NamedTuple`` of the FMU's package: the class name as for ``D``, then a tuple
          of its field values).

Only these types are written and read; numpy dtypes are limited to booleans, integers, floats and complex
numbers (no object arrays).  A dataclass is restored only if its class is already imported from the FMU's
own package and is a dataclass; it is rebuilt without calling ``__init__`` (attributes set directly); a
named tuple likewise with ``tuple.__new__``; so decoding runs no code of the state.  Anything else -- wrong magic, another format version, another build's
GUID, a truncated or corrupted payload (checksum), an unknown tag, a class not allowed -- raises
:class:`StateFormatError` with the reason, and the FMU returns fmi2Error with that message.
"""

from __future__ import annotations

import dataclasses
import hashlib
import struct
import sys

import numpy as np

MAGIC = b"TIRE-FMU-STATE\0\0"
FORMAT_VERSION = 1
_MAX_DEPTH = 64
_DTYPE_KINDS = "biufc"


class StateFormatError(ValueError):
    """Bytes that are not a valid state of this FMU build (the message says why)."""


# ---- encoding -------------------------------------------------------------------------------------------------
def _u32(n: int) -> bytes:
    return struct.pack("<I", n)


def _u64(n: int) -> bytes:
    return struct.pack("<Q", n)


def _text(s: str) -> bytes:
    raw = s.encode("utf-8", "surrogatepass")
    return _u32(len(raw)) + raw


def _check_dtype(dtype: np.dtype) -> str:
    if dtype.kind not in _DTYPE_KINDS or dtype.fields is not None or dtype.subdtype is not None:
        raise StateFormatError(f"numpy dtype {dtype} cannot be serialised (only bool/int/float/complex)")
    if dtype.byteorder == ">":
        dtype = dtype.newbyteorder("<")
    return dtype.str


def _scalar(obj) -> bytes:
    """Tagged None, bool, int, float, complex, str or bytes."""
    t = type(obj)
    if obj is None:
        return b"N"
    if t is bool:
        return b"T" if obj else b"F"
    if t is int:
        return b"i" + struct.pack("<q", obj) if -2 ** 63 <= obj < 2 ** 63 else b"I" + _text(str(obj))
    if t is float:
        return b"f" + struct.pack("<d", obj)
    if t is complex:
        return b"c" + struct.pack("<dd", obj.real, obj.imag)
    if t is str:
        return b"s" + _text(obj)
    return b"b" + _u32(len(obj)) + obj


def _numpy(obj) -> bytes:
    """Tagged numpy array (raw bytes in C or Fortran order) or numpy scalar."""
    dtype = _check_dtype(obj.dtype)
    if isinstance(obj, np.ndarray):
        order = "F" if obj.flags.f_contiguous and not obj.flags.c_contiguous else "C"
        raw = obj.astype(dtype, copy=False).tobytes(order=order)
        return (b"a" + _text(dtype) + order.encode() + _u32(obj.ndim) + b"".join(_u64(n) for n in obj.shape)
                + _u64(len(raw)) + raw)
    raw = np.asarray(obj).astype(dtype).tobytes()
    return b"g" + _text(dtype) + _u32(len(raw)) + raw


class _Encoder:
    def __init__(self, package: str):
        self.package = package
        self.out: list[bytes] = []

    def value(self, obj, depth: int = 0) -> None:
        """Append the tagged encoding of ``obj`` (see the module docstring)."""
        if depth > _MAX_DEPTH:
            raise StateFormatError("state nested too deeply")
        t = type(obj)
        if obj is None or t in (bool, int, float, complex, str, bytes):
            self.out.append(_scalar(obj))
        elif isinstance(obj, tuple) and hasattr(t, "_fields") and t.__module__ != "builtins":
            self.out.append(b"P" + _text(self._class_name(t)))
            self.value(tuple(obj), depth + 1)
        elif t in (list, tuple, set, frozenset):
            items = list(obj)
            self.out.append({list: b"l", tuple: b"t", set: b"S", frozenset: b"R"}[t] + _u32(len(items)))
            for item in items:
                self.value(item, depth + 1)
        elif t is dict:
            self.out.append(b"d" + _u32(len(obj)))
            for key, item in obj.items():
                self.value(key, depth + 1)
                self.value(item, depth + 1)
        elif t is np.ndarray or (isinstance(obj, np.generic) and t.__module__ == "numpy"):
            self.out.append(_numpy(obj))
        elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            attrs = dict(vars(obj)) if hasattr(obj, "__dict__") else {
                f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
            self.out.append(b"D" + _text(self._class_name(t)))
            self.value(attrs, depth + 1)
        else:
            raise StateFormatError(f"a value of type {t.__module__}.{t.__qualname__} cannot be serialised")

    def _class_name(self, t: type) -> str:
        """``module relative to the FMU's package:qualified name`` of a class of the FMU's own package."""
        return self._own(t)[len(self.package):] + ":" + t.__qualname__

    def _own(self, t: type) -> str:
        """The module of a class of the FMU's own package (StateFormatError for any other class)."""
        module = t.__module__
        if not (module == self.package or module.startswith(self.package + ".")):
            raise StateFormatError(f"class {module}.{t.__qualname__} is not from the FMU's package")
        return module


def encode_state(obj, guid: str, package: str) -> bytes:
    """Serialise ``obj`` (types of the module docstring) for the FMU build ``guid`` whose package is ``package``.

    Raises:
        StateFormatError: ``obj`` contains a type the format does not carry.
    """
    enc = _Encoder(package)
    enc.value(obj)
    payload = b"".join(enc.out)
    g = guid.encode("ascii")
    return MAGIC + _u32(FORMAT_VERSION) + _u32(len(g)) + g + _u64(len(payload)) + hashlib.sha256(payload).digest() \
        + payload


# ---- decoding -------------------------------------------------------------------------------------------------
class _Decoder:
    def __init__(self, data: bytes, package: str):
        self.data = memoryview(data)
        self.pos = 0
        self.package = package

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > len(self.data):
            raise StateFormatError(f"payload truncated at byte {self.pos} (needs {n} more)")
        chunk = self.data[self.pos:self.pos + n].tobytes()
        self.pos += n
        return chunk

    def u32(self) -> int:
        return struct.unpack("<I", self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack("<Q", self.take(8))[0]

    def text(self) -> str:
        try:
            return self.take(self.u32()).decode("utf-8", "surrogatepass")
        except UnicodeDecodeError as exc:
            raise StateFormatError(f"bad UTF-8 text in the payload: {exc}") from None

    def count(self) -> int:
        n = self.u32()
        if n > len(self.data) - self.pos:  # every item takes at least one byte
            raise StateFormatError(f"item count {n} exceeds the payload")
        return n

    def dtype(self) -> np.dtype:
        text = self.text()
        try:
            dtype = np.dtype(text)
        except TypeError:
            raise StateFormatError(f"unknown numpy dtype {text!r}") from None
        if dtype.kind not in _DTYPE_KINDS or dtype.fields is not None or dtype.subdtype is not None:
            raise StateFormatError(f"numpy dtype {text!r} is not allowed")
        return dtype

    def value(self, depth: int = 0):
        """Decode one tagged value (see the module docstring)."""
        if depth > _MAX_DEPTH:
            raise StateFormatError("payload nested too deeply")
        tag = self.take(1)
        if tag in (b"N", b"T", b"F", b"i", b"I", b"f", b"c", b"s", b"b"):
            return self.scalar(tag)
        if tag in (b"l", b"t", b"S", b"R"):
            items = [self.value(depth + 1) for _ in range(self.count())]
            try:
                return {b"l": list, b"t": tuple, b"S": set, b"R": frozenset}[tag](items)
            except TypeError as exc:  # an unhashable set member
                raise StateFormatError(f"bad set in the payload: {exc}") from None
        if tag == b"d":
            out = {}
            for _ in range(self.count()):
                key = self.value(depth + 1)
                try:
                    out[key] = self.value(depth + 1)
                except TypeError as exc:
                    raise StateFormatError(f"unhashable dict key in the payload: {exc}") from None
            return out
        if tag == b"a":
            return self.array()
        if tag == b"g":
            dtype = self.dtype()
            raw = self.take(self.u32())
            if len(raw) != dtype.itemsize:
                raise StateFormatError(f"numpy scalar of dtype {dtype} cannot have {len(raw)} bytes")
            return np.frombuffer(raw, dtype=dtype)[0]
        if tag in (b"D", b"P"):
            return self.instance(tag, depth)
        raise StateFormatError(f"unknown tag {tag!r} at byte {self.pos - 1}")

    def scalar(self, tag: bytes):
        """None, bool, int, float, complex, str or bytes after its tag."""
        if tag in (b"N", b"T", b"F"):
            return {b"N": None, b"T": True, b"F": False}[tag]
        if tag == b"i":
            return struct.unpack("<q", self.take(8))[0]
        if tag == b"I":
            text = self.text()
            if not text.lstrip("-").isdigit():
                raise StateFormatError(f"bad integer {text[:40]!r}")
            return int(text)
        if tag == b"f":
            return struct.unpack("<d", self.take(8))[0]
        if tag == b"c":
            re_, im = struct.unpack("<dd", self.take(16))
            return complex(re_, im)
        if tag == b"s":
            return self.text()
        return self.take(self.u32())

    def array(self) -> np.ndarray:
        """A numpy array after its tag: dtype, order, shape and exactly the raw bytes they imply."""
        dtype = self.dtype()
        order = self.take(1).decode("ascii", "replace")
        if order not in ("C", "F"):
            raise StateFormatError(f"bad array order {order!r}")
        ndim = self.u32()
        if ndim > 32:
            raise StateFormatError(f"array of {ndim} dimensions")
        shape = tuple(self.u64() for _ in range(ndim))
        nbytes = self.u64()
        size = 1
        for n in shape:
            size *= n
        if nbytes != size * dtype.itemsize:
            raise StateFormatError(f"array of shape {shape} and dtype {dtype} cannot have {nbytes} bytes")
        raw = self.take(nbytes)
        return np.frombuffer(raw, dtype=dtype).reshape(shape, order=order).copy(order=order)

    def instance(self, tag: bytes, depth: int):
        """A dataclass (``D``) or named tuple (``P``) of the FMU's package, rebuilt without running its code."""
        if tag == b"P":
            cls = self.own_class(self.text(), named_tuple=True)
            values = self.value(depth + 1)
            if type(values) is not tuple or len(values) != len(cls._fields):
                raise StateFormatError(f"bad fields of {cls.__qualname__}")
            return tuple.__new__(cls, values)
        cls = self.dataclass(self.text())
        attrs = self.value(depth + 1)
        if type(attrs) is not dict or not all(type(k) is str for k in attrs):
            raise StateFormatError(f"bad attributes of {cls.__qualname__}")
        missing = {f.name for f in dataclasses.fields(cls)} - set(attrs)
        if missing:
            raise StateFormatError(f"{cls.__qualname__} lacks the fields {sorted(missing)}")
        obj = object.__new__(cls)
        for key, item in attrs.items():
            object.__setattr__(obj, key, item)
        return obj

    def dataclass(self, name: str) -> type:
        return self.own_class(name, named_tuple=False)

    def own_class(self, name: str, named_tuple: bool) -> type:
        module_rel, sep, qualname = name.partition(":")
        obj = None
        if sep and qualname and (module_rel == "" or module_rel.startswith(".")):
            obj = sys.modules.get(self.package + module_rel)  # imported modules only: decoding imports nothing
            for part in qualname.split("."):
                obj = getattr(obj, part, None) if obj is not None else None
        if named_tuple:
            if not (isinstance(obj, type) and issubclass(obj, tuple) and hasattr(obj, "_fields")):
                raise StateFormatError(f"class {name!r} is not a named tuple of the FMU's package")
        elif not (isinstance(obj, type) and dataclasses.is_dataclass(obj)):
            raise StateFormatError(f"class {name!r} is not a dataclass of the FMU's package")
        return obj


def decode_state(data: bytes, guid: str, package: str):
    """Check and decode bytes written by :func:`encode_state` for the same FMU build.

    Args:
        data: the serialised state.
        guid: this FMU build's GUID; a state of another build is refused.
        package: the FMU's package name (dataclasses are looked up in it).

    Raises:
        StateFormatError: the bytes are not a valid state of this build (the message says why).
    """
    data = bytes(data)
    if not data.startswith(MAGIC):
        raise StateFormatError("not a serialised TireRing FMU state (wrong magic bytes)")
    dec = _Decoder(data, package)
    dec.pos = len(MAGIC)
    try:
        version = dec.u32()
        if version != FORMAT_VERSION:
            raise StateFormatError(f"state format version {version}, this FMU reads version {FORMAT_VERSION}")
        written_by = dec.take(dec.u32()).decode("ascii", "replace")
        if written_by != guid:
            raise StateFormatError(f"the state was written by another FMU build (GUID {written_by}, this FMU is "
                                   f"{guid})")
        length = dec.u64()
        digest = dec.take(32)
    except StateFormatError as exc:
        if "truncated" in str(exc):
            raise StateFormatError("truncated state header") from None
        raise
    payload = data[dec.pos:]
    if len(payload) != length:
        raise StateFormatError(f"payload of {len(payload)} bytes, the header says {length} (truncated or padded)")
    if hashlib.sha256(payload).digest() != digest:
        raise StateFormatError("payload checksum (SHA-256) mismatch: the state is corrupted")
    body = _Decoder(payload, package)
    obj = body.value()
    if body.pos != len(payload):
        raise StateFormatError(f"{len(payload) - body.pos} bytes after the payload's value")
    return obj


class SlaveStateCalls:
    """The FMU-state calls of a slave of the native layer (``fmu_build/native/fmi2_python.c``), in this format.

    A snapshot is encoded at once (it cannot change later): ``{"format": STATE_FORMAT, "mode", "last_successful_time",
    STATE_KEY: inner.get_state()}`` with the build's GUID and package.  A restore that fails leaves the slave as it
    was (rolled back) and returns fmi2Error with the reason.  Subclasses set :attr:`STATE_FORMAT`, :attr:`STATE_KEY`
    and the attributes ``guid``, ``package``, ``_state_owner`` (the object with ``get_state``/``set_state``) and the
    method ``_error(message) -> int``.  Status codes are fmi2Status' (0 OK, 3 Error).
    """

    STATE_FORMAT = ""
    STATE_KEY = ""

    def _decoded(self, data: bytes):
        state = decode_state(data, self.guid, self.package)
        if not (isinstance(state, dict) and state.get("format") == self.STATE_FORMAT and self.STATE_KEY in state):
            raise StateFormatError(f"the payload is not a {self.STATE_FORMAT} state")
        return state

    def get_fmu_state(self, mode: int, last_successful_time: float):
        """Snapshot of the slave, with the native layer's ``mode`` and last successful time: (status, bytes)."""
        try:
            return 0, encode_state({"format": self.STATE_FORMAT, "mode": mode,
                                    "last_successful_time": last_successful_time,
                                    self.STATE_KEY: self._state_owner.get_state()}, self.guid, self.package)
        except StateFormatError as exc:
            return self._error(f"fmi2GetFMUstate: {exc}"), None

    def set_fmu_state(self, snapshot: bytes):
        """Restore a snapshot; on failure the slave is left as it was. Returns (status, mode, time)."""
        try:
            state = self._decoded(snapshot)
            mode, when, inner = int(state["mode"]), float(state["last_successful_time"]), state[self.STATE_KEY]
        except (StateFormatError, KeyError, TypeError, ValueError) as exc:
            return self._error(f"fmi2SetFMUstate: {exc}"), 0, 0.0
        owner = self._state_owner
        before = owner.get_state()
        try:
            owner.set_state(inner)
        except Exception as exc:  # a structurally wrong state of this build: roll back, stay usable
            owner.set_state(before)
            return self._error(f"fmi2SetFMUstate: the state does not fit this slave ({type(exc).__name__}: {exc})"), 0, 0.0
        return 0, mode, when

    def serialize_fmu_state(self, snapshot: bytes):
        return 0, snapshot

    def deserialize_fmu_state(self, data: bytes):
        """Check the bytes completely before accepting them as a state: (status, bytes or None)."""
        try:
            self._decoded(data)
        except StateFormatError as exc:
            return self._error(f"fmi2DeSerializeFMUstate: {exc}"), None
        return 0, bytes(data)
