"""The user's settings: a speech rate changed in one console session is the rate of the next."""

from __future__ import annotations

import io
import json

import yaml

from app.cli import main
from app.config import load_config
from app.console.session import build_session
from app.console.surveyors import ModelSurveyor
from app.speech import NoneBackend


def _session(make_model, printed: list[str], *, save: bool):
    session = build_session(load_config(overrides={"speech": {"backend": "none"}}),
                            surveyor=ModelSurveyor([make_model()]), backend=NoneBackend(),
                            printer=printed.append, mode="screen-reader", save_settings=save)
    session.start()
    return session


def _rate(session) -> int:
    return session.announcer.speaker.voice.rate


def test_a_rate_change_in_one_session_is_the_rate_of_the_next(tmp_path, monkeypatch,
                                                                make_model):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    settings = tmp_path / "guidedog" / "config.yaml"
    printed: list[str] = []
    first = _session(make_model, printed, save=True)
    start, step = _rate(first), first.config.console.rate_step_wpm
    first.handle_key("+")
    first.handle_key("+")
    first.handle_key("-")
    first.close("quit", wait_s=0)
    assert f"Speech rate {start + step} words per minute, saved" in printed
    assert f"Speech rate {start + 2 * step} words per minute, saved" in printed
    assert yaml.safe_load(settings.read_text()) == {"speech": {"rate_wpm": start + step}}
    second = _session(make_model, [], save=True)
    try:
        assert _rate(second) == start + step
    finally:
        second.close("quit", wait_s=0)


def test_a_session_that_does_not_save_leaves_the_settings_alone(tmp_path, monkeypatch,
                                                                 make_model):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    printed: list[str] = []
    session = _session(make_model, printed, save=False)       # a trial, a test
    start, step = _rate(session), session.config.console.rate_step_wpm
    session.handle_key("-")
    session.close("quit", wait_s=0)
    assert printed.count(f"Speech rate {start - step} words per minute") == 1
    assert not (tmp_path / "guidedog").exists()


def test_a_settings_file_that_cannot_be_written_is_said_and_the_rate_still_changes(
        tmp_path, monkeypatch, make_model):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    (tmp_path / "guidedog").write_text("a file where the folder should be")
    printed: list[str] = []
    session = _session(make_model, printed, save=True)
    start, step = _rate(session), session.config.console.rate_step_wpm
    session.handle_key("+")
    assert _rate(session) == start + step
    session.close("quit", wait_s=0)
    assert f"Speech rate {start + step} words per minute, not saved: your settings file " \
           "cannot be written" in printed


def test_browse_log_alone_writes_to_the_state_folder_and_says_the_path_once(
        tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    monkeypatch.setattr("sys.stdin", io.StringIO(""))      # no terminal: one scan, then end
    assert main(["browse", "table_edge", "--speech", "none", "--quiet", "--log"]) == 0
    out, err = capsys.readouterr()
    (log,) = (tmp_path / "state" / "guidedog" / "logs").glob("browse-*.jsonl")
    assert (out + err).count(str(log)) == 1 and f"session log {log}" in err
    types = [json.loads(line)["type"] for line in log.read_text().splitlines()]
    assert types[0] == "session_start" and "session_end" in types
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state"]
