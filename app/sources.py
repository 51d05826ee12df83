"""Where a scan comes from: a scene (simulated), a cloud file, the scanner or its emulator.

Every front end turns its SOURCE argument into a :class:`Scan` here, so live, simulated and
recorded scans enter the analysis at the same place. Each kind of source is one class with the
:class:`Source` protocol, listed in :data:`SOURCES`; the first whose :meth:`Source.matches`
accepts the argument (by suffix, by scheme such as ``emulator:``, or by word) takes the scan.
A new sensor is one such class, added to the list.

A scene may be given by NAME (``office``: a bundled scene, then one of the user's own in
``$XDG_DATA_HOME/guidedog/scenes``) as well as by path (:func:`app.resources.find`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from app import resources
from app.cloud_io import FORMATS, read_cloud
from app.config import Config
from app.errors import InputError

SCENE_SUFFIXES = resources.SUFFIXES
EMULATOR_SCHEME = "emulator:"
EMULATOR_TIME_SCALE = 10.0
"""How many times faster than real time the ``emulator:`` source's devices run."""

Progress = Callable[[float], None]


@dataclass(frozen=True)
class Scan:
    """One scan.

    Attributes:
        points: (N, 3) points in the sensor frame, metres.
        labels: what each point hit (simulated scans), else None.
        source: the model's ``source`` entry (``kind`` and ``name``).
        load_ms: how long the scan took to get.
        gravity: gravity (pointing down) in the sensor frame when the source knows it (a scene
            or a mount), else None: the analysis then finds "up" itself.
        forward: the way the user faces in the sensor frame when the source knows it, else
            None: the sensor's x axis.
    """

    points: np.ndarray
    labels: np.ndarray | None
    source: dict
    load_ms: float
    gravity: np.ndarray | None = None
    forward: np.ndarray | None = None

    def frame(self, config: Config, gravity: np.ndarray | None = None,
              forward: np.ndarray | None = None) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Gravity and forward to analyse this scan with: the given ones (command-line flags),
        else the configuration's (``analysis.gravity``, ``analysis.forward``; zero means not
        given), else the source's own (a scene or the scanner's mount), else None."""
        out = []
        for name, given in (("gravity", gravity), ("forward", forward)):
            vec = given
            if vec is None and any(getattr(config.analysis, name)):
                vec = np.asarray(getattr(config.analysis, name), dtype=np.float64)
            if vec is None and getattr(self, name) is not None:
                vec = np.asarray(getattr(self, name), dtype=np.float64)
            out.append(vec)
        return out[0], out[1]


class Source(Protocol):
    """One kind of source: what it accepts and how it scans."""

    kind: str
    """The model's ``source.kind``: ``scene``, ``file``, ``scanner``, ``emulator``."""

    def matches(self, text: str) -> bool:
        """Whether the SOURCE argument ``text`` is one of this kind."""
        ...

    def acquire(self, text: str, config: Config, seed: int | None,
                progress: Progress | None) -> Scan:
        """Take one scan from ``text`` (see :func:`acquire`)."""
        ...


def resolve_path(name: str) -> Path:
    """The file a scene NAME or a path means (:func:`app.resources.find`); the path as given
    when there is none, for the reader to say so."""
    return resources.find("scenes", name) or Path(name)


def _scene_name(text: str) -> bool:
    return resources.is_name(text) and text != "scanner" \
        and resources.find("scenes", text) is not None


def _elapsed_ms(t0: float) -> float:
    return (time.perf_counter() - t0) * 1000.0


class SceneSource:
    """A scene file (``.yaml``) or a scene NAME, simulated."""

    kind = "scene"

    def matches(self, text: str) -> bool:
        """A ``.yaml`` or ``.yml`` file, or the NAME of a bundled or user scene."""
        return Path(text).suffix.lower() in SCENE_SUFFIXES or _scene_name(text)

    def acquire(self, text: str, config: Config, seed: int | None,
                progress: Progress | None) -> Scan:
        """The simulated scan of the scene from its scanner pose."""
        from app.sim.simulator import Simulator

        t0 = time.perf_counter()
        sim = Simulator.from_scene_file(resolve_path(text), config)
        cloud = sim.scan(seed=config.analysis.seed if seed is None else seed)
        return Scan(cloud.points, cloud.labels, {"kind": "scene", "name": sim.scene.name},
                    _elapsed_ms(t0))


class CloudFileSource:
    """A recorded cloud file (``.ply .pcd .xyz .npy``)."""

    kind = "file"

    def matches(self, text: str) -> bool:
        """A file name with a cloud suffix."""
        return Path(text).suffix.lower() in FORMATS

    def acquire(self, text: str, config: Config, seed: int | None,
                progress: Progress | None) -> Scan:
        """The cloud as read."""
        t0 = time.perf_counter()
        path = Path(text)
        points = read_cloud(path)
        return Scan(points, None, {"kind": "file", "name": path.name}, _elapsed_ms(t0))


