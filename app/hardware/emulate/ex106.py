"""The Dynamixel EX-106+ emulated on a pseudo-terminal, Protocol 1.0 (``hardware.md`` §2.8).

The control table of ``hardware.md`` §2.4; a joint-mode motion model: with the torque on,
Present Position moves toward Goal Position at Moving Speed (0.111 rpm a unit, 0 = 91 rpm),
in emulated time. The motion is kept as a short history of segments so the laser emulator
can ask for the angle at any recent time (each beam's own time).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from app.hardware import dxl
from app.hardware.emulate.clock import EmuClock
from app.hardware.emulate.faults import FaultPlan
from app.hardware.emulate.pty import PtyDevice

_HISTORY = 512
FORGED_REPLIES = 50      # forged status packets the servo-forged fault sends


@dataclass(frozen=True)
class _Segment:
    t0: float       # emulated ms
    p0: float       # position units
    goal: float
    rate: float     # units per emulated ms (0: holding or torque off)


class Ex106Emulator(PtyDevice):
    """The emulated servo.

    Args:
        clock: emulated time (shared with the laser emulator).
        faults: the fault plan (shared with the laser emulator).
        dxl_id: the servo id.
        position: Present Position at power-up.
    """

    def __init__(self, clock: EmuClock | None = None, faults: FaultPlan | None = None,
                 dxl_id: int = 1, position: int = 2048) -> None:
        super().__init__("ex106-emulator")
        self.clock = clock or EmuClock()
        self.faults = faults or FaultPlan()
        self._lock = threading.Lock()
        self._parser = dxl.PacketParser()
        self.table = bytearray(dxl.TABLE_SIZE)
        self._factory_reset(position)
        self.table[dxl.ID] = dxl_id
        self.alarm = 0
        self._registered: tuple[int, bytes] | None = None
        self.packets: list[dxl.Packet] = []
        self.forged = 0

    def _factory_reset(self, position: int) -> None:
        for addr, (size, value) in dxl.FACTORY_TABLE.items():
            self.table[addr:addr + size] = int(value).to_bytes(size, "little")
        self.table[dxl.GOAL_POSITION:dxl.GOAL_POSITION + 2] = position.to_bytes(2, "little")
        self._segments = [_Segment(self.clock.now_ms(), float(position), float(position), 0.0)]
        self._t0s = [self._segments[0].t0]

    # --- registers --------------------------------------------------------------------------

    def _word(self, addr: int) -> int:
        return int.from_bytes(self.table[addr:addr + 2], "little")

    @property
    def torque_enabled(self) -> bool:
        """Torque Enable (and the torque not shut down)."""
        return bool(self.table[dxl.TORQUE_ENABLE])

    # --- motion -----------------------------------------------------------------------------

    @staticmethod
    def _pos(seg: _Segment, t: float) -> float:
        d = seg.goal - seg.p0
        if seg.rate <= 0 or d == 0:
            return seg.p0
        travel = min(abs(d), seg.rate * max(t - seg.t0, 0.0))
        return seg.p0 + np.sign(d) * travel

    def _rate(self) -> float:
        if not self.table[dxl.TORQUE_ENABLE] or self._word(dxl.TORQUE_LIMIT) == 0:
            return 0.0
        speed = self._word(dxl.MOVING_SPEED) & 0x3FF
        deg_s = dxl.MAX_DEG_S if speed == 0 else min(speed * dxl.DEG_S_PER_SPEED_UNIT,
                                                     dxl.MAX_DEG_S)
        return deg_s / dxl.DEG_PER_UNIT / 1000.0

    def _new_segment(self) -> None:
        """Motion parameters changed: start a new segment from where the servo is now."""
        now = self.clock.now_ms()
        p = self._pos(self._segments[-1], now)
        self._segments.append(_Segment(now, p, float(self._word(dxl.GOAL_POSITION)),
                                       self._rate()))
        self._t0s.append(now)
        if len(self._segments) > _HISTORY:
            del self._segments[:-_HISTORY]
            del self._t0s[:-_HISTORY]

    def positions_at(self, times_ms: np.ndarray) -> np.ndarray:
        """Present Position (units, float) at emulated times (recent past or now)."""
        t = np.asarray(times_ms, dtype=np.float64)
        with self._lock:
            segs = list(self._segments)
            t0s = list(self._t0s)
        out = np.empty_like(t)
        idx = np.searchsorted(np.asarray(t0s), t, side="right") - 1
        for i in np.unique(idx):
            seg = segs[max(int(i), 0)]
            sel = idx == i
            d = seg.goal - seg.p0
            if seg.rate <= 0 or d == 0:
                out[sel] = seg.p0
            else:
                travel = np.minimum(abs(d), seg.rate * np.maximum(t[sel] - seg.t0, 0.0))
                out[sel] = seg.p0 + np.sign(d) * travel
        return out

    def position_now(self) -> float:
        """Present Position now (units, float)."""
        with self._lock:
            return self._pos(self._segments[-1], self.clock.now_ms())

    def _refresh(self) -> None:
        """Present Position, Speed and Moving from the motion model."""
        now = self.clock.now_ms()
        seg = self._segments[-1]
        p = self._pos(seg, now)
        pos = int(round(p))
        self.table[dxl.PRESENT_POSITION:dxl.PRESENT_POSITION + 2] = pos.to_bytes(2, "little")
        margin = max(self.table[dxl.CW_MARGIN], self.table[dxl.CCW_MARGIN], 0)
        moving = abs(seg.goal - p) > margin and seg.rate > 0
        self.table[dxl.MOVING] = int(moving)
        speed = 0
        if moving:
            speed = int(round(seg.rate * 1000.0 * dxl.DEG_PER_UNIT / dxl.DEG_S_PER_SPEED_UNIT))
            speed = min(speed, 1023) | (0x400 if seg.goal < p else 0)
        self.table[dxl.PRESENT_SPEED:dxl.PRESENT_SPEED + 2] = speed.to_bytes(2, "little")

    # --- faults -----------------------------------------------------------------------------

    def _check_faults(self) -> bool:
        now = self.clock.now_ms()
        if self.faults.active("servo-vanish", now):
            self.vanish()
            return True
        if self.faults.active("servo-stall", now):
            self.stalled = True
            return True
        if self.faults.active("servo-overload", now) and not self.alarm & dxl.ERR_OVERLOAD:
            self.alarm |= dxl.ERR_OVERLOAD
            if self.table[dxl.SHUTDOWN] & dxl.ERR_OVERLOAD:
                self.table[dxl.TORQUE_LIMIT:dxl.TORQUE_LIMIT + 2] = b"\x00\x00"
                self._new_segment()
        return False

    def _forge(self, pkt: dxl.Packet) -> bool:
        """Whether a forged "position 0" goes before this answer (the servo-forged fault)."""
        if pkt.code != dxl.INST_READ or list(pkt.params) != [dxl.PRESENT_POSITION, 2] or \
                self.forged >= FORGED_REPLIES or \
                not self.faults.active("servo-forged", self.clock.now_ms()):
            return False
        self.forged += 1
        return True

    def tick(self) -> float:
        """Check the fault plan even when no packet comes."""
        with self._lock:
            self._check_faults()
        return 0.02

    # --- packets ----------------------------------------------------------------------------

    def on_bytes(self, data: bytes) -> None:
        """Parse instruction packets and answer those for this id."""
        with self._lock:
            if self._check_faults():
                return
            for pkt in self._parser.feed(data):
                self.packets.append(pkt)
                del self.packets[:-64]
                reply = self.handle(pkt)
                if reply and self._forge(pkt):
                    self.send(dxl.packet(self.table[dxl.ID], 0, b"\x00\x00"))
                if reply:
                    self.send(reply)

    def handle(self, pkt: dxl.Packet) -> bytes:
        """The status packet answering ``pkt`` (b'' for none); never raises."""
        my_id = self.table[dxl.ID]
        if pkt.dxl_id not in (my_id, dxl.BROADCAST_ID):
            return b""
        broadcast = pkt.dxl_id == dxl.BROADCAST_ID
        if not pkt.ok:
            return b"" if broadcast else self._status(dxl.ERR_CHECKSUM, b"", pkt.code)
        self._refresh()
        code, p = pkt.code, pkt.params
        error, data = 0, b""
        if code == dxl.INST_PING and not p:
            pass
        elif code == dxl.INST_READ and len(p) == 2:
            addr, n = p
            if addr + n > dxl.TABLE_SIZE or n == 0:
                error = dxl.ERR_RANGE
            else:
                data = bytes(self.table[addr:addr + n])
        elif code in (dxl.INST_WRITE, dxl.INST_REG_WRITE) and len(p) >= 2:
            if code == dxl.INST_WRITE:
                error = self._write(p[0], p[1:])
            else:
                self._registered = (p[0], bytes(p[1:]))
                self.table[dxl.REGISTERED] = 1
        elif code == dxl.INST_ACTION and not p:
            if self._registered is None:
                error = dxl.ERR_INSTRUCTION
            else:
                error = self._write(*self._registered)
                self._registered = None
                self.table[dxl.REGISTERED] = 0
        elif code == dxl.INST_FACTORY_RESET and not p:
            self._factory_reset(int(round(self._pos(self._segments[-1], self.clock.now_ms()))))
        elif code == dxl.INST_SYNC_WRITE and broadcast and len(p) >= 2:
            addr, n = p[0], p[1]
            for i in range(2, len(p) - n, n + 1):
                if p[i] == my_id:
                    self._write(addr, p[i + 1:i + 1 + n])
            return b""
        else:
            error = dxl.ERR_INSTRUCTION
        if broadcast:
            return b""
        level = self.table[dxl.STATUS_RETURN_LEVEL]
        if code != dxl.INST_PING and (level == 0 or (level == 1 and code != dxl.INST_READ)):
            return b""
        return self._status(error, data, code)

    def _status(self, error: int, data: bytes, code: int) -> bytes:
        return dxl.packet(self.table[dxl.ID], (error | self.alarm) & 0x7F, data)

    def _write(self, addr: int, data: bytes) -> int:
        """Apply a write; return error bits (nothing is written on an error)."""
        span = range(addr, addr + len(data))
        if not data or addr + len(data) > dxl.TABLE_SIZE or any(a not in dxl.WRITABLE
                                                                 for a in span):
            return dxl.ERR_RANGE
        if self.table[dxl.LOCK] and addr < dxl.TORQUE_ENABLE:
            return dxl.ERR_RANGE
        new = bytearray(self.table)
        new[addr:addr + len(data)] = data
        goal = int.from_bytes(new[dxl.GOAL_POSITION:dxl.GOAL_POSITION + 2], "little")
        if dxl.GOAL_POSITION in span or dxl.GOAL_POSITION + 1 in span:
            cw = int.from_bytes(new[dxl.CW_ANGLE_LIMIT:dxl.CW_ANGLE_LIMIT + 2], "little")
            ccw = int.from_bytes(new[dxl.CCW_ANGLE_LIMIT:dxl.CCW_ANGLE_LIMIT + 2], "little")
            if goal > 4095 or not cw <= goal <= ccw:
                return dxl.ERR_ANGLE
        if dxl.TORQUE_LIMIT in span and self.alarm & self.table[dxl.SHUTDOWN]:
            new[dxl.TORQUE_LIMIT:dxl.TORQUE_LIMIT + 2] = b"\x00\x00"  # stays shut down
        self.table[:] = new
        motion = {dxl.TORQUE_ENABLE, dxl.GOAL_POSITION, dxl.GOAL_POSITION + 1, dxl.MOVING_SPEED,
                  dxl.MOVING_SPEED + 1, dxl.TORQUE_LIMIT, dxl.TORQUE_LIMIT + 1}
        if motion.intersection(span):
            self._new_segment()
        return 0
