"""One sweep of the real (or emulated) scanner: the laser streams while the servo turns.

:class:`HardwareScanner` drives a :class:`~app.hardware.hokuyo.LaserScanner` and a
:class:`~app.hardware.dynamixel.Servo`:

1. the servo goes to the start position; the sensor clock is compared with the host's (TM);
2. the laser streams (MD) while the servo turns ``sweep_deg`` at the configured speed, and a
   daemon thread reads Present Position as fast as the bus allows, each read timed;
3. the stream stops, the clocks are compared again (the two comparisons map host time to
   sensor time, rate included), and each beam gets its servo angle by interpolating the timed
   reads at the beam's own time (:func:`app.scan.lines.beam_times_ms`,
   :func:`app.scan.lines.interpolate_phi`);
4. the servo returns home.

The result is :class:`~app.scan.lines.ScanLines` for :func:`app.scan.lines.assemble`. Any
failure raises a :class:`~app.errors.DeviceError` subclass after switching the torque off; a
failed sweep returns nothing, never a partial block of lines.
"""

from __future__ import annotations

import atexit
import threading
import time
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.config import Config
from app.errors import DeviceError, InputError
from app.hardware import dxl, scip
from app.hardware.dynamixel import Ex106, Servo, TimedPosition
from app.hardware.errors import DeviceTimeout, ProtocolError
from app.hardware.hokuyo import ClockSync, LaserScanner, Scan, Utm30lx, host_ms
from app.scan.lines import ScanLines, beam_times_ms, interpolate_phi
from app.signals import terminations_raise

ProgressCallback = Callable[[float], None]
LinesCallback = Callable[[ScanLines], object]

#: Implausible position replies in a row (stale or forged status packets) before the sweep
#: is refused.
MAX_IMPLAUSIBLE = 20

#: Host milliseconds between the two clock comparisons before a streamed sweep.
RATE_WINDOW_MS = 250.0

#: The fractions of the sweep at which the progress callback is called.
PROGRESS_MARKS = (0.25, 0.5, 0.75)


@dataclass(frozen=True)
class SweepInfo:
    """What happened during the last sweep (for logs and tests).

    Attributes:
        lines: lines kept.
        scans: scans received.
        reads: timed servo reads.
        clock_rate: sensor ms per host ms (1 for real hardware, the time scale in emulation).
        duration_ms: sensor ms from the goal write to the end position.
    """

    lines: int
    scans: int
    reads: int
    clock_rate: float
    duration_ms: float


#: Scanners whose devices are open: closed (torque off) at interpreter exit whatever happened,
#: for a sweep in a worker thread when the main thread ends on a signal.
_OPEN_SCANNERS: weakref.WeakSet[HardwareScanner] = weakref.WeakSet()


def close_open_scanners() -> None:
    """Close every scanner still open (torque off); never raises."""
    for scanner in list(_OPEN_SCANNERS):
        scanner.close()


atexit.register(close_open_scanners)


