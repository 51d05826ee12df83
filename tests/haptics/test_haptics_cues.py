"""Haptic cues: resistance and pull on synthetic maps, the audio WAV, the evdev backend."""

from __future__ import annotations

import dataclasses
import itertools
import os
import threading
import time
import types
import wave

import numpy as np
import pytest

from app.config import load_config
from app.haptics import (
    AudioBackend,
    EvdevBackend,
    HapticCue,
    HapticField,
    LogBackend,
    NoneBackend,
    make_backend,
    render,
)
from app.haptics.backends import SAMPLE_RATE, ff_direction_and_level
from app.routes import FloorMap


def hcfg(**kw):
    return dataclasses.replace(load_config().haptics, **kw)


def floor(rows: int = 80, cols: int = 80) -> np.ndarray:
    return np.full((rows, cols), ord("."), dtype=np.uint8)


def field(cells: np.ndarray, **kw) -> HapticField:
    """A map with the user's origin at its centre."""
    res = 0.1
    origin = (-cells.shape[1] * res / 2, -cells.shape[0] * res / 2)
    return HapticField(FloorMap(cells, res, origin), hcfg(**kw), contact_m=0.3)


def test_resistance_rises_monotonically_as_a_wall_ahead_closes_in():
    cells = floor()
    cells[:, 70] = ord("#")                      # a wall at x = 3.05 .. 3.1
    f = field(cells)
    xs = np.arange(-3.5, 3.0, 0.05)
    r = [f.resistance(x, 0.0, 0.0) for x in xs]
    assert r[0] == 0.0                           # more than 3 metres away
    assert all(b >= a for a, b in itertools.pairwise(r))
    assert r[-1] == 1.0                          # at the clearance: contact
    assert 0.2 < f.resistance(1.5, 0.0, 0.0) < 0.8
    assert f.resistance(1.5, 0.0, 180.0) == 0.0  # facing away
    assert f.resistance(1.5, 0.0, 90.0) == 0.0   # alongside


def test_the_cone_and_the_body_corridor():
    cells = floor()
    cells[40 + 5, 40 + 20] = ord("#")            # 2 metres ahead, 0.5 metres left: in the cone
    f = field(cells)
    assert f.resistance(0.0, 0.0, 0.0) > 0
    cells = floor()
    cells[40 + 15, 40 + 20] = ord("#")           # 1.5 metres left of a 2 metre line: outside
    assert field(cells).resistance(0.0, 0.0, 0.0) == 0.0
    cells = floor()
    cells[40 + 2, 40 + 4] = ord("#")             # 0.4 ahead, 0.25 left: wide of the cone,
    assert field(cells).resistance(0.0, 0.0, 0.0) > 0.8   # but in the body's way


def test_pull_is_away_from_an_obstacle_on_the_left_and_toward_the_route():
    cells = floor()
    cells[40 + 8:, :] = ord("#")                 # a wall 0.8 metres to the left
    f = field(cells)
    assert f.pull(0.0, 0.0, 0.0) < -0.1          # pull right
    cells = floor()
    cells[:40 - 8, :] = ord("#")                 # a wall 0.8 metres to the right
    assert field(cells).pull(0.0, 0.0, 0.0) > 0.1  # pull left
    open_floor = field(floor())
    assert open_floor.pull(0.0, 0.0, 0.0) == 0.0
    assert open_floor.pull(0.0, 0.0, 0.0, waypoint=(1.0, 1.0)) == pytest.approx(0.5)
    assert open_floor.pull(0.0, 0.0, 0.0, waypoint=(0.0, -2.0)) == pytest.approx(-1.0)
    assert open_floor.pull(0.0, 0.0, 90.0, waypoint=(1.0, 1.0)) < 0   # heading left of it
    cue = open_floor.cue(0.0, 0.0, 0.0, waypoint=(1.0, 1.0))
    assert cue.resistance == 0.0 and cue.pull == pytest.approx(0.5)


def test_cues_are_checked():
    with pytest.raises(ValueError):
        HapticCue(1.5, 0.0)
    with pytest.raises(ValueError):
        HapticCue(0.5, -2.0)


# -- audio ----------------------------------------------------------------------------------


