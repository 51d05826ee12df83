"""Phrases in en, es and nb: hazard word first, units spelled out, clock directions right."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from app.config import ROOT
from app.errors import ConfigError
from app.phrasing import HAZARD_TYPES, LANGUAGES, OBJECT_CLASSES, Phraser, centimetres, clock_hour
from app.phrasing.phrases import load_catalogue

BARE_UNIT = re.compile(r"\d\s*(m|cm)\b|\bm\b")


@pytest.fixture(params=LANGUAGES)
def phraser(request) -> Phraser:
    return Phraser(request.param)


def word(phraser: Phraser, key: str) -> str:
    return phraser.message(key)


CLOCK = {"en": ("3 o'clock", "9 o'clock", "12 o'clock"),
         "es": ("a las 3", "a las 9", "a las 12"),
         "nb": ("klokka 3", "klokka 9", "klokka 12")}
ONE_METRE = {"en": "1 metre", "es": "1 metro", "nb": "1 meter"}
TWENTY_CM = {"en": "20 centimetres", "es": "20 centímetros", "nb": "20 centimeter"}


@pytest.mark.parametrize("kind", HAZARD_TYPES)
def test_every_hazard_in_every_language(phraser, kind):
    right, left, ahead = CLOCK[phraser.language]
    text = phraser.hazard({"type": kind, "distance": 1.0, "bearing_deg": -90})
    assert text == f"{word(phraser, f'hazard.{kind}')}, {ONE_METRE[phraser.language]}, {right}"
    text = phraser.hazard({"type": kind, "distance": 0.2, "bearing_deg": 90})
    assert text.startswith(word(phraser, f"hazard.{kind}") + ", ")
    assert text.endswith(f"{TWENTY_CM[phraser.language]}, {left}")
    assert not BARE_UNIT.search(text)
    assert phraser.hazard({"type": kind, "distance": 3, "bearing_deg": 0}).endswith(ahead)


def test_english_hazards_read_as_expected():
    p = Phraser("en")
    assert p.hazard({"type": "step_down", "distance": 0.2, "bearing_deg": 0}) == \
        "Step down, 20 centimetres, 12 o'clock"
    assert p.hazard({"type": "step_down", "distance": 1.04, "bearing_deg": 3}) == \
        "Step down, 1 metre, 12 o'clock"
    assert p.hazard({"type": "stairs_up", "distance": 2.0, "bearing_deg": -60, "steps": 12}) \
        == "Stairs up, 2 metres, 2 o'clock, 12 steps"
    assert p.hazard({"type": "stairs_down", "distance": 2.0, "bearing_deg": 0, "steps": 1}) \
        == "Stairs down, 2 metres, 12 o'clock, 1 step"


def test_hazard_distance_and_bearing_come_from_position_when_missing():
    p = Phraser("en")
    assert p.hazard({"type": "drop_off", "position": [0.0, -2.0]}) == \
        "Drop-off, 2 metres, 3 o'clock"
    assert p.hazard({"type": "overhang", "position": [-1.5, 0.0]}) == \
        "Overhang, 1 and a half metres, 6 o'clock"


@pytest.mark.parametrize("cls", OBJECT_CLASSES)
def test_every_object_class_in_every_language(phraser, cls):
    right = CLOCK[phraser.language][0]
    text = phraser.object({"class": cls, "distance": 1.0, "bearing_deg": -90})
    assert text == f"{word(phraser, f'object.{cls}')}, {ONE_METRE[phraser.language]}, {right}"


def test_an_unlisted_object_class_is_an_object(phraser):
    text = phraser.object({"class": "piano", "distance": 2, "bearing_deg": 0})
    assert text.startswith(word(phraser, "object.unknown") + ", ")


@pytest.mark.parametrize(("state", "en"), [("open", "Open door"), ("closed", "Closed door"),
                                           ("unknown", "Door"), ("ajar", "Door")])
def test_doors_say_their_state(state, en):
    p = Phraser("en")
    assert p.door({"state": state, "center": [4.0, 0.0]}) == f"{en}, 4 metres, 12 o'clock"


def test_walls_windows_and_doors_in_every_language(phraser):
    for kind, item in (("wall", {"id": "wall-1", "distance": 2.0, "bearing_deg": -90}),
                       ("window", {"id": "window-1", "center": [0.0, -2.0], "width": 1.2}),
                       ("door", {"id": "door-2", "state": "open", "center": [0, -2.0]})):
        text = phraser.item(item)
        expected = word(phraser, "door.open" if kind == "door" else kind)
        assert text == f"{expected}, {phraser.distance(2)}, {CLOCK[phraser.language][0]}"


def test_position_in_a_list():
    assert Phraser("en").object({"class": "chair", "distance": 1.5, "bearing_deg": -60},
                                3, 7) == "Chair, 1 and a half metres, 2 o'clock, 3 of 7"
    assert Phraser("es").position(3, 7) == "3 de 7"
    assert Phraser("nb").position(3, 7) == "3 av 7"


@pytest.mark.parametrize(("metres", "en", "es", "nb"), [
    (0.04, "4 centimetres", "4 centímetros", "4 centimeter"),
    (0.001, "1 centimetre", "1 centímetro", "1 centimeter"),
    (0.149, "15 centimetres", "15 centímetros", "15 centimeter"),
    (0.294, "29 centimetres", "29 centímetros", "29 centimeter"),
    (0.296, "30 centimetres", "30 centímetros", "30 centimeter"),
    (0.4, "40 centimetres", "40 centímetros", "40 centimeter"),
    (0.94, "90 centimetres", "90 centímetros", "90 centimeter"),
    (0.96, "1 metre", "1 metro", "1 meter"),
    (1.5, "1 and a half metres", "1 metro y medio", "1 og en halv meter"),
    (2.0, "2 metres", "2 metros", "2 meter"),
    (2.3, "2 and a half metres", "2 metros y medio", "2 og en halv meter"),
    (2.74, "2 and a half metres", "2 metros y medio", "2 og en halv meter"),
    (2.76, "3 metres", "3 metros", "3 meter"),
    (9.8, "10 metres", "10 metros", "10 meter"),
    (12.4, "12 metres", "12 metros", "12 meter"),
    (12.5, "13 metres", "13 metros", "13 meter"),
])
def test_distances_are_rounded_for_speech(metres, en, es, nb):
    assert [Phraser(lang).distance(metres) for lang in LANGUAGES] == [en, es, nb]


def test_distances_in_steps():
    p = Phraser("en", units="steps", step_length_m=0.7)
    assert p.distance(2.1) == "3 steps"
    assert p.distance(0.3) == "1 step"
    assert Phraser("es", units="steps").distance(1.4) == "2 pasos"
    assert Phraser("nb", units="steps").distance(0.7) == "1 skritt"
    assert p.hazard({"type": "step_up", "distance": 1.4, "bearing_deg": 0}) == \
        "Step up, 2 steps, 12 o'clock"


@pytest.mark.parametrize(("bearing", "hour"), [(0, 12), (-30, 1), (-90, 3), (-120, 4),
                                               (180, 6), (-180, 6), (90, 9), (30, 11),
                                               (14.9, 12), (-15.1, 1), (359, 12)])
def test_clock_face_positive_bearing_is_left(bearing, hour):
    assert clock_hour(bearing) == hour


def test_sides_and_degrees():
    sides = Phraser("en", direction="sides")
    assert [sides.direction(b) for b in (0, 60, -60, 170, -179)] == [
        "ahead", "to the left", "to the right", "behind", "behind"]
    assert Phraser("es", direction="sides").direction(-90) == "a la derecha"
    assert Phraser("nb", direction="sides").direction(90) == "til venstre"
    deg = Phraser("en", direction="degrees")
    assert [deg.direction(b) for b in (0, 47, -91, 180)] == [
        "ahead", "45 degrees left", "90 degrees right", "behind"]


def test_scan_summary_and_errors(phraser):
    en = Phraser("en")
    assert en.scan_summary({"hazards": 2, "walls": 4, "doors": 2, "objects": 6}) == \
        "Scan done: 2 hazards, 4 walls, 2 doors, 6 objects"
    assert en.scan_summary({"hazards": 1, "walls": 1, "doors": 0, "windows": 1,
                            "objects": 1}) == \
        "Scan done: 1 hazard, 1 wall, 0 doors, 1 window, 1 object"
    assert en.error("no_floor") == "No floor found"
    assert en.model_summary({"floor": None}) == "No floor found"
    model = {"floor": {"kind": "floor"}, "hazards": [{}], "walls": [{}, {}], "doors": [],
             "windows": [], "objects": [{}]}
    assert phraser.model_summary(model) == phraser.scan_summary(
        {"hazards": 1, "walls": 2, "doors": 0, "objects": 1})
    assert phraser.error("no_floor") != en.error("no_floor") or phraser.language == "en"


def test_details_add_sizes_never_in_steps():
    p = Phraser("en", units="steps")
    assert p.details({"type": "step_down", "distance": 1.4, "bearing_deg": 0,
                      "height": -0.15}).endswith("15 centimetres deep")
    assert p.details({"id": "door-1", "state": "closed", "center": [1.4, 0],
                      "width": 0.9}) == "Closed door, 2 steps, 12 o'clock, 90 centimetres wide"


def test_catalogues_have_the_same_keys_and_placeholders():
    def shape(node, prefix=""):
        if isinstance(node, dict):
            return {k for key, v in node.items() for k in shape(v, f"{prefix}{key}.")}
        return {prefix + ",".join(sorted(re.findall(r"\{(\w+)\}", str(node))))}

    shapes = {lang: shape({k: v for k, v in load_catalogue(lang).items()
                           if k not in ("language", "scenes")})
              for lang in LANGUAGES}
    assert shapes["es"] == shapes["en"] == shapes["nb"]


@pytest.mark.parametrize(("metres", "cm"), [(0.0, 1), (0.012, 1), (0.149, 15), (0.2949, 29),
                                            (0.295, 30), (0.344, 30), (0.35, 40), (-0.74, 70),
                                            (1.449, 140), (2.96, 300)])
def test_one_rounding_rule_to_the_centimetre_under_30(metres, cm):
    assert centimetres(metres) == cm


def test_sizes_to_the_centimetre_under_30_then_to_10():
    en = Phraser("en")
    assert [en.size(v) for v in (0.012, 0.149, 0.7, 1.0, 1.43, 2.06, -0.2)] == [
        "1 centimetre", "15 centimetres", "70 centimetres", "1 metre",
        "1 metre 40 centimetres", "2 metres 10 centimetres", "20 centimetres"]
    assert Phraser("es").size(1.43) == "1 metro 40 centímetros"
    assert Phraser("nb").size(2.06) == "2 meter og 10 centimeter"
    # a distance of a metre or more stays in half metres; under a metre it rounds as a size
    assert en.distance(1.43) == "1 and a half metres"
    assert [en.distance(v) for v in (0.012, 0.149, 0.7)] == [en.size(v) for v in
                                                          (0.012, 0.149, 0.7)]


def test_the_issue_s_kerb_and_cable_are_said_to_the_centimetre():
    en = Phraser("en")
    kerb = {"type": "step_down", "distance": 2.5, "bearing_deg": 0, "height": -0.149}
    cable = {"type": "low_obstacle", "object_class": "cable", "distance": 1.5,
             "bearing_deg": -30, "height": 0.012}
    assert en.details(kerb) == "Step down, 2 and a half metres, 12 o'clock, 15 centimetres deep"
    assert en.details(cable) == "Cable, 1 and a half metres, 1 o'clock, 1 centimetre high"


def test_a_low_obstacle_is_said_as_what_it_is(phraser):
    low = {"type": "low_obstacle", "distance": 1.0, "bearing_deg": 0}
    generic = phraser.message("hazard.low_obstacle")
    assert phraser.hazard(low).startswith(generic + ", ")
    box = phraser.hazard({**low, "object_class": "box"})
    cable = phraser.hazard({**low, "object_class": "cable"})
    assert box.startswith(phraser.message("low_obstacle.box") + ", ")
    assert cable.startswith(phraser.message("low_obstacle.cable") + ", ")
    assert len({generic, phraser.message("low_obstacle.box"),
                phraser.message("low_obstacle.cable")}) == 3
    assert phraser.hazard({**low, "object_class": "unknown"}).startswith(generic + ", ")
    assert phraser.hazard({**low, "object_class": "piano"}).startswith(generic + ", ")
    assert phraser.label({**low, "object_class": "cable"}) == phraser.message(
        "low_obstacle.cable")
    # the class names a low obstacle only: an overhang over a table is still an overhang
    over = phraser.hazard({"type": "overhang", "object_class": "table", "distance": 1,
                           "bearing_deg": 0})
    assert over.startswith(phraser.message("hazard.overhang") + ", ")
    en = Phraser("en")
    assert en.hazard({**low, "object_class": "cable"}) == "Cable, 1 metre, 12 o'clock"
    assert en.hazard({**low, "object_class": "box"}) == "Low box, 1 metre, 12 o'clock"


def test_an_overhang_says_how_high_above_the_floor_not_head_height():
    item = {"type": "overhang", "object_class": "table", "distance": 2.0, "bearing_deg": 0,
            "height": 0.72}
    assert Phraser("en").details(item) == \
        "Overhang, 2 metres, 12 o'clock, 70 centimetres above the floor"
    assert Phraser("es").details(item) == \
        "Obstáculo saliente, 2 metros, a las 12, a 70 centímetros del suelo"
    assert Phraser("nb").details(item) == \
        "Utstikkende hinder, 2 meter, klokka 12, 70 centimeter over gulvet"
    for lang in LANGUAGES:     # no "head height" for something at any height
        text = Phraser(lang).details(item).casefold()
        assert not any(w in text for w in ("head", "cabeza", "hode"))


def test_scene_names_and_descriptions_are_translated_and_spoken():
    scenes = sorted((ROOT / "scenes").glob("*.yaml"))
    assert scenes
    for path in scenes:
        scene = yaml.safe_load(path.read_text(encoding="utf-8"))
        own_name, own_text = scene["name"], scene["description"]
        en = Phraser("en").scene_intro(path.stem, own_name, own_text)
        assert en == f"Simulated scene: {own_name}. " + " ".join(own_text.split())
        for lang in ("es", "nb"):
            p = Phraser(lang)
            intro = p.scene_intro(path.stem, own_name, own_text)
            name = p.scene_name(path.stem, own_name)
            description = p.scene_description(path.stem, own_text)
            assert name != own_name and description != own_text, (lang, path)
            assert intro.startswith(p.message("console.source.scene", name=name)), intro
            assert " ".join(description.split()) in intro
    # every translated scene is a bundled one, with a name and a description
    for lang in ("es", "nb"):
        for stem, entry in load_catalogue(lang)["scenes"].items():
            assert (ROOT / "scenes" / f"{stem}.yaml").is_file(), (lang, stem)
            assert entry["name"].strip() and entry["description"].strip()
    # a scene the catalogue does not know keeps its own words; no description, the name only
    es = Phraser("es")
    assert es.scene_intro("my_kitchen", "my kitchen", "A small kitchen.") == \
        "Escena simulada: my kitchen. A small kitchen."
    assert es.scene_intro("my_kitchen", "my kitchen") == "Escena simulada: my kitchen"


def test_bad_settings_are_config_errors():
    with pytest.raises(ConfigError, match=r"speech\.language = 'de'"):
        Phraser("de")
    with pytest.raises(ConfigError, match=r"speech\.direction"):
        Phraser("en", direction="compass")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match=r"speech\.units"):
        Phraser("en", units="feet")  # type: ignore[arg-type]


def test_phrasing_imports_no_speech_ui_or_hardware():
    code = ("import sys, app.phrasing; bad = [m for m in sys.modules if m.startswith(("
            "'app.speech', 'app.console', 'app.hardware', 'prompt_toolkit', 'subprocess'))]; "
            "print(bad); sys.exit(1 if bad else 0)")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stdout + result.stderr


@given(kind=st.sampled_from(HAZARD_TYPES), lang=st.sampled_from(LANGUAGES),
       distance=st.floats(0, 60, allow_nan=False),
       bearing=st.floats(-180, 180, allow_nan=False))
def test_any_hazard_phrase_is_speakable(kind, lang, distance, bearing):
    p = PHRASERS[lang]
    text = p.hazard({"type": kind, "distance": distance, "bearing_deg": bearing})
    assert text.startswith(p.message(f"hazard.{kind}") + ", ")
    assert not BARE_UNIT.search(text)
    assert not re.search(r"\d\.\d", text)  # no decimals: espeak reads "1.5" as "one point five"


PHRASERS = {lang: Phraser(lang) for lang in LANGUAGES}
