"""Crash safety: a trial killed with SIGKILL at random moments leaves a readable log."""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from app.cli import main
from app.config import ROOT
from app.trial.logs import read_sessions

RUNS = 20
AT_ONCE = 5


def _launch(log: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "app", "trial", "trials/notice_stairs.yaml", "--log", str(log),
         "--speech", "text"],
        cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)


def _kill_mid_session(proc: subprocess.Popen[bytes], log: Path, delay: float) -> None:
    """SIGKILL ``proc`` ``delay`` seconds after its log got its first bytes (or at once when
    it never gets them within a minute): a moment inside the session, however slow the
    machine is to start it."""
    end = time.monotonic() + 60.0
    while (proc.poll() is None and time.monotonic() < end
           and not (log.exists() and log.stat().st_size)):
        time.sleep(0.01)
    time.sleep(delay)
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)


def test_sigkill_at_random_moments_leaves_every_complete_line_intact(tmp_path, capsys):
    rng = random.Random(8)
    logs: list[Path] = []
    for batch in range(RUNS // AT_ONCE):
        threads = []
        for k in range(AT_ONCE):
            log = tmp_path / f"run{batch * AT_ONCE + k:02d}.jsonl"
            logs.append(log)
            # The trial runs about a second and a half once its log is open; some kills come
            # a moment after the first line, some near the end, some after it ended.
            threads.append(threading.Thread(target=_kill_mid_session,
                                            args=(_launch(log), log, rng.uniform(0.0, 2.0))))
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    cut_off = 0
    for log in logs:
        if not log.exists():
            continue  # killed before the log was opened
        data = log.read_bytes()
        lines = data.split(b"\n")
        complete, last = lines[:-1], lines[-1]
        for line in complete:
            record = json.loads(line)  # every complete line is one JSON event
            assert {"t", "wall", "type", "session"} <= set(record)
        notes: list[str] = []
        sessions = read_sessions(log, notes.append)
        if last:
            assert notes == [f"{log}: line {len(lines)} is incomplete (the session was cut "
                             "off); skipped"]
        else:
            assert notes == []
        if complete:
            types = [json.loads(line)["type"] for line in complete]
            assert types[0] == "session_start"
            cut_off += "session_end" not in types
            assert len(sessions) == 1
    assert cut_off >= RUNS // 4, "too few runs were killed mid-session to show anything"
    # The summary of them all, at once, never fails on them.
    capsys.readouterr()
    assert main(["trial", "--summary", *map(str, (p for p in logs if p.exists()))]) == 0
    out = capsys.readouterr()
    assert "cut off" in out.out


def test_a_torn_tail_in_a_real_log_is_skipped(tmp_path, capsys):
    log = tmp_path / "t.jsonl"
    assert main(["trial", str(ROOT / "trials" / "find_open_door.yaml"), "--log", str(log),
                 "--quiet"]) == 0
    lines = log.read_text().splitlines()
    log.write_text("\n".join(lines[:-1]) + "\n" + lines[-1][: len(lines[-1]) // 2])
    capsys.readouterr()
    assert main(["trial", "--summary", str(log)]) == 0
    out = capsys.readouterr()
    assert out.err.strip() == (f"{log}: line {len(lines)} is incomplete (the session was cut "
                               "off); skipped")
    assert ": cut off in " in out.out
