"""Warnings that grow as danger nears: hazards and obstacles on the user's way, step by step.

Pure logic over scene models (no speech, no UI). After every step or turn in a walk the
console hands the new scene model and the user's pose to an :class:`ApproachTracker`, which
remembers every hazard it has warned about in scene (world) coordinates, so that the same
stairs seen from a new place are the same stairs, and decides what to say:

- a hazard *on the user's way* (its region crosses the walking corridor ahead, or it is ahead,
  :func:`app.vocabulary.is_ahead`) is warned when first seen, again whenever a step has
  brought the user :data:`CLOSER_M` nearer to it within :data:`EVERY_STEP_M` (so at 2 metres,
  1 and a half, 1, 50 centimetres), and again when the user turns to face it;
- it is urgent within :data:`app.vocabulary.URGENT_ON_THE_WAY_M`, and a drop
  (:data:`app.vocabulary.DROPS`) within :data:`app.vocabulary.URGENT_WITHIN_M`;
- a drop that the next step would reach is "Stop" first: :attr:`Alert.stop`;
- a hazard the scan no longer shows (under the user, in the scanner's blind cone) is judged
  from memory, so a drop never goes quiet as it nears;
- an object, a wall or any obstacle cell of the floor map in the walking corridor within
  :data:`OBSTACLE_AHEAD_M` plus the body is warned before a bump ("Chair ahead, 50
  centimetres"), again as it nears;
- a corridor ahead whose floor the scan does not show (:func:`floor_unseen`) is reported, and
  the console refuses the step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.geometry2d import points_in_polygon
from app.vocabulary import DROPS, FAMILY, URGENT_ON_THE_WAY_M, URGENT_WITHIN_M, is_ahead

EVERY_STEP_M = 2.0
"""Within this distance a hazard on the way is warned again at every step that nears it."""
CLOSER_M = 0.2
"""A step must bring the user this much nearer before a hazard is warned again."""
STOP_MARGIN_M = 0.3
"""A drop within one step plus this margin (the analysis can be a few centimetres off) is
"Stop"."""
SAME_M = 0.6
"""A hazard of the same family this near (or inside a remembered region grown by this) to
one remembered is the same hazard."""
LOOK_M = 4.0
"""How far ahead the walking corridor is followed."""
OBSTACLE_AHEAD_M = 1.0
"""Obstacles in the corridor this far beyond the body's front are warned."""
CORRIDOR_STEP_M = 0.05
FLOOR_AHEAD_MIN = 0.3
"""The share of the floor-map cells of the corridor ahead (the next step and the body beyond)
that must be seen; less is "I cannot see the floor ahead"."""
KNOWN_CELLS = (ord("."), ord("!"), ord("#"))

ToUser = Callable[[Sequence[float]], tuple[float, float]]


@dataclass(frozen=True)
class Alert:
    """One thing to say after a step.

    Attributes:
        item: the hazard or obstacle, placed in the current user frame (``distance``,
            ``bearing_deg``, ``position``), for the phrasing.
        kind: ``hazard`` or ``obstacle``.
        urgent: say it as urgent.
        stop: a drop the next step reaches: say "Stop" first.
        remembered: the scan does not show it now; it is judged from memory.
    """

    item: dict[str, Any]
    kind: str
    urgent: bool
    stop: bool = False
    remembered: bool = False


@dataclass
class _Tracked:
    family: str
    world: tuple[float, float]
    region: np.ndarray            # (N, 2) world polygon, may be empty
    item: dict[str, Any]
    last_m: float = math.inf
    facing: bool = False
    seen_now: bool = False


def place(item: Mapping[str, Any], point: Sequence[float]) -> dict[str, Any]:
    """A copy of ``item`` at a user-frame ``point``, with its distance and bearing."""
    x, y = float(point[0]), float(point[1])
    return {**item, "position": [round(x, 3), round(y, 3)],
            "distance": round(math.hypot(x, y), 3),
            "bearing_deg": round(math.degrees(math.atan2(y, x)), 1)}


def corridor_points(width_m: float, length_m: float = LOOK_M,
                    start_m: float = 0.0) -> np.ndarray:
    """``(N, 2)`` user-frame points of the walking corridor: ``width_m`` wide each side."""
    xs = np.arange(start_m, length_m + 1e-9, CORRIDOR_STEP_M)
    ys = np.linspace(-width_m, width_m, 5)
    gx, gy = np.meshgrid(xs, ys)
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def path_distance(region: np.ndarray, position: Sequence[float] | None,
                  width_m: float) -> float | None:
    """How far ahead a hazard meets the walking corridor, metres, or None when it does not.

    Args:
        region: its user-frame polygon ``(N, 2)`` (fewer than 3 points: none).
        position: its user-frame nearest point (used when there is no region).
        width_m: half the corridor's width.
    """
    if len(region) >= 3:
        pts = corridor_points(width_m)
        inside = points_in_polygon(pts, region)
        if inside.any():
            return float(pts[inside, 0].min())
        return None
    if position is None:
        return None
    x, y = float(position[0]), float(position[1])
    return x if x >= 0 and abs(y) <= width_m else None


