"""Hazards of the floor itself: steps, stairs, drop-offs and ramps.

Every return is binned into the floor map's cells in the user frame. Cells whose returns lie
below the floor form *lower* regions (a step down, a stairwell, the road beyond a kerb); cells
with no floor whose returns stand a little above it form *raised* regions (a platform, stairs
going up). Each region's distinct surface levels tell a step (one level) from stairs (two or
more levels a consistent rise apart). An unknown stretch right after a floor edge, with no
return at any height, is a possible drop. Ramps are the sloped planes beside the floor.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.grid import UNKNOWN, WALKABLE
from app.analysis.result import Analysis
from app.config import AnalysisConfig
from app.understanding.params import FloorHazardParams, detector_params
from app.understanding.regions import cell_outline, cell_stats, components, grow, zbuffer
from app.vocabulary import HazardType


@dataclass
class FloorHazard:
    """A hazard found in the floor map, before ids and severity are given."""

    type: HazardType
    cells: np.ndarray          # (K, 2) row, col
    height: float
    extra: dict


def _medians(flat: np.ndarray, h: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-cell median of ``h`` and the count, for the cells ``flat``."""
    n = np.bincount(flat, minlength=size)
    med = np.full(size, np.nan)
    if len(flat) == 0:
        return med, n
    # the values sorted within each cell: a quick sort of the values, then a stable one of
    # the cells (as a lexical sort orders them, but faster)
    order = np.argsort(h)
    order = order[np.argsort(flat[order], kind="stable")]
    f, v = flat[order], h[order]
    starts = np.flatnonzero(np.r_[True, f[1:] != f[:-1]])
    counts = np.diff(np.r_[starts, len(f)])
    med[f[starts]] = v[starts + counts // 2]
    return med, n


def levels(values: np.ndarray, weights: np.ndarray, gap: float = 0.04,
           min_share: float = 0.06, min_cells: int | None = None) -> list[float]:
    """Distinct surface levels among per-cell heights: weighted medians of tight groups that
    hold ``min_share`` of the weight or at least ``min_cells`` cells (a small deep well in a
    large sunken floor is a level of its own)."""
    if len(values) == 0:
        return []
    order = np.argsort(values)
    v, w = values[order], weights[order]
    cuts = np.flatnonzero(np.diff(v) > gap) + 1
    out = []
    total = w.sum()
    for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(v)], strict=True):
        share = w[a:b].sum() / total
        if (share >= min_share and b - a >= 2) or (min_cells is not None and b - a >= min_cells):
            cw = np.cumsum(w[a:b])
            out.append(float(v[a:b][np.searchsorted(cw, cw[-1] / 2)]))
    return out


def peak_levels(values: np.ndarray, weights: np.ndarray, bin_m: float = 0.02,
                min_share: float = 0.05) -> list[float]:
    """Surface levels as the peaks of a weighted height histogram: treads stand out even when
    riser cells fill the heights between them (where :func:`levels`' gaps disappear)."""
    if len(values) == 0:
        return []
    lo = float(values.min())
    idx = ((values - lo) / bin_m).astype(int)
    hist = np.bincount(idx, weights=weights)
    smooth = np.convolve(hist, [0.25, 0.5, 0.25], mode="same")
    total = smooth.sum()
    peaks = [i for i in range(len(smooth))
             if smooth[i] >= min_share * total
             and smooth[i] >= (smooth[i - 1] if i > 0 else 0)
             and smooth[i] > (smooth[i + 1] if i + 1 < len(smooth) else 0)]
    return [lo + (i + 0.5) * bin_m for i in peaks]


def _stairs(lv: list[float], p: FloorHazardParams,
            hidden_first: bool = False) -> tuple[int, float] | None:
    """Steps and rise when the levels (ordered away from the floor) form a flight.

    A level may be hidden behind the tread in front of it, so the rises between the levels
    seen must be whole multiples (within a fifth) of one rise in ``rise_min_m``..``rise_max_m``.
    """
    if len(lv) < 2:
        return None
    rises = np.abs(np.diff(np.r_[0.0, lv]))
    single = rises[(rises >= p.rise_min_m) & (rises <= p.rise_max_m)]
    if len(single) == 0:
        return None
    rise = float(np.median(single))
    ratio = rises / rise
    inner = ratio[1:]               # the first riser may be partly hidden: judge by the rest
    if np.any(np.abs(inner - np.round(inner)) > 0.2) or np.any(np.round(inner) < 1):
        return None
    # the first riser may be partly hidden; with ``hidden_first`` (four levels or more) whole
    # lower treads may be hidden behind something, so it may be a whole number of rises
    if ratio[0] < 0.5 or (ratio[0] > 1.6 and not (
            hidden_first and len(lv) >= 4 and abs(ratio[0] - round(ratio[0])) <= 0.3)):
        return None
    return int(round(abs(lv[-1]) / rise)), rise


@dataclass(frozen=True)
class Flight:
    """A flight of stairs read from its profile: ``steps``, the median ``rise`` (metres), the
    distance along the profile of its ``first_riser``, the height of its ``top`` tread."""

    steps: int
    rise: float
    first_riser: float
    top: float


