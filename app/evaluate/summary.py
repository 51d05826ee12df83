"""Figures over many scenes: recall and precision per kind with 95 % intervals, the false
warnings and the duplicates per scene, the missed drops by scene (pure logic).

Every interval is Wilson's score interval at 95 % (z = 1.96): it stays inside 0..1 and is
honest for small counts and for rates near 0 or 1, where the normal approximation is not.
"""

from __future__ import annotations

import math
from typing import Any

from app.vocabulary import HAZARD_KINDS as KINDS
from app.vocabulary import HAZARD_TYPES

Z95 = 1.959964
HAZARD_KINDS = tuple(sorted(HAZARD_TYPES, key=lambda t: not KINDS[t].drop))
"""The hazard types in the order the summary lists them: the drops first."""


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """Wilson's score interval for ``k`` successes in ``n`` trials (None when ``n`` is 0)."""
    if n <= 0:
        return None
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _rate(k: int, n: int) -> dict[str, Any]:
    ci = wilson(k, n)
    return {"k": k, "n": n, "rate": round(k / n, 4) if n else None,
            "ci95": [round(ci[0], 4), round(ci[1], 4)] if ci else None}


def _row(kind: str, true: int, found: int, detected: int, right: int) -> dict[str, Any]:
    return {"kind": kind, "recall": _rate(found, true), "precision": _rate(right, detected)}


def kind_rows(per_scene: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Recall (found of true) and precision (right of detected) for each kind of item."""
    def total(key: str, field: str) -> int:
        return sum(int(s[key].get(field, 0)) for s in per_scene)

    rows = [_row(k, total(k, "true"), total(k, "found"), total(k, "detected"), total(k, "right"))
            for k in ("walls", "doors", "windows")]
    rows.append({"kind": "door state (of doors found)",
                 "recall": _rate(total("doors", "state_right"), total("doors", "found")),
                 "precision": _rate(0, 0)})
    rows.append(_row("hazards", total("hazards", "true"), total("hazards", "found"),
                     total("hazards", "detected"), total("hazards", "right")))
    for kind in HAZARD_KINDS:
        t = {f: sum(int(s["hazards"].get("by_type", {}).get(kind, {}).get(f, 0))
                    for s in per_scene) for f in ("true", "found", "detected", "right")}
        if t["true"] or t["detected"]:
            rows.append(_row(f"  {kind}", t["true"], t["found"], t["detected"], t["right"]))
    rows.append(_row("objects", total("objects", "true"), total("objects", "found"),
                     total("objects", "detected"), total("objects", "right")))
    rows.append({"kind": "object class (of objects found)",
                 "recall": _rate(total("objects", "class_right"), total("objects", "found")),
                 "precision": _rate(0, 0)})
    return rows


def summarise(per_scene: list[dict[str, Any]], failed: list[dict[str, str]] | None = None
              ) -> dict[str, Any]:
    """The figures of one profile over its scenes (the scenes that ran; ``failed`` listed)."""
    n = len(per_scene)

    def each(key: str, field: str) -> list[int]:
        return [int(s[key].get(field, 0)) for s in per_scene]

    problems = []
    for s in per_scene:
        row = {"scene": s["scene"], "false_hazards": s["hazards"]["false"],
               "false_urgent": s["hazards"].get("false_urgent", 0),
               "false_urgent_items": s["hazards"].get("false_urgent_items", []),
               "missed_drops": s["hazards"].get("missed_drops", []),
               "duplicate_walls": s["walls"].get("duplicates", 0),
               "duplicate_objects": s["objects"].get("duplicates", 0)}
        if any(row[k] for k in ("false_hazards", "false_urgent", "missed_drops",
                                "duplicate_walls", "duplicate_objects")):
            problems.append(row)

    def per(values: list[int]) -> dict[str, Any]:
        return {"total": sum(values), "per_scene": round(sum(values) / n, 3) if n else None,
                "scenes_with": sum(1 for v in values if v)}

    return {"scenes": n, "kinds": kind_rows(per_scene),
            "floor_found": _rate(sum(1 for s in per_scene
                                     if s["floor"]["height_error_m"] is not None), n),
            "floor_found_in_sight": _rate(
                sum(1 for s in per_scene if s["floor"].get("in_sight", True)
                    and s["floor"]["height_error_m"] is not None),
                sum(1 for s in per_scene if s["floor"].get("in_sight", True))),
            "floor_right_in_sight": _rate(
                sum(1 for s in per_scene if s["floor"].get("in_sight", True)
                    and s["floor"].get("right")),
                sum(1 for s in per_scene if s["floor"].get("in_sight", True))),
            "false_hazards": per(each("hazards", "false")),
            "false_urgent": per(each("hazards", "false_urgent")),
            "missed_drops": per([len(s["hazards"].get("missed_drops", [])) for s in per_scene]),
            "duplicate_walls": per(each("walls", "duplicates")),
            "duplicate_objects": per(each("objects", "duplicates")),
            "unseen": {"doors": sum(len(s["doors"].get("unseen", [])) for s in per_scene),
                       "windows": sum(len(s["windows"].get("unseen", [])) for s in per_scene),
                       "hazards": sum(len(s["hazards"].get("unseen", [])) for s in per_scene),
                       "objects": sum(len(s["objects"].get("unseen", [])) for s in per_scene)},
            "problems": problems, "failed": list(failed or [])}


def _pc(r: dict[str, Any]) -> str:
    if not r["n"]:
        return "none to score"
    lo, hi = r["ci95"]
    return (f"{100 * r['rate']:.0f} percent ({r['k']} of {r['n']}; 95 percent interval "
            f"{100 * lo:.0f} to {100 * hi:.0f})")


def summary_lines(s: dict[str, Any], title: str) -> list[str]:
    """The summary as plain lines: one kind a line, recall then precision, then the false
    warnings, the missed drops by scene and the duplicates."""
    out = [f"{title}, {s['scenes']} scenes:"]
    out.append(f"  floor found: {_pc(s['floor_found'])}")
    out.append(f"  floor found where in sight: {_pc(s['floor_found_in_sight'])}; right (within "
               f"10 centimetres and 5 degrees): {_pc(s['floor_right_in_sight'])}")
    for row in s["kinds"]:
        line = f"  {row['kind'].strip()}: recall {_pc(row['recall'])}"
        if row["precision"]["n"]:
            line += f"; precision {_pc(row['precision'])}"
        out.append(("  " if row["kind"].startswith("  ") else "") + line)

    def per(key: str, words: str) -> str:
        v = s[key]
        return (f"  {words}: {v['total']} in all, {v['per_scene']:.2f} a scene, in "
                f"{v['scenes_with']} of {s['scenes']} scenes")

    out.append(per("false_hazards", "false hazards"))
    out.append(per("false_urgent", "false urgent warnings"))
    out.append(per("missed_drops", "missed drops"))
    out.append(per("duplicate_walls", "duplicate walls"))
    out.append(per("duplicate_objects", "duplicate objects"))
    u = s["unseen"]
    out.append(f"  not scored, out of the sensor's sight: {u['doors']} doors, {u['windows']} "
               f"windows, {u['hazards']} hazards, {u['objects']} objects")
    for p in s["problems"]:
        if p["missed_drops"]:
            out.append(f"  missed drop in {p['scene']}: {', '.join(p['missed_drops'])}")
    for p in s["problems"]:
        if p["false_urgent"]:
            out.append(f"  false urgent warning in {p['scene']}: "
                       + ", ".join(p["false_urgent_items"]))
    for f in s["failed"]:
        out.append(f"  failed: {f['scene']}: {f['error']}")
    return out
