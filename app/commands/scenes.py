"""``guidedog scenes``: the scenes that can be named, with their descriptions."""

from __future__ import annotations

import argparse
import json
import sys

from app import resources
from app.config import Config
from app.errors import SceneError


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add the ``scenes`` subcommand."""
    p = sub.add_parser(
        "scenes", parents=[common], help="list the scenes, by name, with their descriptions",
        description="List the scenes a SOURCE can name (guidedog browse office): the bundled "
                    "ones, then yours in $XDG_DATA_HOME/guidedog/scenes, each with its title "
                    "and description, one scene a line. A damaged scene of yours is named on "
                    "stderr and skipped.",
        epilog="examples: guidedog scenes; guidedog scenes --json")
    p.add_argument("--json", action="store_true",
                   help="a JSON list: name, title, description, where (bundled or yours), path")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    """Print one line a scene on stdout.

    Returns:
        0.
    """
    from app.sim.scene import load_scene

    bundled = resources.bundled("scenes")
    rows = []
    for name, path in resources.names("scenes").items():
        try:
            scene = load_scene(path)
        except SceneError as exc:
            print(f"guidedog: {exc}; skipped", file=sys.stderr)
            continue
        where = "bundled" if path.parent == bundled else "yours"
        rows.append({"name": name, "title": scene.name, "description": scene.description,
                     "where": where, "path": str(path)})
    if args.json:
        json.dump(rows, sys.stdout, indent=1)
        print()
        return 0
    print(f"{len(rows)} scenes:")
    for row in rows:
        words = " ".join(row["description"].split())
        mine = ", yours" if row["where"] == "yours" else ""
        print(f"{row['name']}{mine}: {row['title']}. {words}".rstrip(), flush=True)
    return 0
