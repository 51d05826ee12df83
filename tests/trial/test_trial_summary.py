"""Summaries of session logs: the figures of a known log, torn lines, CSV."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from app.cli import main
from app.console.events import JsonlEventLog
from app.trial.logs import read_sessions
from app.trial.summary import summarise, to_csv


def ev(t: float, type: str, **fields) -> str:
    return json.dumps({"t": t, "wall": "2025-01-01T00:00:00.000+00:00", "type": type,
                       "session": fields.pop("session", "S1"), **fields})


KNOWN = [
    ev(0.0, "session_start", participant="P01", source="scenes/stairwell_down.yaml",
       voice="default", config={}, version="0.1.0", trial="stairs"),
    ev(0.1, "speech", text="Drop-off, 2 metres", priority="urgent", interrupted=False),
    ev(0.9, "warning", hazard="hazard-1", hazard_type="drop_off", distance=2.0,
       text="Drop-off, 2 metres"),
    ev(1.6, "speech_end", text="Drop-off, 2 metres", priority="urgent", completed=True),
    ev(2.0, "task_start", name="reach the stairs"),
    ev(2.5, "key", key="h"),
    ev(2.6, "speech", text="Stairs down", priority="browse", interrupted=False),
    ev(2.8, "key", key="h"),
    ev(2.9, "speech_end", text="Stairs down", priority="browse", completed=False),
    ev(3.0, "walk", position=[2.0, 2.0], heading=0.0, distance=0.5),
    ev(3.2, "refused", position=[2.0, 2.0], heading=0.0, reason="floor_unseen",
       text="I cannot see the floor ahead"),
    ev(3.5, "warning", hazard="hazard-2", hazard_type="stairs_down", distance=1.25,
       text="Stairs down, 1 metre"),
    ev(4.0, "collision", position=[2.0, 2.0], heading=0.0, hit="bin", kind="bump"),
    ev(4.5, "collision", position=[2.0, 2.0], heading=0.0, hit="stairs", kind="fall"),
    ev(6.0, "task_done", name="reach the stairs", duration_s=4.0, keys=2, success=False),
    ev(7.0, "key", key="q"),
    ev(7.5, "session_end", reason="script done"),
]


def write(path: Path, lines: list[str], tail: str = "") -> Path:
    path.write_text("\n".join(lines) + "\n" + tail, encoding="utf-8")
    return path


def test_the_figures_of_a_known_log(tmp_path):
    (s,) = read_sessions(write(tmp_path / "k.jsonl", KNOWN), lambda n: None)
    whole, task = summarise([s])
    assert whole.task == "whole session" and whole.participant == "P01"
    assert whole.time_s == 7.5 and whole.keys == 3 and whole.success == "task not done"
    assert abs(whole.listening_s - (1.5 + 0.3)) < 1e-9 and whole.messages_spoken == 2
    assert whole.speech_interrupted == 1
    assert whole.warnings == 2 and whole.warning_distances_m == [2.0, 1.25]
    assert whole.warning_distance_min_m == 1.25
    assert whole.walking and whole.collisions == 1 and whole.falls == 1 and whole.walks == 1
    assert whole.refused == 1 and task.refused == 1
    assert task.task == "reach the stairs" and task.success == "no"
    assert task.time_s == 4.0 and task.keys == 2 and task.warnings == 1
    assert task.warning_distances_m == [1.25] and task.collisions == 1 and task.falls == 1
    assert abs(task.listening_s - 0.3) < 1e-9 and task.speech_interrupted == 1


def test_the_text_report_and_the_csv(tmp_path, capsys):
    log = write(tmp_path / "k.jsonl", KNOWN)
    out_csv = tmp_path / "study.csv"
    assert main(["trial", "--summary", str(log), "--csv", str(out_csv)]) == 0
    out = capsys.readouterr()
    assert out.err == ""
    lines = out.out.splitlines()
    assert lines == [
        "P01, stairs (session S1, k.jsonl): task not done in 7.5 seconds, 3 keys, 1.8 seconds "
        "listening to 2 messages, 1 interrupted, 2 warnings (2.00 and 1.25 metres ahead), "
        "1 collision, 1 fall, 1 step refused",
        "  task reach the stairs: not done in 4.0 seconds, 2 keys, 0.3 seconds listening to "
        "1 message, 1 interrupted, 1 warning (1.25 metres ahead), 1 collision, 1 fall, "
        "1 step refused",
    ]
    assert not any(ch in out.out for ch in "│┌─┐└┘|")  # no box drawing
    rows = list(csv.DictReader(io.StringIO(out_csv.read_text())))
    assert [r["task"] for r in rows] == ["whole session", "reach the stairs"]
    assert rows[0]["keys"] == "3" and rows[0]["warning_distances_m"] == "2.00;1.25"
    assert rows[1]["success"] == "no" and rows[1]["time_s"] == "4.000"
    assert rows[0]["collisions"] == "1" and rows[0]["falls"] == "1"
    assert rows[0]["refused"] == "1" and rows[1]["refused"] == "1"


def test_refused_steps_alone_make_a_walking_session(tmp_path):
    lines = [KNOWN[0], ev(1.0, "refused", position=[0.0, 0.0], heading=0.0,
                          reason="floor_unseen", text="I cannot see the floor ahead"),
             ev(1.5, "refused", position=[0.0, 0.0], heading=0.0, reason="floor_unseen",
                text="I cannot see the floor ahead"),
             ev(2.0, "session_end", reason="script done")]
    (s,) = read_sessions(write(tmp_path / "r.jsonl", lines), lambda n: None)
    (whole,) = summarise([s])
    assert whole.walking and whole.refused == 2 and whole.walks == 0


def test_a_torn_last_line_is_skipped_with_a_note(tmp_path, capsys):
    lines = KNOWN[:8]
    log = write(tmp_path / "cut.jsonl", lines, tail=KNOWN[8][:25])
    assert main(["trial", "--summary", str(log)]) == 0
    out = capsys.readouterr()
    assert out.err.strip() == f"{log}: line 9 is incomplete (the session was cut off); skipped"
    assert "cut off in 2.8 seconds, 2 keys" in out.out
    assert "  task reach the stairs: cut off" in out.out


def test_several_logs_and_sessions_at_once_and_csv_on_stdout(tmp_path, capsys):
    a = write(tmp_path / "a.jsonl", KNOWN)
    other = [line.replace('"S1"', '"S2"').replace("P01", "P02") for line in KNOWN]
    b = write(tmp_path / "b.jsonl", KNOWN[:3] + other)
    assert main(["trial", "--summary", str(a), str(b), "--csv", "-"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [(r["session"], r["participant"]) for r in rows if r["task"] == "whole session"] \
        == [("S1", "P01"), ("S1", "P01"), ("S2", "P02")]


def test_a_new_session_after_a_torn_line_starts_on_its_own_line(tmp_path):
    path = write(tmp_path / "a.jsonl", KNOWN[:4], tail=KNOWN[4][:10])
    log = JsonlEventLog(path, session="S9")
    log("session_start", participant="P3", source="x", voice="v", config={}, version="1")
    log.close()
    notes: list[str] = []
    sessions = read_sessions(path, notes.append)
    assert [s.session for s in sessions] == ["S1", "S9"]
    assert notes == [f"{path}: line 5 is not a complete JSON event (a session was cut off "
                     "there); skipped"]


def test_a_missing_log_is_exit_2(tmp_path, capsys):
    assert main(["trial", "--summary", str(tmp_path / "none.jsonl")]) == 2
    assert "no such log file" in capsys.readouterr().err


def test_csv_of_no_rows_is_a_header():
    assert to_csv([]).startswith("log,session,participant")
