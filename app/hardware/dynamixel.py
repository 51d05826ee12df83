"""The Dynamixel EX-106+ through dynamixel-sdk (``PacketHandler(1.0)``): a :class:`Servo`.

Every SDK call is checked: a communication failure becomes
:class:`~app.hardware.errors.DeviceTimeout` (no status packet),
:class:`~app.hardware.errors.ProtocolError` (corrupt status) or
:class:`~app.hardware.errors.DeviceUnavailable` (the port went away); error bits in a status
packet become :class:`~app.hardware.errors.ServoOverload`, ``ServoOverheating``,
``ServoVoltage``, ``ServoAngleLimit`` or :class:`~app.hardware.errors.ServoFault`.
:meth:`Ex106.close` always tries to switch the torque off.
"""

from __future__ import annotations

import termios
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import serial
from dynamixel_sdk import (
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    PacketHandler,
    PortHandler,
)

from app.hardware import dxl
from app.hardware.errors import (
    DeviceTimeout,
    DeviceUnavailable,
    ProtocolError,
    ServoAngleLimit,
    ServoFault,
    ServoOverheating,
    ServoOverload,
    ServoVoltage,
    WrongDevice,
)

#: What pyserial and termios raise when a port fails or goes away.
_IO_ERRORS = (serial.SerialException, OSError, ValueError, TypeError, termios.error)


@dataclass(frozen=True)
class TimedPosition:
    """A Present Position read and when it was taken (the middle of the round trip).

    Attributes:
        host_ms: host monotonic time, milliseconds.
        position: 0..4095 servo units.
        round_trip_ms: how long the read took.
    """

    host_ms: float
    position: int
    round_trip_ms: float


class Servo(ABC):
    """What the sweep needs from the servo that turns the laser."""

    @abstractmethod
    def open(self) -> None:
        """Open the port and check the servo answers and is the expected model."""

    @abstractmethod
    def close(self) -> None:
        """Switch the torque off and close the port; never raises."""

    @abstractmethod
    def set_angle_limits(self, cw: int, ccw: int) -> None:
        """Set the CW/CCW angle limits (positions the goal must stay within)."""

    @abstractmethod
    def set_torque(self, on: bool) -> None:
        """Torque Enable."""

    @abstractmethod
    def set_speed(self, speed: int) -> None:
        """Moving Speed, 0..1023 (about 0.111 rpm a unit; 0 is the maximum)."""

    @abstractmethod
    def set_goal(self, position: int) -> None:
        """Goal Position, 0..4095."""

    @abstractmethod
    def read_position(self) -> TimedPosition:
        """Present Position, timed."""

    @abstractmethod
    def is_moving(self) -> bool:
        """The Moving flag."""

    def __enter__(self) -> Servo:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def raise_for_error_bits(error: int, who: str) -> None:
    """Raise the typed exception for the error bits of a status packet (none: return)."""
    if not error:
        return
    text = f"{who} reports {dxl.error_text(error)} (error bits {error:#04x})"
    if error & dxl.ERR_OVERLOAD:
        raise ServoOverload(text, error)
    if error & dxl.ERR_OVERHEAT:
        raise ServoOverheating(text, error)
    if error & dxl.ERR_VOLTAGE:
        raise ServoVoltage(text, error)
    if error & dxl.ERR_ANGLE:
        raise ServoAngleLimit(text, error)
    raise ServoFault(text, error)


class _PortHandler(PortHandler):
    """dynamixel-sdk's PortHandler with a floor under its packet timeout.

    The SDK waits ``2 x LATENCY_TIMER + 2`` ms (about 35 ms at 57600 baud) for a status packet;
    a busy host (or an emulator on a loaded machine) can miss that, so this raises the wait to
    at least ``min_timeout_ms``. Everything else is the SDK's own code.
    """

    def __init__(self, port_name: str, min_timeout_ms: float) -> None:
        super().__init__(port_name)
        self.min_timeout_ms = min_timeout_ms

    def setPacketTimeout(self, packet_length: int) -> None:
        super().setPacketTimeout(packet_length)
        self.packet_timeout: float = max(self.packet_timeout, self.min_timeout_ms)


