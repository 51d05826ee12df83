"""Guidance (``g`` / ``G``): a route to the current item, followed step by step, that recovers.

The route is planned on the scan's floor map with what earlier scans saw filled into the
cells the scan does not show now (the blind cone under the scanner) and with every place the
user bumped into marked as an obstacle. After each step the remaining route is checked on the
new scan's map: when the user bumped, or an obstacle now lies on it, guidance says so and
plans again from here ("Blocked by a chair; turn to 9 o'clock, walk 1 metre ..."); otherwise the
same route is kept (no zig-zag from re-planning on every noisy scan).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.analysis.geometry2d import points_in_polygon
from app.console import browse
from app.console.actions import action
from app.console.approach import box_corners, nearest_obstacle
from app.console.core import SessionCore
from app.console.walk import StepResult

BUMP_MARK_M = 0.25
"""Cells this near a place the user bumped into are obstacles for the planner."""
FREE_UNDER_USER_M = 0.15
"""An object's footprint is not marked this near the user: they stand there."""
GIVE_UP_BUMPS = 3
"""After this many bumps or refused steps with no step taken between them (turning on the
spot is no way forward), guidance says there is no route and stops."""
STILL_M = 0.05
"""The user is still where the route was planned when this near it."""
BLOCK_LOOK_M = 2.0
"""After a step, the rest of the route is checked for obstacles this far along it: what
stands farther is seen again, nearer and surer, as the user walks on."""
BODY_HAZARDS = ("overhang", "stairs_up")
"""Hazards the walking body meets like a thing: an overhang at its height, a flight of stairs
up (the simulated walk does not climb: its rays meet the risers)."""
SAME_WAY_DEG = 15.0
"""A route planned again round an obstacle seen near the way, whose first leg turns less than
this from the way being walked, is said as the next instruction, without "Blocked"."""


@dataclass
class Guidance:
    """A route being followed: planned on one scan whose user frame starts at ``origin`` with
    ``heading`` (scene coordinates), the leg reached, and the haptic channel when there is one.
    """

    route: Any
    origin: tuple[float, float]
    heading: float
    planner: Any
    item: dict[str, Any]
    target_world: tuple[float, float]
    leg: int = 0
    haptics: Any = None
    field: Any = None
    last: Any = None
    replans: int = 0
    bumps: int = 0


