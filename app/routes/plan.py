"""Routes on the floor map from the user to a browsed item.

Pure logic (numpy and heapq; no speech, UI or hardware). The planner:

1. classifies the map's cells: seen floor, sampling gaps in seen floor (taken as floor), the
   start area around the user (the blind cone under the scanner is unknown ``?``, but the user
   stands there), unknown, hazard ``!`` and obstacle ``#``;
2. takes unknown cells within :data:`SHADOW_M` of an obstacle as part of it (the scan sees
   only a thing's near face), and the cells inside every hazard's ``region`` as hazard;
   blocks every cell whose centre is nearer than ``clearance_m`` plus half a cell to an
   obstacle cell's centre (so the body keeps ``clearance_m`` from the obstacle cell's edge);
   within the start area such cells are only expensive, so the user can step out of a tight
   spot;
3. runs 8-connected A* (diagonal cost sqrt 2) with each step's length multiplied by the cost
   of the cell entered: 1 on floor, ``unknown_penalty`` on unknown and ``hazard_penalty`` on
   hazard cells, 2 within the clearance of a hazard cell; the goal is any reachable floor cell
   within ``arrive_m`` of the item ("arrive near": a door in a wall or a chair cannot be stood
   on);
4. pulls the string: the cell path becomes straight legs between corners, each leg checked
   against the obstacles' centres with the exact segment distance and never crossing a worse
   kind of cell than the cell path it replaces;
5. when nothing is found, tries again with half the clearance and marks the route ``narrow``.

A route that still crosses unknown or hazard cells says so (``through_unknown``,
``through_hazard``, per leg too), and the guidance warns about it.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.analysis.geometry2d import points_in_polygon
from app.config import RoutesConfig
from app.routes.floormap import (
    HAZARD,
    OBSTACLE,
    UNKNOWN,
    FloorMap,
    behind,
    distance_to,
    sampling_gaps,
)

FREE, NEAR_HAZARD, RANK_UNKNOWN, RANK_HAZARD = 0, 1, 2, 3
"""Cell ranks, from best to worst: a leg never crosses a worse rank than its cell path."""
NEAR_HAZARD_COST = 2.0
"""Cost factor of floor within the clearance of a hazard cell."""
START_BLOCKED_COST = 4.0
"""Cost factor of a too-close cell inside the start area (the user may stand near a wall)."""
NARROW_FACTOR = 0.85
"""The clearance of the second attempt, as a fraction of ``clearance_m``: still about a
body's half width (a route that keeps less walks the user into what it passes)."""
INFLATE_M = 0.2
"""Floor within this much beyond the clearance costs :data:`INFLATE_COST` times more: where
there is room, routes keep a wider berth (the map can be a cell off)."""
INFLATE_COST = 2.0
SHADOW_M = 0.2
"""Unknown cells this near an obstacle cell and behind it, seen from the scanner, count as
obstacle (its unseen depth)."""
EXTEND_FACTORS = (1.5, 2.0)
"""When no floor within ``arrive_m`` of the item can be reached, floor this many times farther
out is tried."""
GOAL_REACH_FACTOR = 2.0
"""The widest radius, in ``arrive_m``, for a goal cell that is not floor."""
SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class Leg:
    """One straight leg of a route, in the user frame of the scan it was planned on.

    Attributes:
        start: ``(x, y)`` where it starts.
        end: ``(x, y)`` where it ends.
        length_m: its length.
        heading_deg: its direction, degrees counter-clockwise from the scan's ahead (+x).
        through_unknown: it crosses unknown (unseen) floor.
        through_hazard: it crosses a hazard cell.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    length_m: float
    heading_deg: float
    through_unknown: bool = False
    through_hazard: bool = False


@dataclass(frozen=True)
class Route:
    """A planned route: straight legs from the user to near the item.

    Attributes:
        target: ``(x, y)`` of the item's point (door centre, object centre, wall's nearest
            point, hazard position).
        legs: the legs, in walking order (at least one).
        arrive_m: guidance says "arrived" within this distance of ``target``.
        clearance_m: the clearance the route keeps from obstacle cells.
        through_unknown: some leg crosses unknown floor (no better way was found).
        through_hazard: some leg crosses a hazard cell (no other way was found).
        narrow: the full clearance found no way; this route keeps only ``clearance_m``.
        item: the scene-model item routed to, if any (for the guidance's last words).
    """

    target: tuple[float, float]
    legs: tuple[Leg, ...]
    arrive_m: float
    clearance_m: float
    through_unknown: bool = False
    through_hazard: bool = False
    narrow: bool = False
    item: Mapping[str, Any] | None = field(default=None, compare=False)

    @property
    def waypoints(self) -> tuple[tuple[float, float], ...]:
        """The start and the end of every leg: ``len(legs) + 1`` points."""
        return (self.legs[0].start, *(leg.end for leg in self.legs))

    @property
    def end(self) -> tuple[float, float]:
        """Where the route ends (near the target)."""
        return self.legs[-1].end

    @property
    def length_m(self) -> float:
        """Walking length, metres."""
        return float(sum(leg.length_m for leg in self.legs))


# -- targets ------------------------------------------------------------------------------


def nearest_on_segment(p: Sequence[float], a: Sequence[float],
                       b: Sequence[float]) -> tuple[float, float]:
    """The point of segment ``a``-``b`` nearest to ``p``."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0 if den == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / den))
    return (ax + t * dx, ay + t * dy)


def item_extent(item: Mapping[str, Any]) -> float:
    """Half the smaller floor size of an object (``size`` [length, width, height]), else 0: the
    route arrives within ``arrive_m`` of the object's side, not of its centre."""
    size = item.get("size")
    if "class" in item and isinstance(size, list | tuple) and len(size) >= 2:
        return max(0.0, min(float(size[0]), float(size[1])) / 2.0)
    return 0.0


def target_point(item: Mapping[str, Any],
                 origin: Sequence[float] = (0.0, 0.0)) -> tuple[float, float] | None:
    """The floor point a route to an item heads for.

    A door's, window's or object's ``center``, a hazard's ``position``, a wall's point nearest
    to ``origin``.

    Args:
        item: a scene-model item.
        origin: where the user is (for a wall), user frame.

    Returns:
        ``(x, y)``, or None when the item has no position.
    """
    if "start" in item and "end" in item:
        return nearest_on_segment(origin, item["start"], item["end"])
    point = item.get("position") or item.get("center")
    if point is None:
        return None
    return (float(point[0]), float(point[1]))


# -- the planner --------------------------------------------------------------------------


@dataclass
class _Layers:
    """Per-cell planning layers of one map at one clearance."""

    rank: np.ndarray       # FREE .. RANK_HAZARD, per cell
    cost: np.ndarray       # step-length factor; inf: impassable
    near: np.ndarray       # obstacle cell centres (N, 2) for the exact leg check
    need_m: float          # the distance a leg keeps from obstacle centres


class Planner:
    """Plans routes on one floor map (the layers are built once per clearance).

    Args:
        floor_map: the scan's floor map.
        cfg: the ``routes`` configuration.
        start: the user's position, user frame (the scan's origin by default).
    """

    def __init__(self, floor_map: FloorMap, cfg: RoutesConfig,
                 start: tuple[float, float] = (0.0, 0.0),
                 hazard_regions: Sequence[Sequence[Sequence[float]]] = ()) -> None:
        self.cfg = cfg
        self.start = (float(start[0]), float(start[1]))
        gx, gy = floor_map.centres()
        self._from_start = np.hypot(gx - self.start[0], gy - self.start[1])
        self._gx, self._gy = gx, gy
        cells = floor_map.cells.copy()
        # A hazard's whole region is hazard (its own map cells are speckled with unknown
        # ones), except under the user's feet.
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        for poly in hazard_regions:
            if len(poly) < 3:
                continue
            inside = points_in_polygon(centres, np.asarray(poly, dtype=np.float64)).reshape(
                cells.shape)
            cells[inside & (cells != OBSTACLE) & (self._from_start > cfg.start_radius_m)] = HAZARD
        self.map = FloorMap(cells, floor_map.resolution, floor_map.origin)
        res = floor_map.resolution
        # What the scan saw of a thing is its near face; the unseen cells just behind it are
        # taken as part of it (a person or a chair is deeper than one cell).
        obstacle = cells == OBSTACLE
        shadow = (cells == UNKNOWN) & behind(obstacle, gx, gy, res, SHADOW_M)
        self._obstacle = obstacle | shadow
        self._gaps = sampling_gaps(cells) & ~shadow
        self._obstacle_dist = distance_to(self._obstacle, res, cfg.clearance_m + res + INFLATE_M)
        self._hazard_dist = distance_to(cells == HAZARD, res, cfg.clearance_m + res)
        self._layers: dict[float, _Layers] = {}

    @classmethod
    def from_model(cls, model: Mapping[str, Any], cfg: RoutesConfig) -> Planner | None:
        """A planner for a scene model's map (and its hazards' regions), or None when the
        model has no map."""
        floor_map = FloorMap.from_model(model)
        if floor_map is None:
            return None
        regions = [h.get("region") or [] for h in model.get("hazards") or ()]
        return cls(floor_map, cfg, hazard_regions=regions)

    # -- layers ---------------------------------------------------------------------------

    def layers(self, clearance_m: float) -> _Layers:
        """Ranks and costs of every cell when keeping ``clearance_m`` (cached)."""
        if clearance_m in self._layers:
            return self._layers[clearance_m]
        cfg, cells, res = self.cfg, self.map.cells, self.map.resolution
        start_area = self._from_start <= cfg.start_radius_m
        need = clearance_m + res / 2.0
        too_close = self._obstacle_dist < need
        rank = np.full(cells.shape, FREE, dtype=np.int8)
        unknown = (cells == UNKNOWN) & ~self._gaps & ~start_area
        near_hazard = (self._hazard_dist < need) & (cells != HAZARD)
        rank[near_hazard] = NEAR_HAZARD
        rank[unknown] = RANK_UNKNOWN
        rank[cells == HAZARD] = RANK_HAZARD
        cost = np.ones(cells.shape, dtype=np.float64)
        cost[near_hazard] = NEAR_HAZARD_COST
        # unseen is unknown, never floor: the start area's unknown cells cost as much, but the
        # route is not said to cross unmapped floor for them (every way out crosses them)
        cost[(cells == UNKNOWN) & ~self._gaps] = cfg.unknown_penalty
        cost[cells == HAZARD] = cfg.hazard_penalty
        cost[self._gaps & (cells == UNKNOWN)] *= 1.05
        cost[self._obstacle_dist < need + INFLATE_M] *= INFLATE_COST
        # only the user's own spot may be too close (so they can step out of a tight spot):
        # farther, even inside the start area, a too-close cell is impassable
        own_spot = self._from_start <= self.own_radius(clearance_m)
        cost[too_close & own_spot] *= START_BLOCKED_COST
        cost[too_close & ~own_spot] = np.inf
        cost[self._obstacle] = np.inf
        rows, cols = np.nonzero(self._obstacle)
        points = np.stack([self.map.origin[0] + (cols + 0.5) * res,
                           self.map.origin[1] + (rows + 0.5) * res], axis=1)
        layers = _Layers(rank, cost, points, need)
        self._layers[clearance_m] = layers
        return layers

    def own_radius(self, clearance_m: float) -> float:
        """The user's own spot around the start: cells this near may be nearer an obstacle
        than the clearance (the user stands there and steps out of it); farther, even in the
        start area, the clearance holds: twice the clearance, at most ``start_radius_m``."""
        return min(self.cfg.start_radius_m, 2.0 * clearance_m)

    def blocked(self, points: Sequence[Sequence[float]],
                margin_m: float | None = None) -> tuple[float, float] | None:
        """The first point of the polyline ``points`` (user frame) that passes nearer than
        ``margin_m`` (default: the narrow clearance) to an obstacle cell, or None; the user's
        own spot (twice the clearance around the start) is not looked at.

        The console asks it of the rest of a route after each step: an obstacle on the way
        (or a place the user bumped into) means planning again.
        """
        margin = self.cfg.clearance_m * NARROW_FACTOR if margin_m is None else margin_m
        res = self.map.resolution
        # the user's own spot is where they stand: what is that near was passed already
        own = self.own_radius(self.cfg.clearance_m)
        for a, b in itertools.pairwise(points):
            pts = _segment_points(a, b, res / 2.0)
            row, col = self.map.cell_of(pts)
            ok = self.map.inside(row, col)
            near = np.zeros(len(pts), dtype=bool)
            near[ok] = self._obstacle_dist[row[ok], col[ok]] < margin + res / 2.0
            near &= np.hypot(pts[:, 0] - self.start[0], pts[:, 1] - self.start[1]) > own
            if near.any():
                k = int(np.argmax(near))
                return (float(pts[k, 0]), float(pts[k, 1]))
        return None

    # -- planning -------------------------------------------------------------------------

    def plan(self, target: tuple[float, float], item: Mapping[str, Any] | None = None,
             arrive_m: float | None = None) -> Route | None:
        """The route to ``target``, or None when no way exists on the map.

        Attempts, in order, until one is clean (no unknown or hazard cell on the way): full
        clearance to floor within the arrive radius; half clearance (``narrow``); full then
        half clearance to floor farther out (1.5 and 2 times the radius); then any passable
        cell near the item. When none is clean, the one crossing the fewest hazard cells,
        then the fewest unknown cells, then the cheapest, is taken and says so.

        Args:
            target: ``(x, y)`` of the item's point, user frame.
            item: the item, kept on the route for the guidance's last words.
            arrive_m: the arrive radius around ``target`` (default ``arrive_m``).

        Returns:
            The :class:`Route`, or None.
        """
        target = (float(target[0]), float(target[1]))
        arrive = self.cfg.arrive_m if arrive_m is None else float(arrive_m)
        full = self.cfg.clearance_m
        tight = full * NARROW_FACTOR
        attempts = [(full, arrive, True), (tight, arrive, True)]
        attempts += [(c, arrive * f, True) for f in EXTEND_FACTORS for c in (full, tight)]
        attempts += [(c, arrive * f, False) for f in (1.0, GOAL_REACH_FACTOR)
                     for c in (full, tight)]
        best: tuple[tuple[int, int, float], float, list[int]] | None = None
        for clearance, radius, floor_only in attempts:
            layers = self.layers(clearance)
            found = self._search(layers, target, radius, floor_only)
            if found is None:
                continue
            path, cost = found
            ranks = layers.rank.ravel()[path]
            key = (int((ranks == RANK_HAZARD).sum()), int((ranks == RANK_UNKNOWN).sum()), cost)
            if key[:2] == (0, 0):
                return self._route(layers, path, target, arrive, clearance, item)
            if best is None or key < best[0]:
                best = (key, clearance, path)
        if best is None:
            return None
        _, clearance, path = best
        return self._route(self.layers(clearance), path, target, arrive, clearance, item)

    def _route(self, layers: _Layers, path: list[int], target: tuple[float, float],
               arrive: float, clearance: float, item: Mapping[str, Any] | None) -> Route:
        legs = self._legs(layers, path)
        return Route(target=target, legs=legs, arrive_m=arrive, clearance_m=clearance,
                     through_unknown=any(leg.through_unknown for leg in legs),
                     through_hazard=any(leg.through_hazard for leg in legs),
                     narrow=clearance < self.cfg.clearance_m, item=item)

    def plan_to_item(self, item: Mapping[str, Any]) -> Route | None:
        """The route to a scene-model item (see :func:`target_point`), or None.

        The arrive radius grows by the object's half size (:func:`item_extent`).
        """
        target = target_point(item, self.start)
        if target is None:
            return None
        return self.plan(target, item, self.cfg.arrive_m + item_extent(item))

    def _search(self, layers: _Layers, target: tuple[float, float], radius: float,
                floor_only: bool) -> tuple[list[int], float] | None:
        """A* to the passable cells within ``radius`` of ``target`` (only floor, not unknown
        or hazard cells, with ``floor_only``): the cell path and its cost, or None."""
        rows, cols = self.map.shape
        srow, scol = self.map.cell_of(self.start)
        if not (0 <= srow < rows and 0 <= scol < cols):
            return None
        d = np.hypot(self._gx - target[0], self._gy - target[1])
        goal = np.isfinite(layers.cost) & (d <= radius)
        if floor_only:
            goal &= layers.rank <= NEAR_HAZARD
        if not goal.any():
            return None
        start = int(srow) * cols + int(scol)
        cost = layers.cost.ravel().tolist()
        if not math.isfinite(cost[start]):
            cost[start] = START_BLOCKED_COST
        return _astar(start, goal.ravel().tolist(), cost, rows, cols, self.map.resolution,
                      self._gx.ravel().tolist(), self._gy.ravel().tolist(), target, radius)

    # -- string pulling -------------------------------------------------------------------

    def _segment_rank(self, layers: _Layers, a: tuple[float, float],
                      b: tuple[float, float]) -> tuple[int, bool]:
        """The worst rank of the cells a segment crosses, and whether it keeps clear."""
        pts = _segment_points(a, b, self.map.resolution / 4.0)
        row, col = self.map.cell_of(pts)
        ok = self.map.inside(row, col)
        if not ok.all():
            return RANK_HAZARD + 1, False
        ranks = layers.rank[row, col]
        finite = np.isfinite(layers.cost[row, col])
        # only the user's own spot may be too close, and no leg crosses an obstacle cell
        own = self.own_radius(layers.need_m - self.map.resolution / 2.0)
        own_spot = (self._from_start[row, col] <= own) & ~self._obstacle[row, col]
        if not (finite | own_spot).all():
            return int(ranks.max()), False
        clear = _segment_clear(layers.near, a, b, layers.need_m, self.start, own)
        return int(ranks.max()), clear

    def _legs(self, layers: _Layers, path: list[int]) -> tuple[Leg, ...]:
        cols = self.map.shape[1]
        pts = [self.start] + [self.map.centre_of(i // cols, i % cols) for i in path[1:]]
        if len(pts) == 1:
            pts.append(self.map.centre_of(path[0] // cols, path[0] % cols))
        rank_flat = layers.rank.ravel()
        ranks = [int(rank_flat[i]) for i in path]
        if len(ranks) < len(pts):
            ranks.append(ranks[-1])
        corners = [0]
        i = 0
        while i < len(pts) - 1:
            best = i + 1
            worst = max(ranks[i], ranks[i + 1])
            for j in range(i + 2, len(pts)):
                worst = max(worst, ranks[j])
                seg_rank, clear = self._segment_rank(layers, pts[i], pts[j])
                if clear and seg_rank <= worst:
                    best = j
                elif j - best > 4:
                    break
            corners.append(best)
            i = best
        legs = []
        for a, b in itertools.pairwise(corners):
            p, q = pts[a], pts[b]
            seg_ranks = ranks[a:b + 1]
            length = math.hypot(q[0] - p[0], q[1] - p[1])
            heading = math.degrees(math.atan2(q[1] - p[1], q[0] - p[0]))
            legs.append(Leg(start=(float(p[0]), float(p[1])), end=(float(q[0]), float(q[1])),
                            length_m=length, heading_deg=heading,
                            through_unknown=RANK_UNKNOWN in seg_ranks,
                            through_hazard=RANK_HAZARD in seg_ranks))
        return tuple(legs)


def _segment_points(a: Sequence[float], b: Sequence[float], spacing: float) -> np.ndarray:
    """``(N, 2)`` points from ``a`` to ``b``, both ends included, at most ``spacing`` apart."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    n = max(2, int(math.ceil(length / spacing)) + 1)
    t = np.linspace(0.0, 1.0, n)
    return np.stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])], axis=1)


def _segment_clear(obstacles: np.ndarray, a: tuple[float, float], b: tuple[float, float],
                   need: float, start: tuple[float, float], start_radius: float) -> bool:
    """Whether every point of segment a-b farther than ``start_radius`` from ``start`` (the
    user's own spot) is at least ``need`` from every obstacle centre (exact point-segment
    distances, numpy)."""
    if len(obstacles) == 0:
        return True
    lo = np.minimum(a, b) - need
    hi = np.maximum(a, b) + need
    sel = obstacles[(obstacles[:, 0] >= lo[0]) & (obstacles[:, 0] <= hi[0])
                    & (obstacles[:, 1] >= lo[1]) & (obstacles[:, 1] <= hi[1])]
    if len(sel) == 0:
        return True
    pa = np.asarray(a, dtype=np.float64)
    d = np.asarray(b, dtype=np.float64) - pa
    den = float(d @ d)
    t = np.zeros(len(sel)) if den == 0 else np.clip((sel - pa) @ d / den, 0.0, 1.0)
    nearest = pa + t[:, None] * d
    dist = np.hypot(*(sel - nearest).T)
    bad = dist < need - 1e-9
    if not bad.any():
        return True
    # Closeness inside the user's own spot is allowed: the user already stands there.
    in_start = np.hypot(nearest[bad, 0] - start[0], nearest[bad, 1] - start[1]) <= start_radius
    return bool(in_start.all())


def _astar(start: int, goal: list[bool], cost: list[float], rows: int, cols: int, res: float,
           gx: list[float], gy: list[float], target: tuple[float, float],
           arrive: float) -> tuple[list[int], float] | None:
    """8-connected A* from ``start`` to any ``goal`` cell; steps cost length times the cost of
    the cell entered. The heuristic (distance to the arrive circle) is consistent since every
    cost factor is at least 1. Returns the cell path and its cost, or None."""
    tx, ty = target
    steps = [(-1, -1, SQRT2), (-1, 0, 1.0), (-1, 1, SQRT2), (0, -1, 1.0), (0, 1, 1.0),
             (1, -1, SQRT2), (1, 0, 1.0), (1, 1, SQRT2)]
    best = {start: 0.0}
    parent: dict[int, int] = {}
    done = set()

    def h(i: int) -> float:
        return max(0.0, math.hypot(gx[i] - tx, gy[i] - ty) - arrive)

    heap = [(h(start), 0.0, start)]
    while heap:
        _, g, i = heapq.heappop(heap)
        if i in done:
            continue
        if goal[i]:
            path = [i]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            return path[::-1], g
        done.add(i)
        r, c = divmod(i, cols)
        for dr, dc, length in steps:
            rr, cc = r + dr, c + dc
            if rr < 0 or rr >= rows or cc < 0 or cc >= cols:
                continue
            j = rr * cols + cc
            f = cost[j]
            if f == math.inf or j in done:
                continue
            if dr and dc and (cost[r * cols + cc] == math.inf or cost[rr * cols + c]
                              == math.inf):
                continue  # no corner cutting past an obstacle
            ng = g + length * res * f
            if ng < best.get(j, math.inf):
                best[j] = ng
                parent[j] = i
                heapq.heappush(heap, (ng + h(j), ng, j))
    return None


def plan_route(model: Mapping[str, Any], item: Mapping[str, Any] | tuple[float, float],
               cfg: RoutesConfig) -> Route | None:
    """Plan a route from the user (the scan's origin) to an item or a point.

    Args:
        model: the scene model (its ``grid``).
        item: a scene-model item (door, object, wall, hazard, window) or an ``(x, y)`` point.
        cfg: the ``routes`` configuration.

    Returns:
        The :class:`Route`, or None when the model has no map, the item no position, or no
        way exists.
    """
    planner = Planner.from_model(model, cfg)
    if planner is None:
        return None
    if isinstance(item, Mapping):
        return planner.plan_to_item(item)
    return planner.plan((float(item[0]), float(item[1])))


__all__ = ["Leg", "Planner", "Route", "item_extent", "plan_route", "target_point"]
