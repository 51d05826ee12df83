"""The configuration loader: defaults, merging, and one clear line for every bad value."""

from __future__ import annotations

import dataclasses
import json
import logging

import pytest
import yaml

from app import resources
from app.cli import main
from app.config import DEFAULT_CONFIG, config_layers, load_config, origin_of, save_user_setting
from app.errors import ConfigError
from tests.conftest import write


def test_defaults_load_and_are_frozen(config):
    assert config.scanner.beams == 1081
    assert config.scanner.sweep_time_s == 7.5
    assert config.console.keys["s"] == "scan"
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.scanner.beams = 3  # type: ignore[misc]


def test_file_then_flags_override_in_order(tmp_path):
    f = write(tmp_path, "c.yaml", "speech:\n  voice: slow\nanalysis:\n  seed: 4\n")
    c = load_config(f, {"speech": {"voice": "fast"}})
    assert c.speech.voice == "fast"          # the flag wins over the file
    assert c.analysis.seed == 4              # the file wins over the default
    assert c.analysis.voxel_size_m == load_config().analysis.voxel_size_m


@pytest.mark.parametrize("text, key, words", [
    ("scanner:\n  colour: red\n", "scanner.colour", "unknown key"),
    ("scanner:\n  sweep_time_s: fast\n", "scanner.sweep_time_s", "expected a number"),
    ("scanner:\n  sweep_time_s: -2\n", "scanner.sweep_time_s", "out of range"),
    ("speech:\n  backend: loud\n", "speech.backend", "expected one of"),
    ("scanner:\n  beams: 2.5\n", "scanner.beams", "whole number"),
    ("trial:\n  fsync: 1\n", "trial.fsync", "true or false"),
    ("colours: {}\n", "colours", "unknown key"),
    ("scanner: [1, 2]\n", "scanner", "mapping"),
])
def test_bad_values_name_file_and_key(tmp_path, text, key, words):
    f = write(tmp_path, "bad.yaml", text)
    with pytest.raises(ConfigError) as err:
        load_config(f)
    message = str(err.value)
    assert str(f) in message and key in message and words in message
    assert "\n" not in message


