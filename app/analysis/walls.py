"""Walls as floor-plan segments, from the vertical planes."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from app.analysis.geometry2d import nearest_on_segment, placed
from app.vocabulary import WallItem

MIN_WALL_LENGTH_M = 0.8      # a vertical plane shorter than this along the floor is no wall
MIN_WALL_TOP_M = 2.0         # ... nor one whose points stay below this height (outdoors)
CEILING_GAP_M = 0.35         # indoors a wall reaches within this of the ceiling
SPLIT_GAP_M = 1.5            # a gap along a wall line wider than this starts a new wall
BIN_M = 0.1
MERGE_ANGLE_DEG = 5.0        # vertical planes this parallel ...
MERGE_THICKNESS_M = 0.3      # ... and this close across (a wall's thickness) are one wall
FACE_M = 0.06                # the merged wall's line is refit on the returns this close to it


@dataclass(frozen=True)
class WallSegment:
    """A wall: the plane it came from, its 2D line (``normal`` toward the user), its extent
    ``s0 .. s1`` along ``direction`` and the user-frame heights it spans. ``planes`` holds
    every plane merged into it (``plane`` first: the one with the most returns)."""

    plane: int
    normal: np.ndarray
    offset: float
    direction: np.ndarray
    s0: float
    s1: float
    top: float
    planes: tuple[int, ...] = ()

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


def _line(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """The 2D line through floor-plan points: its unit normal, toward the origin's side, and
    offset (``normal . p + offset = 0``; the offset is the origin's distance to it)."""
    centre = xy.mean(axis=0)
    rel = xy - centre
    _, vecs = np.linalg.eigh(rel.T @ rel)
    normal = vecs[:, 0]
    offset = float(-normal @ centre)
    if offset < 0:                      # the normal points toward the user (origin)
        normal, offset = -normal, -offset
    return normal, offset


def merge_parallel(lines: list[tuple[np.ndarray, float, float, float]]) -> list[int]:
    """Which group each vertical plane belongs to: planes nearly parallel
    (``MERGE_ANGLE_DEG``), within a wall's thickness of each other across
    (``MERGE_THICKNESS_M``) and overlapping, or less than ``SPLIT_GAP_M`` apart, along it are
    faces of one physical wall.

    Args:
        lines: per plane its normal, offset and extent ``s0, s1`` along its direction.

    Returns:
        A group number per plane (the first plane of a group gives its number).
    """
    group = list(range(len(lines)))
    cos_max = np.cos(np.radians(MERGE_ANGLE_DEG))
    for j, (nj, oj, _, _) in enumerate(lines):
        dj = np.array([-nj[1], nj[0]])
        for i in range(j):
            ni, oi, s0, s1 = lines[i]
            if float(ni @ nj) < cos_max or abs(oi - oj) > MERGE_THICKNESS_M:
                continue
            # plane j's extent measured along plane i's direction
            di = np.array([-ni[1], ni[0]])
            ends = sorted(float((s * dj - oj * nj) @ di) for s in lines[j][2:])
            if ends[0] <= s1 + SPLIT_GAP_M and ends[1] >= s0 - SPLIT_GAP_M:
                group[j] = group[i]
                break
    return group


def wall_segments(user_points: np.ndarray, plane_inliers: list[np.ndarray],
                  plane_ids: list[int], ceiling: float | None = None) -> list[WallSegment]:
    """Turn vertical planes into wall segments, nearest first: one per physical wall.

    Parallel planes within a wall's thickness are one wall (RANSAC splits a slightly bent or
    noisy wall into strips, and a board or a recessed door's leaf lies a few centimetres off
    its face): their returns are pooled and the line refit on its main face.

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
    lines = []
    tall = []
    for idx in plane_inliers:
        xy = user_points[idx, :2]
        normal, offset = _line(xy)
        s = xy @ np.array([-normal[1], normal[0]])
        lines.append((normal, offset, float(s.min()), float(s.max())))
        tall.append(float(np.percentile(user_points[idx, 2], 99)) >= min_top)
    # only wall-high planes are merged: a shelf's front before a wall stays an object
    group = [g if tall[k] and tall[g] else k
             for k, g in enumerate(merge_parallel(lines))]
    walls = []
    for g in sorted(set(group)):
        members = sorted((k for k in range(len(group)) if group[k] == g),
                         key=lambda k: -len(plane_inliers[k]))
        pids = tuple(plane_ids[k] for k in members)
        pts = user_points[np.concatenate([plane_inliers[k] for k in members])]
        normal, offset = lines[members[0]][:2]
        if len(members) > 1:                # refit on the pooled main face
            normal, offset = _line(pts[:, :2])
            face = np.abs(pts[:, :2] @ normal + offset) < FACE_M
            if face.sum() >= 3:
                normal, offset = _line(pts[face, :2])
        direction = np.array([-normal[1], normal[0]])
        s = pts[:, :2] @ direction
        for s0, s1, run in _runs(s):
            if s1 - s0 < MIN_WALL_LENGTH_M:
                continue
            top = float(np.percentile(pts[run, 2], 99))
            if top < min_top:
                continue
            walls.append(WallSegment(pids[0], normal, offset, direction, s0, s1, top, pids))
    walls.sort(key=lambda w: float(np.hypot(*nearest_on_segment(w.start, w.end))))
    return walls


def wall_items(walls: list[WallSegment]) -> list[WallItem]:
    """The ``walls`` entries of the scene model (in the segments' order, nearest first):
    ``walls[k]`` has the id ``wall-{k + 1}``."""
    items: list[WallItem] = []
    for k, w in enumerate(walls, 1):
        a, b = w.start, w.end
        near = nearest_on_segment(a, b)
        items.append({"start": [round(float(a[0]), 3), round(float(a[1]), 3)],
                      "end": [round(float(b[0]), 3), round(float(b[1]), 3)],
                      "length": round(float(np.hypot(*(b - a))), 3),
                      "plane": f"plane-{w.plane + 1}", **placed(near), "id": f"wall-{k}"})
    return items
