"""Figures over many scenes: Wilson intervals, per-kind rows, false warnings and duplicates."""

from __future__ import annotations

import pytest

from app.evaluate import scoring
from app.evaluate.summary import kind_rows, summarise, summary_lines, wilson


def test_wilson_interval_known_values():
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson(10, 10)
    assert hi == pytest.approx(1.0) and lo == pytest.approx(0.7225, abs=1e-4)
    lo, hi = wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-3) and hi == pytest.approx(0.5962, abs=1e-3)
    assert wilson(0, 0) is None
    # wider for fewer trials at the same rate
    assert wilson(5, 10)[1] - wilson(5, 10)[0] > wilson(50, 100)[1] - wilson(50, 100)[0]


def _scene(name, doors=(1, 1, 1, 1), urgent=0, drops=(), dup_walls=0):
    true, found, detected, right = doors
    return {"scene": name, "floor": {"height_error_m": 0.01},
            "walls": {"true": 4, "found": 4, "detected": 5, "right": 4,
                      "duplicates": dup_walls},
            "doors": {"true": true, "found": found, "detected": detected, "right": right,
                      "state_right": found, "unseen": []},
            "windows": {"true": 0, "found": 0, "detected": 0, "right": 0, "unseen": []},
            "hazards": {"true": 2, "found": 1, "detected": 2, "right": 1, "false": urgent,
                        "false_urgent": urgent,
                        "false_urgent_items": ["hazard-9 (drop_off, 1.0 metres)"] * urgent,
                        "missed_drops": list(drops), "unseen": ["hazard-5"],
                        "by_type": {"drop_off": {"true": 2, "found": 1, "detected": 2,
                                                 "right": 1}}},
            "objects": {"true": 3, "found": 2, "detected": 2, "right": 2, "class_right": 1,
                        "duplicates": 0, "unseen": []}}


def test_kind_rows_sum_over_scenes_with_intervals():
    rows = {r["kind"].strip(): r for r in kind_rows([_scene("a"), _scene("b", (2, 1, 3, 1))])}
    d = rows["doors"]
    assert (d["recall"]["k"], d["recall"]["n"]) == (2, 3)
    assert (d["precision"]["k"], d["precision"]["n"]) == (2, 4)
    assert d["recall"]["ci95"][0] < 2 / 3 < d["recall"]["ci95"][1]
    assert rows["drop_off"]["recall"]["n"] == 4 and "stairs_up" not in rows
    assert rows["object class (of objects found)"]["recall"]["k"] == 2


def test_summary_counts_false_urgent_missed_drops_and_duplicates_by_scene():
    s = summarise([_scene("a", urgent=2, drops=["hazard-1"]), _scene("b", dup_walls=1),
                   _scene("c")], failed=[{"scene": "d", "error": "ValueError: x"}])
    assert s["scenes"] == 3
    assert s["false_urgent"] == {"total": 2, "per_scene": 0.667, "scenes_with": 1}
    assert s["missed_drops"]["total"] == 1 and s["duplicate_walls"]["total"] == 1
    assert [p["scene"] for p in s["problems"]] == ["a", "b"]
    assert s["unseen"]["hazards"] == 3
    text = "\n".join(summary_lines(s, "By kind, profile x"))
    assert "missed drop in a: hazard-1" in text
    assert "false urgent warnings: 2 in all, 0.67 a scene, in 1 of 3 scenes" in text
    assert "failed: d: ValueError: x" in text
    assert "95 percent interval" in text and "\x1b" not in text


def test_scoring_counts_right_duplicates_unseen_and_false_urgent():
    true_walls = [{"id": "wall-1", "start": [0, -2], "end": [0, 2], "length": 4.0,
                   "visible": {"start": [0, -2], "end": [0, 2], "length": 4.0}}]
    found = [{"start": [0.05, -1.9], "end": [0.05, 1.9]}, {"start": [0.1, -1.0], "end": [0.1, 1.0]},
             {"start": [3.0, -1.0], "end": [3.0, 1.0]}]
    w = scoring.score_walls(found, true_walls)
    assert w["found"] == 1 and w["right"] == 2 and w["duplicates"] == 1

    doors = [{"id": "door-1", "center": [2, 0], "state": "open", "seen": True},
             {"id": "door-2", "center": [-5, 0], "state": "closed", "seen": False}]
    d = scoring.score_openings([{"center": [-5.1, 0], "state": "closed"}], doors, True)
    assert d["true"] == 1 and d["found"] == 0 and d["false"] == 0 and d["unseen"] == ["door-2"]
    assert d["missed"] == ["door-1"]

    region = [[2, -1], [3, -1], [3, 1], [2, 1]]
    true = [{"id": "hazard-1", "type": "drop_off", "region": region, "distance": 2.0}]
    found = [{"id": "hazard-1", "type": "stairs_down", "position": [2.1, 0], "severity": "urgent",
              "distance": 2.1},
             {"id": "hazard-2", "type": "step_down", "position": [0.5, 2.5], "severity": "urgent",
              "distance": 2.5},
             {"id": "hazard-3", "type": "overhang", "position": [4.0, 4.0], "severity": "info",
              "distance": 5.6}]
    objects = [{"center": [4.2, 4.0], "size": [1.2, 0.8, 0.74]}]
    h = scoring.score_hazards(found, true, objects)
    assert h["right"] == 2 and h["false_urgent"] == 1
    assert h["false_urgent_items"] == ["hazard-2 (step_down, 2.5 metres)"]
    assert h["by_type"]["stairs_down"]["right"] == 1 and h["by_type"]["drop_off"]["found"] == 1

    objs = [{"class": "wardrobe", "center": [1.0, 0.0], "size": [1.2, 0.6, 2.0]}]
    o = scoring.score_objects([{"class": "cupboard", "center": [1.1, 0]},
                               {"class": "shelf", "center": [0.8, 0.1]}], objs)
    assert o["found"] == 1 and o["class_right"] == 1 and o["duplicates"] == 1
