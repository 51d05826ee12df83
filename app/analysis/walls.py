"""Walls as floor-plan segments, from the vertical planes."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from app.analysis.geometry2d import nearest_on_segment, placed

MIN_WALL_LENGTH_M = 0.8      # a vertical plane shorter than this along the floor is no wall
MIN_WALL_TOP_M = 2.0         # ... nor one whose points stay below this height (outdoors)
CEILING_GAP_M = 0.35         # indoors a wall reaches within this of the ceiling
SPLIT_GAP_M = 1.5            # a gap along a wall line wider than this starts a new wall
BIN_M = 0.1


@dataclass(frozen=True)
class WallSegment:
    """A wall: the plane it came from, its 2D line (``normal`` toward the user), its extent
    ``s0 .. s1`` along ``direction`` and the user-frame heights it spans."""

    plane: int
    normal: np.ndarray
    offset: float
    direction: np.ndarray
    s0: float
    s1: float
    top: float

    @property
    def start(self) -> np.ndarray:
        return self.normal * -self.offset + self.direction * self.s0

    @property
    def end(self) -> np.ndarray:
        return self.normal * -self.offset + self.direction * self.s1


def _runs(s: np.ndarray) -> list[tuple[float, float, np.ndarray]]:
    """Split positions along a line into runs separated by gaps wider than SPLIT_GAP_M."""
    order = np.argsort(s)
    ss = s[order]
    gaps = np.flatnonzero(np.diff(ss) > SPLIT_GAP_M)
    bounds = np.concatenate([[0], gaps + 1, [len(ss)]])
    return [(float(ss[a]), float(ss[b - 1]), order[a:b]) for a, b in pairwise(bounds)]


def wall_segments(user_points: np.ndarray, plane_inliers: list[np.ndarray],
                  plane_ids: list[int], ceiling: float | None = None) -> list[WallSegment]:
    """Turn vertical planes into wall segments, nearest first.

    Args:
        user_points: the downsampled cloud in the user frame.
        plane_inliers: the inlier indices of each vertical plane.
        plane_ids: the index of each of those planes among all planes.
        ceiling: the ceiling's height above the floor, when one was found.

    Returns:
        Wall segments at least MIN_WALL_LENGTH_M long that reach up to the ceiling (within
        CEILING_GAP_M), or to MIN_WALL_TOP_M outdoors: a cupboard's front or an open door's
        leaf is not a wall.
    """
    min_top = MIN_WALL_TOP_M if ceiling is None else ceiling - CEILING_GAP_M
    walls = []
    for pid, idx in zip(plane_ids, plane_inliers, strict=True):
        pts = user_points[idx]
        xy = pts[:, :2]
        centred = xy - xy.mean(axis=0)
        _, vecs = np.linalg.eigh(centred.T @ centred)
        normal = vecs[:, 0]
        offset = float(-normal @ xy.mean(axis=0))
        if offset < 0:                      # the normal points toward the user (origin)
            normal, offset = -normal, -offset
        direction = np.array([-normal[1], normal[0]])
        s = xy @ direction
        for s0, s1, members in _runs(s):
            if s1 - s0 < MIN_WALL_LENGTH_M:
                continue
            top = float(np.percentile(pts[members, 2], 99))
            if top < min_top:
                continue
            walls.append(WallSegment(pid, normal, offset, direction, s0, s1, top))
    walls.sort(key=lambda w: float(np.hypot(*nearest_on_segment(w.start, w.end))))
    return walls


def wall_items(walls: list[WallSegment]) -> list[dict]:
    """The ``walls`` entries of the scene model (in the segments' order, nearest first):
    ``walls[k]`` has the id ``wall-{k + 1}``."""
    items = []
    for w in walls:
        a, b = w.start, w.end
        near = nearest_on_segment(a, b)
        items.append({"start": [round(float(a[0]), 3), round(float(a[1]), 3)],
                      "end": [round(float(b[0]), 3), round(float(b[1]), 3)],
                      "length": round(float(np.hypot(*(b - a))), 3),
                      "plane": f"plane-{w.plane + 1}", **placed(near)})
    for k, it in enumerate(items, 1):
        it["id"] = f"wall-{k}"
    return items
