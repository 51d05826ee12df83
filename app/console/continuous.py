"""Item ids stable across rescans, and continuous mode: scans fused while the user walks.

Every console session keeps a :class:`~app.fusion.FusedMap` of what its scans have shown, in
the world frame (a simulated scene's walking steps give each scan's pose; a cloud file or the
scanner stands still), so the same physical thing keeps its id across rescans and steps and
the selection follows it (:attr:`SessionCore.fuse`).

In continuous mode (``browse --continuous``, ``console.continuous``, or the ``continuous``
key, ``c`` by default) the scans repeat: a worker thread scans again as soon as the user has
moved (and every ``console.continuous_idle_s`` seconds standing still) and fuses each scan into
the map, so what is behind the user is remembered and browsable. A step or a turn is answered
at once from the fused map seen from the new pose (:attr:`SessionCore.answer_step`: the
approach warnings, the obstacle ahead, the floor check), and the next scan runs in the
background. Only changes are said: "New: open door, 3 metres, 10 o'clock", "Person, now
2 metres, 1 o'clock", "Gone: chair, ..."; hazards first, a new urgent hazard at once.
"""

from __future__ import annotations

import copy
import logging
import math
import statistics
import threading
import time
from typing import Any

from app.config import Config
from app.console import browse
from app.console.actions import action
from app.console.core import SessionCore, priority_of
from app.console.surveyors import SourceSurveyor, Survey
from app.fusion import SAME_M, Change, FusedMap, Pose, register_clouds, user_points
from app.speech import Priority

log = logging.getLogger("guidedog.console")

MIN_FITNESS = 0.3
"""A registration that matched less of a scan's points than this is not trusted."""


