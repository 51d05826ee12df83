"""Objects: the returns that are neither structure nor floor, grouped and named by shape.

The returns above the floor that belong to no wall, floor or ceiling plane (and to no stair or
step) are binned on a 5-centimetre floor grid; each 8-connected group of cells is one object.
Its footprint (a minimum-area rectangle in the floor frame), height and height profile (a top
surface, a seat, boards, a thin stem under a shade) give its class by rules; the low ones are
also low obstacles, and tables and desks with floor visible below are overhangs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.geometry2d import nearest_in_polygon, placed
from app.analysis.pipeline import Analysis
from app.config import AnalysisConfig
from app.understanding.regions import components

CELL_M = 0.05
MIN_POINTS = 12
WALL_CLEAR_M = 0.06          # returns this close to a wall's face belong to the wall
LOW_OBSTACLE_M = 0.45        # knee height: an object under it is a tripping hazard
OVERHANG_MIN_M = 0.6


@dataclass(frozen=True)
class Shape:
    """What the classifier looks at: footprint ``length >= width``, ``height``, and shares of
    returns near the top, in the middle and per height band."""

    length: float
    width: float
    height: float
    top_share: float
    mid_share: float
    levels: int
    seat: bool


def _rectangle(xy: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """Centre, length, width and yaw (degrees) of a footprint, by its principal axes."""
    c = xy.mean(axis=0)
    rel = xy - c
    _, vecs = np.linalg.eigh(rel.T @ rel)
    axis = vecs[:, 1]
    u = rel @ axis
    v = rel @ np.array([-axis[1], axis[0]])
    lo_u, hi_u = np.percentile(u, [1, 99])
    lo_v, hi_v = np.percentile(v, [1, 99])
    centre = c + axis * (lo_u + hi_u) / 2 + np.array([-axis[1], axis[0]]) * (lo_v + hi_v) / 2
    length, width = float(hi_u - lo_u), float(hi_v - lo_v)
    yaw = float(np.degrees(np.arctan2(axis[1], axis[0])))
    return centre, max(length, width), min(length, width), yaw


def shape_of(pts: np.ndarray) -> Shape:
    """The classifier's view of one object's returns (user frame, z above the floor)."""
    _, length, width, _ = _rectangle(pts[:, :2])
    z = pts[:, 2]
    height = float(np.percentile(z, 98))
    hist = np.bincount(np.clip((z / 0.05).astype(int), 0, 60), minlength=61)
    share = hist / max(hist.sum(), 1)
    peaks = np.flatnonzero((share > 0.06) & (share >= np.roll(share, 1))
                           & (share >= np.roll(share, -1)))
    levels = int(len(peaks))
    seat_band = share[int(0.35 / 0.05):int(0.55 / 0.05)].sum()
    return Shape(length=max(length, 0.05), width=max(width, 0.05), height=height,
                 top_share=float(np.mean(z > height - 0.15)),
                 mid_share=float(np.mean((z > 0.15) & (z < max(height - 0.2, 0.2)))),
                 levels=levels, seat=bool(seat_band > 0.2))


def classify(s: Shape) -> tuple[str, float]:
    """A class and a confidence for a shape, by rules (first match wins)."""
    L, W, H = s.length, s.width, s.height
    if H >= 1.9 and L <= 0.3:
        return "pole", 0.8
    if 1.1 <= H <= 2.0 and L <= 0.6 and s.top_share >= 0.35 and s.mid_share <= 0.3:
        return "lamp", 0.7
    if 1.4 <= H <= 2.05 and L <= 0.8 and W <= 0.6:
        return "person", 0.7
    if H >= 1.0 and L >= 0.35:
        if s.levels >= 3:
            return "shelf", 0.6
        return "cupboard", 0.6
    if L >= 1.3 and 0.6 <= H <= 1.1:
        return "sofa", 0.65
    if 0.6 <= H <= 0.9 and L >= 0.5 and W <= 0.15 and s.top_share >= 0.3:
        return "table", 0.45          # a table top's edge, seen from its own height
    if 0.7 <= H <= 1.15 and L <= 0.8:
        return "chair", 0.65
    if 0.35 <= H <= 0.9 and L >= 0.6:
        if L >= 1.0 and W <= 0.55 and H <= 0.6:
            return "bench", 0.6
        if s.mid_share >= 0.4 and H >= 0.6:
            return "desk", 0.55
        return "table", 0.65
    if H <= 0.75 and L <= 0.55 and W >= 0.6 * L and s.top_share < 0.5:
        return "bin", 0.55
    if H <= 0.75 and L <= 1.0:
        return "box", 0.55
    return "unknown", 0.3


def detect_objects(a: Analysis, cfg: AnalysisConfig) -> None:
    """Add ``objects`` to the model, and low obstacles and overhangs to the hazards' inputs."""
    pts = a.user_points
    # structure: the floor, the ceiling and the planes that became walls (a cupboard's front
    # is a vertical plane too, but no wall)
    roles = np.array(a.roles + ["none"], dtype=object)
    wall_planes = {w.plane for w in a.walls}
    for k, r in enumerate(a.roles):
        if r == "wall" and k not in wall_planes:
            roles[k] = "other"
    role = roles[a.plane_of]                      # -1 indexes "none"
    keep = (role != "floor") & (role != "ceiling") & (role != "wall") \
        & (pts[:, 2] > cfg.obstacle_min_height_m) & (pts[:, 2] <= cfg.z_max_m + 0.3)
    keep &= np.hypot(pts[:, 0], pts[:, 1]) <= cfg.grid_radius_m
    for w in a.walls:                               # a wall's own clutter: frames, leaves
        d = pts[:, :2] @ w.normal + w.offset
        s = pts[:, :2] @ w.direction
        keep &= ~((np.abs(d) < WALL_CLEAR_M) & (s > w.s0 - 0.1) & (s < w.s1 + 0.1))
        keep &= ~((d < -WALL_CLEAR_M) & (s > w.s0) & (s < w.s1))     # beyond the wall
    structure = a.context.get("structure_cells")
    if structure is not None:
        flat, inside = a.grid.spec.cells(pts[:, :2])
        keep &= ~(inside & structure.ravel()[np.where(inside, flat, 0)])
    obj = pts[keep]
    items: list[dict[str, Any]] = []
    hazards: list[tuple] = []
    if len(obj) >= MIN_POINTS:
        lo = obj[:, :2].min(axis=0)
        ij = np.floor((obj[:, :2] - lo) / CELL_M).astype(np.int64)
        shape = tuple(ij.max(axis=0) + 1)
        occ = np.zeros(shape, dtype=bool)
        occ[ij[:, 0], ij[:, 1]] = True
        labels, count = components(occ, diagonal=True)
        point_label = labels[ij[:, 0], ij[:, 1]]
        order = np.argsort(point_label, kind="stable")
        bounds = np.searchsorted(point_label[order], np.arange(count + 1))
        for k in range(count):
            members = obj[order[bounds[k]:bounds[k + 1]]]
            if len(members) < MIN_POINTS:
                continue
            if _door_leaf(members, a):
                continue
            item, hz = _object_item(members)
            if item is not None:
                items.append(item)
                hazards += hz
    items.sort(key=lambda it: it["distance"])
    for k, it in enumerate(items, 1):
        it["id"] = f"object-{k}"
    a.model["objects"] = items
    a.context["object_hazards"] = hazards