class _Poller:
    """A daemon thread reading Present Position until stopped; failures are kept, not lost."""

    def __init__(self, servo: Servo, start: int, end: int, tolerance: int,
                 interval_s: float, stall_s: float, speed: int) -> None:
        self.servo = servo
        self.speed = speed
        self.goal_host_ms: float | None = None
        self.start_pos, self.end = start, end
        self.tolerance = tolerance
        self.margin = 3 * tolerance + 20        # units beyond the sweep a read may be
        self.interval_s = interval_s
        self.stall_s = stall_s
        self.reads: list[TimedPosition] = []
        self.arrived_host_ms: float | None = None
        self.error: BaseException | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="servo-poller", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10.0)

    def _run(self) -> None:
        last_pos, last_change = None, time.monotonic()
        try:
            self.servo.set_speed(self.speed)
            first = self.servo.read_position()
            sent = host_ms()
            self.servo.set_goal(self.end)
            with self._lock:
                # The servo cannot have moved before the goal was sent: a knot there keeps the
                # interpolation from smearing the start of the motion back in time.
                self.reads.append(first)
                self.reads.append(TimedPosition(sent, first.position, 0.0))
                self.goal_host_ms = host_ms()
            self._check(first, first.position)
            accepted, refused = first.position, 0
            while not self._stop.is_set():
                tp = self.servo.read_position()
                if not self._plausible(tp.position, accepted):
                    # a stale or forged status packet: asked again, never made a point
                    refused += 1
                    if refused > MAX_IMPLAUSIBLE:
                        self._check(tp, accepted)
                    continue
                accepted, refused = tp.position, 0
                with self._lock:
                    self.reads.append(tp)
                    if self.arrived_host_ms is None and abs(tp.position - self.end) \
                            <= self.tolerance:
                        self.arrived_host_ms = tp.host_ms
                if tp.position != last_pos:
                    last_pos, last_change = tp.position, time.monotonic()
                elif self.arrived_host_ms is None and \
                        time.monotonic() - last_change > self.stall_s:
                    raise DeviceTimeout(f"servo stopped moving at position {tp.position} "
                                        f"(expected to reach {self.end})")
                self._stop.wait(self.interval_s)
        except BaseException as exc:
            self.error = exc

    def _plausible(self, position: int, accepted: int) -> bool:
        """A position the servo can be at: within the sweep (and its margin) and not behind
        the last one accepted (the servo turns one way only)."""
        lo, hi = self.start_pos - self.margin, self.end + self.margin
        return lo <= position <= hi and position >= accepted - self.tolerance

    def _check(self, tp: TimedPosition, accepted: int) -> None:
        if not self._plausible(tp.position, accepted):
            raise ProtocolError(
                f"servo: position {tp.position} is implausible ({MAX_IMPLAUSIBLE} replies in a "
                f"row outside {self.start_pos - self.margin}..{self.end + self.margin} or "
                f"behind {accepted}); stale or forged status packets, no cloud made")

    def raise_if_failed(self) -> None:
        if self.error is not None:
            raise self.error

    def fraction(self) -> float:
        """How far the servo has got, 0..1."""
        with self._lock:
            if not self.reads:
                return 0.0
            pos = self.reads[-1].position
        span = self.end - self.start_pos
        return float(np.clip((pos - self.start_pos) / span, 0.0, 1.0)) if span else 1.0

    def snapshot(self) -> tuple[list[TimedPosition], float | None]:
        with self._lock:
            return list(self.reads), self.arrived_host_ms