def test_bad_flag_value_is_attributed_to_the_command_line():
    with pytest.raises(ConfigError, match=r"command line: speech\.backend"):
        load_config(None, {"speech": {"backend": "shout"}})


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="no such configuration file"):
        load_config(tmp_path / "nope.yaml")
    f = write(tmp_path, "broken.yaml", "scanner: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(f)


@pytest.fixture
def user_home(tmp_path, monkeypatch):
    """An empty XDG configuration folder of this test's own; the settings file's path."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    (tmp_path / "xdg" / "guidedog").mkdir(parents=True)
    return tmp_path / "xdg" / "guidedog" / "config.yaml"


def test_the_user_settings_sit_between_the_defaults_and_the_config_file(tmp_path, user_home):
    write(user_home.parent, "config.yaml", "speech:\n  voice: slow\n  rate_wpm: 210\n")
    assert load_config().speech.voice == "slow"
    assert load_config().speech.rate_wpm == 210
    f = write(tmp_path, "c.yaml", "speech:\n  voice: fast\n")
    c = load_config(f)
    assert c.speech.voice == "fast" and c.speech.rate_wpm == 210
    assert load_config(f, {"speech": {"rate_wpm": 100}}).speech.rate_wpm == 100
    layers = config_layers(f, {"quiet": True})
    assert [name for name, _ in layers] == [str(DEFAULT_CONFIG), str(user_home), str(f),
                                            "command line"]
    assert origin_of("speech.rate_wpm", layers) == str(user_home)
    assert origin_of("speech.voice", layers) == str(f)
    assert origin_of("scanner.beams", layers) == str(DEFAULT_CONFIG)


@pytest.mark.parametrize("text, words", [
    ("speech: [oops\n", "not valid YAML"),
    ("- 1\n- 2\n", "mapping"),
    ("speech:\n  rate_wpm: 9000\n", "speech.rate_wpm = 9000: out of range"),
    ("speech:\n  colour: red\n", "unknown key"),
])
def test_a_damaged_user_file_is_named_once_and_ignored(user_home, caplog, text, words):
    write(user_home.parent, "config.yaml", text)
    with caplog.at_level(logging.WARNING, logger="guidedog"):
        c = load_config()
    assert c == load_config(user=False)
    (line,) = [r.getMessage() for r in caplog.records]
    assert line.startswith(str(user_home)) and words in line and "ignored" in line
    assert "\n" not in line


def test_a_saved_setting_is_kept_beside_the_others_and_loads_next_time(user_home):
    write(user_home.parent, "config.yaml", "speech:\n  voice: slow\n")
    assert save_user_setting("speech.rate_wpm", 200) == user_home
    assert save_user_setting("console.mode", "screen-reader") == user_home
    c = load_config()
    assert (c.speech.rate_wpm, c.speech.voice, c.console.mode) == (200, "slow", "screen-reader")
    assert sorted(p.name for p in user_home.parent.iterdir()) == ["config.yaml"]


def test_saving_over_a_damaged_file_keeps_only_the_new_setting(user_home):
    write(user_home.parent, "config.yaml", "speech: [oops\n")
    save_user_setting("speech.rate_wpm", 150)
    assert yaml.safe_load(user_home.read_text()) == {"speech": {"rate_wpm": 150}}


def test_the_user_folders_follow_xdg_and_default_under_home(tmp_path, monkeypatch):
    for variable in ("XDG_CONFIG_HOME", "XDG_DATA_HOME", "XDG_STATE_HOME"):
        monkeypatch.delenv(variable, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert resources.user_config_file() == tmp_path / ".config/guidedog/config.yaml"
    assert resources.user_data("scenes") == tmp_path / ".local/share/guidedog/scenes"
    assert resources.logs_dir() == tmp_path / ".local/state/guidedog/logs"
    monkeypatch.setenv("XDG_STATE_HOME", "relative/is/ignored")
    assert resources.logs_dir() == tmp_path / ".local/state/guidedog/logs"
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    assert resources.logs_dir() == tmp_path / "state/guidedog/logs"


def test_the_defaults_are_read_from_the_package():
    assert resources.bundled("config") / "default.yaml" == DEFAULT_CONFIG
    assert DEFAULT_CONFIG.is_file()
    assert "app" in DEFAULT_CONFIG.parts and DEFAULT_CONFIG.parent.name == "config"


def test_guidedog_config_says_where_each_value_came_from(tmp_path, user_home, capsys):
    write(user_home.parent, "config.yaml", "speech:\n  rate_wpm: 200\n")
    f = write(tmp_path, "c.yaml", "analysis:\n  seed: 3\n")
    assert main(["config", "--config", str(f), "--voice", "slow"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert f"speech.rate_wpm: 200 (from {user_home})" in lines
    assert f"analysis.seed: 3 (from {f})" in lines
    assert "speech.voice: slow (from command line)" in lines
    assert f"scanner.beams: 1081 (from {DEFAULT_CONFIG})" in lines
    assert f"Your settings file: {user_home}" in lines
    assert main(["config", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["settings"]["speech.rate_wpm"] == {"value": 200, "from": str(user_home)}
    assert data["settings"]["quiet"] == {"value": False, "from": str(DEFAULT_CONFIG)}


def test_a_settings_folder_that_cannot_be_read_is_named_once_and_ignored(user_home, caplog,
                                                                           monkeypatch):
    real_is_file = type(user_home).is_file

    def is_file(self):
        if self == user_home:
            raise PermissionError(13, "Permission denied")
        return real_is_file(self)

    monkeypatch.setattr(type(user_home), "is_file", is_file)
    with caplog.at_level(logging.WARNING, logger="guidedog"):
        c = load_config()
    assert c == load_config(user=False)
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0] == f"{user_home}: cannot be read (Permission denied); your settings file " \
                       "is ignored"
    assert resources.find("scenes", "office") == resources.bundled("scenes") / "office.yaml"
