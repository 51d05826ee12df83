"""Scene understanding on purpose-built scenes (one hazard or object each) and on the bundled
scenes' ground truth (the targets of the issue)."""

from __future__ import annotations

import functools

import pytest

from app.analysis.grid import GridSpec
from app.config import load_config
from app.evaluate import scoring
from app.sim.scene import parse_scene
from app.sim.simulator import Simulator
from app.understanding import understand
from tests.conftest import SCENES, analysis, scene_path, truth

ROOM = {"scanner": {"position": [1.0, 3.0], "height": 0.75},
        "room": {"outline": [[0, 0], [7, 0], [7, 6], [0, 6]], "height": 2.6}}


@functools.cache
def _model(key: str):
    import json

    extra = json.loads(key)
    doc = {**ROOM, **extra}
    cfg = load_config()
    sim = Simulator(parse_scene(doc, "purpose-built"), cfg.scanner)
    return understand(sim.scan(seed=0).points, cfg.analysis,
                   source={"kind": "scene", "name": "purpose-built"}).model


def model_of(**extra):
    import json

    return _model(json.dumps(extra, sort_keys=True))


def only(model, kind):
    found = [h for h in model["hazards"] if h["type"] == kind]
    assert found, [h["type"] for h in model["hazards"]]
    return found[0]


def test_a_17_cm_step_up_is_about_17_cm():
    m = model_of(floor=[{"type": "step", "region": [2.5, 2.0, 4.5, 4.0], "height": 0.17}])
    h = only(m, "step_up")
    assert abs(h["height"] - 0.17) < 0.02
    assert abs(h["distance"] - 1.5) < 0.2 and abs(h["bearing_deg"]) < 10


def test_a_17_cm_step_down_is_urgent_when_near_ahead():
    m = model_of(floor=[{"type": "step", "region": [2.5, 2.0, 4.5, 4.0], "height": -0.17}])
    h = only(m, "step_down")
    assert abs(h["height"] + 0.17) < 0.02
    assert h["severity"] == "urgent"
    assert abs(h["distance"] - 1.5) < 0.15


def test_stairs_down_with_steps_and_rise():
    m = model_of(scanner={"position": [2.6, 3.0], "height": 0.75},
                 floor=[{"type": "stairs_down", "region": [3.5, 2.0, 6.5, 4.0], "direction": 0,
                         "steps": 5, "rise": 0.17, "run": 0.3}])
    h = only(m, "stairs_down")
    assert h["steps"] == 5 and abs(h["rise"] - 0.17) < 0.02
    assert abs(h["height"] + 0.85) < 0.05
    assert h["severity"] == "urgent" and abs(h["distance"] - 0.9) < 0.2


def test_stairs_up_counted_to_the_top_of_the_flight():
    m = model_of(floor=[{"type": "stairs_up", "start": [3.0, 3.0], "width": 1.6,
                         "direction": 0, "steps": 5, "rise": 0.17, "run": 0.3}])
    h = only(m, "stairs_up")
    assert h["steps"] == 5 and abs(h["rise"] - 0.17) < 0.02
    assert abs(h["distance"] - 2.0) < 0.2


def test_a_deep_drop_with_no_visible_bottom_is_a_possible_drop():
    m = model_of(floor=[{"type": "drop_off", "region": [3.0, 1.0, 6.0, 5.0], "depth": 1.2}])
    h = only(m, "drop_off")
    assert h["severity"] == "urgent" and abs(h["distance"] - 2.0) < 0.15


def test_a_ramp_with_its_slope():
    m = model_of(floor=[{"type": "ramp", "region": [2.5, 2.2, 4.5, 3.8], "direction": 0,
                         "drop": 0.2}])
    h = only(m, "ramp_down")
    assert abs(h["slope_deg"] - 5.7) < 1.0
    assert h["height"] < -0.1


