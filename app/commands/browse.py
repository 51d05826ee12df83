"""``guidedog browse [SOURCE]`` (and bare ``guidedog``): the accessible console."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from app import __version__
from app.config import Config, plain


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add the ``browse`` subcommand."""
    p = sub.add_parser(
        "browse", parents=[common], help="the accessible console: hear and browse a scan",
        description="Scan (a simulated scene, a cloud file or the scanner), say the hazards "
                    "first, then browse everything by keys like a web page with a screen "
                    "reader. Press ? for the keys, q to quit.",
        epilog="examples: guidedog browse; guidedog browse scenes/stairwell_down.yaml "
               "--speech text; guidedog browse scanner --mode screen-reader")
    p.add_argument("source", metavar="SOURCE", nargs="?",
                   help="a scene file (simulated), a cloud file (.ply .pcd .xyz .npy) or "
                        "'scanner' (default: the configured default scene)")
    p.add_argument("--mode", choices=["self-voicing", "screen-reader", "speech-only"],
                   default=None, help="self-voicing: speech and text; screen-reader: text "
                                      "only; speech-only: no text (default: console.mode)")
    p.add_argument("--continuous", action="store_true", default=None,
                   help="continuous mode: scans repeat while you walk in a simulated scene, "
                        "fused into one map that remembers what is behind you; only changes "
                        "are said (the c key turns it on and off; default: "
                        "console.continuous)")
    p.add_argument("--log", metavar="FILE", nargs="?", const="", default=None,
                   help="append every event of the session to FILE as JSON lines; --log "
                        "alone (after SOURCE): a new file in trial.log_dir, by default "
                        "$XDG_STATE_HOME/guidedog/logs, its path said at the end")
    p.set_defaults(func=run)


def run(config: Config, args: argparse.Namespace) -> int:
    """Run the console until the user quits.

    Returns:
        0.
    """
    from app.console.announcer import print_line
    from app.console.events import JsonlEventLog
    from app.console.lines import LineConsole
    from app.console.session import build_session
    from app.sources import default_source

    if getattr(args, "mode", None):
        config = dataclasses.replace(
            config, console=dataclasses.replace(config.console, mode=args.mode))
    if getattr(args, "continuous", None):
        config = dataclasses.replace(
            config, console=dataclasses.replace(config.console, continuous=True))
    default_log = args.log == ""
    if default_log:   # the default folder of logs is made when missing
        from app.resources import stamped_log

        args.log = str(stamped_log(config.trial.log_dir, "browse"))
    elif args.log:    # checked before anything starts: never an input, never a new folder
        from app.outputs import check_log_path, input_files

        check_log_path("--log", args.log, input_files(args, "source"))
    source = args.source
    note = None
    if source is None:
        # the scanner when one is configured and answers, else the default scene, saying so
        source = default_source(config)
        if config.sources.laser_port:
            from app.hardware.probe import scanner_answers

            if scanner_answers(config):
                source = "scanner"
            else:
                note = ("console.scanner_fallback", config.sources.laser_port)
    sink = JsonlEventLog(args.log, fsync=config.trial.fsync) if args.log else None
    printer = None
    if sink is not None:
        log_sink = sink

        def printer(line: str) -> None:
            # Every printed line is also logged, in order, so a replay can compare them.
            print_line(line)
            log_sink("said", text=line)
    try:
        session = build_session(config, source, on_event=sink, printer=printer,
                                save_settings=True)
        if note is not None:
            session.say(session.msg(note[0], port=note[1]), "info")
        if sink is not None:
            sink("session_start", participant=None, source=source,
                 voice=config.speech.voice, config=plain(config), version=__version__,
                 seed=config.analysis.seed)
        if not sys.stdin.isatty():
            # No terminal to read keys from: scan, say it, and end.
            session.start()
            session.close("no terminal")
            return 0
        # plain lines, no escapes; a prompt drawn once a key (none for a screen reader)
        reason = LineConsole(session, prompt=config.console.mode != "screen-reader").run()
        session.close(reason)
    finally:
        if sink is not None:
            sink.close()
        if default_log:
            print(f"guidedog: session log {args.log}", file=sys.stderr, flush=True)
    if sink is not None and sink.error:
        from app.errors import GuidedogError

        raise GuidedogError(sink.error)
    return 0
