"""The first callout after a scan is brief: a key pressed meanwhile is answered soon, since a
warning is never cut (the hazard word, distance and direction; the details on the keys)."""

from __future__ import annotations

import pytest

from app.config import ROOT, load_config
from app.console.session import build_session
from app.speech.backends import estimate_duration_s

SAY_WITHIN_S = 3.0
"""At most this much warning speech (at the default voice's 175 words a minute) stands
between the start and the answer of a key pressed during the first scan."""


def test_the_first_callout_is_brief_and_the_details_wait_for_the_keys():
    from app.phrasing import Phraser

    p = Phraser("en")
    stairs = {"type": "stairs_up", "distance": 2.6, "bearing_deg": 0.0, "steps": 6}
    assert p.hazard(stairs) == "Stairs up, 2 and a half metres, 12 o'clock, 6 steps"
    # whole metres beyond 2, rounded down: never said farther than it is
    assert p.hazard_brief(stairs) == "Stairs up, 2 metres, 12 o'clock"
    assert p.hazard_brief({**stairs, "distance": 1.5}) == (
        "Stairs up, 1 and a half metres, 12 o'clock")
    assert p.hazard_brief({**stairs, "distance": 0.44}) == (
        "Stairs up, 40 centimetres, 12 o'clock")
    assert p.hazard_brief({"type": "ramp_down", "distance": 3.99, "bearing_deg": 30.0,
                           "gradient_percent": 8}) == "Ramp down, 3 metres, 11 o'clock"


@pytest.mark.parametrize("scene", ["stairs_up", "outdoor_kerb"])
def test_the_warnings_said_at_the_start_take_at_most_3_seconds(scene):
    events: list[tuple[str, dict]] = []
    cfg = load_config(overrides={"speech": {"backend": "none"}})
    s = build_session(cfg, str(ROOT / "scenes" / f"{scene}.yaml"), printer=lambda _l: None,
                      on_event=lambda t, **f: events.append((t, f)))
    s.start()
    warnings = [f["text"] for t, f in events if t == "warning"]
    assert warnings, "the scene's hazard is called out"
    assert sum(estimate_duration_s(w, 175) for w in warnings) <= SAY_WITHIN_S, warnings
    assert not any("steps" in w for w in warnings)
    s.close("test", wait_s=0)


@pytest.mark.parametrize("seed", [1, 2, 19])
def test_with_several_hazards_only_the_urgent_or_the_first_is_a_warning(seed, tmp_path):
    """Development scenes with three hazards at the start: the first callout holds one line
    a key must wait for (the urgent one, or the first when none is); the others are said too,
    as information a key cuts."""
    from app.sim.generate import generate_scene, scene_text

    path = tmp_path / f"generated-{seed}.yaml"
    path.write_text(scene_text(generate_scene(seed)), encoding="utf-8")
    events: list[tuple[str, dict]] = []
    cfg = load_config(overrides={"speech": {"backend": "none"}})
    s = build_session(cfg, str(path), printer=lambda _l: None,
                      on_event=lambda t, **f: events.append((t, f)))
    s.start()
    said = [f for t, f in events if t == "warning"]
    s.close("test", wait_s=0)
    assert len(said) >= 2, said
    kept = [f["text"] for f in said if f["priority"] in ("urgent", "warning")]
    assert len(kept) == 1 and said[0]["priority"] in ("urgent", "warning")
    assert all(f["priority"] == "info" for f in said[1:])
    assert sum(estimate_duration_s(w, 175) for w in kept) <= SAY_WITHIN_S, kept
