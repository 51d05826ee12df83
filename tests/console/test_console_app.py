"""End to end: the real terminal front end on a pipe (terminal bytes in), speech recorded."""

from __future__ import annotations

import time

import pytest

from app.errors import DeviceError
from app.phrasing import Phraser

P = Phraser("en")


def ordered(said: list[str], expected: list[str]) -> bool:
    """``expected`` appear in ``said`` in this order (other lines may come between)."""
    it = iter(said)
    return all(any(e in s for s in it) for e in expected)


def test_a_scan_says_urgent_hazards_first_then_the_summary(harness, make_model, wait_for):
    h = harness(models=[make_model()])
    summary = "Scan done: 2 hazards, 4 walls, 2 doors, 1 window, 6 objects"
    h.wait_said(summary)
    said = h.said()
    # the first callout is brief (the word, distance, direction); the stair count on h
    assert ordered(said, ["Stairs down, 2 metres, 12 o'clock",
                          "Step up, 1 and a half metres, 2 o'clock", summary])
    assert not any("4 steps" in line for line in said)
    # The printed lines are the same messages, in the same order, one a line.
    assert ordered(h.printed, ["Scene model: hand-made room", "Scanning",
                               "Scan taken, 1000 points, analysing",
                               "Stairs down, 2 metres, 12 o'clock", "Step up", summary,
                               "Ready. Press question mark for help"])
    assert all("\n" not in line and "\x1b" not in line for line in h.printed)
    warnings = h.types("warning")
    assert [w["hazard"] for w in warnings] == ["hazard-1", "hazard-2"]
    assert warnings[0]["type"] == "stairs_down" and warnings[0]["text"].startswith("Stairs")
    done = h.wait_event("scan_done")
    assert done["points"] == 1000 and "duration_ms" in done
    assert h.types("scan_start")
    speech = h.types("speech")
    assert any(s["text"] == summary and s["priority"] == "info" for s in speech)
    assert any(e["text"] == summary and e["completed"] for e in h.types("speech_end"))


@pytest.mark.parametrize("kind,key,count,first", [
    ("hazard", "h", 2, "Stairs down, 2 metres, 12 o'clock, 4 steps, 1 of 2"),
    ("door", "d", 2, "Open door, 2 metres, 8 o'clock, 1 of 2"),
    ("wall", "w", 4, "Wall, 2 metres, 9 o'clock, 1 of 4"),
    ("window", "n", 1, "Window, 2 and a half metres, 3 o'clock, 1 of 1"),
    ("object", "o", 6, "Lamp, 1 and a half metres, 9 o'clock, 1 of 6"),
])
def test_next_and_previous_of_each_kind_say_n_of_m(harness, make_model, kind, key, count, first):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press(key, said=f"1 of {count}")
    assert h.said()[-1] == first
    if count > 1:
        h.press(key, said=f"2 of {count}")
        h.press(key.upper(), said=f"1 of {count}")
        h.press(key.upper(), said=f"{count} of {count}")  # previous wraps to the last
    else:
        h.press(key.upper(), said="1 of 1")
    focus = h.types("focus")
    assert focus and all(f["kind"] == kind and f["item"].startswith(kind) for f in focus)
    assert h.types("key")[0]["key"] == key


def test_number_keys_browse_levels(harness, make_model, wait_for):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press("1", said="Stairs down, 2 metres, 12 o'clock, 4 steps, 1 of 1")
    h.press("2", said="Step up, 1 and a half metres, 2 o'clock, 1 of 1")
    h.press("3", said="Nothing at level 3")
    h.press("4", said="Open door, 2 metres, 8 o'clock, 1 of 3")
    h.press("5", said="1 of 4")
    h.press("6", said="1 of 6")


def test_details_of_the_current_item(harness, make_model, wait_for):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press("enter", said="Nothing selected yet")
    h.press("d", said="1 of 2")
    h.press("enter", said="Open door, 2 metres, 8 o'clock, 80 centimetres wide")
    h.press("h", said="1 of 2")
    h.press("enter", said="Stairs down, 2 metres, 12 o'clock, 4 steps, 17 centimetres deep")
    h.press("o", said="1 of 6")
    h.press("enter", said="Lamp, 1 and a half metres, 9 o'clock, 50 centimetres long, "
                          "50 centimetres wide, 90 centimetres high")


