"""The emulated laser and servo streamed: the drop ahead is warned while the servo still turns,
from the provisional lines handed on during the sweep; the full analysis uses the final ones."""

from __future__ import annotations

import dataclasses

from app.config import Config
from app.hardware.emulate.rig import EmulatedRig
from app.sim.simulator import Simulator
from app.streaming import stream_sweep, with_lead_in
from tests.conftest import scene_path

from .conftest import with_ports


def test_an_emulated_sweep_warns_of_the_drop_before_it_ends(config: Config) -> None:
    config = with_lead_in(config, 30.0)
    sim = Simulator.from_scene_file(scene_path("stairwell_down"), config)
    # half a metre nearer the stairwell than the scene's scanner, which sees the edge at
    # 2 metres, on the line of urgency
    pose = sim.scene.scanner
    sim = sim.with_pose(dataclasses.replace(pose, position=(pose.position[0] + 0.5,
                                                            pose.position[1])))
    rig = EmulatedRig(config.scanner, sim, time_scale=5.0).start()
    marks: list[float] = []
    warned: list[tuple[int, list]] = []
    try:
        result = stream_sweep(with_ports(config, rig), progress=marks.append,
                              on_warning=lambda w: warned.append((len(marks), w)))
    finally:
        rig.stop()
    assert marks == [0.25, 0.5, 0.75]
    # said once, with the servo past a quarter of the sweep (the sector ahead is its first
    # third) and before three quarters (half, on an idle machine: the lines of a loaded one
    # may arrive late)
    assert len(warned) == 1 and 1 <= warned[0][0] <= 2
    assert any(w.family == "down" and abs(w.item["bearing_deg"]) <= 30
               and 1.2 < w.item["distance"] <= 1.8 for w in warned[0][1])
    assert result.early_line is not None and result.early_line < result.lines
    assert result.corrections == []
    assert any(h["type"] in ("drop_off", "stairs_down", "step_down") and h["severity"] == "urgent"
               for h in result.analysis.model["hazards"])
