"""``guidedog analyze``: one scan analysed; a summary, the scene model, a map."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from app.config import Config
from app.errors import InputError


def add_source_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", metavar="SOURCE", nargs="?",
                   help="a scene file (simulated), a cloud file (.ply .pcd .xyz .npy) or "
                        "'scanner' (default: the configured default scene)")
    p.add_argument("--gravity", metavar="X,Y,Z",
                   help="gravity (pointing down) in the cloud's frame, for clouds whose z is "
                        "not up, e.g. 0,1,0 for a depth camera with y down")


def parse_gravity(text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    try:
        g = np.array([float(v) for v in text.split(",")])
    except ValueError:
        g = np.zeros(0)
    if g.shape != (3,) or not np.isfinite(g).all() or np.linalg.norm(g) == 0:
        raise InputError(f"--gravity {text}: expected three numbers X,Y,Z, not all zero")
    return g


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "analyze", parents=[common], help="analyse one scan: summary, scene model, floor map",
        description="Take one scan (simulated for a scene, read for a cloud file, live for "
                    "'scanner') and analyse it: floor, planes, walls, hazards, doors, windows, "
                    "objects and the floor map. Prints a short plain-text summary, or with "
                    "--json exactly one scene model on stdout.",
        epilog="examples: guidedog analyze scenes/seminar_room.yaml; guidedog analyze "
               "room.ply --json > model.json; guidedog analyze scenes/stairwell.yaml "
               "--map map.png")
    add_source_argument(p)
    p.add_argument("--json", action="store_true", help="print the scene model as JSON")
    p.add_argument("--map", metavar="FILE.png", help="write the floor map as a PNG picture")
    p.add_argument("--out", metavar="MODEL.json", help="write the scene model to a file")
    p.add_argument("--fast", action="store_true",
                   help="stop once the floor and the map are known (the warning path)")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    from app.analysis.grid import write_png
    from app.describe import summary_lines
    from app.sources import acquire, default_source
    from app.understanding import understand

    if args.map and not args.map.lower().endswith(".png"):
        raise InputError(f"--map {args.map}: expected a .png file name")
    gravity = parse_gravity(args.gravity)
    scan = acquire(args.source or default_source(config), config)
    result = understand(scan.points, config.analysis, source=scan.source, gravity=gravity,
                     fast=args.fast, load_ms=scan.load_ms)
    model = result.model
    text = json.dumps(model, indent=None, separators=(",", ":"))
    if args.out:
        try:
            with open(args.out, "w", encoding="utf-8") as fh:
                fh.write(text + "\n")
        except OSError as exc:
            raise InputError(f"--out {args.out}: cannot write it ({exc.strerror})") from None
    if args.json:
        sys.stdout.write(text + "\n")
    else:
        from app.phrasing import Phraser

        for line in summary_lines(model, Phraser.from_config(config.speech)):
            print(line)
    if args.map:
        if result.grid is None:
            sys.stdout.flush()
            raise InputError(f"--map {args.map}: no floor was found, so there is no map "
                             "(the model was still printed)")
        write_png(args.map, result.grid)
    return 0