class Continuous:
    """The fused map of one session and its continuous mode.

    Args:
        session: the session (its surveyor, walker, lock and output).
        clock: the clock of the update times (:attr:`update_times`).
    """

    def __init__(self, session: SessionCore, clock: Any = time.perf_counter) -> None:
        self.s = session
        self.map = FusedMap()
        self.on = False
        self.update_times: list[float] = []
        """When each fused scan of continuous mode was taken into the map (``clock``)."""
        self.costs: list[tuple[float, float]] = []
        """Each background scan's seconds of wall clock and of the worker's processor time
        (scan and analysis; :func:`measure_walk` reports them)."""
        self._clock = clock
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._scanned_at: Pose | None = None
        self._registered = Pose()
        self._last_cloud: Any = None
        session.fuse = self.fused
        session.answer_step = self.answer_step
        session.on_close.append(self.close)
        self.on = bool(session.config.console.continuous)   # the worker starts after a scan

    # -- the pose and the map ----------------------------------------------------------

    def pose(self) -> Pose:
        """Where the user stands now: a simulated scene's walker, else where the scans
        registered so far put the scanner (the first scan's place when none moved it)."""
        w = self.s.surveyor.walker
        return self._registered if w is None else Pose(w.position[0], w.position[1],
                                                       w.heading)

    def register(self, survey: Survey) -> None:
        """In continuous mode, a scan of a source that does not walk (the scanner carried, a
        cloud file) registered to the one before it (:func:`app.fusion.register_clouds`,
        point-to-plane ICP on the floor-aligned clouds, from the last pose): the scanner's
        pose moves by what the registration found, unless it matched less than
        :data:`MIN_FITNESS` of the points (then it is taken to have stood still)."""
        if not self.on or self.s.surveyor.walker is not None or survey.cloud is None:
            return
        pts = user_points(survey.cloud, survey.model)
        if pts is None:
            return
        if self._last_cloud is not None:
            reg = register_clouds(self._last_cloud, pts)
            if reg.fitness >= MIN_FITNESS:
                prev = self._registered
                x, y = prev.to_world((reg.pose.x, reg.pose.y))
                self._registered = Pose(float(x), float(y),
                                        (prev.heading + reg.pose.heading + 180.0) % 360.0
                                        - 180.0)
        self._last_cloud = pts

    def fused(self, survey: Survey) -> dict[str, Any]:
        """A fresh scan (taken from where the user stands now) into the map: its items with
        their stable ids, and in continuous mode all that the map remembers."""
        self.register(survey)
        pose = self.pose()
        changes = self.map.update(survey.model, pose)
        self._scanned_at = pose
        if self.on:
            self._say_changes(changes)
            self._start_worker()
        return self._view(pose)

    def _view(self, pose: Pose) -> dict[str, Any]:
        out = self.map.model_at(pose, remembered=self.on)
        assert out is not None
        return out

    # -- continuous mode ---------------------------------------------------------------

    def answer_step(self) -> bool:
        """In continuous mode: the step just taken answered from the fused map (the worker
        scans again in the background); False otherwise (the caller scans)."""
        if not self.on or self.map.latest is None:
            return False
        with self.s._lock:
            self.s.take_model(self._view(self.pose()), after_walk=True)
        self._wake.set()
        return True

    def set(self, on: bool) -> None:
        """Continuous mode on (the worker starts) or off (it stops; the browsed model is the
        latest scan's again)."""
        if on == self.on:
            return
        self.on = on
        if on:
            self._start_worker()
        else:
            self._stop_worker(join=False)   # a key holds the lock a scan in flight waits for

    def _start_worker(self) -> None:
        if self._thread is not None or self.s.done:
            return
        self._stop = threading.Event()      # each worker its own: an old one never restarts
        self._wake.set()
        self._thread = threading.Thread(target=self._run, args=(self._stop,),
                                        name="guidedog-continuous", daemon=True)
        self._thread.start()

    def _stop_worker(self, join: bool) -> None:
        self._stop.set()
        self._wake.set()
        thread, self._thread = self._thread, None
        if join and thread is not None and thread is not threading.current_thread():
            thread.join(timeout=10.0)

    def close(self) -> None:
        """Stop the worker (the session ends) and wait for it a while."""
        self.on = False
        self._stop_worker(join=True)

    def _run(self, stop: threading.Event) -> None:
        idle = self.s.config.console.continuous_idle_s
        while not stop.is_set() and not self.s.done:
            self._wake.wait(timeout=idle)
            self._wake.clear()
            if stop.is_set() or self.s.done:
                break
            try:
                self.update_now()
            except Exception:  # a failed scan is logged; the mode goes on
                log.exception("continuous scan failed")
            if self._scanned_at is not None and self._scanned_at != self.pose():
                self._wake.set()      # the user moved during that scan: again at once

    def update_now(self) -> bool:
        """One scan of continuous mode, fused into the map: the scan from where the user
        stands now is taken outside the session's lock (the user may step meanwhile); the
        changes are said and the browsed model is the map seen from the user's pose then.

        Returns:
            True when a scan was fused.
        """
        s = self.s
        with s._lock:
            if s.done:
                return False
            pose = self.pose()
            seed = s.config.analysis.seed + s.scans
            s.scans += 1
            surveyor = s.surveyor
            if isinstance(surveyor, SourceSurveyor) and surveyor.walker is not None:
                surveyor = copy.copy(surveyor)          # the pose now, whatever comes next
                surveyor.walker = copy.copy(s.surveyor.walker)
        t0, c0 = time.perf_counter(), time.thread_time()
        survey = surveyor.survey(seed)      # outside the lock: keys are answered meanwhile
        self.costs.append((time.perf_counter() - t0, time.thread_time() - c0))
        with s._lock:
            if s.done or not self.on:
                return False
            if s.surveyor.walker is None:
                self.register(survey)
                pose = self.pose()
            changes = self.map.update(survey.model, pose)
            self._scanned_at = pose
            self.update_times.append(self._clock())
            s.model = self._view(self.pose())
            s._keep_selection()
            s.emit("scan_done", points=survey.points, duration_ms=round(survey.duration_ms, 1),
                   model=f"scan-{s.scans}")
            self._say_changes(changes)
            s._check_floor(True)
            s._remember()
        return True

    def updates_per_second(self) -> float | None:
        """Fused scans a second over the last ones taken (None: fewer than two)."""
        t = self.update_times
        if len(t) < 2 or t[-1] <= t[0]:
            return None
        return (len(t) - 1) / (t[-1] - t[0])

    # -- saying the changes ------------------------------------------------------------

    def _say_changes(self, changes: list[Change]) -> None:
        s = self.s
        for c in _without_doubles(changes):
            item = {**c.item, "kind": c.kind}
            priority: Priority = priority_of(item) if c.kind == "hazard" else "info"
            if c.what == "moved":
                text = s.msg("continuous.moved", what=s.phraser.label(item),
                             distance=s.phraser.distance(float(item.get("distance") or 0.0)),
                             direction=s.phraser.direction(browse.bearing(item)))
            else:
                text = s.msg(f"continuous.{c.what}", what=s.phraser.item(item))
                if c.what == "gone" and priority == "urgent":
                    priority = "warning"
            s.say(text, priority)
            s.emit("change", change=c.what, item=item.get("id"), kind=c.kind, text=text)


