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
    assert model["setting"] == "indoors"
    assert not [h for h in model["hazards"] if h["severity"] == "urgent"]   # a room, no drop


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
    assert model["setting"] != "outdoors"          # a narrow indoor view
    assert not [h for h in model["hazards"] if h["severity"] == "urgent"]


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


def test_room_scan_walls_once_and_its_doorway(config):
    """The real room scan: each wall once (no two parallel walls within a wall's thickness),
    the 0.6 m opening in the x = -2.6 wall found open, at most one other door, no urgent
    hazard."""
    pts = read_cloud(real("room_scan1.pcd"))
    model = understand(pts, config.analysis, source={"kind": "file", "name": "room_scan1"}).model
    walls = model["walls"]
    for i, a in enumerate(walls):
        da = np.subtract(a["end"], a["start"]) / a["length"]
        for b in walls[i + 1:]:
            db = np.subtract(b["end"], b["start"]) / b["length"]
            if abs(float(da @ db)) < np.cos(np.radians(10)):
                continue                            # not parallel
            normal = np.array([-da[1], da[0]])
            apart = abs(float(normal @ (np.subtract(b["start"], a["start"]))))
            assert apart > 0.3, f"{a['id']} and {b['id']} are one wall, {apart:.2f} m apart"
    # the sensor stands at the cloud's origin: x = -2.6 there is about x = -2.6 here too
    doorway = [d for d in model["doors"] if abs(d["center"][0] + 2.6) < 0.2
               and -0.5 < d["center"][1] < 0.1]
    assert len(doorway) == 1, model["doors"]
    assert abs(doorway[0]["width"] - 0.6) <= 0.1 and doorway[0]["state"] == "open"
    assert len(model["doors"]) <= 2, model["doors"]
    assert not [h for h in model["hazards"] if h["severity"] == "urgent"], model["hazards"]


def test_kinect_stairs_with_gravity_and_forward(config):
    """README facts: 5 steps up straight ahead, rises 8.7-11.5 cm (mean 9.4), first riser
    0.53 m from the camera's foot; rails, clutter and the background add nothing."""
    pts = read_cloud(real("stairs_kinect2.pcd"))
    model = understand(pts, config.analysis, source={"kind": "file", "name": "stairs"},
                       gravity=np.array([1.0, 0.0, 0.0]),
                       forward=np.array([0.0, 1.0, 0.0])).model
    VALIDATOR.validate(model)
    assert 0.5 < model["sensor_height"] < 0.68                    # camera 0.59 m up
    stairs = [h for h in model["hazards"] if h["type"].startswith("stairs")]
    assert len(stairs) == 1, stairs
    st = stairs[0]
    assert st["type"] == "stairs_up" and st["steps"] == 5
    assert st["rise"] == pytest.approx(0.094, abs=0.02)
    assert abs(st["bearing_deg"]) <= 15.0                          # 12 o'clock
    assert st["distance"] == pytest.approx(0.53, abs=0.15)
    assert model["setting"] != "outdoors"                          # a narrow view


def _step_labels(analysis, labels: np.ndarray) -> list[tuple[object, np.ndarray]]:
    """Each step's hazard and the SemanticKITTI ids of the returns in and beside its cells."""
    from app.understanding.regions import grow

    spec = analysis.grid.spec
    flat, inside = spec.cells(analysis.full_user_points[:, :2])
    out = []
    for h in analysis.context["floor_hazards"]:
        if h.type not in ("step_up", "step_down"):
            continue
        mask = np.zeros(spec.shape, dtype=bool)
        mask[h.cells[:, 0], h.cells[:, 1]] = True
        near = grow(mask, 2).ravel()[np.where(inside, flat, 0)] & inside
        out.append((h, labels[near]))
    return out


def test_velodyne_street_floor_kerbs_and_no_slope_steps(config):
    """README facts: the sensor 1.73-1.80 m above a sloping road, kerbs of 6-10 cm where
    road meets sidewalk, no ground within about 4 m; no stairs, no step of the road's slope."""
    pts = read_cloud(real("kerb_velodyne.ply"))
    labels = np.load(real("kerb_velodyne.labels.npy"))
    a = understand(pts, config.analysis, source={"kind": "file", "name": "street"})
    model = a.model
    VALIDATOR.validate(model)
    assert model["floor"] is not None
    assert 1.73 <= model["sensor_height"] <= 1.80
    assert model["setting"] == "outdoors"
    assert not [h for h in model["hazards"] if h["type"].startswith("stairs")]
    steps = _step_labels(a, labels)
    road, sidewalk = 9, 11
    kerbs = [h for h, lab in steps if h.extra.get("kerb") and 0.06 <= abs(h.height) <= 0.10
             and (lab == road).any() and (lab == sidewalk).any()]
    assert kerbs, [(h.type, h.height) for h, _ in steps]
    # a step on the road alone is the road's slope taken for a step
    slope_steps = [h for h, lab in steps if len(lab) and np.mean(lab == road) > 0.9]
    assert not slope_steps, [(h.type, h.height) for h in slope_steps]
    assert not [h for h in model["hazards"] if h["severity"] == "urgent"]
