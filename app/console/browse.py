"""Pure browsing logic over one scene model: lists by kind and level, quadrants, "ahead".

No speech, no UI: functions of the model dict (``scene-model.md``) that the session turns into
announcements. Every item returned is a shallow copy of the model's item with ``kind`` added.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from app.vocabulary import (
    AHEAD_HALF_ANGLE_DEG,
    HAZARD_LEVELS,
    SEVERITY_RANK,
    hazard_types_at,
    is_ahead,
)

KINDS = ("hazard", "door", "window", "wall", "object")
"""Kinds of item, in the order the elements list shows them."""

LEVELS: dict[int, tuple[str, tuple[str, ...]]] = {
    **{n: ("hazard", hazard_types_at(n)) for n in HAZARD_LEVELS},
    4: ("opening", ()),
    5: ("wall", ()),
    6: ("object", ()),
}
"""The number keys: 1 drops and stairs, 2 steps and ramps, 3 low obstacles and overhangs,
4 doors and windows, 5 walls, 6 objects."""

QUADRANTS = ("ahead", "right", "behind", "left")
AHEAD_MAX = 5

Item = dict[str, Any]


def _distance(item: Mapping[str, Any]) -> float:
    d = item.get("distance")
    if isinstance(d, int | float):
        return float(d)
    p = item.get("position") or item.get("center")
    return math.hypot(p[0], p[1]) if p is not None else math.inf


def bearing(item: Mapping[str, Any]) -> float:
    """The item's bearing in degrees (positive left), from ``bearing_deg`` or its point."""
    b = item.get("bearing_deg")
    if isinstance(b, int | float):
        return float(b)
    p = item.get("position") or item.get("center")
    return math.degrees(math.atan2(p[1], p[0])) if p is not None else 0.0


def point_of(item: Mapping[str, Any]) -> tuple[float, float] | None:
    """Where an item is on the floor, user frame: its ``position`` or ``center``, a wall's
    point nearest to the user; None when it has none."""
    from app.routes.plan import target_point

    return target_point(item)


def items_of(model: Mapping[str, Any] | None, kind: str) -> list[Item]:
    """The items of one kind, in browsing order.

    Hazards by severity (urgent first), then distance; everything else by distance.

    Args:
        model: the scene model (None: no scan yet).
        kind: one of :data:`KINDS`.

    Returns:
        Copies of the items, each with ``kind`` set.
    """
    if model is None:
        return []
    items = [{**item, "kind": kind} for item in model.get(kind + "s") or ()]
    if kind == "hazard":
        items.sort(key=lambda i: (SEVERITY_RANK.get(i.get("severity", "warning"), 1),
                                  _distance(i)))
    else:
        items.sort(key=_distance)
    return items


def all_items(model: Mapping[str, Any] | None) -> list[Item]:
    """Every item: hazards, doors, windows, walls, objects, each group in browsing order."""
    return [item for kind in KINDS for item in items_of(model, kind)]


def level_items(model: Mapping[str, Any] | None, level: int) -> list[Item]:
    """The items of a number key's level (see :data:`LEVELS`), nearest first for openings.

    Raises:
        KeyError: no such level.
    """
    what, types = LEVELS[level]
    if what == "hazard":
        return [h for h in items_of(model, "hazard") if h.get("type") in types]
    if what == "opening":
        return sorted(items_of(model, "door") + items_of(model, "window"), key=_distance)
    return items_of(model, what)


def quadrant(bearing_deg: float) -> str:
    """``ahead`` (within 45 degrees: :data:`~app.vocabulary.AHEAD_HALF_ANGLE_DEG`), ``left``,
    ``right`` or ``behind`` (the same cone behind) of a bearing."""
    b = (bearing_deg + 180.0) % 360.0 - 180.0
    if is_ahead(b):
        return "ahead"
    if abs(b) >= 180.0 - AHEAD_HALF_ANGLE_DEG:
        return "behind"
    return "left" if b > 0 else "right"


def _salience(item: Mapping[str, Any]) -> tuple[int, float]:
    """Hazards first, then doors, objects, windows, walls; nearer first within a kind."""
    order = {"hazard": 0, "door": 1, "object": 2, "window": 3, "wall": 4}
    return order.get(str(item.get("kind")), 5), _distance(item)


def around(model: Mapping[str, Any] | None) -> dict[str, Item | None]:
    """One item per quadrant (ahead, right, behind, left): the most salient one there.

    Returns:
        Quadrant name -> item or None, in :data:`QUADRANTS` order.
    """
    out: dict[str, Item | None] = dict.fromkeys(QUADRANTS)
    for item in sorted(all_items(model), key=_salience):
        q = quadrant(bearing(item))
        if out[q] is None:
            out[q] = item
    return out


def ahead(model: Mapping[str, Any] | None, limit: int = AHEAD_MAX) -> list[Item]:
    """Up to ``limit`` things within 45 degrees of ahead, nearest first."""
    front = [i for i in all_items(model) if is_ahead(bearing(i))]
    return sorted(front, key=_distance)[:limit]


def matches(labels: Sequence[str], text: str) -> list[int]:
    """Indexes of the labels that contain ``text`` (case-insensitive): type-ahead filtering."""
    needle = text.casefold().strip()
    return [i for i, label in enumerate(labels) if needle in label.casefold()]


def step_index(current: int | None, total: int, forward: bool) -> int:
    """The next (or previous) index in a list of ``total``, wrapping around.

    Args:
        current: the index now (None: nothing yet; next gives the first, previous the last).
        total: the list's length (> 0).
        forward: next (True) or previous.
    """
    if current is None or current >= total:
        return 0 if forward else total - 1
    return (current + (1 if forward else -1)) % total
