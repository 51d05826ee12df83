"""A scene's ground truth in the user frame, for ``guidedog evaluate`` to score against.

The user frame of a simulated scan is known exactly: the scene's floor is level at z = 0, so
the origin is the floor point below the scanner and x is the scanner's yaw. The true floor map
is what an ideal scanner of the same pattern sees (no noise, no drop-outs): a cell is walkable
when a beam hit the floor there and nothing stands in it, an obstacle when a beam hit something
between the obstacle height and ``z_max`` in it, a hazard when it lies in a hazard's region, and
unknown when no beam reached its floor (occluded, the blind cone, between far scan rings).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from app.analysis.geometry2d import (
    nearest_in_polygon,
    nearest_on_segment,
    placed,
    points_in_polygon,
)
from app.analysis.grid import HAZARD, OBSTACLE, UNKNOWN, WALKABLE, GridSpec
from app.config import AnalysisConfig
from app.sim.meshes import surface_height, wall_frame
from app.sim.scene import FloorFeature
from app.sim.simulator import Simulator, pose_matrix

LOW_OBSTACLE_MAX_M = 0.35        # an object up to this high is also a low-obstacle hazard
SEEN_MIN_RETURNS = 10            # an object hit by fewer ideal returns is out of sight: a speck
                                 # that no scan can tell from noise (none so seen is ever found)
FLOOR_LABELS = ("floor",)
FLOOR_SEEN_MIN_RETURNS = 50      # a floor hit by fewer ideal returns is out of sight (a sensor
                                 # whose lowest beams all meet the walls sees none of it)
SURFACE_LABELS = ("floor", "stairs", "step", "ramp", "drop_off", "ceiling")
GROUND_LABELS = ("floor", "stairs", "step", "ramp", "drop_off")
OBJECT_LIKE = ("box", "bin", "chair", "table", "desk", "sofa", "cupboard", "shelf", "lamp",
               "person", "pole", "bench", "bed", "wardrobe", "nightstand", "bag", "shoes", "sign")
# an object whose underside is this high above the floor (a wall shelf, a sign) is an overhang
# up to OVERHANG_MAX_M: a walking person's head and chest meet it, their feet do not
OVERHANG_MIN_M = 0.3
OVERHANG_MAX_M = 2.0
# a door or a window is scored when at least this share of it is in the scanner's sight (the
# rest hidden behind furniture, a column, a person): a third, enough to tell it is there
IN_SIGHT = 1 / 3


class TruthFrame:
    """World to user frame for a scanner pose."""

    def __init__(self, position: tuple[float, float], yaw_deg: float):
        self.position = np.asarray(position, dtype=np.float64)
        c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        self.rot = np.array([[c, s], [-s, c]])      # world xy -> user xy
        self.yaw = yaw_deg

    def xy(self, pts: np.ndarray | tuple[float, float]) -> np.ndarray:
        p = np.asarray(pts, dtype=np.float64)
        return (p - self.position) @ self.rot.T

    def yaw_user(self, yaw_deg: float) -> float:
        return ((yaw_deg - self.yaw + 180.0) % 360.0) - 180.0


def _rect(region: tuple[float, float, float, float]) -> np.ndarray:
    x0, y0, x1, y1 = region
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def _r(v: float) -> float:
    return round(float(v), 3) + 0.0


def _hazard_of(f: FloorFeature, frame: TruthFrame) -> dict[str, Any] | None:
    if f.type == "cable":
        a, b = np.array(f.from_), np.array(f.to)
        n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a) * 0.05
        poly = np.array([a + n, b + n, b - n, a - n])
        kind, height = "low_obstacle", f.diameter
    elif f.type == "stairs_up":
        s = np.array(f.start)
        u = np.array([math.cos(math.radians(f.direction)), math.sin(math.radians(f.direction))])
        v = np.array([-u[1], u[0]]) * f.width / 2
        end = s + u * f.steps * f.run
        poly = np.array([s - v, end - v, end + v, s + v])
        kind, height = "stairs_up", f.steps * f.rise
    else:
        assert f.region is not None                 # every other feature has a region
        poly = _rect(f.region)
        if f.type == "stairs_down":
            kind, height = "stairs_down", -f.steps * f.rise
        elif f.type == "step":
            kind, height = ("step_up" if f.height > 0 else "step_down"), f.height
        elif f.type == "drop_off":
            kind, height = "drop_off", -f.depth
        else:  # ramp: down when the user comes from its high (upstream) side
            near_world = frame.position + nearest_in_polygon(poly - frame.position)
            h = float(surface_height(f, near_world[0], near_world[1]))
            kind = "ramp_down" if h > -f.drop / 2 else "ramp_up"
            height = -f.drop if kind == "ramp_down" else f.drop
    user_poly = frame.xy(poly)
    near = nearest_in_polygon(user_poly)
    out = {"type": kind, "position": [_r(near[0]), _r(near[1])],
           "region": [[_r(x), _r(y)] for x, y in user_poly], "height": _r(height),
           **placed(near), "feature": f.type}
    if f.type in ("stairs_down", "stairs_up"):
        out["steps"] = f.steps
        out["rise"] = f.rise
    return out


def _opening_seen(hits: np.ndarray, a: np.ndarray, u: np.ndarray, at: float, width: float,
                  top: float) -> bool:
    """Whether ideal returns reach a door or a window: on its leaf or frame, its jambs, or
    through it (within 0.4 metres of the wall's line, 0.2 metres beside the opening)."""
    rel = hits[:, :2] - a
    s = rel @ u - at
    d = rel @ np.array([u[1], -u[0]])
    near = (np.abs(s) <= width / 2 + 0.2) & (np.abs(d) <= 0.4) & (hits[:, 2] <= top)
    return bool(np.count_nonzero(near) >= 5)


def _in_sight(sim: Simulator, a: np.ndarray, u: np.ndarray, at: float, width: float,
              z0: float, z1: float, instance: str | None = None) -> float:
    """The share of a door's or a window's area (points 5 centimetres inside its edges, on the
    wall's face) in the scanner's line of sight: the first surface toward it lies at the face
    or behind it (a leaf in its frame, the space beyond; glass passes), or is its own part
    (an open leaf turned into the room)."""
    ss, zz = np.meshgrid(np.linspace(at - width / 2 + 0.05, at + width / 2 - 0.05, 7),
                         np.linspace(z0 + 0.05, z1 - 0.05, 7))
    xy = a + ss.reshape(-1, 1) * u
    world = np.column_stack([xy, zz.ravel()])
    rot, trans = pose_matrix(sim.pose)
    rel = (world - trans) @ rot                     # the sensor frame
    dist = np.linalg.norm(rel, axis=1)
    r, part = sim.cast(np.zeros_like(rel), rel / dist[:, None])
    clear = r >= dist - 0.02
    if instance is not None:
        clear |= sim.instances[part] == instance
    return float(np.mean(clear))


def _partitions(scene: Any) -> list[dict[str, Any]]:
    """The walls between rooms that a scene builds of boxes labelled ``wall`` (``extra``), in
    world coordinates: per run of boxes along one line its axis (0: the wall runs along y, at
    x = ``line``; 1: along x), ``line``, ``thickness``, extent ``lo .. hi``, the boxes'
    indices and its doorways ``(centre, width, height)``: a box raised off the floor is a
    lintel over one."""
    boxes = []
    for k, e in enumerate(scene.extra):
        if e.label != "wall" or round(e.yaw) % 90 != 0 or e.size[2] <= 0:
            continue
        sx, sy = (e.size[0], e.size[1]) if round(e.yaw) % 180 == 0 else (e.size[1], e.size[0])
        axis = 0 if sx <= sy else 1                 # 0: thin in x, the wall runs along y
        line, along = (e.center[0], e.center[1]) if axis == 0 else (e.center[1], e.center[0])
        half = max(sx, sy) / 2
        boxes.append((axis, round(line, 2), along - half, along + half, min(sx, sy),
                      e.center[2] - e.size[2] / 2, k))
    groups: list[dict[str, Any]] = []
    for axis, line, lo, hi, thick, bottom, k in sorted(boxes):
        g = groups[-1] if groups else None
        if g is None or (g["axis"], g["line"]) != (axis, line) or lo > g["hi"] + 0.05:
            g = {"axis": axis, "line": line, "thickness": thick, "lo": lo, "hi": hi,
                 "boxes": [], "doorways": []}
            groups.append(g)
        g["hi"] = max(g["hi"], hi)
        g["boxes"].append(k)
        if bottom >= 0.5:
            g["doorways"].append(((lo + hi) / 2, hi - lo, bottom))
    return groups


def ground_truth(sim: Simulator, cfg: AnalysisConfig) -> dict[str, Any]:
    """The scene's true walls, doors, windows, hazards, objects, floor and floor map.

    Args:
        sim: the simulator (its scene and the scanner's pose).
        cfg: the analysis settings (map cell size and heights, as the analysis uses them).

    Returns:
        A mapping in the scene model's shapes (user frame), plus ``grid_cells`` (the true map as
        a uint8 array on :meth:`GridSpec.around_user`).
    """
    scene, pose = sim.scene, sim.pose
    frame = TruthFrame(pose.position, pose.yaw)
    hits, part = sim.ideal_hits()
    instance = sim.instances[part]
    walls: list[dict[str, Any]] = []
    doors: list[dict[str, Any]] = []
    windows: list[dict[str, Any]] = []
    if scene.room is not None:
        for w in range(len(scene.room.outline)):
            a, u, _, length = wall_frame(scene, w)
            ua, ub = frame.xy(a), frame.xy(a + u * length)
            item = {"id": f"wall-{w + 1}", "start": [_r(v) for v in ua],
                    "end": [_r(v) for v in ub], "length": _r(length),
                    **placed(nearest_on_segment(ua, ub))}
            s = (hits[instance == f"wall-{w}", :2] - a) @ u
            s = s[(s >= 0) & (s <= length)]
            if len(s):    # the part of the wall the scanner sees, the one walls are scored on
                lo, hi = float(s.min()), float(s.max())
                va, vb = frame.xy(a + u * lo), frame.xy(a + u * hi)
                item["visible"] = {"start": [_r(v) for v in va], "end": [_r(v) for v in vb],
                                   "length": _r(hi - lo)}
            walls.append(item)
            on_wall = sorted((o for o in scene.openings if o.wall == w), key=lambda o: o.at)
            for k, op in enumerate(on_wall):        # k: the opening's part, as meshes names it
                c = frame.xy(a + u * op.at)
                z0, z1 = (0.0, op.height) if op.type == "door" else (op.sill, op.top)
                seen = _opening_seen(hits, a, u, op.at, op.width, z1) and _in_sight(
                    sim, a, u, op.at, op.width, z0, z1, f"{op.type}-{w}-{k}") >= IN_SIGHT
                item = {"wall": f"wall-{w + 1}", "center": [_r(c[0]), _r(c[1])],
                        "width": op.width, **placed(c), "seen": seen}
                if op.type == "door":
                    doors.append({**item, "id": f"door-{len(doors) + 1}", "state": op.state})
                else:
                    windows.append({**item, "id": f"window-{len(windows) + 1}",
                                    "sill_height": op.sill})
    # a wall between two rooms (boxes labelled wall), by the face toward the scanner, and the
    # doorways in it: real walls and doors, found or missed like those of the outline
    for g in _partitions(scene):
        axis, side = g["axis"], 1.0 if pose.position[g["axis"]] >= g["line"] else -1.0
        face = g["line"] + side * g["thickness"] / 2
        u = np.array([0.0, 1.0]) if axis == 0 else np.array([1.0, 0.0])
        a = np.array([face, g["lo"]]) if axis == 0 else np.array([g["lo"], face])
        length = g["hi"] - g["lo"]
        ua, ub = frame.xy(a), frame.xy(a + u * length)
        wall_id = f"wall-{len(walls) + 1}"
        item = {"id": wall_id, "start": [_r(v) for v in ua], "end": [_r(v) for v in ub],
                "length": _r(length), **placed(nearest_on_segment(ua, ub))}
        on = np.isin(instance, [f"extra-{k}" for k in g["boxes"]]) \
            & (np.abs(hits[:, axis] - face) < 0.02)
        s = (hits[on, :2] - a) @ u
        if len(s):
            lo, hi = float(s.min()), float(s.max())
            va, vb = frame.xy(a + u * lo), frame.xy(a + u * hi)
            item["visible"] = {"start": [_r(v) for v in va], "end": [_r(v) for v in vb],
                               "length": _r(hi - lo)}
        walls.append(item)
        for centre, width, height in g["doorways"]:
            c = frame.xy(a + u * (centre - g["lo"]))
            doors.append({"wall": wall_id, "center": [_r(c[0]), _r(c[1])], "width": _r(width),
                          **placed(c), "seen": _opening_seen(hits, a, u, centre - g["lo"],
                                                             width, height)
                          and _in_sight(sim, a, u, centre - g["lo"], width, 0.0,
                                        height) >= IN_SIGHT,
                          "id": f"door-{len(doors) + 1}", "state": "open"})
    hazards: list[dict[str, Any]] = []
    for f in scene.floor:
        h = _hazard_of(f, frame)
        if h is not None:
            hazards.append({**h, "id": f"hazard-{len(hazards) + 1}"})
    objects = []
    for k, o in enumerate(scene.objects):
        c = frame.xy(o.position)
        objects.append({"id": f"object-{k + 1}", "class": o.cls, "center": [_r(c[0]), _r(c[1])],
                        "size": list(o.size), "yaw": _r(frame.yaw_user(o.yaw)), **placed(c)})
        low = o.elevation <= 0.0 and o.size[2] <= LOW_OBSTACLE_MAX_M
        if low or OVERHANG_MIN_M <= o.elevation < OVERHANG_MAX_M:
            half = np.array(o.size[:2]) / 2
            corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
            cy, sy = math.cos(math.radians(o.yaw)), math.sin(math.radians(o.yaw))
            world = corners @ np.array([[cy, sy], [-sy, cy]]) + o.position
            poly = frame.xy(world)
            near = nearest_in_polygon(poly)
            hazards.append({"id": f"hazard-{len(hazards) + 1}",
                            "type": "low_obstacle" if low else "overhang",
                            "position": [_r(near[0]), _r(near[1])],
                            "region": [[_r(x), _r(y)] for x, y in poly],
                            "height": _r(o.size[2] if low else o.elevation), **placed(near),
                            "feature": o.cls, "object": k})
    # what the scanner can see at all: a hazard with an ideal return in its region, an object
    # with SEEN_MIN_RETURNS on it (evaluate scores only these; the rest are listed as unseen)
    ground = np.isin(sim.labels[part], GROUND_LABELS)       # returns from the floor's surfaces
    hits_xy = frame.xy(hits[ground, :2])
    for h in hazards:
        poly = np.array(h["region"])
        if "object" in h:
            h["seen"] = bool(np.count_nonzero(instance == f"object-{h.pop('object')}")
                             >= SEEN_MIN_RETURNS)                        # as its object
        elif h["feature"] == "cable":
            h["seen"] = True
        else:
            inside = points_in_polygon(hits_xy, poly) if len(poly) >= 3 \
                else np.zeros(len(hits_xy), dtype=bool)
            h["seen"] = bool(inside.any())
            # how near the scanner its nearest ideal return lies (a pit whose near edge is
            # close but seen only at its far bottom, beyond a lidar's blind ring, is seen there)
            h["seen_from_m"] = _r(np.hypot(*hits_xy[inside].T).min()) if inside.any() else None
    for k, obj in enumerate(objects):
        obj["seen"] = bool(np.count_nonzero(instance == f"object-{k}") >= SEEN_MIN_RETURNS)
    rot, _ = pose_matrix(pose)
    normal_sensor = rot.T @ np.array([0.0, 0.0, 1.0])
    floor_returns = int(np.count_nonzero(np.isin(sim.labels[part], FLOOR_LABELS)))
    return {"floor_returns": floor_returns,
            "floor_in_sight": floor_returns >= FLOOR_SEEN_MIN_RETURNS,
            "walls": walls, "doors": doors, "windows": windows, "hazards": hazards,
            "objects": objects, "sensor_height": pose.height,
            "floor_normal_sensor": [round(float(v), 6) for v in normal_sensor],
            "ceiling_height": scene.room.height if scene.room and scene.room.ceiling else None,
            "grid_cells": true_map(sim, cfg, hazards, hits, sim.labels[part])}


def true_map(sim: Simulator, cfg: AnalysisConfig, hazards: list[dict[str, Any]],
             world: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """The floor map an ideal scan of this pattern would give (see the module's docstring)."""
    frame = TruthFrame(sim.pose.position, sim.pose.yaw)
    xy = frame.xy(world[:, :2])
    z = world[:, 2]
    spec = GridSpec.around_user(cfg)
    flat, inside = spec.cells(xy)
    size = spec.shape[0] * spec.shape[1]

    def count(mask: np.ndarray) -> np.ndarray:
        sel = mask & inside
        return np.bincount(flat[sel], minlength=size).reshape(spec.shape)

    on_floor = np.isin(labels, FLOOR_LABELS) & (np.abs(z) < 0.01)
    solid = ~np.isin(labels, SURFACE_LABELS) & (z > cfg.obstacle_min_height_m) \
        & (z <= cfg.z_max_m)
    cells = np.full(spec.shape, UNKNOWN, dtype=np.uint8)
    cells[count(on_floor) > 0] = WALKABLE
    cells[count(solid) > 0] = OBSTACLE
    gx, gy = spec.centers()
    centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for h in hazards:
        poly = np.array(h["region"])
        if len(poly) < 3:
            continue
        inside_poly = points_in_polygon(centres, poly).reshape(spec.shape)
        cells[inside_poly] = HAZARD
    return cells
