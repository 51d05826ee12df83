"""Walking in simulated scenes with the arrow keys: steps, turns, collisions and falls."""

from __future__ import annotations

import pytest

from app.config import load_config
from app.console.walk import Walker
from app.sim.simulator import Simulator


def test_walking_into_the_table_is_a_collision(harness):
    h = harness(source="scenes/seminar_room.yaml")
    h.wait_said("Scan done")
    h.press("up", said="Forward 50 centimetres")
    h.wait_event("scan_done", model="scan-2")
    h.press("up", said="Forward 50 centimetres", )
    h.wait_event("scan_done", model="scan-3")
    h.press("up", said="Bump: table")
    bump = h.wait_event("collision")
    assert bump == {"position": [3.0, 2.5], "heading": 0.0, "hit": "table", "kind": "bump",
                    "text": "Bump: table"}
    walks = h.types("walk")
    assert [w["position"] for w in walks] == [[2.5, 2.5], [3.0, 2.5]]
    record = next(r for r in h.backend.records if r.text == "Bump: table")
    assert record.priority == "urgent"
    assert "Bump: table" in h.printed
    # Turning away and walking on works again.
    h.press("left", said="Turned left 30 degrees")
    h.wait_event("scan_done", model="scan-4")
    assert h.types("walk")[-1]["heading"] == 30.0


def test_walking_onto_the_stairs_down_is_a_fall(harness):
    h = harness(source="scenes/stairwell_down.yaml")
    h.wait_said("Scan done")
    for n in range(2, 5):
        h.press("up", said="Forward 50 centimetres")
        h.wait_event("scan_done", model=f"scan-{n}")
    h.press("up", said="Fall: stairs")
    fall = h.wait_event("collision", kind="fall")
    assert fall["hit"] == "stairs" and fall["position"] == [3.0, 2.0]
    assert h.session.surveyor.walker.position == (3.0, 2.0)  # the step did not happen


def test_walking_outside_a_simulated_scene_is_said(harness, make_model):
    h = harness(models=[make_model()])
    h.wait_said("Scan done")
    h.press("up", said="Walking works only in a simulated scene")


def test_walk_from_a_script_steps_in_half_metres_and_stops_at_the_kerb(console_config):
    from app.console.session import build_session

    events = []
    session = build_session(console_config, "scenes/outdoor_kerb.yaml", printer=lambda s: None,
                            on_event=lambda t, **f: events.append((t, f)))
    try:
        results = session.walk(forward=3.0)
        kinds = [r.kind for r in results]
        # four steps to the kerb's edge, then a fall, or the step refused because the
        # floor beyond the edge is not seen
        assert kinds[:4] == ["moved"] * 4 and kinds[4:] in (["fall"], ["refused"])
        types = [t for t, _ in events]
        assert [t for t in types if t in ("walk", "collision", "refused")] == ["walk"] * 4 + (
            ["collision"] if kinds[4:] == ["fall"] else ["refused"])
        assert types.count("scan_done") == 5  # a first look, then one a step
        texts = [a.text for a in session.announcer.history]
        assert texts.count("Forward 50 centimetres") == 4
        end = ("Fall: drop-off" if kinds[4:] == ["fall"]
               else "I cannot see the floor ahead; the step is refused")
        assert texts[-1] == end
        # the kerb was said again as it neared, and "Stop" before the edge
        stop = next(i for i, t in enumerate(texts) if t.startswith("Stop"))
        assert stop < len(texts) - 1
    finally:
        session.close("test", wait_s=0)


@pytest.fixture(scope="module")
def seminar():
    return Simulator.from_scene_file("scenes/seminar_room.yaml", load_config())


def test_walker_turns_and_backs_away(seminar):
    w = Walker(seminar)
    assert w.turn(90).heading == 90.0
    assert w.step(-0.5).position == pytest.approx((2.0, 2.0))
    assert w.to_world((1.0, 0.0)) == pytest.approx((2.0, 3.0))
    w.turn(-180)
    assert w.heading == -90.0


def test_walker_bumps_into_a_wall(seminar):
    w = Walker(seminar)
    w.turn(180)  # facing the wall at x = 0, 2 metres behind the start
    results = [w.step(0.5) for _ in range(4)]
    assert [r.kind for r in results] == ["moved", "moved", "moved", "bump"]
    assert results[-1].what == "wall" and results[-1].distance == pytest.approx(0.5, abs=0.1)


def test_a_walker_standing_against_a_table_steps_away_from_it_but_not_into_it():
    # table_edge puts the user where the scanner is, at the table's front edge: the body
    # overlaps the table top it stands against
    sim = Simulator.from_scene_file("scenes/table_edge.yaml", load_config())
    w = Walker(sim)
    assert w.position == pytest.approx((1.6, 2.0))
    w.turn(30)                                   # away from the table, along its edge
    assert w.step(0.5).kind == "moved"
    w.place((1.6, 2.0), 180.0)                   # into it
    bump = w.step(0.5)
    assert bump.kind == "bump" and bump.what == "table"
    assert bump.height == pytest.approx(0.74, abs=0.05)
    w.place((1.85, 2.0), 180.0)                  # clear of it, then walking into it
    bump = w.step(0.5)
    assert bump.kind == "bump" and bump.what == "table"
