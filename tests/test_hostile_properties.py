"""Properties (issue 17): random YAML documents, read as a scene, a configuration or a trial
script, and random command lines never produce a traceback or a hang: each is accepted or
refused with one line (exit 2).

The examples are bounded (a few seconds in all) and every example runs under an alarm, so a
hang fails the test instead of stalling the suite.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.cli import main
from app.config import load_config
from app.errors import GuidedogError, InputError
from tests.conftest import ROOT

EXAMPLES = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


@contextlib.contextmanager
def _within(seconds: int) -> Iterator[None]:
    """Fail (not hang) when the block takes longer than ``seconds``."""
    def hang(signum: int, frame: object) -> None:
        raise AssertionError(f"took more than {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, hang)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _keys(data: object) -> set[str]:
    """Every mapping key in a document, nested ones too."""
    if isinstance(data, dict):
        return set(map(str, data)) | {k for v in data.values() for k in _keys(v)}
    if isinstance(data, list):
        return {k for v in data for k in _keys(v)}
    return set()


KEYS = sorted(_keys(yaml.safe_load((ROOT / "scenes" / "office.yaml").read_text()))
              | _keys(yaml.safe_load((ROOT / "trials" / "walk_to_door.yaml").read_text()))
              | _keys(yaml.safe_load((ROOT / "config" / "default.yaml").read_text())))

SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1e300, -1e300, 0.0]),
    st.text(max_size=30), st.sampled_from(KEYS))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=5), st.dictionaries(st.sampled_from(KEYS), inner, max_size=5)),
    max_leaves=25)
DOCUMENTS = st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=8)


def _dump(doc: object) -> str:
    return yaml.safe_dump(doc, allow_unicode=True)


def _refused_in_one_line(exc: GuidedogError) -> None:
    assert isinstance(exc, InputError), f"{type(exc).__name__}: {exc}"
    text = str(exc)
    assert "\n" not in text and len(text) < 1000


@pytest.fixture(scope="module")
def config():
    return load_config()


@EXAMPLES
@given(doc=DOCUMENTS)
def test_random_scenes_are_read_or_refused_in_one_line(tmp_path_factory, doc) -> None:
    from app.sim.scene import load_scene

    f = tmp_path_factory.mktemp("scene") / "s.yaml"
    f.write_text(_dump(doc))
    with _within(5):
        try:
            scene = load_scene(f)
        except GuidedogError as exc:
            _refused_in_one_line(exc)
        else:
            numbers = [x for p in (scene.room.outline if scene.room else ()) for x in p]
            assert all(math.isfinite(x) for x in numbers)


@EXAMPLES
@given(doc=DOCUMENTS)
def test_random_configurations_are_read_or_refused_in_one_line(tmp_path_factory,
                                                                doc) -> None:
    f = tmp_path_factory.mktemp("config") / "c.yaml"
    f.write_text(_dump(doc))
    with _within(5):
        try:
            load_config(f)
        except GuidedogError as exc:
            _refused_in_one_line(exc)


@EXAMPLES
@given(doc=DOCUMENTS, steps=st.lists(st.dictionaries(
    st.sampled_from(["key", "keys", "wait", "expect", "walk", "task", "pause", "answer"]),
    VALUES, min_size=1, max_size=1), max_size=4))
def test_random_trial_scripts_are_read_or_refused_in_one_line(tmp_path_factory, config, doc,
                                                              steps) -> None:
    from app.trial.script import load_script

    doc = dict(doc, scene=str(ROOT / "scenes" / "office.yaml"), steps=steps) \
        if steps else doc
    f = tmp_path_factory.mktemp("trial") / "t.yaml"
    f.write_text(_dump(doc))
    with _within(5):
        try:
            load_script(f, config)
        except GuidedogError as exc:
            _refused_in_one_line(exc)


@pytest.fixture(scope="module")
def hostile(tmp_path_factory) -> dict[str, str]:
    """Inputs that must be refused: a FIFO, a folder, a device, a missing file, bad YAML."""
    d = tmp_path_factory.mktemp("hostile")
    fifo = d / "fifo.yaml"
    os.mkfifo(fifo)
    (d / "bad.yaml").write_text("a: [b")
    (d / "bomb.yaml").write_text("a: &a [1,1,1,1,1,1,1,1,1,1]\n" + "".join(
        f"{c}: &{c} [" + ",".join([f"*{p}"] * 10) + "]\n"
        for p, c in zip("abcdefg", "bcdefgh", strict=True)))
    (d / "cloud.ply").write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 9999\n"
                                  b"property float x\nproperty float y\nproperty float z\n"
                                  b"end_header\n")
    return {"fifo": str(fifo), "folder": str(d), "device": "/dev/zero", "full": "/dev/full",
            "missing": str(d / "missing.yaml"), "bad": str(d / "bad.yaml"),
            "bomb": str(d / "bomb.yaml"), "cloud": str(d / "cloud.ply"),
            "nested": str(d / "no" / "such" / "out.json")}


FLAG_VALUES = ["nan", "inf", "-inf", "-1", "0", "1e300", "x", "", "../../x", "a,b,c",
               "0,0,0", "99999999999999999999"]
FILE_FLAGS = ["--out", "--map", "--labels", "--config", "--log", "--csv"]
NUMBER_FLAGS = ["--seed", "--gravity", "--forward", "--voice", "--speech", "--participant"]


@EXAMPLES
@given(command=st.sampled_from(["analyze", "simulate", "evaluate", "trial"]),
       source=st.sampled_from(["fifo", "folder", "device", "missing", "bad", "bomb", "cloud"]),
       flags=st.lists(st.tuples(st.sampled_from(FILE_FLAGS + NUMBER_FLAGS),
                                st.sampled_from(FLAG_VALUES + ["fifo", "folder", "device",
                                                               "full", "missing", "nested"])),
                      max_size=4),
       summary=st.booleans())
def test_random_command_lines_never_trace_back_or_hang(hostile, capsys, command, source, flags,
                                                       summary) -> None:
    argv = [command]
    if command == "trial" and summary:
        argv += ["--summary", hostile[source]]
    else:
        argv.append(hostile[source])
    for flag, value in flags:
        argv += [flag, hostile.get(value, value)]
    with _within(5):
        rc = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    lines = [x for x in err.splitlines() if x.startswith("guidedog:")]
    assert rc == 2 and len(lines) == 1, (argv, rc, err)
    for name in ("fifo", "device", "full"):
        p = Path(hostile[name])
        assert p.exists() and not p.is_file()          # never replaced by an output