def profile_levels(s: np.ndarray, z: np.ndarray, bin_m: float = 0.02, flat_m: float = 0.025,
                   min_n: int = 4, same_m: float = 0.03) -> list[tuple[float, float, int, bool,
                                                                        bool]]:
    """The surfaces along a profile: returns at distance ``s`` and height ``z``, binned every
    ``bin_m``; a bin whose middle half of heights spreads less than ``flat_m`` is a tread (its
    median), any other a riser or clutter (its top, the 90th percentile). Neighbouring bins of
    alike level are one surface.

    Returns:
        ``(start, level, bins, flat, gap_before)`` per surface, nearest first: where it starts,
        its median level, how many bins, whether any bin is flat, and whether empty bins come
        before it (a riser seen from below, its tread hidden).
    """
    if len(s) == 0:
        return []
    s0 = float(s.min())
    b = np.floor((s - s0) / bin_m).astype(np.int64)
    order = np.lexsort((z, b))
    b, zs = b[order], z[order]
    starts = np.flatnonzero(np.r_[True, b[1:] != b[:-1]])
    n = np.diff(np.r_[starts, len(b)])

    def q(f: float) -> np.ndarray:
        return zs[starts + np.minimum((n * f).astype(np.int64), n - 1)]

    keep = n >= min_n
    if not keep.any():
        return []
    bins = b[starts][keep]
    flat = ((q(0.75) - q(0.25)) < flat_m)[keep]
    lvl = np.where(flat, q(0.5)[keep], q(0.9)[keep])
    new = np.r_[True, (np.diff(bins) > 1) | (np.abs(np.diff(lvl)) >= same_m)]
    gid = np.cumsum(new) - 1
    first = np.flatnonzero(new)
    count = np.bincount(gid)
    med = np.array([np.median(lvl[gid == g]) for g in range(len(first))])
    anyflat = np.bincount(gid, weights=flat.astype(float)) > 0
    gap = np.r_[True, np.diff(bins)[first[1:] - 1] > 1]
    return [(s0 + float(bins[i]) * bin_m, float(m), int(c), bool(f), bool(g))
            for i, m, c, f, g in zip(first, med, count, anyflat, gap, strict=True)]


def flight(s: np.ndarray, z: np.ndarray, sensor_height: float, p: FloorHazardParams,
           same_m: float = 0.03, consistent: float = 0.35) -> Flight | None:
    """The longest flight of consistent riser and tread pairs in a profile, or None.

    From a tread one rise above the local floor, each next step must rise
    ``rise_min_m``..``rise_max_m`` over a run of ``run_min_m``..``run_max_m`` and, from the
    third, stay within ``consistent`` (a share) of the median rise and run so far. A step
    needs its tread seen (two flat bins), except from the third on, where a riser alone will
    do (treads at or above the sensor's eye hide and only their risers show). What breaks
    the pattern (edge points, a rail, clutter) is passed over; no step within a run's length
    ends the flight, so the background above the top tread adds nothing.
    """
    ev = profile_levels(s, z, same_m=same_m)
    best: Flight | None = None
    for i, (s0, l0, nb0, f0, _) in enumerate(ev):
        floor = next((e[1] for e in ev[:i][::-1] if abs(e[1]) < same_m), 0.0)
        if not (f0 and nb0 >= 2 and p.rise_min_m <= l0 - floor <= p.rise_max_m):
            continue
        # risers where the surfaces change level (midway across what hides the change)
        at, rises, cur, cur_end = [s0], [l0 - floor], l0, s0 + nb0 * 0.02
        for s1, l1, nb1, f1, _ in ev[i + 1:]:
            if abs(l1 - cur) < same_m:
                cur_end = max(cur_end, s1 + nb1 * 0.02)
                continue
            seen = f1 and nb1 >= 2
            # a tread seen starts past its riser, by what hides the change; a riser alone
            # (its tread hidden at or above the sensor's eye) is where it starts
            riser = (cur_end + s1) / 2.0 if seen else s1
            r, run = l1 - cur, riser - at[-1]
            hidden = not seen and len(rises) >= 2
            # the first tread's near edge may hide behind the floor's cells: no least run
            ok = (p.rise_min_m <= r <= p.rise_max_m and run <= p.run_max_m
                  and (len(at) == 1 or run >= p.run_min_m) and (seen or hidden))
            if ok and len(rises) >= 2:
                mr = float(np.median(rises))
                ok = abs(r - mr) <= consistent * mr
                if ok and len(at) >= 4:
                    mrun = float(np.median(np.diff(at[1:])))
                    ok = abs(run - mrun) <= consistent * 1.3 * mrun
            if ok:
                at.append(riser)
                rises.append(r)
                cur, cur_end = l1, s1 + nb1 * 0.02
            elif s1 - at[-1] > p.run_max_m:
                break
        if best is None or len(at) > best.steps:
            best = Flight(len(at), float(np.median(rises)), at[0], cur)
    return best


