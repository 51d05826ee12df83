"""Whether the configured scanner answers: the default source's choice (``cli.md``)."""

from __future__ import annotations

from app.config import Config
from app.errors import DeviceError


def scanner_answers(config: Config, timeout_s: float = 0.5) -> bool:
    """True when a SCIP 2.0 laser answers on ``sources.laser_port`` and a servo on
    ``sources.servo_port``, each within ``timeout_s``."""
    from app.hardware.dynamixel import Ex106
    from app.hardware.hokuyo import Utm30lx

    src = config.sources
    if not src.laser_port or not src.servo_port:
        return False
    laser = Utm30lx(src.laser_port, src.laser_baudrate, timeout_s)
    servo = Ex106(src.servo_port, src.servo_baudrate, src.servo_id, timeout_s,
                  packet_timeout_ms=min(100.0, timeout_s * 1000.0))
    try:
        laser.open()
        servo.open()
        return True
    except DeviceError:
        return False
    finally:
        laser.close()
        servo.close()
