"""The console's logic headless (no terminal), the pure browsing helpers and the event log."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest

from app.console import browse
from app.console.announcer import Announcer
from app.console.events import JsonlEventLog
from app.console.session import ConsoleSession, build_session
from app.console.surveyors import ModelSurveyor
from app.phrasing import load_catalogue
from tests.conftest import SCHEMA


@pytest.fixture
def session(console_config, make_model):
    printed: list[str] = []
    events: list[tuple[str, dict]] = []
    s = build_session(console_config, surveyor=ModelSurveyor([make_model()], "room"),
                      printer=printed.append, on_event=lambda t, **f: events.append((t, f)))
    s.printed, s.events = printed, events  # type: ignore[attr-defined]
    s.start()
    yield s
    s.close("test", wait_s=0)


def test_the_hand_made_model_is_valid(make_model):
    schema = json.loads(SCHEMA.read_text())
    jsonschema.validate(make_model(), schema)
    jsonschema.validate(make_model(hazards=False, floor=False), schema)


def test_help_names_every_key_of_the_key_map(session: ConsoleSession):
    session.handle_key("?")
    lines = session.announcer.last.lines
    assert lines[0] == f"Help, {len(session.keys)} keys"
    assert "h: next hazard" in lines and "Shift h: previous hazard" in lines
    assert "Enter: details of the current item" in lines
    assert "question mark: this help" in lines and "up arrow: step forward" in lines
    assert len(lines) == 1 + len(session.keys)
    assert session.printed[-len(lines):] == list(lines)


def test_learn_mode_says_what_keys_do_until_k_again(session: ConsoleSession):
    session.handle_key("k")
    assert session.announcer.last.text.startswith("Learn mode")
    session.handle_key("q")
    assert session.announcer.last.text == "q: quit" and not session.done
    session.handle_key("h")  # still in learn mode: said, not done
    assert session.announcer.last.text == "h: next hazard" and session.current is None
    session.handle_key("k")
    assert session.announcer.last.text == "Learn mode off"
    session.handle_key("h")
    assert session.announcer.last.text.startswith("Stairs down")


def test_repeat_and_history(session: ConsoleSession):
    session.handle_key("d")
    session.handle_key("r")
    assert session.printed[-1] == session.printed[-2] == "Open door, 2 metres, 8 o'clock, 1 of 2"
    # R walks back through the history one line at a time, newest first
    total = sum(len(a.lines) for a in session.announcer.history)
    session.handle_key("R")
    assert session.printed[-1] == f"Open door, 2 metres, 8 o'clock, 1 of 2, {total} of {total}"
    session.handle_key("R")
    assert session.printed[-1].endswith(f", {total - 1} of {total}")
    session.handle_key("pagedown")
    assert session.printed[-1].endswith(f", {total} of {total}")
    session.handle_key("pagedown")  # the end: said, and it stays
    assert session.printed[-2:] == ["Newest message", session.printed[-3]]
    for _ in range(total + 1):
        session.handle_key("R")
    assert session.printed[-2] == "Oldest message"
    assert session.printed[-1].endswith(f", 1 of {total}")
    # reading the history adds nothing to it; another key starts it again from the newest
    assert sum(len(a.lines) for a in session.announcer.history) == total
    session.handle_key("d")
    session.handle_key("R")
    assert session.printed[-1].startswith("Closed door")
    assert session.printed[-1].endswith(f", {total + 1} of {total + 1}")


def test_faster_and_slower_change_the_voice(session: ConsoleSession):
    rate = session.announcer.speaker.voice.rate
    session.handle_key("+")
    assert session.announcer.speaker.voice.rate == rate + 25
    assert session.printed[-1] == f"Speech rate {rate + 25} words per minute"
    session.handle_key("-")
    session.handle_key("-")
    assert session.announcer.speaker.voice.rate == rate - 25


def test_around_me_gives_one_thing_a_quadrant(session: ConsoleSession):
    session.handle_key("space")
    assert session.announcer.last.lines == (
        "Ahead: Step up, 1 and a half metres, 2 o'clock",  # a hazard before anything else
        "Right: Cupboard, 2 and a half metres, 4 o'clock",
        "Behind: Wall, 2 metres, 6 o'clock",
        "Left: Open door, 2 metres, 8 o'clock")


def test_ahead_lists_up_to_five_things_nearest_first(session: ConsoleSession):
    session.handle_key("a")
    lines = session.announcer.last.lines
    assert lines[0] == "Ahead, 5 things"
    assert lines[1:] == ("Step up, 1 and a half metres, 2 o'clock, 1 of 5",
                         "Chair, 1 and a half metres, 11 o'clock, 2 of 5",
                         "Chair, 1 and a half metres, 12 o'clock, 3 of 5",
                         "Stairs down, 2 metres, 12 o'clock, 4 steps, 4 of 5",
                         "Table, 2 and a half metres, 11 o'clock, 5 of 5")
    assert len(lines) == 6 and all(re.search(r"\d of 5$", line) for line in lines[1:])


def test_unknown_keys_and_guide_are_said(session: ConsoleSession):
    session.handle_key("z")
    assert session.announcer.last.text == "z: no action. Press question mark for help"
    session.handle_key("g")
    assert session.announcer.last.text.startswith("Choose an item first")


def test_events_of_a_session(session: ConsoleSession):
    session.handle_key("h")
    session.handle_key("q")
    assert session.done and not session.handle_key("h")
    session.close("quit", wait_s=1)
    types = [t for t, _ in session.events]
    assert types[:2] == ["scan_start", "speech"] or "scan_start" in types
    assert {"scan_start", "scan_done", "warning", "key", "focus", "speech",
            "speech_end", "session_end"} <= set(types)
    assert types[-1] == "session_end"
    focus = next(f for t, f in session.events if t == "focus")
    assert focus == {"item": "hazard-1", "kind": "hazard",
                     "text": "Stairs down, 2 metres, 12 o'clock, 4 steps, 1 of 2"}


def test_a_broken_event_sink_does_not_stop_the_console(console_config, make_model):
    def broken(type_, **fields):
        raise RuntimeError("disk full")

    s = build_session(console_config, surveyor=ModelSurveyor([make_model()]),
                      printer=lambda line: None, on_event=broken)
    s.start()
    s.handle_key("h")
    assert s.announcer.last.text.startswith("Stairs down")
    s.close("test", wait_s=0)


def test_the_announcer_prints_speaks_and_remembers_by_mode():
    said: list[tuple[str, str]] = []

    class FakeSpeaker:
        def say(self, text, priority="info"):
            said.append((text, priority))

        def stop(self):
            said.append(("<stop>", ""))

    printed: list[str] = []
    a = Announcer(FakeSpeaker(), "self-voicing", printer=printed.append, history_size=2)
    a.announce("one", "urgent")
    a.announce_lines(["two.", "three"], "browse")
    a.announce("again", remember=False)
    assert printed == ["one", "two.", "three", "again"]
    assert said == [("one", "urgent"), ("two. three", "browse"), ("again", "info")]
    assert [h.text for h in a.history] == ["one", "two. three"]
    printed.clear(), said.clear()
    Announcer(FakeSpeaker(), "screen-reader", printer=printed.append).announce("x")
    Announcer(FakeSpeaker(), "speech-only", printer=printed.append).announce("y")
    assert printed == ["x"] and said == [("y", "info")]
    with pytest.raises(ValueError):
        Announcer(None, "loud")  # type: ignore[arg-type]


def test_browse_helpers(make_model):
    model = make_model()
    assert [i["id"] for i in browse.items_of(model, "hazard")] == ["hazard-1", "hazard-2"]
    assert len(browse.all_items(model)) == 15
    assert [i["kind"] for i in browse.level_items(model, 4)] == ["door", "window", "door"]
    assert browse.quadrant(0) == "ahead" and browse.quadrant(90) == "left"
    assert browse.quadrant(-100) == "right" and browse.quadrant(180) == "behind"
    assert browse.step_index(None, 3, False) == 2 and browse.step_index(2, 3, True) == 0
    assert browse.matches(["Chair", "Table", "chair"], "CH") == [0, 2]
    assert browse.items_of(None, "wall") == [] and browse.ahead(None) == []


def test_every_default_action_has_words_in_every_catalogue(console_config):
    for lang in ("en", "es", "nb"):
        catalogue = load_catalogue(lang)
        actions = {**catalogue["console"]["action"], **catalogue["browsing"]["action"]}
        assert set(console_config.console.keys.values()) <= set(actions), lang


def test_the_event_log_appends_flushed_json_lines(tmp_path: Path):
    log = JsonlEventLog(tmp_path / "logs" / "s.jsonl", session="abc")
    log("key", key="h")
    log("walk", position=(1.0, 2.0), heading=30.0)
    # Readable before it is closed: every line is already on disk.
    lines = (tmp_path / "logs" / "s.jsonl").read_text().splitlines()
    assert len(lines) == 2
    first = json.loads(lines[0])
    assert first["type"] == "key" and first["key"] == "h" and first["session"] == "abc"
    assert first["t"] >= 0 and first["wall"].endswith("+00:00")
    assert json.loads(lines[1])["position"] == [1.0, 2.0]
    log.close()
    log("key", key="x")  # after closing: dropped, no error
    assert len((tmp_path / "logs" / "s.jsonl").read_text().splitlines()) == 2


def test_the_console_analyses_a_cloud_in_the_configured_frame(config, tmp_path):
    """A depth camera's cloud (y down, z ahead) with analysis.gravity and analysis.forward set:
    the console finds the same floor and doors at the same bearings as the scanner's frame."""
    import dataclasses

    import numpy as np

    from app.cloud_io import write_cloud
    from app.console.surveyors import SourceSurveyor
    from tests.conftest import analysis, scan, scene_path

    camera = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    name = scene_path("corridor_doors")
    cloud = tmp_path / "camera.npy"
    write_cloud(cloud, scan(name).points @ camera.T)
    cfg = dataclasses.replace(config, analysis=dataclasses.replace(
        config.analysis, gravity=tuple(camera @ [0, 0, -1.0]),
        forward=tuple(camera @ [1.0, 0, 0])))
    model = SourceSurveyor(str(cloud), cfg).survey(seed=0).model
    base = analysis(name).model
    assert abs(model["sensor_height"] - base["sensor_height"]) < 0.02
    assert len(model["doors"]) == len(base["doors"]) > 0
    for a, b in zip(sorted(d["bearing_deg"] for d in model["doors"]),
                    sorted(d["bearing_deg"] for d in base["doors"]), strict=True):
        assert abs(a - b) < 2.0
