"""The console's logic: keys in, announcements and trial-log events out; no terminal.

:class:`ConsoleSession` is what both front ends drive: the prompt_toolkit application
(:mod:`app.console.app`) feeds it the keys the user presses, a trial runner feeds it the keys
of a script. Everything it says goes through one :class:`~app.console.announcer.Announcer`
(printed and spoken, in order); every phrase comes from the message catalogues through the
:class:`~app.phrasing.Phraser`; every event of ``trial-log.md`` goes to ``on_event``.

Typical headless use::

    session = build_session(config, "scenes/seminar_room.yaml", on_event=log)
    session.start()                # says the source, scans, hazards first, then the summary
    session.handle_key("h")        # next hazard
    session.walk(forward=1.0)      # in a simulated scene
    session.close("script done")
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

from app.config import Config
from app.console import browse
from app.console.announcer import Announcer, Mode, Printer
from app.console.events import EventSink, speech_listener
from app.console.surveyors import SourceSurveyor, Surveyor
from app.console.walk import StepResult
from app.errors import DeviceError
from app.phrasing import Phraser
from app.speech import Backend, NoneBackend, Priority, make_speaker
from app.vocabulary import URGENT_WITHIN_M, is_ahead

log = logging.getLogger("guidedog.console")

WARN_SAME_M = 0.6
"""A hazard of the same type within this distance (scene metres) of one already warned is the
same hazard."""
AUTO_HAZARDS = 3
"""At most this many hazards are called out automatically after a scan."""
HISTORY_READ = 10
"""``R`` reads back this many of the latest messages."""
RATE_LIMITS = (80, 450)
RETRY_DELAY_S = 0.5
SPECIAL_KEYS = {"+": "plus", "-": "minus", "?": "question"}
KIND_WORDS = ("hazard", "door", "window", "wall", "object")


def _priority_of(hazard: Mapping[str, Any]) -> Priority:
    sev = hazard.get("severity")
    return "urgent" if sev == "urgent" else "info" if sev == "info" else "warning"


class _ElementsList:
    """The state of the open elements list: items, their labels, the filter, the selection."""

    def __init__(self, items: list[dict[str, Any]], labels: list[str]) -> None:
        self.items = items
        self.labels = labels
        self.filter = ""
        self.shown = list(range(len(items)))
        self.selected = 0

    def refilter(self) -> None:
        self.shown = browse.matches(self.labels, self.filter)
        self.selected = 0


@dataclasses.dataclass
class _Guidance:
    """A route being followed: planned on one scan whose user frame starts at ``origin`` with
    ``heading`` (scene coordinates), the leg reached, and the haptic channel when there is one."""

    route: Any
    origin: tuple[float, float]
    heading: float
    planner: Any
    leg: int = 0
    haptics: Any = None
    field: Any = None
    last: Any = None


class ConsoleSession:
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
        self.done = False
        self.scans = 0
        self._cursor: dict[str, int | None] = {}
        self._list: _ElementsList | None = None
        self._learn = False
        self._warned: list[tuple[str, float, float]] = []
        self._guide: _Guidance | None = None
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

    def say(self, text: str, priority: Priority = "browse") -> None:
        """Announce one line."""
        self.announcer.announce(text, priority)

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
        """What an action does, in words (the action's name when the catalogue lacks it)."""
        try:
            return self.msg(f"console.action.{action}")
        except KeyError:
            return action.replace("_", " ")

    def key_for(self, action: str) -> str:
        """The first key bound to ``action``, said (or the action's name)."""
        for key, act in self.keys.items():
            if act == action:
                return self.key_label(key)
        return action

    def prompt(self) -> str:
        """The prompt line's text: plain, and it names the elements list's filter."""
        if self._list is not None:
            return self.msg("console.prompt_list", filter=self._list.filter)
        return self.msg("console.prompt")

    @property
    def in_list(self) -> bool:
        """The elements list is open."""
        return self._list is not None

    # -- the session -------------------------------------------------------------------

    def start(self) -> None:
        """Say the source, take the first scan (hazards first), say how to get help."""
        with self._lock:
            kind = self.surveyor.kind if self.surveyor.kind in ("scene", "file",
                                                                "scanner") else "model"
            self.say(self.msg(f"console.source.{kind}", name=self.surveyor.name), "info")
            self.scan()
            self.say(self.msg("console.ready", keyname=self.key_for("help")), "info")

    def close(self, reason: str = "quit", wait_s: float = 3.0) -> None:
        """End the session: let speech finish (up to ``wait_s``), log ``session_end``, close
        the speaker. Safe to call twice."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._close_guidance()
        speaker = self.announcer.speaker
        if speaker is not None:
            speaker.wait_idle(wait_s)
        self.emit("session_end", reason=reason)
        if speaker is not None:
            speaker.close()

    def handle_key(self, name: str) -> bool:
        """Act on one key press, by its name (``h``, ``H``, ``enter``, ``escape``, ``up`` ...).

        Args:
            name: the key as the key map names it (``config.console.keys``).

        Returns:
            False once the session is over (after quit).
        """
        with self._lock:
            if self.done:
                return False
            self.emit("key", key=name)
            if name in ("c-c", "c-d"):
                self._quit()
            elif self._learn:
                self._learn = False
                action = self.keys.get(name)
                if action is None:
                    self.say(self.msg("console.unknown_key", keyname=self.key_label(name),
                                      help=self.key_for("help")))
                else:
                    self.say(self.msg("console.key_line", keyname=self.key_label(name),
                                      action=self.action_label(action)))
            elif self._list is not None:
                self._list_key(name)
            else:
                action = self.keys.get(name)
                if action is None:
                    self.say(self.msg("console.unknown_key", keyname=self.key_label(name),
                                      help=self.key_for("help")))
                else:
                    self.do(action)
            return not self.done

    def do(self, action: str) -> None:
        """Perform one action of the key map by its name (``next_hazard``, ``scan`` ...)."""
        with self._lock:
            direction, _, kind = action.partition("_")
            if direction in ("next", "previous") and kind in KIND_WORDS:
                self._step_kind(kind, direction == "next")
                return
            if action.startswith("level_") and action[6:].isdigit():
                self._level(int(action[6:]))
                return
            handler = {
                "scan": self.scan, "elements_list": self._open_list,
                "details": self._details, "around_me": self._around, "ahead": self._ahead,
                "repeat": self._repeat, "history": self._history,
                "stop_speech": self.announcer.stop, "faster": lambda: self._rate(+1),
                "slower": lambda: self._rate(-1), "help": self._help, "learn": self._learn_on,
                "step_forward": lambda: self.walk(forward=self.config.console.step_m),
                "step_back": lambda: self.walk(forward=-self.config.console.step_m),
                "turn_left": lambda: self.walk(turn=self.config.console.turn_deg),
                "turn_right": lambda: self.walk(turn=-self.config.console.turn_deg),
                "guide": self._start_guidance,
                "stop_guidance": self._stop_guidance,
                "quit": self._quit,
            }.get(action)
            if handler is None:
                self.say(self.msg("console.unknown_key", keyname=action,
                                  help=self.key_for("help")))
                return
            handler()

    def _quit(self) -> None:
        self.say(self.msg("console.goodbye"), "info")
        self.done = True

    # -- scanning ----------------------------------------------------------------------

    def scan(self, *, after_walk: bool = False) -> bool:
        """Take and analyse a scan; call out hazards, then the summary.

        After a walk only new hazards ahead are called out, and no summary. A scanner that
        does not answer is tried again ``console.scan_retries`` times, saying so; a failure
        is said and logged, never raised.

        Args:
            after_walk: the scan follows a step or a turn.

        Returns:
            True when a new model was taken.
        """
        with self._lock:
            self.emit("scan_start", source=self.surveyor.name)
            if not after_walk:
                self.say(self.msg("console.scanning"), "progress")
            seed = self.config.analysis.seed + self.scans
            attempts = 1 + self.config.console.scan_retries
            survey = None
            for attempt in range(attempts):
                try:
                    survey = self.surveyor.survey(seed, None if after_walk else self._progress)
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
            if survey is None:
                return False
            self.scans += 1
            had_floor = self.model is not None and self.model.get("floor") is not None
            self._set_model(survey.model)
            self.emit("scan_done", points=survey.points,
                      duration_ms=round(survey.duration_ms, 1), model=f"scan-{self.scans}")
            if after_walk:
                self._warn_new_hazards()
                if had_floor and survey.model.get("floor") is None:
                    self.say(self.phraser.error("no_floor"), "warning")
            else:
                self._call_out_hazards()
                self.say(self.phraser.model_summary(survey.model), "info")
            return True

    def _progress(self, points: int) -> None:
        self.say(self.msg("console.analysing", points), "progress")

    def _set_model(self, model: dict[str, Any]) -> None:
        self.model = model
        self.current = None
        self._cursor = {}
        self._list = None

    def _hazard_world(self, hazard: Mapping[str, Any]) -> tuple[float, float] | None:
        point = hazard.get("position")
        walker = self.surveyor.walker
        if point is None:
            return None
        return walker.to_world(point) if walker is not None else (float(point[0]),
                                                                   float(point[1]))

    def _already_warned(self, hazard: Mapping[str, Any]) -> bool:
        where = self._hazard_world(hazard)
        if where is None:
            return False
        kind = str(hazard.get("type"))
        return any(k == kind and math.dist(where, (x, y)) < WARN_SAME_M
                   for k, x, y in self._warned)

    def _warn(self, hazard: dict[str, Any], priority: Priority) -> None:
        text = self.phraser.hazard(hazard)
        self.say(text, priority)
        where = self._hazard_world(hazard)
        if where is not None:
            self._warned.append((str(hazard.get("type")), *where))
        self.emit("warning", hazard=hazard.get("id"), type=hazard.get("type"),
                  distance=hazard.get("distance"), text=text)

    def _call_out_hazards(self) -> None:
        hazards = [h for h in browse.items_of(self.model, "hazard")
                   if h.get("severity", "warning") in ("urgent", "warning")]
        for hazard in hazards[:AUTO_HAZARDS]:
            self._warn(hazard, _priority_of(hazard))

    def _warn_new_hazards(self) -> None:
        for hazard in browse.items_of(self.model, "hazard"):
            # after a step, the new hazards ahead are warned; one this near as urgent
            if not is_ahead(browse.bearing(hazard)) or self._already_warned(hazard):
                continue
            near = float(hazard.get("distance") or math.inf) <= URGENT_WITHIN_M
            self._warn(hazard, "urgent" if near else _priority_of(hazard))

    # -- walking -----------------------------------------------------------------------

    def walk(self, forward: float = 0.0, turn: float = 0.0) -> list[StepResult]:
        """Move the user in a simulated scene, then rescan from there.

        Turns first (degrees, positive to the left), then walks ``forward`` metres (negative:
        back) in steps of at most ``console.step_m``, stopping at a collision or a fall.

        Returns:
            The result of each turn and step taken.
        """
        with self._lock:
            walker = self.surveyor.walker
            if walker is None:
                self.say(self.msg("console.not_walkable"))
                return []
            results: list[StepResult] = []
            if turn:
                r = walker.turn(turn)
                results.append(r)
                key = "console.turned_left" if turn > 0 else "console.turned_right"
                self.say(self.msg(key, round(abs(turn))))
                self.emit("walk", position=list(r.position), heading=round(r.heading, 1),
                          turn=turn)
            moved = 0.0
            stop: StepResult | None = None
            remaining, sign = abs(forward), (1.0 if forward >= 0 else -1.0)
            while remaining > 1e-9:
                d = min(self.config.console.step_m, remaining)
                r = walker.step(sign * d)
                results.append(r)
                if r.kind != "moved":
                    stop = r
                    break
                moved += d
                remaining -= d
            if moved:
                key = "console.walked_forward" if sign > 0 else "console.walked_back"
                self.say(self.msg(key, distance=self.phraser.distance(moved)))
                self.emit("walk", position=[round(v, 3) for v in walker.position],
                          heading=round(walker.heading, 1), distance=round(sign * moved, 3))
            if stop is not None:
                what = self._part_word(stop.what)
                key = "console.bump" if stop.kind == "bump" else "console.fall"
                self.say(self.msg(key, what=what), "urgent")
                self.emit("collision", position=[round(v, 3) for v in stop.position],
                          heading=round(stop.heading, 1), hit=stop.what, kind=stop.kind,
                          text=self.msg(key, what=what))
            if turn or moved:
                self.scan(after_walk=True)
                self._guidance_step()
            return results

    # -- guidance ----------------------------------------------------------------------

    def _user_pose(self) -> tuple[float, float, float]:
        """Where the user is now in the frame of the scan the route was planned on."""
        g = self._guide
        walker = self.surveyor.walker
        if g is None or walker is None:
            return 0.0, 0.0, 0.0
        dx, dy = walker.position[0] - g.origin[0], walker.position[1] - g.origin[1]
        h = math.radians(g.heading)
        x = dx * math.cos(h) + dy * math.sin(h)
        y = -dx * math.sin(h) + dy * math.cos(h)
        return x, y, walker.heading - g.heading

    def _start_guidance(self) -> None:
        """``g``: plan a route to the current item and say it; steps then update it."""
        from app.routes import Planner, describe_route

        if self._no_scan():
            return
        if self.current is None:
            self.say(self.msg("console.guide_choose", keyname=self.key_for("next_door")))
            return
        planner = Planner.from_model(self.model, self.config.routes)
        route = planner.plan_to_item(self.current) if planner is not None else None
        lines = describe_route(route, self.phraser)
        self.say(self.phraser.join(lines), "info")
        if route is None:
            self._guide = None
            return
        walker = self.surveyor.walker
        origin = walker.position if walker is not None else (0.0, 0.0)
        heading = walker.heading if walker is not None else 0.0
        self._guide = _Guidance(route=route, origin=origin, heading=heading, planner=planner)
        from app.routes import Pose, next_instruction

        self._guide.last = next_instruction(route, Pose(0.0, 0.0, 0.0), self.phraser)
        self.emit("guidance", item=self.current.get("id"), text=self.phraser.join(lines),
                  length_m=round(route.length_m, 2))
        self._haptic_cue()

    def _guidance_step(self) -> None:
        from app.routes import Pose, next_instruction

        g = self._guide
        if g is None:
            return
        x, y, heading = self._user_pose()
        ins = next_instruction(g.route, Pose(x, y, heading), self.phraser, from_leg=g.leg)
        g.leg = ins.leg
        g.last = ins
        self.say(ins.text, "info")
        self.emit("guidance", text=ins.text, arrived=ins.arrived)
        if ins.arrived:
            self._close_guidance()
        else:
            self._haptic_cue(ins.waypoint)

    def _haptic_cue(self, waypoint: tuple[float, float] | None = None) -> None:
        """One haptic cue for the user's pose, when a haptic backend is configured."""
        g = self._guide
        if g is None or self.config.haptics.backend == "none":
            return
        from app.haptics import HapticField, make_backend

        if g.haptics is None:
            g.haptics = make_backend(self.config.haptics,
                                     notify=lambda key: self.say(self.msg(key), "info"))
            g.field = HapticField(g.planner.map, self.config.haptics,
                                  contact_m=self.config.routes.clearance_m)
        x, y, heading = self._user_pose()
        if waypoint is None and len(g.route.waypoints) > 1:
            waypoint = tuple(g.route.waypoints[1])
        cue = g.field.cue(x, y, heading, waypoint=waypoint)
        g.haptics.send(cue)
        self.emit("haptic", resistance=round(cue.resistance, 3), pull=round(cue.pull, 3))

    def _close_guidance(self) -> None:
        g, self._guide = self._guide, None
        if g is not None and g.haptics is not None:
            g.haptics.close()

    def _stop_guidance(self) -> None:
        """``G``: stop guiding."""
        if self._guide is None:
            self.say(self.msg("console.guide_none"))
            return
        self._close_guidance()
        self.say(self.msg("console.guide_stopped"), "info")

    def _part_word(self, label: str) -> str:
        try:
            return self.msg(f"console.part.{label}")
        except KeyError:
            return self.msg("console.part.unknown")

    # -- browsing ----------------------------------------------------------------------

    def _no_scan(self) -> bool:
        if self.model is None:
            self.say(self.phraser.error("no_scan"))
            return True
        return False

    def _focus(self, item: dict[str, Any], index: int, total: int) -> None:
        text = self.phraser.item(item, index, total)
        self.current = item
        self.say(text)
        self.emit("focus", item=item.get("id"), kind=item.get("kind"), text=text)

    def _step_kind(self, kind: str, forward: bool) -> None:
        if self._no_scan():
            return
        items = browse.items_of(self.model, kind)
        if not items:
            self.say(self.phraser.error(f"no_{kind}s"))
            return
        i = browse.step_index(self._cursor.get(kind), len(items), forward)
        self._cursor[kind] = i
        self._focus(items[i], i + 1, len(items))

    def _level(self, level: int) -> None:
        if self._no_scan():
            return
        if level not in browse.LEVELS:
            self.say(self.msg("console.no_level", level))
            return
        items = browse.level_items(self.model, level)
        if not items:
            self.say(self.msg("console.no_level", level))
            return
        key = f"level_{level}"
        i = browse.step_index(self._cursor.get(key), len(items), True)
        self._cursor[key] = i
        self._focus(items[i], i + 1, len(items))

    def details_text(self, item: Mapping[str, Any]) -> str:
        """The Enter key's phrase: the item, its state and its sizes."""
        parts = [self.phraser.details(item)]
        size = item.get("size")
        if item.get("kind") == "object" and isinstance(size, list | tuple) and len(size) == 3:
            length, width, height = (self.phraser.distance(v, units="metres") for v in size)
            parts.append(self.msg("console.size", length=length, width=width, height=height))
        if item.get("kind") == "wall" and isinstance(item.get("length"), int | float):
            parts.append(self.msg("console.length",
                                  distance=self.phraser.distance(item["length"],
                                                                 units="metres")))
        return self.msg("separator").join(parts)

    def _details(self) -> None:
        if self.current is None:
            self.say(self.msg("console.nothing_selected"))
            return
        self.say(self.details_text(self.current))

    def _around(self) -> None:
        if self._no_scan():
            return
        lines = []
        for q, item in browse.around(self.model).items():
            name = self.msg(f"console.quadrant.{q}")
            if item is None:
                lines.append(self.msg("console.around_empty", quadrant=name))
            else:
                lines.append(self.msg("console.around_item", quadrant=name,
                                      item=self.phraser.item(item)))
        self.announcer.announce_lines(lines, "browse")

    def _ahead(self) -> None:
        if self._no_scan():
            return
        items = browse.ahead(self.model)
        if not items:
            self.say(self.msg("console.ahead_none"))
            return
        lines = [self.msg("console.ahead_count", len(items))]
        lines += [self.phraser.item(it, i + 1, len(items)) for i, it in enumerate(items)]
        self.announcer.announce_lines(lines, "browse")

    def _repeat(self) -> None:
        last = self.announcer.last
        if last is None:
            self.say(self.msg("console.nothing_to_repeat"))
            return
        self.announcer.announce_lines(last.lines, "browse", remember=False)

    def _history(self) -> None:
        items = list(self.announcer.history)[-HISTORY_READ:]
        if not items:
            self.say(self.msg("console.nothing_to_repeat"))
            return
        lines = [self.msg("console.history", len(items))]
        lines += [line for a in items for line in a.lines]
        self.announcer.announce_lines(lines, "browse", remember=False)

    def _rate(self, sign: int) -> None:
        speaker = self.announcer.speaker
        if speaker is None:
            return
        voice = speaker.voice
        lo, hi = RATE_LIMITS
        rate = max(lo, min(hi, voice.rate + sign * self.config.console.rate_step_wpm))
        speaker.set_voice(dataclasses.replace(voice, rate=rate))
        self.say(self.msg("console.rate", rate))

    def _help(self) -> None:
        lines = [self.msg("console.help", len(self.keys))]
        lines += [self.msg("console.key_line", keyname=self.key_label(k),
                           action=self.action_label(a)) for k, a in self.keys.items()]
        self.announcer.announce_lines(lines, "browse")

    def _learn_on(self) -> None:
        self._learn = True
        self.say(self.msg("console.learn_on"))

    # -- the elements list -------------------------------------------------------------

    def _open_list(self) -> None:
        if self._no_scan():
            return
        items = browse.all_items(self.model)
        if not items:
            self.say(self.msg("console.list_empty"))
            return
        self._list = _ElementsList(items, [self.phraser.item(i) for i in items])
        self.announcer.announce_lines(
            [self.msg("console.list_open", len(items)), self._list_item_text()], "browse")
        self._list_focus_event()

    def _list_item_text(self) -> str:
        lst = self._list
        assert lst is not None
        item = lst.items[lst.shown[lst.selected]]
        return self.phraser.item(item, lst.selected + 1, len(lst.shown))

    def _list_focus_event(self) -> None:
        lst = self._list
        if lst is None or not lst.shown:
            return
        item = lst.items[lst.shown[lst.selected]]
        self.emit("focus", item=item.get("id"), kind=item.get("kind"),
                  text=self._list_item_text())

    def _list_key(self, name: str) -> None:
        lst = self._list
        assert lst is not None
        if name == "escape":
            self._list = None
            self.say(self.msg("console.list_closed"))
        elif name == "enter":
            if not lst.shown:
                self.say(self.msg("console.list_none", text=lst.filter))
                return
            item = lst.items[lst.shown[lst.selected]]
            self._list = None
            kind = str(item.get("kind"))
            same = browse.items_of(self.model, kind)
            i = next((k for k, it in enumerate(same) if it.get("id") == item.get("id")), 0)
            self._cursor[kind] = i
            self._focus(same[i], i + 1, len(same))
        elif name in ("up", "down"):
            if not lst.shown:
                self.say(self.msg("console.list_none", text=lst.filter))
                return
            lst.selected = browse.step_index(lst.selected, len(lst.shown), name == "down")
            self.say(self._list_item_text())
            self._list_focus_event()
        elif name == "backspace" or len(name) == 1 or name == "space":
            if name == "backspace":
                lst.filter = lst.filter[:-1]
            else:
                lst.filter += " " if name == "space" else name
            lst.refilter()
            if not lst.shown:
                self.say(self.msg("console.list_none", text=lst.filter))
                return
            head = (self.msg("console.list_filter", len(lst.shown), text=lst.filter)
                    if lst.filter.strip() else self.msg("console.list_open", len(lst.shown)))
            self.announcer.announce_lines([head, self._list_item_text()], "browse")
            self._list_focus_event()


def build_session(config: Config, source: str | None = None, *,
                  surveyor: Surveyor | None = None, on_event: EventSink | None = None,
                  backend: Backend | None = None, printer: Printer | None = None,
                  mode: Mode | None = None) -> ConsoleSession:
    """A session wired up: speaker (its events to ``on_event``), announcer, surveyor.

    With the ``text`` speech backend nothing is spoken twice: the announcer prints each line
    once (also in speech-only mode) and the speaker only times it.

    Args:
        config: the merged configuration.
        source: a scene file, a cloud file or ``scanner`` (ignored when ``surveyor`` is given;
            default: the configured default scene).
        surveyor: where scans come from (default: a :class:`SourceSurveyor` on ``source``).
        on_event: receives every trial-log event.
        backend: a speech backend to use instead of ``speech.backend`` (tests: a recorder).
        printer: writes one printed line (default: stdout).
        mode: overrides ``console.mode``.

    Returns:
        The session; call :meth:`ConsoleSession.start`, then feed it keys.
    """
    if surveyor is None:
        from app.sources import default_source

        surveyor = SourceSurveyor(source or default_source(config), config)
    text_only = backend is None and config.speech.backend == "text"
    if text_only:
        backend = NoneBackend()
    listener = speech_listener(on_event) if on_event is not None else None
    speaker = make_speaker(config, listener=listener, backend=backend)
    phraser = Phraser.from_config(config.speech)
    announcer = Announcer(speaker, mode or config.console.mode, printer=printer,
                          join=phraser.message("console.join"),
                          history_size=config.console.history_size, force_print=text_only)
    session = ConsoleSession(config, announcer, surveyor, phraser=phraser, on_event=on_event)
    if isinstance(surveyor, SourceSurveyor):
        surveyor.on_sweep = lambda fraction: session.say(
            session.msg("console.sweep", round(fraction * 100)), "progress")
    return session
