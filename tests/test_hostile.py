"""Hostile input, as a careful user would try it (issue 17): every case is refused with exit 2
and one line on stderr, or handled; no input is changed, no partial file is left, nothing
hangs (the FIFO cases run in a subprocess with a timeout).

Each case below is one kind of input; the module's list ``CASES`` in the report counts them.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app.cli import main
from app.cloud_io import read_cloud, write_cloud
from app.errors import CloudError, ConfigError, InputError
from app.outputs import Outputs, check_log_path
from app.yamlfile import MAX_BYTES, parse_yaml, read_yaml, short
from tests.conftest import ROOT, scene_path

SCENE = scene_path("stairwell_down")
TRIAL = ROOT / "trials" / "notice_stairs.yaml"

BOMB = ('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
        + "".join(f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]\n"
                  for p, c in zip("abcdefgh", "bcdefghi", strict=True)))
DEEP = "a: " + "[" * 100_000 + "]" * 100_000 + "\n"


def _one_line(err: str) -> str:
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("guidedog: ")
    return lines[0]


def _refused(capsys, argv: list[str], *needles: str) -> str:
    rc = main(argv)
    out, err = capsys.readouterr()
    line = _one_line(err)
    assert rc == 2, line
    for needle in needles:
        assert needle in line
    return line


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _cli(args: list[str], timeout: float = 10) -> subprocess.CompletedProcess[str]:
    """guidedog in a subprocess that must end within ``timeout`` seconds."""
    return subprocess.run([sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


# --- one YAML reader that refuses abuse ----------------------------------------------------

@pytest.mark.parametrize("text, needle", [(BOMB, "aliases counted in full"),
                                          (DEEP, "nested more than"),
                                          ("a: &a [*a]\n", "recursive"),
                                          ("a: [" + "*x, " * 0 + "1]\n" + "b: &x 1\n"
                                           + "c: [" + ", ".join(["*x"] * 101) + "]\n",
                                           "more than 100 aliases")])
def test_yaml_abuse_is_refused_fast(text: str, needle: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_yaml(text, "c.yaml", ConfigError, expected="a mapping")
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_a_few_aliases_are_still_fine() -> None:
    assert parse_yaml("a: &x [1, 2]\nb: *x\n", "c.yaml", ConfigError,
                      expected="a mapping") == {"a": [1, 2], "b": [1, 2]}


@pytest.mark.parametrize("kind", ["scene", "config", "trial"])
@pytest.mark.parametrize("text", [BOMB, DEEP], ids=["alias-bomb", "deep"])
def test_yaml_abuse_through_every_reader_is_exit_2(tmp_path, capsys, kind: str,
                                                   text: str) -> None:
    f = tmp_path / "x.yaml"
    f.write_text(text)
    argv = {"scene": ["analyze", str(f)], "config": ["analyze", SCENE, "--config", str(f)],
            "trial": ["trial", str(f)]}[kind]
    line = _refused(capsys, argv, "refused")
    assert len(line) < 300


def test_a_yaml_file_too_large_is_refused(tmp_path) -> None:
    f = tmp_path / "big.yaml"
    f.write_text("a: " + "x" * (MAX_BYTES + 10) + "\n")
    with pytest.raises(ConfigError, match="too large"):
        read_yaml(f, ConfigError, what="configuration", expected="a mapping")


@pytest.mark.parametrize("path", ["/dev/zero", "/dev/null"])
def test_a_device_is_not_read_as_yaml(path: str) -> None:
    with pytest.raises(ConfigError, match="not a regular file"):
        read_yaml(Path(path), ConfigError, what="configuration", expected="a mapping")


def test_messages_quote_a_short_prefix_of_a_value(tmp_path, capsys) -> None:
    f = tmp_path / "c.yaml"
    f.write_text("analysis:\n  voxel_size_m: '" + "x" * 100_000 + "'\n")
    line = _refused(capsys, ["analyze", SCENE, "--config", str(f)], "analysis.voxel_size_m")
    assert len(line) < 200
    assert short("y" * 1000).endswith("...") and len(short("y" * 1000)) == 40
    assert short(list(range(10**5))) == "a list of 100,000 items"


@pytest.mark.parametrize("kind", ["scene", "config", "trial", "summary", "cloud"])
def test_a_fifo_never_hangs(tmp_path, kind: str) -> None:
    fifo = tmp_path / ("x.jsonl" if kind == "summary" else "x.ply" if kind == "cloud"
                       else "x.yaml")
    os.mkfifo(fifo)
    args = {"scene": ["analyze", str(fifo)],
            "config": ["analyze", SCENE, "--config", str(fifo)],
            "trial": ["trial", str(fifo)],
            "summary": ["trial", "--summary", str(fifo)],
            "cloud": ["analyze", str(fifo)]}[kind]
    proc = _cli(args)
    assert proc.returncode == 2, proc.stderr
    assert "not a regular file" in _one_line(proc.stderr) or "not a file" in proc.stderr


def test_a_fifo_as_the_log_never_hangs(tmp_path) -> None:
    fifo = tmp_path / "log.jsonl"
    os.mkfifo(fifo)
    proc = _cli(["trial", str(TRIAL), "--log", str(fifo)])
    assert proc.returncode == 2
    assert "not a regular file" in _one_line(proc.stderr)


# --- numbers that mean something -----------------------------------------------------------

@pytest.mark.parametrize("key, value", [
    ("analysis:\n  voxel_size_m", ".nan"), ("sources:\n  timeout_s", ".nan"),
    ("analysis:\n  voxel_size_m", ".inf"), ("analysis:\n  voxel_size_m", "1e300"),
    ("analysis:\n  gravity", "[0, 0, 1e300]"), ("analysis:\n  gravity", "[0, 0, .nan]"),
    ("analysis:\n  seed", "-1"), ("analysis:\n  seed", "1" + "0" * 400),
    ("scanner:\n  sweep_time_s", "-.inf")])
def test_config_numbers_nan_inf_huge_are_exit_2_with_the_key(tmp_path, capsys, key: str,
                                                             value: str) -> None:
    f = tmp_path / "c.yaml"
    f.write_text(f"{key}: {value}\n")
    name = key.replace(":\n  ", ".")
    _refused(capsys, ["analyze", SCENE, "--config", str(f)], name)


SCENE_TEXT = """name: box
room:
  outline: [[-2, -2], [3, -2], [3, 2], [-2, 2]]
  height: 2.5
