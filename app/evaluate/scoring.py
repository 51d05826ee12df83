"""Scoring a scene model against a scene's ground truth (pure logic).

Matching rules (also printed by ``guidedog evaluate --help``):

- floor: the error of the scanner height (metres) and the angle between the found and the true
  floor normal (degrees); right when within 0.1 metres and 5 degrees. The floor is in sight
  when the ideal scan holds at least 50 returns on it (a lidar whose lowest beams all meet the
  walls sees none); the floor is also counted over the scenes where it is in sight.
- walls: a true wall whose part the scanner sees is at least 1 metre long is found when a found
  wall lies along it: both found endpoints within 0.2 metres of the true wall's line,
  directions within 5 degrees, and the found segment covering at least half of the seen part.
  The true walls are the room's outline and any wall between rooms built of boxes labelled
  wall (by its face toward the scanner); a box of it raised off the floor tops a doorway, a
  true open door.
- doors, windows: found when a found one's centre is within 0.5 metres of the true centre;
  a door's state is right when it equals the true state. Only those the sensor reaches are
  scored (ideal returns on or through them); a found one at an unseen one is not false.
- what is scored: the hazards and objects the scanner can see at all (an ideal return in the
  hazard's region within 6 metres of the scanner, 10 on the object: fewer are a speck no scan
  tells from noise; a pit whose near edge is close but whose returns all lie beyond 6 metres,
  past a lidar's blind ring, is not seen within range); the others are listed as unseen, not
  counted.
- hazards: a true hazard whose region is within 6 metres is found when a found hazard of the
  same family (down: step_down, stairs_down, drop_off; up: step_up, stairs_up; ramp: ramp_up,
  ramp_down; low_obstacle; overhang) has its position within 0.5 metres of the true region.
  A found hazard is false when it lies farther than 0.5 metres from every true hazard's region
  and every object (an overhang at a table, a low obstacle at a box are not false).
- objects: a true object is found when a found object's centre is within
  max(0.5, half its footprint diagonal) metres of the true centre (each found object matched
  once, nearest first); its class is right when equal (a wardrobe or a night stand may be
  called a cupboard, a bag or shoes a box). A duplicate is a found object left unmatched
  within the reach of a true object that another found object matched.
- precision: a found wall is right when it lies along a true wall (endpoints within 0.2
  metres of its line, within 5 degrees); a duplicate wall is a second found wall along the
  same true wall. A found hazard is right when a true hazard of its family is within 0.5
  metres (a low obstacle or an overhang also at a true object: a box, a table top); a false
  urgent warning is an urgent found hazard that is not right.
- map: obstacle recall is the share of true obstacle cells whose found cell, or a neighbour, is
  obstacle or hazard; walkable recall the share of true walkable cells found walkable;
  walkable precision the share of cells found walkable that are truly walkable, among the
  cells the truth knows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.analysis.geometry2d import nearest_in_polygon
from app.analysis.grid import HAZARD, OBSTACLE, UNKNOWN, WALKABLE, GridSpec
from app.vocabulary import FAMILY, HazardItem, WallItem

HAZARD_RANGE_M = 6.0
FLOOR_RIGHT_M = 0.1          # a found floor is right within this height error ...
FLOOR_RIGHT_DEG = 5.0        # ... and this angle to the true normal
# a true class and the found classes that also count as right
CLASS_ALSO = {"wardrobe": ("cupboard",), "nightstand": ("cupboard",), "bag": ("box",),
              "shoes": ("box",)}


def _class_right(true_cls: str, found_cls: str) -> bool:
    return found_cls == true_cls or found_cls in CLASS_ALSO.get(true_cls, ())


def _dist_to_poly(p: np.ndarray, poly: list[list[float]]) -> float:
    arr = np.asarray(poly, dtype=np.float64)
    if len(arr) == 0:
        return math.inf
    return float(np.hypot(*(nearest_in_polygon(arr - p))))


def _line_fit(found: Mapping[str, Any], true: Mapping[str, Any], cover: bool = True) -> bool:
    a, b = np.asarray(true["start"]), np.asarray(true["end"])
    u = (b - a) / np.linalg.norm(b - a)
    n = np.array([-u[1], u[0]])
    fa, fb = np.asarray(found["start"]), np.asarray(found["end"])
    if max(abs((fa - a) @ n), abs((fb - a) @ n)) > 0.2:
        return False
    fu = (fb - fa) / max(np.linalg.norm(fb - fa), 1e-9)
    if abs(float(fu @ u)) < math.cos(math.radians(5)):
        return False
    s = sorted([float((fa - a) @ u), float((fb - a) @ u)])
    length = float(np.linalg.norm(b - a))
    overlap = max(0.0, min(s[1], length) - max(s[0], 0.0))
    if not cover:       # precision: most of the found segment lies on the true wall
        return overlap >= 0.5 * (s[1] - s[0])
    return overlap >= 0.5 * length


def score_walls(found: list[WallItem], true: list[dict]) -> dict[str, Any]:
    targets = [{"id": w["id"], **w["visible"]} for w in true
               if "visible" in w and w["visible"]["length"] >= 1.0]
    hit = [any(_line_fit(f, t) for f in found) for t in targets]
    along = [[i for i, t in enumerate(true) if _line_fit(f, t, cover=False)] for f in found]
    per_wall = [sum(1 for a in along if i in a) for i in range(len(true))]
    return {"true": len(targets), "found": int(sum(hit)), "detected": len(found),
            "missed": [t["id"] for t, h in zip(targets, hit, strict=True) if not h],
            "right": sum(1 for a in along if a),
            "duplicates": sum(max(0, n - 1) for n in per_wall)}


def score_openings(found: list[dict], true: list[dict], with_state: bool) -> dict[str, Any]:
    used: set[int] = set()
    found_n = state_ok = 0
    missed = []
    unseen = []
    for t in true:
        c = np.asarray(t["center"])
        best, dist = None, 0.5
        for i, f in enumerate(found):
            d = float(np.hypot(*(np.asarray(f["center"]) - c)))
            if i not in used and d <= dist:
                best, dist = i, d
        seen = t.get("seen", True)
        if not seen:
            unseen.append(t["id"])
        if best is None:
            if seen:
                missed.append(t["id"])
            continue
        used.add(best)
        if not seen:
            continue
        found_n += 1
        if with_state and found[best]["state"] == t["state"]:
            state_ok += 1
    out = {"true": len(true) - len(unseen), "found": found_n, "detected": len(found),
           "false": len(found) - len(used), "missed": missed, "right": len(used),
           "unseen": unseen}
    if with_state:
        out["state_right"] = state_ok
    return out


def score_hazards(found: list[HazardItem], true: list[dict],
                  objects: list[dict]) -> dict[str, Any]:
    def seen(t: dict) -> bool:      # an ideal return in its region, within the scored range
        return bool(t.get("seen", True)) and (t.get("seen_from_m") is None
                                              or t["seen_from_m"] <= HAZARD_RANGE_M)

    targets = [t for t in true if t["distance"] <= HAZARD_RANGE_M and seen(t)]
    unseen = [t["id"] for t in true if t["distance"] <= HAZARD_RANGE_M and not seen(t)]
    hit, missed, missed_down = 0, [], []
    by_type: dict[str, dict[str, int]] = {}
    for t in targets:
        fam = FAMILY[t["type"]]
        ok = any(FAMILY[f["type"]] == fam
                 and _dist_to_poly(np.asarray(f["position"]), t["region"]) <= 0.5 for f in found)
        row = by_type.setdefault(t["type"], {"true": 0, "found": 0, "detected": 0, "right": 0})
        row["true"] += 1
        row["found"] += ok
        if ok:
            hit += 1
        else:
            missed.append(f"{t['id']} ({t['type']})")
            if fam == "down":
                missed_down.append(t["id"])
    false = []
    for f in found:
        p = np.asarray(f["position"])
        near_true = any(_dist_to_poly(p, t["region"]) <= 0.5 for t in true)
        near_obj = any(float(np.hypot(*(p - np.asarray(o["center"]))))
                       <= 0.5 + math.hypot(*o["size"][:2]) / 2 for o in objects)
        if not (near_true or near_obj):
            false.append(f"{f['id']} ({f['type']})")
    right = 0
    false_urgent = []
    for f in found:
        p = np.asarray(f["position"])
        ok = any(FAMILY[t["type"]] == FAMILY[f["type"]] and _dist_to_poly(p, t["region"]) <= 0.5
                 for t in true)
        if FAMILY[f["type"]] in ("low_obstacle", "overhang") and not ok:
            ok = any(float(np.hypot(*(p - np.asarray(o["center"]))))    # a box, a table top
                     <= 0.5 + math.hypot(*o["size"][:2]) / 2 for o in objects)
        urgent_false = f.get("severity") == "urgent" and not ok
        row = by_type.setdefault(f["type"], {"true": 0, "found": 0, "detected": 0, "right": 0})
        row["detected"] += 1
        row["right"] += ok
        right += ok
        if urgent_false:
            false_urgent.append(f"{f['id']} ({f['type']}, {f.get('distance', 0):.1f} metres)")
    return {"true": len(targets), "found": hit, "detected": len(found), "false": len(false),
            "missed": missed, "missed_drops": missed_down, "false_items": false,
            "unseen": unseen, "right": right, "false_urgent": len(false_urgent),
            "false_urgent_items": false_urgent, "by_type": by_type}


def score_objects(found: list[dict], true: list[dict]) -> dict[str, Any]:
    unseen = [t["id"] for t in true if not t.get("seen", True)]
    true = [t for t in true if t.get("seen", True)]
    pairs = []
    for ti, t in enumerate(true):
        reach = max(0.5, math.hypot(*t["size"][:2]) / 2)
        for fi, f in enumerate(found):
            d = float(np.hypot(*(np.asarray(f["center"]) - np.asarray(t["center"]))))
            if d <= reach:
                pairs.append((d, ti, fi))
    pairs.sort()
    t_used: dict[int, int] = {}
    f_used: set[int] = set()
    for _, ti, fi in pairs:
        if ti not in t_used and fi not in f_used:
            t_used[ti] = fi
            f_used.add(fi)
    confusion: dict[str, dict[str, int]] = {}
    right = 0
    for ti, t in enumerate(true):
        got = found[t_used[ti]]["class"] if ti in t_used else "missed"
        confusion.setdefault(t["class"], {}).setdefault(got, 0)
        confusion[t["class"]][got] += 1
        right += _class_right(t["class"], got)
    duplicates = len({fi for _, ti, fi in pairs if ti in t_used and fi not in f_used})
    return {"true": len(true), "found": len(t_used), "class_right": right,
            "detected": len(found), "false": len(found) - len(f_used), "confusion": confusion,
            "unseen": unseen, "right": len(t_used), "duplicates": duplicates}


def score_grid(model: dict[str, Any], true_cells: np.ndarray, spec: GridSpec) -> dict[str, Any]:
    """Compare the model's map with the true map, cell by cell on the true grid."""
    found = np.full(spec.shape, UNKNOWN, dtype=np.uint8)
    g = model.get("grid")
    if g and g["rows"]:
        rows = np.array([np.frombuffer(r.encode("ascii"), dtype=np.uint8) for r in g["rows"]])
        off_c = int(round((g["origin"][0] - spec.origin[0]) / spec.resolution))
        off_r = int(round((g["origin"][1] - spec.origin[1]) / spec.resolution))
        r0, c0 = max(off_r, 0), max(off_c, 0)
        r1 = min(off_r + rows.shape[0], spec.shape[0])
        c1 = min(off_c + rows.shape[1], spec.shape[1])
        if r1 > r0 and c1 > c0:
            found[r0:r1, c0:c1] = rows[r0 - off_r:r1 - off_r, c0 - off_c:c1 - off_c]
    blocked = (found == OBSTACLE) | (found == HAZARD)
    near = blocked.copy()
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            near |= np.roll(np.roll(blocked, dr, axis=0), dc, axis=1)
    true_obs = true_cells == OBSTACLE
    true_walk = true_cells == WALKABLE
    found_walk = found == WALKABLE
    known = true_cells != UNKNOWN

    def share(a: np.ndarray, b: np.ndarray) -> float | None:
        n = int(b.sum())
        return round(float((a & b).sum()) / n, 4) if n else None

    return {"obstacle_cells": int(true_obs.sum()), "walkable_cells": int(true_walk.sum()),
            "obstacle_recall": share(near, true_obs),
            "walkable_recall": share(found_walk, true_walk),
            "walkable_precision": share(true_walk, found_walk & known)}


