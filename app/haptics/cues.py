"""Haptic cues from the floor map and the user's pose: the paper's force-feedback leash.

Pure logic (numpy only). Every tick, a :class:`HapticCue`:

* ``resistance`` 0..1 grows as the nearest obstacle (``#``) or hazard (``!``) cell ahead closes
  in: 0 when nothing lies within ``range_m`` in the forward cone (``±cone_deg``, widened near
  the user to a body-width corridor), 1 at ``contact_m`` (the route clearance) or nearer,
  linear and monotonic in between;
* ``pull`` -1..1, positive to the LEFT (counter-clockwise, like ``bearing_deg``), negative to
  the right: toward the route's next waypoint when a route is followed (full pull at 90 degrees
  off or more), else toward the freer side (how much farther the free floor reaches on the
  left than on the right, as a fraction of ``range_m``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.config import HapticsConfig
from app.routes.floormap import HAZARD, OBSTACLE, FloorMap

BODY_HALF_WIDTH_M = 0.3
"""Half the body's width: obstacles in this corridor ahead resist even outside the cone."""
SIDE_ANGLES_DEG = (30.0, 45.0, 60.0, 75.0, 90.0)
"""Directions, each side of the heading, over which the free reach is compared."""


@dataclass(frozen=True)
class HapticCue:
    """One tick of the haptic channel.

    Attributes:
        resistance: 0 (free ahead) .. 1 (contact).
        pull: -1 (pull right) .. 1 (pull left); 0 none.
    """

    resistance: float
    pull: float

    def __post_init__(self) -> None:
        if not (0.0 <= self.resistance <= 1.0 and -1.0 <= self.pull <= 1.0):
            raise ValueError(f"HapticCue({self.resistance}, {self.pull}): expected resistance "
                             "in 0..1 and pull in -1..1")


class HapticField:
    """Computes cues on one floor map.

    Args:
        floor_map: the scan's floor map.
        cfg: the ``haptics`` configuration (``cone_deg``, ``range_m``).
        contact_m: the distance at which resistance is full (the route clearance).
    """

    def __init__(self, floor_map: FloorMap, cfg: HapticsConfig, contact_m: float = 0.3) -> None:
        self.map = floor_map
        self.cfg = cfg
        self.contact_m = float(contact_m)
        blocked = (floor_map.cells == OBSTACLE) | (floor_map.cells == HAZARD)
        rows, cols = np.nonzero(blocked)
        res = floor_map.resolution
        self._blocked = blocked
        self._points = np.stack([floor_map.origin[0] + (cols + 0.5) * res,
                                 floor_map.origin[1] + (rows + 0.5) * res], axis=1)

    def ahead_m(self, x: float, y: float, heading_deg: float) -> float:
        """Distance to the nearest obstacle or hazard cell ahead (inf when none in range).

        Measured to the cell's near edge (centre distance less half a cell).
        """
        if len(self._points) == 0:
            return math.inf
        h = math.radians(heading_deg)
        rel = self._points - (x, y)
        fwd = rel[:, 0] * math.cos(h) + rel[:, 1] * math.sin(h)
        side = -rel[:, 0] * math.sin(h) + rel[:, 1] * math.cos(h)
        dist = np.hypot(fwd, side)
        half = self.map.resolution / 2.0
        in_cone = np.abs(np.degrees(np.arctan2(side, fwd))) <= self.cfg.cone_deg
        corridor = np.abs(side) <= BODY_HALF_WIDTH_M + half
        ahead = (fwd > 0) & (in_cone | corridor) & (dist <= self.cfg.range_m + half)
        if not ahead.any():
            return math.inf
        return max(0.0, float(dist[ahead].min()) - half)

    def resistance(self, x: float, y: float, heading_deg: float) -> float:
        """0..1, monotonic in the distance ahead (see the module's docstring)."""
        d = self.ahead_m(x, y, heading_deg)
        if not math.isfinite(d) or d >= self.cfg.range_m:
            return 0.0
        span = max(1e-6, self.cfg.range_m - self.contact_m)
        return float(np.clip((self.cfg.range_m - d) / span, 0.0, 1.0))

    def reach_m(self, x: float, y: float,
                directions_deg: Sequence[float] | np.ndarray) -> np.ndarray:
        """How far the floor is free of obstacles and hazards along each direction, up to
        ``range_m`` (cells off the map count as free: unknown is not a wall)."""
        res = self.map.resolution
        steps = np.arange(1, int(math.ceil(self.cfg.range_m / (res / 2.0))) + 1) * (res / 2.0)
        ang = np.radians(np.asarray(directions_deg, dtype=np.float64))
        px = x + np.cos(ang)[:, None] * steps[None, :]
        py = y + np.sin(ang)[:, None] * steps[None, :]
        row, col = self.map.cell_of(np.stack([px, py], axis=-1))
        inside = self.map.inside(row, col)
        hit = np.zeros(row.shape, dtype=bool)
        hit[inside] = self._blocked[row[inside], col[inside]]
        first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(steps))
        reach = np.where(first < len(steps), steps[np.minimum(first, len(steps) - 1)] - res / 2,
                         self.cfg.range_m)
        return np.clip(reach, 0.0, self.cfg.range_m)

    def pull(self, x: float, y: float, heading_deg: float,
             waypoint: Sequence[float] | None = None) -> float:
        """-1..1, positive to the left: toward ``waypoint``, else toward the freer side."""
        if waypoint is not None:
            bearing = math.degrees(math.atan2(waypoint[1] - y, waypoint[0] - x)) - heading_deg
            bearing = (bearing + 180.0) % 360.0 - 180.0
            if math.hypot(waypoint[0] - x, waypoint[1] - y) < 1e-6:
                return 0.0
            return float(np.clip(bearing / 90.0, -1.0, 1.0))
        angles = np.asarray(SIDE_ANGLES_DEG)
        left = self.reach_m(x, y, heading_deg + angles).mean()
        right = self.reach_m(x, y, heading_deg - angles).mean()
        return float(np.clip((left - right) / self.cfg.range_m, -1.0, 1.0))

    def cue(self, x: float, y: float, heading_deg: float,
            waypoint: Sequence[float] | None = None) -> HapticCue:
        """The cue for a pose (user frame of the map) and, when following a route, the next
        waypoint (e.g. :attr:`app.routes.Instruction.waypoint`)."""
        return HapticCue(self.resistance(x, y, heading_deg),
                         self.pull(x, y, heading_deg, waypoint))
