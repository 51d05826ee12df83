"""Plane roles, floor selection and the user frame (paper steps 3 and 4).

The floor is the plane the user stands on: horizontal (or, when there is no level floor, a
ramp), below the scanner, and holding the most points near the scanner's foot. It is not simply
the lowest plane: outdoors the road beyond a kerb is lower than the pavement the user is on,
and the bottom of a stairwell is lower than the landing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis.planes import Plane, fit_plane
from app.config import AnalysisConfig

NEAR_RADIUS_M = 3.0      # the floor's support is counted within this distance of the foot


@dataclass(frozen=True)
class Floor:
    """The selected floor: unit ``normal`` (up, sensor frame), ``offset`` (= sensor height)."""

    normal: np.ndarray
    offset: float
    kind: str
    plane: int
    points: int


@dataclass(frozen=True)
class UserFrame:
    """The user frame: ``axes`` rows are x (ahead), y (left), z (up) in the sensor frame;
    ``origin`` is the sensor-frame point on the floor below the scanner."""

    axes: np.ndarray
    origin: np.ndarray

    def to_user(self, points: np.ndarray) -> np.ndarray:
        """Sensor-frame ``(N, 3)`` points in the user frame."""
        return (points - self.origin) @ self.axes.T


def up_hint(planes: list[Plane], cfg: AnalysisConfig,
            gravity: np.ndarray | None) -> np.ndarray:
    """Which way is roughly up before the floor is known.

    A gravity vector (pointing down) wins; else ``cfg.up``: the sensor's z axis, or the largest
    plane's normal turned toward the scanner (a depth camera looking at the floor).
    """
    if gravity is not None:
        g = -np.asarray(gravity, dtype=np.float64)
        return g / np.linalg.norm(g)
    if cfg.up == "largest_plane" and planes:
        p = planes[0]
        return p.normal if p.offset >= 0 else -p.normal
    return np.array([0.0, 0.0, 1.0])


def lowest_ray_deg(points: np.ndarray, up: np.ndarray) -> float:
    """How far below level (degrees) the sensor's lowest rays look, from its returns.

    A robust minimum (the 0.2th percentile of the returns' elevations, so a few stray points
    do not count): about 90 for a spinning laser that sees its own foot, about 25 for a
    Velodyne, the lower edge of the field of view for a depth camera.
    """
    if len(points) == 0:
        return 90.0
    rng = np.linalg.norm(points, axis=1)
    ok = rng > 1e-6
    el = np.degrees(np.arcsin(np.clip(points[ok] @ up / rng[ok], -1.0, 1.0)))
    return float(-np.percentile(el, 0.2)) if len(el) else 90.0


def near_radius(height: float, lowest_deg: float) -> float:
    """The radius about the sensor's foot where a floor ``height`` below must be seen.

    The lowest ray meets that floor ``height / tan(lowest)`` from the foot (no floor is seen
    nearer: a Velodyne 1.7 m up sees none within about 4 m); the floor's support is counted
    over NEAR_RADIUS_M beyond that ring.
    """
    depression = np.deg2rad(min(max(lowest_deg, 1.0), 90.0))
    ring = 0.0 if depression >= np.deg2rad(89.0) else max(height, 0.0) / np.tan(depression)
    return float(min(ring, 50.0) + NEAR_RADIUS_M)


def _near_mask(points: np.ndarray, plane: Plane, radius: float) -> np.ndarray:
    """Which of the plane's points lie within ``radius`` of the scanner's foot on it."""
    pts = points[plane.inliers]
    foot = -plane.offset * plane.normal
    rel = pts - foot
    rel -= np.outer(rel @ plane.normal, plane.normal)
    return np.einsum("ij,ij->i", rel, rel) < radius**2


def assign_roles(points: np.ndarray, planes: list[Plane], up: np.ndarray,
                 cfg: AnalysisConfig) -> tuple[list[str], Floor | None, int | None]:
    """Give each plane a role and choose the floor and the ceiling.

    Args:
        points: the cloud the planes were found in.
        planes: the planes, in the order found.
        up: the rough up direction (sensor frame, unit).
        cfg: thresholds.

    Returns:
        ``(roles, floor, ceiling_index)``: a role per plane (floor, ceiling, wall, other), the
        selected :class:`Floor` (refit on its points near the scanner) or None, and the index
        of the ceiling plane or None.
    """
    oriented = [p.oriented(up) for p in planes]
    cos_h = np.cos(np.deg2rad(cfg.horizontal_tolerance_deg))
    sin_v = np.sin(np.deg2rad(cfg.vertical_tolerance_deg))
    cos_r = np.cos(np.deg2rad(cfg.ramp_max_deg))
    roles = []
    for p in oriented:
        c = float(p.normal @ up)
        roles.append("wall" if abs(c) < sin_v else "other")

    lowest = lowest_ray_deg(points, up)
    radius = {i: near_radius(p.offset, lowest) for i, p in enumerate(oriented)}

    def best(cands: list[int]) -> int | None:
        scored = [(int(_near_mask(points, oriented[i], radius[i]).sum()), -oriented[i].offset, i)
                  for i in cands]
        scored = [s for s in scored if s[0] >= max(20, cfg.min_plane_points // 4)]
        return max(scored)[2] if scored else None

    below = [i for i, p in enumerate(oriented) if p.offset >= cfg.min_sensor_height_m]
    level = [i for i in below if float(oriented[i].normal @ up) >= cos_h]
    chosen = best(level)
    kind = "floor"
    if chosen is None:
        sloped = [i for i in below if float(oriented[i].normal @ up) >= cos_r]
        chosen = best(sloped)
        kind = "ramp"
    above = [i for i, p in enumerate(oriented)
             if p.offset <= -0.3 and float(p.normal @ up) >= cos_h]
    ceiling = max(above, key=lambda i: len(oriented[i].inliers)) if above else None
    if ceiling is not None:
        roles[ceiling] = "ceiling"
    floor = None
    if chosen is not None:
        roles[chosen] = "floor"
        p = oriented[chosen]
        pts = points[p.inliers]
        near = _near_mask(points, p, radius[chosen] + NEAR_RADIUS_M)
        normal, offset = fit_plane(pts[near] if near.sum() >= 50 else pts)
        if normal @ up < 0:
            normal, offset = -normal, -offset
        floor = Floor(normal=normal, offset=offset, kind=kind, plane=chosen,
                      points=len(p.inliers))
    return roles, floor, ceiling


FORWARD_MIN_DEG = 20.0    # a forward closer than this to the vertical cannot tell ahead


def forward_error(forward: np.ndarray, up: np.ndarray) -> str | None:
    """Why ``forward`` cannot tell ahead with ``up`` (within FORWARD_MIN_DEG of the vertical,
    either way), or None when it can."""
    f = np.asarray(forward, dtype=np.float64)
    u = np.asarray(up, dtype=np.float64)
    cos = abs(float(f @ u)) / max(float(np.linalg.norm(f) * np.linalg.norm(u)), 1e-12)
    angle = float(np.degrees(np.arccos(min(cos, 1.0))))
    if angle < FORWARD_MIN_DEG:
        return (f"it is {angle:.0f} degrees from the vertical, so it tells no way along the "
                f"floor; expected a direction at least {FORWARD_MIN_DEG:.0f} degrees from "
                "gravity")
    return None


OVERHEAD_DEG = 45.0       # returns this far above level are overhead
OVERHEAD_SHARE = 0.01     # ... and this share of them (at least OVERHEAD_MIN) is a roof
OVERHEAD_MIN = 100
FAR_GROUND_M = 8.0        # ground seen beyond this ...
FAR_GROUND_SHARE = 0.5    # ... in this share of the directions around is open ground
FULL_VIEW_DEG = 75.0      # a sensor whose lowest rays look this far down sees all round


def setting(points: np.ndarray, floor: Floor, ceiling: bool) -> str:
    """Indoors, outdoors or unknown, from evidence.

    Indoors: a ceiling plane, or returns overhead (a roof RANSAC did not fit as one plane).
    Outdoors: no ceiling and nothing overhead, and either open ground (the floor's level seen
    beyond FAR_GROUND_M in most directions around) or a sensor that sees all round (its lowest
    rays look almost straight down, so its highest would have seen a roof). Otherwise unknown:
    a narrow view (a depth camera) cannot tell, and nothing then claims outdoors.
    """
    if ceiling:
        return "indoors"
    if len(points) == 0:
        return "unknown"
    up = floor.normal
    rng = np.linalg.norm(points, axis=1)
    height = points @ up
    el = np.degrees(np.arcsin(np.clip(height / np.maximum(rng, 1e-9), -1.0, 1.0)))
    overhead = int((el > OVERHEAD_DEG).sum())
    if overhead >= max(OVERHEAD_MIN, OVERHEAD_SHARE * len(points)):
        return "indoors"
    ground = np.abs(height + floor.offset) < 0.15
    flat = points[ground] - np.outer(height[ground], up)
    far = np.einsum("ij,ij->i", flat, flat) > FAR_GROUND_M**2
    if far.any():
        x = np.cross(up, [0.0, 0.0, 1.0] if abs(up[2]) < 0.9 else [1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(up, x)
        az = np.degrees(np.arctan2(flat[far] @ y, flat[far] @ x)) % 360.0
        sectors = np.unique((az // 10).astype(int))
        if len(sectors) >= FAR_GROUND_SHARE * 36:
            return "outdoors"
    if overhead == 0 and lowest_ray_deg(points, up) >= FULL_VIEW_DEG:
        return "outdoors"
    return "unknown"


def user_frame(floor: Floor, forward: np.ndarray | None = None) -> UserFrame:
    """The user frame of ``scene-model.md``: origin on the floor below the scanner, z the floor
    normal, x ahead: ``forward`` (sensor frame; the sensor's x axis when None) projected on the
    floor, y = z x x (left).

    Raises:
        ValueError: ``forward`` lies within FORWARD_MIN_DEG of the floor's normal.
    """
    z = floor.normal
    if forward is not None:
        why = forward_error(forward, z)
        if why is not None:
            raise ValueError(why)
        f = np.asarray(forward, dtype=np.float64)
        x = f / np.linalg.norm(f)
        x = x - (x @ z) * z
    else:
        x = np.array([1.0, 0.0, 0.0]) - z[0] * z
        if np.linalg.norm(x) < 1e-6:       # the sensor looks straight down: take its y instead
            x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return UserFrame(axes=np.stack([x, y, z]), origin=-floor.offset * z)