def read_wav(path) -> np.ndarray:
    with wave.open(str(path), "rb") as w:
        assert (w.getnchannels(), w.getsampwidth(), w.getframerate()) == (2, 2, SAMPLE_RATE)
        data = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
    return data.reshape(-1, 2).astype(np.float64)


def dominant_hz(signal: np.ndarray) -> float:
    spectrum = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
    return float(np.fft.rfftfreq(len(signal), 1 / SAMPLE_RATE)[spectrum.argmax()])


def test_audio_pitch_follows_resistance(tmp_path):
    low = read_wav(render([HapticCue(0.2, 0.0)] * 5, tmp_path / "low.wav", tick_s=0.1))
    high = read_wav(render([HapticCue(0.8, 0.0)] * 5, tmp_path / "high.wav", tick_s=0.1))
    assert len(low) == len(high) == int(0.5 * SAMPLE_RATE)
    f_low, f_high = dominant_hz(low[:, 0]), dominant_hz(high[:, 0])
    assert f_high > f_low * 1.8
    assert f_low == pytest.approx(220 * 4 ** 0.2, rel=0.05)
    assert f_high == pytest.approx(220 * 4 ** 0.8, rel=0.05)


@pytest.mark.parametrize(("pull", "louder"), [(0.8, 0), (-0.8, 1)])
def test_audio_is_louder_in_the_channel_of_the_pull(tmp_path, pull, louder):
    frames = read_wav(render([HapticCue(0.3, pull)] * 4, tmp_path / "pan.wav"))
    rms = np.sqrt((frames ** 2).mean(axis=0))
    assert rms[louder] > 2 * rms[1 - louder]


def test_no_cue_no_sound_and_the_audio_backend_writes_its_session(tmp_path):
    silent = read_wav(render([HapticCue(0.0, 0.0)] * 3, tmp_path / "s.wav"))
    assert np.abs(silent).max() == 0
    backend = make_backend(hcfg(backend="audio", wav_dir=str(tmp_path / "out")))
    assert isinstance(backend, AudioBackend)
    for r in (0.1, 0.5, 0.9):
        backend.send(HapticCue(r, 0.0))
    backend.close()
    assert backend.path is not None and backend.path.parent == tmp_path / "out"
    assert len(read_wav(backend.path)) == 3 * int(round(0.1 * SAMPLE_RATE))


def test_log_and_none_backends():
    times = iter([1.0, 2.0])
    log = LogBackend(clock=lambda: next(times))
    log.send(HapticCue(0.5, 0.1))
    log.send(HapticCue(0.6, -0.1))
    log.send(HapticCue(0.7, 0.0), t=9.0)
    assert [t for t, _ in log.cues] == [1.0, 2.0, 9.0]
    assert isinstance(make_backend(hcfg(backend="log")), LogBackend)
    none = make_backend(hcfg(backend="none"))
    assert isinstance(none, NoneBackend)
    none.send(HapticCue(1.0, 1.0))
    none.close()


# -- evdev ----------------------------------------------------------------------------------


def test_ff_direction_follows_the_cue():
    assert ff_direction_and_level(HapticCue(1.0, 0.0)) == (0x0000, 0x7FFF)   # back, "down"
    assert ff_direction_and_level(HapticCue(0.0, 1.0)) == (0x4000, 0x7FFF)   # left
    assert ff_direction_and_level(HapticCue(0.0, -0.5)) == (0xC000, 0x4000)  # right, half
    assert ff_direction_and_level(HapticCue(0.0, 0.0))[1] == 0


def test_evdev_missing_falls_back_to_the_log_and_says_so_once():
    said = []

    def missing():
        raise ImportError("No module named 'evdev'")

    backend = make_backend(hcfg(backend="evdev"), notify=said.append, importer=missing)
    assert isinstance(backend, LogBackend) and said == ["haptics.evdev_missing"]
    fake = fake_evdev(devices=[])
    backend = make_backend(hcfg(backend="evdev"), notify=said.append, importer=lambda: fake)
    assert isinstance(backend, LogBackend) and said[-1] == "haptics.no_device"


