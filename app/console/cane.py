"""The long cane: a simulated sensor that checks the floor just ahead, where the scanner is blind.

A blind user walks with a long cane. The scanner cannot see the floor within its blind cone
(elevations under -45 degrees, ``docs/contracts/scanner.md``: within about the scanner's own
height around the user), so when the next step's floor lies only there, the cane checks it:
its tip sweeps the body's width from the feet to :data:`CANE_REACH_M` ahead (the step and the
half metre beyond it) and finds a drop (the floor under the tip lower than the user's by more
than a fall, or a stairwell or a drop-off region) or an obstacle (something the tip knocks
against, low over the floor). Like the laser, it reads the scene (its floor surfaces and its
parts), never the ground truth.

:func:`cane_may_check` decides, on the scan's map, whether the unseen floor of a step is the
cane's job (it lies in the blind cone) or the scanner's (seen and unknown, beyond the cone:
the step stays refused); :func:`probe` is the cane itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from app.console.approach import corridor_points, floor_unseen
from app.console.walk import FALL_DROP_M, FALL_REGIONS, IGNORED_LABELS, Walker

BLIND_CONE_DEG = 45.0
"""The scanner sees nothing below this many degrees under the horizontal (scanner.md)."""
CONE_MARGIN_M = 0.1
"""Floor this little beyond the blind cone's edge still counts as in it (a map cell's width:
the cone's edge is seen only in a thin ring of returns)."""
CANE_REACH_M = 1.0
"""How far ahead of the user's feet the cane's tip reaches."""
CANE_SPACING_M = 0.05
"""Spacing of the points the tip touches along the way and across the body's width."""
CANE_TIP_HEIGHTS_M = (0.03, 0.25)
"""Heights above the floor at which the cane's shaft meets what stands ahead: the tip sliding
on the floor and the shaft a hand's width up."""
STEP_DOWN_MAX_M = 0.3
"""A drop the cane finds no deeper than this is a step down (a kerb, a raised floor's edge);
deeper, a drop."""
CANE_PASSES = (*IGNORED_LABELS, "ramp", "cable")
"""What the shaft slides along or over: the floor, a ramp's surface, a cable."""

Found = Literal["floor", "step_down", "stairs_down", "drop", "step_up", "stairs_up",
                "obstacle"]


@dataclass(frozen=True)
class CaneCheck:
    """What the cane found ahead.

    Attributes:
        found: ``floor`` (level floor all the way: the step may go), ``step_down``,
            ``stairs_down``, ``drop`` (deeper than :data:`STEP_DOWN_MAX_M`), ``step_up``,
            ``stairs_up`` or ``obstacle``.
        distance: metres ahead of the feet where it was found (the reach for ``floor``).
        part: the scene part's label the cane met (``chair``, ``wall``, ``step`` ...), or for
            a drop the floor feature's part (``step``, ``stairs``, ``drop_off``); "" for
            floor.
        checked: ``(N, 2)`` scene points the cane touched as level floor, before anything it
            found: known floor for later steps.
    """

    found: Found
    distance: float
    part: str
    checked: np.ndarray

    @property
    def clear(self) -> bool:
        """Level floor all the way: the step may go."""
        return self.found == "floor"


def blind_cone_m(model: Mapping[str, Any]) -> float | None:
    """The radius of the floor the scanner cannot see around the user, metres: its height
    above the floor over tan(:data:`BLIND_CONE_DEG`); None when the model has no floor."""
    floor = model.get("floor")
    if not floor or floor.get("offset_sensor") is None:
        return None
    return abs(float(floor["offset_sensor"])) / math.tan(math.radians(BLIND_CONE_DEG))


def cane_may_check(model: Mapping[str, Any], start_m: float, end_m: float, width_m: float,
                   remembered: Callable[[np.ndarray], np.ndarray] | None = None) -> bool:
    """Whether the unseen floor of the corridor from ``start_m`` to ``end_m`` ahead is the
    cane's job: the part of the corridor beyond the blind cone (the floor the scanner could
    see) is seen, as :func:`~app.console.approach.floor_unseen` judges it, or there is none.

    Args:
        model: the scan's scene model (its floor and map).
        start_m: where the corridor starts ahead of the user, metres.
        end_m: where it ends.
        width_m: half its width.
        remembered: user-frame points -> booleans, the cells earlier scans (and the cane) saw.
    """
    cone = blind_cone_m(model)
    if cone is None or model.get("floor") is None or not (model.get("grid") or {}).get("rows"):
        return False
    cone += CONE_MARGIN_M
    # the corridor's far corners lie farther than its end along the way
    beyond_from = math.sqrt(max(cone * cone - width_m * width_m, 0.0))
    if float(np.hypot(end_m, width_m)) <= cone:
        return True
    pts = corridor_points(width_m, end_m, max(start_m, beyond_from))
    outside = np.hypot(pts[:, 0], pts[:, 1]) > cone
    if not outside.any():
        return True
    far_start = float(pts[outside, 0].min())
    return not floor_unseen(model, far_start, end_m, width_m, remembered)


