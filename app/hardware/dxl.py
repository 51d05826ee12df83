"""Dynamixel Protocol 1.0 as pure functions, and the EX-106+ control table (``hardware.md`` §2).

The driver talks through dynamixel-sdk; these helpers build and parse the same packets for the
emulator and for tests (golden packets of ``hardware.md`` §2.7).
"""

from __future__ import annotations

from dataclasses import dataclass

# Instructions
INST_PING = 0x01
INST_READ = 0x02
INST_WRITE = 0x03
INST_REG_WRITE = 0x04
INST_ACTION = 0x05
INST_FACTORY_RESET = 0x06
INST_SYNC_WRITE = 0x83
BROADCAST_ID = 0xFE

# Error bits of a status packet
ERR_VOLTAGE = 0x01
ERR_ANGLE = 0x02
ERR_OVERHEAT = 0x04
ERR_RANGE = 0x08
ERR_CHECKSUM = 0x10
ERR_OVERLOAD = 0x20
ERR_INSTRUCTION = 0x40

ERROR_NAMES = {
    ERR_VOLTAGE: "input voltage error",
    ERR_ANGLE: "angle limit error",
    ERR_OVERHEAT: "overheating",
    ERR_RANGE: "range error",
    ERR_CHECKSUM: "checksum error",
    ERR_OVERLOAD: "overload",
    ERR_INSTRUCTION: "instruction error",
}

# EX-106+ control table addresses
MODEL_NUMBER = 0
FIRMWARE = 2
ID = 3
BAUD_RATE = 4
RETURN_DELAY = 5
CW_ANGLE_LIMIT = 6
CCW_ANGLE_LIMIT = 8
DRIVE_MODE = 10
TEMPERATURE_LIMIT = 11
MIN_VOLTAGE = 12
MAX_VOLTAGE = 13
MAX_TORQUE = 14
STATUS_RETURN_LEVEL = 16
ALARM_LED = 17
SHUTDOWN = 18
TORQUE_ENABLE = 24
LED = 25
CW_MARGIN = 26
CCW_MARGIN = 27
CW_SLOPE = 28
CCW_SLOPE = 29
GOAL_POSITION = 30
MOVING_SPEED = 32
TORQUE_LIMIT = 34
PRESENT_POSITION = 36
PRESENT_SPEED = 38
PRESENT_LOAD = 40
PRESENT_VOLTAGE = 42
PRESENT_TEMPERATURE = 43
REGISTERED = 44
MOVING = 46
LOCK = 47
PUNCH = 48
SENSED_CURRENT = 56
TABLE_SIZE = 58

EX106_MODEL = 107
#: Degrees per position unit: 250.92 degrees over 4096 units.
DEG_PER_UNIT = 250.92 / 4096
#: Degrees per second per Moving Speed unit (0.111 rpm).
DEG_S_PER_SPEED_UNIT = 0.111 * 6.0
#: Moving Speed 0 means no speed control: the no-load maximum, about 91 rpm.
MAX_DEG_S = 91.0 * 6.0

#: Power-up values of the control table (address: (size, value)).
FACTORY_TABLE: dict[int, tuple[int, int]] = {
    MODEL_NUMBER: (2, EX106_MODEL), FIRMWARE: (1, 0x1F), ID: (1, 1), BAUD_RATE: (1, 34),
    RETURN_DELAY: (1, 250), CW_ANGLE_LIMIT: (2, 0), CCW_ANGLE_LIMIT: (2, 4095),
    DRIVE_MODE: (1, 0), TEMPERATURE_LIMIT: (1, 80), MIN_VOLTAGE: (1, 60), MAX_VOLTAGE: (1, 240),
    MAX_TORQUE: (2, 1023), STATUS_RETURN_LEVEL: (1, 2), ALARM_LED: (1, 36), SHUTDOWN: (1, 36),
    TORQUE_ENABLE: (1, 0), LED: (1, 0), CW_MARGIN: (1, 1), CCW_MARGIN: (1, 1),
    CW_SLOPE: (1, 32), CCW_SLOPE: (1, 32), GOAL_POSITION: (2, 2048), MOVING_SPEED: (2, 0),
    TORQUE_LIMIT: (2, 1023), PRESENT_POSITION: (2, 2048), PRESENT_SPEED: (2, 0),
    PRESENT_LOAD: (2, 0), PRESENT_VOLTAGE: (1, 148), PRESENT_TEMPERATURE: (1, 33),
    REGISTERED: (1, 0), MOVING: (1, 0), LOCK: (1, 0), PUNCH: (2, 32), SENSED_CURRENT: (2, 512),
}

