"""The matching rules of ``guidedog evaluate`` on hand-made models and truths."""

from __future__ import annotations

import numpy as np

from app.analysis.grid import HAZARD, OBSTACLE, UNKNOWN, WALKABLE, GridSpec
from app.evaluate import scoring


def test_walls_are_matched_along_their_seen_part():
    true = [{"id": "wall-1", "start": [0, -2], "end": [0, 2], "length": 4.0,
             "visible": {"start": [0, -2], "end": [0, 1], "length": 3.0}}]
    near = [{"start": [0.1, -1.9], "end": [0.05, 0.9]}]
    short = [{"start": [0.0, -1.9], "end": [0.0, -1.0]}]
    skew = [{"start": [0.0, -1.9], "end": [0.5, 0.9]}]
    assert scoring.score_walls(near, true)["found"] == 1
    assert scoring.score_walls(short, true)["found"] == 0       # covers under half
    assert scoring.score_walls(skew, true)["found"] == 0        # off the line


def test_doors_need_the_centre_within_half_a_metre_and_the_state_for_state_right():
    true = [{"id": "door-1", "center": [2.0, 1.0], "state": "open"}]
    ok = scoring.score_openings([{"center": [2.3, 1.1], "state": "open"}], true, True)
    assert ok["found"] == 1 and ok["state_right"] == 1
    wrong = scoring.score_openings([{"center": [2.3, 1.1], "state": "closed"}], true, True)
    assert wrong["found"] == 1 and wrong["state_right"] == 0
    far = scoring.score_openings([{"center": [3.0, 1.0], "state": "open"}], true, True)
    assert far["found"] == 0 and far["false"] == 1


def test_hazards_by_family_range_and_false_ones():
    region = [[2, -1], [3, -1], [3, 1], [2, 1]]
    true = [{"id": "hazard-1", "type": "drop_off", "region": region, "distance": 2.0},
            {"id": "hazard-2", "type": "step_up", "region": [[9, 0], [10, 0], [10, 1]],
             "distance": 9.0}]                                  # beyond 6 m: not counted
    found = [{"id": "hazard-1", "type": "step_down", "position": [1.8, 0.0]},
             {"id": "hazard-2", "type": "overhang", "position": [5.0, 5.0]}]
    objects = [{"center": [5.2, 5.0], "size": [1.0, 0.6, 0.7]}]
    s = scoring.score_hazards(found, true, objects)
    assert s["true"] == 1 and s["found"] == 1 and s["false"] == 0
    s = scoring.score_hazards([{"id": "h", "type": "ramp_up", "position": [2.5, 0]}], true, [])
    assert s["found"] == 0 and s["missed_drops"] == ["hazard-1"]


def test_a_drop_seen_only_beyond_the_scored_range_is_unseen_not_missed():
    """A pit whose near edge is 4 m away, its only ideal returns on its far bottom 6.5 m away
    (a lidar's blind ring): not seen within the 6 metres scored, so listed as unseen."""
    region = [[4, -1], [8, -1], [8, 1], [4, 1]]
    pit = {"id": "hazard-1", "type": "drop_off", "region": region, "distance": 4.0,
           "seen": True, "seen_from_m": 6.5}
    s = scoring.score_hazards([], [pit], [])
    assert s["true"] == 0 and s["missed_drops"] == [] and s["unseen"] == ["hazard-1"]
    s = scoring.score_hazards([], [{**pit, "seen_from_m": 4.2}], [])
    assert s["true"] == 1 and s["missed_drops"] == ["hazard-1"]


def test_objects_matched_once_nearest_first_with_a_confusion_table():
    true = [{"class": "chair", "center": [1.0, 0.0], "size": [0.45, 0.45, 0.9]},
            {"class": "table", "center": [2.0, 0.0], "size": [1.4, 0.8, 0.74]}]
    found = [{"class": "chair", "center": [1.1, 0.0]}, {"class": "chair", "center": [2.1, 0]}]
    s = scoring.score_objects(found, true)
    assert s["found"] == 2 and s["class_right"] == 1
    assert s["confusion"] == {"chair": {"chair": 1}, "table": {"chair": 1}}


def test_grid_recall_and_precision_cell_by_cell():
    spec = GridSpec(0.1, (0.0, 0.0), (4, 4))
    true = np.full((4, 4), UNKNOWN, dtype=np.uint8)
    true[0, :] = WALKABLE
    true[1, 1] = OBSTACLE
    found_rows = ["..#.", "?!??", "????", "????"]       # row 0 first (lowest y)
    model = {"grid": {"resolution": 0.1, "origin": [0.0, 0.0], "rows": found_rows}}
    s = scoring.score_grid(model, true, spec)
    assert s["walkable_recall"] == 0.75
    assert s["obstacle_recall"] == 1.0                  # the hazard cell counts as blocked
    assert s["walkable_precision"] == 1.0
    assert ord("!") == HAZARD


def test_the_floor_is_right_within_ten_centimetres_and_five_degrees_and_scored_in_sight():
    truth = {"sensor_height": 1.0, "floor_normal_sensor": [0.0, 0.0, 1.0], "floor_in_sight": True}
    model = {"floor": {"normal_sensor": [0.0, 0.0, 1.0]}, "sensor_height": 1.05}
    got = scoring.score_floor(model, truth)
    assert got["right"] and got["in_sight"] and got["height_error_m"] == 0.05
    model["sensor_height"] = 1.2
    assert not scoring.score_floor(model, truth)["right"]
    model["sensor_height"] = 1.0
    model["floor"] = {"normal_sensor": [0.0, np.sin(np.radians(8)), np.cos(np.radians(8))]}
    assert not scoring.score_floor(model, truth)["right"]
    none = scoring.score_floor({"floor": None}, {**truth, "floor_in_sight": False})
    assert none["height_error_m"] is None and not none["right"] and not none["in_sight"]
