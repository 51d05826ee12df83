"""A CI-sized sample of the validation set must not fall below the figures recorded for it.

Seeds from 1,000,000 up are the validation set: measured, never tuned on. This test runs a
small sample of it (``SAMPLE``: scenes per sensor profile, from seed 1,000,000) through
``guidedog evaluate`` and compares with ``baseline.json``, recorded honestly from the engine
as it was: every recall and precision may not drop more than ``MARGIN`` (or one item of the
recorded count, whichever is more: the samples are small) below its recorded rate, and false
urgent warnings and missed drops may not be more than recorded. When a change
makes the engine better, record the new figures (and say so in the commit):

    .venv/bin/python -m tests.evaluate.test_validation

The recorded file also names the exact commands, so the figures can be reproduced.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pytest

from app.sim.generate import VALIDATION_SEED

BASELINE = Path(__file__).with_name("baseline.json")
SAMPLE = {"utm30lx": 24, "depth-camera": 6, "lidar16": 6, "lidar64": 6, "utm30lx-real": 6}
MARGIN = 0.05            # a rate may fall this much below the recorded one (small samples)
MIN_N = 5                # rates over fewer items are too noisy to hold to a margin


def command(profile: str, count: int) -> list[str]:
    """The evaluate command line of one profile's sample."""
    return ["evaluate", "--generated", str(count), "--seed", str(VALIDATION_SEED),
            "--profile", profile, "--json", "--quiet"]


def figures(summary: dict[str, Any]) -> dict[str, Any]:
    """The figures held to the baseline, from one profile's evaluate summary."""
    kinds = {r["kind"].strip(): {"recall": [r["recall"]["k"], r["recall"]["n"]],
                                 "precision": [r["precision"]["k"], r["precision"]["n"]]}
             for r in summary["kinds"]}
    return {"scenes": summary["scenes"], "failed": len(summary["failed"]), "kinds": kinds,
            **{k: summary[k]["total"] for k in ("false_urgent", "missed_drops", "false_hazards",
                                                 "duplicate_walls", "duplicate_objects")}}


def measure(profile: str, count: int) -> dict[str, Any]:
    """Run one profile's sample through the command line and return its figures."""
    import contextlib
    import io

    from app.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(command(profile, count))
    assert status in (0, 1), f"evaluate exited {status}"
    return figures(json.loads(out.getvalue())["profiles"][profile]["summary"])


def _worse(name: str, now: dict[str, Any], then: dict[str, Any]) -> list[str]:
    bad = []
    if now["scenes"] != then["scenes"] or now["failed"] > then["failed"]:
        bad.append(f"{name}: {now['scenes']} scenes scored, {now['failed']} failed; recorded "
                   f"{then['scenes']} and {then['failed']}")
    for kind, rec in then["kinds"].items():
        cur = now["kinds"].get(kind)
        if cur is None:
            bad.append(f"{name}: {kind} is no longer measured")
            continue
        if "(of" not in kind and cur["recall"][1] != rec["recall"][1]:   # true items only
            bad.append(f"{name}: {kind}: {cur['recall'][1]} true items, recorded "
                       f"{rec['recall'][1]}: the generator or the truth changed; record again")
        for what in ("recall", "precision"):
            (k, n), (k0, n0) = cur[what], rec[what]
            if n0 >= MIN_N and n and k / n < k0 / n0 - max(MARGIN, 1.0 / n0) - 1e-9:
                bad.append(f"{name}: {kind} {what} {k} of {n} ({100 * k / n:.0f} percent), "
                           f"recorded {k0} of {n0} ({100 * k0 / n0:.0f} percent)")
            if n0 >= MIN_N and not n and what == "precision":
                bad.append(f"{name}: {kind}: nothing detected any more, recorded {k0} of {n0}")
    for key in ("false_urgent", "missed_drops"):
        if now[key] > then[key]:
            bad.append(f"{name}: {key.replace('_', ' ')} {now[key]}, recorded {then[key]}")
    return bad


@pytest.mark.slow
@pytest.mark.parametrize("profile", list(SAMPLE))
def test_validation_sample_is_not_worse_than_recorded(profile):
    recorded = json.loads(BASELINE.read_text(encoding="utf-8"))["profiles"][profile]
    assert recorded["command"] == "guidedog " + " ".join(command(profile, SAMPLE[profile]))
    now = measure(profile, SAMPLE[profile])
    bad = _worse(profile, now, recorded["figures"])
    assert not bad, "worse than tests/evaluate/baseline.json:\n" + "\n".join(bad)


def test_a_drop_in_recall_or_one_more_false_urgent_warning_fails():
    """The comparison itself, on made-up figures: it can fail."""
    then = {"scenes": 4, "failed": 0, "false_urgent": 1, "missed_drops": 0,
            "kinds": {"doors": {"recall": [8, 10], "precision": [8, 9]}}}
    same = json.loads(json.dumps(then))
    assert _worse("p", same, then) == []
    worse = json.loads(json.dumps(then))
    worse["kinds"]["doors"]["recall"] = [6, 10]          # two items fewer of ten
    worse["false_urgent"] = 2
    bad = _worse("p", worse, then)
    assert len(bad) == 2 and "doors recall 6 of 10" in bad[0] and "false urgent 2" in bad[1]
    one = json.loads(json.dumps(then))
    one["kinds"]["doors"]["recall"] = [7, 10]               # one item fewer: within the margin
    assert _worse("p", one, then) == []
    slight = json.loads(json.dumps(then))
    slight["kinds"]["doors"]["precision"] = [16, 19]       # 84 against 89 percent: in margin
    assert _worse("p", slight, then) == []


def record() -> None:
    """Measure every profile's sample and write ``baseline.json``."""
    import subprocess

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, check=False).stdout.strip() or "unknown"
    out: dict[str, Any] = {
        "about": "figures of guidedog evaluate on a CI-sized sample of the validation set "
                 "(seeds from 1000000, never tuned on); tests/evaluate/test_validation.py "
                 "fails when a rate falls more than its margin below these, or false urgent "
                 "warnings or missed drops rise; record with: .venv/bin/python -m "
                 "tests.evaluate.test_validation",
        "recorded_at_commit": commit, "margin": MARGIN, "profiles": {}}
    for profile, count in SAMPLE.items():
        print(f"Recording {profile}, {count} scenes", file=sys.stderr)
        out["profiles"][profile] = {"command": "guidedog " + " ".join(command(profile, count)),
                                    "figures": measure(profile, count)}
    BASELINE.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    print(f"Wrote {BASELINE}", file=sys.stderr)


if __name__ == "__main__":
    record()
