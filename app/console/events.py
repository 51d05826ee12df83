"""The console's event sink: trial-log events (``trial-log.md``) as they happen.

The console calls ``on_event(type, **fields)``; :class:`JsonlEventLog` is a minimal sink that
appends each event as one JSON line, flushed and fsync'd, so a session killed at any moment
keeps every event before that moment. :func:`speech_listener` turns the speaker's
:class:`~app.speech.SpeechEvent` into ``speech`` and ``speech_end`` events.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import threading
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any, Protocol

from app.speech import SpeechEvent


class EventSink(Protocol):
    """Receives one trial-log event: its type and its fields."""

    def __call__(self, type: str, /, **fields: Any) -> None:
        """Record the event."""
        ...


def speech_listener(sink: Callable[..., None]) -> Callable[[SpeechEvent], None]:
    """A speaker listener that forwards starts and ends to ``sink``.

    Args:
        sink: an :class:`EventSink`.

    Returns:
        The listener for ``make_speaker(..., listener=...)``.
    """
    def listen(event: SpeechEvent) -> None:
        # the log's priorities are urgent / warning / info / browse (trial-log.md): progress
        # messages are logged as info, their own category kept beside
        priority = LOG_PRIORITY.get(event.priority, event.priority)
        extra: dict[str, Any] = ({"category": event.priority} if priority != event.priority
                                 else {})
        if event.kind == "start":
            sink("speech", text=event.text, priority=priority, interrupted=False, **extra)
        elif event.kind == "end":
            if event.spoken_s is not None:     # heard for this long, by the backend's timing
                extra["spoken_s"] = round(event.spoken_s, 3)
            sink("speech_end", text=event.text, priority=priority,
                 completed=bool(event.completed), **extra)
        elif event.kind == "dropped":
            sink("speech_dropped", text=event.text, priority=priority,
                 reason=event.reason, **extra)
    return listen


LOG_PRIORITY = {"progress": "info"}


def _plain(value: Any) -> Any:
    """JSON for numpy numbers, tuples and mapping proxies."""
    if hasattr(value, "item") and callable(value.item):
        return value.item()
    if hasattr(value, "tolist"):
        return value.tolist()
    if hasattr(value, "items"):
        return dict(value.items())
    if isinstance(value, set | frozenset):
        return sorted(value)
    return str(value)


def _ends_torn(path: Path) -> bool:
    """The file's last byte is not a newline (a line was cut off)."""
    with path.open("rb") as fh:
        fh.seek(-1, os.SEEK_END)
        return fh.read(1) != b"\n"


class JsonlEventLog:
    """Appends events to a JSON Lines file, one flushed (and fsync'd) line each.

    Every line has ``t`` (seconds since the log opened, monotonic), ``wall`` (ISO 8601 UTC),
    ``type`` and ``session``, then the event's own fields (a field named like one of those is
    renamed: a warning's hazard ``type`` is logged as ``hazard_type``).

    Args:
        path: the log file (its folder is created).
        fsync: fsync every line (``trial.fsync``).
        session: the session id (default: a random one).
        clock: monotonic seconds.
    """

    def __init__(self, path: str | Path, *, fsync: bool = True, session: str | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.session = session or uuid.uuid4().hex[:12]
        self._fsync = fsync
        self._clock = clock
        self._t0 = clock()
        self._lock = threading.Lock()
        #: why the log stopped early (a full disk), or None
        self.error: str | None = None
        torn = self.path.exists() and self.path.stat().st_size > 0 and _ends_torn(self.path)
        self._fh: IO[str] | None = self.path.open("a", encoding="utf-8")
        if torn:
            # A session killed mid-line left a torn last line: end it, so that this
            # session's first event starts on a line of its own.
            self._fh.write("\n")
            self._fh.flush()

    def __call__(self, type: str, /, **fields: Any) -> None:
        """Write one event (silently ignored once closed)."""
        with self._lock:
            if self._fh is None:
                return
            # The clock is read under the lock, so ``t`` never goes back down the file
            # (the console and the speaker log from different threads).
            record = {"t": round(self._clock() - self._t0, 4),
                      "wall": dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds"),
                      "type": type, "session": self.session}
            for key, value in fields.items():
                # A field named like the envelope (a warning's hazard ``type``) must not
                # replace it: it is kept as ``hazard_type`` (warnings) or ``<event>_<key>``.
                if key in record:
                    key = ("hazard_type" if (type, key) == ("warning", "type")
                           else f"{type}_{key}")
                record[key] = value
            line = json.dumps(record, ensure_ascii=False, default=_plain)
            try:
                self._fh.write(line + "\n")
                self._fh.flush()
                if self._fsync:
                    os.fsync(self._fh.fileno())
            except OSError as exc:
                # a full disk: the log stops here (said once, by the command, at the end)
                self.error = f"{self.path}: cannot write the log ({exc.strerror}); it ends " \
                             f"before this {type} event"
                self._drop()

    def _drop(self) -> None:
        fh, self._fh = self._fh, None
        try:
            if fh is not None:
                fh.close()
        except OSError:
            pass

    def close(self) -> None:
        """Close the file; later events are dropped."""
        with self._lock:
            if self._fh is not None:
                try:
                    self._fh.close()
                except OSError as exc:
                    self.error = self.error or (f"{self.path}: cannot write the log "
                                                f"({exc.strerror})")
                self._fh = None
