"""Haptic backends: where the cues go.

* ``evdev``: a Linux force-feedback joystick (python-evdev, imported only when this backend is
  made): one ``FF_CONSTANT`` effect whose level and direction follow the cue. Without the
  package or a device with ``EV_FF``, it says so once (``notify`` with a catalogue key) and
  falls back to ``log``.
* ``log``: records ``(time, cue)`` pairs.
* ``audio``: for users without a device, a tone whose pitch rises with the resistance
  (220 Hz free .. 880 Hz contact, exponential) and which is panned toward the pull (equal-power
  pan; positive pull is left). :func:`render` writes stereo 16-bit WAV with numpy and ``wave``;
  the backend streams to ``aplay`` when asked and present, and writes its cues to
  ``wav_dir`` on close.
* ``none``: drops the cues.
"""

from __future__ import annotations

import logging
import math
import shutil
import subprocess
import tempfile
import time
import wave
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from app.config import HapticsConfig
from app.haptics.cues import HapticCue

log = logging.getLogger("guidedog.haptics")

SAMPLE_RATE = 22050
F_LOW_HZ = 220.0
F_HIGH_HZ = 880.0
RAMP_S = 0.005
"""Gain changes between ticks are ramped over this long (no clicks)."""
FF_MAX_LEVEL = 0x7FFF
Notify = Callable[[str], None]


class HapticBackend(Protocol):
    """Where cues go: :meth:`send` once a tick, :meth:`close` at the end."""

    name: str

    def send(self, cue: HapticCue, t: float | None = None) -> None:
        """Deliver one cue (``t``: seconds, default the backend's clock)."""

    def close(self) -> None:
        """Stop any effect and release the device or stream."""


class NoneBackend:
    """Drops every cue."""

    name = "none"

    def send(self, cue: HapticCue, t: float | None = None) -> None:
        """Ignore the cue."""

    def close(self) -> None:
        """Nothing to release."""


class LogBackend:
    """Records every cue with its time.

    Args:
        clock: seconds (default ``time.monotonic``).
    """

    name = "log"

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        self.cues: list[tuple[float, HapticCue]] = []

    def send(self, cue: HapticCue, t: float | None = None) -> None:
        """Record the cue."""
        self.cues.append((self.clock() if t is None else float(t), cue))

    def close(self) -> None:
        """Nothing to release (the record stays readable)."""


# -- audio ----------------------------------------------------------------------------------


def cue_pitch_hz(cue: HapticCue) -> float:
    """The tone's frequency for a cue: 220 Hz at no resistance, 880 Hz at contact."""
    return F_LOW_HZ * (F_HIGH_HZ / F_LOW_HZ) ** cue.resistance


def cue_gains(cue: HapticCue) -> tuple[float, float]:
    """Left and right gains: silent when the cue says nothing, else louder with the stronger
    of resistance and pull, panned toward the pull (positive: left)."""
    strength = max(cue.resistance, abs(cue.pull))
    if cue.resistance < 0.01 and abs(cue.pull) < 0.05:
        return 0.0, 0.0
    amp = 0.2 + 0.6 * strength
    theta = (1.0 - cue.pull) * math.pi / 4.0
    return amp * math.cos(theta), amp * math.sin(theta)


class ToneSynth:
    """Turns cues into stereo frames, keeping the phase and gains continuous between ticks.

    Args:
        tick_s: seconds of sound per cue.
        rate: samples per second.
    """

    def __init__(self, tick_s: float, rate: int = SAMPLE_RATE) -> None:
        self.tick_s = tick_s
        self.rate = rate
        self._phase = 0.0
        self._gains = (0.0, 0.0)

    def frames(self, cues: Iterable[HapticCue]) -> np.ndarray:
        """``(N, 2)`` int16 frames for the cues, one tick each."""
        n = max(1, int(round(self.tick_s * self.rate)))
        ramp = np.clip(np.arange(n) / max(1.0, RAMP_S * self.rate), 0.0, 1.0)
        out = []
        for cue in cues:
            f = cue_pitch_hz(cue)
            phase = self._phase + 2 * math.pi * f * np.arange(n) / self.rate
            self._phase = float((self._phase + 2 * math.pi * f * n / self.rate) % (2 * math.pi))
            wave_ = np.sin(phase)
            gl, gr = cue_gains(cue)
            left = (self._gains[0] + (gl - self._gains[0]) * ramp) * wave_
            right = (self._gains[1] + (gr - self._gains[1]) * ramp) * wave_
            self._gains = (gl, gr)
            out.append(np.stack([left, right], axis=1))
        if not out:
            return np.zeros((0, 2), dtype=np.int16)
        return np.round(np.concatenate(out) * 32767 * 0.9).astype(np.int16)


