"""Scans fused into one world map: ids stable across rescans and steps, changes said once."""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
import pytest

from app.fusion import FusedMap, Pose, move_grid, register_clouds, reproject, user_points


def _where(p: tuple[float, float]) -> dict[str, float]:
    return {"distance": round(math.hypot(*p), 3),
            "bearing_deg": round(math.degrees(math.atan2(p[1], p[0])), 1)}


# The world: a room 8 by 6 metres, a door, a chair, a person, a step down.
WORLD = {
    "walls": [((4.0, -3.0), (4.0, 3.0)), ((-4.0, 3.0), (4.0, 3.0))],
    "doors": [((4.0, 1.0), "open")],
    "objects": [("chair", (2.0, -1.0)), ("person", (3.0, 1.5))],
    "hazards": [("step_down", (1.0, 2.0))],
}


def scan(pose: Pose, *, drop: tuple[str, ...] = (), person: tuple[float, float] | None = None,
         extra_chair: tuple[float, float] | None = None, seen: bool = True,
         ids_from: int = 1) -> dict[str, Any]:
    """A scene model of :data:`WORLD` as seen from ``pose`` (ids numbered as an analysis
    would, from ``ids_from``); ``drop`` leaves kinds of item out (not detected), ``seen``
    False makes the whole floor map unknown (nothing clearly seen)."""

    def user(p: tuple[float, float]) -> tuple[float, float]:
        q = pose.to_user(p)
        return (round(float(q[0]), 3), round(float(q[1]), 3))

    walls = [{"id": f"wall-{i}", "start": list(user(a)), "end": list(user(b)),
              "length": round(math.dist(a, b), 3), **_where(user(a))}
             for i, (a, b) in enumerate(WORLD["walls"], ids_from)]
    doors = [{"id": f"door-{i}", "wall": f"wall-{ids_from}", "center": list(user(c)),
              "width": 0.9, "state": s, **_where(user(c))}
             for i, (c, s) in enumerate(WORLD["doors"], ids_from)]
    things = [(c, person if (c == "person" and person) else p) for c, p in WORLD["objects"]]
    if extra_chair is not None:
        things.append(("chair", extra_chair))
    objects = [{"id": f"object-{i}", "class": c, "center": list(user(p)),
                "size": [0.5, 0.5, 0.9], "confidence": 0.8, **_where(user(p))}
               for i, (c, p) in enumerate(things, ids_from)]
    hazards = [{"id": f"hazard-{i}", "type": t, "position": list(user(p)), "region": [],
                "height": -0.15, "severity": "warning", **_where(user(p))}
               for i, (t, p) in enumerate(WORLD["hazards"], ids_from)]
    model: dict[str, Any] = {"walls": walls, "doors": doors, "windows": [],
                             "objects": objects, "hazards": hazards}
    for kind in drop:
        model[kind] = []
    # the floor map: 12 by 12 metres around the user, all seen (or all unknown)
    model["grid"] = {"resolution": 0.1, "origin": [-6.0, -6.0],
                     "rows": [("." if seen else "?") * 120] * 120}
    return model


def ids(model: dict[str, Any], key: str) -> list[str]:
    return [i["id"] for i in model[key]]


def by_id(model: dict[str, Any], key: str, id_: str) -> dict[str, Any]:
    return next(i for i in model[key] if i["id"] == id_)


def test_poses_turn_and_move_points_both_ways():
    pose = Pose(1.0, 2.0, 90.0)
    assert np.allclose(pose.to_world((1.0, 0.0)), (1.0, 3.0))
    pts = np.array([[0.3, -1.2], [5.0, 4.0]])
    assert np.allclose(pose.to_user(pose.to_world(pts)), pts)


def test_the_first_scan_keeps_its_ids_and_a_rescan_from_the_same_place_changes_nothing():
    fm = FusedMap()
    first = scan(Pose())
    assert fm.update(first, Pose()) == []
    model = fm.model_at(Pose())
    assert ids(model, "objects") == ["object-1", "object-2"]
    assert ids(model, "doors") == ["door-1"]
    # the analysis numbers the same things otherwise the next time: the map's ids stay
    again = scan(Pose(), ids_from=5)
    assert fm.update(again, Pose()) == []
    model = fm.model_at(Pose())
    assert sorted(ids(model, "objects")) == ["object-1", "object-2"]
    assert ids(model, "walls") == ["wall-1", "wall-2"]
    assert by_id(model, "doors", "door-1")["wall"] == "wall-1"      # its wall, by map id


