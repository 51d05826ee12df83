"""Trial scripts: a bad script is one line on stderr, exit status 2, naming the step."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.cli import main
from app.config import ROOT, load_config
from app.trial.script import ScriptError, load_script

SCENE = str(ROOT / "scenes" / "seminar_room.yaml")


def write(tmp_path: Path, body: str, scene: str = SCENE) -> Path:
    path = tmp_path / "t.yaml"
    path.write_text(f"name: probe\nscene: {scene}\nspeech: text\n" + body, encoding="utf-8")
    return path


def run_bad(tmp_path: Path, capsys: pytest.CaptureFixture[str], path: Path) -> str:
    code = main(["trial", str(path), "--log", str(tmp_path / "x.jsonl")])
    out = capsys.readouterr()
    assert code == 2
    lines = out.err.strip().splitlines()
    assert len(lines) == 1, out.err
    assert "Traceback" not in out.err
    assert out.out == ""  # nothing ran
    return lines[0]


def test_a_wrong_key_name_is_exit_2_with_the_step(tmp_path, capsys):
    path = write(tmp_path, "steps:\n  - key: s\n  - keys: [d, spacebar]\n")
    line = run_bad(tmp_path, capsys, path)
    assert "step 2 of 2" in line and "'spacebar' is not a key name" in line
    assert "expected one of" in line and "enter" in line


def test_a_missing_scene_is_exit_2(tmp_path, capsys):
    path = write(tmp_path, "steps:\n  - key: s\n", scene="scenes/no_such_room.yaml")
    line = run_bad(tmp_path, capsys, path)
    assert "scenes/no_such_room.yaml does not exist" in line and "expected" in line


@pytest.mark.parametrize(("steps", "words"), [
    ("  - jump: 3\n", ["step 2 of 2", "'jump' is not a kind of step", "expected one of"]),
    ("  - wait: {event: teleport}\n", ["step 2 of 2", "not an event"]),
    ("  - walk: {forward: far}\n", ["step 2 of 2", "forward is 'far'; expected a number"]),
    ("  - expect: {hears: door}\n", ["step 2 of 2", "unknown setting 'hears'", "heard"]),
    ("  - answer: {correct: 4}\n", ["step 2 of 2", "answer is missing 'question'"]),
    ("  - answer: {question: 'How many?', given: [1, 2]}\n", ["step 2 of 2", "given is [1, 2]",
                                                            "expected one phrase"]),
    ("  - pause: -1\n", ["step 2 of 2", "expected at least 0"]),
    ("  - task: {done_when: {near: door-1}}\n", ["step 2 of 2", "missing 'name'"]),
    ("  - key: true\n", ["step 2 of 2", "not a key name"]),
    ("  - [s, h]\n", ["step 2 of 2", "is not a step"]),
])
def test_a_bad_step_is_exit_2_with_the_step(tmp_path, capsys, steps, words):
    path = write(tmp_path, "steps:\n  - key: s\n" + steps)
    line = run_bad(tmp_path, capsys, path)
    for word in words:
        assert word in line, line


def test_walking_a_cloud_file_is_a_bad_script(tmp_path, capsys):
    cloud = tmp_path / "c.xyz"
    cloud.write_text("1 0 0\n0 1 0\n0 0 1\n")
    path = tmp_path / "t.yaml"
    path.write_text(f"name: x\ncloud: {cloud}\nsteps:\n  - walk: {{forward: 1}}\n")
    line = run_bad(tmp_path, capsys, path)
    assert "step 1 of 1" in line and "walk needs a simulated scene" in line


def test_a_missing_script_and_bad_yaml_are_exit_2(tmp_path, capsys):
    line = run_bad(tmp_path, capsys, tmp_path / "nope.yaml")
    assert "no such trial script file" in line
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    assert "not valid YAML" in run_bad(tmp_path, capsys, path)


def test_a_good_script_is_read_into_steps():
    script = load_script(ROOT / "trials" / "walk_to_door.yaml", load_config())
    assert script.source_kind == "scene" and Path(script.source).is_file()
    kinds = [s.kind for s in script.steps]
    assert kinds.count("walk") == 3 and "task" in kinds
    task = next(s for s in script.steps if s.kind == "task")
    assert task.args["near"] == "door-1" and task.args["within"] == 0.8
    assert task.describe() == "task reach the open door (within 0.8 metres of door-1)"


def test_every_bundled_trial_is_valid():
    trials = sorted((ROOT / "trials").glob("*.yaml"))
    assert len(trials) >= 4
    for path in trials:
        load_script(path, load_config())


def test_the_script_error_is_an_input_error():
    with pytest.raises(ScriptError):
        load_script(ROOT / "trials" / "missing.yaml", load_config())