def score_floor(model: Mapping[str, Any], truth: Mapping[str, Any]) -> dict[str, Any]:
    """The found floor against the true one: its height and normal errors, whether it is right
    (within ``FLOOR_RIGHT_M`` and ``FLOOR_RIGHT_DEG``) and whether the floor is in sight."""
    floor: dict[str, Any] = {"height_error_m": None, "normal_error_deg": None,
                             "right": False, "in_sight": bool(truth.get("floor_in_sight", True))}
    if model["floor"] is not None:
        floor["height_error_m"] = round(abs(model["sensor_height"] - truth["sensor_height"]), 4)
        n = np.asarray(model["floor"]["normal_sensor"])
        t = np.asarray(truth["floor_normal_sensor"])
        cos = float(np.clip(n @ t / np.linalg.norm(n) / np.linalg.norm(t), -1, 1))
        floor["normal_error_deg"] = round(math.degrees(math.acos(cos)), 3)
        floor["right"] = bool(floor["height_error_m"] <= FLOOR_RIGHT_M
                              and floor["normal_error_deg"] <= FLOOR_RIGHT_DEG)
    return floor


def score(model: dict[str, Any], truth: dict[str, Any], spec: GridSpec) -> dict[str, Any]:
    """Every figure for one scene."""
    return {"floor": score_floor(model, truth),
            "walls": score_walls(model["walls"], truth["walls"]),
            "doors": score_openings(model["doors"], truth["doors"], with_state=True),
            "windows": score_openings(model["windows"], truth["windows"], with_state=False),
            "hazards": score_hazards(model["hazards"], truth["hazards"], truth["objects"]),
            "objects": score_objects(model["objects"], truth["objects"]),
            "grid": score_grid(model, truth["grid_cells"], spec)}
