"""The command line: exit statuses, one line on stderr, nothing stray on stdout."""

from __future__ import annotations

import json
import subprocess
import sys

import jsonschema
import pytest

from app.cli import main
from tests.conftest import ROOT, SCHEMA, scene_path, write


def test_config_errors_exit_2_with_one_line(tmp_path, capsys):
    for text in ("scanner:\n  wobble: 1\n", "scanner:\n  sweep_time_s: yes\n",
                 "scanner:\n  sweep_time_s: -7.5\n"):
        f = write(tmp_path, "c.yaml", text)
        code = main(["analyze", scene_path("seminar_room"), "--config", str(f)])
        out, err = capsys.readouterr()
        assert code == 2
        assert out == ""
        assert len(err.strip().splitlines()) == 1 and "scanner." in err
        assert "Traceback" not in err


def test_usage_errors_exit_2(capsys):
    assert main(["analyze", "room.txt"]) == 2
    assert "expected a scene file" in capsys.readouterr().err
    assert main(["simulate"]) == 2
    assert main(["no-such-command"]) == 2


def test_analyze_json_is_one_valid_model_on_stdout():
    proc = subprocess.run([sys.executable, "-m", "app", "analyze", scene_path("seminar_room"),
                           "--json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    model = json.loads(proc.stdout)           # exactly one JSON document, nothing else
    jsonschema.Draft202012Validator(json.loads(SCHEMA.read_text())).validate(model)
    assert model["source"] == {"kind": "scene", "name": "seminar room",
                               "points": model["stats"]["input_points"]}


def test_help_of_every_command(capsys):
    for cmd in ("analyze", "simulate", "evaluate", "bench"):
        with pytest.raises(SystemExit) as done:
            main([cmd, "--help"])
        assert done.value.code == 0
        assert "usage: guidedog " + cmd in capsys.readouterr().out