def _without_doubles(changes: list[Change]) -> list[Change]:
    """The changes without an object's that a low-obstacle hazard's says already (the model
    has a low box both as a hazard and as an object: "New: Low box" is enough)."""
    said = [c for c in changes if c.kind == "hazard" and c.item.get("object_class")]
    out = []
    for c in changes:
        if c.kind == "object" and any(
                h.what == c.what and h.item.get("object_class") == c.item.get("class")
                and _near(h.item.get("position"), c.item.get("center")) for h in said):
            continue
        out.append(c)
    return out


def _near(a: Any, b: Any, within_m: float = SAME_M) -> bool:
    return a is not None and b is not None and \
        math.hypot(float(a[0]) - float(b[0]), float(a[1]) - float(b[1])) < within_m


def measure_walk(config: Config, source: str, steps: int = 8,
                 pace_s: float = 0.5) -> dict[str, Any]:
    """Continuous mode's figures on a walk in a simulated scene (``guidedog bench``): a step
    forward every ``pace_s`` seconds (half a metre at 1 metre a second by default) while the
    worker fuses scans in the background; no speech.

    Returns:
        ``updates_per_second`` (fused scans a second of wall clock over the walk),
        ``process_ms_per_update`` (the process's processor time over the walk, all its
        threads, per fused scan: what one update costs, whatever else loads the machine),
        ``scan_median_ms`` and ``scan_process_median_ms`` (one background scan and its
        analysis: wall clock, the worker's processor time), ``step_answer_median_ms`` (a
        step answered from the fused map) and ``scan_step_median_ms`` (the same step with a
        whole scan, continuous mode off), and the counts.
    """
    import dataclasses

    from app.console.session import build_session
    from app.speech import NoneBackend

    def make(on: bool) -> Any:
        cfg = dataclasses.replace(config, console=dataclasses.replace(
            config.console, continuous=on))
        return build_session(cfg, source, backend=NoneBackend(), printer=lambda _line: None,
                             mode="screen-reader")

    def walk(session: Any, n: int, pace: float) -> list[float]:
        took = []
        for _ in range(n):
            t0 = time.perf_counter()
            session.walk(forward=session.config.console.step_m)
            took.append(time.perf_counter() - t0)
            time.sleep(max(0.0, pace - took[-1]))
        return took

    plain = make(False)
    plain.start()
    scan_steps = walk(plain, min(3, steps), 0.0)
    plain.close(wait_s=0.0)
    s = make(True)
    s.start()
    cont: Continuous = s.continuous
    wait = time.monotonic() + 60.0
    while not cont.update_times and time.monotonic() < wait:
        time.sleep(0.05)                    # the worker's first scan, standing still
    first = len(cont.update_times)
    t0, p0 = time.perf_counter(), time.process_time()
    answers = walk(s, steps, pace_s)
    walked, cpu = time.perf_counter() - t0, time.process_time() - p0
    fused = len(cont.update_times) - first
    costs = cont.costs[first:] or cont.costs
    s.close(wait_s=0.0)

    def median_ms(v: list[float]) -> float | None:
        return round(statistics.median(v) * 1000.0, 1) if v else None

    return {"source": source, "steps": steps, "pace_s": pace_s,
            "walk_s": round(walked, 2), "fused_scans": fused,
            "updates_per_second": round(fused / walked, 2) if walked > 0 else None,
            "process_ms_per_update": round(cpu * 1000.0 / fused, 1) if fused else None,
            "scan_median_ms": median_ms([c[0] for c in costs]),
            "scan_process_median_ms": median_ms([c[1] for c in costs]),
            "step_answer_median_ms": median_ms(answers),
            "scan_step_median_ms": median_ms(scan_steps), "target_updates_per_second": 1.0}


@action("continuous")
def toggle_continuous(s: SessionCore) -> None:
    """``c``: continuous mode on or off."""
    cont: Continuous | None = getattr(s, "continuous", None)
    if cont is None:
        return
    cont.set(not cont.on)
    s.say(s.msg("continuous.on" if cont.on else "continuous.off"))


__all__ = ["Continuous", "measure_walk", "toggle_continuous"]
