"""The ground truth scores only the objects the scanner sees: a speck hit by a few ideal
returns is out of its sight, not a missed object."""

from __future__ import annotations

import numpy as np

from app.sim.scene import parse_scene
from app.sim.simulator import Simulator
from app.sim.truth import SEEN_MIN_RETURNS, ground_truth

ROOM = {"scanner": {"position": [1.0, 3.0], "height": 0.75},
        "room": {"outline": [[0, 0], [12, 0], [12, 6], [0, 6]], "height": 2.6}}


def test_an_object_hit_by_a_few_returns_is_unseen_a_box_in_view_is_seen(config):
    speck = {"class": "box", "position": [7.0, 3.2], "size": [0.06, 0.06, 0.08]}
    box = {"class": "box", "position": [3.0, 4.0], "size": [0.4, 0.3, 0.3]}
    sim = Simulator(parse_scene({**ROOM, "objects": [speck, box]}, "sight"), config.scanner)
    hits, part = sim.ideal_hits()
    returns = [int(np.count_nonzero(sim.instances[part] == f"object-{k}")) for k in (0, 1)]
    assert 0 < returns[0] < SEEN_MIN_RETURNS <= returns[1]      # the speck is hit, a little
    truth = ground_truth(sim, config.analysis)
    assert [o["seen"] for o in truth["objects"]] == [False, True]
    # their low-obstacle hazards go with them
    low = [h["seen"] for h in truth["hazards"] if h["type"] == "low_obstacle"]
    assert low == [False, True]