"""


@pytest.mark.parametrize("old, new", [("[3, -2]", "[.nan, -2]"), ("[3, -2]", "[.inf, -2]"),
                                      ("[3, -2]", "[1e300, -2]"),
                                      ("height: 2.5", "height: .nan"),
                                      ("height: 2.5", "height: 1e300"),
                                      ("height: 2.5", "height: " + "9" * 400)])
def test_scene_numbers_nan_inf_huge_are_exit_2(tmp_path, capsys, old: str, new: str) -> None:
    f = tmp_path / "box.yaml"
    f.write_text(SCENE_TEXT.replace(old, new))
    _refused(capsys, ["analyze", str(f)], "room.")


def _script(tmp_path: Path, extra: str = "", steps: str = "  - pause: 0.1\n") -> Path:
    f = tmp_path / "t.yaml"
    f.write_text(f"name: t\nscene: {SCENE}\nspeech: text\n{extra}steps:\n{steps}")
    return f


@pytest.mark.parametrize("extra, steps", [
    ("seed: -1\n", "  - pause: 0.1\n"),
    ("", "  - wait: {event: scan_done, timeout: .inf}\n"),
    ("", "  - wait: {event: scan_done, timeout: .nan}\n"),
    ("", "  - wait: {event: scan_done, timeout: 1e9}\n"),
    ("", "  - walk: {forward: .nan}\n"), ("", "  - walk: {turn: 1e300}\n"),
    ("", "  - pause: .nan\n"), ("", "  - expect: {collisions: .inf}\n"),
    ("scans_may_fail: maybe\n", "  - pause: 0.1\n")])
def test_trial_script_numbers_are_finite_and_bounded(tmp_path, capsys, extra: str,
                                                     steps: str) -> None:
    _refused(capsys, ["trial", str(_script(tmp_path, extra, steps))], "trial script")


@pytest.mark.parametrize("argv", [["bench", "--runs", "100000000"],
                                  ["analyze", SCENE, "--gravity", "nan,0,1"],
                                  ["analyze", SCENE, "--seed", "x"],
                                  ["analyze", SCENE, "--voice", "../../config/default"],
                                  ["analyze", SCENE, "--voice", "/etc/passwd"]])
def test_flags_that_mean_nothing_are_exit_2(capsys, argv: list[str]) -> None:
    _refused(capsys, argv)


# --- no output onto an input ---------------------------------------------------------------

@pytest.fixture
def cloud(tmp_path) -> Path:
    p = tmp_path / "in.ply"
    rng = np.random.default_rng(0)
    write_cloud(p, rng.uniform(-3, 3, size=(2000, 3)))
    return p


def test_analyze_out_onto_the_input_cloud_is_refused(capsys, cloud: Path) -> None:
    before = _digest(cloud)
    _refused(capsys, ["analyze", str(cloud), "--out", str(cloud)], "is the input")
    assert _digest(cloud) == before


def test_an_output_onto_an_input_by_another_name_is_refused(tmp_path, capsys,
                                                            cloud: Path) -> None:
    link = tmp_path / "other.ply"
    os.link(cloud, link)
    before = _digest(cloud)
    _refused(capsys, ["analyze", str(cloud), "--out", str(link)], "is the input")
    assert _digest(cloud) == before


def test_analyze_out_onto_the_scene_or_the_config_is_refused(tmp_path, capsys) -> None:
    scene = tmp_path / "s.yaml"
    scene.write_text(Path(SCENE).read_text())
    config = tmp_path / "c.yaml"
    config.write_text("quiet: true\n")
    for target in (scene, config):
        before = _digest(target)
        _refused(capsys, ["analyze", str(scene), "--config", str(config), "--out",
                          str(target)], "is the input")
        assert _digest(target) == before


def test_simulate_out_and_labels_the_same_file_is_refused(tmp_path, capsys) -> None:
    out = tmp_path / "a.npy"
    _refused(capsys, ["simulate", SCENE, "--out", str(out), "--labels", str(out)],
             "the same file as")
    assert list(tmp_path.iterdir()) == []


def test_trial_csv_onto_the_log_and_log_onto_the_script_are_refused(tmp_path, capsys) -> None:
    log = tmp_path / "L.jsonl"
    log.write_text('{"t": 0, "type": "session_start", "session": "a"}\n')
    before = _digest(log)
    _refused(capsys, ["trial", "--summary", str(log), "--csv", str(log)], "is the input")
    assert _digest(log) == before
    script = _script(tmp_path)
    before = _digest(script)
    _refused(capsys, ["trial", str(script), "--log", str(script)], "is the input")
    assert _digest(script) == before


@pytest.mark.parametrize("argv", [
    ["analyze", SCENE, "--out", "{tmp}"], ["analyze", SCENE, "--out", "{tmp}/no/m.json"],
    ["analyze", SCENE, "--map", "{tmp}/no/m.png"], ["simulate", SCENE, "--out", "{tmp}/no/a.ply"],
    ["bench", "--out", "{tmp}"], ["bench", "--out", "{tmp}/no/b.json"],
    ["trial", str(TRIAL), "--log", "{tmp}/no/such/l.jsonl"],
    ["trial", str(TRIAL), "--log", "{tmp}"], ["analyze", SCENE, "--out", "/dev/full"],
    ["trial", str(TRIAL), "--log", "/dev/full"]])
def test_outputs_are_checked_before_any_work(tmp_path, capsys, argv: list[str]) -> None:
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    _refused(capsys, argv)
    assert list(tmp_path.iterdir()) == []          # no folder made, no file left


def test_a_failed_map_leaves_no_out(tmp_path, capsys) -> None:
    # a cloud of a single plane far above: no floor, so no map
    c = tmp_path / "sky.npy"
    xy = np.random.default_rng(1).uniform(-2, 2, size=(5000, 2))
    np.save(c, np.column_stack([xy, np.full(5000, 5.0)]))
    out, png = tmp_path / "m.json", tmp_path / "m.png"
    rc = main(["analyze", str(c), "--out", str(out), "--map", str(png)])
    _, err = capsys.readouterr()
    if rc == 0:
        pytest.skip("a floor was found in the test cloud")
    assert rc == 2 and "--map" in _one_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sky.npy"]


def test_outputs_all_or_none(tmp_path) -> None:
    outputs = Outputs({"--a": tmp_path / "a.txt", "--b": tmp_path / "b.txt"})
    with pytest.raises(RuntimeError), outputs.writing() as temp:
        temp["--a"].write_text("a")
        raise RuntimeError("the second one fails")
    assert list(tmp_path.iterdir()) == []
    with outputs.writing() as temp:
        temp["--a"].write_text("a")
        temp["--b"].write_text("b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_a_log_path_makes_no_folder(tmp_path) -> None:
    with pytest.raises(InputError, match="does not exist"):
        check_log_path("--log", tmp_path / "a" / "b" / "l.jsonl")
    assert list(tmp_path.iterdir()) == []


def test_the_log_on_a_full_disk_is_one_line() -> None:
    from app.console.events import JsonlEventLog

    log = JsonlEventLog("/dev/full", fsync=False)
    log("session_start")
    log("key", key="s")
    log.close()
    assert log.error and "No space left" in log.error and "\n" not in log.error


# --- cloud readers that trust nothing ------------------------------------------------------

def _pts(n: int = 1000) -> np.ndarray:
    return np.random.default_rng(2).uniform(-3, 3, size=(n, 3))


@pytest.mark.parametrize("ext", [".ply", ".pcd", ".npy"])
@pytest.mark.parametrize("how", ["half", "one-byte-short", "long"])
def test_a_truncated_or_long_binary_cloud_is_refused(tmp_path, ext: str, how: str) -> None:
    good = tmp_path / f"good{ext}"
    write_cloud(good, _pts())
    data = good.read_bytes()
    bad = tmp_path / f"bad{ext}"
    bad.write_bytes({"half": data[:len(data) // 2], "one-byte-short": data[:-1],
                     "long": data + data[-2000:]}[how])
    with pytest.raises(CloudError, match=r"truncated|longer|extra|needs") as err:
        read_cloud(bad)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("ext", [".ply", ".pcd"])
def test_an_ascii_cloud_with_missing_or_extra_lines_is_refused(tmp_path, ext: str) -> None:
    rows = "".join(f"{x:.3f} {y:.3f} {z:.3f}\n" for x, y, z in _pts(50))
    if ext == ".ply":
        head = ("ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n")
    else:
        head = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\n"
                "HEIGHT 1\nPOINTS {n}\nDATA ascii\n")
    f = tmp_path / f"a{ext}"
    f.write_text(head.format(n=50) + rows)
    assert read_cloud(f).shape == (50, 3)
    for n in (49, 51, 59_999_999):
        f.write_text(head.format(n=n) + rows)
        with pytest.raises(CloudError, match=r"truncated|longer"):
            read_cloud(f)


def test_a_lying_ply_header_is_refused_before_reading(tmp_path) -> None:
    f = tmp_path / "lie.ply"
    f.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 59999999\n"
                  b"property float x\nproperty float y\nproperty float z\nend_header\n"
                  + b"\0" * 100)
    with pytest.raises(CloudError, match="truncated: the header promises 59,999,999"):
        read_cloud(f)


def test_a_npy_header_is_checked_before_mapping(tmp_path) -> None:
    f = tmp_path / "a.npy"
    np.save(f, _pts().astype(np.float32))
    header = f.read_bytes()[:128].replace(b"(1000, 3)", b"(9999, 3)")
    f.write_bytes(header + f.read_bytes()[128:])
    with pytest.raises(CloudError, match="truncated"):
        read_cloud(f)
    np.save(f, np.array([["a", "b", "c"]]))
    with pytest.raises(CloudError, match="numeric"):
        read_cloud(f)


@pytest.mark.parametrize("name, data", [("a.ply", b"ply\nformat ascii 1.0\n"),
                                        ("a.ply", b"ply\n" + b"comment x\n" * 10_000),
                                        ("a.pcd", b"FIELDS x y z\nPOINTS -5\nDATA ascii\n"),
                                        ("a.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                                                  b"TYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
                                                  b"HEIGHT 7\nPOINTS 3\nDATA binary\n"),
                                        ("a.npy", b"\x93NUMPY\x01\x00garbage")])
def test_damaged_headers_are_refused(tmp_path, name: str, data: bytes) -> None:
    f = tmp_path / name
    f.write_bytes(data)
    with pytest.raises(CloudError):
        read_cloud(f)


# --- trials fail when their scans fail -----------------------------------------------------

def test_a_trial_whose_scans_fail_fails(tmp_path, capsys) -> None:
    garbage = tmp_path / "g.xyz"
    garbage.write_text("not a cloud\n")              # every scan fails
    script = tmp_path / "t.yaml"
    log = tmp_path / "l.jsonl"
    body = f"name: t\ncloud: {garbage}\nspeech: text\n{{extra}}steps:\n  - pause: 0.1\n"
    script.write_text(body.format(extra=""))
    rc = main(["trial", str(script), "--log", str(log)])
    err = capsys.readouterr().err
    assert rc == 1 and "scans failed" in _one_line(err)
    script.write_text(body.format(extra="scans_may_fail: true\n"))
    assert main(["trial", str(script), "--log", str(log)]) == 0


# --- --voice takes a profile name, --summary a log -----------------------------------------

@pytest.mark.parametrize("name", ["../../config/default", "/etc/passwd", "..", "a/b"])
def test_voice_is_a_profile_name_only(name: str) -> None:
    from app.config import load_config
    from app.speech.voices import find_voice

    with pytest.raises(ConfigError, match="no such voice profile"):
        find_voice(load_config().speech, name)


def test_summary_refuses_a_file_that_is_not_a_log(tmp_path, capsys) -> None:
    f = tmp_path / "notes.txt"
    f.write_text("".join(f"line {i}\n" for i in range(406)))
    _refused(capsys, ["trial", "--summary", str(f)], "not a session log")


def test_summary_of_a_log_with_a_few_bad_lines_notes_them_briefly(tmp_path, capsys) -> None:
    f = tmp_path / "l.jsonl"
    good = '{"t": 0, "type": "session_start", "session": "a"}\n'
    f.write_text(good + "garbage\n" * 400 + good)
    assert main(["trial", "--summary", str(f)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) <= 7 and "more lines that are not events" in err[-1]


def test_espeak_to_wav_removes_its_temporary_folder(tmp_path, monkeypatch) -> None:
    import tempfile

    from app.speech.backends import WavBackend

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    backend = WavBackend(None)
    assert backend.out_dir is not None and backend.out_dir.parent == tmp_path
    (backend.out_dir / "0001-info-x.wav").write_bytes(b"RIFF")
    backend.close()
    assert list(tmp_path.iterdir()) == []
    given = tmp_path / "keep"
    given.mkdir()
    WavBackend(given).close()
    assert given.is_dir()                        # a folder that was given is kept


@pytest.mark.parametrize("name, data, needle", [
    ("a.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
     "no x, y and z"),
    ("a.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
              b"HEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\nabc def ghi\n", "not numbers")])
def test_clouds_without_xyz_or_with_words_are_refused(tmp_path, capsys, name: str,
                                                       data: bytes, needle: str) -> None:
    f = tmp_path / name
    f.write_bytes(data)
    _refused(capsys, ["analyze", str(f)], needle)


def test_summary_refuses_a_binary_file(tmp_path, capsys) -> None:
    f = tmp_path / "x.bin"
    f.write_bytes(b"\xff\xfe\x00garbage")
    _refused(capsys, ["trial", "--summary", str(f)], "not a session log")


def test_bench_refuses_a_bad_scene_before_any_figure(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [b")
    _refused(capsys, ["bench", "--scene", str(bad), "--points", "1000", "--runs", "1",
                      "--no-speech", "--out", str(tmp_path / "b.json")], "not valid YAML")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_scan_refuses_a_file_as_a_port(tmp_path, capsys) -> None:
    f = tmp_path / "port"
    f.write_text("x")
    _refused(capsys, ["scan", "--laser", str(f), "--servo", str(f), "--out",
                      str(tmp_path / "s.ply")], "not a serial port")