def probe(walker: Walker, width_m: float, reach_m: float = CANE_REACH_M) -> CaneCheck:
    """Sweep the cane ahead of the walking user over the scene's true floor.

    The tip touches points every :data:`CANE_SPACING_M` from the feet to ``reach_m`` ahead,
    ``width_m`` each side; the nearest of a drop (more than
    :data:`~app.console.walk.FALL_DROP_M` below the user's floor, not on a ramp, or a
    stairwell's or a drop-off's region entered) and of an obstacle (a ray at a
    :data:`CANE_TIP_HEIGHTS_M` height meeting a part that is not floor or ceiling) is what
    the cane finds.

    Args:
        walker: the walking user (pose and scene).
        width_m: half the width swept.
        reach_m: how far ahead the tip reaches.

    Returns:
        The :class:`CaneCheck`.
    """
    h = math.radians(walker.heading)
    d = np.array([math.cos(h), math.sin(h)])
    side = np.array([-d[1], d[0]])
    along = np.arange(CANE_SPACING_M, reach_m + 1e-9, CANE_SPACING_M)
    across = np.linspace(-width_m, width_m, max(3, int(round(2 * width_m / 0.1)) + 1))
    a, c = (v.ravel() for v in np.meshgrid(along, across))
    here = np.array(walker.position)
    xy = here + a[:, None] * d + c[:, None] * side
    floor0 = walker.floor_height(walker.position)
    heights = walker.floor_heights(xy)
    features = walker.features_at(xy)
    under = int(walker.features_at(here[None, :])[0])
    floor = walker.sim.scene.floor
    kinds = np.array([floor[k].type if k >= 0 else "" for k in features.tolist()])
    region_entered = np.isin(kinds, FALL_REGIONS) & (features != under)
    lower = (floor0 - heights > FALL_DROP_M) & (kinds != "ramp")
    drop = region_entered | lower
    best: tuple[float, Found, str] | None = None
    if drop.any():
        k = int(np.argmin(np.where(drop, a, np.inf)))
        kind = str(kinds[k]) or "step"
        found: Found = ("stairs_down" if kind == "stairs_down" else
                        "drop" if floor0 - heights[k] > STEP_DOWN_MAX_M else "step_down")
        best = (float(a[k]), found, {"stairs_down": "stairs"}.get(kind, kind))
    hit = _knock(walker, d, side, width_m, reach_m, floor0)
    if hit is not None and (best is None or hit[0] < best[0]):
        best = hit
    if best is None:
        return CaneCheck("floor", reach_m, "", xy)
    return CaneCheck(best[1], round(best[0], 2), best[2], xy[a < best[0] - CANE_SPACING_M])


def _knock(walker: Walker, d: np.ndarray, side: np.ndarray, width_m: float, reach_m: float,
           floor0: float) -> tuple[float, Found, str] | None:
    """The nearest part the cane's shaft knocks against within ``reach_m``: ``(metres,
    found, label)``, or None."""
    px, py = walker.position
    origins = np.array([[px + s * side[0], py + s * side[1], floor0 + z]
                        for z in CANE_TIP_HEIGHTS_M for s in (-width_m, 0.0, width_m)])
    directions = np.tile([d[0], d[1], 0.0], (len(origins), 1))
    ranges, labels = walker.cast(origins, directions)
    hits = [(float(r), lab) for r, lab in zip(ranges.tolist(), labels, strict=True)
            if math.isfinite(r) and r <= reach_m and lab and lab not in CANE_PASSES]
    if not hits:
        return None
    dist, label = min(hits)
    found: Found = ("stairs_up" if label == "stairs" else
                    "step_up" if label == "step" else "obstacle")
    return dist, found, label


__all__ = ["CaneCheck", "blind_cone_m", "cane_may_check", "probe"]
