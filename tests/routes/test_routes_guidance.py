"""Spoken guidance along a route: exact English, every language speakable, progress, arrival."""

from __future__ import annotations

import re

import pytest

from app.phrasing.phrases import LANGUAGES, Phraser
from app.routes import Leg, Pose, Route, describe_route, next_instruction

BARE_UNIT = re.compile(r"\d\s*(m|cm)\b|\bm\b")
DOOR = {"id": "door-1", "state": "open", "center": [3.0, 3.0], "width": 0.9}


def two_legs(**flags) -> Route:
    """Ahead 2 metres, then left 2.4 metres, to a door 0.6 metres farther on."""
    a, b, c = (0.0, 0.0), (2.0, 0.0), (2.0, 2.4)
    return Route(target=(2.0, 3.0), legs=(Leg(a, b, 2.0, 0.0), Leg(b, c, 2.4, 90.0, **flags)),
                 arrive_m=0.7, clearance_m=0.3, item=DOOR)


def test_the_whole_route_in_english():
    lines = describe_route(two_legs(), Phraser("en"))
    assert lines == ["Route to open door, 4 and a half metres",
                     "Walk 2 metres, then turn to 9 o'clock, walk 2 and a half metres, "
                     "then open door at 60 centimetres, 12 o'clock"]


def test_the_first_turn_is_relative_to_the_heading():
    lines = describe_route(two_legs(), Phraser("en"), Pose(0.0, 0.0, 60.0))
    assert lines[1].startswith("Turn to 2 o'clock, walk 2 metres, then turn to 9 o'clock")


def test_next_instruction_follows_progress_and_arrives():
    p = Phraser("en")
    route = two_legs()
    first = next_instruction(route, Pose(), p)
    assert first.text == "Walk 2 metres, then turn to 9 o'clock"
    assert (first.leg, first.arrived, first.turn_deg) == (0, False, 0.0)
    corner = next_instruction(route, Pose(1.9, 0.0, 0.0), p, first.leg)
    assert corner.leg == 1 and corner.turn_deg == pytest.approx(88.0, abs=3)
    assert corner.text.startswith("Turn to 9 o'clock, walk 2 and a half metres, then open door")
    near = next_instruction(route, Pose(2.0, 2.4, 90.0), p, corner.leg)
    assert near.arrived and near.text == "Arrived: open door at 60 centimetres, 12 o'clock"


def test_leg_warnings_and_off_route_are_said():
    p = Phraser("en")
    route = two_legs(through_unknown=True)
    assert "Careful: the route crosses unmapped floor" in describe_route(route, p)
    corner = next_instruction(route, Pose(2.0, 0.1, 90.0), p, 0)
    assert corner.lines[0] == "Careful: the route crosses unmapped floor"
    off = next_instruction(route, Pose(0.5, -2.0, 0.0), p, 0)
    assert off.off_route and off.lines[0] == "Off the route"


@pytest.mark.parametrize("lang", LANGUAGES)
@pytest.mark.parametrize("direction", ["clock", "sides", "degrees"])
def test_every_language_and_direction_style_speaks_the_route(lang, direction):
    p = Phraser(lang, direction=direction)
    route = two_legs(through_hazard=True)
    texts = describe_route(route, p) + [
        next_instruction(route, pose, p).text
        for pose in (Pose(), Pose(0, 0, 180), Pose(1.0, 0.0, -45), Pose(2, 2.4, 90))]
    for text in texts:
        assert text and "{" not in text
        assert not BARE_UNIT.search(text)
        assert not re.search(r"\d\.\d", text)
    assert p.message("route.warn_hazard") in texts


def test_turning_around_and_steps():
    p = Phraser("en", direction="sides", units="steps", step_length_m=0.7)
    text = next_instruction(two_legs(), Pose(0, 0, 180), p).text
    assert text.startswith("Turn around, walk 3 steps")
