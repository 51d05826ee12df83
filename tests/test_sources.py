"""Sources: scene names and paths, the registry of kinds, and what a scan carries."""

from __future__ import annotations

import json
import shutil

import numpy as np
import open3d as o3d
import pytest

from app import resources
from app.cli import main
from app.errors import InputError
from app.sources import SOURCES, Scan, acquire, default_source, resolve_path, source_kind
from tests.conftest import ROOT, scene_path


@pytest.fixture
def user_scenes(tmp_path, monkeypatch):
    """An empty folder of the user's own scenes, this test's own."""
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    folder = tmp_path / "data" / "guidedog" / "scenes"
    folder.mkdir(parents=True)
    return folder


@pytest.mark.parametrize("text, kind", [
    ("office", "scene"), ("office.yaml", "scene"), ("scenes/office.yaml", "scene"),
    ("/any/room.yml", "scene"), ("room.ply", "file"), ("room.NPY", "file"),
    ("scanner", "scanner"), ("emulator:office", "emulator"),
])
def test_each_kind_of_source_is_chosen_by_suffix_scheme_or_word(text, kind):
    assert source_kind(text) == kind
    assert [s.kind for s in SOURCES].count(kind) == 1


@pytest.mark.parametrize("text", ["room.txt", "offic", "", "scenes"])
def test_anything_else_is_one_line_naming_what_a_source_can_be(text):
    with pytest.raises(InputError) as err:
        source_kind(text)
    message = str(err.value)
    assert message.startswith(f"{text}: not a source") and "scene NAME" in message
    assert "emulator:SCENE" in message and "\n" not in message


def test_a_bundled_scene_by_name_is_the_same_scan_as_by_path(tmp_path, monkeypatch, config):
    monkeypatch.chdir(tmp_path)                      # an empty folder: no scenes/ beside it
    by_name = acquire("office", config)
    by_path = acquire(scene_path("office"), config)
    by_repo_path = acquire("scenes/office.yaml", config)
    assert by_name.source == {"kind": "scene", "name": "cluttered office"}
    np.testing.assert_array_equal(by_name.points, by_path.points)
    np.testing.assert_array_equal(by_name.points, by_repo_path.points)
    assert resolve_path("office") == resources.bundled("scenes") / "office.yaml"
    assert default_source(config) == str(resources.bundled("scenes") / "seminar_room.yaml")


def test_the_users_own_scene_is_found_by_name_after_the_bundled_ones(user_scenes, config):
    shutil.copy(ROOT / "scenes" / "stairs_up.yaml", user_scenes / "my_hall.yaml")
    (user_scenes / "office.yaml").write_text("not: a scene\n")     # a bundled name wins
    assert source_kind("my_hall") == "scene"
    assert resolve_path("my_hall") == user_scenes / "my_hall.yaml"
    assert resolve_path("office") == resources.bundled("scenes") / "office.yaml"
    assert acquire("my_hall", config).source["name"] == "stairs going up"
    assert list(resources.names("scenes"))[-3:] == ["stairwell_down", "table_edge", "two_rooms"]
    assert resources.names("scenes")["my_hall"] == user_scenes / "my_hall.yaml"


def test_a_path_is_itself_when_it_is_a_file(tmp_path, monkeypatch, config):
    own = tmp_path / "office.yaml"
    shutil.copy(ROOT / "scenes" / "table_edge.yaml", own)
    monkeypatch.chdir(tmp_path)
    assert resolve_path("office.yaml") == own.relative_to(tmp_path)  # the file given wins
    assert resolve_path("office") == resources.bundled("scenes") / "office.yaml"
    assert acquire(str(own), config).source["name"] == "table edge"


def test_a_scan_carries_no_gravity_or_forward_unless_its_source_knows_them(config):
    scan = acquire("table_edge", config)
    assert isinstance(scan, Scan) and scan.gravity is None and scan.forward is None
    assert scan.labels is not None and len(scan.labels) == len(scan.points)


def test_the_emulator_source_sweeps_the_scene_through_the_real_drivers(config):
    emulated = acquire("emulator:table_edge", config)
    simulated = acquire("table_edge", config)
    assert emulated.source == {"kind": "emulator", "name": "table edge"}
    assert emulated.points.shape[1] == 3 and emulated.labels is None
    # the same room: no more points than the full pattern, most of its lines kept (the host
    # may drop some lines under load), and nine in ten points within 3 centimetres of the
    # simulated scan's surfaces (range noise is about a centimetre)
    assert 0.5 * len(simulated.points) < len(emulated.points) <= 1.1 * len(simulated.points)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(emulated.points))
    near = np.asarray(cloud.compute_point_cloud_distance(
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(simulated.points))))
    assert np.percentile(near, 90) < 0.03


def test_the_emulator_source_needs_a_scene(config):
    with pytest.raises(InputError, match="expected a scene after emulator:"):
        acquire("emulator:", config)


def test_guidedog_scenes_lists_every_name_with_its_description(user_scenes, capsys):
    shutil.copy(ROOT / "scenes" / "stairs_up.yaml", user_scenes / "my_hall.yaml")
    (user_scenes / "broken.yaml").write_text("name: [\n")
    assert main(["scenes"]) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    bundled = sorted(p.stem for p in (ROOT / "scenes").glob("*.yaml"))
    assert lines[0] == f"{len(bundled) + 1} scenes:"
    assert [line.split(":")[0] for line in lines[1:]] == sorted([*bundled, "my_hall, yours"])
    assert "office: cluttered office. An office 8 by 6 metres with two desks" in out
    assert "my_hall, yours: stairs going up. A hall 7 by 5 metres." in out
    (line,) = err.splitlines()
    assert str(user_scenes / "broken.yaml") in line and line.endswith("; skipped")
    assert main(["scenes", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"]: r["where"] for r in rows}["my_hall"] == "yours"
    assert {r["name"]: r["path"] for r in rows}["office"] == str(
        resources.bundled("scenes") / "office.yaml")


def test_a_scans_frame_is_the_flags_then_the_configuration_then_its_own(config):
    import dataclasses

    own = Scan(np.zeros((1, 3)), None, {"kind": "file", "name": "x"}, 0.0,
               gravity=np.array([0.0, 1.0, 0.0]), forward=np.array([0.0, 0.0, 1.0]))
    assert [v.tolist() for v in own.frame(config)] == [[0, 1, 0], [0, 0, 1]]
    configured = dataclasses.replace(config, analysis=dataclasses.replace(
        config.analysis, forward=(1.0, 0.0, 0.0)))
    gravity, forward = own.frame(configured)
    assert gravity.tolist() == [0, 1, 0] and forward.tolist() == [1, 0, 0]
    gravity, forward = own.frame(configured, forward=np.array([0.0, -1.0, 0.0]))
    assert forward.tolist() == [0, -1, 0]
    assert Scan(np.zeros((1, 3)), None, {}, 0.0).frame(config) == (None, None)
