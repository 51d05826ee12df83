"""Fixtures of the console tests: hand-made scene models, a quick recording speech backend,
and a harness that runs the real terminal front end on a pipe: terminal bytes in."""

from __future__ import annotations

import io
import math
import os
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from app.config import load_config
from app.console.lines import LineConsole
from app.console.session import ConsoleSession, build_session
from app.console.surveyors import ModelSurveyor, SourceSurveyor
from app.speech import RecordBackend, Utterance
from app.speech.backends import Playback, TimedPlayback

TIMEOUT = 30.0
KEYS = {"enter": "\r", "escape": "\x1b", "up": "\x1b[A", "down": "\x1b[B",
        "right": "\x1b[C", "left": "\x1b[D", "space": " ", "backspace": "\x7f"}


class QuickRecord(RecordBackend):
    """The record backend with utterances of ``seconds_per_word`` each word (0: at once)."""

    def __init__(self, seconds_per_word: float = 0.0) -> None:
        super().__init__()
        self.seconds_per_word = seconds_per_word

    def start(self, utterance: Utterance) -> Playback:
        record = self._begin(utterance)
        return TimedPlayback(len(utterance.text.split()) * self.seconds_per_word,
                             lambda completed, _played: self._end(record, completed))


def _where(point: tuple[float, float]) -> dict[str, float]:
    return {"distance": round(math.hypot(*point), 3),
            "bearing_deg": round(math.degrees(math.atan2(point[1], point[0])), 1)}


def make_model(*, hazards: bool = True, floor: bool = True) -> dict[str, Any]:
    """A scene model by hand, valid against scene-model.schema.json: 2 hazards, 4 walls,
    2 doors, 1 window, 6 objects around a user at the origin facing +x."""
    walls = []
    for i, (a, b, near) in enumerate([((3, -2.5), (3, 2), (3, 0)), ((-2, 2), (3, 2), (0, 2)),
                                      ((-2, -2.5), (3, -2.5), (0, -2.5)),
                                      ((-2, -2.5), (-2, 2), (-2, 0))], 1):
        walls.append({"id": f"wall-{i}", "start": list(a), "end": list(b),
                      "length": round(math.dist(a, b), 3), **_where(near)})
    hz = [{"id": "hazard-1", "type": "stairs_down", "position": [2.0, 0.0],
           "region": [[2, -0.5], [2.9, -0.5], [2.9, 0.5], [2, 0.5]], "height": -0.17,
           "severity": "urgent", "steps": 4, **_where((2.0, 0.0))},
          {"id": "hazard-2", "type": "step_up", "position": [1.0, -1.0], "region": [],
           "height": 0.15, "severity": "warning", **_where((1.0, -1.0))}] if hazards else []
    doors = [{"id": "door-1", "wall": "wall-1", "center": [3.0, -1.0], "width": 0.9,
              "state": "closed", **_where((3.0, -1.0))},
             {"id": "door-2", "wall": "wall-2", "center": [-1.0, 2.0], "width": 0.8,
              "state": "open", **_where((-1.0, 2.0))}]
    windows = [{"id": "window-1", "wall": "wall-3", "center": [0.5, -2.5], "width": 1.2,
                "sill_height": 0.9, **_where((0.5, -2.5))}]
    objs = [("chair", (1.5, 0.6)), ("chair", (1.6, -0.4)), ("table", (2.4, 1.2)),
            ("cupboard", (-1.5, -2.0)), ("bin", (-1.6, 1.7)), ("lamp", (0.4, 1.5))]
    objects = [{"id": f"object-{i}", "class": c, "center": list(p), "size": [0.5, 0.5, 0.9],
                "confidence": 0.9, **_where(p)} for i, (c, p) in enumerate(objs, 1)]
    return {
        "schema": "guidedog.scene-model/1",
        "source": {"kind": "scene", "name": "hand-made room", "points": 1000},
        "frame": "user", "sensor_height": 0.75 if floor else None,
        "floor": ({"normal_sensor": [0.0, 0.0, 1.0], "offset_sensor": 0.75, "kind": "floor",
                   "points": 500} if floor else None),
        "ceiling": None, "planes": [], "walls": walls, "doors": doors, "windows": windows,
        "hazards": hz, "objects": objects,
        # seen floor all over the room when there is a floor (the floor ahead is seen)
        "grid": ({"resolution": 0.1, "origin": [-2.0, -2.5], "rows": ["." * 50] * 45}
                 if floor else {"resolution": 0.1, "origin": [-1.0, -1.0],
                                "rows": ["??", "??"]}),
        "timings_ms": {"total": 1.0}, "stats": {"input_points": 1000,
                                                "downsampled_points": 500},
    }