def _region_profile(region: np.ndarray, spec, pts: np.ndarray, flat: np.ndarray,
                    inside: np.ndarray, keep: np.ndarray,
                    half_width_m: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The returns over a region's cells as a profile up the flight: distance along its
    uphill direction (a plane fitted to the returns; the line of sight to the region's
    nearest cell when they are level) and height, within ``half_width_m`` of the line
    through the region's middle."""
    gx, gy = spec.centers()
    d = np.hypot(gx, gy)
    r, c = np.unravel_index(np.argmin(np.where(region, d, np.inf)), region.shape)
    axis = np.array([gx[r, c], gy[r, c]]) / max(float(d[r, c]), 1e-9)
    sel = inside & keep & region.ravel()[np.where(inside, flat, 0)]
    xy, z = pts[sel, :2], pts[sel, 2]
    if len(xy) < 20:
        return np.zeros(0), np.zeros(0)
    middle = xy.mean(axis=0)
    coef = np.linalg.lstsq(np.c_[xy - middle, np.ones(len(xy))], z, rcond=None)[0]
    if np.hypot(coef[0], coef[1]) > 0.05:             # steeper than 1 in 20: a flight's way
        axis = coef[:2] / np.hypot(coef[0], coef[1])
    rel = xy - middle
    near = np.abs(rel @ np.array([-axis[1], axis[0]])) < half_width_m
    return rel[near] @ axis, z[near]


def _edge_cells(region: np.ndarray, walkable: np.ndarray, spec,
                cells_grid: np.ndarray | None = None) -> np.ndarray:
    """The unknown cells between the user's floor and a lower region: where the floor ends.

    Along the line from the user to each of the region's nearest cells, the cells after the
    last walkable one belong to the hazard, so that its nearest point is the floor's edge.
    """
    if cells_grid is None:
        cells_grid = np.where(walkable, WALKABLE, UNKNOWN).astype(np.uint8)
    cells = np.argwhere(region)
    gx, gy = spec.centers()
    d = np.hypot(gx[region], gy[region])
    near = cells[np.argsort(d)[: max(1, min(len(d), 12))]]
    out = []
    res = spec.resolution
    for r, c in near:
        x, y = gx[r, c], gy[r, c]
        dist = float(np.hypot(x, y))
        t = np.linspace(0.0, 1.0, max(2, int(dist / (res / 2))))
        rr = np.floor((y * t - spec.origin[1]) / res).astype(int)
        cc = np.floor((x * t - spec.origin[0]) / res).astype(int)
        ok = (rr >= 0) & (rr < spec.shape[0]) & (cc >= 0) & (cc < spec.shape[1])
        rr, cc = rr[ok], cc[ok]
        # back from the region toward the user, over unknown cells only: an obstacle or the
        # floor on the way ends the edge's shadow
        unknown = cells_grid[rr, cc] == UNKNOWN
        stop = np.flatnonzero(~unknown[:-1])
        if len(stop) == 0 or not walkable[rr[stop[-1]], cc[stop[-1]]]:
            continue
        last = int(stop[-1])
        seg = np.stack([rr[last + 1:], cc[last + 1:]], axis=1)
        if len(seg):
            out.append(seg)
    return np.unique(np.concatenate(out), axis=0) if out else np.zeros((0, 2), dtype=int)


def _touching(region: np.ndarray, target: np.ndarray) -> bool:
    """Whether a region of cells touches (8-neighbours) any target cell."""
    return bool((grow(region, 1) & target).any())


def detect_floor_hazards(a: Analysis, cfg: AnalysisConfig) -> None:
    """Find steps, stairs, drop-offs and ramps; store them in ``a.context['floor_hazards']``."""
    grid = a.grid
    spec = grid.spec
    size = spec.shape[0] * spec.shape[1]
    assert a.full_user_points is not None       # the pipeline sets it before detectors
    p = detector_params(cfg).floor_hazards
    # only returns below the highest height any rule reads (the ceiling's and the upper
    # walls' are many and tell nothing here)
    top = max(p.ceiling_free_m, cfg.z_max_m, p.raised_band_m, 0.5)
    sub = np.flatnonzero(a.full_user_points[:, 2] < top)
    pts = a.full_user_points[sub]
    flat, inside = spec.cells(pts[:, :2])
    h = pts[:, 2]
    tol = cfg.floor_tolerance_m
    found: list[FloorHazard] = []
    claimed = np.zeros(spec.shape, dtype=bool)

    ramps = _ramps(a, cfg, p, claimed, pts, flat, inside)
    found += ramps

    # lower regions: cells whose returns lie below the floor; near ones merged into one
    below = inside & (h < -tol) & (h > -5.0)
    med_below, n_below = _medians(flat[below], h[below], size)
    _, _, sd_below = cell_stats(flat[below], h[below], size)
    floor_n = grid.floor.ravel()
    lower = ((n_below >= 2) & (n_below > floor_n)).reshape(spec.shape) & ~claimed
    walkable = grid.cells == WALKABLE
    labels, count = components(grow(lower, p.merge_cells) & ~walkable, diagonal=True)
    for k in range(count):
        region = (labels == k) & lower
        if region.sum() < 3:
            continue
        touches = _touching(grow(region, p.merge_cells), walkable)
        idx = np.flatnonzero(region.ravel())
        use = idx[sd_below[idx] < p.flat_sd_m]          # horizontal surfaces only, no faces
        if len(use) < 2:
            continue
        lv = sorted(levels(med_below[use], n_below[use].astype(float), min_cells=6),
                    reverse=True)
        if not lv or abs(lv[0]) < p.min_step_m:
            continue
        if not touches and (abs(lv[-1]) < p.deep_m or region.sum() < 10):
            continue
        edge = _edge_cells(region, walkable, spec, grid.cells)
        cells = np.concatenate([np.argwhere(region), edge])
        st = _stairs(lv, p)
        if st is not None:
            steps, rise = st
            found.append(FloorHazard("stairs_down", cells, -steps * rise,
                                     {"steps": steps, "rise": round(rise, 3)}))
        elif len(lv) >= 2 and lv[0] - lv[-1] >= p.min_step_m:
            # a lower floor with a deeper drop in it (a sunken area with a stairwell): one
            # hazard at each edge, each as deep as its own level
            med = med_below.reshape(spec.shape)
            deep = region & (med < lv[0] - 0.05)
            shallow = np.concatenate([np.argwhere(region & ~deep), edge])
            found.append(FloorHazard(_down_type(lv[0], p), shallow, lv[0], {}))
            found.append(FloorHazard(_down_type(lv[-1], p), np.argwhere(deep), lv[-1],
                                     {"below": round(lv[0], 3)}))
        else:
            found.append(FloorHazard(_down_type(lv[-1], p), cells, lv[-1], {}))
        claimed[cells[:, 0], cells[:, 1]] = True

    found = _merge_lower(found, spec.shape)

    # raised regions: no floor, returns a little above it (walls' own returns left out)
    band = inside & (h > cfg.obstacle_min_height_m) & (h <= p.raised_band_m)
    on_walls = _on_walls(a, cfg, band, sub)
    band &= ~on_walls
    med_up, n_up = _medians(flat[band], h[band], size)
    _, _, sd_up = cell_stats(flat[band], h[band], size)
    raised_top = np.full(spec.shape, np.nan)
    # first the cells with ``stairs_returns`` such returns (stairs and platforms), then the
    # sparser ones left, with ``raised_returns`` (platforms only: a platform's top seen at a
    # grazing angle holds few returns a cell, too few to tell treads)
    for need, stairs_too in ((p.stairs_returns, True), (p.raised_returns, False)):
        if not stairs_too and need >= p.stairs_returns:
            break
        _raised_regions(a, cfg, p, need, stairs_too, found, claimed, raised_top, pts, flat,
                        inside, sub, band, on_walls, med_up, n_up, sd_up)

    if a.context.get("setting") == "outdoors":
        # outdoors the ground tilts: steps are measured across their edges, not against the
        # floor plane (whose lower parts are no step but the road's slope)
        kerbs = _kerbs(a, p, flat, inside, h)
        # a step is the kerb it lies at only when both go the same way (a sunken area's far
        # edge, a kerb up out of it, leaves its near edge a step down)
        kerb_cells = {"step_up": np.zeros(spec.shape, dtype=bool),
                      "step_down": np.zeros(spec.shape, dtype=bool)}
        for f in kerbs:
            claimed[f.cells[:, 0], f.cells[:, 1]] = True
            kerb_cells[f.type][f.cells[:, 0], f.cells[:, 1]] = True
        near_kerb = {k: grow(v, 3) for k, v in kerb_cells.items()}
        found = [f for f in found if f.type not in ("step_up", "step_down")
                 or (not near_kerb[f.type][f.cells[:, 0], f.cells[:, 1]].any()
                     and not _is_slope(a, f, walkable, flat, inside, h, p))]
        found += kerbs
    # a flight is not also a ramp: sloped planes through it are its nosings
    flights = np.zeros(spec.shape, dtype=bool)
    for f in found:
        if f.type in ("stairs_up", "stairs_down"):
            flights[f.cells[:, 0], f.cells[:, 1]] = True
    near_steps = grow(flights, 2)
    found = [f for f in found if not f.type.startswith("ramp")
             or not near_steps[f.cells[:, 0], f.cells[:, 1]].any()]
    found += _possible_drops(a, p, claimed, flat, inside, h)
    a.context["floor_hazards"] = found
    a.context["structure_cells"] = claimed
    a.context["raised_top"] = raised_top


def _raised_regions(a: Analysis, cfg: AnalysisConfig, p: FloorHazardParams, need: int,
                    stairs_too: bool, found: list[FloorHazard], claimed: np.ndarray,
                    raised_top: np.ndarray, pts: np.ndarray, flat: np.ndarray,
                    inside: np.ndarray, sub: np.ndarray, band: np.ndarray, on_walls: np.ndarray,
                    med_up: np.ndarray, n_up: np.ndarray, sd_up: np.ndarray) -> None:
    """Stairs up (with ``stairs_too``) and platforms among the cells with no floor and at
    least ``need`` returns a little above it; adds them to ``found``, their cells to
    ``claimed`` and their top to ``raised_top``; ``on_walls`` gains the tests it needs."""
    spec = a.grid.spec
    res = spec.resolution
    h = pts[:, 2]
    tol = cfg.floor_tolerance_m
    floor_n = a.grid.floor.ravel()
    raised = ((n_up >= need) & (floor_n == 0)).reshape(spec.shape) & ~claimed
    # the raised regions' profiles need the rest of their returns tested too
    on_walls |= _on_walls(a, cfg, inside & raised.ravel()[np.where(inside, flat, 0)]
                          & (h > -tol) & (h <= cfg.z_max_m) & ~band & ~on_walls, sub)
    labels, count = components(grow(raised, 1), diagonal=False)   # bridge one-cell gaps
    for k in range(count):
        region = (labels == k) & raised
        area = region.sum() * res * res
        if area < p.min_raised_area_m2:
            continue
        rows, cols = np.nonzero(region)
        if min(np.ptp(rows), np.ptp(cols)) + 1 < 0.5 / res:
            continue
        idx = np.flatnonzero(region.ravel())
        # treads (flat cells) tell the levels; riser cells spread over a rise
        flat_idx = idx[sd_up[idx] < p.flat_sd_m]
        lv = sorted(levels(med_up[idx], n_up[idx].astype(float)))
        st = _stairs(lv, p)
        if st is None:
            for alt in (levels(med_up[flat_idx], n_up[flat_idx].astype(float))
                        if len(flat_idx) >= 3 else [],
                        peak_levels(med_up[idx], n_up[idx].astype(float))):
                alt_st = _stairs(sorted(alt), p, hidden_first=True)
                if alt_st is not None:
                    lv, st = sorted(alt), alt_st
                    break
        cells = np.argwhere(region)
        # stairs only from consistent riser and tread pairs along the flight's profile
        ps, pz = _region_profile(region, spec, pts, flat, inside,
                                 (h > -tol) & (h <= cfg.z_max_m) & ~on_walls) \
            if stairs_too else (np.zeros(0), np.zeros(0))
        fl = flight(ps, pz, a.floor.offset, p) if stairs_too and (st is not None
                                                                   or len(lv) >= 2) else None
        if fl is not None and fl.steps >= 2:
            # the first riser stands on floor cells: those just before the flight that hold
            # returns of its height as well belong to it
            riser = grow(region, 2) & ~region & (n_up.reshape(spec.shape) >= 3) & ~claimed
            cells = np.concatenate([cells, np.argwhere(riser)])
            found.append(FloorHazard("stairs_up", cells, fl.top,
                                     {"steps": fl.steps, "rise": round(fl.rise, 3)}))
            claimed |= region
            raised_top[region] = fl.top
        elif lv:
            # a platform: most of the region at one level, the lowest that holds most of it
            # (things may stand on it; the top of its face lies a little lower), no higher
            # than ``max_step_up_m``, or than ``platform_max_m`` when it is wider both ways
            # than ``platform_min_m`` (no furniture is that large and that low)
            top = next((v for v in lv if np.mean(np.abs(med_up[idx] - v) < 0.05) >= 0.6),
                       None)
            wide = (min(np.ptp(rows), np.ptp(cols)) + 1) * res >= p.platform_min_m
            if top is not None and (top <= p.max_step_up_m
                                    or (wide and top <= p.platform_max_m)):
                found.append(FloorHazard("step_up", cells, top, {}))
                claimed |= region
                raised_top[region] = top


DOWN_RANK = {"step_down": 0, "stairs_down": 1, "drop_off": 2}


def _down_type(height: float, p: FloorHazardParams) -> HazardType:
    """A step down up to ``max_step_up_m`` deep, deeper a drop-off."""
    return "step_down" if abs(height) <= p.max_step_up_m else "drop_off"


def _merge_lower(found: list[FloorHazard], shape: tuple[int, int]) -> list[FloorHazard]:
    """One hazard for one edge: lower regions within a metre of each other are merged (the
    more dangerous type and the deeper height win)."""
    lower = [h for h in found if h.type in DOWN_RANK]
    rest = [h for h in found if h.type not in DOWN_RANK]
    merged: list[FloorHazard] = []
    for h in sorted(lower, key=lambda h: -len(h.cells)):
        mask = np.zeros(shape, dtype=bool)
        mask[h.cells[:, 0], h.cells[:, 1]] = True
        near = grow(mask, 10)
        for m in merged:
            alike = abs(m.height - h.height) <= 0.08 or m.extra.get("possible") \
                or h.extra.get("possible")
            if alike and near[m.cells[:, 0], m.cells[:, 1]].any():
                m.cells = np.unique(np.concatenate([m.cells, h.cells]), axis=0)
                if DOWN_RANK[h.type] > DOWN_RANK[m.type]:
                    m.type, m.extra = h.type, h.extra
                m.height = min(m.height, h.height) if m.type != "stairs_down" else m.height
                break
        else:
            merged.append(h)
    return rest + merged


def _on_walls(a: Analysis, cfg: AnalysisConfig, which: np.ndarray,
              sub: np.ndarray) -> np.ndarray:
    """Which of the returns ``sub`` (indices into all) lie on a wall's plane, tested among
    ``which`` (a mask of them; the others are left False)."""
    on = np.zeros(len(sub), dtype=np.bool_)
    sensor = a.context.get("full_sensor_points")
    if sensor is None:
        return on
    # every plane of a wall: parallel faces within a wall's thickness are merged into one wall
    structural = sorted({k for w in a.walls for k in (w.planes or (w.plane,))}
                        | {k for k, r in enumerate(a.roles) if r == "ceiling"})
    idx = np.flatnonzero(which)
    if not structural or len(idx) == 0:
        return on
    normals = np.stack([a.planes[k].normal for k in structural], axis=1)
    offsets = np.array([a.planes[k].offset for k in structural])
    on[idx] = (np.abs(sensor[sub[idx]] @ normals + offsets)
               < cfg.ransac_distance_m).any(axis=1)
    return on


def _ramps(a: Analysis, cfg: AnalysisConfig, fp: FloorHazardParams, claimed: np.ndarray,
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
        if not _touching(mask, a.grid.cells == WALKABLE):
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
    med, _ = _medians(flat[inside], pts[inside, 2], size)
    med = med.reshape(spec.shape)
    walk = a.grid.cells == WALKABLE
    low = mask & (np.nan_to_num(med, nan=0.0) < -fp.min_step_m)
    if low.sum() < 3:
        return None
    side = low & grow(walk & ~mask, 1)
    cells = [np.argwhere(side)] if side.sum() >= 3 else []
    if not going_down:
        edge = _edge_cells(low, walk, spec, a.grid.cells)
        if len(edge) >= 2:
            cells.append(edge)
    if not cells:
        return None
    at = np.concatenate(cells)
    depth = med[at[:, 0], at[:, 1]]
    depth = depth[np.isfinite(depth)]
    # near the deepest, but not one stray cell's
    height = float(np.percentile(depth if len(depth) else med[low], 10))
    return FloorHazard(_down_type(height, fp), at, height, {"beside": "ramp"})


def _shifted(a: np.ndarray, dr: int, dc: int, fill: float) -> np.ndarray:
    """``a`` read at each cell's neighbour ``(row + dr, col + dc)`` (``fill`` off the grid)."""
    rows, cols = a.shape
    out = np.full(a.shape, fill, dtype=np.result_type(a.dtype, type(fill)))
    out[max(-dr, 0):rows - max(dr, 0), max(-dc, 0):cols - max(dc, 0)] = \
        a[max(dr, 0):rows + min(dr, 0), max(dc, 0):cols + min(dc, 0)]
    return out




def _kerbs(a: Analysis, p: FloorHazardParams, flat: np.ndarray, inside: np.ndarray,
           h: np.ndarray) -> list[FloorHazard]:
    """Kerbs and steps of real ground, measured across their edge from the local ground on
    each side (a tilted road or pavement, not the floor plane): for every cell and each of
    four directions, the returns of the two cells before it and of two cells beyond the
    next must each lie flat (within ``kerb_side_sd_m``); their mean heights then differ by the
    kerb's height. A slope changes little across a cell and makes no such edge.
    """
    spec = a.grid.spec
    size = spec.shape[0] * spec.shape[1]
    near_ground = inside & (np.abs(h) < 0.5)
    n, mean, sd = cell_stats(flat[near_ground], h[near_ground], size)
    n = n.reshape(spec.shape)
    s1 = np.nan_to_num(mean * n.ravel()).reshape(spec.shape)
    s2 = np.nan_to_num((sd * sd + mean * mean) * n.ravel()).reshape(spec.shape)
    g = mean.reshape(spec.shape)
    gx, gy = spec.centers()
    dist = np.hypot(gx, gy)
    sensor_h = float(a.floor.offset)
    # where the ground is seen densely (most cells around hold returns) a gap is a shadow;
    # where it is seen in rings (a lidar far off) gaps are the rings' own
    seen = (n > 0).astype(float)
    dense = sum(_shifted(seen, dr, dc, 0.0) for dr in range(-2, 3) for dc in range(-2, 3)) \
        >= 0.5 * 25
    side_cells = max(1, int(round(p.kerb_side_m / spec.resolution)))
    edges = np.zeros(spec.shape, dtype=bool)
    jump = np.full(spec.shape, np.nan)

    cache: dict[tuple[int, int, int, int], np.ndarray] = {}

    def at(which: int, dr: int, dc: int, k: int) -> np.ndarray:
        key = (which, dr, dc, k)
        if key not in cache:
            src, fill = ((n, 0.0), (s1, 0.0), (s2, 0.0), (g, np.nan))[which]
            cache[key] = _shifted(src, k * dr, k * dc, fill)
        return cache[key]

    def side(dr: int, dc: int, ks: range) -> tuple[Any, Any, Any]:   # three arrays
        nn = sum(at(0, dr, dc, k) for k in ks)
        ss = sum(at(1, dr, dc, k) for k in ks)
        qq = sum(at(2, dr, dc, k) for k in ks)
        with np.errstate(invalid="ignore", divide="ignore"):
            m = ss / nn
            return nn, m, np.sqrt(np.maximum(qq / nn - m * m, 0.0))

    for (dr, dc), gap, far in itertools.product(((0, 1), (1, 0), (1, 1), (1, -1)),
                                                 range(p.kerb_shadow_cells + 1), (True, False)):
        # the lower side may lie in the step's shadow for a few cells: skip them
        ga, gb = (0, gap) if far else (gap, 0)
        away = np.sign(dr * gy + dc * gx)              # +1 where the direction leads away
        a0, a1 = -side_cells + 1 - ga, -ga             # side A: cells a0..a1
        b0, b1 = 2 + gb, side_cells + 1 + gb           # side B: cells b0..b1
        na, ma, va = side(dr, dc, range(a0, a1 + 1))
        nb, mb, vb = side(dr, dc, range(b0, b1 + 1))
        # beyond each side, what is seen stays at that side's level: a slope (or a lidar's
        # rings on it, seen across the gaps between them) keeps changing
        nc, mc, _ = side(dr, dc, range(b1 + 1, b1 + 1 + p.kerb_beyond_cells))
        nd, md, _ = side(dr, dc, range(a0 - p.kerb_beyond_cells, a0))
        # what lies between is unseen (a shadow), or is the one cell of the step's face
        between = sum((at(0, dr, dc, k) for k in range(a1 + 1, b0)), np.zeros(spec.shape))
        mid_n, mid_m = at(0, dr, dc, 1), at(3, dr, dc, 1)
        mid_sd = np.sqrt(np.maximum(np.nan_to_num(at(2, dr, dc, 1) / np.maximum(mid_n, 1)
                                                  - mid_m * mid_m), 0.0))
        with np.errstate(invalid="ignore"):
            j = mb - ma
            # each side's own tilt, carried across the edge: a slope explains its change
            tilt = (np.nan_to_num(at(3, dr, dc, a1) - at(3, dr, dc, a0))
                    + np.nan_to_num(at(3, dr, dc, b1) - at(3, dr, dc, b0)))
            carried = tilt / 2.0 / max(side_cells - 1, 1) * (b0 + b1 - a0 - a1) / 2.0
            good = ((na >= 2) & (nb >= 2) & (va < p.kerb_side_sd_m) & (vb < p.kerb_side_sd_m)

                    & ((nc == 0) | (np.abs(mc - mb) < 0.35 * np.abs(j)))
                    & ((nd == 0) | (np.abs(md - ma) < 0.35 * np.abs(j)))
                    & (np.abs(j) >= p.min_step_m) & (np.abs(j) <= p.max_step_up_m)
                    & (np.abs(carried) < 0.5 * np.abs(j))
                    & ((between == 0) | (gap == 0)))
            if gap > p.kerb_gap_cells:
                # across a wider unseen stretch only a shadow: behind a step down, on its
                # far, lower side, about as long as the step casts it from the sensor's
                # height (a wider gap, say between a lidar's rings, shows no step)
                cast = dist * np.abs(j) / np.maximum(sensor_h - np.abs(j), 0.1)
                good &= (j * away < 0) & (gap * spec.resolution <= 1.5 * cast
                                          + spec.resolution) & dense
            if gap == 0:
                # sharp: the one cell between is unseen, holds the face (its returns spread
                # over the rise) or lies at one side's level; a slope's lies halfway, flat
                level = np.minimum(np.abs(mid_m - ma), np.abs(mid_m - mb))
                good &= ((mid_n == 0) | (mid_sd >= 0.25 * np.abs(j))
                         | (np.nan_to_num(level, nan=0.0) <= 0.25 * np.abs(j)))
        # the edge is the cell beside the higher side; its height is signed going away
        # from the user
        k = np.where(j > 0, 1 + gb, -ga)
        for kk in np.unique(k[good]) if good.any() else []:
            sel = good & (k == kk)
            mid = _shifted(sel, -int(kk) * dr, -int(kk) * dc, False).astype(bool)
            signed = _shifted(np.where(sel, j * away, np.nan), -int(kk) * dr, -int(kk) * dc,
                              np.nan)
            jump = np.where(mid & ~edges, signed, jump)
            edges |= mid
    edges &= dist <= p.kerb_range_m
    labels, count = components(edges, diagonal=True)
    out = []
    walkable = a.grid.cells == WALKABLE
    sizes = np.bincount(labels[labels >= 0], minlength=count)
    for lab in np.flatnonzero(sizes >= p.kerb_min_cells):
        region = labels == lab
        rc = np.argwhere(region).astype(float)
        spread = np.sqrt(np.linalg.eigvalsh(np.cov((rc - rc.mean(axis=0)).T)))
        if spread[0] > p.kerb_width_cells or spread[1] * 3.5 < p.kerb_min_cells:
            continue                        # a kerb is a line at least kerb_min_cells long
        if np.mean(n[region] > 0) < p.kerb_seen_share:
            continue                        # measured across unseen ground: no edge seen
        js = jump[region]
        js = js[np.isfinite(js)]
        up, down = int((js > 0).sum()), int((js < 0).sum())
        if max(up, down) < 0.8 * len(js):
            continue                        # rises and falls mixed: rough ground, no kerb
        height = float(np.median(js[js > 0] if up > down else js[js < 0]))
        if np.subtract(*np.percentile(np.abs(js), [75, 25])) > 0.03:
            continue                        # no one height along it
        # its cells: the edge off the walkable floor (the face, the shadow), so that the map
        # keeps the pavement up to it walkable
        off = region & ~walkable
        cells = np.argwhere(off if off.sum() >= 3 else region)
        out.append(FloorHazard("step_up" if height > 0 else "step_down", cells, height,
                               {"kerb": True}))
    return out


def _is_slope(a: Analysis, f: FloorHazard, walkable: np.ndarray, flat: np.ndarray,
              inside: np.ndarray, h: np.ndarray, p: FloorHazardParams) -> bool:
    """Whether a step found against the floor plane is the ground's own slope: across the
    region's edge, the local ground on its two sides (seen within two cells) differs by less
    than ``min_step_m`` / 2. Where the edge cannot be measured (the lower side hidden) it is
    kept: a missed drop is the worst error there is."""
    spec = a.grid.spec
    near = inside & (np.abs(h) < 0.5)
    n, mean, _ = cell_stats(flat[near], h[near], spec.shape[0] * spec.shape[1])
    seen = (n >= 2).reshape(spec.shape)
    g = mean.reshape(spec.shape)
    mask = np.zeros(spec.shape, dtype=bool)
    mask[f.cells[:, 0], f.cells[:, 1]] = True
    inner = mask & ~walkable & grow(walkable, 2) & seen
    outer = walkable & grow(mask & ~walkable, 2) & seen
    if inner.sum() < 3 or outer.sum() < 3:
        return False
    return bool(abs(float(np.median(g[inner]) - np.median(g[outer]))) < p.min_step_m / 2)


def _continuous(along: np.ndarray, bin_m: float = 0.05, max_empty: float = 0.25) -> bool:
    """Whether a sloped plane's returns cover its length along the slope without gaps, as a
    ramp's do; a plane through a flight's nosings holds strips a tread apart."""
    if len(along) == 0:
        return False
    b = np.floor((along - along.min()) / bin_m).astype(np.int64)
    occupied = np.bincount(b) > 0
    return bool(np.mean(~occupied) <= max_empty)


def _seen_beyond(grid: Any, gx: np.ndarray, gy: np.ndarray, dist: np.ndarray,
                 cand: np.ndarray, gap_m: float, bins: int = 360) -> np.ndarray:
    """Whether anything was seen on the map farther along each candidate cell's bearing than
    the cell and a gap of ``gap_m`` beyond it (half a metre more): the beams went past there.

    Per one-degree bearing, the farthest cell with any return (floor, obstacle, wall)."""
    seen = (grid.cells != UNKNOWN).ravel()
    az = ((np.arctan2(gy, gx).ravel() + np.pi) * (bins / (2 * np.pi))).astype(np.int64) % bins
    far = np.zeros(bins)
    np.maximum.at(far, az[seen], dist.ravel()[seen])
    return far[az[cand]] > dist.ravel()[cand] + gap_m + 0.5


def _in_reach(a: Analysis, ground_m: np.ndarray) -> np.ndarray:
    """Whether floor at these level distances lies well within the sensor's reach (its range
    to that floor under nine tenths of the farthest return's): had the floor been there, the
    beams would have seen it. Beyond the reach, a floor ending is the view ending."""
    pts = a.user_points
    if pts is None or len(pts) == 0:
        return np.zeros(len(ground_m), dtype=bool)
    h = float(a.floor.offset) if a.floor is not None else 0.0     # the sensor's height
    sample = pts[:: max(1, len(pts) // 20000)]
    reach = float(np.percentile(np.hypot(np.hypot(sample[:, 0], sample[:, 1]),
                                         sample[:, 2] - h), 99.5))
    return np.hypot(ground_m, h) < 0.9 * reach


def _possible_drops(a: Analysis, p: FloorHazardParams, claimed: np.ndarray, flat: np.ndarray,
                    inside: np.ndarray, h: np.ndarray) -> list[FloorHazard]:
    """Floor edges followed, away from the scanner, by ``empty_run_cells`` cells with no return.

    Such an edge is a possible drop-off with evidence (may be urgent) when its lower level is
    seen (``"lower"``: returns ``lower_seen_m`` or more below the floor beyond the edge, such
    as a pit's far face whose bottom is hidden) or when the floor runs up to it (``"edge"``:
    ``runup_cells`` dense floor cells before it) and no floor is seen beyond it; otherwise the
    floor's returns are merely sparse or missing there: unknown floor (``"none"``, never
    urgent, and only within ``unknown_floor_range_m``). Its depth is not known (height 0).
    Only the floor cells in range are followed along their rays (a few thousand of the map's
    cells), and only the edges among them looked behind.
    """
    grid = a.grid
    spec = grid.spec
    size = spec.shape[0] * spec.shape[1]
    low = inside & (h < p.ceiling_free_m)
    deep = np.bincount(flat[inside & (h < -p.lower_seen_m) & (h > -5.0)], minlength=size)
    gx, gy = spec.centers()
    dist = np.hypot(gx, gy)
    walk = ((grid.cells == WALKABLE) & (dist <= p.drop_range_m) & (dist > 0.3)
            & ~grow(claimed, 2 * p.merge_cells))
    cand = np.flatnonzero(walk.ravel())
    if len(cand) == 0:
        return []
    # free: no return below the ceiling, unknown, not claimed by a hazard found already
    free = ((np.bincount(flat[low], minlength=size) == 0) & (grid.cells.ravel() == UNKNOWN)
            & ~claimed.ravel())
    cells_flat, floor_flat = grid.cells.ravel(), grid.floor.ravel()
    rows, cols = np.divmod(cand, spec.shape[1])
    ux, uy = gx.ravel()[cand] / dist.ravel()[cand], gy.ravel()[cand] / dist.ravel()[cand]

    def along(k: float, clip: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Flat index of the cell ``k`` cells along each candidate's ray, whether on the map."""
        r = np.round(rows + uy * k).astype(np.int64)
        c = np.round(cols + ux * k).astype(np.int64)
        ok = (r >= 0) & (r < spec.shape[0]) & (c >= 0) & (c < spec.shape[1])
        if clip:
            r, c = np.clip(r, 0, spec.shape[0] - 1), np.clip(c, 0, spec.shape[1] - 1)
        return r * spec.shape[1] + c, ok

    keep = np.ones(len(cand), dtype=bool)
    for k in range(1, p.empty_run_cells + 1):
        keep &= free[along(k)[0]]
    # an edge only where the sensor could have seen floor beyond it: something seen farther
    # along the same bearing (the beams went on past the gap), or the floor there well within
    # the sensor's reach. Where neither holds (a depth camera's 5 metres end there), the floor
    # merely ends in the sensor's view: no edge, no drop, no unknown floor
    gap_m = p.empty_run_cells * spec.resolution
    keep[keep] = (_seen_beyond(grid, gx, gy, dist, cand[keep], gap_m)
                  | _in_reach(a, dist.ravel()[cand[keep]] + gap_m))
    cand, rows, cols, ux, uy = cand[keep], rows[keep], cols[keep], ux[keep], uy[keep]
    # the floor running up to the edge: ``runup_cells`` cells before it, toward the user, all
    # floor with at least ``runup_returns`` returns each (sparse or patchy floor is no evidence)
    runup = np.ones(len(cand), dtype=bool)
    for k in range(1, p.runup_cells + 1):
        f = along(-k)[0]
        runup &= (cells_flat[f] == WALKABLE) & (floor_flat[f] >= p.runup_returns)
    # ... and no floor beyond it: floor seen again further along the beams means the gap is
    # missing returns (a dark patch, grazing beams), not a drop; returns well below the floor
    # there, before any floor, are the lower level itself
    lower = np.zeros(len(cand), dtype=bool)
    clear = np.ones(len(cand), dtype=bool)          # no floor seen yet along the ray
    for k in range(p.empty_run_cells + 1, p.empty_run_cells + p.beyond_cells + 1):
        f, ok = along(k, clip=False)
        f = np.clip(f, 0, size - 1)
        floor_seen = ok & (cells_flat[f] == WALKABLE)
        lower |= ok & (deep[f] >= 2) & clear
        clear &= ~floor_seen
        runup &= ~floor_seen
    edge = np.zeros(size, dtype=bool)
    edge[cand] = True
    at = np.full(size, -1, dtype=np.int64)
    at[cand] = np.arange(len(cand))
    zbuf = zbuffer(a)
    # a floor's edge seen at a grazing angle is ragged (its last returns scattered over a few
    # cells): edge cells up to ``edge_join_cells`` apart are one edge
    edge = edge.reshape(spec.shape)
    labels, count = components(grow(edge, p.edge_join_cells) if p.edge_join_cells else edge,
                               diagonal=True)
    labels = np.where(edge, labels, -1)
    out = []
    ang = np.arctan2(gy, gx)
    res = spec.resolution
    for k in range(count):
        region = labels == k
        if not region.any():
            continue
        # an edge across the rays at least 30 cm long; along them it is a shadow's side
        span = np.ptp(np.unwrap(np.sort(ang[region]))) * float(dist[region].mean())
        if span < 0.3:
            continue
        mine = at[np.flatnonzero(region.ravel())]
        # the hazard is the unknown band beyond the edge
        band = []
        for step in range(1, p.empty_run_cells + 1):
            rr = np.round(rows[mine] + uy[mine] * step).astype(int)
            cc = np.round(cols[mine] + ux[mine] * step).astype(int)
            band.append(np.stack([rr, cc], axis=1))
        far = band[-1]
        tx = spec.origin[0] + (far[:, 1] + 0.5) * res
        ty = spec.origin[1] + (far[:, 0] + 0.5) * res
        ground = np.stack([tx, ty, np.zeros_like(tx)], axis=1)
        if np.mean(zbuf.blocked(ground)) >= 0.5:     # a shadow: something stands in the way
            continue
        # the depth is not known: height 0 with "possible" set, said as a possible drop when
        # the floor runs up to the edge, else as unknown floor (never urgent: see severity)
        cells = np.concatenate(band)
        if np.mean(lower[mine]) >= p.runup_share:
            evidence = "lower"
        elif np.mean(runup[mine]) >= p.runup_share:
            evidence = "edge"
        elif float(dist[region].min()) <= p.unknown_floor_range_m:
            # no evidence of a drop: unknown floor, never urgent (a real drop seen only as
            # missing returns is still reported: a missed drop is the worst error there is)
            out.append(FloorHazard("drop_off", cells, 0.0, {"possible": True, "evidence": "none",
                                                           "unknown_floor": True}))
            continue
        else:
            continue
        out.append(FloorHazard("drop_off", cells, 0.0, {"possible": True, "evidence": evidence}))
    return out


def outline(h: FloorHazard, a: Analysis) -> np.ndarray:
    """The floor-plan polygon of a hazard's cells."""
    spec = a.grid.spec
    return cell_outline(h.cells, spec.origin, spec.resolution)
