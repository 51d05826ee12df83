"""``guidedog emulate``, ``scan`` and ``devices`` through the command line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app.cli import main

ROOT = Path(__file__).resolve().parents[2]

_MAIN = "import sys; from app.cli import main; sys.exit(main())"


def test_scan_writes_the_cloud(make_rig, tmp_path: Path, capsys) -> None:
    rig = make_rig()
    out = tmp_path / "room.npy"
    rc = main(["scan", "--laser", rig.laser_path, "--servo", rig.servo_path, "--out", str(out)])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert captured.out == ""
    assert "scan: 50 percent swept" in captured.err
    points = np.load(out)
    assert points.ndim == 2 and points.shape[1] == 3 and len(points) > 100000
    assert not rig.servo.torque_enabled
    assert [p.name for p in tmp_path.iterdir()] == ["room.npy"]


def test_scan_writes_xyz(make_rig, tmp_path: Path, capsys) -> None:
    rig = make_rig()
    out = tmp_path / "room.xyz"
    rc = main(["scan", "--quiet", "--laser", rig.laser_path, "--servo", rig.servo_path,
               "--out", str(out)])
    assert rc == 0
    assert capsys.readouterr().err == ""
    first = out.read_text().splitlines()[0].split()
    assert len(first) == 3


@pytest.mark.parametrize("fault", ["laser-vanish", "servo-overload", "laser-corrupt"])
def test_scan_with_a_fault_exits_3_and_writes_nothing(make_rig, tmp_path: Path, capsys,
                                                      fault: str) -> None:
    rig = make_rig(faults=[fault], fault_delay_s=3.0)
    out = tmp_path / "room.npy"
    rc = main(["scan", "--laser", rig.laser_path, "--servo", rig.servo_path, "--out", str(out)])
    captured = capsys.readouterr()
    assert rc == 3
    errors = [x for x in captured.err.splitlines() if x.startswith("guidedog:")]
    assert len(errors) == 1 and "Traceback" not in captured.err
    assert captured.out == ""
    assert list(tmp_path.iterdir()) == []
    assert not rig.servo.torque_enabled


def test_scan_with_no_device_exits_3(tmp_path: Path, capsys) -> None:
    out = tmp_path / "room.npy"
    rc = main(["scan", "--laser", str(tmp_path / "ttyACM9"), "--servo", str(tmp_path / "x"),
               "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 3 and "cannot open" in err and "Traceback" not in err
    assert not out.exists()


def test_scan_with_a_bad_extension_exits_2(tmp_path: Path, capsys) -> None:
    rc = main(["scan", "--laser", "x", "--servo", "y", "--out", str(tmp_path / "room.cloud")])
    assert rc == 2
    assert "extension" in capsys.readouterr().err


def test_devices_says_what_answers_where(make_rig, capsys) -> None:
    rig = make_rig()
    rc = main(["devices", "--port", rig.laser_path, "--port", rig.servo_path])
    out = capsys.readouterr().out.splitlines()
    assert rc == 0
    by_port = {line.split("\t")[0]: line for line in out}
    assert "UTM-30LX" in by_port[rig.laser_path]
    assert "EX-106+" in by_port[rig.servo_path]


def test_emulate_prints_two_ports_and_stops_on_interrupt() -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", _MAIN, "emulate", "--time-scale", "20"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout is not None
        laser, servo = proc.stdout.readline().strip(), proc.stdout.readline().strip()
        assert laser.startswith("/dev/") and servo.startswith("/dev/") and laser != servo
        assert main(["devices", "--port", laser]) == 0
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if proc.stdout:
            proc.stdout.close()
        if proc.stderr:
            proc.stderr.close()


def test_emulate_refuses_an_unknown_fault(capsys) -> None:
    assert main(["emulate", "--faults", "laser-explodes"]) == 2
    assert "unknown fault" in capsys.readouterr().err


def test_emulate_scene_uses_the_simulator(config) -> None:
    pytest.importorskip("app.sim.simulator")
    from app.commands import hardware as command

    scene = ROOT / "scenes" / "office.yaml"
    if not scene.exists():
        pytest.skip("no office scene")
    source = command._range_source(config, str(scene), 0)
    r = source.line_ranges(np.zeros(config.scanner.beams))
    assert r.shape == (config.scanner.beams,) and np.isfinite(r).any()
