"""The console's core: keys in, announcements and trial-log events out; scans and walks.

:class:`SessionCore` holds what every action needs (the model, the selection, the output
helpers), dispatches keys to the actions registered by name (:mod:`app.console.actions`),
takes scans and moves the walking user, with the warnings that grow as danger nears
(:mod:`app.console.approach`). The actions themselves live in their own modules (``nav``,
``elements``, ``moves``, ``guiding``); :class:`app.console.session.ConsoleSession` puts them
together. Everything said goes through one :class:`~app.console.announcer.Announcer`; every
phrase comes from the message catalogues through the :class:`~app.phrasing.Phraser`; every
event of ``trial-log.md`` goes to ``on_event``.
"""

from __future__ import annotations

import logging
import math
import queue
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np

from app.config import Config
from app.console import browse
from app.console.actions import ACTIONS
from app.console.announcer import Announcer
from app.console.approach import Alert, ApproachTracker, floor_unseen
from app.console.events import EventSink
from app.console.surveyors import Survey, Surveyor
from app.console.walk import StepResult
from app.errors import DeviceError
from app.phrasing import Phraser
from app.speech import Priority

log = logging.getLogger("guidedog.console")

AUTO_HAZARDS = 3
"""At most this many hazards are called out automatically after a scan."""
RETRY_DELAY_S = 0.5
SPECIAL_KEYS = {"+": "plus", "-": "minus", "?": "question"}
SAME_ITEM_M = 0.6
"""After a step, the item of the same kind whose place is this near the selected one is the
same thing, and stays selected."""
MEMORY_CELL_M = 0.1
"""Cell size of the memory of the floor seen on earlier scans (scene coordinates)."""
KEY_POLL_S = 0.02
"""While the first scan runs, the worker looks for keys this often (seconds)."""
FLOOR_CHECK_BEYOND_M = 0.5
"""The floor that must be seen before a step forward runs from the step's end to this far
beyond the body's front (nearer, the scanner's blind cone hides the floor until a step
has been taken towards it; earlier scans fill it in)."""


def run_keys(session: SessionCore, keys: queue.Queue[str | None], start: bool,
             after: Callable[[], None] | None = None) -> None:
    """A front end's worker: ``session.start()`` (when ``start``), then every key of ``keys``
    in order until the session is over or ``None`` comes; a failing action is logged, never
    fatal. ``after`` runs after the start and after each key (the prompt's redraw).

    The start (the first scan) runs beside the worker: a key pressed meanwhile is answered
    at once (:meth:`SessionCore.acknowledge`: information speech cut, "Scanning" said) and
    done, in order, when the start is over.
    """
    early: list[str | None] = []
    if start:
        starter = threading.Thread(target=_start, args=(session,), name="guidedog-start",
                                   daemon=True)
        starter.start()
        while starter.is_alive():
            try:
                name = keys.get(timeout=KEY_POLL_S)
            except queue.Empty:
                continue
            if name is not None and not early:
                session.acknowledge(name)
            early.append(name)
        starter.join()
        if after is not None and not early:
            after()
    while not session.done:
        name = early.pop(0) if early else keys.get()
        if name is None:
            break
        try:
            session.handle_key(name)
        except Exception:  # a bug in one action must not end the session
            log.exception("key %s failed", name)
        if after is not None:
            after()


def _start(session: SessionCore) -> None:
    try:
        session.start()
    except Exception:  # a failed start is logged; the keys are still answered
        log.exception("the start failed")


def priority_of(hazard: Mapping[str, Any]) -> Priority:
    """The speech priority of a hazard's severity."""
    sev = hazard.get("severity")
    return "urgent" if sev == "urgent" else "info" if sev == "info" else "warning"


class Modal(Protocol):
    """A mode that takes the keys for a while (the elements list)."""

    def key(self, name: str) -> None:
        """Act on one key."""
        ...

    def prompt(self) -> str:
        """The prompt line while the mode is on."""
        ...


WalkHook = Callable[[list[StepResult]], None]
SettingSaver = Callable[[str, Any], bool]
"""Keeps one setting (``speech.rate_wpm``, value) the user changed; False when it cannot."""


