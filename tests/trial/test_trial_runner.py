"""Running trial scripts headless through the real console; the log they leave."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.cli import main
from app.config import ROOT
from app.trial.logs import read_sessions

SCENE = str(ROOT / "scenes" / "seminar_room.yaml")
REQUIRED = {
    "session_start": {"participant", "source", "voice", "config", "version"},
    "key": {"key"},
    "speech": {"text", "priority", "interrupted"},
    "speech_end": {"text", "completed"},
    "scan_done": {"points", "duration_ms", "model"},
    "warning": {"hazard", "distance", "text"},
    "focus": {"item", "kind", "text"},
    "walk": {"position", "heading"},
    "task_start": {"name"},
    "task_done": {"name", "duration_s", "keys"},
    "session_end": {"reason"},
}


def events(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_walking_trial_passes_and_logs_every_event(tmp_path, capsys):
    log = tmp_path / "walk.jsonl"
    code = main(["trial", str(ROOT / "trials" / "walk_to_door.yaml"), "--log", str(log),
                 "--participant", "P42", "--speech", "text"])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert out.err == ""
    lines = out.out.splitlines()
    assert "Step 5 of 10: walk turn 90 degrees left: done, now at x 2.00, y 2.50 metres, " \
           "heading 90 degrees" in lines
    assert any(line.startswith("Task reach the open door: done in ") for line in lines)
    assert lines[-1].startswith("Trial walk to the door without a collision: passed, 10 of 10")
    evs = events(log)
    types = [e["type"] for e in evs]
    assert types[0] == "session_start" and types[-1] == "session_end"
    for e in evs:
        assert {"t", "wall", "type", "session"} <= set(e)
        assert e["wall"].endswith("+00:00")
        assert REQUIRED.get(e["type"], set()) <= set(e), e
    assert len({e["session"] for e in evs}) == 1
    ts = [e["t"] for e in evs]
    assert ts == sorted(ts)
    start = evs[0]
    assert start["participant"] == "P42" and start["config"]["speech"]["backend"] == "text"
    assert start["seed"] == 0 and start["trial"] == "walk to the door without a collision"
    done = next(e for e in evs if e["type"] == "task_done")
    walks = [e for e in evs if e["type"] == "walk"]   # the turn, then a half metre a step
    assert done["success"] is True and done["keys"] == 0 and done["walks"] == len(walks)
    assert walks[0]["turn"] == 90.0 and sum(e.get("distance", 0) for e in walks) == 2.0
    assert evs[-1]["reason"] == "script done"
    assert {"warning", "focus", "walk", "scan_start", "speech", "speech_end", "said"} <= \
        set(types)
    assert all(e["type"] != "collision" for e in evs)


def test_a_failed_expectation_is_exit_1_with_the_step(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(f"name: no window\nscene: {SCENE}\nsteps:\n  - key: d\n"
                    "  - expect: {said: \"trampoline\"}\n  - key: d\n")
    log = tmp_path / "f.jsonl"
    code = main(["trial", str(path), "--log", str(log), "--quiet"])
    out = capsys.readouterr()
    assert code == 1
    err = out.err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in out.err
    assert "step 2 of 3" in err[0] and '"trampoline"' in err[0] and "door" in err[0]
    assert 'Step 2 of 3: expect "trampoline": failed, expected "trampoline" to be said ' \
           "since the start" in out.out
    assert "Step 3 of 3" not in out.out  # stops at the first failure
    assert not any(line.startswith("said:") for line in out.out.splitlines())  # --quiet
    evs = events(log)
    assert evs[-1]["type"] == "session_end" and evs[-1]["reason"] == "step 2 failed"


def test_a_wait_that_times_out_is_exit_1(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(f"name: w\nscene: {SCENE}\nsteps:\n"
                    "  - wait: {event: collision, timeout: 0.3}\n")
    code = main(["trial", str(path), "--log", str(tmp_path / "w.jsonl"), "--quiet"])
    out = capsys.readouterr()
    assert code == 1
    assert "step 1 of 1" in out.err and "no collision within 0.3 seconds" in out.err
    assert "Step 1 of 1: wait for collision (up to 0.3 seconds): timed out" in out.out


def test_expect_looks_only_since_the_last_expect(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(f"name: e\nscene: {SCENE}\nsteps:\n  - key: d\n"
                    "  - expect: {said: OPEN DOOR}\n  - key: w\n  - expect: {said: open door}\n")
    code = main(["trial", str(path), "--log", str(tmp_path / "e.jsonl"), "--quiet"])
    out = capsys.readouterr()
    assert code == 1
    assert "Step 2 of 4: expect \"OPEN DOOR\": done" in out.out  # case-insensitive
    assert "step 4 of 4" in out.err and "since step 2" in out.err


def test_a_task_not_done_fails_and_a_bump_is_a_collision(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    # Straight ahead of the user in the seminar room stands the table.
    path.write_text(f"name: bump\nscene: {SCENE}\nsteps:\n"
                    "  - task: {name: reach the far door, done_when: {near: door-2, within: 0.5}}\n"
                    "  - walk: {forward: 3}\n  - expect: {said: bump}\n")
    log = tmp_path / "b.jsonl"
    code = main(["trial", str(path), "--log", str(log), "--quiet"])
    out = capsys.readouterr()
    assert code == 1
    assert "bumped into" in out.out
    assert "task reach the far door: not done: never came within 0.5 metres of door-2" \
        in out.err
    evs = events(log)
    hit = [e for e in evs if e["type"] == "collision"]
    assert hit and hit[0]["kind"] == "bump" and "position" in hit[0] and "hit" in hit[0]
    done = next(e for e in evs if e["type"] == "task_done")
    assert done["success"] is False


def test_a_task_naming_an_item_the_scan_lacks_is_a_bad_script(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(f"name: x\nscene: {SCENE}\nsteps:\n"
                    "  - task: {name: t, done_when: {near: door-9}}\n")
    code = main(["trial", str(path), "--log", str(tmp_path / "x.jsonl"), "--quiet"])
    out = capsys.readouterr()
    assert code == 2
    assert "step 1 of 1" in out.err and "door-9 is not in the scan" in out.err
    assert "door-1" in out.err


def test_the_log_goes_to_the_state_folder_by_default_and_is_said_once(tmp_path, capsys,
                                                                      monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    code = main(["trial", "find_open_door", "--quiet", "--participant", "P 9"])
    out = capsys.readouterr().out
    assert code == 0
    logs = list((tmp_path / "state" / "guidedog" / "logs").glob("find_open_door-P_9-*.jsonl"))
    assert len(logs) == 1
    assert out.count(str(logs[0])) == 1 and not (tmp_path / "logs").exists()
    (session,) = read_sessions(logs[0], lambda line: pytest.fail(line))
    assert session.end is not None and session.start.get("participant") == "P 9"


@pytest.mark.parametrize("name", ["find_open_door", "count_chairs", "notice_stairs"])
def test_the_bundled_trials_pass(tmp_path, capsys, name):
    code = main(["trial", str(ROOT / "trials" / f"{name}.yaml"), "--log",
                 str(tmp_path / "l.jsonl"), "--quiet"])
    out = capsys.readouterr()
    assert code == 0, out.out + out.err
    assert out.out.splitlines()[-1].startswith("Trial ") and "passed" in out.out


def test_waiting_for_quiet_lets_real_time_speech_finish(tmp_path, capsys):
    # The record backend takes as long as the words would: the scene's name and description,
    # the scan's lines and the summary are about 21 seconds of speech before "Ready" is done.
    path = tmp_path / "t.yaml"
    path.write_text(f"name: q\nscene: {SCENE}\nspeech: record\nsteps:\n"
                    "  - wait: {event: quiet, timeout: 60}\n  - key: d\n"
                    "  - wait: {event: quiet, timeout: 60}\n")
    log = tmp_path / "q.jsonl"
    code = main(["trial", str(path), "--log", str(log), "--quiet"])
    out = capsys.readouterr()
    assert code == 0, out.err
    ends = [e for e in events(log) if e["type"] == "speech_end"]
    door = [e for e in ends if e["text"].startswith("Open door")]
    assert door and door[0]["completed"] is True  # said in full, nothing cut it off
    (start,) = [e for e in events(log) if e["type"] == "speech" and
                e["text"].startswith("Open door")]
    end = next(e for e in events(log) if e["type"] == "speech_end" and
               e["text"].startswith("Open door"))
    assert end["t"] - start["t"] > 0.5  # the record backend takes real time
