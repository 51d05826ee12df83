"""Browse habits of NVDA and Orca, actions registered by name, the key map checked at start,
a key that cuts information speech, and the approach warnings on hand-made models."""

from __future__ import annotations

import copy
import dataclasses
import math
import subprocess
import sys

import pytest

from app.config import ROOT
from app.console.actions import ACTIONS, check_key_map
from app.console.approach import ApproachTracker, floor_unseen, nearest_obstacle
from app.console.session import build_session
from app.console.surveyors import ModelSurveyor
from app.errors import InputError
from app.speech import RecordBackend
from app.speech.queue import SpeechQueue


@pytest.fixture
def session(console_config, make_model):
    printed: list[str] = []
    s = build_session(console_config, surveyor=ModelSurveyor([make_model()], "room"),
                      printer=printed.append)
    s.printed = printed  # type: ignore[attr-defined]
    s.start()
    yield s
    s.close("test", wait_s=0)


# -- actions by name and the key map ----------------------------------------------------


def test_every_default_key_is_bound_to_a_registered_action(console_config):
    assert set(console_config.console.keys.values()) <= set(ACTIONS)
    check_key_map(console_config.console.keys)  # no error


def test_a_misspelt_action_is_one_line_naming_the_key_and_the_nearest_action():
    with pytest.raises(InputError) as err:
        check_key_map({"h": "next_hazard", "x": "nexy_hazard"})
    text = str(err.value)
    assert "\n" not in text and "'x'" in text and "'nexy_hazard'" in text
    assert "did you mean 'next_hazard'" in text


