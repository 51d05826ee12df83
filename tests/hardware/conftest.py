"""Fixtures for the hardware tests: the configuration and emulated rigs on pseudo-terminals."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from app.config import Config, load_config
from app.hardware.emulate.rig import EmulatedRig

#: Emulated time runs this much faster in sweep tests (a 7.5 s sweep in about 0.4 s).
TIME_SCALE = 20.0


@pytest.fixture(scope="session")
def config() -> Config:
    return load_config()


def with_ports(config: Config, rig: EmulatedRig, timeout_s: float = 1.0) -> Config:
    """``config`` with the rig's two ports (and a timeout)."""
    sources = dataclasses.replace(config.sources, laser_port=rig.laser_path,
                                  servo_port=rig.servo_path, timeout_s=timeout_s)
    return dataclasses.replace(config, sources=sources)


@pytest.fixture
def make_rig(config: Config) -> Iterator[Callable[..., EmulatedRig]]:
    """Start emulated rigs (``make_rig(faults=[...], time_scale=...)``); all stopped after."""
    rigs: list[EmulatedRig] = []

    def make(**kwargs: Any) -> EmulatedRig:
        kwargs.setdefault("time_scale", TIME_SCALE)
        rig = EmulatedRig(config.scanner, **kwargs).start()
        rigs.append(rig)
        return rig

    yield make
    for rig in rigs:
        rig.stop()
