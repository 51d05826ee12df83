"""``guidedog config``: the merged configuration, each value with where it came from."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from typing import Any

from app import resources
from app.config import Config, build_config, config_layers, origin_of, plain


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add the ``config`` subcommand."""
    p = sub.add_parser(
        "config", parents=[common], help="the merged configuration and where each value came "
                                         "from",
        description="Print every setting of the merged configuration, one a line, with where "
                    "its value came from: the bundled defaults, your settings file "
                    f"($XDG_CONFIG_HOME/{resources.APP_NAME}/config.yaml), --config FILE or "
                    "the command line.",
        epilog="examples: guidedog config; guidedog config --voice slow; guidedog config "
               "--json")
    p.add_argument("--json", action="store_true",
                   help="a JSON object: settings, each with value and from; and the files")
    p.set_defaults(func=run)


def _leaves(value: Any, key: str = "") -> Iterator[tuple[str, Any]]:
    """Every setting of a plain configuration as (key path, value); a key map is one value."""
    if isinstance(value, dict) and key.rpartition(".")[2] not in ("keys", "detectors"):
        for name, sub in value.items():
            yield from _leaves(sub, f"{key}.{name}" if key else name)
    else:
        yield key, value


def settings(config: Config, args: argparse.Namespace) -> list[tuple[str, Any, str]]:
    """(key, value, where it came from) for every setting of ``config``.

    A value came from the last file that set it (the bundled defaults when none did), or from
    the command line when a flag made it differ from what the files give.
    """
    files = config_layers(getattr(args, "config", None), user=True, warn=lambda line: None)
    from_files = dict(_leaves(plain(build_config(files))))
    return [(key, value, "command line" if from_files.get(key) != value
             else origin_of(key, files)) for key, value in _leaves(plain(config))]


def run(config: Config, args: argparse.Namespace) -> int:
    """Print the settings on stdout.

    Returns:
        0.
    """
    rows = settings(config, args)
    if args.json:
        json.dump({"settings": {k: {"value": v, "from": w} for k, v, w in rows},
                   "user_settings": str(resources.user_config_file()),
                   "user_data": str(resources.user_data("scenes").parent),
                   "logs": str(resources.logs_dir())}, sys.stdout, indent=1)
        print()
        return 0
    print(f"Your settings file: {resources.user_config_file()}")
    print(f"Your voices and scenes: {resources.user_data('scenes').parent}")
    print(f"Logs: {resources.logs_dir()}")
    for key, value, where in rows:
        text = value if isinstance(value, str) and value else json.dumps(value)
        print(f"{key}: {text} (from {where})")
    return 0
