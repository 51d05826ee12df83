"""Guidance in the console: ``g`` plans a route to the focused item and says it; each step
updates it; following it reaches the item without a collision; ``G`` stops it."""

from __future__ import annotations

import dataclasses

from app.config import load_config
from app.console.session import build_session


def _session(scene: str, events: list):
    cfg = load_config(None, {"speech": {"backend": "none"}})
    cfg = dataclasses.replace(cfg, scanner=dataclasses.replace(cfg.scanner, sweep_time_s=3.0))
    printed: list[str] = []
    s = build_session(cfg, scene, on_event=lambda t, **f: events.append((t, f)),
                      printer=printed.append, mode="screen-reader")
    return s, printed


def test_guide_to_the_open_door_and_arrive_without_a_collision():
    events: list = []
    s, printed = _session("scenes/seminar_room.yaml", events)
    s.start()
    doors = s.model["doors"]
    target = next(d for d in doors if d["state"] == "open")
    while s.current is None or s.current.get("id") != target["id"]:
        s.handle_key("d")
    s.handle_key("g")
    assert any(line.startswith("Route to") for line in printed), printed[-3:]
    for _ in range(40):
        g = s.guide.current
        if g is None:
            break
        ins = g.last
        if abs(ins.turn_deg) >= 15:
            s.walk(turn=round(ins.turn_deg / 15) * 15)
        else:
            s.walk(forward=min(0.5, max(ins.distance_m, 0.1)))
    kinds = [t for t, _ in events]
    assert "collision" not in kinds
    assert any(f.get("arrived") for t, f in events if t == "guidance"), printed[-5:]
    assert any(line.startswith("Arrived") for line in printed)
    s.close("test done")


def test_guidance_needs_an_item_and_can_be_stopped():
    events: list = []
    s, printed = _session("scenes/seminar_room.yaml", events)
    s.start()
    s.handle_key("g")
    assert printed[-1].startswith("Choose an item first")
    s.handle_key("G")
    assert printed[-1] == "No guidance to stop"
    s.handle_key("o")
    s.handle_key("g")
    assert printed[-1].startswith(("Route to", "No route"))
    s.handle_key("G")
    assert printed[-1] == "Guidance stopped"
    s.close("test done")


def test_guidance_gives_up_when_every_way_out_is_unseen_floor(make_model):
    # the floor within 1.4 metres all round is unseen, and the model's scanner stands 0.75
    # metres up: its blind cone ends at 0.75 metres, so that floor is the scanner's to see,
    # not the cane's; every step forward is refused; turning on the spot is no way forward
    from app.console.surveyors import ModelSurveyor
    from app.console.walk import Walker
    from app.sim.simulator import Simulator

    model = make_model(hazards=False)
    model["objects"] = []
    rows = []
    for r in range(45):
        y = -2.5 + (r + 0.5) * 0.1
        rows.append("".join("?" if (-2.0 + (c + 0.5) * 0.1) ** 2 + y * y < 1.4 ** 2 else "."
                            for c in range(50)))
    model["grid"] = {"resolution": 0.1, "origin": [-2.0, -2.5], "rows": rows}
    cfg = load_config(None, {"speech": {"backend": "none"}})
    walker = Walker(Simulator.from_scene_file("scenes/seminar_room.yaml", cfg))
    events: list = []
    printed: list[str] = []
    s = build_session(cfg, surveyor=ModelSurveyor([model], walker=walker),
                      on_event=lambda t, **f: events.append((t, f)), printer=printed.append,
                      mode="screen-reader")
    s.start()
    s.handle_key("d")
    assert s.current["id"].startswith("door-")
    s.handle_key("g")
    assert s.guide.current is not None
    moves = 0
    while s.guide.current is not None and moves < 20:
        ins = s.guide.current.last
        if abs(ins.turn_deg) >= 15:
            s.walk(turn=round(ins.turn_deg / 15) * 15)
        else:
            s.walk(forward=0.5)
        moves += 1
    assert s.guide.current is None, printed[-6:]
    assert sum(1 for t, _ in events if t == "refused") == 3
    assert not any(t == "walk" and f.get("distance") for t, f in events)
    assert not any(t == "cane" for t, _ in events)
    assert [f for t, f in events if t == "guidance"][-1]["text"] == (
        "I cannot see the floor ahead; no route found")
    s.close("test done")


def test_the_first_turn_on_a_spot_checks_the_route_and_later_turns_there_keep_it(
        make_model):
    # the scan after the first turn shows an obstacle across the way the route's scan did
    # not show (what was behind the user): the way is planned again round it; a turn on the
    # same spot after that keeps the route (the same place from another heading: no
    # zig-zag on the spot)
    from app.console.surveyors import ModelSurveyor
    from app.console.walk import Walker
    from app.sim.simulator import Simulator

    free = make_model(hazards=False)
    free["objects"] = []
    blocked = make_model(hazards=False)
    blocked["objects"] = []
    rows = [list("." * 50) for _ in range(45)]
    for r in range(45):
        for c in range(50):
            x, y = -2.0 + (c + 0.5) * 0.1, -2.5 + (r + 0.5) * 0.1
            if 1.0 <= x <= 1.3 and -1.6 <= y <= 0.3:
                rows[r][c] = "#"
    blocked["grid"] = {**blocked["grid"], "rows": ["".join(r) for r in rows]}
    cfg = load_config(None, {"speech": {"backend": "none"}})
    walker = Walker(Simulator.from_scene_file("scenes/seminar_room.yaml", cfg))
    events: list = []
    s = build_session(cfg, surveyor=ModelSurveyor([free, blocked], walker=walker),
                      on_event=lambda t, **f: events.append((t, f)), printer=lambda _l: None,
                      mode="screen-reader")
    s.start()
    door = next(d for d in s.model["doors"] if d["id"] == "door-1")
    while s.current is None or s.current.get("id") != door["id"]:
        s.handle_key("d")
    s.handle_key("g")
    assert s.guide.current is not None
    s.walk(turn=-15)                  # the scan now shows the obstacle: news
    guided = [f for t, f in events if t == "guidance"]
    assert guided[-1].get("replanned"), guided
    assert guided[-1]["text"].startswith("Blocked by "), guided
    assert "; turn to " in guided[-1]["text"] or "; walk " in guided[-1]["text"], guided
    for turn in (15, -15):            # the same spot from other headings: the route kept
        s.walk(turn=turn)
    again = [f for t, f in events if t == "guidance"][len(guided):]
    assert len(again) == 2 and not any(f.get("replanned") for f in again), again
    s.close("test done")
