"""``guidedog evaluate``: simulate, analyse and score against each scene's ground truth."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from app.config import Config
from app.errors import GuidedogError, InputError
from app.evaluate import scoring, summary

DETAIL_MAX = 12          # per-scene lines up to this many scenes (else --per-scene)


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "evaluate", parents=[common], help="score the analysis against scenes' ground truth",
        description="Simulate each scene, analyse the scan, and score the scene model against "
                    "the scene's own ground truth: floor, walls, doors, windows, hazards, "
                    "objects and the floor map; per scene and in total, then per kind recall "
                    "and precision with 95 percent intervals, false hazards and false urgent "
                    "warnings a scene, missed drops by scene and duplicates, one table a "
                    "sensor profile. Scenes are files, folders of them, or --generated K "
                    "scenes from --seed S on (seeds 0 to 999: development; from 1000000: "
                    "validation, never tune on it).",
        epilog="matching rules:\n" + scoring.__doc__.split("Matching rules (also printed by "
                                                          "``guidedog evaluate --help``):")[1]
        + "\nexamples:\n  guidedog evaluate scenes/*.yaml --json > scores.json\n"
          "  guidedog evaluate --generated 200 --seed 1000000 --profile utm30lx,lidar16",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", metavar="SCENE", nargs="*",
                   help="scene files (scenes/*.yaml) or folders of them")
    p.add_argument("--generated", type=int, metavar="K", default=0,
                   help="also K generated scenes, seeds S to S+K-1 (S: --seed, default 0; it "
                        "seeds the analysis and the noise too)")
    p.add_argument("--profile", metavar="NAME", default="utm30lx",
                   help="sensor profile, a comma-separated list of them, or all (default "
                        "utm30lx; see guidedog simulate --help)")
    p.add_argument("--per-scene", action="store_true",
                   help=f"the per-scene lines even for more than {DETAIL_MAX} scenes")
    p.add_argument("--json", action="store_true", help="print the scores as JSON")
    p.set_defaults(func=run)


def evaluate_scene(path: str, config: Config, profile: Any = None,
                   scene: Any = None) -> dict[str, Any]:
    """Simulate, analyse and score one scene.

    Args:
        path: the scene file (or, with ``scene``, the name to report).
        config: the configuration.
        profile: the sensor profile (default: the paper's UTM-30LX).
        scene: an already loaded scene (a generated one), else ``path`` is loaded.
    """
    from app.analysis.grid import GridSpec
    from app.sim.scene import load_scene
    from app.sim.simulator import Simulator
    from app.sim.truth import ground_truth
    from app.sources import resolve_path
    from app.understanding import understand

    if scene is None:
        scene = load_scene(resolve_path(path))
    sim = Simulator(scene, config.scanner, profile=profile)
    cloud = sim.scan(seed=config.analysis.seed)
    result = understand(cloud.points, config.analysis, source={"kind": "scene",
                                                            "name": sim.scene.name})
    truth = ground_truth(sim, config.analysis)
    scores = scoring.score(result.model, truth, GridSpec.around_user(config.analysis))
    scores["scene"] = sim.scene.name
    scores["path"] = path
    scores["profile"] = sim.profile.name
    scores["analysis_ms"] = result.model["timings_ms"]["total"]
    return scores


def scene_sources(args: argparse.Namespace) -> list[tuple[str, int | None]]:
    """What to evaluate: ``(path, None)`` for files (folders expanded), ``(name, seed)`` for
    generated scenes."""
    out: list[tuple[str, int | None]] = []
    for arg in args.scenes:
        p = Path(arg)
        if p.is_dir():
            files = sorted(q for q in p.iterdir() if q.suffix.lower() in (".yaml", ".yml"))
            if not files:
                raise InputError(f"{arg}: a folder with no scene files; expected *.yaml files")
            out += [(str(q), None) for q in files]
        else:
            out.append((arg, None))
    if args.generated < 0 or args.generated > 100000:
        raise InputError(f"--generated {args.generated}: expected a whole number from 0 to "
                         "100000")
    seed = getattr(args, "seed", 0) or 0
    if seed < 0:
        raise InputError(f"--seed {seed}: expected a whole number >= 0")
    from app.sim.generate import scene_file_name

    out += [(f"generated/{scene_file_name(s)}", s) for s in range(seed, seed + args.generated)]
    if not out:
        raise InputError("nothing to evaluate; expected SCENE files, a folder of them, or "
                         "--generated K")
    return out


def _progress(config: Config, args: argparse.Namespace, k: int, n: int, what: str,
              started: float) -> None:
    """A few plain milestone lines on stderr: each scene for a few, every tenth for many."""
    if config.quiet:
        return
    if n <= DETAIL_MAX:
        if not args.json and n > 1:
            print(f"Evaluating {k} of {n}: {what}", file=sys.stderr)
        return
    step = max(1, n // 10)
    if k % step == 0 or k == n:
        print(f"Evaluating scene {k} of {n} ({what}), {time.monotonic() - started:.0f} "
              "seconds so far", file=sys.stderr)


def evaluate_all(config: Config, args: argparse.Namespace, profile: Any,
                 sources: list[tuple[str, int | None]]) -> tuple[list[dict[str, Any]],
                                                                 list[dict[str, str]]]:
    """Every scene with one profile: the scores, and the scenes that could not be scored."""
    from app.sim.generate import generated_scene

    per_scene, failed = [], []
    started = time.monotonic()
    for k, (path, seed) in enumerate(sources, 1):
        _progress(config, args, k, len(sources), f"{profile.name}: {path}", started)
        try:
            scene = generated_scene(seed) if seed is not None else None
            per_scene.append(evaluate_scene(path, config, profile, scene))
        except GuidedogError:
            raise
        except Exception as exc:      # a crash on one scene is a finding, not the end of a run
            failed.append({"scene": path, "error": f"{type(exc).__name__}: {exc}"})
    return per_scene, failed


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
    seen = [s["floor"] for s in per_scene if s["floor"].get("in_sight", True)]
    out["floor"] = {"found": len(heights),
                    "right": sum(1 for s in per_scene if s["floor"].get("right")),
                    "in_sight": len(seen),
                    "found_in_sight": sum(1 for f in seen if f["height_error_m"] is not None),
                    "right_in_sight": sum(1 for f in seen if f.get("right")),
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
        out.append("  floor: not found" + ("" if f.get("in_sight", True)
                                           else " (out of sight: too few ideal returns on it)"))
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
    from app.sim.profiles import get_profile, profile_names

    names = profile_names(args.profile)
    sources = scene_sources(args)
    if not config.quiet and len(sources) > DETAIL_MAX:
        print(f"Evaluating {len(sources)} scenes with {len(names)} sensor profile"
              f"{'s' * (len(names) > 1)}: {', '.join(names)}", file=sys.stderr)
    runs = {}
    for name in names:
        runs[name] = evaluate_all(config, args, get_profile(name), sources)
    if args.json:
        everything = [s for per, _ in runs.values() for s in per]
        first = runs[names[0]][0]
        json.dump({"scenes": everything, "total": totals(first),
                   "profiles": {n: {"description": get_profile(n).description,
                                    "total": totals(per), "summary": summary.summarise(per, bad)}
                                for n, (per, bad) in runs.items()}}, sys.stdout)
        sys.stdout.write("\n")
        return 1 if any(bad for _, bad in runs.values()) else 0
    for name, (per_scene, failed) in runs.items():
        if len(names) > 1:
            print(f"Profile {name}: {get_profile(name).description}")
        if len(per_scene) <= DETAIL_MAX or args.per_scene:
            for s in per_scene:
                for line in lines_for(s):
                    print(line)
        if per_scene:
            print_totals(totals(per_scene))
        for line in summary.summary_lines(summary.summarise(per_scene, failed),
                                          f"By kind, profile {name}"):
            print(line)
    return 1 if any(bad for _, bad in runs.values()) else 0


def print_totals(t: dict[str, Any]) -> None:
    """The totals over the scenes, as plain lines."""
    print(f"Total over {t['scenes']} scenes:")
    f = t["floor"]
    if f["found"]:
        print(f"  floor found in {f['found']} of {t['scenes']}, largest height error "
              f"{100 * f['max_height_error_m']:.1f} centimetres, largest normal error "
              f"{f['max_normal_error_deg']:.2f} degrees; right (within 10 centimetres and 5 "
              f"degrees) in {f['right']}")
    else:
        print(f"  floor found in none of {t['scenes']}")
    print(f"  floor in sight in {f['in_sight']} of {t['scenes']} scenes: found in "
          f"{f['found_in_sight']}, right in {f['right_in_sight']}")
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
