"""The ground truth evaluate scores against: walls between rooms and their doorways too."""

from __future__ import annotations

import yaml

from app.sim.scene import parse_scene
from app.sim.simulator import Simulator
from app.sim.truth import ground_truth
from tests.conftest import scene_path, simulator

ROOM = """
scanner: {position: [1.5, 2.0], height: 0.75, yaw: 0}
room: {outline: [[0, 0], [8, 0], [8, 4], [0, 4]], height: 2.7}
extra:
  - {type: box, center: [4.06, 0.8, 1.35], size: [0.12, 1.6, 2.7], label: wall}
  - {type: box, center: [4.06, 3.3, 1.35], size: [0.12, 1.4, 2.7], label: wall}
  - {type: box, center: [4.06, 2.1, 2.4], size: [0.12, 1.0, 0.6], label: wall}
  - {type: box, center: [6.5, 1.0, 0.4], size: [0.5, 0.5, 0.8], label: box}
"""


def test_a_wall_between_rooms_and_its_doorway_are_true_items(config):
    truth = ground_truth(simulator(scene_path("two_rooms")), config.analysis)
    wall = truth["walls"][-1]
    assert len(truth["walls"]) == 5                  # the outline's four and the partition
    assert wall["start"] == [3.5, -2.5] and wall["end"] == [3.5, 2.5]   # its face this side
    assert wall["visible"]["length"] > 4.0
    door = [d for d in truth["doors"] if d["wall"] == wall["id"]]
    assert len(door) == 1 and door[0]["state"] == "open" and door[0]["seen"]
    assert door[0]["center"] == [3.5, 0.05] and door[0]["width"] == 1.0


def test_the_partition_face_is_the_one_toward_the_scanner(config):
    data = yaml.safe_load(ROOM)
    near = ground_truth(Simulator(parse_scene(data, "near"), config.scanner), config.analysis)
    data["scanner"]["position"] = [6.0, 2.0]
    far = ground_truth(Simulator(parse_scene(data, "far"), config.scanner), config.analysis)
    # the partition's faces are at x = 4.0 and 4.12; a box on the floor is no wall
    assert len(near["walls"]) == len(far["walls"]) == 5
    assert near["walls"][-1]["start"][0] == 2.5 and far["walls"][-1]["start"][0] == -1.88
    for truth, x in ((near, 2.5), (far, -1.88)):
        (door,) = truth["doors"]
        assert door["center"] == [x, 0.1] and door["width"] == 1.0 and door["state"] == "open"