class HardwareScanner:
    """The spinning scanner: sweeps into :class:`~app.scan.lines.ScanLines`.

    Args:
        config: the configuration (``sources`` for the ports, ``scanner`` for the sweep).
        laser: the laser driver (a :class:`Utm30lx` on ``sources.laser_port`` by default).
        servo: the servo driver (an :class:`Ex106` on ``sources.servo_port`` by default).
        home_speed: Moving Speed for going to the start (units of 0.111 rpm).
        poll_interval_s: pause between two Present Position reads.
        angle_margin: units beyond the sweep allowed by the angle limits.
        tolerance: units from a goal that count as arrived.
    """

    def __init__(self, config: Config, laser: LaserScanner | None = None,
                 servo: Servo | None = None, *, home_speed: int = 100,
                 poll_interval_s: float = 0.01, angle_margin: int = 80,
                 tolerance: int = 3) -> None:
        src, geom = config.sources, config.scanner
        self.geom = geom
        self.timeout_s = src.timeout_s
        if laser is None:
            if not src.laser_port:
                raise InputError("no laser port: set sources.laser_port or give --laser PORT")
            laser = Utm30lx(src.laser_port, src.laser_baudrate, src.timeout_s)
        if servo is None:
            if not src.servo_port:
                raise InputError("no servo port: set sources.servo_port or give --servo PORT")
            servo = Ex106(src.servo_port, src.servo_baudrate, src.servo_id, src.timeout_s)
        self.laser, self.servo = laser, servo
        self.home_speed = home_speed
        self.poll_interval_s = poll_interval_s
        self.tolerance = tolerance
        # servo_start_position is forward (phi 0); the sweep starts lead_in_deg before it
        self.start_pos = geom.servo_start_position \
            - int(round(geom.lead_in_deg / geom.servo_deg_per_unit))
        if self.start_pos < 0:
            raise InputError(f"a lead-in of {geom.lead_in_deg:g} degrees before position "
                             f"{geom.servo_start_position} starts at {self.start_pos}, below 0")
        self.end_pos = self.start_pos + int(round(geom.sweep_deg / geom.servo_deg_per_unit))
        if self.end_pos > 4095:
            raise InputError(f"a sweep of {geom.sweep_deg:g} degrees from position "
                             f"{self.start_pos} ends at {self.end_pos}, beyond 4095")
        self.limits = (max(0, self.start_pos - angle_margin),
                       min(4095, self.end_pos + angle_margin))
        deg_s = geom.sweep_deg / geom.sweep_time_s
        self.sweep_speed = max(1, min(1023, int(round(deg_s / dxl.DEG_S_PER_SPEED_UNIT))))
        self.request = scip.ScanRequest("MD", 0, geom.beams - 1, 1, 0, 0)
        self.last: SweepInfo | None = None
        self._open = False

    # --- life cycle -------------------------------------------------------------------------

    def open(self) -> None:
        """Open both devices, set the angle limits and switch the torque on."""
        if self._open:
            return
        _OPEN_SCANNERS.add(self)
        try:
            with terminations_raise():
                self.laser.open()
                self.servo.open()
                self.servo.set_angle_limits(*self.limits)
                self.servo.set_torque(True)
        except BaseException:
            self.close()
            raise
        self._open = True

    def close(self) -> None:
        """Laser off, torque off, ports closed; never raises."""
        self._open = False
        _OPEN_SCANNERS.discard(self)
        for device in (self.laser, self.servo):
            try:
                device.close()
            except Exception:   # close never raises: the other device is still closed
                pass

    def __enter__(self) -> HardwareScanner:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- the sweep --------------------------------------------------------------------------

    def _move(self, goal: int, speed: int, what: str) -> None:
        """Go to ``goal`` and wait until there (a servo that stops moving is a timeout)."""
        self.servo.set_speed(speed)
        self.servo.set_goal(goal)
        travel_deg = 260.0
        cap_s = travel_deg / (max(speed, 1) * dxl.DEG_S_PER_SPEED_UNIT) * 2 + 5 * self.timeout_s
        t0 = last_change = time.monotonic()
        last = None
        while True:
            pos = self.servo.read_position().position
            if abs(pos - goal) <= self.tolerance:
                return
            now = time.monotonic()
            if pos != last:
                last, last_change = pos, now
            if now - last_change > self.timeout_s or now - t0 > cap_s:
                raise DeviceTimeout(f"servo stopped at position {pos} {what} "
                                    f"(goal {goal})")
            time.sleep(self.poll_interval_s)

    def sweep(self, progress: ProgressCallback | None = None,
              on_lines: LinesCallback | None = None, block: int = 10) -> ScanLines:
        """One sweep: the servo turns ``sweep_deg`` while the laser streams; then it goes home.

        Args:
            progress: called with 0.25, 0.5 and 0.75 as the servo passes those fractions.
            on_lines: called during the sweep with each ``block`` of lines as they arrive
                (:meth:`app.analysis.stream.ScanStream.feed`): provisional lines, their clock
                mapped with the rate seen so far and their angles from the reads so far. The
                lines returned at the end are mapped with both clock comparisons.
            block: lines a block for ``on_lines``.

        Returns:
            The lines of the sweep (``stamp_ms`` from the start of the motion).

        Raises:
            DeviceError: a subclass for any device failure; the torque is off by then.
            KeyboardInterrupt: SIGINT, or :class:`~app.signals.Terminated` for SIGTERM, SIGHUP
                or SIGQUIT (in the main thread); the torque is off by then too.
        """
        self.open()
        try:
            with terminations_raise():
                lines = self._sweep(progress, on_lines, block)
                self._move(self.start_pos, self.home_speed, "returning home")
            return lines
        except BaseException:
            self.close()
            raise

    def _sweep(self, progress: ProgressCallback | None, on_lines: LinesCallback | None = None,
               block: int = 10) -> ScanLines:
        g = self.geom
        pre = self.laser.sync_clock() if on_lines is not None else None
        self._move(self.start_pos, self.home_speed, "going to the start")
        sync0 = self.laser.sync_clock()
        rate0 = 1.0
        if pre is not None:
            # the clock rate before the sweep, for the lines handed on during it: two
            # comparisons at least RATE_WINDOW_MS apart (the scans' arrival times are no clock)
            wait_ms = RATE_WINDOW_MS - (sync0.host_ms - pre.host_ms)
            if wait_ms > 0:
                time.sleep(wait_ms / 1000.0)
                sync0 = self.laser.sync_clock()
            rate0 = (sync0.sensor_ms - pre.sensor_ms) / (sync0.host_ms - pre.host_ms)
        self.laser.start_stream(self.request)
        # The poller thread starts the motion, so the stream is read from its first scan.
        poller = _Poller(self.servo, self.start_pos, self.end_pos, self.tolerance,
                         self.poll_interval_s, self.timeout_s, self.sweep_speed)
        poller.start()
        started = host_ms()
        scans: list[Scan] = []
        marks = list(PROGRESS_MARKS)
        cap_s = g.sweep_time_s * 3 + 5 * self.timeout_s
        sent = 0
        try:
            while True:
                scan = self.laser.read_scan()
                scans.append(scan)
                poller.raise_if_failed()
                if on_lines is not None and len(scans) - sent >= block:
                    sent = self._provisional(scans, sent, block, poller, sync0, rate0,
                                             on_lines)
                frac = poller.fraction()
                while marks and frac >= marks[0]:
                    mark = marks.pop(0)
                    if progress is not None:
                        progress(mark)
                _, arrived = poller.snapshot()
                if arrived is not None and host_ms() >= arrived + self._margin_ms(scans):
                    break
                if host_ms() - started > cap_s * 1000.0:
                    raise DeviceTimeout(f"the sweep did not end within {cap_s:g} s")
        finally:
            poller.stop()
        poller.raise_if_failed()
        # Every scan measured before the sensor took the QT is still queued: keep them.
        scans.extend(self.laser.stop_stream())
        sync1 = self.laser.sync_clock()
        for mark in marks:
            if progress is not None:
                progress(mark)
        reads, arrived = poller.snapshot()
        assert arrived is not None and poller.goal_host_ms is not None
        return self._lines(scans, reads, sync0, sync1, poller.goal_host_ms, arrived)

    def _provisional(self, scans: Sequence[Scan], sent: int, block: int, poller: _Poller,
                     sync0: ClockSync, rate: float, on_lines: LinesCallback) -> int:
        """Hand the next ``block`` scans to ``on_lines`` once the reads cover them, their
        clock mapped from ``sync0`` at ``rate``; returns how many scans have been handed on
        (or skipped: those before the motion)."""
        reads, _ = poller.snapshot()
        goal = poller.goal_host_ms
        chunk = scans[sent:sent + block]
        if goal is None or not reads or reads[-1].host_ms < chunk[-1].host_ms:
            return sent                         # the reads do not reach these lines yet

        def sensor(h: np.ndarray | float) -> np.ndarray:
            return sync0.sensor_ms + rate * (np.asarray(h, dtype=np.float64) - sync0.host_ms)

        read_t = sensor(np.array([r.host_ms for r in reads]))
        read_p = np.array([r.position for r in reads], dtype=np.float64)
        order = np.argsort(read_t, kind="stable")
        read_t, read_p = read_t[order], read_p[order]
        keep_r = np.concatenate([[True], np.diff(read_t) > 0])
        t_begin = float(sensor(goal))
        line_ms = self.geom.beams * self.geom.step_time_us / 1000.0
        kept = [s for s in chunk if s.stamp_ms + line_ms >= t_begin]
        if kept:
            on_lines(self._make_lines(kept, read_t[keep_r], read_p[keep_r], t_begin))
        return sent + len(chunk)

    def _rate(self, scans: Sequence[Scan]) -> float:
        """Sensor ms per host ms, from the stream itself (the time scale, in emulation)."""
        rate = 1.0
        if len(scans) >= 2:
            a, b = scans[0], scans[-1]
            if b.host_ms > a.host_ms and b.stamp_ms > a.stamp_ms:
                rate = (b.stamp_ms - a.stamp_ms) / (b.host_ms - a.host_ms)
        return rate

    def _margin_ms(self, scans: Sequence[Scan]) -> float:
        """Host ms to keep streaming after the servo's arrival: a few lines of sensor time.

        The scan that starts at the arrival is complete one line later; the sensor's clock
        rate (the time scale, in emulation) is estimated from the stream itself.
        """
        return 3 * self.geom.line_period_ms / self._rate(scans)

    def _arrival_knot(self, t: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Add the moment the servo reached the end, extrapolated at its constant speed.

        Without it the interpolation between the last read in motion and the first read at
        rest would smear the end of the sweep over a whole read interval.
        """
        moving = (p > self.start_pos + self.tolerance) & (p < self.end_pos - self.tolerance)
        at_end = np.nonzero(np.abs(p - self.end_pos) <= self.tolerance)[0]
        if moving.sum() < 2 or not at_end.size:
            return t, p
        slope, icpt = np.polyfit(t[moving], p[moving], 1)
        if not slope > 0:
            return t, p
        t_arrive = (self.end_pos - icpt) / slope
        first_end = at_end[0]
        last_moving = np.nonzero(moving)[0][-1]
        if not t[last_moving] < t_arrive < t[first_end] or last_moving > first_end:
            return t, p
        return (np.insert(t, first_end, t_arrive),
                np.insert(p, first_end, float(self.end_pos)))

    def _lines(self, scans: Sequence[Scan], reads: Sequence[TimedPosition], sync0: ClockSync,
               sync1: ClockSync, goal_host: float, arrived_host: float) -> ScanLines:
        g = self.geom
        span = sync1.host_ms - sync0.host_ms
        rate = (sync1.sensor_ms - sync0.sensor_ms) / span if span > 0 else 1.0
        if not rate > 0:
            raise ProtocolError("laser: its clock did not advance during the sweep")

        def sensor(h: np.ndarray | float) -> np.ndarray:
            return sync0.sensor_ms + rate * (np.asarray(h, dtype=np.float64) - sync0.host_ms)

        # A read's time is known to half its round trip: drop the slow ones (a busy host),
        # keep the quick ones and the knot at the goal write (round trip 0).
        # Reads at rest (start or end) are kept whatever their round trip: their position
        # does not depend on the time.
        rtt = np.array([r.round_trip_ms for r in reads])
        limit = max(3.0 * float(np.median(rtt)), 2.0)
        reads = [r for r in reads if r.round_trip_ms <= limit
                 or abs(r.position - self.end_pos) <= self.tolerance
                 or abs(r.position - self.start_pos) <= self.tolerance]
        read_t = sensor(np.array([r.host_ms for r in reads]))
        read_p = np.array([r.position for r in reads], dtype=np.float64)
        order = np.argsort(read_t, kind="stable")
        read_t, read_p = read_t[order], read_p[order]
        keep_r = np.concatenate([[True], np.diff(read_t) > 0])
        read_t, read_p = read_t[keep_r], read_p[keep_r]
        read_t, read_p = self._arrival_knot(read_t, read_p)
        t_begin, t_end = float(sensor(goal_host)), float(sensor(arrived_host))
        stamps = np.array([s.stamp_ms for s in scans], dtype=np.float64)
        line_ms = g.beams * g.step_time_us / 1000.0
        keep = (stamps + line_ms >= t_begin) & (stamps <= t_end)
        kept = [s for s, k in zip(scans, keep, strict=True) if k]
        if not kept:
            raise ProtocolError("laser: no scan line fell within the sweep")
        lines = self._make_lines(kept, read_t, read_p, t_begin)
        self.last = SweepInfo(lines=len(kept), scans=len(scans), reads=len(reads),
                              clock_rate=rate, duration_ms=t_end - t_begin)
        return lines

    def _make_lines(self, kept: Sequence[Scan], read_t: np.ndarray, read_p: np.ndarray,
                    t_begin: float) -> ScanLines:
        """Scans to lines: ranges, and each beam's angle from the reads (sensor times)."""
        g = self.geom
        for s in kept:
            if s.values_mm.size != g.beams:
                raise ProtocolError(f"laser: {s.values_mm.size} beams, expected {g.beams}")
        dmin = getattr(self.laser, "dmin_mm", 23)
        ranges = np.stack([s.ranges_m(dmin) for s in kept]).astype(np.float32)
        abs_stamps = np.array([s.stamp_ms for s in kept], dtype=np.float64)
        phi = interpolate_phi(beam_times_ms(abs_stamps, g), read_t, read_p, g)
        return ScanLines(stamp_ms=abs_stamps - t_begin, ranges_m=ranges,
                         phi_deg=phi.astype(np.float64))


def sweep_once(config: Config, progress: ProgressCallback | None = None,
               **kwargs: Any) -> ScanLines:
    """Open the configured devices, sweep once, switch the torque off and close them."""
    scanner = HardwareScanner(config, **kwargs)
    try:
        return scanner.sweep(progress)
    finally:
        scanner.close()


__all__ = ["PROGRESS_MARKS", "DeviceError", "HardwareScanner", "SweepInfo", "sweep_once"]
