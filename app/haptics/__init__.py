"""The haptic channel: cues from the floor map and the heading, and the backends they go to.

``cues`` is pure logic; ``backends`` holds the devices (python-evdev is imported only when the
``evdev`` backend is made).
"""

from app.haptics.backends import (
                                  AudioBackend,
                                  EvdevBackend,
                                  HapticBackend,
                                  LogBackend,
                                  NoneBackend,
                                  make_backend,
                                  render,
)
from app.haptics.cues import HapticCue, HapticField

__all__ = ["AudioBackend", "EvdevBackend", "HapticBackend", "HapticCue", "HapticField",
           "LogBackend", "NoneBackend", "make_backend", "render"]
