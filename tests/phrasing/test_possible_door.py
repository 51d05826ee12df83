"""A gap the analysis could not see into is said as "possibly a door", in every language."""

from __future__ import annotations

import pytest

from app.phrasing.phrases import Phraser

POSSIBLE = {"id": "door-1", "state": "unknown", "possible": True, "confidence": 0.3,
            "distance": 2.0, "bearing_deg": 0.0}


@pytest.mark.parametrize("language, word", [("en", "Possibly a door"), ("es", "Posible puerta"),
                                            ("nb", "Mulig dør")])
def test_a_possible_door_is_said_as_one(language, word):
    p = Phraser(language=language)
    assert p.door(POSSIBLE).startswith(word + ",")
    assert p.label(POSSIBLE) == word


def test_a_door_seen_open_is_still_an_open_door():
    p = Phraser()
    assert p.label({**POSSIBLE, "state": "open", "possible": False}) == "Open door"
    assert p.label({k: v for k, v in POSSIBLE.items() if k != "possible"}) == "Door"
