"""The long cane: the floor within the scanner's blind cone is checked with the cane, in the
simulated scene, before a step; level floor lets the step go, a drop or an obstacle stops it."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.config import load_config
from app.console.cane import blind_cone_m, cane_may_check, probe
from app.console.session import build_session

ROOM = """name: cane test room
scanner: {{position: [1.5, 2.0], height: {height}, yaw: 0}}
room:
  outline: [[0, 0], [8, 0], [8, 4], [0, 4]]
  height: 3.0
{floor}{objects}"""


def _scene(tmp_path: Path, height: float = 1.6, floor: str = "", objects: str = "") -> Path:
    path = tmp_path / "room.yaml"
    path.write_text(ROOM.format(height=height, floor=floor, objects=objects), encoding="utf-8")
    return path


def _session(scene: Path):
    events: list[tuple[str, dict]] = []
    printed: list[str] = []
    cfg = load_config(overrides={"speech": {"backend": "none"}})
    s = build_session(cfg, str(scene), printer=printed.append,
                      on_event=lambda t, **f: events.append((t, f)), mode="screen-reader")
    s.scan()
    return s, events, printed


def test_level_floor_in_the_blind_cone_is_checked_with_the_cane_and_the_step_goes(tmp_path):
    s, events, printed = _session(_scene(tmp_path))
    assert s.floor_ahead_unseen()          # 1.6 metres up: the floor ahead is in the cone
    results = s.walk(forward=0.5)
    assert [r.kind for r in results] == ["moved"]
    assert s.surveyor.walker.position == pytest.approx((2.0, 2.0))
    intro = "I cannot see the floor within 1 and a half metres; check it with your cane"
    assert printed.index(intro) < printed.index("Cane: floor") < printed.index(
        "Forward 50 centimetres")
    cane = [f for t, f in events if t == "cane"]
    assert cane == [{"position": [1.5, 2.0], "heading": 0.0, "found": "floor",
                     "distance": 1.0, "text": "Cane: floor"}]
    assert not any(t == "refused" for t, _ in events)
    # walking on: what the cane and the first scan saw is known floor; the intro said once
    assert [r.kind for r in s.walk(forward=1.0)] == ["moved", "moved"]
    assert printed.count(intro) == 1
    s.close("test", wait_s=0)


def test_cane_checked_floor_is_known_floor_for_the_next_step(tmp_path):
    s, _events, _printed = _session(_scene(tmp_path))
    assert s.floor_ahead_unseen()
    s._cane_lets_go([])                    # the cane checks the way without stepping
    assert not s.floor_ahead_unseen()      # the checked cells are now known floor
    s.close("test", wait_s=0)


@pytest.mark.parametrize(("floor", "said", "found"), [
    ("floor:\n  - {type: drop_off, region: [2.3, 0, 8, 4], depth: 0.15}\n",
     "Stop. Your cane finds a step down", "step_down"),
    ("floor:\n  - {type: drop_off, region: [2.3, 0, 8, 4], depth: 0.8}\n",
     "Stop. Your cane finds a drop", "drop"),
    ("floor:\n  - {type: stairs_down, region: [2.3, 1.0, 5.0, 3.0], direction: 0, steps: 4,"
     " rise: 0.17, run: 0.3}\n", "Stop. Your cane finds stairs down", "stairs_down"),
])
def test_a_drop_within_the_canes_reach_stops_the_step(tmp_path, floor, said, found):
    s, events, printed = _session(_scene(tmp_path, floor=floor))
    results = s.walk(forward=0.5)
    assert [r.kind for r in results] == ["refused"]
    assert s.surveyor.walker.position == (1.5, 2.0)      # no step, no fall
    assert said in printed
    assert not any(t == "collision" for t, _ in events)
    cane = next(f for t, f in events if t == "cane")
    assert cane["found"] == found and cane["distance"] == pytest.approx(0.8, abs=0.06)
    refused = next(f for t, f in events if t == "refused")
    assert refused["reason"] == "cane" and refused["text"] == said
    s.close("test", wait_s=0)


def test_an_obstacle_within_the_canes_reach_stops_the_step(tmp_path):
    scene = _scene(tmp_path, objects="objects:\n  - {class: box, position: [2.6, 2.0], "
                                     "size: [0.3, 0.3, 0.3]}\n")
    s, events, printed = _session(scene)
    if not s.floor_ahead_unseen():
        pytest.skip("the box's map cells make the floor ahead known")
    results = s.walk(forward=0.5)
    assert [r.kind for r in results] == ["refused"]
    assert "Stop. Your cane finds an obstacle" in printed
    assert next(f for t, f in events if t == "cane")["part"] == "box"
    s.close("test", wait_s=0)


def _ring_model(make_model, radius_m: float, height_m: float):
    """A hand-made model whose floor within ``radius_m`` all round is unseen, the scanner
    ``height_m`` up."""
    model = make_model(hazards=False)
    model["objects"], model["walls"] = [], []
    rows = []
    for r in range(45):
        y = -2.5 + (r + 0.5) * 0.1
        rows.append("".join("?" if (-2.0 + (c + 0.5) * 0.1) ** 2 + y * y < radius_m ** 2
                            else "." for c in range(50)))
    model["grid"] = {"resolution": 0.1, "origin": [-2.0, -2.5], "rows": rows}
    model["floor"] = {**model["floor"], "offset_sensor": height_m}
    return model


@pytest.mark.parametrize(("height", "cane"), [(0.75, False), (1.6, True)])
def test_unseen_floor_beyond_the_blind_cone_is_refused_without_the_cane(tmp_path, make_model,
                                                                        height, cane):
    # the floor within 1.4 metres is unseen: from 0.75 metres up the cone ends at 0.75
    # metres, so the rest is the scanner's to see and the step is refused as before; from
    # 1.6 metres up it is all in the cone, the cane's job
    from app.console.surveyors import ModelSurveyor, SourceSurveyor

    cfg = load_config(overrides={"speech": {"backend": "none"}})
    walker = SourceSurveyor(str(_scene(tmp_path)), cfg).walker
    events: list[tuple[str, dict]] = []
    printed: list[str] = []
    s = build_session(cfg, surveyor=ModelSurveyor([_ring_model(make_model, 1.4, height)],
                                                  walker=walker),
                      printer=printed.append, on_event=lambda t, **f: events.append((t, f)),
                      mode="screen-reader")
    s.scan()
    assert s.floor_ahead_unseen()
    results = s.walk(forward=0.5)
    assert [r.kind for r in results] == (["moved"] if cane else ["refused"])
    assert ("I cannot see the floor ahead; the step is refused" in printed) is not cane
    assert any(t == "cane" for t, _ in events) is cane
    s.close("test", wait_s=0)


def test_probe_reads_the_scene_not_the_map(tmp_path):
    from app.console.surveyors import SourceSurveyor

    cfg = load_config(overrides={"speech": {"backend": "none"}})
    floor = "floor:\n  - {type: drop_off, region: [2.2, 0, 8, 4], depth: 0.3}\n"
    walker = SourceSurveyor(str(_scene(tmp_path, floor=floor)), cfg).walker
    ahead = probe(walker, 0.25)
    assert ahead.found == "step_down" and ahead.distance == pytest.approx(0.7, abs=0.06)
    assert len(ahead.checked) and (ahead.checked[:, 0] < 2.2).all()
    walker.turn(180)                       # away from the edge: level floor
    back = probe(walker, 0.25)
    assert back.clear and back.distance == 1.0
    assert (back.checked[:, 0] < 1.5).all()


def test_cane_may_check_only_the_floor_the_cone_hides(make_model):
    model = _ring_model(make_model, 1.4, 0.75)
    assert blind_cone_m(model) == pytest.approx(0.75)
    assert not cane_may_check(model, 0.5, 1.25, 0.25)    # unseen out to 1.4: not the cone
    model["floor"] = {**model["floor"], "offset_sensor": -1.5}
    assert blind_cone_m(model) == pytest.approx(1.5)
    assert cane_may_check(model, 0.5, 1.25, 0.25)        # all within the cone
    model = _ring_model(make_model, 1.0, 0.9)            # the cone 0.9, unseen to 1.0:
    assert cane_may_check(model, 0.5, 1.25, 0.25)        # the floor beyond it is seen
    model["floor"] = None
    assert blind_cone_m(model) is None and not cane_may_check(model, 0.5, 1.25, 0.25)

