"""Figures from session logs, per session and per task: a plain-text report and CSV.

For each session (a row "whole session") and each task in it (a row per task):

- time: a task's ``duration_s`` from ``task_done`` (or start to the last event when cut off);
  a session's ``session_end.t - session_start.t``;
- success: the task's ``success``; for a session ``passed``, ``failed at step N``, ``task not
  done``, ``cut off`` (no ``session_end``), or ``ended: REASON`` for a live session;
- keys pressed: ``key`` events;
- listening: the sum of what each message was heard for, ``speech_end.spoken_s`` (the
  backend's own timing: 0 for text and none, the audio's length for record and WAV, the
  process's run for espeak-ng and 0 when it could not play, BEGIN to END for speechd); in
  logs without it, ``speech`` .. ``speech_end`` durations (each start paired with the next end
  of the same text); and how many messages were spoken;
- speech interrupted: ``speech_end`` with ``completed`` false;
- warnings heard and how far ahead of the hazard they came: ``warning`` events and their
  ``distance`` (metres);
- collisions and falls: ``collision`` events (``kind`` ``fall`` is a fall), in walking
  sessions (a session with any ``walk``, ``collision`` or ``refused``);
- steps refused: ``refused`` events (a step forward the console would not take, since the
  floor ahead was not seen), in walking sessions;
- answers: ``answer`` events (an answer step), and how many were right (``right`` true).

Speech durations are what the backend reported: with ``--speech text`` nothing is voiced and
listening time is zero; use ``espeak``, ``speechd`` or ``record`` for real durations.
"""

from __future__ import annotations

import csv
import io
from collections import defaultdict, deque
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from app.trial.logs import LogEvent, SessionLog

CSV_COLUMNS = ("log", "session", "participant", "trial", "source", "task", "success",
               "time_s", "keys", "listening_s", "messages_spoken", "speech_interrupted",
               "warnings", "warning_distance_min_m", "warning_distances_m", "walking",
               "collisions", "falls", "walks", "end_reason", "answers", "answers_right",
               "refused")


@dataclass
class Row:
    """The figures of one session or one task (the CSV columns)."""

    log: str
    session: str
    participant: str
    trial: str
    source: str
    task: str
    success: str
    time_s: float
    keys: int
    listening_s: float
    messages_spoken: int
    speech_interrupted: int
    warnings: int
    warning_distances_m: list[float] = field(default_factory=list)
    walking: bool = False
    collisions: int = 0
    falls: int = 0
    walks: int = 0
    end_reason: str = ""
    answers: int = 0
    answers_right: int = 0
    refused: int = 0

    @property
    def warning_distance_min_m(self) -> float | None:
        """The nearest a warning came to its hazard, metres (None: no warnings)."""
        return min(self.warning_distances_m) if self.warning_distances_m else None

    def csv_record(self) -> dict[str, object]:
        """The row as CSV fields."""
        d = asdict(self)
        d["time_s"] = f"{self.time_s:.3f}"
        d["listening_s"] = f"{self.listening_s:.3f}"
        d["warning_distances_m"] = ";".join(f"{v:.2f}" for v in self.warning_distances_m)
        least = self.warning_distance_min_m
        d["warning_distance_min_m"] = "" if least is None else f"{least:.2f}"
        d["walking"] = "yes" if self.walking else "no"
        return {k: d[k] for k in CSV_COLUMNS}


def _speech_durations(events: list[LogEvent]) -> dict[int, float]:
    """Listening time per ``speech`` event (by its index in ``events``)."""
    open_starts: dict[str, deque[int]] = defaultdict(deque)
    out: dict[int, float] = {}
    for i, e in enumerate(events):
        if e.type == "speech":
            open_starts[str(e.get("text", ""))].append(i)
        elif e.type == "speech_end":
            starts = open_starts.get(str(e.get("text", "")))
            if starts:
                j = starts.popleft()
                spoken = e.get("spoken_s")
                out[j] = float(spoken) if isinstance(spoken, int | float) and not isinstance(
                    spoken, bool) else max(0.0, e.t - events[j].t)
    return out


def _figures(row: Row, events: list[LogEvent], lo: int, hi: int,
             durations: dict[int, float]) -> None:
    """Count keys, speech, warnings, collisions over ``events[lo:hi]`` into ``row``."""
    for i in range(lo, hi):
        e = events[i]
        if e.type == "key":
            row.keys += 1
        elif e.type == "speech":
            row.messages_spoken += 1
            row.listening_s += durations.get(i, 0.0)
        elif e.type == "speech_end" and e.get("completed") is False:
            row.speech_interrupted += 1
        elif e.type == "warning":
            row.warnings += 1
            d = e.get("distance")
            if isinstance(d, int | float):
                row.warning_distances_m.append(float(d))
        elif e.type == "collision":
            if e.get("kind") == "fall":
                row.falls += 1
            else:
                row.collisions += 1
        elif e.type == "walk":
            row.walks += 1
        elif e.type == "refused":
            row.refused += 1
        elif e.type == "answer":
            row.answers += 1
            row.answers_right += e.get("right") is True


