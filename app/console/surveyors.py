"""Where the console's scene models come from: a source analysed, or models given.

A :class:`Surveyor` takes one scan and analyses it into a scene model. :class:`SourceSurveyor`
does it for a SOURCE (``app.sources``): a scene file is simulated from the walking user's pose
(so the arrow keys can move the user), a cloud file is read, ``scanner`` scans live.
:class:`ModelSurveyor` hands out ready-made models (saved ones, or hand-made ones in tests).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from app.config import Config
from app.console.walk import Walker
from app.sources import Scan, acquire, resolve_path, source_kind

Progress = Callable[[int], None]


@dataclass(frozen=True)
class Survey:
    """One analysed scan: the scene model, the raw point count, and how long it all took;
    ``cloud``, the raw points (sensor frame) when the surveyor keeps them (continuous mode
    registers a scan of a source that does not walk to the one before)."""

    model: dict[str, Any]
    points: int
    duration_ms: float
    cloud: Any = None


class Surveyor(Protocol):
    """Takes and analyses scans for the console.

    Attributes:
        kind: ``scene``, ``file``, ``scanner`` or ``model``.
        name: what to call the source when telling the user.
        walker: the walking user for a simulated scene, else None.
    """

    kind: str
    name: str
    walker: Walker | None

    def survey(self, seed: int, progress: Progress | None = None) -> Survey:
        """Take one scan and analyse it.

        Args:
            seed: the simulated noise's seed.
            progress: called with the raw point count once the scan is taken.

        Raises:
            DeviceError: the scanner did not answer or went away.
        """
        ...


class SourceSurveyor:
    """Scans from a SOURCE argument and analyses with the configured pipeline.

    Args:
        source: a scene file, a cloud file or ``scanner``.
        config: the configuration.

    Raises:
        InputError: the source is not a scene, a cloud file or ``scanner``; SceneError: the
            scene file is bad.
    """

    def __init__(self, source: str, config: Config) -> None:
        self.config = config
        self.source = source
        self.kind = source_kind(source)
        self.walker: Walker | None = None
        self.on_sweep: Callable[[float], None] | None = None
        """Called with 0.25, 0.5 and 0.75 during a live sweep (the console says them)."""
        self.stem = ""
        """A scene file's name without ``.yaml`` (its translations are keyed by it)."""
        self.description = ""
        """A scene's description, said when it is loaded (``scene-format.md``)."""
        if self.kind == "scene":
            from app.sim.simulator import Simulator

            sim = Simulator.from_scene_file(resolve_path(source), config)
            self.walker = Walker(sim, config.console.body_radius_m)
            self.name = sim.scene.name
            self.stem = resolve_path(source).stem
            self.description = sim.scene.description
        elif self.kind == "file":
            self.name = resolve_path(source).name
        elif self.kind == "emulator":
            self.name = source.partition(":")[2]      # emulator:SCENE: the scene
        else:
            if not config.sources.laser_port or not config.sources.servo_port:
                from app.errors import InputError

                raise InputError("scanner: no ports configured; expected sources.laser_port "
                                 "and sources.servo_port in the configuration (see guidedog "
                                 "devices)")
            self.name = config.sources.laser_port

    def survey(self, seed: int, progress: Progress | None = None) -> Survey:
        """Scan (simulated from the user's pose, read, or live), then analyse."""
        from app.understanding import understand

        t0 = time.perf_counter()
        if self.walker is not None:
            cloud = self.walker.scan(seed=seed)
            points, source = cloud.points, {"kind": "scene", "name": self.name}
            load_ms = (time.perf_counter() - t0) * 1000.0
            gravity, forward = Scan(points, None, source, load_ms).frame(self.config)
        else:
            scan = acquire(self.source, self.config, seed=seed, progress=self.on_sweep)
            points, source, load_ms = scan.points, scan.source, scan.load_ms
            gravity, forward = scan.frame(self.config)
        if progress is not None:
            progress(len(points))
        result = understand(points, self.config.analysis, source=source, load_ms=load_ms,
                            gravity=gravity, forward=forward)
        return Survey(result.model, len(points), (time.perf_counter() - t0) * 1000.0,
                      cloud=points if self.walker is None else None)


class ModelSurveyor:
    """Ready-made scene models, one a scan, in turn; the last one repeats.

    Args:
        models: scene-model dicts (``scene-model.md``).
        name: what to call the source.
        walker: an optional walking user (the models do not change with the pose).
        fail: optional exceptions to raise instead, scan by scan (None: no failure), to
            rehearse a scanner that goes away.
    """

    kind = "model"

    def __init__(self, models: Sequence[dict[str, Any]], name: str = "model", *,
                 walker: Walker | None = None,
                 fail: Sequence[BaseException | None] = ()) -> None:
        if not models:
            raise ValueError("ModelSurveyor needs at least one model")
        self.models = list(models)
        self.name = name
        self.walker = walker
        self._fail = list(fail)
        self.count = 0

    def survey(self, seed: int, progress: Progress | None = None) -> Survey:
        """The next model."""
        if self._fail:
            exc = self._fail.pop(0)
            if exc is not None:
                raise exc
        model = self.models[min(self.count, len(self.models) - 1)]
        self.count += 1
        points = int((model.get("source") or {}).get("points", 0))
        if progress is not None:
            progress(points)
        return Survey(model, points, 0.0)
