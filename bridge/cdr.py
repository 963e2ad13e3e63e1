"""Plain CDR (little-endian, XCDR1, as ROS 2 sends it) for the few message layouts of the bus, without rosbags.

rosbags builds one Python object per nested message and field on every call, which costs ~10-25 us per message; the
bus sends seven messages per control period. These writers produce exactly rosbags' bytes (tested byte for byte in
tests/bridge/test_cdr.py); the readers parse only the canonical layout and raise :class:`NotCanonical` for anything
else (big-endian, truncated, trailing bytes, a string without its terminating NUL, ...), so that bridge/codecs.py can
hand such a payload to rosbags, whose verdict stands. Alignment counts from the end of the 4-byte encapsulation
header, as in CDR.
"""

from __future__ import annotations

import functools
import struct

import numpy as np

LITTLE_ENDIAN = b"\x00\x01\x00\x00"

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
AFTER_STAMP = len(LITTLE_ENDIAN) + _STAMP.size  # where a stamped message's header goes on after its stamp


class NotCanonical(Exception):
    """The fast reader cannot take this payload; the full deserialiser decides."""


class Writer:
    __slots__ = ("buf",)

    def __init__(self) -> None:
        self.buf = bytearray(LITTLE_ENDIAN)

    def align(self, n: int) -> None:
        pad = -(len(self.buf) - 4) % n
        if pad:
            self.buf += bytes(pad)

    def u8(self, value: int) -> None:
        self.buf.append(value)

    def u32(self, value: int) -> None:
        self.align(4)
        self.buf += _U32.pack(value)

    def stamp(self, ns: int) -> None:
        sec, nanosec = divmod(int(ns), 1_000_000_000)
        self.align(4)
        self.buf += _STAMP.pack(sec, nanosec)

    def string(self, text: str) -> None:
        self.utf8(text.encode())

    def utf8(self, raw: bytes) -> None:
        """A string from its UTF-8 bytes (without the terminating NUL, which this adds)."""
        self.u32(len(raw) + 1)
        self.buf += raw
        self.buf.append(0)

    def header(self, ns: int, frame: str) -> None:
        self.stamp(ns)
        self.string(frame)

    def f64_array(self, values) -> None:
        """A fixed-size float64 array (no length)."""
        self.align(8)
        self.buf += np.ascontiguousarray(values, dtype="<f8").tobytes()

    def f64_sequence(self, values) -> None:
        arr = np.ascontiguousarray(values, dtype="<f8").reshape(-1)
        self.u32(arr.size)
        if arr.size:
            self.align(8)
            self.buf += arr.tobytes()

    def u8_sequence(self, data) -> None:
        view = memoryview(data).cast("B")
        self.u32(view.nbytes)
        self.buf += view

    def strings(self, texts) -> None:
        self.u32(len(texts))
        self.buf += strings_blob(tuple(texts))  # starts 4-aligned, right after the count


def stamped(ns: int, *parts: bytes) -> bytearray:
    """A message that starts with a stamp (every stamped header does): the stamp, then ``parts`` as they are (the
    constant rest of a layout, made once by a Writer, and the packed values). Several times faster than writing it
    field by field, for the messages of every control period."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    buf = bytearray(LITTLE_ENDIAN)
    buf += _STAMP.pack(sec, nanosec)
    for part in parts:
        buf += part
    return buf


def string_message(raw: bytes) -> bytearray:
    """A message whose only field is a string (std_msgs/msg/String), from its UTF-8 bytes (without a NUL)."""
    out = Writer()
    out.utf8(raw)
    return out.buf


@functools.lru_cache(maxsize=8)
def strings_blob(texts: tuple[str, ...]) -> bytes:
    """The CDR of the strings of a sequence, after its count (its alignment is that of the count: 4)."""
    out = Writer()
    for text in texts:
        out.string(text)
    return bytes(out.buf[4:])


class Reader:
    __slots__ = ("data", "pos")

    def __init__(self, data: bytes) -> None:
        if data[:4] != LITTLE_ENDIAN:
            raise NotCanonical("not little-endian CDR")
        self.data = data
        self.pos = 4

    def align(self, n: int) -> None:
        self.pos += -(self.pos - 4) % n

    def u8(self) -> int:
        if self.pos >= len(self.data):
            raise NotCanonical("truncated")
        value = self.data[self.pos]
        self.pos += 1
        return value

    def u32(self) -> int:
        self.align(4)
        try:
            value = _U32.unpack_from(self.data, self.pos)[0]
        except struct.error:
            raise NotCanonical("truncated") from None
        self.pos += 4
        return value

    def stamp(self) -> tuple[int, int]:
        self.align(4)
        try:
            sec, nanosec = _STAMP.unpack_from(self.data, self.pos)
        except struct.error:
            raise NotCanonical("truncated") from None
        self.pos += 8
        return sec, nanosec

    def string(self) -> str:
        n = self.u32()
        end = self.pos + n
        if n == 0 or end > len(self.data) or self.data[end - 1] != 0:
            raise NotCanonical("bad string")
        try:
            text = bytes(self.data[self.pos : end - 1]).decode()
        except UnicodeDecodeError:
            raise NotCanonical("bad string") from None
        if "\x00" in text:
            raise NotCanonical("bad string")
        self.pos = end
        return text

    def f64_array(self, n: int) -> np.ndarray:
        self.align(8)
        end = self.pos + 8 * n
        if end > len(self.data):
            raise NotCanonical("truncated")
        values = np.frombuffer(self.data, dtype="<f8", count=n, offset=self.pos)
        self.pos = end
        return values

    def f64_sequence(self) -> np.ndarray:
        n = self.u32()
        if n == 0:
            return np.empty(0)
        return self.f64_array(n)

    def u8_sequence(self) -> np.ndarray:
        n = self.u32()
        end = self.pos + n
        if end > len(self.data):
            raise NotCanonical("truncated")
        values = np.frombuffer(self.data, dtype=np.uint8, count=n, offset=self.pos)
        self.pos = end
        return values

    def strings(self, expected: tuple[str, ...] = ()) -> list[str]:
        """A sequence of strings; ``expected``: the usual content, recognised by its bytes without parsing it."""
        n = self.u32()
        if expected and n == len(expected):
            blob = strings_blob(expected)
            if self.data[self.pos : self.pos + len(blob)] == blob:
                self.pos += len(blob)
                return list(expected)
        if n > len(self.data):
            raise NotCanonical("bad sequence length")
        return [self.string() for _ in range(n)]

    def end(self) -> None:
        if self.pos != len(self.data):
            raise NotCanonical("trailing bytes")
