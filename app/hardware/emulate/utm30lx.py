"""The Hokuyo UTM-30LX emulated on a pseudo-terminal, speaking SCIP 2.0 (``hardware.md`` §1.12).

One scan every 25 emulated ms (the rotation never stops), stamped at step 0 with the 24-bit
clock; each beam's range comes from a :class:`~app.hardware.emulate.ranges.RangeSource` at the
servo angle of that beam's own time. Replies: LF only, info lines summed without ``;``, data
lines of at most 64 chars, 3-char values split across lines, an empty line after every reply.
"""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np

from app.config import ScannerConfig
from app.hardware import scip
from app.hardware.emulate.clock import EmuClock
from app.hardware.emulate.faults import FaultPlan
from app.hardware.emulate.pty import PtyDevice
from app.hardware.emulate.ranges import RangeSource, add_noise

AngleAt = Callable[[np.ndarray], np.ndarray]

STEPS = 1081
SCAN_PERIOD_MS = 25.0
STEP_MS = 60.0 / (2400 * 1440) * 1000.0  # 17.36 microseconds
_STRING_OK = re.compile(rb"^[A-Za-z0-9 ._+@]*$")

VERSION = (("VEND", "Hokuyo Automatic Co.,Ltd."), ("PROD", "SOKUIKI Sensor TOP-URG UTM-30LX"),
           ("FIRM", "1.16.02(19/Jan./2010)"), ("PROT", "SCIP 2.0"), ("SERI", "H0906078"))
PARAMS = (("MODL", "UTM-30LX"), ("DMIN", "23"), ("DMAX", "60000"), ("ARES", "1440"),
          ("AMIN", "0"), ("AMAX", "1080"), ("AFRT", "540"), ("SCAN", "2400"))


