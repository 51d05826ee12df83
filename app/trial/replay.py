"""Replay a session log: the same keys and walks, the same source and settings; what differs?

For each session in the log, the console is rebuilt from ``session_start``: its ``source``,
its ``config`` (the merged configuration, the analysis seed included; ``seed`` when logged
overrides it) and started as then. Then, in log order, every ``key`` event is pressed again
and every scripted walk (a ``step`` event of kind ``walk``) is walked again; walks made by
arrow keys come back with their keys.

What is compared: the sequence of lines the console said (``said`` events, one per printed
or spoken line, logged as they were announced). They depend only on the source, the settings
and the keys, not on timing, so a faithful replay says exactly the same. The speech queue's
events (``speech``, ``speech_end``, interruptions) do depend on timing and are not compared.
A log without ``said`` events (written before they existed) is compared on the texts of its
``speech`` events instead, with a note, waiting for speech after every key.

A session that was cut off is compared up to its last logged line. A scanner session cannot
be replayed (the room may have changed).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from app.config import load_config
from app.console import build_session
from app.errors import ConfigError, InputError
from app.speech import NoneBackend
from app.trial.logs import SessionLog
from app.trial.runner import headless_mode

Out = Callable[[str], None]


@dataclass(frozen=True)
class Said:
    """One line said: its text, the script step (0: none), the log line (0: the replay)."""

    text: str
    step: int
    line: int = 0


@dataclass
class ReplayResult:
    """One session's replay: identical or not, and the difference lines."""

    session: str
    identical: bool
    compared: int
    differences: list[str]


def _logged(session: SessionLog) -> tuple[list[Said], bool]:
    """The log's said lines, and whether they are ``said`` events (else speech texts)."""
    step = 0
    said: list[Said] = []
    speech: list[Said] = []
    for e in session.events:
        if e.type == "step":
            step = int(e.get("step", 0) or 0)
        elif e.type == "said":
            said.append(Said(str(e.get("text", "")), int(e.get("step", step) or 0), e.line))
        elif e.type == "speech":
            speech.append(Said(str(e.get("text", "")), step, e.line))
    return (said, True) if said else (speech, False)


def _config(session: SessionLog, start: Mapping[str, Any]) -> Any:
    plain = start.get("config")
    if not isinstance(plain, Mapping):
        raise InputError(f"{session.path}: line {session.start.line if session.start else 0}: "
                         "session_start has no config; expected the merged configuration")
    over = dict(plain)
    seed = start.get("seed")
    if isinstance(seed, int) and not isinstance(seed, bool):
        over["analysis"] = {**dict(over.get("analysis") or {}), "seed": seed}
    try:
        return load_config(None, over)
    except ConfigError as exc:
        raise InputError(f"{session.path}: the logged configuration no longer loads ({exc})") \
            from None


def replay_session(session: SessionLog) -> ReplayResult:
    """Replay one logged session and compare what was said.

    Args:
        session: one session of a log.

    Returns:
        The comparison.

    Raises:
        InputError: no ``session_start``, a scanner source, or a configuration that no
            longer loads.
    """
    start_ev = session.start
    if start_ev is None:
        raise InputError(f"{session.path}: session {session.session} has no session_start "
                         "line (cut off at its start?); expected one to replay from")
    start = start_ev.data
    source = str(start.get("source") or "")
    if source == "scanner" or not source:
        raise InputError(f"{session.path}: session {session.session} scanned live from the "
                         "scanner; expected a scene or cloud file source to replay")
    config = _config(session, start)
    logged, exact = _logged(session)
    replayed: list[Said] = []
    spoken: list[Said] = []
    state = {"step": 0}

    def printer(line: str) -> None:
        replayed.append(Said(line, state["step"]))

    def sink(type: str, /, **fields: Any) -> None:
        if type == "speech":
            spoken.append(Said(str(fields.get("text", "")), state["step"]))

    console = build_session(config, source, on_event=sink, backend=NoneBackend(),
                            printer=printer, mode=headless_mode(config))
    speaker = console.announcer.speaker

    def settle() -> None:
        if not exact and speaker is not None:
            speaker.wait_idle(2.0)

    try:
        console.start()
        settle()
        for e in session.events:
            if e.type == "step":
                state["step"] = int(e.get("step", 0) or 0)
                args = e.get("args") or {}
                if e.get("kind") == "walk" and isinstance(args, Mapping):
                    console.walk(forward=float(args.get("forward", 0.0) or 0.0),
                                 turn=float(args.get("turn", 0.0) or 0.0))
                    settle()
            elif e.type == "key" and not console.done:
                console.handle_key(str(e.get("key")))
                settle()
    finally:
        console.close("replay", wait_s=2.0 if not exact else 0.5)
    ours = replayed if exact else spoken
    diffs = compare(logged, ours, cut_off=session.end is None)
    return ReplayResult(session.session, not diffs, len(logged), diffs)


