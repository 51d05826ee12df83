"""``guidedog evaluate``: simulate, analyse and score against each scene's ground truth."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from app.config import Config
from app.evaluate import scoring


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "evaluate", parents=[common], help="score the analysis against scenes' ground truth",
        description="Simulate each scene, analyse the scan, and score the scene model against "
                    "the scene's own ground truth: floor, walls, doors, windows, hazards, "
                    "objects and the floor map; per scene and in total.",
        epilog="matching rules:\n" + scoring.__doc__.split("Matching rules (also printed by "
                                                          "``guidedog evaluate --help``):")[1]
        + "\nexample: guidedog evaluate scenes/*.yaml --json > scores.json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", metavar="SCENE", nargs="+", help="scene files (scenes/*.yaml)")
    p.add_argument("--json", action="store_true", help="print the scores as JSON")
    p.set_defaults(func=run)


def evaluate_scene(path: str, config: Config) -> dict[str, Any]:
    """Simulate, analyse and score one scene."""
    from app.analysis.grid import GridSpec
    from app.sim.simulator import Simulator
    from app.sim.truth import ground_truth
    from app.sources import resolve_path
    from app.understanding import understand

    sim = Simulator.from_scene_file(resolve_path(path), config)
    cloud = sim.scan(seed=config.analysis.seed)
    result = understand(cloud.points, config.analysis, source={"kind": "scene",
                                                            "name": sim.scene.name})
    truth = ground_truth(sim, config.analysis)
    scores = scoring.score(result.model, truth, GridSpec.around_user(config.analysis))
    scores["scene"] = sim.scene.name
    scores["path"] = path
    scores["analysis_ms"] = result.model["timings_ms"]["total"]
    return scores


def totals(per_scene: list[dict[str, Any]]) -> dict[str, Any]:
    """Sums over scenes of every count, and the map figures' means."""
    out: dict[str, Any] = {"scenes": len(per_scene)}
    for key in ("walls", "doors", "windows", "hazards", "objects"):
        agg: dict[str, Any] = {}
        for s in per_scene:
            for k, v in s[key].items():
                if isinstance(v, int):
                    agg[k] = agg.get(k, 0) + v
                elif k == "missed_drops":
                    agg.setdefault(k, []).extend(v)
        out[key] = agg
    heights = [s["floor"]["height_error_m"] for s in per_scene
               if s["floor"]["height_error_m"] is not None]
    normals = [s["floor"]["normal_error_deg"] for s in per_scene
               if s["floor"]["normal_error_deg"] is not None]
    out["floor"] = {"found": len(heights),
                    "max_height_error_m": max(heights) if heights else None,
                    "max_normal_error_deg": max(normals) if normals else None}
    for k in ("obstacle_recall", "walkable_recall", "walkable_precision"):
        vals = [s["grid"][k] for s in per_scene if s["grid"][k] is not None]
        out.setdefault("grid", {})[f"min_{k}"] = min(vals) if vals else None
    return out


def _pct(a: int, b: int) -> str:
    return f"{a} of {b}" + (f" ({100 * a / b:.0f} percent)" if b else "")


def lines_for(s: dict[str, Any]) -> list[str]:
    f, g = s["floor"], s["grid"]
    out = [f"Scene: {s['scene']} ({s['path']}), analysed in {s['analysis_ms']:.0f} milliseconds"]
    if f["height_error_m"] is None:
        out.append("  floor: not found")
    else:
        out.append(f"  floor: height error {f['height_error_m'] * 100:.1f} centimetres, normal "
                   f"error {f['normal_error_deg']:.2f} degrees")
    out.append(f"  walls found: {_pct(s['walls']['found'], s['walls']['true'])}")
    d = s["doors"]
    out.append(f"  doors found: {_pct(d['found'], d['true'])}, state right: "
               f"{_pct(d['state_right'], d['true'])}")
    out.append(f"  windows found: {_pct(s['windows']['found'], s['windows']['true'])}")
    h = s["hazards"]
    out.append(f"  hazards found: {_pct(h['found'], h['true'])}, false hazards: {h['false']}"
               + (f", missed: {', '.join(h['missed'])}" if h["missed"] else ""))
    o = s["objects"]
    out.append(f"  objects found: {_pct(o['found'], o['true'])}, class right: "
               f"{_pct(o['class_right'], o['true'])}")
    for cls, got in sorted(o["confusion"].items()):
        out.append(f"    {cls}: " + ", ".join(f"{k} {v}" for k, v in sorted(got.items())))
    def fmt(v: float | None) -> str:
        return "none" if v is None else f"{100 * v:.1f} percent"

    out.append(f"  map: obstacle recall {fmt(g['obstacle_recall'])}, walkable recall "
               f"{fmt(g['walkable_recall'])}, walkable precision {fmt(g['walkable_precision'])}")
    return out


def run(config: Config, args: argparse.Namespace) -> int:
    per_scene = []
    for k, path in enumerate(args.scenes, 1):
        if not config.quiet and not args.json and len(args.scenes) > 1:
            print(f"Evaluating {k} of {len(args.scenes)}: {path}", file=sys.stderr)
        per_scene.append(evaluate_scene(path, config))
    total = totals(per_scene)
    if args.json:
        json.dump({"scenes": per_scene, "total": total}, sys.stdout)
        sys.stdout.write("\n")
        return 0
    for s in per_scene:
        for line in lines_for(s):
            print(line)
    t = total
    print(f"Total over {t['scenes']} scenes:")
    f = t["floor"]
    if f["found"]:
        print(f"  floor found in {f['found']} of {t['scenes']}, largest height error "
              f"{100 * f['max_height_error_m']:.1f} centimetres, largest normal error "
              f"{f['max_normal_error_deg']:.2f} degrees")
    else:
        print(f"  floor found in none of {t['scenes']}")
    for key in ("walls", "doors", "windows", "hazards", "objects"):
        a = t[key]
        extra = ""
        if key == "doors":
            extra = f", state right {_pct(a.get('state_right', 0), a.get('true', 0))}"
        if key == "objects":
            extra = f", class right {_pct(a.get('class_right', 0), a.get('true', 0))}"
        if key == "hazards":
            extra = (f", false hazards {a.get('false', 0)}, missed drops "
                     f"{len(a.get('missed_drops', []))}")
        print(f"  {key} found: {_pct(a.get('found', 0), a.get('true', 0))}{extra}")
    g = t["grid"]

    def pc(v: float | None) -> str:
        return "none" if v is None else f"{100 * v:.1f} percent"

    print(f"  map: lowest obstacle recall {pc(g['min_obstacle_recall'])}, lowest walkable "
          f"recall {pc(g['min_walkable_recall'])}, lowest walkable precision "
          f"{pc(g['min_walkable_precision'])}")
    return 0