def test_a_box_on_the_floor_is_a_low_obstacle():
    m = model_of(objects=[{"class": "box", "position": [2.5, 3.0]}])
    h = only(m, "low_obstacle")
    assert abs(h["height"] - 0.3) < 0.05 and abs(h["distance"] - 1.3) < 0.2


def test_a_cable_across_the_floor_is_a_low_obstacle():
    m = analysis(scene_path("living_room")).model
    cables = [h for h in m["hazards"] if h.get("object_class") == "cable"]
    assert len(cables) == 1
    assert cables[0]["height"] < 0.05


def test_a_table_is_the_table_not_an_overhang():
    m = model_of(objects=[{"class": "table", "position": [3.2, 3.4], "yaw": 60}])
    assert [o["class"] for o in m["objects"]] == ["table"]
    assert not [h for h in m["hazards"] if h["type"] == "overhang"]


def test_a_shelf_hung_at_chest_height_is_an_overhang():
    m = model_of(objects=[{"class": "shelf", "position": [3.2, 3.4], "size": [0.8, 0.3, 0.4],
                           "elevation": 1.3, "yaw": 60}])
    h = only(m, "overhang")
    assert abs(h["height"] - 1.3) < 0.05                 # the height of its underside


def test_an_empty_room_has_no_hazards():
    assert model_of()["hazards"] == []


@pytest.mark.parametrize("cls", ["chair", "table", "desk", "sofa", "cupboard", "shelf", "bin",
                                 "lamp", "person", "pole", "bench", "box"])
def test_each_object_class_alone_in_a_room(cls):
    m = model_of(objects=[{"class": cls, "position": [3.2, 3.4], "yaw": 60}])
    got = [o["class"] for o in m["objects"]]
    assert cls in got, got
    obj = next(o for o in m["objects"] if o["class"] == cls)
    assert abs(obj["center"][0] - 2.2) < 0.5 and abs(obj["center"][1] - 0.4) < 0.5
    assert 0 < obj["confidence"] <= 1


def test_doors_open_closed_and_a_window():
    m = model_of(room={"outline": [[0, 0], [7, 0], [7, 6], [0, 6]], "height": 2.6},
                 openings=[{"type": "door", "wall": 1, "at": 2.0, "width": 0.9,
                            "state": "closed"},
                           {"type": "door", "wall": 1, "at": 4.5, "width": 0.9,
                            "state": "open", "swing": "out"},
                           {"type": "window", "wall": 2, "at": 4.0, "width": 1.2,
                            "sill": 0.9, "top": 2.1}])
    doors = sorted(m["doors"], key=lambda d: d["center"][1])
    assert [d["state"] for d in doors] == ["closed", "open"]
    assert all(abs(d["width"] - 0.9) < 0.2 and d["wall"] for d in doors)
    assert len(m["windows"]) == 1
    w = m["windows"][0]
    assert abs(w["sill_height"] - 0.9) < 0.15 and abs(w["width"] - 1.2) < 0.4


def _totals():
    from app.commands.evaluate import totals

    cfg = load_config()
    spec = GridSpec.around_user(cfg.analysis)
    per = [scoring.score(analysis(str(p)).model, truth(str(p)), spec) for p in SCENES]
    return totals(per)


def test_bundled_scene_targets():
    """The issue's targets, measured on the bundled scenes."""
    t = _totals()
    h, d, w, o = t["hazards"], t["doors"], t["windows"], t["objects"]
    assert h["found"] >= 0.95 * h["true"], h
    assert h["false"] <= t["scenes"] / 2, h
    assert h["missed_drops"] == [] if "missed_drops" in h else True
    assert d["found"] >= 0.9 * d["true"] and d["state_right"] >= 0.85 * d["true"], d
    assert w["found"] >= 0.8 * w["true"], w
    assert t["walls"]["found"] >= 0.95 * t["walls"]["true"]
    assert o["found"] >= 0.9 * o["true"] and o["class_right"] >= 0.8 * o["true"], o
