"""The one vocabulary of the scene model agrees with the schema, the catalogues and its users."""

from __future__ import annotations

import json
import re
from dataclasses import fields, replace
from typing import get_args

import pytest
import yaml

from app import vocabulary as v
from app.config import ROOT
from app.console import browse
from app.phrasing import LANGUAGES
from app.sim.scene import OBJECT_SIZES
from app.understanding.hazards import severity
from app.understanding.objects import Shape, classify

SCHEMA = json.loads((ROOT / "docs" / "contracts" / "scene-model.schema.json")
                    .read_text(encoding="utf-8"))
PROPS = SCHEMA["properties"]


def _item_props(field: str) -> dict:
    return PROPS[field]["items"]["properties"]


def _listed(spec: dict) -> tuple[list[str], bool]:
    """The values an enum lists, and whether further snake_case strings are allowed."""
    if "enum" in spec:
        return spec["enum"], False
    enums = [s["enum"] for s in spec["anyOf"] if "enum" in s]
    free = [s for s in spec["anyOf"] if s.get("type") == "string"]
    return enums[0], bool(free)


def test_hazard_kinds_are_the_schemas() -> None:
    listed, free = _listed(_item_props("hazards")["type"])
    assert list(v.HAZARD_TYPES[:len(listed)]) == listed
    extra = v.HAZARD_TYPES[len(listed):]
    assert not extra or free, f"{extra}: the schema allows no further hazard types"
    pattern = re.compile(next(s["pattern"] for s in _item_props("hazards")["type"]["anyOf"]
                              if "pattern" in s))
    assert all(pattern.fullmatch(t) for t in v.HAZARD_TYPES)
    assert get_args(v.HazardType) == v.HAZARD_TYPES


def test_other_enums_are_the_schemas() -> None:
    assert list(v.SEVERITIES) == _item_props("hazards")["severity"]["enum"]
    assert get_args(v.Severity) == v.SEVERITIES
    assert list(v.DOOR_STATES) == _item_props("doors")["state"]["enum"]
    assert get_args(v.DoorState) == v.DOOR_STATES
    assert list(v.PLANE_ROLES) == _item_props("planes")["role"]["enum"]
    floor = PROPS["floor"]["oneOf"][1]["properties"]["kind"]
    assert list(v.FLOOR_KINDS) == _listed(floor)[0]


def test_every_object_class_can_be_simulated() -> None:
    # the schema takes any class; the detector gives these, and each one (but unknown) is a
    # class of the simulator's scenes, so evaluate can score it
    assert PROPS["objects"]["items"]["properties"]["class"] == {"type": "string"}
    assert get_args(v.ObjectClass) == v.OBJECT_CLASSES
    assert set(v.OBJECT_CLASSES) - {"unknown"} <= set(OBJECT_SIZES)


def test_the_contract_texts_classes_are_all_given() -> None:
    text = (ROOT / "docs" / "contracts" / "scene-model.md").read_text(encoding="utf-8")
    listed = re.search(r"\(at least ([a-z, ]+)\)", text)
    assert listed is not None
    assert {c.strip() for c in listed.group(1).split(",")} <= set(v.OBJECT_CLASSES)


@pytest.mark.parametrize("language", LANGUAGES)
def test_every_word_has_a_phrase_in_every_catalogue(language: str) -> None:
    cat = yaml.safe_load((ROOT / "app" / "messages" / f"{language}.yaml")
                         .read_text(encoding="utf-8"))
    for kind in v.HAZARD_KINDS.values():
        group, key = kind.phrase_key.split(".")
        assert isinstance(cat[group].get(key), str), f"{language}: no {kind.phrase_key}"
    assert set(cat["object"]) >= set(v.OBJECT_CLASSES)
    # a low obstacle is said as what it is: a cable, or a low object of any class
    assert set(cat["low_obstacle"]) >= {"cable", *v.OBJECT_CLASSES} - {"unknown"}
    assert set(cat["door"]) >= set(v.DOOR_STATES)


def test_the_table_is_consistent() -> None:
    for t, k in v.HAZARD_KINDS.items():
        assert k.type == t
        assert 1 <= k.danger <= 3
        assert k.level in v.HAZARD_LEVELS
        assert k.drop == (k.family == "down"), t
    assert set(v.FAMILY.values()) == set(get_args(v.Family))
    # every hazard is browsed by exactly one number key
    browsed = [t for n in v.HAZARD_LEVELS for t in v.hazard_types_at(n)]
    assert sorted(browsed) == sorted(v.HAZARD_TYPES)
    assert v.SEVERITY_RANK == {"urgent": 0, "warning": 1, "info": 2}


def test_browsing_levels_derive_from_the_table() -> None:
    assert browse.LEVELS[1] == ("hazard", ("stairs_up", "stairs_down", "drop_off"))
    assert browse.LEVELS[2] == ("hazard", ("step_up", "step_down", "ramp_up", "ramp_down"))
    assert browse.LEVELS[3] == ("hazard", ("low_obstacle", "overhang"))
    model = {"hazards": [{"type": t, "distance": 1.0 + k, "bearing_deg": 0.0}
                         for k, t in enumerate(v.HAZARD_TYPES)]}
    for t, kind in v.HAZARD_KINDS.items():
        assert t in [h["type"] for h in browse.level_items(model, kind.level)]


@pytest.mark.parametrize("bearing, ahead", [(0.0, True), (45.0, True), (-45.0, True),
                                            (45.5, False), (-60.0, False), (180.0, False),
                                            (405.0, True), (-315.0, True)])
def test_one_ahead_for_severity_browsing_and_the_quadrants(bearing: float, ahead: bool) -> None:
    assert v.is_ahead(bearing) is ahead
    assert (browse.quadrant(bearing) == "ahead") is ahead
    # a drop 1 metre away is urgent only ahead
    b = (bearing + 180.0) % 360.0 - 180.0
    assert (severity("step_down", 1.0, b) == "urgent") is ahead


def test_urgent_is_a_drop_ahead_within_the_urgent_distance() -> None:
    near, far = v.URGENT_WITHIN_M, v.URGENT_WITHIN_M + 0.01
    for t, kind in v.HAZARD_KINDS.items():
        assert (severity(t, near, 0.0) == "urgent") is kind.drop, t
        assert severity(t, far, 0.0) != "urgent", t


def test_the_classifier_gives_only_vocabulary_classes() -> None:
    fill = {"float": 0.5, "int": 1, "bool": False}
    base = Shape(**{f.name: fill[str(f.type).split()[0]] for f in fields(Shape)
                    if str(f.type).split()[0] in fill})
    seen = set()
    for L in (0.1, 0.3, 0.5, 0.8, 1.5, 2.2):
        for W in (0.05, 0.3, 0.6):
            for H in (0.2, 0.4, 0.7, 0.9, 1.2, 1.7, 2.1):
                for hollow in (False, True):
                    shape = replace(base, length=L, width=W, height=H, hollow=hollow,
                                    mid_width=W)
                    cls, conf = classify(shape)
                    assert cls in v.OBJECT_CLASSES
                    assert 0.0 <= conf <= 1.0
                    seen.add(cls)
    assert len(seen) >= 8