class Ex106(Servo):
    """The EX-106+ driver.

    Args:
        port: a device path or a pseudo-terminal (the SDK opens it with ``serial.Serial``).
        baudrate: bus bit rate (factory default 57600).
        dxl_id: the servo's id.
        timeout_s: how long to keep retrying a call before the servo counts as gone.
        packet_timeout_ms: the least time to wait for one status packet.
    """

    def __init__(self, port: str, baudrate: int = 57600, dxl_id: int = 1,
                 timeout_s: float = 1.0, packet_timeout_ms: float = 100.0) -> None:
        self.port = port
        self.baudrate = baudrate
        self.dxl_id = dxl_id
        self.timeout_s = timeout_s
        self.packet_timeout_ms = packet_timeout_ms
        self._ph = PacketHandler(1.0)
        self._port: _PortHandler | None = None
        self._lock = threading.Lock()
        self.model = 0
        self.torque_off_confirmed = False

    @property
    def _who(self) -> str:
        return f"servo {self.dxl_id} on {self.port}"

    # --- every SDK call goes through here -----------------------------------------------

    def _call(self, what: str, fn: Callable[..., Any], *args: Any,
              check_errors: bool = True, timeout_s: float | None = None) -> Any:
        """Run one SDK transaction, retrying timeouts until the deadline.

        Returns:
            The SDK's value (read data, model number) or None for writes.
        """
        if self._port is None:
            raise DeviceUnavailable(f"{self._who} is not open")
        deadline = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        while True:
            with self._lock:
                try:
                    out = fn(self._port, self.dxl_id, *args)
                except _IO_ERRORS as exc:
                    self._port.is_using = False
                    raise DeviceUnavailable(f"{self._who} went away ({exc})") from None
                except IndexError:
                    self._port.is_using = False
                    out = (None, COMM_RX_CORRUPT, 0)
                except BaseException:
                    # a signal mid-transaction: the port must stay usable for the torque off
                    self._port.is_using = False
                    raise
            value, res, err = (None, *out) if len(out) == 2 else out
            if res == COMM_SUCCESS:
                if check_errors:
                    raise_for_error_bits(err, self._who)
                return value
            if res not in (COMM_RX_TIMEOUT, COMM_RX_CORRUPT):
                raise DeviceUnavailable(f"{self._who}: {what} failed "
                                        f"({self._ph.getTxRxResult(res)})")
            if time.monotonic() > deadline:
                if res == COMM_RX_TIMEOUT:
                    raise DeviceTimeout(f"{self._who} did not answer {what} within "
                                        f"{self.timeout_s:g} s")
                raise ProtocolError(f"{self._who}: corrupt status packets for {what}")

    def _read(self, address: int, length: int, what: str,
              plausible: Callable[[list[int]], bool] | None = None) -> list[int]:
        """Read ``length`` bytes; a reply of another length, or one ``plausible`` refuses (a
        stale or forged status packet), is asked again until the timeout.

        The SDK drops what was queued before the request and replies from another id.
        """
        deadline = time.monotonic() + self.timeout_s
        refused = 0
        while True:
            data = self._call(what, self._ph.readTxRx, address, length)
            if isinstance(data, list) and len(data) == length and (
                    plausible is None or plausible(data)):
                return data
            refused += 1
            if time.monotonic() > deadline:
                raise ProtocolError(f"{self._who}: {refused} replies to {what} refused (the "
                                    f"last: {str(data)[:40]}); expected {length} plausible "
                                    "bytes")

    def _read2(self, address: int, what: str) -> int:
        lo, hi = self._read(address, 2, what)
        return lo | (hi << 8)

    def _write1(self, address: int, value: int, what: str, **kw: Any) -> None:
        self._call(what, self._ph.write1ByteTxRx, address, value, **kw)

    def _write2(self, address: int, value: int, what: str, **kw: Any) -> None:
        self._call(what, self._ph.write2ByteTxRx, address, value, **kw)

    # --- Servo ----------------------------------------------------------------------------

    def open(self) -> None:
        """Open the port, ping, check the model number (107) and switch the torque off.

        Raises:
            DeviceUnavailable: the port cannot be opened or the bit rate is not supported.
            DeviceTimeout: no servo answers with this id.
            WrongDevice: it answers but it is not an EX-106+.
        """
        port = _PortHandler(self.port, self.packet_timeout_ms)
        try:
            ok = port.setBaudRate(self.baudrate)
        except _IO_ERRORS as exc:
            raise DeviceUnavailable(f"servo: cannot open {self.port} ({exc})") from None
        if not ok:
            raise DeviceUnavailable(f"servo: {self.baudrate} baud is not supported on "
                                    f"{self.port}")
        self._port = port
        try:
            self.model = int(self._call("ping", self._ph.ping, check_errors=False))
            if self.model != dxl.EX106_MODEL:
                raise WrongDevice(f"{self._who} is model {self.model}, not an EX-106+ "
                                  f"({dxl.EX106_MODEL})")
            self.set_torque(False)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Torque off (errors ignored: an overloaded servo still takes it), close the port."""
        if self._port is None:
            return
        try:
            # a reply to an interrupted request may still be queued: it is not this one's
            self._port.is_using = False
            if self._port.ser is not None:
                self._port.ser.reset_input_buffer()
        except Exception:
            pass
        try:
            self._write1(dxl.TORQUE_ENABLE, 0, "torque off", check_errors=False,
                         timeout_s=min(self.timeout_s, 0.5))
            self.torque_off_confirmed = True
        except Exception:
            self.torque_off_confirmed = False
        try:
            with self._lock:
                self._port.closePort()
        except Exception:
            pass
        self._port = None

    def ping(self) -> int:
        """The model number (a PING, then a read of address 0)."""
        return int(self._call("ping", self._ph.ping, check_errors=False))

    def set_angle_limits(self, cw: int, ccw: int) -> None:
        """CW/CCW Angle Limit (EEPROM): written only when they differ from what is set."""
        if not 0 <= cw <= ccw <= 4095:
            raise ValueError(f"angle limits {cw}..{ccw} are not within 0..4095")
        if self._read2(dxl.CW_ANGLE_LIMIT, "CW angle limit") != cw:
            self._write2(dxl.CW_ANGLE_LIMIT, cw, "CW angle limit")
        if self._read2(dxl.CCW_ANGLE_LIMIT, "CCW angle limit") != ccw:
            self._write2(dxl.CCW_ANGLE_LIMIT, ccw, "CCW angle limit")

    def set_torque(self, on: bool) -> None:
        """Torque Enable."""
        self._write1(dxl.TORQUE_ENABLE, int(on), "torque " + ("on" if on else "off"))
        if not on:
            self.torque_off_confirmed = True

    def set_speed(self, speed: int) -> None:
        """Moving Speed (0..1023)."""
        self._write2(dxl.MOVING_SPEED, max(0, min(1023, int(speed))), "moving speed")

    def set_goal(self, position: int) -> None:
        """Goal Position (0..4095)."""
        self._write2(dxl.GOAL_POSITION, max(0, min(4095, int(position))), "goal position")

    def read_position(self) -> TimedPosition:
        """Present Position, stamped at the middle of the round trip."""
        t0 = time.monotonic() * 1000.0
        lo, hi = self._read(dxl.PRESENT_POSITION, 2, "present position",
                            plausible=lambda d: d[0] | (d[1] << 8) <= 4095)
        pos = lo | (hi << 8)
        t1 = time.monotonic() * 1000.0
        return TimedPosition((t0 + t1) / 2.0, pos, t1 - t0)

    def is_moving(self) -> bool:
        """The Moving flag."""
        return bool(self._read(dxl.MOVING, 1, "moving")[0])

    def read_health(self) -> tuple[float, int]:
        """Present Voltage (volts) and Temperature (degrees Celsius)."""
        volts, temp = self._read(dxl.PRESENT_VOLTAGE, 2, "voltage and temperature")
        return volts / 10.0, temp