@dataclass
class Guide:
    """The session's guidance state (one at a time) and its memory of bumps."""

    s: SessionCore
    current: Guidance | None = None
    bumps: list[tuple[float, float]] = field(default_factory=list)
    turn_checked: tuple[float, float] | None = None
    """The spot where a turn's scan was last checked for obstacles on the route."""

    # -- frames ------------------------------------------------------------------------

    def user_pose(self) -> tuple[float, float, float]:
        """Where the user is now in the frame of the scan the route was planned on."""
        g = self.current
        walker = self.s.surveyor.walker
        if g is None or walker is None:
            return 0.0, 0.0, 0.0
        dx, dy = walker.position[0] - g.origin[0], walker.position[1] - g.origin[1]
        h = math.radians(g.heading)
        x = dx * math.cos(h) + dy * math.sin(h)
        y = -dx * math.sin(h) + dy * math.cos(h)
        return x, y, walker.heading - g.heading

    def _route_to_world(self, p: tuple[float, float]) -> tuple[float, float]:
        g = self.current
        assert g is not None
        h = math.radians(g.heading)
        return (g.origin[0] + p[0] * math.cos(h) - p[1] * math.sin(h),
                g.origin[1] + p[0] * math.sin(h) + p[1] * math.cos(h))

    # -- the map the planner gets ------------------------------------------------------

    def fused_model(self) -> dict[str, Any]:
        """The model with its unknown map cells filled from earlier scans and the bumps
        marked as obstacles."""
        from app.routes.floormap import OBSTACLE, UNKNOWN, FloorMap

        s = self.s
        assert s.model is not None
        fm = FloorMap.from_model(s.model)
        if fm is None or s.surveyor.walker is None:
            return s.model
        cells = fm.cells.copy()
        gx, gy = fm.centres()
        pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
        unknown = cells.ravel() == UNKNOWN
        if unknown.any() and s.memory:
            flat = cells.ravel()
            flat[unknown] = s.remembered_codes(pts[unknown])
            cells = flat.reshape(cells.shape)
        where_user = np.hypot(gx, gy) <= FREE_UNDER_USER_M  # the user stands there: free
        for bump in self.bumps:
            bx, by = s.to_user(bump)
            cells[(np.hypot(gx - bx, gy - by) <= BUMP_MARK_M) & ~where_user] = OBSTACLE
        # what the body walks into at its height: objects' footprints (a table top over
        # floor the map shows free) and overhangs
        for poly in footprints(s.model):
            cells[points_in_polygon(pts, poly).reshape(cells.shape) & ~where_user] = OBSTACLE
        rows = [bytes(r).decode("ascii") for r in cells]
        return {**s.model, "grid": {**s.model["grid"], "rows": rows}}

    def planner(self) -> Any:
        """A planner on the fused map of the current scan, or None without a map."""
        from app.routes import Planner

        return Planner.from_model(self.fused_model(), self.s.config.routes)

    # -- starting and stopping ---------------------------------------------------------

    def start(self) -> None:
        """``g``: plan a route to the current item and say it; steps then update it."""
        from app.routes import Pose, describe_route, next_instruction

        s = self.s
        if s.no_scan():
            return
        if s.current is None:
            s.say(s.msg("console.guide_choose", keyname=s.key_for("next_door")))
            return
        self.close()
        planner = self.planner()
        route = planner.plan_to_item(s.current) if planner is not None else None
        lines = describe_route(route, s.phraser)
        s.say(s.phraser.join(lines), "info")
        if route is None:
            return
        point = browse.point_of(s.current)
        self.current = self._follow(route, planner, s.current, s.to_world(point or route.target))
        self.current.last = next_instruction(route, Pose(0.0, 0.0, 0.0), s.phraser)
        s.emit("guidance", item=s.current.get("id"), text=s.phraser.join(lines),
               length_m=round(route.length_m, 2))
        self.haptic_cue()

    def _follow(self, route: Any, planner: Any, item: dict[str, Any],
                target_world: tuple[float, float]) -> Guidance:
        walker = self.s.surveyor.walker
        origin = walker.position if walker is not None else (0.0, 0.0)
        heading = walker.heading if walker is not None else 0.0
        return Guidance(route=route, origin=origin, heading=heading, planner=planner,
                        item=item, target_world=target_world)

    def close(self) -> None:
        """End the guidance (no words)."""
        g, self.current = self.current, None
        if g is not None and g.haptics is not None:
            g.haptics.close()

    def stop(self) -> None:
        """``G``: stop guiding."""
        s = self.s
        if self.current is None:
            s.say(s.msg("console.guide_none"))
            return
        self.close()
        s.say(s.msg("console.guide_stopped"), "info")

    # -- after each step ---------------------------------------------------------------

    def after_step(self, results: list[StepResult]) -> None:
        """Update the guidance after a step or turn: keep, re-plan or arrive."""
        from app.routes import Pose, next_instruction

        s = self.s
        # a refused step (the floor ahead unseen) is planned round as if bumped into
        bumped = [r for r in results if r.kind in ("bump", "fall", "refused")]
        for r in bumped:
            h = math.radians(r.heading)
            reach = (r.distance if r.distance is not None else 0.0) + 0.05
            if r.kind in ("fall", "refused"):
                reach = s.config.console.step_m
            self.bumps.append((r.position[0] + reach * math.cos(h),
                               r.position[1] + reach * math.sin(h)))
        g = self.current
        if g is None:
            return
        # a turn is no way forward: only a step taken ends a run of bumps and refusals
        moved = any(r.kind == "moved" for r in results)
        g.bumps = 0 if moved else g.bumps + len(bumped)
        if g.bumps >= GIVE_UP_BUMPS:
            text = self._lead([self._why(bumped[0].what)], [s.msg("route.no_route")])
            self.close()
            s.say(text, "warning")
            s.emit("guidance", text=text, arrived=False, replanned=False)
            return
        x, y, heading = self.user_pose()
        ins = next_instruction(g.route, Pose(x, y, heading), s.phraser, from_leg=g.leg)
        if not ins.arrived:
            walker = s.surveyor.walker
            # a route planned where the user still stands is kept through a turn: the scan
            # after a turn on the spot shows the same place from another heading, no news;
            # but the first turn on a spot may face what the route's scan could not see
            # (behind the user): that scan is checked, once a spot (no zig-zag)
            planned_here = (walker is not None and math.dist(g.origin, walker.position)
                            < STILL_M)
            first_turn_here = (planned_here and walker is not None and (
                self.turn_checked is None
                or math.dist(self.turn_checked, walker.position) >= STILL_M))
            if first_turn_here and walker is not None:
                self.turn_checked = walker.position
            blocked = (bumped[0].what if bumped else
                       None if planned_here and not first_turn_here else self._blocked(g, ins))
            if blocked is None and not bumped:
                blocked = self._in_the_way(ins)
            if (blocked is not None or ins.off_route) and self._replan(
                    blocked, None if bumped else ins.turn_deg,
                    keep=not bumped and not ins.off_route):
                return
        g.leg, g.last = ins.leg, ins
        s.say(ins.text, "info")
        s.emit("guidance", text=ins.text, arrived=ins.arrived)
        if ins.arrived:
            self.close()
        else:
            self.haptic_cue(ins.waypoint)

    def _blocked(self, g: Guidance, ins: Any) -> str | None:
        """What blocks the rest of the route on the new scan's map, or None."""
        s = self.s
        planner = self.planner()
        if planner is None:
            return None
        here = (0.0, 0.0)
        points = [here] + [s.to_user(self._route_to_world(p))
                           for p in g.route.waypoints[ins.leg + 1:]]
        hit = planner.blocked(head_of(points, BLOCK_LOOK_M))
        if hit is None:
            return None
        return self._name_at(hit)

    def _in_the_way(self, ins: Any) -> str | None:
        """What stands in the walking corridor within the next step the instruction asks
        for (straight on: a turn it asks for first faces elsewhere), or None. The planner
        looks past the user's own spot (what is that near was passed already); after a turn
        the thing faced there is in the way (a person behind the user when the route was
        planned)."""
        from app.routes.guidance import TURN_MIN_DEG

        s = self.s
        if s.model is None or ins.arrived or abs(ins.turn_deg) >= TURN_MIN_DEG:
            return None
        c = s.config.console
        found = nearest_obstacle(s.model, c.body_radius_m,
                                 c.body_radius_m + min(c.step_m, ins.distance_m))
        if found is None or found[1] < c.body_radius_m:
            return None          # what the body overlaps already it stands at (a table edge)
        item = found[0]
        if item.get("kind") == "object":
            return str(item.get("class") or "unknown")
        return "wall" if item.get("kind") == "wall" else "unknown"

    def _name_at(self, point: tuple[float, float]) -> str:
        """The word for what stands at a user-frame point: the nearest object or wall."""
        s = self.s
        best, best_d = None, 0.8
        for kind in ("object", "wall"):
            for item in browse.items_of(s.model, kind):
                p = browse.point_of(item)
                if p is not None and math.dist(p, point) < best_d:
                    best, best_d = item, math.dist(p, point)
        if best is None:
            return "unknown"
        return str(best.get("class", "wall")) if best.get("kind") == "object" else "wall"

    def _why(self, what: str) -> str:
        """ "Blocked by a chair", or for a refused step "I cannot see the floor ahead"."""
        s = self.s
        if what == "floor":
            return s.msg("walking.floor_unseen")
        try:
            thing = s.msg(f"walking.a_part.{what}")
        except KeyError:
            thing = s.msg("walking.a_part.unknown")
        return s.msg("walking.blocked_by", what=thing)

    def _lead(self, why: list[str], rest: list[str]) -> str:
        """ "Blocked by a chair; turn to 9 o'clock, walk 1 metre ...": why (none, or one
        reason), then the way."""
        s = self.s
        then = s.phraser.join(rest)
        if not why or not then:
            return s.phraser.join([*why, then])
        return s.msg("walking.blocked_then", blocked=why[0], then=then[:1].lower() + then[1:])

    def _replan(self, what: str | None, way_deg: float | None = None,
                keep: bool = False) -> bool:
        """Plan again from here to the same item; say why and the new way.

        Args:
            what: what blocked the way (a bump's part, ``floor`` for a refused step, an
                obstacle seen near the way), or None when the user left the route.
            way_deg: for an obstacle seen near the way, the turn the old instruction asked
                for: a new way that turns less than :data:`SAME_WAY_DEG` from it is said
                without "Blocked" (the way moved a little, nothing stands across it).
            keep: when no way is found, keep the route being followed (an obstacle seen
                near the way, not met: the next steps look again, nearer).

        Returns:
            True when the new way (or that there is none) was said; False when ``keep``
            and no way was found.
        """
        from app.routes import Pose, describe_route, next_instruction

        s = self.s
        g = self.current
        assert g is not None
        planner = self.planner()
        target = s.to_user(g.target_world)
        from app.routes import item_extent

        arrive = s.config.routes.arrive_m + item_extent(g.item)
        route = planner.plan(target, g.item, arrive) if planner is not None else None
        lead = [self._why(what)] if what else []
        if route is None and keep:
            return False
        if route is None:
            text = self._lead(lead, describe_route(None, s.phraser))
            self.close()
            s.say(text, "warning")
            s.emit("guidance", text=text, arrived=False, replanned=False)
            return True
        lines = describe_route(route, s.phraser)[1:]
        first = next_instruction(route, Pose(0.0, 0.0, 0.0), s.phraser)
        if way_deg is not None and abs((first.turn_deg - way_deg + 180.0) % 360.0
                                       - 180.0) < SAME_WAY_DEG:
            lead, lines = [], [first.text]     # the same way, a little moved: the next step
        replans = g.replans + 1
        haptics = g.haptics
        self.current = self._follow(route, planner, g.item, g.target_world)
        self.current.replans, self.current.haptics = replans, haptics
        self.current.bumps = g.bumps
        self.current.last = first
        text = self._lead(lead, lines)
        s.say(text, "warning" if lead else "info")
        s.emit("guidance", text=text, arrived=False, replanned=True,
               length_m=round(route.length_m, 2))
        self.haptic_cue()
        return True

    # -- haptics -----------------------------------------------------------------------

    def haptic_cue(self, waypoint: tuple[float, float] | None = None) -> None:
        """One haptic cue for the user's pose, when a haptic backend is configured."""
        s = self.s
        g = self.current
        if g is None or s.config.haptics.backend == "none":
            return
        from app.haptics import HapticField, make_backend

        if g.haptics is None:
            g.haptics = make_backend(s.config.haptics,
                                     notify=lambda key: s.say(s.msg(key), "info"))
        if g.field is None:
            g.field = HapticField(g.planner.map, s.config.haptics,
                                  contact_m=s.config.routes.clearance_m)
        x, y, heading = self.user_pose()
        if waypoint is None and len(g.route.waypoints) > 1:
            waypoint = tuple(g.route.waypoints[1])
        cue = g.field.cue(x, y, heading, waypoint=waypoint)
        g.haptics.send(cue)
        s.emit("haptic", resistance=round(cue.resistance, 3), pull=round(cue.pull, 3))


