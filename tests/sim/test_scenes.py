"""Every bundled scene loads, is described, and simulates; bad scene files give one line."""

from __future__ import annotations

import time

import pytest

from app.errors import SceneError
from app.sim.meshes import scene_parts
from app.sim.scene import load_scene
from tests.conftest import SCENES, write


def test_at_least_eight_bundled_scenes_each_described():
    assert len(SCENES) >= 8
    for path in SCENES:
        scene = load_scene(path)
        assert scene.description.strip(), path
        labels = {p.label for p in scene_parts(scene)}
        assert "floor" in labels


def test_scenes_cover_the_required_situations():
    scenes = [load_scene(p) for p in SCENES]
    feats = {f.type for s in scenes for f in s.floor}
    assert {"stairs_down", "stairs_up", "drop_off", "ramp", "cable"} <= feats
    states = {o.state for s in scenes for o in s.openings if o.type == "door"}
    assert states == {"open", "closed"}
    assert any(s.room is None for s in scenes)                       # outdoors
    assert sum(1 for s in scenes if any(s.scanner.tilt)) >= 2        # off level


def test_simulation_time_per_scene_is_reported():
    """Simulation time is a benchmark figure, not a test condition: this only records it."""
    from app.config import load_config
    from app.sim.simulator import Simulator

    for path in SCENES:
        t0 = time.perf_counter()
        Simulator.from_scene_file(path, load_config()).scan(seed=0)
        print(f"{path.name}: {time.perf_counter() - t0:.2f} s")


BAD = [
    ("name: [1\n", "not valid YAML"),
    ("- a\n- b\n", "expected a mapping"),
    ("colour: red\n", "colour: unknown key"),
    ("scanner: {height: -1}\n", "scanner.height"),
    ("scanner: {position: [1]}\n", "scanner.position"),
    ("room: {outline: [[0,0],[1,0]]}\n", "room.outline"),
    ("room: {outline: [[0,0],[0,4],[4,4],[4,0]]}\n", "counter-clockwise"),
    ("room: {outline: [[0,0],[4,0],[0,4],[4,4]]}\n", "cross"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: door, wall: 0, at: 3.9, width: 0.9}\n", "does not fit"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: door, wall: 7, at: 1, width: 0.9}\n", "openings[0].wall"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: window, wall: 0, at: 2, width: 1, sill: 1.5, top: 1.0}\n", "top"),
    ("openings:\n  - {type: door, wall: 0, at: 1, width: 0.9}\n", "needs a room"),
    ("floor:\n  - {type: stairs_down, region: [3, 1, 2, 2]}\n", "is empty"),
    ("floor:\n  - {type: stairs_down, region: [0, 0, 1, 1], steps: 8, run: 0.3}\n",
     "do not fit"),
    ("floor:\n  - {type: lava, region: [0, 0, 1, 1]}\n", "floor[0].type"),
    ("floor:\n  - {type: step, region: [0, 0, 1, 1], height: 0}\n", "floor[0].height"),
    ("floor:\n  - {type: ramp, region: [0, 0, 1, 1], direction: 45, drop: 0.1}\n",
     "direction"),
    ("objects:\n  - {class: dragon, position: [1, 1]}\n", "objects[0].class"),
    ("objects:\n  - {class: chair, position: [1, 1], size: [0.4, -1, 0.9]}\n",
     "objects[0].size"),
    ("objects:\n  - {class: chair}\n", "objects[0].position"),
    ("objects: 5\n", "objects"),
    ("objects:\n  - {class: sign, position: [1, 1], elevation: -1}\n", "objects[0].elevation"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: door, wall: 0, at: 2, width: 0.9, angle: 30}\n", "needs an open door"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: door, wall: 0, at: 2, width: 0.9, state: open, angle: 200}\n",
     "openings[0].angle"),
    ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
     "  - {type: window, wall: 0, at: 2, width: 0.9, glass: true}\n", "only a door"),
]


@pytest.mark.parametrize("text, words", BAD)
def test_bad_scene_files_give_one_clear_line(tmp_path, text, words):
    path = write(tmp_path, "bad.yaml", text)
    with pytest.raises(SceneError) as err:
        load_scene(path)
    message = str(err.value)
    assert message.startswith(str(path)) and words in message, message
    assert "\n" not in message


def test_bad_scene_on_the_command_line_exits_2(tmp_path, capsys):
    from app.cli import main

    path = write(tmp_path, "bad.yaml", "scanner: {height: -1}\n")
    assert main(["simulate", str(path), "--out", str(tmp_path / "c.ply")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "scanner.height" in err and "Traceback" not in err
    assert main(["simulate", str(tmp_path / "none.yaml"), "--out", "c.ply"]) == 2