def _at(s: Said) -> str:
    """"57, step 3": the log line and the step."""
    return f"{s.line}" + (f", step {s.step}" if s.step else "")


def compare(logged: list[Said], replayed: list[Said], *, cut_off: bool = False) -> list[str]:
    """The differences between two said sequences, one plain line each.

    Args:
        logged: the log's lines (with line numbers).
        replayed: the replay's lines.
        cut_off: the logged session was cut off: lines the replay said after the log's
            last line are not differences.

    Returns:
        One line per difference (empty: identical).
    """
    a = [s.text for s in logged]
    b = [s.text for s in replayed]
    out: list[str] = []
    ops = difflib.SequenceMatcher(a=a, b=b, autojunk=False).get_opcodes()
    for tag, i1, i2, j1, j2 in ops:
        if tag == "equal":
            continue
        if tag == "insert" and cut_off and i1 == len(a):
            continue  # the session was cut off before it logged these
        if tag == "replace":
            for k in range(max(i2 - i1, j2 - j1)):
                if i1 + k < i2 and j1 + k < j2:
                    s = logged[i1 + k]
                    out.append(f"Line {_at(s)}: the log said \"{s.text}\"; the replay "
                               f"said \"{replayed[j1 + k].text}\"")
                elif i1 + k < i2:
                    s = logged[i1 + k]
                    out.append(f"Line {_at(s)}: the log said \"{s.text}\"; the replay "
                               "did not say it")
                else:
                    after = logged[i2 - 1]
                    out.append(f"After line {_at(after)}: the replay also said "
                               f"\"{replayed[j1 + k].text}\", which the log does not have")
        elif tag == "delete":
            for s in logged[i1:i2]:
                out.append(f"Line {_at(s)}: the log said \"{s.text}\"; the replay did "
                           "not say it")
        else:
            where = f"After line {_at(logged[i1 - 1])}" if i1 > 0 else "At the start"
            for s in replayed[j1:j2]:
                out.append(f"{where}: the replay also said \"{s.text}\", which the log does "
                           "not have")
    return out


def replay_log(sessions: list[SessionLog], out: Out, note: Out) -> int:
    """Replay every session of a log, printing the differences.

    Args:
        sessions: the log's sessions.
        out: prints one line of the report.
        note: prints one note (stderr).

    Returns:
        0 when every session said the same, 1 otherwise.
    """
    if not sessions:
        raise InputError("the log has no events; expected a session log written by "
                         "guidedog trial or guidedog browse --log")
    status = 0
    for s in sessions:
        logged, exact = _logged(s)
        if not exact:
            note(f"{s.path}: session {s.session} has no said lines; comparing the spoken "
                 "texts, which depend on timing")
        if s.end is None:
            note(f"{s.path}: session {s.session} was cut off; comparing up to its last line")
        result = replay_session(s)
        start = s.start.data if s.start else {}
        name = ", ".join(str(x) for x in (start.get("source"), start.get("participant"),
                                          start.get("trial")) if x)
        for line in result.differences:
            out(line)
        if result.identical:
            out(f"Replay of session {s.session} ({name}): {result.compared} lines said, "
                "identical to the log")
        else:
            status = 1
            n = len(result.differences)
            out(f"Replay of session {s.session} ({name}): {n} "
                f"difference{'' if n == 1 else 's'} in {result.compared} lines said")
    return status
