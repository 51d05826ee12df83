"""The ``guidedog`` command line (``cli.md``).

Each subcommand lives in a module of its own that exposes ``register(subparsers)``: it adds its
parser and sets ``run(config, args) -> int`` as the parser's ``func``. This module only builds
the parser, loads the configuration once, and maps errors to exit statuses: 2 for bad input,
3 for a device that did not answer, 1 for anything else (the traceback only with ``--debug``).
Nothing but the requested output goes to stdout.
"""

from __future__ import annotations

import argparse
import logging
import sys
import traceback
from collections.abc import Sequence
from typing import Any, NoReturn

from app import __version__
from app.commands import (
    analyze,
    bench,
    browse,
    evaluate,
    generate,
    hardware,
    scenes,
    simulate,
    trial,
    voices,
)
from app.commands import config as config_command
from app.config import Config, load_config
from app.errors import GuidedogError, InputError
from app.signals import Terminated, terminations_raise

# Modules that register subcommands, in the order ``--help`` lists them.
COMMAND_MODULES = (browse, analyze, simulate, evaluate, generate, hardware, trial, bench, voices,
                   scenes, config_command)

log = logging.getLogger("guidedog")


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise InputError(f"{message} (see {self.prog} --help)")


def common_flags() -> argparse.ArgumentParser:
    """The flags every subcommand takes (``cli.md``: common flags)."""
    common = argparse.ArgumentParser(add_help=False)
    group = common.add_argument_group("common options")
    group.add_argument("--config", metavar="FILE", default=argparse.SUPPRESS,
                       help="YAML file merged over config/default.yaml and your settings "
                            "(see guidedog config)")
    group.add_argument("--voice", metavar="NAME", default=argparse.SUPPRESS,
                       help="voice profile from voices/ (default, fast, slow ...)")
    group.add_argument("--speech", choices=["espeak", "speechd", "text", "record",
                                            "espeak-to-wav", "none"],
                       default=argparse.SUPPRESS, help="speech backend")
    group.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS,
                       help="print and say only what was asked for")
    group.add_argument("--seed", type=int, metavar="N", default=argparse.SUPPRESS,
                       help="seed of RANSAC and of the simulated noise")
    group.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="tracebacks and debug logging on stderr")
    return common


def build_parser() -> argparse.ArgumentParser:
    """The whole parser, with every subcommand that exists."""
    common = common_flags()
    parser = _Parser(prog="guidedog", parents=[common],
                     description="A virtual guide dog: a spinning laser scans the room; "
                                 "speech and plain text describe it, hazards first.")
    parser.add_argument("--version", action="version", version=f"guidedog {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in COMMAND_MODULES:
        module.register(sub, common)
    return parser


def overrides_from(args: argparse.Namespace) -> dict[str, Any]:
    """The configuration keys that command-line flags set."""
    over: dict[str, Any] = {}
    if getattr(args, "voice", None) is not None:
        from app.resources import is_name

        if not is_name(args.voice):     # a profile is named, never reached by a path
            raise InputError(f"--voice {args.voice[:40]}: expected a voice profile name "
                             "(guidedog voices lists them), not a path")
        over.setdefault("speech", {})["voice"] = args.voice
    if getattr(args, "speech", None) is not None:
        over.setdefault("speech", {})["backend"] = args.speech
    if getattr(args, "seed", None) is not None:
        over.setdefault("analysis", {})["seed"] = args.seed
    if getattr(args, "quiet", False):
        over["quiet"] = True
    if getattr(args, "debug", False):
        over["debug"] = True
    for key, value in getattr(args, "config_overrides", {}).items():
        section, _, name = key.partition(".")
        over.setdefault(section, {})[name] = value
    return over


#: The longest error line printed (a message quoting a huge value is cut).
MAX_LINE = 400


def one_line(text: str) -> str:
    """A message on one line of at most :data:`MAX_LINE` characters."""
    text = " ".join(text.split())
    return text if len(text) <= MAX_LINE else text[:MAX_LINE - 3] + "..."


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    # a warning is one plain line, like every other message; --debug says where it came from
    logging.basicConfig(level=logging.DEBUG if debug else logging.WARNING, stream=sys.stderr,
                        format="%(levelname)s %(name)s: %(message)s" if debug
                        else "guidedog: %(message)s")
    try:
        with terminations_raise():   # SIGTERM, SIGHUP, SIGQUIT unwind like Ctrl-C
            parser = build_parser()
            args = parser.parse_args(argv)
            if args.command is None:
                args = parser.parse_args([*argv, "browse"])
            config: Config = load_config(getattr(args, "config", None), overrides_from(args))
            return int(args.func(config, args) or 0)
    except GuidedogError as exc:
        if debug:
            traceback.print_exc()
        print(f"guidedog: {one_line(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except Terminated as exc:
        print(f"guidedog: stopped by {exc}", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("guidedog: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1
    except Exception as exc:
        if debug:
            traceback.print_exc()
        print(f"guidedog: internal error: {type(exc).__name__}: {one_line(str(exc))} "
              "(run again with --debug for the traceback)", file=sys.stderr)
        return 1