def write_wav(frames: np.ndarray, path: str | Path, rate: int = SAMPLE_RATE) -> Path:
    """Write ``(N, 2)`` int16 frames as a stereo 16-bit WAV file."""
    path = Path(path)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(np.ascontiguousarray(frames, dtype="<i2").tobytes())
    return path


def render(cues: Sequence[HapticCue], path: str | Path, tick_s: float = 0.1,
           rate: int = SAMPLE_RATE) -> Path:
    """Render cues as sound (``tick_s`` seconds each) into a stereo 16-bit WAV file.

    Args:
        cues: the cues, in order.
        path: the WAV file to write.
        tick_s: seconds per cue.
        rate: samples per second.

    Returns:
        The path written.
    """
    return write_wav(ToneSynth(tick_s, rate).frames(cues), path, rate)


class AudioBackend:
    """Renders cues as a tone: to ``aplay`` live (``stream``), and to a WAV file on close.

    Args:
        tick_s: seconds of sound per cue.
        wav_dir: folder for the session's WAV file (empty: a temporary folder).
        stream: play live through ``aplay`` when it is installed.
        notify: called once with a catalogue key when streaming is not possible.
    """

    name = "audio"

    def __init__(self, tick_s: float, wav_dir: str = "", stream: bool = False,
                 notify: Notify | None = None) -> None:
        self.synth = ToneSynth(tick_s)
        self.wav_dir = wav_dir
        self.cues: list[HapticCue] = []
        self.path: Path | None = None
        self._player: subprocess.Popen[bytes] | None = None
        if stream:
            aplay = shutil.which("aplay")
            if aplay is None:
                log.info("aplay not found; haptic sound goes to a WAV file only")
                if notify:
                    notify("haptics.no_aplay")
            else:
                self._player = subprocess.Popen(
                    [aplay, "-q", "-t", "raw", "-f", "S16_LE", "-c", "2", "-r",
                     str(SAMPLE_RATE)], stdin=subprocess.PIPE, stderr=subprocess.DEVNULL)

    def send(self, cue: HapticCue, t: float | None = None) -> None:
        """Keep the cue; play it now when streaming."""
        self.cues.append(cue)
        if self._player is not None and self._player.stdin is not None:
            try:
                self._player.stdin.write(self.synth.frames([cue]).astype("<i2").tobytes())
                self._player.stdin.flush()
            except OSError:
                log.warning("aplay stopped; haptic sound goes to a WAV file only")
                self._player = None

    def close(self) -> None:
        """Stop streaming and write every cue so far to ``wav_dir``/haptics-<time>.wav."""
        if self._player is not None:
            if self._player.stdin is not None:
                self._player.stdin.close()
            self._player.wait(timeout=5)
            self._player = None
        folder = Path(self.wav_dir) if self.wav_dir else Path(tempfile.mkdtemp(
            prefix="guidedog-haptics-"))
        folder.mkdir(parents=True, exist_ok=True)
        self.path = render(self.cues, folder / f"haptics-{time.strftime('%Y%m%d-%H%M%S')}.wav",
                           self.synth.tick_s)


# -- evdev ----------------------------------------------------------------------------------


def ff_direction_and_level(cue: HapticCue) -> tuple[int, int]:
    """The Linux force-feedback direction (0..0xFFFF) and level (0..0x7FFF) of a cue.

    The force is the vector (pull to the left, resistance back toward the user). Linux
    directions: 0x0000 is "down" (toward the user), 0x4000 "left", 0x8000 "up", 0xC000 "right";
    so resistance alone is 0x0000, a pull left alone 0x4000, a pull right alone 0xC000.
    """
    magnitude = min(1.0, math.hypot(cue.pull, cue.resistance))
    angle = math.degrees(math.atan2(cue.pull, cue.resistance)) % 360.0
    direction = int(round(angle / 360.0 * 0x10000)) & 0xFFFF
    return direction, int(round(magnitude * FF_MAX_LEVEL))


