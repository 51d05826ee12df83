"""The EX-106+ driver (dynamixel-sdk PortHandler on the pty) against the emulator."""

from __future__ import annotations

import time

import pytest

from app.hardware import dxl
from app.hardware.dynamixel import Ex106
from app.hardware.emulate.clock import EmuClock
from app.hardware.emulate.ex106 import Ex106Emulator
from app.hardware.emulate.faults import FaultPlan
from app.hardware.errors import (
    DeviceTimeout,
    DeviceUnavailable,
    ServoAngleLimit,
    ServoOverload,
    WrongDevice,
)


@pytest.fixture
def servo_emu():
    emu = Ex106Emulator(EmuClock(10.0))
    emu.start()
    yield emu
    emu.stop()


def test_ping_limits_motion_and_torque_off_on_close(servo_emu: Ex106Emulator) -> None:
    servo = Ex106(servo_emu.path)
    servo.open()
    try:
        assert servo.model == 107 and servo.ping() == 107
        assert servo.read_health() == (14.8, 33)
        servo.set_angle_limits(500, 3600)
        assert servo_emu._word(dxl.CW_ANGLE_LIMIT) == 500
        assert servo_emu._word(dxl.CCW_ANGLE_LIMIT) == 3600
        with pytest.raises(ServoAngleLimit):
            servo.set_goal(100)
        servo.set_speed(100)  # 66.6 degrees/s, emulated 10x faster
        servo.set_torque(True)
        servo.set_goal(3000)
        first = servo.read_position()
        assert servo.is_moving()
        deadline = time.monotonic() + 5
        while servo.read_position().position != 3000:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        last = servo.read_position()
        assert not servo.is_moving()
        # 952 units = 58.3 degrees at 666 degrees/s (emulated 10x): about 88 ms
        assert last.host_ms - first.host_ms > 50
        assert servo_emu.torque_enabled
    finally:
        servo.close()
    assert not servo_emu.torque_enabled and servo.torque_off_confirmed


def test_other_model_is_refused(servo_emu: Ex106Emulator) -> None:
    servo_emu.table[0:2] = (12).to_bytes(2, "little")
    with pytest.raises(WrongDevice, match="model 12"):
        Ex106(servo_emu.path).open()


def test_missing_id_is_a_timeout(servo_emu: Ex106Emulator) -> None:
    with pytest.raises(DeviceTimeout):
        Ex106(servo_emu.path, dxl_id=7, timeout_s=0.3).open()


def test_missing_port_is_unavailable(tmp_path) -> None:
    with pytest.raises(DeviceUnavailable):
        Ex106(str(tmp_path / "nope")).open()


def test_overload_is_typed_and_torque_still_goes_off() -> None:
    clock = EmuClock(10.0)
    plan = FaultPlan(["servo-overload"], delay_ms=0)
    emu = Ex106Emulator(clock, plan)
    emu.start()
    try:
        servo = Ex106(emu.path)
        servo.open()
        servo.set_torque(True)
        plan.arm(clock.now_ms())
        with pytest.raises(ServoOverload) as info:
            servo.set_goal(3000)
        assert info.value.status & dxl.ERR_OVERLOAD
        servo.close()
        assert not emu.torque_enabled and servo.torque_off_confirmed
    finally:
        emu.stop()