def test_the_elements_list_filters_as_you_type(harness, make_model, wait_for):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press("e", said="Elements list, 15 items. Type to filter, Escape to leave")
    assert h.session.prompt() == "list > "
    h.press("c", "h", said="Filter ch: 2 items")
    assert h.said()[-1] == ("Filter ch: 2 items. Chair, 1 and a half metres, 11 o'clock, "
                            "1 of 2")
    assert h.printed[-2:] == ["Filter ch: 2 items",
                              "Chair, 1 and a half metres, 11 o'clock, 1 of 2"]
    assert h.session.prompt() == "list ch> "
    h.press("down", said="Chair, 1 and a half metres, 12 o'clock, 2 of 2")
    h.press("x", said="No items match chx")
    h.press("backspace", said="Filter ch: 2 items")
    h.press("up", said="2 of 2")  # up from the first wraps to the last
    h.press("enter", said="Chair, 1 and a half metres, 12 o'clock, 3 of 6")
    assert not h.session.in_list
    assert h.types("focus")[-1]["item"] == "object-2"
    h.press("o", said="Bin, 2 and a half metres, 8 o'clock, 4 of 6")  # cursor follows
    h.press("e", said="Elements list")
    h.press("escape", said="Left the elements list")
    assert not h.session.in_list and h.session.prompt() == "guidedog> "


def test_an_urgent_warning_cuts_off_a_long_description(harness, make_model, wait_for):
    quiet, danger = make_model(hazards=False), make_model()
    h = harness(models=[quiet, danger], seconds_per_word=0.08)
    h.wait_said("Ready", timeout=60)
    n = len(h.backend.records)
    h.press("?")  # the help: a long utterance
    wait_for(lambda: len(h.backend.records) > n and h.backend.records[-1].text.startswith(
        "Help"), what="the help to start")
    time.sleep(0.3)
    h.press("s", said="Stairs down")
    records = list(h.backend.records)
    history = next(r for r in records[n:] if r.text.startswith("Help"))
    stairs = next(r for r in records[n:] if r.text.startswith("Stairs down"))
    assert history.priority == "browse" and stairs.priority == "urgent"
    wait_for(lambda: history.end is not None, what="the history to end")
    assert history.interrupted
    assert history.end <= stairs.start + 0.05
    assert any(e["text"] == history.text and e["completed"] is False
               for e in h.types("speech_end"))


def test_escape_stops_speech(harness, make_model, wait_for):
    h = harness(models=[make_model()], seconds_per_word=0.08)
    h.wait_said("Ready", timeout=60)
    n = len(h.backend.records)
    h.press("?", said="Help, 44 keys")
    h.press("escape")
    wait_for(lambda: h.backend.records[-1].end is not None, what="help to be cut off")
    help_record = next(r for r in h.backend.records[n:] if r.text.startswith("Help"))
    assert help_record.interrupted
    assert h.types("key")[-1]["key"] == "escape"


def test_a_scanner_that_goes_away_is_said_and_retried(harness, make_model, wait_for):
    h = harness(models=[make_model()], fail=(DeviceError("laser: no answer"), None))
    h.wait_said("Scan done")
    assert ordered(h.printed, ["Scanning", "Scanner disconnected, trying again",
                               "Scan done"])
    assert h.types("error")[0]["message"] == "laser: no answer"


def test_a_scanner_that_stays_away_is_said_and_the_console_goes_on(harness, make_model, wait_for):
    gone = DeviceError("laser: no answer")
    h = harness(models=[make_model()], fail=(gone, gone, gone, None))
    h.wait_printed("The scanner is not answering")
    h.press("h", said="No scan yet")
    h.press("s", said="Scan done")


def test_no_floor_is_said(harness, make_model, wait_for):
    h = harness(models=[make_model(hazards=False, floor=False)])
    h.wait_said("No floor found")


def test_screen_reader_mode_prints_but_does_not_speak(harness, make_model, wait_for):
    h = harness(models=[make_model()], mode="screen-reader")
    h.wait_printed("Scan done")
    h.press("h")
    h.wait_printed("1 of 2")
    assert h.backend.records == []
    assert not h.types("speech")


def test_speech_only_mode_speaks_but_does_not_print(harness, make_model, wait_for):
    h = harness(models=[make_model()], mode="speech-only")
    h.wait_said("Ready")
    h.press("h", said="1 of 2")
    assert h.printed == []


def test_quit_says_goodbye_and_ends_the_application(harness, make_model, wait_for):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press("q", said="Goodbye")
    wait_for(lambda: not h._thread.is_alive(), what="the application to end")
    assert h.reason == "quit"
    h.quit()
    assert h.types("session_end")[-1]["reason"] == "quit"
