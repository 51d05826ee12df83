"""Trials that measure what was heard: ``heard`` expectations, the backend's listening time,
answer steps, and a relative ``scene:`` found beside the script."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import yaml

from app.cli import main
from app.config import ROOT, load_config
from app.trial.logs import read_sessions
from app.trial.runner import TrialRunner
from app.trial.script import load_script
from app.trial.summary import report, summarise

SCENE = str(ROOT / "scenes" / "seminar_room.yaml")


def script(tmp_path: Path, body: str, speech: str = "text", scene: str = SCENE) -> Path:
    path = tmp_path / "t.yaml"
    path.write_text(f"name: probe\nscene: {scene}\nspeech: {speech}\nvoice: fast\n"
                    f"steps:\n{body}", encoding="utf-8")
    return path


def quiet_scene(tmp_path: Path) -> str:
    """The seminar room without its description: less to listen to before the keys."""
    data = yaml.safe_load(Path(SCENE).read_text(encoding="utf-8"))
    data.pop("description", None)
    path = tmp_path / "room.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


def events(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


QUIET = "  - wait: {event: scan_done, timeout: 60}\n  - wait: {event: quiet, timeout: 120}\n"


def test_said_is_not_heard_when_the_next_key_cuts_it_off(tmp_path, capsys):
    # with speech that takes real time, the first door's line is printed but the second d
    # cuts it off (or replaces it before it is spoken): said, never heard to its end
    path = script(tmp_path, QUIET + "  - keys: [d, d]\n"
                  "  - expect: {said: \"1 of 2\", heard: \"2 of 2\"}\n"
                  "  - keys: [d, d]\n  - expect: {heard: \"1 of 2\"}\n", speech="record",
                  scene=quiet_scene(tmp_path))
    log = tmp_path / "h.jsonl"
    code = main(["trial", str(path), "--log", str(log), "--quiet"])
    out = capsys.readouterr()
    assert code == 1, out.err
    lines = out.out.splitlines()
    passed = next(line for line in lines if line.startswith("Step 4 of 6"))
    heard = next(e["text"] for e in events(log) if e["type"] == "speech_end"
                 and "2 of 2" in e["text"] and e["completed"])
    assert f': done, heard to the end "{heard}"; said "' in passed and "1 of 2" in passed
    failed = next(line for line in lines if line.startswith("Step 6 of 6"))
    assert 'expected "1 of 2" to be heard to the end since step 4' in failed
    assert "cut off before its end" in failed or "never spoken (dropped" in failed
    assert "step 6 of 6" in out.err and "Traceback" not in out.err


def test_listening_time_is_the_backend_s_timing(tmp_path, capsys):
    body = QUIET + "  - key: d\n  - wait: {event: quiet, timeout: 60}\n"
    for speech in ("text", "record"):
        log = tmp_path / f"{speech}.jsonl"
        path = script(tmp_path, body, speech, scene=quiet_scene(tmp_path))
        assert main(["trial", str(path), "--log", str(log), "--quiet"]) == 0
        ends = [e for e in events(log) if e["type"] == "speech_end"]
        assert ends and all("spoken_s" in e for e in ends)
        (whole,) = [r for r in summarise(read_sessions(log, lambda n: None))
                    if r.task == "whole session"]
        heard = sum(e["spoken_s"] for e in ends)
        assert abs(whole.listening_s - heard) < 1e-6
        if speech == "text":        # printed, never voiced
            assert heard == 0.0
        else:                       # each message lasts as long as its words take to say
            assert all(e["spoken_s"] > 0.2 for e in ends if e["completed"])
    capsys.readouterr()


def test_listening_time_of_an_older_log_without_spoken_s_comes_from_the_times(tmp_path):
    rows = [{"t": 0.0, "type": "session_start"}, {"t": 1.0, "type": "speech", "text": "A"},
            {"t": 3.5, "type": "speech_end", "text": "A", "completed": True},
            {"t": 4.0, "type": "speech", "text": "B"},
            {"t": 9.0, "type": "speech_end", "text": "B", "completed": True,
             "spoken_s": 0.75},
            {"t": 10.0, "type": "session_end", "reason": "quit"}]
    log = tmp_path / "old.jsonl"
    log.write_text("".join(json.dumps({"wall": "2025-01-01T00:00:00+00:00", "session": "S",
                                       **r}) + "\n" for r in rows))
    (whole,) = summarise(read_sessions(log, lambda n: None))
    assert abs(whole.listening_s - (2.5 + 0.75)) < 1e-9


def test_an_answer_step_records_the_participant_s_answer(tmp_path, capsys):
    body = ("  - answer: {question: 'How many chairs?', given: '4', correct: 4}\n"
            "  - answer: {question: 'Where is the open door?', given: ' Left ', "
            "correct: right}\n"
            "  - answer: {question: 'Anything else?', given: 'no'}\n")
    log = tmp_path / "a.jsonl"
    assert main(["trial", str(script(tmp_path, body)), "--log", str(log), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert 'Step 1 of 3: answer "How many chairs?": done, answer "4", right' in out
    assert 'Step 2 of 3: answer "Where is the open door?": done, answer " Left ", wrong: ' \
           'expected "right"' in out
    assert 'Step 3 of 3: answer "Anything else?": done, answer "no"' + "\n" in out
    answers = [e for e in events(log) if e["type"] == "answer"]
    assert [(a["question"], a["answer"], a["correct"], a["right"]) for a in answers] == [
        ("How many chairs?", "4", "4", True),
        ("Where is the open door?", " Left ", "right", False),
        ("Anything else?", "no", None, None)]
    (whole,) = summarise(read_sessions(log, lambda n: None))
    assert whole.answers == 3 and whole.answers_right == 1
    assert report([whole])[0].endswith("3 answers, 1 right")


def test_an_answer_without_a_scripted_one_is_asked_or_fails(tmp_path, capsys):
    path = script(tmp_path, "  - answer: {question: 'How many chairs?', correct: '4'}\n")
    code = main(["trial", str(path), "--log", str(tmp_path / "n.jsonl"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1
    assert "step 1 of 1" in err[0] and "no terminal to ask" in err[0]
    config = load_config()
    asked: list[str] = []
    runner = TrialRunner(load_script(path, config), config, tmp_path / "y.jsonl",
                         out=lambda line: None, show_said=False,
                         ask=lambda q: asked.append(q) or " 4\n")
    assert runner.run().passed
    assert asked == ["How many chairs?"]
    (answer,) = [e for e in events(tmp_path / "y.jsonl") if e["type"] == "answer"]
    assert answer["answer"] == "4" and answer["right"] is True


def test_a_relative_scene_is_found_beside_the_script_first(tmp_path, monkeypatch):
    here, study = tmp_path / "cwd", tmp_path / "study"
    here.mkdir()
    study.mkdir()
    shutil.copy(ROOT / "scenes" / "stairwell_down.yaml", here / "room.yaml")
    shutil.copy(ROOT / "scenes" / "living_room.yaml", study / "room.yaml")
    monkeypatch.chdir(here)
    path = study / "t.yaml"
    path.write_text("name: probe\nscene: room.yaml\nsteps:\n  - key: s\n", encoding="utf-8")
    config = load_config()
    assert Path(load_script(path, config).source) == study / "room.yaml"
    # not beside the script: the older places still work (the working folder)
    (study / "room.yaml").unlink()
    assert Path(load_script(path, config).source).resolve() == (here / "room.yaml").resolve()
    # and a bundled trial's scenes/... is still the project's
    bundled = load_script(ROOT / "trials" / "notice_stairs.yaml", config)
    assert Path(bundled.source).resolve() == (ROOT / "scenes" / "stairwell_down.yaml").resolve()