def head_of(points: list[tuple[float, float]], length_m: float) -> list[tuple[float, float]]:
    """The first ``length_m`` metres of the polyline ``points`` (all of it when shorter)."""
    out = points[:1]
    left = length_m
    for a, b in itertools.pairwise(points):
        d = math.dist(a, b)
        if d >= left:
            t = left / d if d > 0 else 0.0
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
            return out
        out.append(b)
        left -= d
    return out


def footprints(model: dict[str, Any]) -> list[np.ndarray]:
    """User-frame polygons the body cannot walk through: every object's footprint and the
    region of every hazard in :data:`BODY_HAZARDS`."""
    out = [p for p in (box_corners(o) for o in model.get("objects") or ()) if p is not None]
    for h in model.get("hazards") or ():
        region = np.asarray(h.get("region") or [], dtype=np.float64).reshape(-1, 2)
        if h.get("type") in BODY_HAZARDS and len(region) >= 3:
            out.append(region)
    return out


def _guide(s: SessionCore) -> Guide:
    guide = getattr(s, "guide", None)
    if not isinstance(guide, Guide):
        raise TypeError("the session has no guidance (build it with ConsoleSession)")
    return guide


@action("guide")
def guide(s: SessionCore) -> None:
    """``g``: guide me to the current item."""
    _guide(s).start()


@action("stop_guidance")
def stop_guidance(s: SessionCore) -> None:
    """``G``: stop guidance."""
    _guide(s).stop()
