"""Spoken guidance along a route: the whole route, then the next instruction after each step.

Pure logic: every word comes from the message catalogues (``route.*`` keys) through the
:class:`~app.phrasing.phrases.Phraser`; this module only picks the leg, works out the turn and
the distance and orders the parts ("Turn to 2 o'clock, walk 2 metres, then open door at
60 centimetres, 12 o'clock").

Poses are in the user frame of the scan the route was planned on (x ahead, y left, heading in
degrees counter-clockwise from that scan's ahead); the console keeps them as the user walks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from app.phrasing.phrases import Phraser
from app.routes.plan import Leg, Route, item_extent, nearest_on_segment

TURN_MIN_DEG = 15.0
"""A turn smaller than this is not said ("Walk 2 metres" instead of "Turn to 12 o'clock")."""
REACH_M = 0.3
"""A waypoint nearer than this counts as reached."""
OFF_ROUTE_M = 1.0
"""Farther than this from every remaining leg, the user is off the route."""


@dataclass(frozen=True)
class Pose:
    """Where the user stands and faces, in the route's (the scan's) user frame.

    Attributes:
        x: metres ahead of the scan's origin.
        y: metres to the left of it.
        heading_deg: degrees counter-clockwise from the scan's ahead (+x).
    """

    x: float = 0.0
    y: float = 0.0
    heading_deg: float = 0.0


@dataclass(frozen=True)
class Instruction:
    """What to do next.

    Attributes:
        lines: the sentences to say, in order (join them with :attr:`text` or one by one).
        text: the sentences joined (``route.join``).
        arrived: the user is within the arrive radius of the item (or at the route's end).
        leg: the leg being walked (``len(route.legs)`` once arrived); pass it back as
            ``from_leg`` with the next pose.
        turn_deg: the turn that faces the next waypoint, degrees, positive to the left
            (0 when arrived).
        distance_m: metres to the next waypoint (0 when arrived).
        waypoint: the next waypoint (the route's end when arrived).
        off_route: the user is farther than :data:`OFF_ROUTE_M` from the route (the console
            may plan again from here).
    """

    lines: tuple[str, ...]
    text: str
    arrived: bool
    leg: int
    turn_deg: float
    distance_m: float
    waypoint: tuple[float, float]
    off_route: bool = False


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def _bearing(frm: Sequence[float], to: Sequence[float]) -> float:
    return math.degrees(math.atan2(to[1] - frm[1], to[0] - frm[0]))


def _lower_first(text: str) -> str:
    return text[:1].lower() + text[1:]


def _what(route: Route, phraser: Phraser) -> str:
    if route.item is None:
        return phraser.message("route.target")
    return _lower_first(phraser.label(route.item))


def _turn(phraser: Phraser, relative_deg: float, first: bool) -> str:
    """ "Turn to 2 o'clock" / "then turn to 2 o'clock", or "" for a turn too small to say."""
    direction = phraser.direction(relative_deg)
    if abs(relative_deg) < TURN_MIN_DEG or direction == phraser.message("ahead"):
        return ""
    if direction == phraser.message("behind"):
        return phraser.message("route.turn_around" if first else "route.then_turn_around")
    key = "route.turn" if first else "route.then_turn"
    return phraser.message(f"{key}.{phraser.direction_style}", direction=direction)


def _walk(phraser: Phraser, metres: float, first: bool, then: bool = False) -> str:
    """ "Walk 2 metres" first, "walk 2 metres" after a turn, "then walk 2 metres" after a
    leg with no turn to say."""
    key = "route.walk_first" if first else ("route.then_walk" if then else "route.walk")
    return phraser.message(key, distance=phraser.distance(metres))


def _target_words(route: Route, phraser: Phraser, frm: Sequence[float], heading_deg: float,
                  key: str) -> str:
    """ "then open door at 60 centimetres, 12 o'clock" seen from ``frm`` facing ``heading``."""
    extent = item_extent(route.item) if route.item is not None else 0.0
    dist = max(0.0, math.hypot(route.target[0] - frm[0], route.target[1] - frm[1]) - extent)
    bearing = _wrap(_bearing(frm, route.target) - heading_deg)
    return phraser.message(key, what=_what(route, phraser), distance=phraser.distance(dist),
                           direction=phraser.direction(bearing))


def _legs_sentence(route: Route, phraser: Phraser, legs: Sequence[Leg], start: Sequence[float],
                   heading_deg: float) -> str:
    """The legs from ``start`` (facing ``heading``), then the item."""
    parts: list[str] = []
    here, facing = start, heading_deg
    for leg in legs:
        length = math.hypot(leg.end[0] - here[0], leg.end[1] - here[1])
        direction = _bearing(here, leg.end) if length > 1e-6 else facing
        turn = _turn(phraser, _wrap(direction - facing), first=not parts)
        if turn:
            parts.append(turn)
        parts.append(_walk(phraser, length, first=not parts, then=not turn))
        here, facing = leg.end, direction
    parts.append(_target_words(route, phraser, here, facing, "route.then_target"))
    return phraser.join(parts)


def _warnings(route: Route, phraser: Phraser, legs: Sequence[Leg] | None = None,
              narrow: bool = True) -> list[str]:
    legs = route.legs if legs is None else legs
    out = []
    if any(leg.through_hazard for leg in legs):
        out.append(phraser.message("route.warn_hazard"))
    if any(leg.through_unknown for leg in legs):
        out.append(phraser.message("route.warn_unknown"))
    if narrow and route.narrow:
        out.append(phraser.message("route.warn_narrow"))
    return out


def describe_route(route: Route | None, phraser: Phraser, pose: Pose | None = None) -> list[str]:
    """The whole route as sentences: its length, its warnings, then every leg.

    Args:
        route: the planned route, or None (then "No route found").
        phraser: the phrases of the user's language and settings.
        pose: where the user is (default: the scan's origin, facing ahead).

    Returns:
        The sentences, e.g. ``["Route to open door, 4 metres", "Turn to 2 o'clock, walk 2
        metres, then turn to 11 o'clock, walk 2 metres, then open door at 60 centimetres,
        12 o'clock"]``.
    """
    if route is None:
        return [phraser.message("route.no_route")]
    pose = pose or Pose()
    lines = [phraser.message("route.route_to", what=_what(route, phraser),
                             distance=phraser.distance(route.length_m))]
    lines += _warnings(route, phraser)
    lines.append(_legs_sentence(route, phraser, route.legs, (pose.x, pose.y), pose.heading_deg))
    return lines


def _segment_distance(p: Sequence[float], leg: Leg) -> float:
    q = nearest_on_segment(p, leg.start, leg.end)
    return math.hypot(p[0] - q[0], p[1] - q[1])


def next_instruction(route: Route, pose: Pose, phraser: Phraser,
                     from_leg: int = 0) -> Instruction:
    """The next instruction after a step: turn, distance to the next waypoint, what follows.

    Args:
        route: the route being walked.
        pose: the user's pose now, in the route's user frame.
        phraser: the phrases of the user's language and settings.
        from_leg: the leg of the previous instruction (progress never goes back before it).

    Returns:
        The :class:`Instruction`; ``arrived`` within the arrive radius of the item or at the
        route's end. A leg through unknown or hazard cells is warned about when it starts.
    """
    p = (pose.x, pose.y)
    legs = route.legs
    n = len(legs)
    from_leg = max(0, min(from_leg, n))
    at_target = math.hypot(p[0] - route.target[0], p[1] - route.target[1]) <= route.arrive_m
    k = from_leg
    if k < n:
        dists = [_segment_distance(p, legs[i]) for i in range(from_leg, n)]
        nearest = min(dists)
        k = from_leg + max(i for i, d in enumerate(dists) if d <= nearest + 0.05)
        off = nearest > OFF_ROUTE_M
        while k < n and math.hypot(p[0] - legs[k].end[0], p[1] - legs[k].end[1]) <= REACH_M:
            k += 1
    else:
        off = False
    if at_target or k >= n:
        text = _target_words(route, phraser, p, pose.heading_deg, "route.arrived")
        return Instruction((text,), text, True, n, 0.0, 0.0, route.end)
    waypoint = legs[k].end
    distance = math.hypot(waypoint[0] - p[0], waypoint[1] - p[1])
    turn = _wrap(_bearing(p, waypoint) - pose.heading_deg)
    lines = [phraser.message("route.off_route")] if off else []
    if k != from_leg:
        lines += _warnings(route, phraser, legs[k:k + 1], narrow=False)
    walk_leg = Leg(start=p, end=waypoint, length_m=distance, heading_deg=_bearing(p, waypoint))
    if k + 1 < n:
        # This leg, then only the next turn: one instruction at a time.
        parts = []
        turn_words = _turn(phraser, turn, first=True)
        if turn_words:
            parts.append(turn_words)
        parts.append(_walk(phraser, distance, first=not parts))
        next_turn = _turn(phraser, _wrap(legs[k + 1].heading_deg - walk_leg.heading_deg),
                          first=False)
        if next_turn:
            parts.append(next_turn)
        lines.append(phraser.join(parts))
    else:
        lines.append(_legs_sentence(route, phraser, [walk_leg], p, pose.heading_deg))
    text = phraser.message("route.join").join(lines)
    return Instruction(tuple(lines), text, False, k, turn, distance, waypoint, off)


__all__ = ["Instruction", "Pose", "describe_route", "next_instruction"]
