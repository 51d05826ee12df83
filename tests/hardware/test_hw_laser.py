"""The UTM-30LX driver end to end against the emulator on a pseudo-terminal."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.config import Config
from app.hardware import scip
from app.hardware.emulate.ranges import BoxRoom
from app.hardware.emulate.utm30lx import Utm30lxEmulator
from app.hardware.errors import (
    DeviceStatusError,
    DeviceTimeout,
    DeviceUnavailable,
    ProtocolError,
)
from app.hardware.hokuyo import Utm30lx


@pytest.fixture
def laser_emu(config: Config):
    emu = Utm30lxEmulator(BoxRoom(config.scanner), clock_start_ms=(1 << 24) - 300)
    emu.start()
    yield emu
    emu.stop()


def test_open_reads_pp_and_vv(laser_emu: Utm30lxEmulator) -> None:
    with Utm30lx(laser_emu.path) as laser:
        assert laser.params["AFRT"] == "540" and laser.dmin_mm == 23
        assert laser.version["PROD"] == "SOKUIKI Sensor TOP-URG UTM-30LX"
        status = laser.read_status()
        assert status["STAT"] == "Sensor works well." and status["LASR"] == "OFF"
        laser.laser_on()
        laser.laser_on()  # already on (02) is fine
        assert laser.read_status()["LASR"] == "ON"
        laser.reset()
        assert laser.read_status()["LASR"] == "OFF"


def test_gd_needs_the_laser_on_and_maps_status(laser_emu: Utm30lxEmulator) -> None:
    with Utm30lx(laser_emu.path) as laser:
        with pytest.raises(DeviceStatusError) as info:
            laser.scan()
        assert info.value.status == "10"
        laser.laser_on()
        scan = laser.scan()
        assert scan.values_mm.size == 1081
        r = scan.ranges_m()
        # straight up (step 540) is the ceiling, 2.6 - 0.75 m above the scanner
        assert r[540] == pytest.approx(1.85, abs=0.002)
        with pytest.raises(DeviceStatusError) as info:
            laser.command("GD0000108100")
        assert info.value.status == "04"
        with pytest.raises(DeviceStatusError) as info:
            laser.command("GD0500040001")
        assert info.value.status == "05"
        assert laser.command("CR05", ok=("04",)).status == "04"
        assert laser.command("SCIP2.0", ok=("0E",)).status == "0E"
        assert laser.command("GD0540054201;abc").echo == b"GD0540054201;abc"
        with pytest.raises(DeviceStatusError):
            laser.command("GD0540054201;" + "x" * 17)


def test_md_stream_timestamps_unwrap_past_24_bits(laser_emu: Utm30lxEmulator) -> None:
    with Utm30lx(laser_emu.path) as laser:
        # the sensor clock 200 ms before its 24-bit wrap (set now: opening may take a while)
        laser_emu._clock_base = (1 << 24) - 200 - laser_emu.clock.now_ms()
        scans = []
        for scan in laser.stream():
            scans.append(scan)
            if len(scans) == 24:
                break
        stamps = np.array([s.stamp_ms for s in scans])
        raw = np.array([s.stamp_raw for s in scans])
        assert np.all(np.diff(stamps) == 25)  # one scan every 25 ms, none lost
        assert raw.min() < 1000 < (1 << 24) - 1000 < raw.max()  # it did wrap
        assert stamps[-1] > 1 << 24
        # the stream stopped: a command gets its own answer
        assert laser.parameters()["AMAX"] == "1080"


def test_md_with_a_scan_count_counts_down(laser_emu: Utm30lxEmulator) -> None:
    with Utm30lx(laser_emu.path) as laser:
        req = scip.ScanRequest("MD", 0, 1080, 3, 0, 3)
        got = list(laser.stream(req))
        assert [s.remaining for s in got] == [2, 1, 0]
        assert all(s.values_mm.size == 361 for s in got)


def test_clock_offset(laser_emu: Utm30lxEmulator) -> None:
    with Utm30lx(laser_emu.path) as laser:
        a = laser.sync_clock()
        time.sleep(0.2)
        b = laser.sync_clock()
        rate = (b.sensor_ms - a.sensor_ms) / (b.host_ms - a.host_ms)
        assert rate == pytest.approx(1.0, abs=0.05)
        assert a.round_trip_ms < 200


def test_resync_stops_a_running_stream(laser_emu: Utm30lxEmulator) -> None:
    laser = Utm30lx(laser_emu.path)
    laser.open()
    laser.start_stream()
    laser.read_scan()
    laser._ser.close()  # the host dies while streaming
    laser._ser = None
    with Utm30lx(laser_emu.path) as again:  # a new host finds it streaming
        assert again.parameters()["DMIN"] == "23"


def test_missing_port_is_unavailable(tmp_path) -> None:
    with pytest.raises(DeviceUnavailable, match="cannot open"):
        Utm30lx(str(tmp_path / "nope")).open()


def test_silent_device_is_a_timeout() -> None:
    master, slave = os.openpty()
    try:
        t0 = time.monotonic()
        with pytest.raises(DeviceTimeout):
            Utm30lx(os.ttyname(slave), timeout_s=0.3).open()
        assert time.monotonic() - t0 < 5
    finally:
        os.close(master)
        os.close(slave)


# --- the driver's reply reader fuzzed with a fake serial port --------------------------------

class _FakeSerial:
    def __init__(self, data: bytes) -> None:
        self.data = bytearray(data)

    @property
    def in_waiting(self) -> int:
        return len(self.data)

    def read(self, n: int) -> bytes:
        out = bytes(self.data[:n])
        del self.data[:n]
        return out

    def write(self, data: bytes) -> int:
        return len(data)

    def flush(self) -> None:
        pass

    def reset_input_buffer(self) -> None:
        pass

    def close(self) -> None:
        pass


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=400))
def test_fuzz_driver_reader(data: bytes) -> None:
    laser = Utm30lx("fake", timeout_s=0.01, serial_factory=lambda *a, **k: _FakeSerial(data))
    laser._ser = _FakeSerial(data)
    laser._request = scip.ScanRequest("MD", 0, 1080, 4, 1, 0)
    try:
        laser.read_scan()
    except (ProtocolError, DeviceTimeout, DeviceStatusError):
        pass
