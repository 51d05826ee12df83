"""The analysis on real clouds recorded by others: no crash, a level floor, plausible heights."""

from __future__ import annotations

import dataclasses
import json

import jsonschema
import numpy as np
import pytest

from app.cloud_io import read_cloud
from app.understanding import understand
from tests.conftest import SCHEMA, real

VALIDATOR = jsonschema.Draft202012Validator(json.loads(SCHEMA.read_text()))


def test_room_scan_floor_level_and_room_height(config):
    """A real 360-degree laser scan with z up: floor found, level, ceiling plausible."""
    pts = read_cloud(real("room_scan1.pcd"))
    model = understand(pts, config.analysis, source={"kind": "file", "name": "room_scan1"}).model
    VALIDATOR.validate(model)
    assert model["floor"] is not None
    n = np.array(model["floor"]["normal_sensor"])
    assert np.degrees(np.arccos(n @ [0, 0, 1])) < 5.0
    assert 0.3 < model["sensor_height"] < 2.5
    assert model["ceiling"] is not None and 2.2 < model["ceiling"]["height"] < 4.0
    assert len(model["walls"]) >= 2
    assert model["timings_ms"]["total"] > 0


@pytest.mark.parametrize("name", ["capture0001", "office1"])
def test_depth_camera_frames_with_gravity(config, name):
    """Depth-camera frames look along +z with y down: gravity (0, 1, 0) tells up."""
    pts = read_cloud(real(f"{name}.pcd"))
    cfg = dataclasses.replace(config.analysis, horizontal_tolerance_deg=15.0)
    model = understand(pts, cfg, source={"kind": "file", "name": name},
                    gravity=np.array([0.0, 1.0, 0.0])).model
    VALIDATOR.validate(model)
    assert model["floor"] is not None
    n = np.array(model["floor"]["normal_sensor"])
    assert np.degrees(np.arccos(n @ [0, -1, 0])) < 15.0
    assert 0.3 < model["sensor_height"] < 2.5


@pytest.mark.parametrize("name", ["fragment", "table_scene_mug_stereo_textured"])
def test_dominant_plane_with_largest_plane_up(config, name):
    """Without a known up, the largest plane sets it: a plane is found, nothing crashes."""
    pts = read_cloud(real(f"{name}.pcd"))
    cfg = dataclasses.replace(config.analysis, up="largest_plane", voxel_size_m=0.02,
                              min_plane_points=50)
    model = understand(pts, cfg, source={"kind": "file", "name": name}).model
    VALIDATOR.validate(model)
    assert model["planes"], "no plane found"
    assert model["floor"] is not None
    assert model["timings_ms"]["total"] > 0
