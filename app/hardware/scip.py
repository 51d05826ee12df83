"""SCIP 2.0 (Hokuyo URG series) as pure functions: checksums, encodings, line and reply parsing.

Everything here works on bytes and raises :class:`~app.hardware.errors.ProtocolError` on
anything the protocol does not allow, so the parsers can be fuzzed without a device
(``hardware.md`` §1). The driver (:mod:`app.hardware.hokuyo`) and the emulator
(:mod:`app.hardware.emulate.utm30lx`) share these functions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.hardware.errors import ProtocolError

#: Data lines carry at most this many encoded characters before their sum char.
DATA_LINE_CHARS = 64
#: The 24-bit millisecond clock wraps here.
CLOCK_WRAP = 1 << 24

#: UTM-30LX distance error codes (values under DMIN), ``hardware.md`` §1.8.
ERROR_CODES: dict[int, str] = {
    1: "no object in range",
    2: "object too near",
    3: "measurement error (interference)",
    4: "object out of range (near end)",
    5: "other error",
}

#: What a few statuses mean (per-command codes 01..07 are in the command's own table).
STATUS_TEXT: dict[str, str] = {
    "00": "OK",
    "99": "scan data",
    "0A": "unable to create transmission data",
    "0B": "buffer shortage or command repeated",
    "0C": "insufficient parameters",
    "0D": "undefined command",
    "0E": "undefined command",
    "0F": "insufficient parameters",
    "0G": "string characters exceed 16 letters",
    "0H": "string characters contain invalid letters",
    "0I": "sensor in firmware update mode",
    "10": "laser is off",
}


def status_text(status: str) -> str:
    """A short human text for a SCIP status (``'50'..'98'``: hardware trouble)."""
    if status in STATUS_TEXT:
        return STATUS_TEXT[status]
    if status.isdigit() and 50 <= int(status) <= 98:
        return "hardware trouble"
    if status.isdigit() and 21 <= int(status) <= 49:
        return "processing stopped to verify an error"
    return "error"


def checksum(payload: bytes) -> int:
    """The SCIP sum char of ``payload``: ``(sum & 0x3F) + 0x30``."""
    return (sum(payload) & 0x3F) + 0x30


def encode(value: int, nchars: int) -> bytes:
    """Encode ``value`` in ``nchars`` (2, 3 or 4) 6-bit characters, MSB first."""
    if not 0 <= value < (1 << (6 * nchars)):
        raise ValueError(f"{value} does not fit in {nchars} SCIP characters")
    return bytes(((value >> (6 * (nchars - 1 - i))) & 0x3F) + 0x30 for i in range(nchars))


def decode(chars: bytes) -> int:
    """Decode 6-bit SCIP characters (MSB first) into an integer.

    Raises:
        ProtocolError: a character outside ``0x30..0x6F``.
    """
    value = 0
    for c in chars:
        if not 0x30 <= c <= 0x6F:
            raise ProtocolError(f"laser: character {c:#04x} is not a SCIP encoded value")
        value = (value << 6) | (c - 0x30)
    return value


def encode_values(values: np.ndarray, nchars: int) -> bytes:
    """Encode an array of non-negative integers, ``nchars`` characters each (vectorised)."""
    v = np.clip(np.asarray(values, dtype=np.int64), 0, (1 << (6 * nchars)) - 1)
    shifts = 6 * np.arange(nchars - 1, -1, -1)
    chars = ((v[:, None] >> shifts[None, :]) & 0x3F) + 0x30
    return chars.astype(np.uint8).tobytes()


def decode_values(payload: bytes, nchars: int) -> np.ndarray:
    """Decode a concatenated payload into ``len(payload) // nchars`` integers (vectorised).

    Raises:
        ProtocolError: the length is not a multiple of ``nchars`` or a character is invalid.
    """
    if len(payload) % nchars:
        raise ProtocolError(f"laser: {len(payload)} data characters is not a whole number of "
                            f"{nchars}-character values")
    raw = np.frombuffer(payload, dtype=np.uint8).astype(np.int64)
    if raw.size and (raw.min() < 0x30 or raw.max() > 0x6F):
        raise ProtocolError("laser: data holds a character that is not a SCIP encoded value")
    groups = (raw - 0x30).reshape(-1, nchars)
    shifts = 6 * np.arange(nchars - 1, -1, -1)
    return (groups << shifts[None, :]).sum(axis=1).astype(np.int64)


# --- lines the sensor sends ----------------------------------------------------------------

def status_line(status: str) -> bytes:
    """``'00'`` -> ``b'00P\\n'``."""
    b = status.encode("ascii")
    return b + bytes([checksum(b)]) + b"\n"


def info_line(key: str, value: str) -> bytes:
    """``('DMIN', '23')`` -> ``b'DMIN:23;7\\n'`` (the ``;`` is not summed)."""
    b = f"{key}:{value}".encode("ascii")
    return b + b";" + bytes([checksum(b)]) + b"\n"


def timestamp_line(stamp: int) -> bytes:
    """The 4-character timestamp line of a scan reply (24-bit milliseconds)."""
    b = encode(stamp % CLOCK_WRAP, 4)
    return b + bytes([checksum(b)]) + b"\n"


def data_block(payload: bytes) -> bytes:
    """Split an encoded payload into lines of at most 64 chars, each with its sum and LF."""
    out = bytearray()
    for i in range(0, len(payload), DATA_LINE_CHARS):
        part = payload[i:i + DATA_LINE_CHARS]
        out += part + bytes([checksum(part)]) + b"\n"
    return bytes(out)


# --- parsing what the sensor sends ---------------------------------------------------------

def check_line(line: bytes) -> bytes:
    """Verify a ``payload + sum`` line (LF removed) and return its payload.

    Raises:
        ProtocolError: the line is empty or its sum char is wrong.
    """
    if len(line) < 2:
        raise ProtocolError(f"laser: line {line!r} is too short to carry a checksum")
    payload, got = line[:-1], line[-1]
    if checksum(payload) != got:
        raise ProtocolError(f"laser: checksum error on line {line[:24]!r}")
    return payload


def parse_status(line: bytes) -> str:
    """Check a 3-char status line and return the 2-char status.

    Raises:
        ProtocolError: not 3 chars, or a wrong sum.
    """
    if len(line) != 3:
        raise ProtocolError(f"laser: status line {line[:24]!r} is not 3 characters")
    payload = check_line(line)
    try:
        return payload.decode("ascii")
    except UnicodeDecodeError:
        raise ProtocolError(f"laser: status {payload!r} is not ASCII") from None


def parse_timestamp(line: bytes) -> int:
    """The 24-bit timestamp of a ``4 chars + sum`` line.

    Raises:
        ProtocolError: wrong length, wrong sum or invalid characters.
    """
    if len(line) != 5:
        raise ProtocolError(f"laser: timestamp line {line[:24]!r} is not 5 characters")
    return decode(check_line(line))


def parse_info(body: Sequence[bytes]) -> dict[str, str]:
    """Parse ``NAME:value;S`` lines (VV, PP, II) into a dict.

    The sum is accepted both without and with the ``;`` (``hardware.md`` §1.3); the key is what
    precedes the first ``:`` and the value runs to the ``;`` before the sum char (never
    searched for from the right: the sum char can itself be ``;``).

    Raises:
        ProtocolError: a malformed line or a wrong sum.
    """
    info: dict[str, str] = {}
    for line in body:
        if len(line) < 4 or line[-2:-1] != b";" or b":" not in line[:-2]:
            raise ProtocolError(f"laser: info line {line[:32]!r} is not NAME:value;sum")
        text, got = line[:-2], line[-1]
        if checksum(text) != got and checksum(line[:-1]) != got:
            raise ProtocolError(f"laser: checksum error on info line {line[:32]!r}")
        key, _, value = text.partition(b":")
        try:
            info[key.decode("ascii")] = value.decode("ascii")
        except UnicodeDecodeError:
            raise ProtocolError(f"laser: info line {line[:32]!r} is not ASCII") from None
    return info


def parse_data(body: Sequence[bytes], nchars: int, expected: int | None = None) -> np.ndarray:
    """Verify every data line, join the payloads, then cut them into values.

    Values may straddle line breaks (``hardware.md`` §1.10), so the payloads are concatenated
    only after each line's sum char is checked and stripped.

    Args:
        body: the data lines (LF removed), each ``payload + sum``.
        nchars: characters per value (2 or 3).
        expected: the number of values the command asked for, or None.

    Raises:
        ProtocolError: a bad line, a line longer than 64 chars, or the wrong number of values.
    """
    parts = []
    for line in body:
        if len(line) > DATA_LINE_CHARS + 1:
            raise ProtocolError(f"laser: data line of {len(line)} characters (at most 65)")
        parts.append(check_line(line))
    values = decode_values(b"".join(parts), nchars)
    if expected is not None and values.size != expected:
        raise ProtocolError(f"laser: {values.size} values, expected {expected}")
    return values


@dataclass(frozen=True)
class Reply:
    """One SCIP reply: the echo, the status and the lines after the status (sums kept)."""

    echo: bytes
    status: str
    body: tuple[bytes, ...]


def parse_reply(lines: Sequence[bytes]) -> Reply:
    """Parse the lines of one reply (LF removed, the terminating empty line excluded).

    Raises:
        ProtocolError: fewer than two lines, an empty echo, or a bad status line.
    """
    if len(lines) < 2:
        raise ProtocolError(f"laser: a reply of {len(lines)} line(s), expected echo and status")
    if not lines[0]:
        raise ProtocolError("laser: empty echo line")
    return Reply(echo=bytes(lines[0]), status=parse_status(lines[1]),
                 body=tuple(bytes(x) for x in lines[2:]))


def split_replies(data: bytes) -> tuple[list[Reply], bytes]:
    """Cut a byte stream into complete replies (each ends with an empty line).

    Returns:
        The parsed replies and the unconsumed tail (an incomplete reply).

    Raises:
        ProtocolError: a complete reply that does not parse.
    """
    replies: list[Reply] = []
    while True:
        end = data.find(b"\n\n")
        if end < 0:
            return replies, data
        chunk, data = data[:end], data[end + 2:]
        replies.append(parse_reply(chunk.split(b"\n")))


@dataclass(frozen=True)
class ScanRequest:
    """The parameters of a GD/GS/MD/MS request (``hardware.md`` §1.6.11-12)."""

    command: str = "MD"
    start: int = 0
    end: int = 1080
    cluster: int = 1
    interval: int = 0
    scans: int = 0

    @property
    def nchars(self) -> int:
        """Characters per value: 2 for GS/MS, 3 for GD/MD."""
        return 2 if self.command[1] == "S" else 3

    @property
    def count(self) -> int:
        """Values per scan: ``ceil((end - start + 1) / max(cluster, 1))``."""
        c = max(self.cluster, 1)
        return -(-(self.end - self.start + 1) // c)

    def text(self, remaining: int | None = None) -> str:
        """The command text without terminator (``remaining`` replaces the scan count)."""
        head = f"{self.command}{self.start:04d}{self.end:04d}{self.cluster:02d}"
        if self.command[0] == "M":
            n = self.scans if remaining is None else remaining
            head += f"{self.interval:01d}{n:02d}"
        return head


def parse_scan(reply: Reply, request: ScanRequest) -> tuple[int, np.ndarray]:
    """The timestamp and the values of a GD/MD data reply.

    Raises:
        ProtocolError: the echo does not belong to ``request``, or a bad line.
    """
    want = request.text().encode("ascii")
    fixed = 12  # command + start + end + cluster; MD echoes carry the remaining count after
    echo = reply.echo.split(b";", 1)[0]
    if echo[:fixed] != want[:fixed] or len(echo) != len(want):
        raise ProtocolError(f"laser: echo {reply.echo[:32]!r} does not answer {want!r}")
    if not reply.body:
        raise ProtocolError("laser: scan reply without a timestamp")
    stamp = parse_timestamp(reply.body[0])
    values = parse_data(reply.body[1:], request.nchars, request.count)
    return stamp, values


def remaining_of(reply: Reply) -> int:
    """The remaining-scans field of an MD/MS scan echo (0 when it is not numeric)."""
    field = reply.echo.split(b";", 1)[0][13:15]
    return int(field) if field.isdigit() else 0


class ClockUnwrapper:
    """Unwrap the sensor's 24-bit millisecond timestamps into a monotonic count."""

    def __init__(self) -> None:
        self._last: int | None = None
        self._wraps = 0

    def __call__(self, stamp: int) -> int:
        """The unwrapped value of ``stamp`` (a decrease of more than half the range is a wrap)."""
        if self._last is not None and stamp < self._last - CLOCK_WRAP // 2:
            self._wraps += 1
        elif self._last is not None and stamp > self._last + CLOCK_WRAP // 2 and self._wraps:
            self._wraps -= 1  # a late stamp from before the last wrap
        self._last = stamp
        return stamp + self._wraps * CLOCK_WRAP


def values_to_metres(values_mm: np.ndarray, dmin_mm: int = 23) -> np.ndarray:
    """Millimetres to metres as float32, error codes (values under ``dmin_mm``) as 0."""
    v = np.asarray(values_mm)
    return np.where(v < dmin_mm, 0.0, v / 1000.0).astype(np.float32)
