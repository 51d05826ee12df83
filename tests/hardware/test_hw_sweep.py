"""A full sweep against the emulated rig, and every injected fault."""

from __future__ import annotations

import numpy as np
import pytest

from app.config import Config
from app.errors import DeviceError
from app.hardware.emulate.faults import FAULTS
from app.hardware.errors import DeviceTimeout, DeviceUnavailable, ProtocolError, ServoOverload
from app.hardware.sweep import HardwareScanner
from app.scan.lines import ScanLines, assemble

from .conftest import with_ports


def test_full_sweep_gives_the_box_room(config: Config, make_rig) -> None:
    # 5x, not 20x: host scheduling jitter is multiplied by the time scale
    rig = make_rig(laser_clock_start_ms=(1 << 24) - 2000, time_scale=5.0)  # wraps mid-sweep
    marks: list[float] = []
    with HardwareScanner(with_ports(config, rig)) as scanner:
        lines = scanner.sweep(progress=marks.append)
        info = scanner.last
        assert rig.servo.position_now() == pytest.approx(config.scanner.servo_start_position,
                                                         abs=3)  # home again
    assert not rig.servo.torque_enabled  # off on close
    assert isinstance(lines, ScanLines)
    assert marks == [0.25, 0.5, 0.75]
    assert info is not None and info.clock_rate == pytest.approx(5.0, rel=0.02)
    # 300 lines at 25 ms in 7.5 s; a loaded host may lose rotations, or the servo may take a
    # little longer and the laser stream a few more: the count is not the point, the cloud is
    assert 200 <= len(lines) <= 420
    assert lines.ranges_m.shape == (len(lines), 1081) and lines.ranges_m.dtype == np.float32
    assert np.all(np.diff(lines.stamp_ms) > 0)
    phi = lines.phi_deg
    assert np.all(np.diff(phi.ravel()) >= -1e-6)  # the servo only turns forward
    assert phi.min() < 10 and phi.max() > 170 and phi.max() < 182
    cloud = assemble(lines, config.scanner)
    p = cloud.points
    floor = p[(p[:, 2] < -0.5) & (np.abs(p[:, 0]) < 2.5) & (np.abs(p[:, 1]) < 1.5)]
    assert len(floor) > 10000
    assert np.median(floor[:, 2]) == pytest.approx(-0.75, abs=0.01)
    assert np.percentile(np.abs(floor[:, 2] + 0.75), 99) < 0.04  # within the noise
    ceiling = p[(p[:, 2] > 1.5) & (np.abs(p[:, 0]) < 2.5) & (np.abs(p[:, 1]) < 1.5)]
    assert np.median(ceiling[:, 2]) == pytest.approx(1.85, abs=0.01)
    # walls at x = +-3 and y = +-2: every azimuth was covered
    for axis, half in ((0, 3.0), (1, 2.0)):
        assert np.percentile(p[:, axis], 99.5) == pytest.approx(half, abs=0.1)
        assert np.percentile(p[:, axis], 0.5) == pytest.approx(-half, abs=0.1)
    # the walls are flat where they should be: each beam's phi is right in time
    other = {0: 1.5, 1: 2.5}
    for axis, half in ((0, 3.0), (1, 2.0)):
        for sign in (1, -1):
            near = (sign * p[:, axis] > half - 0.1) & (np.abs(p[:, 1 - axis]) < other[axis]) \
                & (np.abs(p[:, 2]) < 0.5)
            assert near.sum() > 500
            assert np.median(p[near, axis]) == pytest.approx(sign * half, abs=0.02)


EXPECTED = {
    "laser-corrupt": ProtocolError,
    "laser-checksum": ProtocolError,
    "laser-stall": DeviceTimeout,
    "laser-vanish": DeviceUnavailable,
    "servo-overload": ServoOverload,
    "servo-stall": DeviceTimeout,
    "servo-vanish": DeviceUnavailable,
    "servo-forged": ProtocolError,          # refused, never made points
}


def test_every_fault_is_tested() -> None:
    assert set(EXPECTED) == set(FAULTS)


@pytest.mark.parametrize("fault", sorted(EXPECTED))
def test_fault_mid_sweep(config: Config, make_rig, fault: str) -> None:
    rig = make_rig(faults=[fault], fault_delay_s=4.0)  # 4 s of 7.5: mid-sweep
    scanner = HardwareScanner(with_ports(config, rig, timeout_s=0.5))
    marks: list[float] = []
    with pytest.raises(EXPECTED[fault]) as info:
        scanner.sweep(progress=marks.append)
    assert isinstance(info.value, DeviceError) and info.value.exit_code == 3
    assert scanner.last is None  # no lines came out of the failed sweep
    if not fault.startswith("servo-") or fault == "servo-overload":
        assert not rig.servo.torque_enabled  # the servo still listens: torque is off
    scanner.close()  # closing again is harmless