class EvdevBackend:
    """A force-feedback joystick: one constant-force effect updated every tick.

    Args:
        device: an opened ``evdev.InputDevice`` with ``EV_FF`` / ``FF_CONSTANT``.
        evdev: the imported ``evdev`` module (passed in so that tests can give a stand-in).
        tick_s: the tick; each upload lasts a little longer than it, so the force fades when
            the cues stop.
        clock: seconds.
    """

    name = "evdev"

    def __init__(self, device: Any, evdev: Any, tick_s: float,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.device = device
        self.evdev = evdev
        self.length_ms = max(1, int(round(tick_s * 1000 * 3)))
        self.clock = clock
        self.effect_id: int | None = None
        self.sent: list[tuple[float, HapticCue]] = []

    def _effect(self, cue: HapticCue) -> Any:
        ff, ecodes = self.evdev.ff, self.evdev.ecodes
        direction, level = ff_direction_and_level(cue)
        effect = ff.Effect(ecodes.FF_CONSTANT, -1 if self.effect_id is None else self.effect_id,
                           direction, ff.Trigger(0, 0), ff.Replay(self.length_ms, 0),
                           ff.EffectType(ff_constant_effect=ff.Constant(
                               level, ff.Envelope(0, 0, 0, 0))))
        return effect

    def send(self, cue: HapticCue, t: float | None = None) -> None:
        """Upload the cue as the effect (new the first time, then updated) and play it."""
        effect = self._effect(cue)
        self.effect_id = int(self.device.upload_effect(effect))
        self.device.write(self.evdev.ecodes.EV_FF, self.effect_id, 1)
        self.sent.append((self.clock() if t is None else float(t), cue))

    def close(self) -> None:
        """Stop and erase the effect, close the device."""
        if self.effect_id is not None:
            try:
                self.device.write(self.evdev.ecodes.EV_FF, self.effect_id, 0)
                self.device.erase_effect(self.effect_id)
            except OSError:
                log.warning("could not erase the force-feedback effect")
            self.effect_id = None
        close = getattr(self.device, "close", None)
        if close:
            close()


def find_ff_device(evdev: Any) -> Any | None:
    """The first input device that reports ``EV_FF`` with ``FF_CONSTANT``, opened, or None."""
    ecodes = evdev.ecodes
    for path in evdev.list_devices():
        try:
            dev = evdev.InputDevice(path)
        except OSError:
            continue
        caps = dev.capabilities()
        if ecodes.FF_CONSTANT in caps.get(ecodes.EV_FF, []):
            return dev
        dev.close()
    return None


def open_evdev(tick_s: float, notify: Notify | None = None,
               importer: Callable[[], Any] | None = None) -> EvdevBackend | None:
    """The evdev backend on the first force-feedback device, or None (said once).

    Args:
        tick_s: the tick.
        notify: called with ``haptics.evdev_missing`` or ``haptics.no_device``.
        importer: returns the ``evdev`` module (default: import it).

    Returns:
        The backend, or None when python-evdev is missing or no device has force feedback.
    """
    def default_import() -> Any:
        import evdev

        return evdev

    try:
        evdev = (importer or default_import)()
    except ImportError:
        log.info("python-evdev is not installed; haptic cues go to the log")
        if notify:
            notify("haptics.evdev_missing")
        return None
    try:
        device = find_ff_device(evdev)
    except OSError:
        device = None
    if device is None:
        log.info("no force-feedback input device found; haptic cues go to the log")
        if notify:
            notify("haptics.no_device")
        return None
    return EvdevBackend(device, evdev, tick_s)


def make_backend(cfg: HapticsConfig, notify: Notify | None = None, stream: bool = False,
                 importer: Callable[[], Any] | None = None) -> HapticBackend:
    """The backend the ``haptics`` configuration names (``evdev`` falls back to ``log``).

    Args:
        cfg: the ``haptics`` configuration.
        notify: called once with a message-catalogue key (``haptics.*``) when the chosen
            backend cannot work and another is used; the console says it.
        stream: for ``audio``, play live through ``aplay`` when present.
        importer: for ``evdev``, returns the module (tests).

    Returns:
        The backend.
    """
    if cfg.backend == "evdev":
        backend = open_evdev(cfg.tick_s, notify, importer)
        return backend if backend is not None else LogBackend()
    if cfg.backend == "audio":
        return AudioBackend(cfg.tick_s, cfg.wav_dir, stream=stream, notify=notify)
    if cfg.backend == "log":
        return LogBackend()
    return NoneBackend()