class Utm30lxEmulator(PtyDevice):
    """The emulated laser.

    Args:
        source: what the laser sees (ranges for the servo angles of one line).
        clock: emulated time (shared with the servo emulator).
        angle_at: emulated ms -> calibrated servo angle in degrees (None: the laser stands at 0).
        faults: the fault plan (shared with the servo emulator).
        clock_start_ms: the sensor clock's value at emulated time 0 (near 2**24 to test wraps).
        seed: seed of the range noise and of the fault injector.
        noise: range noise and drop-outs as in this scanner config (None: exact ranges).
    """

    def __init__(self, source: RangeSource, clock: EmuClock | None = None,
                 angle_at: AngleAt | None = None, faults: FaultPlan | None = None,
                 clock_start_ms: int = 0, seed: int = 0,
                 noise: ScannerConfig | None = None) -> None:
        super().__init__("utm30lx-emulator")
        self.noise = noise
        self._noise_rng = np.random.default_rng(seed + 1)
        self.source = source
        self.clock = clock or EmuClock()
        self.angle_at = angle_at
        self.faults = faults or FaultPlan()
        self._clock_base = float(clock_start_ms)  # sensor ms at emulated 0
        self._inbuf = bytearray()
        self._rng = np.random.default_rng(seed)
        self.laser_on = False
        self.tm_mode = False
        self._stream: scip.ScanRequest | None = None
        self._stream_echo_tail = b""
        self._remaining = 0
        self._next_k = 0
        self._emitted = 0
        self.scans_sent = 0
        self.scans_skipped = 0
        self.commands: list[bytes] = []

    # --- clock and scans --------------------------------------------------------------------

    def sensor_ms(self, emulated_ms: float) -> int:
        """The 24-bit sensor clock at an emulated time."""
        return int(self._clock_base + emulated_ms) % scip.CLOCK_WRAP

    def measure(self, k: int) -> np.ndarray:
        """The 1081 values (mm, error codes under 23) of the scan that starts at k x 25 ms."""
        t0 = k * SCAN_PERIOD_MS
        times = t0 + np.arange(STEPS) * STEP_MS
        phi = self.angle_at(times) if self.angle_at is not None else np.zeros(STEPS)
        r = np.asarray(self.source.line_ranges(phi), dtype=np.float64)
        if self.noise is not None:
            r = add_noise(r, self.noise, self._noise_rng)
        with np.errstate(invalid="ignore"):
            mm = np.round(np.nan_to_num(r, nan=0.0, posinf=0.0, neginf=0.0) * 1000.0)
        values = np.where((mm <= 0) | (mm > 30000), 1, mm)
        values = np.where((values > 1) & (values < 23), 4, values)
        return values.astype(np.int64)

    @staticmethod
    def cluster(values: np.ndarray, req: scip.ScanRequest) -> np.ndarray:
        """Steps ``start..end`` grouped by ``cluster``: the minimum non-error value of each."""
        v = values[req.start:req.end + 1]
        c = max(req.cluster, 1)
        if c == 1:
            return v
        pad = (-v.size) % c
        groups = np.concatenate([v, np.full(pad, -1)]).reshape(-1, c)
        valid = np.where(groups >= 23, groups, np.iinfo(np.int64).max)
        best = valid.min(axis=1)
        errs = np.where((groups >= 0) & (groups < 23), groups, np.iinfo(np.int64).max).min(axis=1)
        return np.where(best == np.iinfo(np.int64).max, errs, best)

    def scan_body(self, k: int, req: scip.ScanRequest) -> bytes:
        """Timestamp line and data lines of scan ``k``."""
        values = self.cluster(self.measure(k), req)
        payload = scip.encode_values(values, req.nchars)
        body = scip.timestamp_line(self.sensor_ms(k * SCAN_PERIOD_MS)) + scip.data_block(payload)
        return self._damage(body)

    def _damage(self, body: bytes) -> bytes:
        now = self.clock.now_ms()
        if self.faults.active("laser-checksum", now):
            lines = body.split(b"\n")
            i = int(self._rng.integers(1, max(len(lines) - 1, 2)))
            line = lines[i]
            if line:
                bad = 0x30 + ((line[-1] - 0x30 + 1) % 64)
                lines[i] = line[:-1] + bytes([bad])
            body = b"\n".join(lines)
        if self.faults.active("laser-corrupt", now):
            b = bytearray(body)
            i = int(self._rng.integers(0, len(b)))
            b[i] = (b[i] + 1 + int(self._rng.integers(0, 60))) % 256 or 1
            body = bytes(b)
        return body

    # --- the serving loop -------------------------------------------------------------------

    def _check_faults(self) -> bool:
        now = self.clock.now_ms()
        if self.faults.active("laser-vanish", now):
            self.vanish()
            return True
        if self.faults.active("laser-stall", now) and not self.stalled:
            self.stalled = True
            self.drop_output()
        return self.stalled

    def tick(self) -> float:
        """Emit the scans of the running stream that are due; return the time to the next."""
        if self._check_faults():
            return 0.05
        req = self._stream
        if req is None:
            return 0.05
        now = self.clock.now_ms()
        done_ms = (STEPS - 1) * STEP_MS  # a scan is sent once its last step is measured
        while self._stream is not None:
            t_ready = self._next_k * SCAN_PERIOD_MS + done_ms
            if t_ready > now:
                return self.clock.real_s(t_ready - now)
            k = self._next_k
            self._next_k += 1
            lag_ms = max(3 * SCAN_PERIOD_MS, 250.0 * self.clock.time_scale)
            if now - t_ready > lag_ms or self.pending_out() > 262144:
                self.scans_skipped += 1  # the host is not keeping up: this rotation is lost
                continue
            if self._emitted % (req.interval + 1) == 0:
                self._send_scan(k, req)
            self._emitted += 1
        return 0.05

    def _send_scan(self, k: int, req: scip.ScanRequest) -> None:
        if req.scans:
            self._remaining -= 1
            remaining = self._remaining
        else:
            remaining = 0
        echo = req.text(remaining).encode("ascii") + self._stream_echo_tail
        self.send(echo + b"\n" + scip.status_line("99") + self.scan_body(k, req) + b"\n")
        self.scans_sent += 1
        if req.scans and remaining <= 0:
            self._stream = None
            self.laser_on = False

    def on_bytes(self, data: bytes) -> None:
        """Split commands on LF, CR or CR LF and answer each."""
        if self._check_faults():
            return
        self._inbuf += data
        while True:
            m = re.search(rb"[\r\n]", self._inbuf)
            if m is None:
                if len(self._inbuf) > 256:
                    self._inbuf.clear()
                return
            line = bytes(self._inbuf[:m.start()])
            del self._inbuf[:m.end()]
            if line:
                self.commands.append(line)
                self.send(self.answer(line))

    # --- commands ---------------------------------------------------------------------------

    def answer(self, line: bytes) -> bytes:
        """The reply to one command line (without its terminator); never raises."""
        def reply(status: str, body: bytes = b"") -> bytes:
            return line + b"\n" + scip.status_line(status) + body + b"\n"

        text, _, string = line.partition(b";")
        if b";" in line:
            if len(string) > 16:
                return reply("0G")
            if not _STRING_OK.match(string):
                return reply("0H")
        try:
            cmd = text.decode("ascii")
        except UnicodeDecodeError:
            return reply("0E")
        if cmd == "SCIP2.0":
            return reply("0E")
        head, params = cmd[:2], cmd[2:]
        if self.tm_mode and head != "TM":
            return reply("0E")
        handler = {
            "VV": self._vv, "PP": self._pp, "II": self._ii, "BM": self._bm, "QT": self._qt,
            "RS": self._rs, "TM": self._tm, "SS": self._ss, "CR": self._cr,
            "GD": self._gd, "GS": self._gd, "MD": self._md, "MS": self._md,
        }.get(head)
        if handler is None:
            return reply("0E")
        status, body = handler(head, params, string if b";" in line else None)
        return reply(status, body)

    def _info(self, items: tuple[tuple[str, str], ...]) -> bytes:
        return b"".join(scip.info_line(k, v) for k, v in items)

    def _vv(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        return ("0C", b"") if params else ("00", self._info(VERSION))

    def _pp(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        return ("0C", b"") if params else ("00", self._info(PARAMS))

    def _ii(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        if params:
            return "0C", b""
        now = self.sensor_ms(self.clock.now_ms())
        items = (("MODL", "UTM-30LX"), ("LASR", "ON" if self.laser_on else "OFF"),
                 ("SCSP", "2400[rpm]"),
                 ("MESM", "Measuring by Normal Mode" if self._stream else "Idle"),
                 ("SBPS", "USB only"), ("TIME", f"{now:06X}"[-6:]),
                 ("STAT", "Sensor works well."))
        return "00", self._info(items)

    def _bm(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        if params:
            return "0C", b""
        if self.laser_on:
            return "02", b""
        self.laser_on = True
        return "00", b""

    def _qt(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        self._stream = None
        self.laser_on = False
        return "00", b""

    def _rs(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        self._stream = None
        self.laser_on = False
        self.tm_mode = False
        self._clock_base = -self.clock.now_ms()
        return "00", b""

    def _tm(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        if params not in ("0", "1", "2"):
            return "01", b""
        if params == "0":
            if self.tm_mode:
                return "02", b""
            self.tm_mode = True
            self._stream = None
            self.laser_on = False
            return "00", b""
        if params == "2":
            if not self.tm_mode:
                return "03", b""
            self.tm_mode = False
            return "00", b""
        if not self.tm_mode:
            return "04", b""
        return "00", scip.timestamp_line(self.sensor_ms(self.clock.now_ms()))

    def _ss(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        if not params.isdigit() or len(params) != 6:
            return "01", b""
        if params not in ("019200", "038400", "057600", "115200", "250000", "500000",
                          "750000"):
            return "02", b""
        return "00", b""

    def _cr(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        return "04", b""

    @staticmethod
    def _scan_params(head: str, params: str) -> tuple[str, scip.ScanRequest | None]:
        multi = head[0] == "M"
        if len(params) != (13 if multi else 10):
            return "0C", None
        fields = [(params[0:4], "01"), (params[4:8], "02"), (params[8:10], "03")]
        if multi:
            fields += [(params[10:11], "06"), (params[11:13], "07")]
        for value, code in fields:
            if not value.isdigit():
                return code, None
        start, end, cluster = int(params[0:4]), int(params[4:8]), int(params[8:10])
        if end > STEPS - 1:
            return "04", None
        if end < start:
            return "05", None
        interval, scans = (int(params[10:11]), int(params[11:13])) if multi else (0, 0)
        return "00", scip.ScanRequest(head, start, end, cluster, interval, scans)

    def _gd(self, head: str, params: str, _s: bytes | None) -> tuple[str, bytes]:
        status, req = self._scan_params(head, params)
        if req is None:
            return status, b""
        if not self.laser_on:
            return "10", b""
        done_ms = (STEPS - 1) * STEP_MS
        k = max(int((self.clock.now_ms() - done_ms) // SCAN_PERIOD_MS), 0)
        return "00", self.scan_body(k, req)

    def _md(self, head: str, params: str, string: bytes | None) -> tuple[str, bytes]:
        status, req = self._scan_params(head, params)
        if req is None:
            return status, b""
        now = self.clock.now_ms()
        self.faults.arm(now)
        self.laser_on = True
        self._stream = req
        self._stream_echo_tail = b"" if string is None else b";" + string
        self._remaining = req.scans
        self._next_k = int(now // SCAN_PERIOD_MS) + 1
        self._emitted = 0
        return "00", b""