def fake_evdev(devices):
    """A stand-in for python-evdev's API surface that the backend uses."""
    ecodes = types.SimpleNamespace(EV_FF=0x15, FF_CONSTANT=0x52)

    def record(name):
        return lambda *a, **k: (name, a, k)

    ff = types.SimpleNamespace(Effect=record("Effect"), Trigger=record("Trigger"),
                               Replay=record("Replay"), EffectType=record("EffectType"),
                               Constant=record("Constant"), Envelope=record("Envelope"))
    by_path = {f"/dev/input/event{i}": d for i, d in enumerate(devices)}
    return types.SimpleNamespace(ecodes=ecodes, ff=ff, list_devices=lambda: list(by_path),
                                 InputDevice=lambda path: by_path[path])


class FakeDevice:
    def __init__(self, ff: bool) -> None:
        self.ff = ff
        self.uploads, self.writes, self.erased, self.closed = [], [], [], False

    def capabilities(self):
        return {0x15: [0x52]} if self.ff else {1: [30]}

    def upload_effect(self, effect):
        self.uploads.append(effect)
        return 7

    def write(self, etype, code, value):
        self.writes.append((etype, code, value))

    def erase_effect(self, eid):
        self.erased.append(eid)

    def close(self):
        self.closed = True


def test_evdev_backend_uploads_and_updates_one_constant_effect():
    plain, joystick = FakeDevice(ff=False), FakeDevice(ff=True)
    fake = fake_evdev([plain, joystick])
    backend = make_backend(hcfg(backend="evdev", tick_s=0.1), importer=lambda: fake)
    assert isinstance(backend, EvdevBackend) and backend.device is joystick and plain.closed
    backend.send(HapticCue(1.0, 0.0))
    backend.send(HapticCue(0.0, 1.0))
    first, second = joystick.uploads
    assert first[1][:3] == (0x52, -1, 0x0000)       # new effect, force back toward the user
    assert second[1][:3] == (0x52, 7, 0x4000)       # the same effect updated, pull left
    assert joystick.writes == [(0x15, 7, 1), (0x15, 7, 1)]
    backend.close()
    assert joystick.erased == [7] and joystick.closed and joystick.writes[-1] == (0x15, 7, 0)


def uinput_skip_reason() -> str | None:
    try:
        import evdev  # noqa: F401
    except ImportError:
        return "python-evdev is not installed (pip install evdev to run this test)"
    if not os.path.exists("/dev/uinput"):
        return "/dev/uinput is missing (no uinput kernel module in this machine or container)"
    if not os.access("/dev/uinput", os.R_OK | os.W_OK):
        return "no permission to open /dev/uinput (needs root or the input/uinput group)"
    return None


@pytest.mark.skipif(uinput_skip_reason() is not None, reason=str(uinput_skip_reason()))
def test_evdev_backend_drives_a_virtual_force_feedback_device():
    import evdev
    from evdev import UInput, ecodes

    uploads = []
    ui = UInput({ecodes.EV_FF: [ecodes.FF_CONSTANT]}, name="guidedog-test-ff", max_effects=4)
    stop = threading.Event()

    def serve():
        import select

        while not stop.is_set():
            if not select.select([ui.fd], [], [], 0.05)[0]:
                continue
            for event in ui.read():
                if event.type == ecodes.EV_UINPUT and event.code == ecodes.UI_FF_UPLOAD:
                    upload = ui.begin_upload(event.value)
                    upload.retval = 0
                    effect = upload.effect
                    uploads.append((effect.type, effect.direction,
                                    effect.u.ff_constant_effect.level))
                    ui.end_upload(upload)
                elif event.type == ecodes.EV_UINPUT and event.code == ecodes.UI_FF_ERASE:
                    erase = ui.begin_erase(event.value)
                    erase.retval = 0
                    ui.end_erase(erase)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        time.sleep(0.3)                                # let udev create the event node
        device = next(evdev.InputDevice(p) for p in evdev.list_devices()
                      if evdev.InputDevice(p).name == "guidedog-test-ff")
        backend = EvdevBackend(device, evdev, tick_s=0.1)
        backend.send(HapticCue(1.0, 0.0))
        backend.send(HapticCue(0.0, -1.0))
        backend.close()
    finally:
        stop.set()
        thread.join(2)
        ui.close()
    assert uploads[0] == (ecodes.FF_CONSTANT, 0x0000, 0x7FFF)
    assert uploads[1] == (ecodes.FF_CONSTANT, 0xC000, 0x7FFF)
