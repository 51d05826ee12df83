"""``guidedog analyze``: one scan analysed; a summary, the scene model, a map."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from app.config import Config
from app.errors import InputError
from app.outputs import Outputs, input_files, write_text


def add_source_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", metavar="SOURCE", nargs="?",
                   help="a scene file (simulated), a cloud file (.ply .pcd .xyz .npy) or "
                        "'scanner' (default: the configured default scene)")
    p.add_argument("--gravity", metavar="X,Y,Z",
                   help="gravity (pointing down) in the cloud's frame, for clouds whose z is "
                        "not up, e.g. 0,1,0 for a depth camera with y down")
    p.add_argument("--forward", metavar="X,Y,Z",
                   help="the way the user faces in the cloud's frame: ahead (12 o'clock) is "
                        "its projection on the floor, e.g. 0,0,1 for a depth camera looking "
                        "along z (default: the sensor's x axis)")


def parse_vector(text: str | None, flag: str = "--gravity") -> np.ndarray | None:
    """A vector flag's ``X,Y,Z`` (None when not given); InputError naming the flag if bad."""
    if text is None:
        return None
    try:
        g = np.array([float(v) for v in text.split(",")])
    except ValueError:
        g = np.zeros(0)
    if g.shape != (3,) or not np.isfinite(g).all() or np.linalg.norm(g) == 0:
        raise InputError(f"{flag} {text}: expected three numbers X,Y,Z, not all zero")
    return g


def parse_gravity(text: str | None) -> np.ndarray | None:
    """The ``--gravity`` flag's vector, or None."""
    return parse_vector(text, "--gravity")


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
    p.add_argument("--map", metavar="FILE.png",
                   help="write the floor map as a PNG picture for the people around the user: "
                        "cropped to what was seen, the items labelled with their ids, the "
                        "scanner, a legend")
    p.add_argument("--route", metavar="ITEM",
                   help="with --map: also draw the route guidance would take to ITEM (an id "
                        "of the model, such as door-1)")
    p.add_argument("--out", metavar="MODEL.json", help="write the scene model to a file")
    p.add_argument("--fast", action="store_true",
                   help="stop once the floor and the map are known (the warning path)")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    from app.describe import summary_lines
    from app.sources import acquire, default_source
    from app.understanding import understand

    if args.map and not args.map.lower().endswith(".png"):
        raise InputError(f"--map {args.map}: expected a .png file name")
    if args.route and not args.map:
        raise InputError(f"--route {args.route}: goes with --map FILE.png")
    parse_vector(args.gravity, "--gravity")
    parse_vector(args.forward, "--forward")         # bad flags fail before the scan
    outputs = Outputs({"--out": args.out, "--map": args.map},
                      inputs=input_files(args, "source"))
    scan = acquire(args.source or default_source(config), config)
    gravity, forward = scan.frame(config, parse_vector(args.gravity, "--gravity"),
                                  parse_vector(args.forward, "--forward"))
    result = understand(scan.points, config.analysis, source=scan.source, gravity=gravity,
                        forward=forward, fast=args.fast, load_ms=scan.load_ms)
    model = result.model
    text = json.dumps(model, indent=None, separators=(",", ":"))
    if args.json:
        sys.stdout.write(text + "\n")
    else:
        from app.phrasing import Phraser

        for line in summary_lines(model, Phraser.from_config(config.speech)):
            print(line)
    sys.stdout.flush()
    with outputs.writing() as temp:     # both files or neither
        if args.map:
            if result.grid is None or not (model.get("grid") or {}).get("rows"):
                raise InputError(f"--map {args.map}: no floor was found, so there is no map "
                                 "(the model was still printed; no file written)")
            _write_map(temp["--map"], model, config, args)
        if args.out:
            write_text("--out", temp["--out"], text + "\n")
    return 0


def _write_map(path: object, model: dict, config: Config, args: argparse.Namespace) -> None:
    """The picture of ``--map``, with the route to ``--route`` when asked."""
    from app.console.browse import all_items
    from app.maps import write_map
    from app.routes.plan import plan_route

    route, label = None, "route"
    if args.route:
        item = next((it for it in all_items(model) if it.get("id") == args.route), None)
        if item is None:
            have = ", ".join(str(it.get("id")) for it in all_items(model)) or "nothing"
            raise InputError(f"--route {args.route}: not an item of this scan; expected one "
                             f"of: {have} (the model was still printed; no file written)")
        planned = plan_route(model, item, config.routes)
        if planned is None:
            raise InputError(f"--route {args.route}: no way there was found on the map (the "
                             "model was still printed; no file written)")
        route, label = planned.waypoints, f"route to {args.route}"
    name = str(model.get("source", {}).get("name") or args.source or "scan")
    write_map(str(path), model, route=route, route_label=label,
              title=f"{name}: what one scan saw")
