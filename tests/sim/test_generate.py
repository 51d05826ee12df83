"""The scene generator: every scene loads and simulates, the same seed gives the same file, and
the variety the generator promises is there."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.sim.generate import KINDS, generate_scene, generated_scene, scene_text
from app.sim.meshes import room_parts
from app.sim.scene import load_scene, parse_scene

SEEDS = range(0, 80)


@pytest.fixture(scope="module")
def docs():
    return {s: generate_scene(s) for s in SEEDS}


def test_same_seed_same_document_other_seeds_differ(docs):
    assert scene_text(generate_scene(7)) == scene_text(docs[7])
    assert len({scene_text(d) for d in docs.values()}) == len(docs)


def test_every_generated_scene_loads(docs):
    for s, doc in docs.items():
        scene = parse_scene(doc, f"gen-{s}.yaml")
        assert scene.description.endswith(f"seed {s}.")
        assert 0.5 <= scene.scanner.height <= 1.8
        assert math.hypot(*scene.scanner.tilt) <= 15.0 + 1e-6


def test_the_variety_is_there(docs):
    scenes = [parse_scene(d, "g.yaml") for d in docs.values()]
    kinds = {d["description"].split(",")[0].split(" ")[1] for d in docs.values()}
    assert len(kinds) >= 6, kinds                      # room, L-shaped, corridor, rooms, ...
    sizes = [max(np.ptp([p[0] for p in s.room.outline]), np.ptp([p[1] for p in s.room.outline]))
             for s in scenes if s.room]
    assert min(sizes) < 5 and max(sizes) > 11
    classes = {o.cls for s in scenes for o in s.objects}
    assert {"chair", "table", "desk", "bed", "nightstand", "wardrobe", "shelf", "sofa", "box",
            "bag", "shoes", "person", "pole", "sign"} <= classes
    assert any(o.elevation > 1.0 for s in scenes for o in s.objects)         # overhangs
    feats = {f.type for s in scenes for f in s.floor}
    assert {"stairs_down", "stairs_up", "step", "ramp", "drop_off", "cable"} <= feats
    heights = [f.height for s in scenes for f in s.floor if f.type == "step"]
    assert min(heights) < 0 < max(heights)                                   # raised, sunken
    doors = [(s, o) for s in scenes for o in s.openings if o.type == "door"]
    assert {o.state for _, o in doors} == {"open", "closed"}
    assert any(o.glass for _, o in doors) and any(o.angle for _, o in doors)
    near_corner = 0
    for s, o in doors:
        a, b = s.room.outline[o.wall], s.room.outline[(o.wall + 1) % len(s.room.outline)]
        if min(o.at - o.width / 2, math.dist(a, b) - o.at - o.width / 2) <= 0.3:
            near_corner += 1
    assert near_corner >= 3
    sills = [o.sill for s in scenes for o in s.openings if o.type == "window"]
    assert min(sills) < 0.5 and max(sills) > 1.0
    assert any(s.room is None for s in scenes) and len(KINDS) == 7


def test_chairs_stand_at_their_tables_some_tucked_under(docs):
    tucked = 0
    for doc in docs.values():
        objs = doc.get("objects", [])
        tables = [o for o in objs if o["class"] == "table" and o["size"][0] >= 0.8]
        for c in (o for o in objs if o["class"] == "chair"):
            for t in tables:
                d = np.hypot(*(np.array(c["position"]) - t["position"]))
                if d < max(t["size"][:2]) / 2 + 0.1:
                    tucked += 1
    assert tucked >= 3


def test_an_open_leaf_at_90_degrees_is_where_the_default_open_leaf_is(tmp_path):
    base = ("room: {outline: [[0,0],[4,0],[4,4],[0,4]], height: 2.5}\nopenings:\n"
            "  - {type: door, wall: 0, at: 2, width: 0.9, state: open%s}\n")
    leaves = []
    for extra in ("", ", angle: 90"):
        p = tmp_path / f"d{len(leaves)}.yaml"
        p.write_text(base % extra, encoding="utf-8")
        leaves.append(next(q for q in room_parts(load_scene(p)) if q.label == "door"))
    a, b = (np.sort(q.vertices, axis=0) for q in leaves)
    assert np.abs(a - b).max() < 0.03
    p = tmp_path / "d2.yaml"
    p.write_text(base % ", angle: 30", encoding="utf-8")
    leaf = next(q for q in room_parts(load_scene(p)) if q.label == "door")
    assert leaf.vertices[:, 1].min() > 0.0 - 1e-6 and leaf.vertices[:, 1].max() < 0.9 * 0.6


def test_generated_scenes_simulate_with_their_new_kinds():
    from app.config import load_config
    from app.sim.simulator import Simulator

    seed = next(s for s in SEEDS if any(o.get("glass") for o in
                                        generate_scene(s).get("openings", [])))
    sim = Simulator(generated_scene(seed), load_config().scanner)
    assert any(p.glass for p in sim.parts)
    cloud = sim.scan(seed=0)
    assert len(cloud) > 50_000 and "floor" in set(cloud.labels)


def test_generate_command_writes_loadable_files_the_same_each_time(tmp_path, capsys):
    from app.cli import main

    assert main(["generate", "--seed", "1000000", "--count", "3", "--out",
                 str(tmp_path / "a")]) == 0
    assert main(["generate", "--seed", "1000000", "--count", "3", "--out",
                 str(tmp_path / "b")]) == 0
    files = sorted((tmp_path / "a").glob("*.yaml"))
    assert [f.name for f in files] == [f"generated-{s:07d}.yaml" for s in range(1000000,
                                                                                1000003)]
    for f in files:
        load_scene(f)
        assert f.read_bytes() == (tmp_path / "b" / f.name).read_bytes()
    capsys.readouterr()
    assert main(["generate", "--count", "0", "--out", str(tmp_path / "c")]) == 2
    assert main(["generate", "--profile", "nope", "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert "--count 0" in err and "--profile nope" in err and "Traceback" not in err


def test_a_profile_changes_only_the_scanner_height(docs):
    for s in (1, 2, 3):
        mounted = generate_scene(s, mount_height=1.7)
        assert mounted["scanner"].pop("height") == pytest.approx(1.7, abs=0.31)  # under a ceiling
        plain = dict(docs[s], scanner={k: v for k, v in docs[s]["scanner"].items()
                                       if k != "height"})
        assert scene_text(mounted) == scene_text(plain)
