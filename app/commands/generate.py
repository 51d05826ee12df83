"""``guidedog generate``: scene files from seeds, for measuring on rooms nobody tuned for."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from app.config import Config
from app.errors import InputError


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "generate", parents=[common], help="write generated scene files (rooms, plazas, hazards)",
        description="Write COUNT scene files (scene-format.md) for the seeds N to N+COUNT-1: "
                    "rooms, L-shapes, corridors, two rooms, halls with columns, plazas and "
                    "pavements, furnished as people do, with doors, windows and every floor "
                    "hazard. The same seed gives the same file. Seeds 0 to 999 are the "
                    "development set; seeds from 1000000 up the validation set (measure on it, "
                    "never tune on it).",
        epilog="example: guidedog generate --seed 1000000 --count 20 --out /tmp/validation")
    p.add_argument("--count", type=int, default=1, metavar="K", help="how many scenes (1)")
    p.add_argument("--out", required=True, metavar="DIR", help="the folder to write them into")
    p.add_argument("--profile", metavar="NAME", default=None,
                   help="sensor profile whose mount height the scanner takes (see guidedog "
                        "simulate --help)")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    from app.sim.generate import write_scenes
    from app.sim.profiles import get_profile

    seed = getattr(args, "seed", 0) or 0
    if seed < 0:
        raise InputError(f"--seed {seed}: expected a whole number >= 0")
    if not 1 <= args.count <= 100000:
        raise InputError(f"--count {args.count}: expected a whole number from 1 to 100000")
    profile = get_profile(args.profile)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: is a file; expected a folder")
    try:
        paths = write_scenes(out, seed, args.count, profile.mount_height_m)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write there ({exc.strerror})") from None
    if not config.quiet:
        print(f"Generated {len(paths)} scene{'s' * (len(paths) > 1)} (seeds {seed} to "
              f"{seed + args.count - 1}) in {out}", file=sys.stderr)
    return 0
