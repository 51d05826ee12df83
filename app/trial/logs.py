"""Reading session logs back: JSON Lines, grouped into sessions, torn lines skipped.

A session killed mid-write leaves at most its last line torn; that line (and any other line
that is not a JSON event) is skipped with one note on stderr, e.g. ``LOG: line 57 is
incomplete (the session was cut off); skipped``. Reading never fails on a torn log.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.errors import InputError
from app.yamlfile import read_regular_file

Note = Callable[[str], None]

MAX_LOG_BYTES = 256 * 1024**2   # a study's log is megabytes; more is not a session log
MAX_NOTES = 5                   # lines skipped with a note each; the rest are counted


@dataclass
class LogEvent:
    """One event read from a log: its line number and its fields (``type``, ``t`` ...)."""

    line: int
    data: dict[str, Any]

    @property
    def type(self) -> str:
        """The event type."""
        return str(self.data.get("type", ""))

    @property
    def t(self) -> float:
        """Seconds since the session started (0 when missing)."""
        value = self.data.get("t")
        return float(value) if isinstance(value, int | float) else 0.0

    def get(self, key: str, default: Any = None) -> Any:
        """One field."""
        return self.data.get(key, default)


@dataclass
class SessionLog:
    """The events of one session, in log order.

    Attributes:
        path: the log file.
        session: the session id.
        events: the events.
    """

    path: Path
    session: str
    events: list[LogEvent] = field(default_factory=list)

    @property
    def start(self) -> LogEvent | None:
        """The ``session_start`` event, if it was logged."""
        return next((e for e in self.events if e.type == "session_start"), None)

    @property
    def end(self) -> LogEvent | None:
        """The ``session_end`` event, or None when the session was cut off."""
        return next((e for e in reversed(self.events) if e.type == "session_end"), None)

    def of(self, type: str) -> list[LogEvent]:
        """The events of one type."""
        return [e for e in self.events if e.type == type]


def read_events(path: str | Path, note: Note) -> list[LogEvent]:
    """Every complete event of a log file.

    Args:
        path: the JSON Lines file.
        note: receives one line per skipped line.

    Returns:
        The events in file order.

    Raises:
        InputError: the file does not exist or cannot be read.
    """
    p = Path(path)
    raw = read_regular_file(p, InputError, where=str(p), what="log",
                            expected="a JSON Lines session log", max_bytes=MAX_LOG_BYTES)
    lines = raw.split(b"\n")
    torn_last = bool(lines) and lines[-1] != b""
    if not torn_last:
        lines = lines[:-1]
    events: list[LogEvent] = []
    skipped = 0
    notes: list[str] = []         # said once the file is known to be a log
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        last = number == len(lines)
        if skipped >= MAX_NOTES and not events:
            raise InputError(f"{p}: not a session log (its first {skipped} lines are not JSON "
                             "events); expected a JSON Lines session log (trial-log.md)")
        try:
            data = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            data = None
        if not isinstance(data, dict) or "type" not in data:
            skipped += 1
            if skipped > MAX_NOTES:
                continue
            if last and torn_last and line.lstrip().startswith(b"{"):
                skipped -= 1      # a session killed mid-line: a log all the same
                notes.append(f"{p}: line {number} is incomplete (the session was cut off); "
                             "skipped")
            elif data is None:
                notes.append(f"{p}: line {number} is not a complete JSON event (a session was "
                             "cut off there); skipped")
            else:
                notes.append(f"{p}: line {number} is not an event (no type); skipped")
            continue
        events.append(LogEvent(number, data))
    if not events and skipped:
        raise InputError(f"{p}: not a session log (no line is a JSON event); expected a "
                         "JSON Lines session log (trial-log.md)")
    if skipped > MAX_NOTES:
        notes.append(f"{p}: {skipped - MAX_NOTES} more lines that are not events; skipped")
    for text in notes:
        note(text)
    return events


def read_sessions(path: str | Path, note: Note) -> list[SessionLog]:
    """The sessions of a log file, in the order they began.

    Args:
        path: the JSON Lines file (several sessions may be appended to one file).
        note: receives one line per skipped line.

    Returns:
        One :class:`SessionLog` per session id.
    """
    sessions: dict[str, SessionLog] = {}
    for event in read_events(path, note):
        sid = str(event.get("session", "?"))
        if sid not in sessions:
            sessions[sid] = SessionLog(Path(path), sid)
        sessions[sid].events.append(event)
    return list(sessions.values())
