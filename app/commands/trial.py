"""``guidedog trial``: run a trial script, summarise logs, or replay a log (``trial-log.md``).

- ``guidedog trial SCRIPT [--log FILE] [--participant ID] [--maps DIR]``: one plain line per
  step; exit 1 when an ``expect`` fails, a ``wait`` times out or a task is not done (one line
  on stderr: the step and what was expected); exit 2 for a bad script. ``--maps`` draws the
  floor map of every scan into DIR.
- ``guidedog trial --summary LOG... [--csv FILE] [--plot FILE.png]``: per session and task,
  one line each; ``--csv`` also writes the figures for a spreadsheet (``-``: CSV on stdout
  instead); ``--plot`` draws task times and collisions per participant.
- ``guidedog trial --replay LOG``: press the logged keys again; exit 1 when what is said
  differs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from app.config import Config
from app.errors import GuidedogError, InputError
from app.outputs import Outputs, check_log_path, input_files, write_text


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add the ``trial`` subcommand."""
    p = sub.add_parser(
        "trial", parents=[common],
        help="run a scripted usability trial headless; summarise or replay its logs",
        description="Run a trial script (trials/*.yaml) against the real console, headless: "
                    "keys in, speech and events out, every event logged as one JSON line. "
                    "Or summarise session logs (--summary), or replay one (--replay).",
        epilog="examples: guidedog trial trials/find_open_door.yaml --participant P01; "
               "guidedog trial --summary logs/*.jsonl --csv study.csv; "
               "guidedog trial --replay logs/find_open_door-P01.jsonl")
    p.add_argument("script", metavar="SCRIPT", nargs="?",
                   help="the trial script: a NAME (a bundled trial, then yours in "
                        "$XDG_DATA_HOME/guidedog/trials) or a YAML file")
    p.add_argument("--log", metavar="FILE", default=None,
                   help="append the session's events to FILE (default: a new file in "
                        "trial.log_dir)")
    p.add_argument("--participant", metavar="ID", default=None,
                   help="the participant (overrides the script's)")
    p.add_argument("--summary", metavar="LOG", nargs="+", default=None,
                   help="summarise these logs: per session and task")
    p.add_argument("--csv", metavar="FILE", default=None,
                   help="with --summary: also write the figures as CSV to FILE (- for "
                        "stdout)")
    p.add_argument("--maps", metavar="DIR", default=None,
                   help="with SCRIPT: draw the floor map of every scan into DIR (scan-01.png, "
                        "...; the folder is made if its parent exists), with the route to the "
                        "open task's item")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="with --summary: draw the study's task times and collisions per "
                        "participant as a PNG picture")
    p.add_argument("--replay", metavar="LOG", default=None,
                   help="replay the keys and walks of LOG and report what was said "
                        "differently")
    p.set_defaults(func=run)


def _out(line: str) -> None:
    print(line, flush=True)


def _note(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _ask(question: str) -> str:
    """An answer step without a scripted answer: the question on its own line, the
    participant's (or the researcher's) answer typed after it."""
    print(f"Question: {question}", flush=True)
    try:
        return input("Answer: ")
    except EOFError:
        return ""


def run(config: Config, args: argparse.Namespace) -> int:
    """Run, summarise or replay.

    Returns:
        0 passed / identical; 1 a failed step, a task not done, or a different replay.

    Raises:
        InputError: a bad script, a missing log, or conflicting options (exit 2).
    """
    modes = [m for m in ("script", "summary", "replay") if getattr(args, m, None)]
    if len(modes) != 1:
        raise InputError("trial: expected exactly one of SCRIPT, --summary LOG... or "
                         "--replay LOG" + (f"; got {' and '.join(modes)}" if modes else ""))
    if args.csv and not args.summary:
        raise InputError("trial: --csv goes with --summary LOG...")
    if getattr(args, "plot", None) and not args.summary:
        raise InputError("trial: --plot goes with --summary LOG...")
    if getattr(args, "maps", None) and not args.script:
        raise InputError("trial: --maps goes with SCRIPT")
    if args.summary:
        if args.log:
            raise InputError("trial: --log goes with SCRIPT, not with --summary")
        return _summary(args.summary, args.csv, input_files(args, "summary"),
                        getattr(args, "plot", None))
    if args.replay:
        return _replay(args.replay)
    return _trial(config, args)


def _trial(config: Config, args: argparse.Namespace) -> int:
    from app.resources import find
    from app.trial.runner import TrialRunner, default_log_path, trial_config
    from app.trial.script import load_script

    if args.log:      # checked before the script: never the script, never a new folder
        check_log_path("--log", args.log, input_files(args, "script"))
    maps = _maps_dir(args.maps) if getattr(args, "maps", None) else None
    script = load_script(find("trials", args.script) or args.script, config)
    run_config = trial_config(config, script, speech=getattr(args, "speech", None),
                              voice=getattr(args, "voice", None),
                              seed=getattr(args, "seed", None))
    participant = args.participant if args.participant is not None else script.participant
    log_path = Path(args.log) if args.log else default_log_path(script, run_config,
                                                                participant)
    runner = TrialRunner(script, run_config, log_path, participant=participant, out=_out,
                         show_said=not run_config.quiet,
                         ask=_ask if sys.stdin is not None and sys.stdin.isatty() else None,
                         maps_dir=maps)
    result = runner.run()
    if runner.log_error:
        raise GuidedogError(runner.log_error)
    if not result.passed:
        raise GuidedogError(result.failure)
    return 0


def _maps_dir(text: str) -> Path:
    """``--maps DIR``: a folder, made when its parent exists; checked before the trial."""
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"--maps {text}: not a folder; expected a folder for the pictures")
    if not folder.exists():
        if not folder.parent.is_dir():
            raise InputError(f"--maps {text}: {folder.parent} does not exist; expected a "
                             "folder whose parent exists")
        try:
            folder.mkdir()
        except OSError as exc:
            raise InputError(f"--maps {text}: cannot make the folder ({exc.strerror})") from None
    return folder


def _summary(logs: list[str], csv_path: str | None, inputs: list[str],
             plot: str | None = None) -> int:
    from app.trial.logs import read_sessions
    from app.trial.summary import report, summarise, to_csv

    if plot and not plot.lower().endswith(".png"):
        raise InputError(f"--plot {plot}: expected a .png file name")
    outputs = Outputs({"--csv": csv_path, "--plot": plot}, inputs=inputs)
    sessions = [s for log in logs for s in read_sessions(log, _note)]
    rows = summarise(sessions)
    if not rows:
        _note("the logs have no sessions")
    if csv_path == "-":
        sys.stdout.write(to_csv(rows))
        sys.stdout.flush()
    else:
        for line in report(rows):
            _out(line)
    if "--csv" in outputs or "--plot" in outputs:
        with outputs.writing() as temp:     # all of them or none
            if "--csv" in outputs:
                write_text("--csv", temp["--csv"], to_csv(rows))
            if "--plot" in outputs:
                from app.trial.plot import write_study

                write_study(temp["--plot"], rows)
    return 0


def _replay(log: str) -> int:
    from app.trial.logs import read_sessions
    from app.trial.replay import replay_log

    return replay_log(read_sessions(log, _note), _out, _note)
