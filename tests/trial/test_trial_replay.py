"""Replaying a log: the same keys and walks say the same; a changed log is reported."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.cli import main
from app.config import ROOT


@pytest.fixture(scope="module")
def walk_log(tmp_path_factory) -> Path:
    log = tmp_path_factory.mktemp("replay") / "walk.jsonl"
    assert main(["trial", str(ROOT / "trials" / "walk_to_door.yaml"), "--log", str(log),
                 "--quiet"]) == 0
    return log


def test_replaying_a_bundled_trial_reports_no_difference(walk_log, capsys):
    capsys.readouterr()
    assert main(["trial", "--replay", str(walk_log)]) == 0
    out = capsys.readouterr()
    assert out.err == ""
    (line,) = out.out.splitlines()
    assert line.startswith("Replay of session ") and line.endswith("identical to the log")
    assert "walk to the door without a collision" in line


def test_a_changed_line_is_reported_with_its_line_and_step(walk_log, tmp_path, capsys):
    lines = walk_log.read_text().splitlines()
    said = [i for i, line in enumerate(lines) if '"type": "said"' in line]
    target = next(i for i in said if "Turned left" in lines[i])
    record = json.loads(lines[target])
    record["text"] = "Turned right 90 degrees"
    lines[target] = json.dumps(record)
    changed = tmp_path / "changed.jsonl"
    changed.write_text("\n".join(lines) + "\n")
    capsys.readouterr()
    assert main(["trial", "--replay", str(changed)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0] == (f'Line {target + 1}, step 5: the log said "Turned right 90 degrees"; '
                      'the replay said "Turned left 90 degrees"')
    assert len(out) == 2 and out[-1].endswith(f": 1 difference in {len(said)} lines said")


def test_a_cut_off_log_replays_up_to_its_last_line(walk_log, tmp_path, capsys):
    lines = walk_log.read_text().splitlines()
    cut = tmp_path / "cut.jsonl"
    keep = len(lines) // 2
    cut.write_text("\n".join(lines[:keep]) + "\n" + lines[keep][:20])
    capsys.readouterr()
    assert main(["trial", "--replay", str(cut)]) == 0
    out = capsys.readouterr()
    assert "is incomplete (the session was cut off); skipped" in out.err
    assert "was cut off; comparing up to its last line" in out.err
    assert "identical to the log" in out.out


def test_a_live_browse_log_replays(tmp_path, capsys):
    log = tmp_path / "live.jsonl"
    scene = str(ROOT / "scenes" / "seminar_room.yaml")
    # Without a terminal, browse scans, says it and ends: a short live session.
    assert main(["browse", scene, "--log", str(log), "--speech", "text"]) == 0
    capsys.readouterr()
    assert main(["trial", "--replay", str(log)]) == 0
    assert "identical to the log" in capsys.readouterr().out


def test_replay_of_a_log_without_a_start_is_exit_2(tmp_path, capsys):
    log = tmp_path / "x.jsonl"
    log.write_text(json.dumps({"t": 0, "wall": "", "type": "key", "session": "s",
                               "key": "h"}) + "\n")
    assert main(["trial", "--replay", str(log)]) == 2
    assert "has no session_start" in capsys.readouterr().err


def test_exactly_one_mode(capsys):
    assert main(["trial"]) == 2
    assert "expected exactly one of SCRIPT" in capsys.readouterr().err
    assert main(["trial", "x.yaml", "--replay", "y.jsonl"]) == 2
    capsys.readouterr()