def _session_result(s: SessionLog) -> str:
    end = s.end
    if end is None:
        return "cut off"
    failed = next((e for e in s.events if e.type == "step_done"
                   and e.get("outcome") in ("failed", "timed out")), None)
    if failed is not None:
        return f"failed at step {failed.get('step')}"
    if any(e.get("success") is False for e in s.of("task_done")):
        return "task not done"
    reason = str(end.get("reason", ""))
    if reason == "script done":
        return "passed"
    return f"ended: {reason}"


def summarise(sessions: list[SessionLog]) -> list[Row]:
    """Rows for every session and every task in it.

    Args:
        sessions: from :func:`app.trial.logs.read_sessions`, one or several logs.

    Returns:
        Per session a "whole session" row, then one row per task, in log order.
    """
    rows: list[Row] = []
    for s in sessions:
        ev = s.events
        start = s.start
        info = start.data if start is not None else {}
        walking = any(e.type in ("walk", "collision", "refused") for e in ev)
        end = s.end
        base: dict[str, Any] = {"log": str(s.path), "session": s.session,
                "participant": str(info.get("participant") or ""),
                "trial": str(info.get("trial") or ("live session" if start else "")),
                "source": str(info.get("source") or "")}
        durations = _speech_durations(ev)
        first_t = start.t if start is not None else (ev[0].t if ev else 0.0)
        last_t = end.t if end is not None else (ev[-1].t if ev else 0.0)
        whole = Row(**base, task="whole session", success=_session_result(s),
                    time_s=max(0.0, last_t - first_t), keys=0, listening_s=0.0,
                    messages_spoken=0, speech_interrupted=0, warnings=0, walking=walking,
                    end_reason=str(end.get("reason", "")) if end else "cut off")
        _figures(whole, ev, 0, len(ev), durations)
        rows.append(whole)
        for i, e in enumerate(ev):
            if e.type != "task_start":
                continue
            name = str(e.get("name", ""))
            j = next((k for k in range(i + 1, len(ev)) if ev[k].type == "task_done"
                      and ev[k].get("name") == name), None)
            if j is None:
                success, took, hi = "cut off", (ev[-1].t - e.t), len(ev)
                reason = "cut off"
            else:
                done = ev[j]
                ok = done.get("success", True)
                success = "yes" if ok else "no"
                dur = done.get("duration_s")
                took = float(dur) if isinstance(dur, int | float) else done.t - e.t
                hi, reason = j + 1, str(done.get("reason", ""))
            row = Row(**base, task=name, success=success, time_s=max(0.0, took), keys=0,
                      listening_s=0.0, messages_spoken=0, speech_interrupted=0, warnings=0,
                      walking=walking, end_reason=reason)
            _figures(row, ev, i, hi, durations)
            rows.append(row)
    return rows


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _metres(values: list[float]) -> str:
    if len(values) <= 4:
        parts = [f"{v:.2f}" for v in values]
        joined = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
        return f"{joined} metres ahead"
    return f"from {min(values):.2f} to {max(values):.2f} metres ahead"


def row_line(row: Row) -> str:
    """One row as one plain line: labelled figures, units spelled out."""
    if row.task == "whole session":
        who = ", ".join(x for x in (row.participant, row.trial) if x) or "session"
        head = f"{who} (session {row.session}, {Path(row.log).name}): {row.success}"
    else:
        verdict = {"yes": "done", "no": "not done"}.get(row.success, row.success)
        head = f"  task {row.task}: {verdict}"
    parts = [f"{head} in {row.time_s:.1f} seconds", _plural(row.keys, "key"),
             f"{row.listening_s:.1f} seconds listening to "
             + _plural(row.messages_spoken, "message"),
             f"{row.speech_interrupted} interrupted"]
    warn = _plural(row.warnings, "warning")
    if row.warning_distances_m:
        warn += f" ({_metres(row.warning_distances_m)})"
    parts.append(warn)
    if row.walking:
        parts.append(_plural(row.collisions, "collision") + ", " + _plural(row.falls, "fall")
                     + ", " + _plural(row.refused, "step") + " refused")
    else:
        parts.append("not walking")
    if row.answers:
        parts.append(_plural(row.answers, "answer") + f", {row.answers_right} right")
    return ", ".join(parts)


def report(rows: list[Row]) -> list[str]:
    """The plain-text report: one line per session, then one per task (indented)."""
    return [row_line(r) for r in rows]


def to_csv(rows: list[Row]) -> str:
    """The rows as CSV with a header line (for a spreadsheet)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(CSV_COLUMNS), lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow(r.csv_record())
    return buf.getvalue()