def test_ids_stay_over_steps_and_turns_and_places_are_said_from_the_new_pose():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    for pose in (Pose(0.5, 0.0, 0.0), Pose(1.0, 0.0, 0.0), Pose(1.0, 0.0, -30.0)):
        assert fm.update(scan(pose, ids_from=3), pose) == []
        model = fm.model_at(pose)
        assert sorted(ids(model, "objects")) == ["object-1", "object-2"]
        chair = by_id(model, "objects", "object-1")
        assert chair["class"] == "chair"
        assert np.allclose(pose.to_world(chair["center"]), (2.0, -1.0), atol=0.01)


def test_what_is_behind_is_remembered_and_said_from_where_the_user_stands():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    # walked 3 metres on, past the chair and the step; the scan does not show them
    # (behind the user, its floor map unknown there)
    pose = Pose(3.0, 0.0, 0.0)
    assert fm.update(scan(pose, drop=("objects", "hazards"), seen=False), pose) == []
    model = fm.model_at(pose)
    chair = by_id(model, "objects", "object-1")
    assert chair["distance"] == pytest.approx(math.hypot(1.0, 1.0), abs=0.01)
    assert abs(chair["bearing_deg"]) > 90                      # behind, to the right
    assert ids(model, "hazards") == ["hazard-1"]
    # without the memory only what the latest scan showed
    assert fm.model_at(pose, remembered=False)["objects"] == []


def test_a_thing_no_longer_there_is_gone_once_after_two_clear_scans():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    fm.update(scan(Pose()), Pose())
    assert fm.update(scan(Pose(), drop=("hazards",)), Pose()) == []      # one miss: not yet
    gone = fm.update(scan(Pose(), drop=("hazards",)), Pose())
    assert [(c.what, c.kind, c.item["id"]) for c in gone] == [("gone", "hazard", "hazard-1")]
    assert fm.update(scan(Pose(), drop=("hazards",)), Pose()) == []      # said once
    assert fm.model_at(Pose())["hazards"] == []


def test_a_thing_only_the_first_scan_showed_goes_silently_and_walls_are_never_said():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    for _ in range(3):
        assert fm.update(scan(Pose(), drop=("hazards", "walls")), Pose()) == []
    model = fm.model_at(Pose())
    assert model["hazards"] == []
    assert ids(model, "walls") == []


def test_a_thing_seen_where_its_place_is_unseen_is_kept():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    for _ in range(3):
        assert fm.update(scan(Pose(), drop=("objects",), seen=False), Pose()) == []
    assert sorted(ids(fm.model_at(Pose()), "objects")) == ["object-1", "object-2"]


def test_a_new_thing_is_said_once_when_two_scans_show_it_and_gets_a_new_id():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    assert fm.update(scan(Pose(), extra_chair=(-1.0, -2.0)), Pose()) == []   # once: not yet
    new = fm.update(scan(Pose(), extra_chair=(-1.0, -2.0)), Pose())
    assert [(c.what, c.item["id"], c.item["class"]) for c in new] == [
        ("new", "object-3", "chair")]
    assert fm.update(scan(Pose(), extra_chair=(-1.0, -2.0)), Pose()) == []


def test_a_thing_seen_once_is_noise_and_never_said():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    fm.update(scan(Pose(), extra_chair=(-1.0, -2.0)), Pose())
    for _ in range(3):
        assert fm.update(scan(Pose()), Pose()) == []
    assert sorted(ids(fm.model_at(Pose()), "objects")) == ["object-1", "object-2"]


def test_a_new_urgent_hazard_is_said_at_once_and_before_anything_else():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    model = scan(Pose(), extra_chair=(-1.0, -2.0))
    model["hazards"].append({"id": "hazard-2", "type": "stairs_down", "position": [1.2, 0.0],
                             "region": [[1.2, -0.5], [2.0, -0.5], [2.0, 0.5], [1.2, 0.5]],
                             "height": -0.17, "severity": "urgent", **_where((1.2, 0.0))})
    fm.update(model, Pose())
    model2 = copy.deepcopy(model)
    changes = fm.update(model2, Pose())
    assert [c.kind for c in changes] == ["object"]         # the stairs were said already
    fm2 = FusedMap()
    fm2.update(scan(Pose()), Pose())
    changes = fm2.update(model, Pose())
    assert [(c.what, c.kind, c.item["type"]) for c in changes] == [
        ("new", "hazard", "stairs_down")]


