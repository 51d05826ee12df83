"""The Hokuyo UTM-30LX over SCIP 2.0: a :class:`LaserScanner` on ``serial.serial_for_url``.

The port can be a device path (``/dev/ttyACM0``), a pseudo-terminal (the emulator) or any
pyserial URL (``socket://host:port``). Every line's checksum is verified; every read has a
deadline; every failure is a :class:`~app.errors.DeviceError` subclass:
:class:`~app.hardware.errors.DeviceUnavailable` (cannot open, went away),
:class:`~app.hardware.errors.DeviceTimeout` (no answer),
:class:`~app.hardware.errors.ProtocolError` (garbled answer) and
:class:`~app.hardware.errors.DeviceStatusError` (an error status).
"""

from __future__ import annotations

import termios
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import serial

from app.hardware import scip
from app.hardware.errors import (
    DeviceStatusError,
    DeviceTimeout,
    DeviceUnavailable,
    ProtocolError,
    WrongDevice,
)

#: The full UTM-30LX scan: steps 0..1080, one value each, streamed until QT.
FULL_SCAN = scip.ScanRequest("MD", 0, 1080, 1, 0, 0)

#: What pyserial and termios raise when a port fails or goes away.
_IO_ERRORS = (serial.SerialException, OSError, ValueError, TypeError, termios.error)

_MAX_LINE = 1024
_MAX_LINES = 256


def host_ms() -> float:
    """The host's monotonic clock in milliseconds (what servo reads are stamped with)."""
    return time.monotonic() * 1000.0


@dataclass(frozen=True)
class Scan:
    """One scan line as the laser sent it.

    Attributes:
        stamp_ms: sensor time of step 0, milliseconds, unwrapped past the 24-bit range.
        stamp_raw: the 24-bit timestamp as sent.
        values_mm: ``(n,)`` int64 distances in mm; values under DMIN are error codes
            (:data:`app.hardware.scip.ERROR_CODES`).
        host_ms: host monotonic time when the reply had arrived, milliseconds.
        remaining: the remaining-scans field of an MD echo (0 for GD or unlimited MD).
    """

    stamp_ms: int
    stamp_raw: int
    values_mm: np.ndarray
    host_ms: float
    remaining: int = 0

    def ranges_m(self, dmin_mm: int = 23) -> np.ndarray:
        """Ranges in metres (float32), every error code as 0 (no return)."""
        return scip.values_to_metres(self.values_mm, dmin_mm)

    def error_counts(self, dmin_mm: int = 23) -> dict[str, int]:
        """How many beams carried each error code, by name (codes not listed: ``other``)."""
        codes = self.values_mm[self.values_mm < dmin_mm]
        out: dict[str, int] = {}
        for code in np.unique(codes):
            name = scip.ERROR_CODES.get(int(code), "other error")
            out[name] = out.get(name, 0) + int(np.count_nonzero(codes == code))
        return out


@dataclass(frozen=True)
class ClockSync:
    """One sensor/host clock comparison (TM1 with the smallest round trip).

    Attributes:
        sensor_ms: the sensor's unwrapped clock.
        host_ms: the host's monotonic clock at the middle of that round trip.
        round_trip_ms: how long the TM1 exchange took (the uncertainty).
    """

    sensor_ms: float
    host_ms: float
    round_trip_ms: float

    @property
    def offset_ms(self) -> float:
        """``sensor - host``: add it to a host time to get the sensor time."""
        return self.sensor_ms - self.host_ms


class LaserScanner(ABC):
    """What the sweep needs from a scanning laser."""

    @abstractmethod
    def open(self) -> None:
        """Open the port and bring the device to a known, idle state."""

    @abstractmethod
    def close(self) -> None:
        """Stop any stream, switch the laser off and close the port; never raises."""

    @abstractmethod
    def sync_clock(self, samples: int = 3) -> ClockSync:
        """Compare the sensor clock with the host clock."""

    @abstractmethod
    def start_stream(self, request: scip.ScanRequest = FULL_SCAN) -> None:
        """Start continuous scans."""

    @abstractmethod
    def read_scan(self) -> Scan:
        """The next scan of the stream (blocks at most the timeout)."""

    @abstractmethod
    def stop_stream(self) -> list[Scan]:
        """Stop the stream; return the scans that were still queued before the stop."""

    def __enter__(self) -> LaserScanner:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