def save_setting(key: str, value: Any) -> bool:
    """A :data:`SettingSaver` on the user's settings file (:func:`app.config.save_user_setting`);
    a file that cannot be written is a warning in the log and False, never an error."""
    from app.config import save_user_setting

    try:
        save_user_setting(key, value)
    except OSError as exc:
        log.warning("cannot save %s in your settings file (%s)", key, exc.strerror or exc)
        return False
    return True


class SessionCore:
    """Browse scans by keys; speak and print through one announcer; report events.

    Args:
        config: the merged configuration (``console``, ``speech``, ``analysis``).
        announcer: the one output channel.
        surveyor: where scans come from.
        phraser: the phrasing (default: from ``config.speech``).
        on_event: receives ``(type, **fields)`` for every trial-log event.
        sleep: waits between scanner retries (injected in tests).
    """

    def __init__(self, config: Config, announcer: Announcer, surveyor: Surveyor, *,
                 phraser: Phraser | None = None, on_event: EventSink | None = None,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.config = config
        self.announcer = announcer
        self.surveyor = surveyor
        self.phraser = phraser or Phraser.from_config(config.speech)
        self._on_event = on_event
        self._sleep = sleep
        self.keys: dict[str, str] = dict(config.console.keys)
        self.model: dict[str, Any] | None = None
        self.current: dict[str, Any] | None = None
        self.current_world: tuple[float, float] | None = None
        self.done = False
        self.scans = 0
        self.cursor: dict[str, int | None] = {}
        self.modal: Modal | None = None
        self.learn = False
        self.tracker = ApproachTracker(config.console.step_m, config.console.body_radius_m)
        self.after_walk: list[WalkHook] = []
        self.on_close: list[Callable[[], None]] = []
        self.save_setting: SettingSaver | None = None
        """Keeps the user's changes (the speech rate) for the next session; None: they last
        for this session only (trials, tests)."""
        self.memory: dict[tuple[int, int], int] = {}
        self.history_pos: int | None = None
        self.floor_unseen = False
        self.cane_told = False
        """The cane's use ("check it with your cane") has been said this session."""
        self.started = False
        """:meth:`start` is over (the first scan taken, or failed, and said)."""
        self.fuse: Callable[[Survey], dict[str, Any]] | None = None
        """Turns a fresh scan into the model browsed (``app.console.continuous``: the
        items with ids stable across rescans, in continuous mode the fused map); None: as
        it is."""
        self.answer_step: Callable[[], bool] | None = None
        """After a step or a turn, answers it without a new scan (continuous mode: from the
        fused map, the next scan in the background) and returns True; None or False: scan."""
        self._scanning = False
        self._closed = False
        self._lock = threading.RLock()

    # -- output helpers ----------------------------------------------------------------

    def emit(self, type: str, /, **fields: Any) -> None:
        """Send one event to ``on_event``; a failing sink is logged, never fatal."""
        if self._on_event is None:
            return
        try:
            self._on_event(type, **fields)
        except Exception:
            log.exception("the event sink failed on %s", type)

    def msg(self, name: str, n: float | None = None, /, **values: Any) -> str:
        """A catalogue message (see :meth:`app.phrasing.Phraser.message`)."""
        return self.phraser.message(name, n, **values)

    def say(self, text: str, priority: Priority = "browse", *,
            still_true: Callable[[], bool] | None = None) -> None:
        """Announce one line."""
        self.announcer.announce(text, priority, still_true=still_true)

    def say_lines(self, lines: Sequence[str], priority: Priority = "browse", *,
                  remember: bool = True, earcon: str = "", earcon_for: int = 0) -> None:
        """Announce several lines as one utterance (the first ``earcon_for`` heard as the
        earcon, see :meth:`~app.console.announcer.Announcer.announce_lines`)."""
        self.announcer.announce_lines(lines, priority, remember=remember, earcon=earcon,
                                      earcon_for=earcon_for)

    def key_label(self, name: str) -> str:
        """How a key is said: "h", "Shift h", "Enter", "Question mark"."""
        special = SPECIAL_KEYS.get(name, name)
        try:
            return self.msg(f"console.key.{special}")
        except KeyError:
            pass
        if len(name) == 1 and name.isalpha() and name.isupper():
            return self.msg("console.key.shift", keyname=name.lower())
        return name

    def action_label(self, action: str) -> str:
        """What an action does, in words (the action's name when the catalogues lack it)."""
        for section in ("console.action", "browsing.action"):
            try:
                return self.msg(f"{section}.{action}")
            except KeyError:
                continue
        return action.replace("_", " ")

    def key_for(self, action: str) -> str:
        """The first key bound to ``action``, said (or the action's name)."""
        for key, act in self.keys.items():
            if act == action:
                return self.key_label(key)
        return action

    def prompt(self) -> str:
        """The prompt line's text: plain, and it names the elements list's filter."""
        if self.modal is not None:
            return self.modal.prompt()
        return self.msg("console.prompt")

    @property
    def in_list(self) -> bool:
        """The elements list (or another modal mode) is open."""
        return self.modal is not None

    # -- the session -------------------------------------------------------------------

    def start(self) -> None:
        """Say the source, take the first scan (hazards first), say how to get help."""
        with self._lock:
            kind = self.surveyor.kind if self.surveyor.kind in ("scene", "file", "scanner",
                                                                "emulator") else "model"
            stem = getattr(self.surveyor, "stem", "")
            name = self.phraser.scene_name(stem, self.surveyor.name) if kind == "scene" \
                else self.surveyor.name
            self.say(self.msg(f"console.source.{kind}", name=name), "info")
            about = " ".join(self.phraser.scene_description(
                stem, getattr(self.surveyor, "description", "")).split())
            if kind == "scene" and about:      # scene-format.md: said when it is loaded
                self.say(about, "info")
            self.scan()
            self.say(self.msg("console.ready", keyname=self.key_for("help")), "info")
            self.started = True

    def acknowledge(self, name: str) -> None:
        """Answer a key pressed while the first scan runs, before it is done: information
        speech is cut (never a warning) and "Scanning" said, so the user knows the key was
        heard and why its answer waits."""
        if name in self.keys or name in ("c-c", "c-d"):
            self.announcer.hush()
            self.say(self.msg("console.scanning"), "browse",
                     still_true=lambda: not self.started)

    def close(self, reason: str = "quit", wait_s: float = 3.0) -> None:
        """End the session: let speech finish (up to ``wait_s``), log ``session_end``, close
        the speaker. Safe to call twice."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        for hook in self.on_close:
            hook()
        speaker = self.announcer.speaker
        if speaker is not None:
            speaker.wait_idle(wait_s)
        self.emit("session_end", reason=reason)
        if speaker is not None:
            speaker.close()

    def handle_key(self, name: str) -> bool:
        """Act on one key press, by its name (``h``, ``H``, ``enter``, ``escape``, ``up`` ...).

        A key that does something first cuts off information speech (never a warning).

        Args:
            name: the key as the key map names it (``config.console.keys``).

        Returns:
            False once the session is over (after quit).
        """
        with self._lock:
            if self.done:
                return False
            self.emit("key", key=name)
            action = self.keys.get(name)
            if name in ("c-c", "c-d"):
                self.do("quit")
            elif self.learn:
                if action == "learn":
                    self.do("learn")
                elif action is None:
                    self.say(self.msg("console.unknown_key", keyname=self.key_label(name),
                                      help=self.key_for("help")))
                else:
                    self.say(self.msg("console.key_line", keyname=self.key_label(name),
                                      action=self.action_label(action)))
            elif self.modal is not None:
                self.announcer.hush()
                self.modal.key(name)
            elif action is None:
                self.say(self.msg("console.unknown_key", keyname=self.key_label(name),
                                  help=self.key_for("help")))
            else:
                self.do(action)
            return not self.done

    def do(self, action: str) -> None:
        """Perform one action of the key map by its name (``next_hazard``, ``scan`` ...)."""
        with self._lock:
            found = ACTIONS.get(action)
            if found is None:
                self.say(self.msg("console.unknown_key", keyname=action,
                                  help=self.key_for("help")))
                return
            if action not in ("history", "history_forward"):
                self.history_pos = None
            if found.interrupts:
                self.announcer.hush()
            found.run(self)

    def no_scan(self) -> bool:
        """Say "No scan yet" and return True when there is no model."""
        if self.model is None:
            self.say(self.phraser.error("no_scan"))
            return True
        return False

    # -- the selection -----------------------------------------------------------------

    def to_world(self, point: Sequence[float]) -> tuple[float, float]:
        """A user-frame point of the current scan in scene coordinates (itself without a
        walking user)."""
        walker = self.surveyor.walker
        if walker is None:
            return (float(point[0]), float(point[1]))
        return walker.to_world((float(point[0]), float(point[1])))

    def to_user(self, point: Sequence[float]) -> tuple[float, float]:
        """Scene coordinates in the user frame of the current scan."""
        walker = self.surveyor.walker
        if walker is None:
            return (float(point[0]), float(point[1]))
        px, py = walker.position
        h = math.radians(walker.heading)
        dx, dy = float(point[0]) - px, float(point[1]) - py
        return (dx * math.cos(h) + dy * math.sin(h), -dx * math.sin(h) + dy * math.cos(h))

    def select(self, item: dict[str, Any]) -> None:
        """Make ``item`` the current item, remembering where it is."""
        self.current = item
        point = browse.point_of(item)
        self.current_world = self.to_world(point) if point is not None else None

    def focus(self, item: dict[str, Any], index: int, total: int,
              lead: Sequence[str] = (), earcon: str = "") -> None:
        """Select an item and say it ("Open door, 2 metres, 8 o'clock, 1 of 2"), after the
        ``lead`` lines ("No next hazard", "Top"), heard as ``earcon`` when one is given and
        the speaker plays it."""
        text = self.phraser.item(item, index, total)
        self.select(item)
        if lead:
            self.say_lines([*lead, text], earcon=earcon, earcon_for=len(lead))
        else:
            self.say(text)
        self.emit("focus", item=item.get("id"), kind=item.get("kind"), text=text)

    def _keep_selection(self) -> None:
        """After a rescan: the item of the same kind at the same place stays selected."""
        old, where = self.current, self.current_world
        self.current, self.cursor = None, {}
        if old is None or where is None or self.model is None:
            return
        kind = str(old.get("kind"))
        if self.fuse is not None and old.get("id") is not None:   # ids stable across rescans
            for i, item in enumerate(browse.items_of(self.model, kind)):
                if item.get("id") == old.get("id"):
                    self.cursor[kind] = i
                    self.select(item)
                    return
        here = self.to_user(where)
        best, best_d = None, SAME_ITEM_M
        for i, item in enumerate(browse.items_of(self.model, kind)):
            p = browse.point_of(item)
            if p is None:
                continue
            d = math.dist(here, (float(p[0]), float(p[1])))
            if d < best_d:
                best, best_d = (i, item), d
        if best is not None:
            self.cursor[kind] = best[0]
            self.current = best[1]
            self.current_world = where

    # -- scanning ----------------------------------------------------------------------

    def scan(self, *, after_walk: bool = False) -> bool:
        """Take and analyse a scan; call out hazards, then the summary.

        After a walk only the warnings of what is on the way are said, and no summary. A
        scanner that does not answer is tried again ``console.scan_retries`` times, saying
        so; a failure is said and logged, never raised.

        Args:
            after_walk: the scan follows a step or a turn.

        Returns:
            True when a new model was taken.
        """
        with self._lock:
            self.emit("scan_start", source=self.surveyor.name)
            self._scanning = True
            if not after_walk:
                self.say(self.msg("console.scanning"), "progress",
                         still_true=lambda: self._scanning)
            seed = self.config.analysis.seed + self.scans
            attempts = 1 + self.config.console.scan_retries
            survey = None
            try:
                for attempt in range(attempts):
                    try:
                        survey = self.surveyor.survey(seed,
                                                      None if after_walk else self._progress)
                        break
                    except DeviceError as exc:
                        self.emit("error", message=str(exc))
                        if attempt + 1 < attempts:
                            self.say(self.msg("console.device_retry"), "warning")
                            self._sleep(RETRY_DELAY_S)
                        else:
                            self.say(self.phraser.error("scanner_gone"), "warning")
                    except Exception as exc:  # a failed scan is said, never a crash
                        log.debug("scan failed", exc_info=True)
                        self.emit("error", message=f"{type(exc).__name__}: {exc}")
                        self.say(self.phraser.error("scan_failed"), "warning")
                        break
            finally:
                self._scanning = False
            if survey is None:
                return False
            self.scans += 1
            self.use_model(survey.model if self.fuse is None else self.fuse(survey))
            self.emit("scan_done", points=survey.points,
                      duration_ms=round(survey.duration_ms, 1), model=f"scan-{self.scans}")
            self.say_scan(after_walk=after_walk)
            return True

    def use_model(self, model: dict[str, Any]) -> None:
        """Make ``model`` the one browsed, the selection kept."""
        with self._lock:
            self.model = model
            self.modal = None
            self._keep_selection()

    def take_model(self, model: dict[str, Any], *, after_walk: bool) -> None:
        """:meth:`use_model`, then :meth:`say_scan`."""
        with self._lock:
            self.use_model(model)
            self.say_scan(after_walk=after_walk)

    def say_scan(self, *, after_walk: bool) -> None:
        """Say what the model shows: after a walk the warnings of what is on the way, else
        the hazards and the summary; then the floor check."""
        with self._lock:
            assert self.model is not None
            hazards = browse.items_of(self.model, "hazard")
            if after_walk:
                self._say_alerts(self.tracker.step(hazards, self.to_world, self.to_user))
                obstacle = self.tracker.obstacle(self.model, self.to_world)
                if obstacle is not None:
                    self._say_alerts([obstacle])
            else:
                self._call_out_hazards(hazards)
                self.tracker.seen(hazards, self.to_world)
                self.say(self.phraser.model_summary(self.model), "info")
            self._check_floor(after_walk)
            self._remember()

    def _progress(self, points: int) -> None:
        self.say(self.msg("console.analysing", points), "progress",
                 still_true=lambda: self._scanning)

    def warn(self, hazard: dict[str, Any], priority: Priority, lead: str = "",
             brief: bool = False) -> None:
        """Say one hazard warning (with "Stop" first when ``lead`` says so) and log it;
        ``brief``: the first callout's short form (:meth:`app.phrasing.Phraser.hazard_brief`)."""
        text = self.phraser.hazard_brief(hazard) if brief else self.phraser.hazard(hazard)
        if lead:
            text = self.msg("console.join").join((lead, text))
        self.say(text, priority)
        self.emit("warning", hazard=hazard.get("id"), type=hazard.get("type"),
                  distance=hazard.get("distance"), text=text, priority=priority)

    def _call_out_hazards(self, hazards: list[dict[str, Any]]) -> None:
        """The first callout of a scan's hazards, brief. A warning is never cut, so only the
        urgent ones (or, when none is, the first) are said as warnings; the others follow as
        information, which a key cuts: a key pressed meanwhile waits for one short line, not
        for every hazard in the room (they stay on ``h``)."""
        hazards = [h for h in hazards if h.get("severity", "warning") in ("urgent", "warning")]
        hazards = hazards[:AUTO_HAZARDS]
        urgent = [h for h in hazards if h.get("severity") == "urgent"]
        first = {id(h) for h in (urgent or hazards[:1])}
        for hazard in hazards:
            self.warn(hazard, priority_of(hazard) if id(hazard) in first else "info",
                      brief=True)

    def _say_alerts(self, alerts: list[Alert]) -> None:
        for a in alerts:
            if a.kind == "hazard":
                lead = self.msg("walking.stop") if a.stop else ""
                self.warn(a.item, "urgent" if a.urgent else priority_of(a.item), lead)
                continue
            kind = a.item.get("kind")
            what = (self.phraser.label(a.item) if kind in ("object", "wall")
                    else self.msg("walking.obstacle"))
            text = self.msg("walking.obstacle_ahead", what=what,
                            distance=self.phraser.distance(float(a.item["distance"])))
            priority: Priority = "urgent" if a.urgent else "warning"
            self.say(text, priority)
            self.emit("warning", hazard=a.item.get("id"), type="obstacle",
                      distance=a.item.get("distance"), text=text, priority=priority)

    # -- what the scans have shown -----------------------------------------------------

    def _remember(self) -> None:
        """Keep the current map's seen cells in scene coordinates (a walking user only)."""
        from app.routes.floormap import UNKNOWN, FloorMap

        if self.surveyor.walker is None or self.model is None:
            return
        fm = FloorMap.from_model(self.model)
        if fm is None:
            return
        rows, cols = np.nonzero(fm.cells != UNKNOWN)
        if not len(rows):
            return
        pts = np.stack([fm.origin[0] + (cols + 0.5) * fm.resolution,
                        fm.origin[1] + (rows + 0.5) * fm.resolution], axis=1)
        world = self._world_cells(pts)
        for key, code in zip(map(tuple, world.tolist()), fm.cells[rows, cols].tolist(),
                             strict=True):
            self.memory[key] = code

    def _world_cells(self, pts: np.ndarray) -> np.ndarray:
        walker = self.surveyor.walker
        assert walker is not None
        h = math.radians(walker.heading)
        px, py = walker.position
        wx = px + pts[:, 0] * math.cos(h) - pts[:, 1] * math.sin(h)
        wy = py + pts[:, 0] * math.sin(h) + pts[:, 1] * math.cos(h)
        return np.floor(np.stack([wx, wy], axis=1) / MEMORY_CELL_M).astype(np.int64)

    def remembered_codes(self, pts: np.ndarray) -> np.ndarray:
        """The map code earlier scans saw at each user-frame point (``?`` when none)."""
        out = np.full(len(pts), ord("?"), dtype=np.uint8)
        if not self.memory or self.surveyor.walker is None:
            return out
        for i, key in enumerate(map(tuple, self._world_cells(pts).tolist())):
            out[i] = self.memory.get(key, ord("?"))
        return out

    def floor_ahead_unseen(self) -> bool:
        """No floor seen (now or on earlier scans) beyond the next step (see
        :data:`FLOOR_CHECK_BEYOND_M`)."""
        if self.model is None:
            return True
        c = self.config.console
        return floor_unseen(self.model, c.step_m,
                            c.step_m + c.body_radius_m + FLOOR_CHECK_BEYOND_M, c.body_radius_m,
                            remembered=lambda p: self.remembered_codes(p) != ord("?"))

    def _check_floor(self, after_walk: bool) -> None:
        unseen = self.floor_ahead_unseen()
        if unseen and (not after_walk or not self.floor_unseen):
            self.say(self.msg("walking.floor_unseen"), "warning")
            self.emit("floor_unseen", text=self.msg("walking.floor_unseen"))
        self.floor_unseen = unseen

    # -- walking -----------------------------------------------------------------------

    def walk(self, forward: float = 0.0, turn: float = 0.0) -> list[StepResult]:
        """Move the user in a simulated scene, rescanning after every turn and step.

        Turns first (degrees, positive to the left), then walks ``forward`` metres (negative:
        back) in steps of at most ``console.step_m``, stopping at a collision or a fall, or
        when the floor ahead is not seen (the step is refused: ``refused`` event).

        Returns:
            The result of each turn and step taken.
        """
        with self._lock:
            walker = self.surveyor.walker
            if walker is None:
                self.say(self.msg("console.not_walkable"))
                return []
            results: list[StepResult] = []
            if self.model is None:  # no scan yet: look before the first step
                self.scan(after_walk=True)
            if turn:
                r = walker.turn(turn)
                results.append(r)
                key = "console.turned_left" if turn > 0 else "console.turned_right"
                self.say(self.msg(key, round(abs(turn))))
                self.emit("walk", position=list(r.position), heading=round(r.heading, 1),
                          turn=turn)
                self._look_after_step()
                self._after(results[-1:])
            remaining, sign = abs(forward), (1.0 if forward >= 0 else -1.0)
            while remaining > 1e-9 and not self.done:
                if sign > 0 and self.floor_ahead_unseen() and not self._cane_lets_go(results):
                    break
                d = min(self.config.console.step_m, remaining)
                r = walker.step(sign * d)
                results.append(r)
                if r.kind != "moved":
                    self._collision(r)
                    self._after(results[-1:])
                    break
                remaining -= d
                key = "console.walked_forward" if sign > 0 else "console.walked_back"
                self.say(self.msg(key, distance=self.phraser.distance(d)))
                self.emit("walk", position=[round(v, 3) for v in walker.position],
                          heading=round(walker.heading, 1), distance=round(sign * d, 3))
                self._look_after_step()
                self._after(results[-1:])
            return results

    def _cane_lets_go(self, results: list[StepResult]) -> bool:
        """The floor of the next step is not seen: when it lies in the scanner's blind cone
        the cane checks it (:mod:`app.console.cane`; "I cannot see the floor within 1 and a
        half metres; check it with your cane" said once), else the step is refused. A step
        refused, by the cane or for floor unseen beyond the cone, is a ``refused`` event and
        a ``refused`` result.

        Returns:
            True when the cane found level floor: the step may go.
        """
        from app.console.cane import blind_cone_m, cane_may_check, probe

        walker = self.surveyor.walker
        assert walker is not None and self.model is not None
        c = self.config.console
        where = {"position": [round(v, 3) for v in walker.position],
                 "heading": round(walker.heading, 1)}
        cone = blind_cone_m(self.model)
        if cone is None or not cane_may_check(
                self.model, c.step_m, c.step_m + c.body_radius_m + FLOOR_CHECK_BEYOND_M,
                c.body_radius_m, remembered=lambda p: self.remembered_codes(p) != ord("?")):
            text = self.msg("walking.step_refused")
            self.say(text, "warning")
            self.emit("refused", **where, reason="floor_unseen", text=text)
            results.append(StepResult("refused", "floor", walker.position, walker.heading,
                                      c.step_m))
            self._after(results[-1:])
            return False
        if not self.cane_told:
            self.cane_told = True
            self.say(self.msg("walking.cane_intro", distance=self.phraser.distance(cone)),
                     "warning")
        check = probe(walker, c.body_radius_m)
        if check.clear:
            text = self.msg("walking.cane_floor")
            self.say(text, "info")
            self.emit("cane", **where, found=check.found, distance=check.distance, text=text)
            self._remember_floor(check.checked)
            return True
        text = self.msg("walking.cane_found", what=self.msg(f"walking.cane.{check.found}"))
        self.say(text, "urgent")
        self.emit("cane", **where, found=check.found, distance=check.distance,
                  part=check.part, text=text)
        self.emit("refused", **where, reason="cane", text=text)
        results.append(StepResult("refused", check.part or check.found, walker.position,
                                  walker.heading, check.distance))
        self._after(results[-1:])
        return False

    def _remember_floor(self, world: np.ndarray) -> None:
        """Scene points the cane found level floor: known floor for later steps (a cell
        earlier scans saw keeps what they saw)."""
        if len(world) == 0:
            return
        cells = np.floor(np.asarray(world, dtype=np.float64) / MEMORY_CELL_M).astype(np.int64)
        for key in map(tuple, np.unique(cells, axis=0).tolist()):
            self.memory.setdefault(key, ord("."))

    def _look_after_step(self) -> None:
        """After a turn or a step: :attr:`answer_step` (continuous mode), else a new scan."""
        if self.answer_step is None or not self.answer_step():
            self.scan(after_walk=True)

    def _after(self, results: list[StepResult]) -> None:
        for hook in self.after_walk:
            hook(results)

    def _collision(self, stop: StepResult) -> None:
        what = self.part_word(stop.what)
        if stop.kind == "bump" and stop.height is not None:
            text = self.msg("walking.bump_at", what=what,
                            height=self.phraser.distance(stop.height))
        else:
            text = self.msg("console.bump" if stop.kind == "bump" else "console.fall",
                            what=what)
        self.say(text, "urgent")
        self.emit("collision", position=[round(v, 3) for v in stop.position],
                  heading=round(stop.heading, 1), hit=stop.what, kind=stop.kind, text=text,
                  **({"height": round(stop.height, 2)} if stop.height is not None else {}))

    def part_word(self, label: str) -> str:
        """The word for a scene part the user hit ("chair", "wall")."""
        try:
            return self.msg(f"console.part.{label}")
        except KeyError:
            return self.msg("console.part.unknown")


__all__ = ["Modal", "SessionCore", "priority_of"]