def floor_unseen(model: Mapping[str, Any], start_m: float, end_m: float, width_m: float,
                 remembered: Callable[[np.ndarray], np.ndarray] | None = None) -> bool:
    """Whether the floor of the corridor from ``start_m`` to ``end_m`` ahead is not seen.

    No floor at all, or no map, is unseen. Otherwise fewer than :data:`FLOOR_AHEAD_MIN` of the
    corridor's cells are seen floor, hazard or obstacle, counting cells the scan does not show
    now but ``remembered`` (user-frame points -> booleans) knows from earlier scans.
    """
    grid = model.get("grid") or {}
    if model.get("floor") is None or not grid.get("rows"):
        return True
    from app.routes.floormap import FloorMap

    fm = FloorMap.from_model(model)
    if fm is None:
        return True
    pts = corridor_points(width_m, end_m, start_m)
    known = np.isin(fm.lookup(pts), KNOWN_CELLS)
    if remembered is not None and not known.all():
        known |= remembered(pts)
    return float(known.mean()) < FLOOR_AHEAD_MIN


class ApproachTracker:
    """Remembers hazards and obstacles in world coordinates and says when to warn.

    Args:
        step_m: one step's length (a drop within it is "Stop").
        body_radius_m: the user's body radius: half the walking corridor's width.
    """

    def __init__(self, step_m: float, body_radius_m: float) -> None:
        self.step_m = step_m
        self.width_m = body_radius_m + 0.05
        self.body_m = body_radius_m
        self._hazards: list[_Tracked] = []
        self._obstacle: tuple[tuple[float, float], float] | None = None

    # -- hazards -----------------------------------------------------------------------

    def _match(self, family: str, world: tuple[float, float],
               world_region: np.ndarray) -> _Tracked | None:
        best, best_d = None, math.inf
        for t in self._hazards:
            if t.family != family:
                continue
            d = math.dist(t.world, world)
            if len(t.region) >= 3 and points_in_polygon(np.array([world]), t.region)[0]:
                d = min(d, SAME_M / 2)
            if len(world_region) >= 3 and points_in_polygon(np.array([t.world]),
                                                            world_region)[0]:
                d = min(d, SAME_M / 2)
            if d < SAME_M and d < best_d:
                best, best_d = t, d
        return best

    def seen(self, hazards: Sequence[Mapping[str, Any]],
             to_world: Callable[[Sequence[float]], tuple[float, float]]) -> None:
        """Remember hazards already said (the first scan's call-out), without warning."""
        self._update(hazards, to_world, warn=False)

    def step(self, hazards: Sequence[Mapping[str, Any]],
             to_world: Callable[[Sequence[float]], tuple[float, float]],
             to_user: ToUser) -> list[Alert]:
        """The hazard warnings after a step or a turn, most urgent first.

        Args:
            hazards: the new scan's hazards (user frame).
            to_world: user frame -> scene coordinates at the user's pose now.
            to_user: scene coordinates -> user frame now.
        """
        out = self._update(hazards, to_world, warn=True, to_user=to_user)
        # what the scan no longer shows: judged from memory (the blind cone under the user)
        for t in self._hazards:
            if t.seen_now:
                continue
            d = self._remembered_distance(t, to_user)
            turned_to = d is not None and not t.facing
            t.facing = d is not None
            nearer = d is not None and d <= EVERY_STEP_M and d <= t.last_m - CLOSER_M
            if d is None or not (turned_to or nearer):
                continue
            t.last_m = d
            out.append(self._warning(t, place(t.item, (max(d, 0.0), 0.0)), d,
                                     remembered=True))
        out.sort(key=lambda w: (not w.stop, not w.urgent, w.item.get("distance", 0.0)))
        return out

    def _remembered_distance(self, t: _Tracked, to_user: ToUser) -> float | None:
        """How far ahead the walking corridor meets where a hazard was seen, or None."""
        region = (np.array([to_user(p) for p in t.region]) if len(t.region) >= 3
                  else np.zeros((0, 2)))
        return path_distance(region, to_user(t.world), self.width_m)

    def _update(self, hazards: Sequence[Mapping[str, Any]],
                to_world: Callable[[Sequence[float]], tuple[float, float]],
                warn: bool, to_user: ToUser | None = None) -> list[Alert]:
        out: list[Alert] = []
        for t in self._hazards:
            t.seen_now = False
        for h in hazards:
            pos = h.get("position")
            if pos is None:
                continue
            region = np.asarray(h.get("region") or [], dtype=np.float64).reshape(-1, 2)
            world = to_world(pos)
            world_region = (np.array([to_world((float(p[0]), float(p[1]))) for p in region])
                            if len(region) >= 3 else np.zeros((0, 2)))
            family = FAMILY.get(str(h.get("type")), str(h.get("type")))
            found = self._match(family, world, world_region)
            new = found is None
            d = path_distance(region, pos, self.width_m)
            if found is None:
                t = _Tracked(family, world, world_region, dict(h))
                self._hazards.append(t)
            else:
                t = found
                # the scan may show only a sliver of it now: where it was seen counts too
                known = (self._remembered_distance(t, to_user) if to_user is not None
                         else None)
                if known is not None and (d is None or known < d):
                    d = known
                t.world, t.item = world, dict(h)
                if len(world_region) >= 3 and (len(t.region) < 3 or _area(world_region)
                                               >= 0.5 * _area(t.region)):
                    t.region = world_region
            t.seen_now = True
            on_way = d is not None or is_ahead(float(h.get("bearing_deg") or 0.0))
            dist = d if d is not None else float(h.get("distance") or 0.0)
            if not on_way:
                t.facing = False
                continue
            turned_to = not t.facing
            t.facing = True
            if not warn:
                t.last_m = min(t.last_m, dist)
                continue
            # nearing it is warned again only when the walk leads into it
            nearer = d is not None and dist <= EVERY_STEP_M and dist <= t.last_m - CLOSER_M
            if new or turned_to or nearer:
                t.last_m = dist
                out.append(self._warning(t, dict(h), dist))
        return out

    def _warning(self, t: _Tracked, item: dict[str, Any], dist: float,
                 remembered: bool = False) -> Alert:
        drop = item.get("type") in DROPS
        urgent = (dist <= URGENT_ON_THE_WAY_M or (drop and dist <= URGENT_WITHIN_M)
                  or item.get("severity") == "urgent")
        stop = drop and dist <= self.step_m + STOP_MARGIN_M
        return Alert(item, "hazard", urgent or stop, stop, remembered)

    # -- obstacles ---------------------------------------------------------------------

    def obstacle(self, model: Mapping[str, Any],
                 to_world: Callable[[Sequence[float]], tuple[float, float]]) -> Alert | None:
        """The nearest obstacle in the walking corridor ahead, when it is time to warn of it.

        Objects and walls are named; any other obstacle cell of the floor map is "Obstacle".
        Warned when first within reach and again each time it is :data:`CLOSER_M` nearer.
        """
        found = nearest_obstacle(model, self.body_m, self.body_m + OBSTACLE_AHEAD_M)
        if found is None:
            self._obstacle = None
            return None
        item, d = found
        world = to_world(item["position"])
        last = self._obstacle
        if last is not None and math.dist(last[0], world) < SAME_M and d > last[1] - CLOSER_M:
            return None
        self._obstacle = (world, d)
        return Alert(item, "obstacle", urgent=d <= self.step_m + self.body_m)


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))


