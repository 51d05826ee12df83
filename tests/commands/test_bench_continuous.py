"""``guidedog bench``: the continuous-mode section (figures only, never judged by time)."""

from __future__ import annotations

import json

from app.cli import main


def test_bench_walks_in_continuous_mode_and_reports_the_update_rate(tmp_path, capsys) -> None:
    out = tmp_path / "bench.json"
    rc = main(["bench", "--points", "1000", "--runs", "1", "--no-speech", "--stream-runs", "0",
               "--walk-steps", "2", "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 0
    c = json.loads(out.read_text())["continuous"]
    assert c["steps"] == 2 and c["source"].endswith("corridor_doors.yaml")
    assert c["fused_scans"] >= 0 and c["walk_s"] > 0
    assert c["scan_median_ms"] > 0 and c["step_answer_median_ms"] > 0
    assert c["scan_step_median_ms"] > 0
    assert "process_ms_per_update" in c
    assert "fused scans a second (target at least 1;" in printed


def test_bench_refuses_walk_steps_out_of_range(tmp_path, capsys) -> None:
    rc = main(["bench", "--points", "1000", "--runs", "1", "--no-speech", "--walk-steps", "-1",
               "--out", str(tmp_path / "b.json")])
    err = capsys.readouterr().err
    assert rc == 2 and "--walk-steps" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "b.json").exists()
