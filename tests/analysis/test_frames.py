"""Any sensor's frame: ahead from a forward vector, a floor found from any mount's height."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.analysis.floor import Floor, lowest_ray_deg, near_radius, user_frame
from app.cli import main
from app.understanding import understand
from tests.conftest import analysis, scan, scene_path, write

# a rotation taking the scanner's frame (z up, x ahead) to a camera's (y down, z ahead)
CAMERA = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


def test_ahead_is_the_forward_vector_projected_on_the_floor():
    floor = Floor(normal=np.array([0.0, 0.0, 1.0]), offset=1.0, kind="floor", plane=0, points=9)
    frame = user_frame(floor, np.array([0.0, 2.0, -0.5]))      # tilted down, along y
    assert np.allclose(frame.axes[0], [0, 1, 0])
    assert np.allclose(frame.axes[1], [-1, 0, 0])              # left of ahead
    assert np.allclose(user_frame(floor).axes[0], [1, 0, 0])   # no forward: the sensor's x
    with pytest.raises(ValueError, match="degrees from the vertical"):
        user_frame(floor, np.array([0.1, 0.0, -1.0]))


def test_a_camera_frame_with_gravity_and_forward_gives_the_scanner_frame_bearings(config):
    """The same scan turned into a camera's frame: walls and doors at the same bearings."""
    name = scene_path("corridor_doors")
    base = analysis(name).model
    turned = scan(name).points @ CAMERA.T
    model = understand(turned, config.analysis, source={"kind": "file", "name": "camera"},
                       gravity=CAMERA @ [0, 0, -1.0], forward=CAMERA @ [1.0, 0, 0]).model
    assert abs(model["sensor_height"] - base["sensor_height"]) < 0.01
    assert len(model["doors"]) == len(base["doors"]) > 0
    for a, b in zip(sorted(d["bearing_deg"] for d in model["doors"]),
                    sorted(d["bearing_deg"] for d in base["doors"]), strict=True):
        assert abs(a - b) < 2.0


@pytest.mark.parametrize("flags", [
    ["--gravity", "0,0,-1", "--forward", "0.2,0,-1"],     # 11 degrees from gravity
    ["--forward", "0,0.1,1"],                            # straight up, against the floor
    ["--forward", "1,2"],
])
def test_a_forward_that_tells_no_way_along_the_floor_exits_2(capsys, flags):
    code = main(["analyze", scene_path("table_edge"), *flags])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "forward" in err and "Traceback" not in err


def test_forward_from_the_configuration_turns_ahead(tmp_path, capsys):
    f = write(tmp_path, "c.yaml", "analysis:\n  forward: [0.0, -1.0, 0.0]\n")
    assert main(["analyze", scene_path("table_edge"), "--json", "--config", str(f)]) == 0
    turned = json.loads(capsys.readouterr().out)
    base = analysis(scene_path("table_edge")).model
    # ahead is now the sensor's -y, so its +x is to the left: every wall 90 degrees round
    assert len(turned["walls"]) == len(base["walls"]) > 0
    for w in base["walls"]:
        assert min(abs((t["bearing_deg"] - w["bearing_deg"] - 90.0 + 180.0) % 360.0 - 180.0)
                   for t in turned["walls"]) < 3.0


def _velodyne(height: float, lowest_deg: float, slope: float = 0.0) -> np.ndarray:
    """A lidar frame with rings from 2 degrees up to ``lowest_deg`` down on a flat ground and
    a building's wall 12 m away: no ground within height / tan(lowest) of the foot."""
    rng = np.random.default_rng(1)
    az = np.radians(np.arange(0.0, 360.0, 0.4))
    rows = []
    for el in np.linspace(-lowest_deg, 2.0, 64):
        d = np.array([np.cos(az) * np.cos(np.radians(el)), np.sin(az) * np.cos(np.radians(el)),
                      np.full(len(az), np.sin(np.radians(el)))]).T
        t_ground = np.where(d[:, 2] < -1e-3, height / np.maximum(-d[:, 2], 1e-3), np.inf)
        t_wall = 12.0 / np.maximum(np.abs(d[:, 0]), 1e-3)
        t = np.minimum(t_ground, t_wall)
        ok = t < 40.0
        rows.append(d[ok] * t[ok, None])
    pts = np.concatenate(rows)
    pts[:, 2] += slope * pts[:, 0]
    return pts + rng.normal(0.0, 0.01, pts.shape)


def test_the_lowest_ray_sets_where_the_floor_must_be_seen():
    pts = _velodyne(1.75, 24.8)
    assert lowest_ray_deg(pts, np.array([0.0, 0.0, 1.0])) == pytest.approx(24.8, abs=0.5)
    assert near_radius(1.75, 24.8) == pytest.approx(1.75 / np.tan(np.radians(24.8)) + 3.0)
    assert near_radius(0.75, 90.0) == pytest.approx(3.0)       # a spinning laser's own foot


def test_a_lidar_high_up_finds_the_ground_beyond_its_blind_ring(config):
    model = understand(_velodyne(1.75, 24.8), config.analysis,
                       source={"kind": "file", "name": "ring"}).model
    assert model["floor"] is not None
    assert model["sensor_height"] == pytest.approx(1.75, abs=0.03)


def test_indoors_outdoors_or_unknown_from_evidence(config):
    open_street = understand(_velodyne(1.75, 24.8), config.analysis,
                             source={"kind": "file", "name": "street"}).model
    assert open_street["setting"] == "outdoors" and open_street["floor"]["kind"] == "ground"
    # a narrow view of a floor close by (a depth camera's): it cannot tell, so not "ground"
    pts = _velodyne(1.2, 24.8)
    az = np.degrees(np.arctan2(pts[:, 1], pts[:, 0]))
    narrow = pts[(np.abs(az) < 30.0) & (np.hypot(pts[:, 0], pts[:, 1]) < 5.0)]
    model = understand(narrow, config.analysis, source={"kind": "file", "name": "cam"}).model
    assert model["floor"] is not None
    assert model["setting"] == "unknown" and model["floor"]["kind"] == "floor"
    assert analysis(scene_path("seminar_room")).model["setting"] == "indoors"
    kerb = analysis(scene_path("outdoor_kerb")).model
    assert kerb["setting"] == "outdoors" and kerb["floor"]["kind"] == "ground"


def test_the_floor_is_what_the_user_stands_on_not_the_lowest_plane(config):
    """A pavement round the foot and a larger road 15 cm lower beyond a kerb: the floor is
    the pavement (the road is the hazard), and the road's extent makes it outdoors."""
    g = np.arange(-12.0, 12.0, 0.05)
    x, y = np.meshgrid(g, g)
    x, y = x.ravel(), y.ravel()
    pavement = x < 2.5
    z = np.where(pavement, -0.75, -0.90)
    pts = np.stack([x, y, z], axis=1) + np.random.default_rng(0).normal(0, 0.003, (len(x), 3))
    keep = np.hypot(x, y) > 0.3
    model = understand(pts[keep], config.analysis, source={"kind": "file", "name": "kerb"}).model
    assert model["sensor_height"] == pytest.approx(0.75, abs=0.01)
    assert model["setting"] == "outdoors"
    downs = [h for h in model["hazards"] if h["type"] in ("step_down", "drop_off")]
    assert downs and min(h["distance"] for h in downs) == pytest.approx(2.5, abs=0.25)
    assert min(downs, key=lambda h: h["distance"])["height"] == pytest.approx(-0.15, abs=0.02)
