"""The servo's torque goes off on every catchable exit of a scan: SIGINT, SIGTERM, SIGHUP,
SIGQUIT and an error; ``guidedog devices --safe`` switches it off after a SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.cli import main

ROOT = Path(__file__).resolve().parents[2]
_MAIN = "import sys; from app.cli import main; sys.exit(main())"


def _scan_until_swept(rig, out: Path) -> subprocess.Popen:
    """A ``guidedog scan`` subprocess, returned once it says a quarter is swept."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", _MAIN, "scan", "--laser", rig.laser_path,
                             "--servo", rig.servo_path, "--out", str(out)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stderr is not None
    deadline = time.monotonic() + 30
    for line in proc.stderr:
        if "25 percent swept" in line or time.monotonic() > deadline:
            break
    return proc


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT,
                                    signal.SIGINT])
def test_a_signal_mid_scan_switches_the_torque_off(make_rig, tmp_path: Path,
                                                   signum: int) -> None:
    rig = make_rig(time_scale=2.0)          # a 3.75 s sweep: the signal comes mid-motion
    out = tmp_path / "room.npy"
    proc = _scan_until_swept(rig, out)
    try:
        assert rig.servo.torque_enabled     # turning
        proc.send_signal(signum)
        rc = proc.wait(timeout=10)
        err = proc.stderr.read() if proc.stderr else ""
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for f in (proc.stdout, proc.stderr):
            if f:
                f.close()
    assert rc == 128 + signum, err
    assert "Traceback" not in err
    said = "interrupted" if signum == signal.SIGINT else \
        f"stopped by {signal.Signals(signum).name}"
    assert [x for x in err.splitlines() if x.startswith("guidedog:")] == [f"guidedog: {said}"]
    assert not rig.servo.torque_enabled
    assert list(tmp_path.iterdir()) == []


def test_an_error_mid_scan_switches_the_torque_off(make_rig, tmp_path: Path, capsys,
                                                   monkeypatch) -> None:
    from app.hardware import sweep

    rig = make_rig()
    calls = []

    def broken(self, *args, **kwargs):
        calls.append(1)
        raise RuntimeError("a bug mid-sweep")

    monkeypatch.setattr(sweep.HardwareScanner, "_lines", broken)
    rc = main(["scan", "--laser", rig.laser_path, "--servo", rig.servo_path,
               "--out", str(tmp_path / "room.npy")])
    assert rc == 1 and calls
    assert "internal error" in capsys.readouterr().err
    assert not rig.servo.torque_enabled
    assert list(tmp_path.iterdir()) == []


def test_devices_safe_switches_a_left_on_torque_off(make_rig, config, capsys) -> None:
    from app.hardware.dynamixel import Ex106

    rig = make_rig()
    servo = Ex106(rig.servo_path, config.sources.servo_baudrate, config.sources.servo_id)
    servo.open()
    servo.set_torque(True)
    servo._port.closePort()            # what SIGKILL leaves: the port gone, the torque on
    servo._port = None
    assert rig.servo.torque_enabled
    assert main(["devices", "--safe", "--servo", rig.servo_path]) == 0
    assert capsys.readouterr().out == f"{rig.servo_path}\tservo id 1: torque off\n"
    assert not rig.servo.torque_enabled


def test_devices_safe_with_no_servo_exits_3(tmp_path: Path, capsys) -> None:
    rc = main(["devices", "--safe", "--servo", str(tmp_path / "ttyUSB9"),
               "--probe-timeout", "0.2"])
    err = capsys.readouterr().err
    assert rc == 3 and "no servo answered" in err and "Traceback" not in err


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "0", "1e300"])
def test_devices_refuses_a_probe_timeout_that_is_not_seconds(value: str, capsys) -> None:
    assert main(["devices", "--probe-timeout", value, "--port", "/nonexistent"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "--probe-timeout" in err[0]


@pytest.mark.parametrize("flags", [["--time-scale", "nan"], ["--time-scale", "inf"],
                                   ["--fault-after", "nan"], ["--fault-after", "-1"]])
def test_emulate_refuses_numbers_that_mean_nothing(flags: list[str], capsys) -> None:
    assert main(["emulate", *flags]) == 2
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_forged_position_replies_are_never_made_points(make_rig, tmp_path: Path,
                                                       capsys) -> None:
    """50 forged "position 0" status packets mid-sweep: refused, and the scan with them."""
    rig = make_rig(faults=["servo-forged"], fault_delay_s=2.0)
    out = tmp_path / "room.npy"
    rc = main(["scan", "--laser", rig.laser_path, "--servo", rig.servo_path,
               "--out", str(out)])
    line = [x for x in capsys.readouterr().err.splitlines() if x.startswith("guidedog:")]
    assert rig.servo.forged > 0                    # the fault struck mid-sweep
    assert rc == 3 and len(line) == 1 and "forged" in line[0]
    assert list(tmp_path.iterdir()) == []
    assert not rig.servo.torque_enabled


def test_a_stale_position_behind_the_sweep_is_asked_again(config) -> None:
    from app.hardware.dynamixel import TimedPosition
    from app.hardware.sweep import _Poller

    class Replies:
        def __init__(self, positions: list[int]) -> None:
            self.positions = positions

        def read_position(self) -> TimedPosition:
            return TimedPosition(0.0, self.positions.pop(0), 1.0)

    poller = _Poller(Replies([]), 579, 3517, 3, 0.01, 1.0, 100)   # type: ignore[arg-type]
    assert poller._plausible(600, 590)
    assert not poller._plausible(0, 590)          # forged: outside the sweep
    assert not poller._plausible(580, 900)        # stale: behind the servo
    assert not poller._plausible(4000, 900)
