"""Pictures of a trial: ``trial --maps DIR`` (one floor map a scan) and ``trial --summary
--plot FILE.png`` (a study's task times and collisions per participant)."""

from __future__ import annotations

import json
from pathlib import Path

from PIL import Image

from app.cli import main
from app.config import ROOT
from app.trial.logs import read_sessions
from app.trial.plot import study_figure
from app.trial.summary import summarise

SCENE = str(ROOT / "scenes" / "seminar_room.yaml")


def test_maps_draws_one_picture_a_scan(tmp_path, capsys):
    script = tmp_path / "t.yaml"
    script.write_text(f"name: probe\nscene: {SCENE}\nspeech: text\nsteps:\n"
                      "  - wait: {event: scan_done, timeout: 60}\n"
                      "  - task: {name: reach the door, done_when: {near: door-1}}\n"
                      "  - walk: {turn: 90}\n", encoding="utf-8")
    maps, log = tmp_path / "maps", tmp_path / "m.jsonl"
    main(["trial", str(script), "--log", str(log), "--maps", str(maps), "--quiet"])
    out = capsys.readouterr().out
    scans = sum(1 for line in log.read_text().splitlines()
                if json.loads(line)["type"] == "scan_done")
    assert scans >= 2
    pictures = sorted(p.name for p in maps.iterdir())
    assert pictures == [f"scan-{k:02d}.png" for k in range(1, scans + 1)]
    assert all(Image.open(maps / p).format == "PNG" for p in pictures)
    assert f"Maps: {scans} of {scans} scans drawn in {maps}" in out


def test_maps_needs_a_folder_and_a_script(tmp_path, capsys):
    afile = tmp_path / "file.png"
    afile.write_text("x")
    script = ROOT / "trials" / "find_open_door.yaml"
    for args, words in (([str(script), "--maps", str(afile)], "not a folder"),
                        ([str(script), "--maps", str(tmp_path / "no" / "maps")],
                         "does not exist"),
                        (["--summary", str(afile), "--maps", str(tmp_path)], "goes with SCRIPT"),
                        ([str(script), "--plot", str(tmp_path / "p.png")],
                         "--plot goes with --summary")):
        assert main(["trial", *args, "--log", str(tmp_path / "x.jsonl")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0], err
    assert not (tmp_path / "x.jsonl").exists()


def ev(t: float, type: str, session: str, **fields) -> str:
    return json.dumps({"t": t, "wall": "2025-01-01T00:00:00+00:00", "type": type,
                       "session": session, **fields})


def study(tmp_path: Path) -> list[Path]:
    logs = []
    for who, took, ok, bumps in (("P01", 12.5, True, 1), ("P02", 30.0, False, 3)):
        lines = [ev(0, "session_start", who, participant=who, trial="walk"),
                 ev(1, "task_start", who, name="reach the door")]
        lines += [ev(2 + k, "collision", who, kind="bump", hit="chair") for k in range(bumps)]
        lines += [ev(9, "task_done", who, name="reach the door", duration_s=took, keys=4,
                     success=ok),
                  ev(10, "session_end", who, reason="script done")]
        path = tmp_path / f"{who}.jsonl"
        path.write_text("\n".join(lines) + "\n")
        logs.append(path)
    return logs


def test_the_study_plot_shows_times_and_collisions_per_participant(tmp_path, capsys):
    logs = study(tmp_path)
    plot, csv = tmp_path / "study.png", tmp_path / "study.csv"
    assert main(["trial", "--summary", *map(str, logs), "--plot", str(plot),
                 "--csv", str(csv)]) == 0
    assert Image.open(plot).format == "PNG" and csv.exists()
    capsys.readouterr()
    rows = summarise([s for p in logs for s in read_sessions(p, lambda n: None)])
    fig = study_figure(rows)
    left, right = fig.axes
    words = {t.get_text() for ax in fig.axes for t in ax.texts}
    assert {"12.5", "30.0\nnot done", "1 collision\n0 falls", "3 collisions\n0 falls"} <= words
    assert [t.get_text() for t in left.get_xticklabels()] == ["P01", "P02"]
    assert "seconds" in left.get_ylabel() and "reach the door" in {
        t.get_text() for t in left.get_legend().get_texts()}
    assert [round(p.get_height(), 3) for p in right.patches[:2]] == [1, 3]


def test_a_plot_that_is_not_png_is_refused_before_anything_is_written(tmp_path, capsys):
    logs = study(tmp_path)
    csv = tmp_path / "s.csv"
    assert main(["trial", "--summary", str(logs[0]), "--plot", str(tmp_path / "s.jpg"),
                 "--csv", str(csv)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plot" in err[0] and ".png" in err[0]
    assert not csv.exists()
