"""Small floor-plan helpers shared by the analysis, the ground truth and the descriptions."""

from __future__ import annotations

import math

import numpy as np

from app.vocabulary import Placed


def bearing_deg(x: float, y: float) -> float:
    """Angle from ahead (+x) to ``(x, y)``, positive to the left, in (-180, 180]."""
    b = math.degrees(math.atan2(y, x))
    return 180.0 if b <= -180.0 else b


def nearest_on_segment(a: np.ndarray, b: np.ndarray,
                       p: np.ndarray | None = None) -> np.ndarray:
    """The point of segment ``a b`` nearest ``p`` (default: the origin)."""
    p = np.zeros(2) if p is None else p
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0 else float(np.clip((p - a) @ ab / denom, 0.0, 1.0))
    return a + t * ab


def nearest_in_polygon(poly: np.ndarray) -> np.ndarray:
    """The point of the polygon ``(K, 2)`` (its inside or its edge) nearest the origin."""
    if len(poly) == 0:
        return np.zeros(2)
    if len(poly) >= 3 and point_in_polygon(np.zeros(2), poly):
        return np.zeros(2)
    best, dist = poly[0], math.inf
    for i in range(len(poly)):
        q = nearest_on_segment(poly[i], poly[(i + 1) % len(poly)])
        d = float(np.hypot(*q))
        if d < dist:
            best, dist = q, d
    return best


def points_in_polygon(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of ``(N, 2)`` points against one polygon ``(K, 2)`` (vectorised over the
    points; the loop runs over the polygon's edges)."""
    pts = np.atleast_2d(np.asarray(pts, dtype=np.float64))
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), dtype=bool)
    for i in range(len(poly)):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % len(poly)]
        if y0 == y1:
            continue
        crosses = (y0 > y) != (y1 > y)
        inside ^= crosses & (x < (x1 - x0) * (y - y0) / (y1 - y0) + x0)
    return inside


def point_in_polygon(p: np.ndarray, poly: np.ndarray) -> bool:
    """Whether ``p`` lies inside the polygon ``(K, 2)`` (even-odd rule)."""
    return bool(points_in_polygon(np.asarray(p)[None, :], poly)[0])


def placed(point: np.ndarray) -> Placed:
    """``distance`` and ``bearing_deg`` of a user-frame floor point, rounded for the model."""
    b = round(bearing_deg(float(point[0]), float(point[1])), 1) + 0.0
    return {"distance": round(float(np.hypot(point[0], point[1])), 3),
            "bearing_deg": 180.0 if b <= -180.0 else b}