SerialFactory = Callable[..., Any]


class Utm30lx(LaserScanner):
    """The UTM-30LX driver.

    Args:
        port: a device path, a pseudo-terminal or a pyserial URL.
        baudrate: the bit rate (no effect over USB).
        timeout_s: how long to wait for an answer before the device counts as gone.
        serial_factory: opens the port (``serial.serial_for_url`` by default; tests inject).
    """

    def __init__(self, port: str, baudrate: int = 115200, timeout_s: float = 1.0,
                 serial_factory: SerialFactory | None = None) -> None:
        self.port = port
        self.baudrate = baudrate
        self.timeout_s = timeout_s
        self._factory = serial_factory or serial.serial_for_url
        self._ser: Any = None
        self._buf = bytearray()
        self._unwrap = scip.ClockUnwrapper()
        self._request: scip.ScanRequest | None = None
        self.params: dict[str, str] = {}
        self.version: dict[str, str] = {}
        self.dmin_mm = 23

    # --- low level ----------------------------------------------------------------------

    def _fail(self, exc: BaseException) -> DeviceUnavailable:
        return DeviceUnavailable(f"laser on {self.port} went away ({exc})")

    def _write(self, data: bytes) -> None:
        if self._ser is None:
            raise DeviceUnavailable(f"laser on {self.port} is not open")
        try:
            self._ser.write(data)
            self._ser.flush()
        except _IO_ERRORS as exc:
            raise self._fail(exc) from None

    def _fill(self) -> bool:
        """Read what is available (waiting at most the 20 ms read timeout); True if bytes came."""
        try:
            n = self._ser.in_waiting
            chunk = self._ser.read(n if n > 0 else 1)
        except _IO_ERRORS as exc:
            raise self._fail(exc) from None
        if chunk:
            self._buf += chunk
            return True
        return False

    def _read_line(self, deadline: float) -> bytes:
        while True:
            end = self._buf.find(b"\n")
            if end >= 0:
                line = bytes(self._buf[:end])
                del self._buf[:end + 1]
                return line
            if len(self._buf) > _MAX_LINE:
                self._buf.clear()
                raise ProtocolError(f"laser on {self.port}: a line longer than {_MAX_LINE} bytes")
            if time.monotonic() > deadline:
                raise DeviceTimeout(f"laser on {self.port} did not answer within "
                                    f"{self.timeout_s:g} s")
            self._fill()

    def _read_reply(self, deadline: float | None = None) -> scip.Reply:
        deadline = time.monotonic() + self.timeout_s if deadline is None else deadline
        lines: list[bytes] = []
        while True:
            line = self._read_line(deadline)
            if not line:
                if not lines:
                    continue  # a stray empty line between replies
                return scip.parse_reply(lines)
            lines.append(line)
            if len(lines) > _MAX_LINES:
                raise ProtocolError(f"laser on {self.port}: a reply of more than {_MAX_LINES} "
                                    "lines")

    def command(self, text: str, ok: tuple[str, ...] = ("00",)) -> scip.Reply:
        """Send one command and return its reply.

        Raises:
            DeviceTimeout: no complete reply within the timeout.
            ProtocolError: a garbled reply, or one that answers another command.
            DeviceStatusError: a status not in ``ok``.
        """
        self._write(text.encode("ascii") + b"\n")
        reply = self._read_reply()
        if reply.echo != text.encode("ascii"):
            raise ProtocolError(f"laser on {self.port}: {text} was answered with the echo "
                                f"{reply.echo[:32]!r}")
        if reply.status not in ok:
            raise DeviceStatusError(f"laser on {self.port}: {text} failed with status "
                                    f"{reply.status} ({scip.status_text(reply.status)})",
                                    reply.status)
        return reply

    # --- connection ---------------------------------------------------------------------

    def open(self) -> None:
        """Open the port, resynchronise, read PP and VV and check it is a UTM-30LX.

        Raises:
            DeviceUnavailable: the port cannot be opened.
            DeviceTimeout: nothing answers.
            WrongDevice: something answers SCIP but it is not a UTM-30LX.
        """
        try:
            self._ser = self._factory(self.port, baudrate=self.baudrate, timeout=0.02,
                                      write_timeout=self.timeout_s)
        except _IO_ERRORS as exc:
            raise DeviceUnavailable(f"laser: cannot open {self.port} ({exc})") from None
        try:
            self.resync()
            self.params = scip.parse_info(self.command("PP").body)
            self.version = scip.parse_info(self.command("VV").body)
        except BaseException:
            self.close()
            raise
        self._check_model()

    def _check_model(self) -> None:
        missing = [k for k in ("DMIN", "DMAX", "AMIN", "AMAX", "AFRT", "ARES", "SCAN")
                   if not self.params.get(k, "").isdigit()]
        if missing:
            self.close()
            raise WrongDevice(f"laser on {self.port}: PP lacks {', '.join(missing)}")
        amax, ares = int(self.params["AMAX"]), int(self.params["ARES"])
        if amax != 1080 or ares != 1440 or int(self.params["DMAX"]) <= 20000:
            self.close()
            raise WrongDevice(f"laser on {self.port}: not a UTM-30LX (AMAX {amax}, ARES {ares}, "
                              f"DMAX {self.params['DMAX']})")
        self.dmin_mm = int(self.params["DMIN"])

    def resync(self) -> None:
        """Stop whatever the sensor was doing and drain the line (``hardware.md`` §1.11).

        Sends ``QT`` (a stream may be running), drops everything until a short silence, then
        checks that ``QT`` gets a clean answer; ``TM2`` first if the sensor is in time-adjust
        mode (it answers ``0E`` then).
        """
        self._write(b"\nQT\n")
        deadline = time.monotonic() + max(self.timeout_s, 0.5) * 3
        quiet_since = time.monotonic()
        last_qt = quiet_since
        while time.monotonic() - quiet_since < 0.15:
            if time.monotonic() > deadline:
                raise DeviceTimeout(f"laser on {self.port} keeps sending; it does not stop")
            if self._fill():
                quiet_since = time.monotonic()
                self._buf.clear()
                if time.monotonic() - last_qt > 0.5:
                    self._write(b"QT\n")
                    last_qt = time.monotonic()
        self._buf.clear()
        try:
            self._ser.reset_input_buffer()
        except _IO_ERRORS as exc:
            raise self._fail(exc) from None
        reply = self.command("QT", ok=("00", "0E"))
        if reply.status == "0E":
            self.command("TM2", ok=("00", "03"))
            self.command("QT")
        self._request = None

    def close(self) -> None:
        """Stop the stream, switch the laser off and close the port; never raises."""
        if self._ser is None:
            return
        try:
            self._write(b"QT\n")
        except Exception:
            pass
        try:
            self._ser.close()
        except Exception:
            pass
        self._ser = None
        self._request = None
        self._buf.clear()

    # --- commands -----------------------------------------------------------------------

    def parameters(self) -> dict[str, str]:
        """``PP``: MODL, DMIN, DMAX, ARES, AMIN, AMAX, AFRT, SCAN."""
        return scip.parse_info(self.command("PP").body)

    def read_version(self) -> dict[str, str]:
        """``VV``: VEND, PROD, FIRM, PROT, SERI."""
        return scip.parse_info(self.command("VV").body)

    def read_status(self) -> dict[str, str]:
        """``II``: MODL, LASR, SCSP, MESM, SBPS, TIME, STAT."""
        return scip.parse_info(self.command("II").body)

    def laser_on(self) -> None:
        """``BM`` (already on is fine)."""
        self.command("BM", ok=("00", "02"))

    def laser_off(self) -> None:
        """``QT``."""
        self.command("QT")
        self._request = None

    def reset(self) -> None:
        """``RS``: laser off, defaults, clock reset."""
        self.command("RS")
        self._unwrap = scip.ClockUnwrapper()
        self._request = None

    def sync_clock(self, samples: int = 3) -> ClockSync:
        """``TM0``, ``samples`` x ``TM1``, ``TM2``: the sample with the smallest round trip."""
        self.command("TM0", ok=("00", "02"))
        best: ClockSync | None = None
        try:
            for _ in range(max(samples, 1)):
                t0 = host_ms()
                reply = self.command("TM1")
                t1 = host_ms()
                if not reply.body:
                    raise ProtocolError(f"laser on {self.port}: TM1 reply without a time")
                sensor = self._unwrap(scip.parse_timestamp(reply.body[0]))
                sample = ClockSync(float(sensor), (t0 + t1) / 2.0, t1 - t0)
                if best is None or sample.round_trip_ms < best.round_trip_ms:
                    best = sample
        finally:
            self.command("TM2", ok=("00", "03"))
        assert best is not None
        return best

    def scan(self, request: scip.ScanRequest | None = None) -> Scan:
        """``GD``: one scan of the latest data (the laser must be on, see :meth:`laser_on`)."""
        request = request or scip.ScanRequest("GD", 0, 1080, 1)
        reply = self.command(request.text())
        t = host_ms()
        stamp, values = scip.parse_scan(reply, request)
        return Scan(self._unwrap(stamp), stamp, values, t)

    def start_stream(self, request: scip.ScanRequest = FULL_SCAN) -> None:
        """``MD``/``MS``: start continuous scans and read the acknowledge."""
        self.command(request.text())
        self._request = request

    def read_scan(self) -> Scan:
        """The next scan of the running stream.

        Raises:
            DeviceTimeout: no scan within the timeout (the laser stalled).
            ProtocolError: a garbled scan (any checksum error).
            DeviceStatusError: the sensor reported an error instead of data.
        """
        if self._request is None:
            raise ProtocolError(f"laser on {self.port}: no stream is running")
        reply = self._read_reply()
        t = host_ms()
        if reply.status != "99":
            raise DeviceStatusError(f"laser on {self.port}: the stream reported status "
                                    f"{reply.status} ({scip.status_text(reply.status)})",
                                    reply.status)
        stamp, values = scip.parse_scan(reply, self._request)
        return Scan(self._unwrap(stamp), stamp, values, t, scip.remaining_of(reply))

    def stream(self, request: scip.ScanRequest = FULL_SCAN) -> Iterator[Scan]:
        """Scans as a generator; the stream stops when the generator is closed."""
        self.start_stream(request)
        try:
            while True:
                s = self.read_scan()
                yield s
                if request.scans and s.remaining == 0:
                    self._request = None
                    return
        finally:
            if self._request is not None:
                self.stop_stream()

    def stop_stream(self) -> list[Scan]:
        """Send ``QT`` and read up to its answer, keeping the scans queued before it.

        Scan replies cut short or garbled by the stop are dropped (they are not returned).

        Raises:
            DeviceTimeout: the QT answer did not come within the timeout.
        """
        request, self._request = self._request, None
        self._write(b"QT\n")
        deadline = time.monotonic() + self.timeout_s
        queued: list[Scan] = []
        while True:
            try:
                reply = self._read_reply(deadline)
            except ProtocolError:
                continue
            if reply.echo == b"QT":
                return queued
            if request is None or reply.status != "99":
                continue
            try:
                stamp, values = scip.parse_scan(reply, request)
            except ProtocolError:
                continue
            queued.append(Scan(self._unwrap(stamp), stamp, values, host_ms(),
                               scip.remaining_of(reply)))
