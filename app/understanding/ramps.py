"""Ramps: the sloped planes beside the floor, and the step down off a ramp in a sunken floor."""

from __future__ import annotations

import numpy as np

from app.analysis.grid import WALKABLE
from app.analysis.result import Analysis
from app.config import AnalysisConfig
from app.understanding.floorlevels import (
    FloorHazard,
    down_type,
    edge_cells,
    flight,
    medians,
    touching,
)
from app.understanding.params import FloorHazardParams
from app.understanding.regions import components, grow


def find_ramps(a: Analysis, cfg: AnalysisConfig, fp: FloorHazardParams, claimed: np.ndarray,
           returns: np.ndarray, flat_r: np.ndarray, inside_r: np.ndarray) -> list[FloorHazard]:
    """Sloped planes beside the floor, from ``slope_min_deg`` to ``ramp_max_deg`` steep (a
    sunken floor's short ramp may be steeper than a sloped floor the user stands on). One
    steeper than the floor may be (``analysis.ramp_max_deg``) is a ramp only when the
    ``returns`` over its cells hold no flight either way along it: a plane through a flight's
    nosings is as steep."""
    out = []
    spec = a.grid.spec
    z = a.floor.normal
    for k, (p, role) in enumerate(zip(a.planes, a.roles, strict=True)):
        if role != "other" or k == a.floor.plane:
            continue
        n = p.oriented(z).normal
        tilt = float(np.degrees(np.arccos(np.clip(n @ z, -1, 1))))
        if not fp.slope_min_deg <= tilt <= fp.ramp_max_deg:
            continue
        pts = a.user_points[p.inliers]
        pts = pts[(np.abs(pts[:, 2]) > cfg.floor_tolerance_m) & (pts[:, 2] > -1.0)
                  & (pts[:, 2] < 0.5)]
        if len(pts) < 20:
            continue
        flat, inside = spec.cells(pts[:, :2])
        mask = np.zeros(spec.shape[0] * spec.shape[1], dtype=bool)
        mask[flat[inside]] = True
        mask = mask.reshape(spec.shape) & ~claimed
        labels, count = components(mask, diagonal=True)
        if count == 0:
            continue
        sizes = np.bincount(labels[labels >= 0])
        mask = labels == int(np.argmax(sizes))
        keep = mask.ravel()[np.where(inside, flat, 0)] & inside
        pts = pts[keep]
        h = pts[:, 2]
        if mask.sum() < 6 or np.ptp(h) < fp.min_step_m:
            continue
        if not touching(mask, a.grid.cells == WALKABLE):
            continue
        nu = a.frame.axes @ n                       # the normal in the user frame
        downhill = nu[:2] / max(np.linalg.norm(nu[:2]), 1e-9)
        if not _continuous(pts[:, :2] @ downhill):
            continue                                # strips along stair nosings: no slope
        if tilt > cfg.ramp_max_deg:
            over = inside_r & mask.ravel()[np.where(inside_r, flat_r, 0)] \
                & (returns[:, 2] > -1.0) & (returns[:, 2] < 0.5)
            along, up = returns[over, :2] @ downhill, returns[over, 2]
            if any(f is not None and f.steps >= 2
                   for f in (flight(along, up, a.floor.offset, fp),
                             flight(-along, up, a.floor.offset, fp))):
                continue
        centre = pts[:, :2].mean(axis=0)
        going_down = float(downhill @ centre) > 0
        out.append(FloorHazard("ramp_down" if going_down else "ramp_up", np.argwhere(mask),
                               -float(np.ptp(h)) if going_down else float(np.ptp(h)),
                               {"slope_deg": round(tilt, 1),
                                "gradient_percent": round(100.0 * np.tan(np.radians(tilt)))}))
        claimed |= mask
        drop = _ramp_drop(a, fp, mask, pts, going_down)
        if drop is not None:
            out.append(drop)
            claimed[drop.cells[:, 0], drop.cells[:, 1]] = True
    return out


def _ramp_drop(a: Analysis, fp: FloorHazardParams, mask: np.ndarray, pts: np.ndarray,
               going_down: bool) -> FloorHazard | None:
    """The step down off a ramp that lies in a sunken floor: where the ramp's surface, at
    least ``min_step_m`` below the floor, lies right beside the walkable floor (its sides),
    or, for a ramp going up away from the user, where its low end starts beyond the floor's
    edge (the shadow between is the step). A ramp whose sides meet the floor at its level,
    or walls, makes none. Its height is about the deepest such part of the ramp (the tenth
    percentile of its cells' levels: not one stray cell's)."""
    spec = a.grid.spec
    size = spec.shape[0] * spec.shape[1]
    flat, inside = spec.cells(pts[:, :2])
    med, _ = medians(flat[inside], pts[inside, 2], size)
    med = med.reshape(spec.shape)
    walk = a.grid.cells == WALKABLE
    low = mask & (np.nan_to_num(med, nan=0.0) < -fp.min_step_m)
    if low.sum() < 3:
        return None
    side = low & grow(walk & ~mask, 1)
    cells = [np.argwhere(side)] if side.sum() >= 3 else []
    if not going_down:
        edge = edge_cells(low, walk, spec, a.grid.cells)
        if len(edge) >= 2:
            cells.append(edge)
    if not cells:
        return None
    at = np.concatenate(cells)
    depth = med[at[:, 0], at[:, 1]]
    depth = depth[np.isfinite(depth)]
    # near the deepest, but not one stray cell's
    height = float(np.percentile(depth if len(depth) else med[low], 10))
    return FloorHazard(down_type(height, fp), at, height, {"beside": "ramp"})


def _continuous(along: np.ndarray, bin_m: float = 0.05, max_empty: float = 0.25) -> bool:
    """Whether a sloped plane's returns cover its length along the slope without gaps, as a
    ramp's do; a plane through a flight's nosings holds strips a tread apart."""
    if len(along) == 0:
        return False
    b = np.floor((along - along.min()) / bin_m).astype(np.int64)
    occupied = np.bincount(b) > 0
    return bool(np.mean(~occupied) <= max_empty)
