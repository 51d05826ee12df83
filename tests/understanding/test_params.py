"""The detectors' parameter groups: read from the configuration, checked, overridable."""

from __future__ import annotations

import dataclasses

import pytest

from app.config import load_config
from app.errors import ConfigError
from app.understanding.params import DetectorParams, detector_params
from tests.conftest import write


def test_defaults_come_from_the_configuration_and_are_frozen(config):
    p = detector_params(config.analysis)
    assert isinstance(p, DetectorParams)
    assert p.floor_hazards.rise_min_m < p.floor_hazards.rise_max_m
    assert p.floor_hazards.run_min_m < p.floor_hazards.run_max_m
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.floor_hazards.deep_m = 9.0  # type: ignore[misc]


def test_a_config_file_changes_one_threshold(tmp_path, config):
    f = write(tmp_path, "c.yaml",
              "analysis:\n  detectors:\n    floor_hazards:\n      min_step_m: 0.06\n")
    p = detector_params(load_config(f).analysis)
    assert p.floor_hazards.min_step_m == 0.06
    assert p.floor_hazards.deep_m == detector_params(config.analysis).floor_hazards.deep_m


@pytest.mark.parametrize("group, values, words", [
    ("floor_hazards", {"min_step_m": -1.0}, "out of range"),
    ("floor_hazards", {"min_step_m": "high"}, "expected a number"),
    ("floor_hazards", {"colour": 1}, "unknown key"),
    ("floor_hazards", {"merge_cells": 2.5}, "whole number"),
])
def test_a_bad_threshold_is_one_line_naming_its_key(config, group, values, words):
    base = {k: dict(v) for k, v in config.analysis.detectors.items()}
    base[group].update(values)
    cfg = dataclasses.replace(config.analysis, detectors=base)
    with pytest.raises(ConfigError) as err:
        detector_params(cfg)
    message = str(err.value)
    assert f"analysis.detectors.{group}." in message and words in message
    assert "\n" not in message