def _sweep(config: Config, progress: Progress | None) -> np.ndarray:
    """One spinning sweep of the configured devices, assembled into sensor-frame points."""
    from app.hardware.sweep import sweep_once  # the hardware path, imported only when used
    from app.scan.lines import assemble

    return assemble(sweep_once(config, progress=progress), config.scanner).points


class ScannerSource:
    """The real scanner on the configured ports (``sources.laser_port``, ``servo_port``)."""

    kind = "scanner"

    def matches(self, text: str) -> bool:
        """The word ``scanner``."""
        return text == "scanner"

    def acquire(self, text: str, config: Config, seed: int | None,
                progress: Progress | None) -> Scan:
        """One live sweep.

        Raises:
            InputError: no ports configured; DeviceError: a device did not answer.
        """
        if not config.sources.laser_port or not config.sources.servo_port:
            raise InputError("scanner: no ports configured; expected sources.laser_port and "
                             "sources.servo_port in the configuration (see guidedog devices)")
        t0 = time.perf_counter()
        points = _sweep(config, progress)
        return Scan(points, None, {"kind": "scanner", "name": config.sources.laser_port},
                    _elapsed_ms(t0))


class EmulatorSource:
    """``emulator:SCENE``: the byte-level emulators of the laser and the servo, backed by a
    scene, swept through the real drivers (the hardware path without hardware), with the
    devices' time running :data:`EMULATOR_TIME_SCALE` times faster."""

    kind = "emulator"

    def matches(self, text: str) -> bool:
        """``emulator:`` followed by a scene NAME or file."""
        return text.startswith(EMULATOR_SCHEME)

    def acquire(self, text: str, config: Config, seed: int | None,
                progress: Progress | None) -> Scan:
        """One sweep of the emulated devices.

        Raises:
            InputError: no scene after ``emulator:``, or a bad scene.
        """
        from app.hardware.emulate.rig import EmulatedRig
        from app.sim.simulator import Simulator

        scene = text[len(EMULATOR_SCHEME):]
        if not scene:
            raise InputError(f"{text}: expected a scene after {EMULATOR_SCHEME}, e.g. "
                             f"{EMULATOR_SCHEME}office")
        t0 = time.perf_counter()
        sim = Simulator.from_scene_file(resolve_path(scene), config)
        noise_seed = config.analysis.seed if seed is None else seed
        rig = EmulatedRig(config.scanner, sim, (), EMULATOR_TIME_SCALE,
                          servo_id=config.sources.servo_id, seed=noise_seed)
        rig.start()
        try:
            ports = dataclasses.replace(config.sources, laser_port=rig.laser_path,
                                        servo_port=rig.servo_path)
            points = _sweep(dataclasses.replace(config, sources=ports), progress)
        finally:
            rig.stop()
        return Scan(points, None, {"kind": "emulator", "name": sim.scene.name},
                    _elapsed_ms(t0))


SOURCES: tuple[Source, ...] = (ScannerSource(), EmulatorSource(), SceneSource(),
                               CloudFileSource())
"""Every kind of source, in the order they are tried."""


def find_source(text: str) -> Source:
    """The kind of source that takes the SOURCE argument ``text``.

    Raises:
        InputError: none does.
    """
    for source in SOURCES:
        if source.matches(text):
            return source
    raise InputError(f"{text}: not a source; expected a scene file (.yaml) or a scene NAME "
                     "(see guidedog scenes), a cloud file (" + ", ".join(FORMATS) + "), "
                     f"{EMULATOR_SCHEME}SCENE or the word scanner")


def source_kind(source: str) -> str:
    """``scanner``, ``emulator``, ``scene`` or ``file`` for a SOURCE argument (InputError
    otherwise)."""
    return find_source(source).kind


def default_source(config: Config) -> str:
    """The configured default scene, as a path."""
    return str(resolve_path(config.sources.default_scene))


def acquire(source: str, config: Config, seed: int | None = None,
            progress: Progress | None = None) -> Scan:
    """Take one scan from ``source``.

    Args:
        source: a scene NAME or file, a cloud file, ``emulator:SCENE`` or ``scanner``.
        config: the configuration (scanner geometry, ports).
        seed: the simulated noise's seed (default: ``analysis.seed``).
        progress: called with 0.25, 0.5 and 0.75 during a live sweep.

    Raises:
        InputError: a bad source or file; DeviceError: the scanner did not answer.
    """
    return find_source(source).acquire(source, config, seed, progress)
