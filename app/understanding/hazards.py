"""Hazard items of the scene model: position, region, signed height, severity; ``!`` cells."""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from app.analysis.geometry2d import nearest_in_polygon, placed
from app.analysis.grid import HAZARD
from app.analysis.result import Analysis
from app.config import AnalysisConfig
from app.understanding.floorhazards import FloorHazard, outline
from app.vocabulary import (
    DANGER,
    DROPS,
    SEVERITY_RANK,
    URGENT_WITHIN_M,
    WARNING_WITHIN_M,
    HazardItem,
    Severity,
    is_ahead,
)


def severity(kind: str, distance: float, bearing_deg: float,
             evidence: bool = True) -> Severity:
    """urgent / warning / info from the type's danger and how near and ahead it is.

    A drop, stairs down or a step down within 2 metres ahead is urgent; any other hazard
    within 2 metres ahead, a drop within 2 metres elsewhere, or a dangerous one up to 4 metres
    ahead, a warning; the rest information.

    The rule of evidence: an urgent drop needs evidence that it is there, the lower level
    seen or an edge with the floor running up to it (``evidence``). Where the floor's returns
    are only sparse or missing (range, a dark or shiny floor, grazing beams), nothing shows a
    drop: that is unknown floor, at most a warning, because a false urgent warning teaches
    the user to ignore the true ones.
    """
    score = DANGER[kind]
    ahead = is_ahead(bearing_deg)
    if distance <= URGENT_WITHIN_M:
        if ahead:
            score += 2 if kind in DROPS else 1
        elif kind not in DROPS:
            score -= 1
    elif distance > WARNING_WITHIN_M or not ahead:
        score -= 1
    if score >= 4:
        return "urgent" if evidence else "warning"
    if score >= 2:
        return "warning"
    return "info"


def hazard_item(kind: str, poly: np.ndarray, height: float,
                extra: dict[str, Any]) -> HazardItem:
    """One ``hazards`` entry (without its id); ``extra`` holds the detector's further keys."""
    near = nearest_in_polygon(poly) if len(poly) else np.zeros(2)
    where = placed(near)
    item: HazardItem = {
        "type": kind, "position": [round(float(near[0]), 3), round(float(near[1]), 3)],
        "region": [[round(float(x), 3), round(float(y), 3)] for x, y in poly],
        "height": round(float(height), 3), **where,
        "severity": severity(kind, where["distance"], where["bearing_deg"],
                             evidence=extra.get("evidence") != "none")}
    item.update(cast(HazardItem, extra))
    return item


def finish_hazards(a: Analysis, cfg: AnalysisConfig) -> None:
    """Turn every detector's hazards into model items, nearest first, and mark their cells."""
    items: list[HazardItem] = []
    cells = a.grid.cells
    for h in a.context.get("floor_hazards", []):
        items.append(hazard_item(h.type, outline(h, a), h.height, h.extra))
        _mark(cells, h)
    for kind, poly, height, extra, hc in a.context.get("object_hazards", []):
        items.append(hazard_item(kind, poly, height, extra))
        if hc is not None:
            _mark(cells, FloorHazard(kind, hc, height, {}))
    items.sort(key=lambda it: (SEVERITY_RANK[it["severity"]], -DANGER[it["type"]],
                               it["distance"]))
    for k, it in enumerate(items, 1):
        it["id"] = f"hazard-{k}"
    a.model["hazards"] = items


def _mark(cells: np.ndarray, h: FloorHazard) -> None:
    r, c = h.cells[:, 0], h.cells[:, 1]
    ok = (r >= 0) & (r < cells.shape[0]) & (c >= 0) & (c < cells.shape[1])
    cells[r[ok], c[ok]] = HAZARD

