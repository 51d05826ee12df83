"""The configuration loader: defaults, merging, and one clear line for every bad value."""

from __future__ import annotations

import dataclasses

import pytest

from app.config import load_config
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
