"""A simulated sweep streamed with scene understanding: what is said early, and corrections."""

from __future__ import annotations

import dataclasses
import functools

import pytest

from app.analysis.stream import Correction, EarlyWarning, StreamResult
from app.config import load_config
from app.phrasing.phrases import Phraser
from app.sim.simulator import Simulator
from app.streaming import BLOCK_LINES, spoken, stream_scan, with_lead_in
from tests.conftest import scene_path


@functools.cache
def _run(name: str):
    config = with_lead_in(load_config(), 30.0)
    sim = Simulator.from_scene_file(scene_path(name), config)
    # half a metre nearer along +x than the scene's scanner (stairwell_down's edge is at
    # 2 metres, the line of urgency)
    pose = sim.scene.scanner
    sim = sim.with_pose(dataclasses.replace(pose, position=(pose.position[0] + 0.5,
                                                            pose.position[1])))
    return stream_scan(lambda: sim.lines(seed=config.analysis.seed, block=BLOCK_LINES), config,
                       {"kind": "scene", "name": name})


def test_the_drop_ahead_is_said_first_while_the_sweep_goes_on():
    run = _run("stairwell_down")
    assert run.early_block is not None and run.early_block < len(run.block_ms) - 1
    assert len(run.block_ms) == run.result.lines // BLOCK_LINES
    # the sweep time when the sector was complete: a third of 7.5 s, not its end
    assert run.block_end_ms[run.early_block] == pytest.approx(2500.0)
    early, corrections = spoken(run.result, Phraser("en"))
    assert early and early[0].startswith(("Drop-off", "Stairs down", "Step down"))
    assert "metre" in early[0] and "o'clock" in early[0]
    assert corrections == []


def _result(early, corrections):
    return StreamResult(analysis=None, early=early, corrections=corrections,   # type: ignore
                        early_line=100, lines=300)


@pytest.mark.parametrize("language", ["en", "es", "nb"])
def test_a_correction_is_said_once_in_words(language):
    drop = {"type": "drop_off", "distance": 1.5, "bearing_deg": 0.0, "severity": "urgent"}
    w = EarlyWarning("hazard", drop, line=100, points=100000)
    further = dict(drop, distance=3.0, severity="warning")
    phraser = Phraser(language)
    early, said = spoken(_result([w], [Correction(w, "gone")]), phraser)
    assert len(early) == 1 and len(said) == 1
    assert said[0] == phraser.message("stream.gone", item=early[0])
    assert early[0] in said[0] and said[0] != early[0]
    _, said = spoken(_result([w], [Correction(w, "not_urgent", further)]), phraser)
    assert said == [phraser.message("stream.not_urgent", item=phraser.hazard(further))]
    assert phraser.distance(3.0) in said[0]