def wait_for(predicate: Callable[[], Any], timeout: float = TIMEOUT, what: str = "") -> Any:
    """Poll until ``predicate()`` is truthy; fail with ``what`` after ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what or predicate}")


class Harness:
    """The real front end (:class:`LineConsole`, its prompt drawn into ``screen``) reading
    terminal bytes from a pipe, with a recording backend."""

    def __init__(self, session: ConsoleSession, backend: QuickRecord, printed: list[str],
                 events: list[tuple[str, dict[str, Any]]]) -> None:
        self.session = session
        self.backend = backend
        self.printed = printed
        self.events = events
        read, self._write = os.pipe()
        self._read = os.fdopen(read, "rb", buffering=0)
        self.screen = io.StringIO()
        self.app = LineConsole(session, stdin=self._read,
                               prompt=session.announcer.mode != "screen-reader",
                               out=self.screen)
        self.reason: str | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        self.reason = self.app.run()

    def send_text(self, text: str) -> None:
        """Write bytes as a terminal would send them for ``text``."""
        os.write(self._write, text.encode())

    def start(self, ready: str = "Ready") -> Harness:
        self._thread.start()
        self.wait_said(ready) if self.session.announcer.mode == "speech-only" else (
            self.wait_printed(ready))
        return self

    # -- driving -----------------------------------------------------------------------

    def press(self, *keys: str, said: str | None = None) -> None:
        """Send keys (names as in the key map); optionally wait until ``said`` is spoken."""
        start = len(self.backend.records)
        for key in keys:
            self.send_text(KEYS.get(key, key))
            if key == "escape":
                time.sleep(0.15)  # let the lone Escape be flushed before the next key
        if said is not None:
            self.wait_said(said, since=start)

    def said(self) -> list[str]:
        return [r.text for r in list(self.backend.records)]

    def wait_said(self, text: str, since: int = 0, timeout: float = TIMEOUT) -> str:
        def found() -> str | None:
            for r in list(self.backend.records)[since:]:
                if text.casefold() in r.text.casefold():
                    return r.text
            return None
        return wait_for(found, timeout, f"{text!r} to be said; said: {self.said()[since:]}")

    def wait_printed(self, text: str, timeout: float = TIMEOUT) -> str:
        def found() -> str | None:
            return next((p for p in list(self.printed) if text.casefold() in p.casefold()),
                        None)
        return wait_for(found, timeout, f"{text!r} to be printed; printed: {self.printed}")

    def wait_event(self, type_: str, timeout: float = TIMEOUT,
                   **match: Any) -> dict[str, Any]:
        def found() -> dict[str, Any] | None:
            for t, fields in list(self.events):
                if t == type_ and all(fields.get(k) == v for k, v in match.items()):
                    return fields
            return None
        return wait_for(found, timeout, f"event {type_} {match}; events: {self.events}")

    def types(self, type_: str) -> list[dict[str, Any]]:
        return [f for t, f in list(self.events) if t == type_]

    def quit(self) -> None:
        if self._thread.is_alive():
            self.send_text("\x03")  # Control-C quits in every state
            self._thread.join(TIMEOUT)
        assert not self._thread.is_alive(), "the application did not end"
        self.session.announcer.stop()  # the test is over: no need to hear the rest
        self.session.close(self.reason or "quit", wait_s=5.0)
        if not self._read.closed:
            os.close(self._write)
            self._read.close()


@pytest.fixture
def console_config():
    """The default configuration with a shorter sweep, so walking tests rescan quickly."""
    return load_config(overrides={"scanner": {"sweep_time_s": 3.0},
                                  "speech": {"backend": "none"}})


@pytest.fixture
def harness(console_config) -> Iterator[Callable[..., Harness]]:
    """Build and start a :class:`Harness`: ``harness(models=[...])`` or
    ``harness(source="scenes/x.yaml")``; it quits at the end of the test."""
    made: list[Harness] = []

    def make(*, models: list[dict[str, Any]] | None = None, source: str | None = None,
             seconds_per_word: float = 0.0, mode: str | None = None,
             fail: tuple = (), ready: str = "Ready") -> Harness:
        backend = QuickRecord(seconds_per_word)
        printed: list[str] = []
        events: list[tuple[str, dict[str, Any]]] = []
        surveyor = (ModelSurveyor(models, "hand-made room", fail=fail) if models is not None
                    else SourceSurveyor(source or "scenes/seminar_room.yaml", console_config))
        session = build_session(console_config, surveyor=surveyor, backend=backend,
                                printer=printed.append, mode=mode,
                                on_event=lambda t, **f: events.append((t, f)))
        h = Harness(session, backend, printed, events)
        made.append(h)
        return h.start(ready)

    yield make
    for h in made:
        h.quit()


@pytest.fixture(name="make_model")
def _make_model_fixture() -> Callable[..., dict[str, Any]]:
    """:func:`make_model`, for test modules (conftest cannot be imported by name)."""
    return make_model


@pytest.fixture(name="wait_for")
def _wait_for_fixture() -> Callable[..., Any]:
    """:func:`wait_for`, for test modules."""
    return wait_for
