"""Pictures of a scene model for the sighted people around the user (app/maps.py)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from app.cli import main
from app.config import ROOT
from app.errors import InputError
from app.maps import CELL_COLOURS, map_figure, write_map


def model() -> dict:
    """A small room: 3 metres ahead, 2 wide, seen from x 0.5 on; a step down ahead."""
    res = 0.1
    rows = []
    for r in range(20):                     # y from -1.0 to 1.0
        row = ""
        for c in range(30):                 # x from 0.5 to 3.5
            x, y = 0.5 + (c + 0.5) * res, -1.0 + (r + 0.5) * res
            row += "#" if x > 3.3 else "!" if 2.0 < x < 2.3 else "?" if y > 0.7 else "."
        rows.append(row)
    return {
        "grid": {"resolution": res, "origin": [0.5, -1.0], "rows": rows},
        "walls": [{"id": "wall-1", "start": [3.4, -1.0], "end": [3.4, 1.0]}],
        "doors": [{"id": "door-1", "center": [3.4, 0.5], "state": "open", "width": 0.9},
                  {"id": "door-2", "center": [3.4, -0.6], "state": "closed", "width": 0.9}],
        "windows": [{"id": "window-1", "center": [3.4, 0.0], "width": 1.0,
                     "sill_height": 0.9}],
        "hazards": [{"id": "hazard-1", "type": "step_down", "position": [2.0, 0.0],
                     "region": [[2.0, -1.0], [2.3, -1.0], [2.3, 1.0], [2.0, 1.0]],
                     "height": -0.15},
                    {"id": "hazard-2", "type": "low_obstacle", "object_class": "cable",
                     "position": [1.0, -0.5], "region": [], "height": 0.01}],
        "objects": [{"id": "object-1", "class": "chair", "center": [1.5, 0.5],
                     "size": [0.5, 0.5, 0.9], "yaw_deg": 30.0}],
    }


def texts(fig) -> set[str]:
    ax = fig.axes[0]
    legend = ax.get_legend()
    return {t.get_text() for t in ax.texts} | {t.get_text() for t in legend.get_texts()} | {
        legend.get_title().get_text()}


def test_every_item_is_labelled_with_its_id_and_the_legend_names_every_mark():
    fig = map_figure(model(), route=[(0, 0), (1.0, 0.3), (3.2, 0.5)],
                     route_label="route to door-1", title="probe")
    words = texts(fig)
    assert {"wall-1", "door-1 open", "door-2 closed", "window-1", "hazard-1 step down",
            "hazard-2 low obstacle: cable", "object-1 chair", "scanner (faces up)",
            "route to door-1"} <= words
    assert {"walkable floor", "obstacle", "not seen", "hazard cells", "hazard (id, type)",
            "wall", "open door", "closed door", "window", "object (id, class)", "scanner",
            "Legend"} <= words


def test_the_picture_is_cropped_to_what_was_seen_with_ahead_up():
    ax = map_figure(model()).axes[0]
    # ahead (x) is up: seen from 0 (the scanner) to 3.5 metres; right (-y) from -1 to 1
    assert ax.get_ylim() == pytest.approx((-0.4, 3.9))
    assert ax.get_xlim() == pytest.approx((-1.4, 1.4))
    assert "ahead" in ax.get_ylabel() and "metres" in ax.get_xlabel()
    far = model()
    far["grid"]["origin"] = [20.5, -1.0]           # what was seen is far ahead
    far.update(walls=[], doors=[], windows=[], hazards=[], objects=[])
    assert map_figure(far).axes[0].get_ylim() == pytest.approx((-0.4, 23.9))


def test_the_png_has_fig_5_s_colours_and_is_the_same_every_time(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    write_map(a, model(), title="probe")
    write_map(b, model(), title="probe")
    assert a.read_bytes() == b.read_bytes()
    img = np.asarray(Image.open(a).convert("RGB")).reshape(-1, 3)
    colours = {tuple(int(v) for v in bytes.fromhex(c[1:])) for c in CELL_COLOURS.values()}
    present = {tuple(p) for p in np.unique(img, axis=0)}
    assert colours <= present                      # walkable, obstacle, not seen, hazard
    w, h = Image.open(a).size
    assert w >= 600 and h >= 400                   # big enough to read


def test_no_map_and_an_unwritable_file_are_one_line_errors(tmp_path):
    empty = {**model(), "grid": None}
    with pytest.raises(InputError, match="no floor was found"):
        write_map(tmp_path / "x.png", empty)
    with pytest.raises(InputError, match="cannot write the map"):
        write_map(tmp_path / "no" / "x.png", model())


def test_analyze_map_draws_the_route_to_an_item(tmp_path, capsys):
    png = tmp_path / "m.png"
    scene = str(ROOT / "scenes" / "stairwell_down.yaml")
    assert main(["analyze", scene, "--map", str(png), "--route", "hazard-1"]) == 0
    assert png.stat().st_size > 10_000 and Image.open(png).format == "PNG"
    bad = tmp_path / "n.png"
    assert main(["analyze", scene, "--map", str(bad), "--route", "door-7"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--route door-7: not an item of this scan" in err[0]
    assert "hazard-1" in err[0] and not bad.exists()
    assert main(["analyze", scene, "--route", "hazard-1"]) == 2
    assert "goes with --map" in capsys.readouterr().err