def test_a_misspelt_action_in_the_config_is_exit_2_at_start(tmp_path):
    cfg = tmp_path / "keys.yaml"
    cfg.write_text("console:\n  keys:\n    h: nexy_hazard\n")
    run = subprocess.run([sys.executable, "-m", "app", "--config", str(cfg), "browse",
                          "scenes/seminar_room.yaml", "--speech", "none"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "nexy_hazard" in lines[0] and run.stdout == ""


# -- browsing ---------------------------------------------------------------------------


def test_wrapping_past_the_last_item_says_so_then_top(session):
    session.handle_key("h")
    session.handle_key("h")
    assert session.printed[-1].startswith("Step up") and session.printed[-1].endswith("2 of 2")
    session.handle_key("h")
    assert session.printed[-3:-1] == ["No next hazard", "Top"]
    assert session.printed[-1].endswith("1 of 2")
    session.handle_key("H")
    assert session.printed[-3:-1] == ["No previous hazard", "Bottom"]


def test_the_short_wrap_cue_says_only_top(console_config, make_model):
    cfg = dataclasses.replace(console_config, console=dataclasses.replace(
        console_config.console, wrap_cue="short"))
    printed: list[str] = []
    s = build_session(cfg, surveyor=ModelSurveyor([make_model()]), printer=printed.append)
    s.start()
    for _ in range(3):
        s.handle_key("d")
    assert printed[-2] == "Top" and "No next door" not in printed
    s.close("test", wait_s=0)


class NoEarcons(RecordBackend):
    """A recorder that, like speech-dispatcher, cannot play an earcon."""

    earcons = False


@pytest.mark.parametrize(("backend", "heard_words"), [(RecordBackend, False),
                                                       (NoEarcons, True)])
def test_the_wrap_earcon_is_heard_instead_of_the_words_which_are_still_printed(
        console_config, make_model, backend, heard_words):
    cfg = dataclasses.replace(console_config, console=dataclasses.replace(
        console_config.console, earcons=True))
    printed: list[str] = []
    record = backend()
    s = build_session(cfg, surveyor=ModelSurveyor([make_model()]), printer=printed.append,
                      backend=record)
    s.start()
    for _ in range(3):
        s.handle_key("d")
    assert printed[-3:-1] == ["No next door", "Top"] and printed[-1].endswith("1 of 2")
    assert s.announcer.speaker is not None and s.announcer.speaker.wait_idle(30.0)
    last = record.records[-1]
    if heard_words:
        assert last.text.startswith("No next door. Top. ") and last.earcon == ""
    else:
        assert last.text == printed[-1] and last.earcon == "wrap"
    assert all(r.earcon == "" for r in record.records[:-1])  # only the wrap has the tone
    s.handle_key("r")   # the repeat says the words: the history keeps them
    assert printed[-3:-1] == ["No next door", "Top"]
    assert s.announcer.last is not None and s.announcer.last.text.startswith("No next door")
    s.close("test", wait_s=0)


def test_shift_number_goes_back_through_a_level(session):
    session.handle_key("4")
    first = session.printed[-1]
    session.handle_key("4")
    session.handle_key("$")
    assert session.printed[-1] == first
    session.handle_key("$")
    assert session.printed[-2] == "Bottom" and session.printed[-1].endswith("3 of 3")


def test_the_elements_list_has_types_and_filters_on_names_only(session):
    session.handle_key("e")
    assert session.printed[-2].startswith("Elements list, 15 items")
    session.handle_key("tab")  # all -> hazards
    assert session.printed[-2] == "Hazards: 2 items"
    session.handle_key("tab")
    assert session.printed[-2] == "Doors: 2 items"
    session.handle_key("left")
    session.handle_key("left")  # back to all
    session.handle_key("2")  # a digit of a distance matches no name
    assert session.printed[-1] == "No items match 2"
    session.handle_key("backspace")
    for ch in "chair":
        session.handle_key(ch)
    assert session.printed[-2] == "Filter chair: 2 items"
    session.handle_key("enter")
    assert session.printed[-1].startswith("Chair") and not session.in_list


def test_space_toggles_around_me(console_config, make_model):
    from tests.console.conftest import QuickRecord

    backend = QuickRecord(seconds_per_word=0.2)
    s = build_session(console_config, surveyor=ModelSurveyor([make_model()]),
                      printer=lambda _l: None, backend=backend)
    s.start()
    s.announcer.stop()
    s.handle_key("space")
    from tests.console.conftest import wait_for

    wait_for(lambda: any(r.text.startswith("Ahead:") for r in backend.records), 10)
    s.handle_key("space")  # again while it is said: it stops
    around = next(r for r in backend.records if r.text.startswith("Ahead:"))
    wait_for(lambda: around.end is not None, 10)
    assert around.interrupted
    assert sum(1 for a in s.announcer.history if a.tag == "around_me") == 1
    s.close("test", wait_s=0)


def test_the_selection_is_kept_across_a_rescan_by_position(console_config, make_model):
    one = make_model()
    two = copy.deepcopy(one)
    two["doors"].reverse()  # the same doors, in another order, slightly moved
    for d in two["doors"]:
        d["center"] = [d["center"][0] + 0.1, d["center"][1]]
    s = build_session(console_config, surveyor=ModelSurveyor([one, two]),
                      printer=lambda _l: None)
    s.start()
    s.handle_key("d")
    chosen = s.current["id"]
    s.scan(after_walk=True)
    assert s.current is not None and s.current["id"] == chosen
    s.close("test", wait_s=0)


# -- speech -----------------------------------------------------------------------------


def test_a_key_cuts_information_speech_but_never_a_warning():
    t = [0.0]
    q = SpeechQueue(lambda: t[0])
    info = q.make("Scan done: 2 hazards", "info")
    q.submit(info)
    q.next()
    queued_warning = q.make("Step down, 1 metre", "warning")
    queued_info = q.make("Ready", "info")
    q.submit(queued_warning)
    q.submit(queued_info)
    cut, dropped = q.hush()
    assert cut is info and info.interrupted and dropped == [queued_info]
    assert q.pending == [queued_warning]
    q.finish(info, False)
    q.next()
    assert q.hush() == (None, [])  # a warning speaking goes on


def test_a_stale_progress_message_is_dropped(console_config, make_model):
    from tests.console.conftest import QuickRecord

    backend = QuickRecord(seconds_per_word=0.3)
    s = build_session(console_config, surveyor=ModelSurveyor([make_model()], "room"),
                      printer=lambda _l: None, backend=backend)
    s.start()
    s.announcer.speaker.wait_idle(20)
    said = [r.text for r in backend.records]
    # the scan was over before "Scanning" and "Scan taken" had their turn: never said
    assert not any(t.startswith("Scan taken") for t in said), said
    assert said[-1].startswith("Ready")
    s.close("test", wait_s=0)


# -- approach warnings on hand-made models ---------------------------------------------


def _drop_at(x: float) -> dict:
    return {"id": "hazard-1", "type": "stairs_down", "severity": "warning",
            "position": [x, 0.0], "distance": x, "bearing_deg": 0.0, "steps": 4,
            "region": [[x, -1.0], [x + 1.2, -1.0], [x + 1.2, 1.0], [x, 1.0]]}


def test_a_drop_is_warned_at_every_step_urgent_within_2_m_and_stop_before_it():
    tracker = ApproachTracker(step_m=0.5, body_radius_m=0.25)
    said = []
    for walked in (0.0, 0.5, 1.0, 1.5, 2.0, 2.5):
        x0 = walked

        def to_world(p, x0=x0):
            return (float(p[0]) + x0, float(p[1]))

        def to_user(p, x0=x0):
            return (float(p[0]) - x0, float(p[1]))

        alerts = tracker.step([_drop_at(3.0 - walked)], to_world, to_user)
        said.append([(round(a.item["distance"], 1), a.urgent, a.stop) for a in alerts])
    assert said[0] == [(3.0, False, False)]
    assert said[1] == []  # 2.5 metres: nearer, but not yet within 2 metres
    assert said[2] == [(2.0, True, False)]
    assert said[3] == [(1.5, True, False)]
    assert said[4] == [(1.0, True, False)]
    assert said[5] == [(0.5, True, True)]


def test_a_drop_out_of_sight_is_warned_from_memory_and_turning_to_it_warns_again():
    tracker = ApproachTracker(step_m=0.5, body_radius_m=0.25)
    tracker.step([_drop_at(1.0)], lambda p: (p[0], p[1]), lambda p: (p[0], p[1]))
    # one step on, the scan shows nothing (the blind cone): said from memory, with "Stop"
    alerts = tracker.step([], lambda p: (p[0] + 0.5, p[1]), lambda p: (p[0] - 0.5, p[1]))
    assert len(alerts) == 1 and alerts[0].stop and alerts[0].remembered
    # turned away (behind), then back: said again
    away = {**_drop_at(0.5), "position": [-0.5, 0.0], "bearing_deg": 180.0,
            "region": [[-0.5, -1], [-1.7, -1], [-1.7, 1], [-0.5, 1]]}

    def world_b(p):  # facing back: the user frame turned half round
        return (0.5 - p[0], -p[1])

    assert tracker.step([away], world_b, world_b) == []
    again = tracker.step([_drop_at(0.5)], lambda p: (p[0] + 0.5, p[1]),
                         lambda p: (p[0] - 0.5, p[1]))
    assert len(again) == 1 and again[0].urgent


def test_an_object_in_the_path_is_found_with_its_name(make_model):
    model = make_model()
    found = nearest_obstacle(model, 0.25, 2.0)
    assert found is not None
    item, d = found
    assert item["class"] == "chair" and math.isclose(d, 1.35, abs_tol=0.06)


def test_no_floor_or_an_unseen_corridor_is_not_safe(make_model):
    assert floor_unseen(make_model(floor=False), 0.5, 1.25, 0.25)
    assert not floor_unseen(make_model(), 0.5, 1.25, 0.25)
    unseen = make_model()
    unseen["grid"] = {**unseen["grid"], "rows": ["?" * 50] * 45}
    assert floor_unseen(unseen, 0.5, 1.25, 0.25)


def test_terminal_bytes_decode_to_the_key_map_names():
    from app.console.lines import KeyDecoder

    keys = KeyDecoder()
    names = keys.feed(b"h\x1b[A\x1b[Bq \r\t\x7f!\x1b[5~\x1b[6~\x1b[Z\x03")
    assert names == ["h", "up", "down", "q", "space", "enter", "tab", "backspace", "!",
                     "pageup", "pagedown", "s-tab", "c-c"]
    assert keys.flush() == []
    assert keys.feed(b"a\x1b") == ["a"]  # a lone Escape, or the start of an arrow
    assert keys.pending
    assert keys.flush() == ["escape"] and not keys.pending
    assert keys.feed(b"\x1b[15~x\x1b[1;2A") == ["x"]  # F5, Shift+Up: not in the map, dropped
    assert keys.feed(b"\x1b[") == [] and keys.feed(b"B") == ["down"]  # split between reads
    assert keys.feed("é".encode()[:1]) == [] and keys.feed("é".encode()[1:]) == ["é"]