#: Addresses the host may write (EEPROM below 24, RAM from 24).
WRITABLE = frozenset(
    [ID, BAUD_RATE, RETURN_DELAY, CW_ANGLE_LIMIT, CW_ANGLE_LIMIT + 1, CCW_ANGLE_LIMIT,
     CCW_ANGLE_LIMIT + 1, DRIVE_MODE, TEMPERATURE_LIMIT, MIN_VOLTAGE, MAX_VOLTAGE, MAX_TORQUE,
     MAX_TORQUE + 1, STATUS_RETURN_LEVEL, ALARM_LED, SHUTDOWN, TORQUE_ENABLE, LED, CW_MARGIN,
     CCW_MARGIN, CW_SLOPE, CCW_SLOPE, GOAL_POSITION, GOAL_POSITION + 1, MOVING_SPEED,
     MOVING_SPEED + 1, TORQUE_LIMIT, TORQUE_LIMIT + 1, LOCK, PUNCH, PUNCH + 1])


def checksum(body: bytes) -> int:
    """``~(ID + LENGTH + INSTRUCTION/ERROR + params) & 0xFF``."""
    return (~sum(body)) & 0xFF


def packet(dxl_id: int, inst_or_error: int, params: bytes = b"") -> bytes:
    """An instruction or status packet: ``FF FF ID LEN INST|ERR params CHK``."""
    body = bytes([dxl_id, len(params) + 2, inst_or_error]) + bytes(params)
    return b"\xff\xff" + body + bytes([checksum(body)])


@dataclass(frozen=True)
class Packet:
    """A parsed packet; ``ok`` is False when its checksum was wrong."""

    dxl_id: int
    code: int
    params: bytes
    ok: bool = True


class PacketParser:
    """Incremental Protocol 1.0 parser: feed bytes, get whole packets (``hardware.md`` §2.8).

    Finds ``FF FF``, rejects an ID of 0xFF (0xFE is broadcast) or a LENGTH above 250 or under 2
    by dropping a byte, and waits for LENGTH bytes. Never raises, whatever the input; the
    buffer is bounded.
    """

    def __init__(self) -> None:
        self._buf = bytearray()

    def feed(self, data: bytes) -> list[Packet]:
        """Add ``data`` and return every complete packet found (checksum failures flagged)."""
        self._buf += data
        out: list[Packet] = []
        buf = self._buf
        while True:
            start = buf.find(b"\xff\xff")
            if start < 0:
                del buf[:max(len(buf) - 1, 0)]  # keep a trailing FF
                return out
            if start:
                del buf[:start]
            if len(buf) < 4:
                return out
            dxl_id, length = buf[2], buf[3]
            if dxl_id > BROADCAST_ID or length > 250 or length < 2:
                del buf[0]
                continue
            total = length + 4
            if len(buf) < total:
                return out
            raw = bytes(buf[:total])
            del buf[:total]
            ok = checksum(raw[2:-1]) == raw[-1]
            out.append(Packet(dxl_id, raw[4], raw[5:-1], ok))


def error_text(error: int) -> str:
    """All the error bits of a status byte as words (``'overload, overheating'``)."""
    names = [name for bit, name in ERROR_NAMES.items() if error & bit]
    return ", ".join(names) if names else "no error"