def test_a_person_who_walks_is_said_once_with_the_same_id():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    assert fm.update(scan(Pose(), person=(3.2, 1.6)), Pose()) == []    # a sway is no walk
    moved = fm.update(scan(Pose(), person=(2.0, 0.5)), Pose())
    assert [(c.what, c.item["id"]) for c in moved] == [("moved", "object-2")]
    assert moved[0].item["distance"] == pytest.approx(math.hypot(2.0, 0.5), abs=0.01)
    assert fm.update(scan(Pose(), person=(2.0, 0.5)), Pose()) == []


def test_a_wall_seen_in_part_is_the_same_wall():
    fm = FusedMap()
    fm.update(scan(Pose()), Pose())
    model = scan(Pose(), ids_from=4)
    model["walls"][0]["start"] = [4.05, -1.0]          # the far wall, only its left part
    fm.update(model, Pose())
    assert ids(fm.model_at(Pose()), "walls") == ["wall-1", "wall-2"]


def test_reproject_moves_points_and_says_a_wall_from_its_segment():
    wall = {"id": "wall-1", "start": [2.0, -1.0], "end": [2.0, 1.0], "distance": 2.0,
            "bearing_deg": 0.0}
    seen = reproject(wall, "wall", Pose(), Pose(1.0, 0.0, 90.0))
    assert seen["start"] == pytest.approx([-1.0, -1.0], abs=1e-6)
    assert seen["distance"] == pytest.approx(1.0, abs=1e-3)
    assert seen["bearing_deg"] == pytest.approx(-90.0, abs=0.1)


def test_the_floor_map_moves_with_the_user():
    rows = ["?" * 20 for _ in range(20)]
    rows[10] = "?" * 15 + "#" + "?" * 4                     # one obstacle cell at x 1.55, y 0.05
    grid = {"resolution": 0.1, "origin": [-0.0, -1.0], "rows": rows}
    moved = move_grid(grid, Pose(), Pose(1.0, 0.0, 90.0))   # a metre on, facing left
    res, (ox, oy) = moved["resolution"], moved["origin"]
    hits = [(ox + (c + 0.5) * res, oy + (r + 0.5) * res)
            for r, row in enumerate(moved["rows"]) for c, ch in enumerate(row) if ch == "#"]
    assert len(hits) == 1
    assert hits[0] == pytest.approx((0.05, -0.55), abs=0.06)


def room_cloud(n: int = 4000, seed: int = 0) -> np.ndarray:
    """Returns of a room by hand, floor at z = 0: the floor, three walls and a box."""
    rng = np.random.default_rng(seed)
    floor = np.column_stack([rng.uniform(-3, 5, n), rng.uniform(-3, 3, n), np.zeros(n)])
    front = np.column_stack([np.full(n, 5.0), rng.uniform(-3, 3, n), rng.uniform(0, 2.5, n)])
    left = np.column_stack([rng.uniform(-3, 5, n), np.full(n, 3.0), rng.uniform(0, 2.5, n)])
    right = np.column_stack([rng.uniform(-3, 5, n), np.full(n, -3.0), rng.uniform(0, 2.5, n)])
    box = np.column_stack([rng.uniform(1.0, 1.5, n // 4), rng.uniform(-1.0, -0.6, n // 4),
                           rng.uniform(0, 0.8, n // 4)])
    return np.vstack([floor, front, left, right, box])


def test_icp_finds_the_step_between_two_scans():
    world = room_cloud()
    truth = Pose(0.4, 0.1, 12.0)              # the second scan: 40 cm on, turned 12 degrees
    second = world.copy()
    second[:, :2] = truth.to_user(world[:, :2])
    found = register_clouds(world, second, guess=Pose(0.5, 0.0, 10.0))
    assert found.pose.x == pytest.approx(truth.x, abs=0.03)
    assert found.pose.y == pytest.approx(truth.y, abs=0.03)
    assert found.pose.heading == pytest.approx(truth.heading, abs=1.0)
    assert found.fitness > 0.8
    assert register_clouds(world, second, guess=Pose(0.5, 0.0, 10.0)) == found  # deterministic


def test_user_points_put_a_tilted_floor_at_height_zero():
    tilt = math.radians(5.0)
    n = np.array([math.sin(tilt), 0.0, math.cos(tilt)])
    d = 0.75
    rng = np.random.default_rng(1)
    u, v = rng.uniform(-2, 2, (2, 200))
    base = np.cross(n, [0.0, 1.0, 0.0])
    pts = -d * n + np.outer(u, base) + np.outer(v, [0.0, 1.0, 0.0])
    model = {"floor": {"normal_sensor": n.tolist(), "offset_sensor": d}}
    out = user_points(pts, model)
    assert out is not None
    assert np.allclose(out[:, 2], 0.0, atol=1e-9)
    assert user_points(pts, {"floor": None}) is None