def box_corners(item: Mapping[str, Any]) -> np.ndarray | None:
    """An object's footprint (``center``, ``size``, ``yaw``) as a ``(4, 2)`` polygon, or
    None when it has no size."""
    size, centre = item.get("size"), item.get("center")
    if not isinstance(size, list | tuple) or len(size) < 2 or centre is None:
        return None
    yaw = math.radians(float(item.get("yaw") or 0.0))
    half = np.array([float(size[0]), float(size[1])]) / 2.0
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64) * half
    rot = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
    return corners @ rot + np.array([float(centre[0]), float(centre[1])])


def nearest_obstacle(model: Mapping[str, Any], width_m: float,
                     reach_m: float) -> tuple[dict[str, Any], float] | None:
    """The nearest thing in the walking corridor within ``reach_m``, named, and how far.

    Object footprints, wall segments and the floor map's obstacle cells (``#``) are looked at;
    an unnamed obstacle cell is taken only when it is nearer than every named thing.

    Returns:
        ``(item placed at the nearest corridor point it blocks, metres)``, or None.
    """
    pts = corridor_points(width_m, reach_m, 0.1)
    best: tuple[dict[str, Any], float] | None = None

    def offer(item: dict[str, Any], blocked: np.ndarray) -> None:
        nonlocal best
        if not blocked.any():
            return
        k = int(np.argmin(np.where(blocked, pts[:, 0], np.inf)))
        d = float(pts[k, 0])
        if best is None or d < best[1]:
            best = (place(item, (d, float(pts[k, 1]))), d)

    for obj in model.get("objects") or ():
        poly = box_corners(obj)
        if poly is not None:
            offer({**obj, "kind": "object"}, points_in_polygon(pts, poly))
    for wall in model.get("walls") or ():
        a, b = np.asarray(wall["start"], float), np.asarray(wall["end"], float)
        ab = b - a
        t = np.clip(((pts - a) @ ab) / max(float(ab @ ab), 1e-9), 0.0, 1.0)
        gap = np.linalg.norm(pts - (a + t[:, None] * ab), axis=1)
        offer({**wall, "kind": "wall"}, gap <= 0.06)
    from app.routes.floormap import OBSTACLE, FloorMap

    fm = FloorMap.from_model(model)
    if fm is not None:
        blocked = fm.lookup(pts) == OBSTACLE
        if blocked.any():
            k = int(np.argmin(np.where(blocked, pts[:, 0], np.inf)))
            d = float(pts[k, 0])
            if best is None or d < best[1] - 0.15:
                best = (place({"kind": "obstacle"}, (d, float(pts[k, 1]))), d)
    return best


__all__ = [
    "Alert",
    "ApproachTracker",
    "floor_unseen",
    "nearest_obstacle",
    "path_distance",
    "place",
]
