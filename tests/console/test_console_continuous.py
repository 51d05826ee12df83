"""Continuous mode and ids stable across rescans, in the console.

The scans of continuous mode run in a worker thread; most tests here take them one at a
time with :meth:`Continuous.update_now` (what the worker does), so what is said is the same
on every run; one test runs the worker itself.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from app.console import browse
from app.console.session import build_session
from app.console.surveyors import ModelSurveyor, Survey
from app.console.walk import Walker
from app.speech import RecordBackend

CHANGE_WORDS = ("New:", "Gone:", ", now ")


def _session(config: Any, *, source: str | None = None, models: list[dict[str, Any]] | None = None,
             continuous: bool = True, walker: Walker | None = None) -> tuple[Any, list[str],
                                                                             list[Any]]:
    config = dataclasses.replace(config, console=dataclasses.replace(
        config.console, continuous=continuous))
    printed: list[str] = []
    events: list[tuple[str, dict[str, Any]]] = []
    surveyor = ModelSurveyor(models, "room", walker=walker) if models is not None else None
    s = build_session(config, source, surveyor=surveyor, backend=RecordBackend(),
                      printer=printed.append, on_event=lambda t, **f: events.append((t, f)))
    return s, printed, events


def _no_worker(s: Any) -> None:
    """Scans of continuous mode taken by the test, one at a time (no worker thread)."""
    s.continuous._start_worker = lambda: None


def _changes(lines: list[str]) -> list[str]:
    return [line for line in lines if any(w in line for w in CHANGE_WORDS)]


@pytest.fixture(scope="module")
def corridor_walk(request: pytest.FixtureRequest) -> dict[str, Any]:
    """Three one-metre steps down ``corridor_doors`` in continuous mode, a scan fused after
    each: what the map held and what was said (module scope: the scans are the slow part)."""
    from app.config import load_config

    config = load_config(overrides={"scanner": {"sweep_time_s": 3.0},
                                    "speech": {"backend": "none"},
                                    "console": {"step_m": 1.0}})
    s, printed, events = _session(config, source="corridor_doors")
    _no_worker(s)
    s.start()
    first, first_pose = copy.deepcopy(s.model), s.continuous.pose()
    said_after_start = len(printed)
    for _ in range(2):                          # standing still: rescans change nothing
        assert s.continuous.update_now()
    standing = printed[said_after_start:]
    said_after_start = len(printed)
    answered = []
    for _ in range(3):
        before = len(printed)
        scans = s.scans
        s.walk(forward=1.0)
        answered.append((s.scans == scans, printed[before:]))   # no scan before the answer
        assert s.continuous.update_now()
    out = {"first": first, "first_pose": first_pose, "last": copy.deepcopy(s.model),
           "printed": printed[said_after_start:], "standing": standing,
           "answered": answered, "pose": s.continuous.pose(), "events": events,
           "updates": list(s.continuous.update_times)}
    s.close(wait_s=0.0)
    return out


def test_a_step_in_continuous_mode_is_answered_from_the_map_before_any_scan(corridor_walk):
    for no_scan, lines in corridor_walk["answered"]:
        assert no_scan
        assert any("Forward" in line for line in lines)
    assert len(corridor_walk["updates"]) == 5


def test_the_doors_behind_stay_in_the_map_with_their_ids(corridor_walk):
    first = {d["id"]: d for d in corridor_walk["first"]["doors"]}
    last = {d["id"]: d for d in corridor_walk["last"]["doors"]}
    near = [i for i, d in first.items() if d["distance"] < 3.0]
    assert near, "the corridor has doors near its start"
    for door_id in near:
        assert door_id in last, f"{door_id} forgotten; the map has {sorted(last)}"
        assert last[door_id]["state"] == first[door_id]["state"]
        assert abs(last[door_id]["bearing_deg"]) > 100          # now behind the user
        # the same place in the world, said from where the user stands now
        now = corridor_walk["pose"].to_world(last[door_id]["center"])
        then = corridor_walk["first_pose"].to_world(first[door_id]["center"])
        assert math.dist(now, then) < 0.3


# The corridor's doors (scenes/corridor_doors.yaml: wall 0 runs from (0, 0) to (12, 0),
# wall 2 from (12, 2) to (0, 2)), world x, y.
CORRIDOR_DOORS = ((3.0, 0.0), (3.0, 2.0), (7.0, 0.0), (7.0, 2.0))


def test_nothing_is_said_standing_still_and_only_real_doors_are_new(corridor_walk):
    assert _changes(corridor_walk["standing"]) == []
    changes = [f for t, f in corridor_walk["events"] if t == "change"]
    assert all(c["change"] == "new" and c["kind"] == "door" for c in changes), changes
    last = {d["id"]: d for d in corridor_walk["last"]["doors"]}
    for c in changes:        # a door first seen on the way is one the corridor has
        where = corridor_walk["pose"].to_world(last[c["item"]]["center"])
        assert min(math.dist(where, d) for d in CORRIDOR_DOORS) < 0.3, c
    assert not [line for line in corridor_walk["printed"] if "Gone:" in line or ", now " in line]


def test_unchanged_things_keep_their_ids(corridor_walk):
    first, last = corridor_walk["first"], corridor_walk["last"]
    pose0, pose = corridor_walk["first_pose"], corridor_walk["pose"]
    for door in first["doors"]:
        then = pose0.to_world(door["center"])
        if min(math.dist(then, d) for d in CORRIDOR_DOORS) > 0.3:
            continue                         # the analysis' own mistake, not a door
        same = [d for d in last["doors"]
                if math.dist(pose.to_world(d["center"]), then) < 0.3]
        assert [d["id"] for d in same] == [door["id"]]
    walls_first = {w["id"] for w in first["walls"]}
    assert walls_first & {w["id"] for w in last["walls"]}


def _with_person(model: dict[str, Any], at: tuple[float, float]) -> dict[str, Any]:
    m = copy.deepcopy(model)
    m["objects"].append({"id": f"object-{len(m['objects']) + 1}", "class": "person",
                         "center": list(at), "size": [0.4, 0.3, 1.7], "confidence": 0.7,
                         "distance": round(math.hypot(*at) - 0.2, 3),
                         "bearing_deg": round(math.degrees(math.atan2(at[1], at[0])), 1)})
    return m


def test_a_person_who_moved_is_said_once_and_nothing_when_nothing_changed(console_config,
                                                                         make_model):
    room = make_model()
    models = [_with_person(room, (2.5, -1.5))] * 3 + [_with_person(room, (1.5, -0.5))] * 3
    s, printed, events = _session(console_config, models=models)
    _no_worker(s)
    s.start()
    start = len(printed)
    s.continuous.update_now()
    s.continuous.update_now()
    assert _changes(printed[start:]) == []                  # nothing changed: nothing said
    for _ in range(3):
        s.continuous.update_now()
    moved = _changes(printed[start:])
    assert moved == ["Person, now 1 and a half metres, 1 o'clock"]
    change = [f for t, f in events if t == "change"]
    assert [(c["change"], c["item"]) for c in change] == [("moved", "object-7")]
    s.close(wait_s=0.0)


def test_gone_and_new_are_said_hazards_first(console_config, make_model):
    room = make_model()
    changed = copy.deepcopy(room)
    changed["hazards"] = [h for h in changed["hazards"] if h["type"] != "step_up"]
    changed["objects"] = [o for o in changed["objects"] if o["class"] != "lamp"]
    changed["doors"].append({"id": "door-3", "wall": "wall-4", "center": [-2.0, -1.0],
                             "width": 0.9, "state": "open", "distance": 2.236,
                             "bearing_deg": -153.4})
    s, printed, _ = _session(console_config, models=[room, room, changed])
    _no_worker(s)
    s.start()
    start = len(printed)
    for _ in range(3):
        s.continuous.update_now()
    said = _changes(printed[start:])
    assert said[0].startswith("Gone: Step up")
    assert sorted(said[1:]) == sorted(["New: Open door, 2 metres, 5 o'clock",
                                       "Gone: Lamp, 1 and a half metres, 9 o'clock"])
    assert {d["id"] for d in s.model["doors"]} == {"door-1", "door-2", "door-3"}


def test_the_selection_follows_the_same_thing_by_its_id(console_config, make_model):
    room = make_model()
    renumbered = copy.deepcopy(room)
    for i, o in enumerate(reversed(renumbered["objects"]), 1):
        o["id"] = f"object-{i}"                     # the analysis numbers them otherwise
    s, _, _ = _session(console_config, models=[room, renumbered], continuous=False)
    s.start()
    s.handle_key("o")
    chosen = s.current
    assert chosen is not None and chosen["id"] == "object-6"    # the lamp, the nearest
    s.scan()
    assert s.current is not None and s.current["id"] == chosen["id"]
    assert s.current["class"] == chosen["class"]
    assert {o["id"]: o["class"] for o in s.model["objects"]} == \
        {o["id"]: o["class"] for o in room["objects"]}      # the same ids for the same things


def test_the_key_turns_continuous_mode_on_and_the_worker_fuses_scans(console_config,
                                                                      make_model, wait_for):
    s, printed, _ = _session(console_config, models=[make_model()], continuous=False)
    s.start()
    assert s.continuous._thread is None                    # off: no scans in the background
    s.handle_key("c")
    assert printed[-1].startswith("Continuous mode on")
    wait_for(lambda: len(s.continuous.update_times) >= 1, what="a fused scan")
    s.handle_key("c")
    assert printed[-1] == "Continuous mode off"
    assert s.continuous._thread is None
    n = len(s.continuous.update_times)
    s.handle_key("a")
    assert len(s.continuous.update_times) == n             # the worker stopped
    s.close(wait_s=0.0)


def test_help_names_the_continuous_key(console_config, make_model):
    s, printed, _ = _session(console_config, models=[make_model()], continuous=False)
    s.start()
    s.handle_key("?")
    assert any("c: continuous mode on or off" in line for line in printed)
    assert browse.items_of(s.model, "door")
    s.close(wait_s=0.0)


class _CarriedScanner:
    """A scanner carried by the user (no walker): each scan the room's cloud from one pose
    of ``poses`` in turn (sensor frame, 75 cm above the floor) and a model with the box."""

    kind = "scanner"
    name = "carried"
    walker = None

    def __init__(self, make_model: Any, poses: list[Any]) -> None:
        from tests.test_fusion import room_cloud

        self.world = room_cloud()
        self.make_model = make_model
        self.poses = poses
        self.count = 0

    def survey(self, seed: int, progress: Any = None) -> Survey:
        pose = self.poses[min(self.count, len(self.poses) - 1)]
        self.count += 1
        pts = self.world.copy()
        pts[:, :2] = pose.to_user(self.world[:, :2])
        pts[:, 2] -= 0.75
        model = self.make_model()
        box = pose.to_user((1.25, -0.8))
        model["objects"] = [{"id": "object-1", "class": "box", "center": [float(box[0]),
                                                                         float(box[1])],
                             "size": [0.5, 0.4, 0.8], "confidence": 0.8,
                             "distance": round(float(np.hypot(*box)), 3),
                             "bearing_deg": round(float(np.degrees(np.arctan2(box[1],
                                                                              box[0]))), 1)}]
        return Survey(model, len(pts), 0.0, cloud=pts)


def test_a_carried_scanner_is_registered_scan_to_scan_and_its_items_keep_their_ids(
        console_config, make_model):
    from app.fusion import Pose

    poses = [Pose(), Pose(0.3, 0.0, 0.0), Pose(0.6, 0.1, 10.0)]
    config = dataclasses.replace(console_config, console=dataclasses.replace(
        console_config.console, continuous=True))
    printed: list[str] = []
    s = build_session(config, surveyor=_CarriedScanner(make_model, poses),
                      backend=RecordBackend(), printer=printed.append)
    _no_worker(s)
    s.start()
    start = len(printed)
    for _ in range(2):
        assert s.continuous.update_now()
    found = s.continuous.pose()
    assert (found.x, found.y, found.heading) == pytest.approx((0.6, 0.1, 10.0), abs=0.05)
    assert [o["id"] for o in s.model["objects"]] == ["object-1"]
    assert _changes(printed[start:]) == []
    s.close(wait_s=0.0)
