"""``guidedog simulate``: the simulated scan of a scene, written as a cloud file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from app.cloud_io import FORMATS, check_cloud_path, write_cloud
from app.config import Config
from app.errors import InputError
from app.outputs import Outputs, input_files
from app.sim.profiles import PROFILES, get_profile
from app.sources import resolve_path


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "simulate", parents=[common], help="simulate a scan of a scene and write the cloud",
        description="Cast the spinning scanner's real scan pattern (1081 beams a line, 40 lines "
                    "a second, the servo turning 180 degrees) at a scene file and write the "
                    "sensor-frame cloud. The same --seed gives the same file, byte for byte.",
        epilog="example: guidedog simulate scenes/seminar_room.yaml --out room.ply "
               "--labels room-labels.npy --seed 3\n\nsensor profiles (--profile):\n"
               + "\n".join(f"  {n}: {p.description}" for n, p in PROFILES.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", metavar="SCENE", help="a scene file (scenes/*.yaml)")
    p.add_argument("--out", required=True, metavar="CLOUD",
                   help="the cloud file to write: " + ", ".join(FORMATS) + " by extension")
    p.add_argument("--labels", metavar="FILE.npy",
                   help="also write what each point hit (floor, wall, chair ...) as a .npy "
                        "array of strings, one per point")
    p.add_argument("--profile", metavar="NAME", default=None,
                   help="the sensor: " + ", ".join(PROFILES) + " (default utm30lx, the paper's "
                        "spinning laser); the cloud is in the sensor's level mount frame")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    from app.sim.simulator import Simulator

    profile = get_profile(args.profile)
    if args.labels and Path(args.labels).suffix.lower() != ".npy":
        raise InputError(f"--labels {args.labels}: expected a .npy file name")
    check_cloud_path(args.out)
    outputs = Outputs({"--out": args.out, "--labels": args.labels},
                      inputs=input_files(args, "scene"))
    sim = Simulator.from_scene_file(resolve_path(args.scene), config, profile=profile)
    cloud = sim.scan(seed=config.analysis.seed)
    with outputs.writing() as temp:     # the cloud and its labels, or neither
        write_cloud(temp["--out"], cloud.points)
        if args.labels:
            assert cloud.labels is not None             # a simulated scan labels every point
            try:
                np.save(temp["--labels"], cloud.labels.astype("U16"), allow_pickle=False)
            except OSError as exc:
                raise InputError(f"--labels {args.labels}: cannot write it "
                                 f"({exc.strerror})") from None
    if not config.quiet:
        print(f"Simulated {sim.scene.name}: {len(cloud):,} points written to {args.out}",
              file=sys.stderr)
    return 0