def _door_leaf(members: np.ndarray, a: Analysis) -> bool:
    """An open door's leaf: thin, door-high and door-wide, with an end at a wall."""
    s = shape_of(members)
    if not (s.width <= 0.12 and 1.7 <= s.height <= 2.3 and 0.5 <= s.length <= 1.3):
        return False
    xy = members[:, :2]
    return any(float(np.min(np.abs(xy @ w.normal + w.offset))) < 0.2 for w in a.walls)


def _object_item(members: np.ndarray) -> tuple[dict[str, Any] | None, list[tuple]]:
    s = shape_of(members)
    if s.height < 0.1 or (s.length < 0.08 and s.height < 0.3):
        return None, []                             # a speck: noise, not a thing
    cls, conf = classify(s)
    centre, length, width, yaw = _rectangle(members[:, :2])
    corners = _corners(centre, length, width, yaw)
    near = nearest_in_polygon(corners)
    item = {"class": cls, "center": [round(float(centre[0]), 3), round(float(centre[1]), 3)],
            "size": [round(length, 2), round(width, 2), round(s.height, 2)],
            "yaw_deg": round(yaw, 1), "confidence": conf, **placed(near)}
    hazards = []
    if s.height <= LOW_OBSTACLE_M and cls in ("box", "bin", "unknown"):
        hazards.append(("low_obstacle", corners, s.height, {"object_class": cls}, None))
    if cls in ("table", "desk") and s.height >= OVERHANG_MIN_M:
        hazards.append(("overhang", corners, s.height, {"object_class": cls}, None))
    return item, hazards


def _corners(centre: np.ndarray, length: float, width: float, yaw: float) -> np.ndarray:
    c, s = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
    u, v = np.array([c, s]) * length / 2, np.array([-s, c]) * width / 2
    return np.array([centre - u - v, centre + u - v, centre + u + v, centre - u + v])
