"""``guidedog evaluate`` on generated sets, folders and several profiles."""

from __future__ import annotations

import json

from app.cli import main


def test_generated_set_with_two_profiles_as_json(capsys):
    assert main(["evaluate", "--generated", "2", "--seed", "5", "--profile",
                 "utm30lx,depth-camera", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["profiles"]) == {"utm30lx", "depth-camera"}
    assert [s["profile"] for s in out["scenes"]] == ["utm30lx"] * 2 + ["depth-camera"] * 2
    assert [s["path"] for s in out["scenes"][:2]] == ["generated/generated-0000005.yaml",
                                                      "generated/generated-0000006.yaml"]
    s = out["profiles"]["depth-camera"]["summary"]
    assert s["scenes"] == 2 and s["failed"] == []
    kinds = {r["kind"].strip() for r in s["kinds"]}
    assert {"walls", "doors", "windows", "hazards", "objects"} <= kinds
    for r in s["kinds"]:
        if r["recall"]["n"]:
            lo, hi = r["recall"]["ci95"]
            assert lo <= r["recall"]["rate"] <= hi
    assert {"total", "per_scene", "scenes_with"} <= set(s["false_urgent"])


def test_a_folder_of_generated_files_in_words(tmp_path, capsys):
    assert main(["generate", "--seed", "3", "--count", "1", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert "Scene: generated 3" in out and "By kind, profile utm30lx, 1 scenes:" in out
    assert "false urgent warnings:" in out and "percent interval" in out


def test_bad_evaluate_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["evaluate"]) == 2
    assert "nothing to evaluate" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path)]) == 2
    assert "no scene files" in capsys.readouterr().err
    assert main(["evaluate", "--generated", "1", "--profile", "radar"]) == 2
    err = capsys.readouterr().err
    assert "--profile radar" in err and "Traceback" not in err and err.count("\n") == 1
