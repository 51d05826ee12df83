"""Typed device errors; every one is a :class:`~app.errors.DeviceError` (exit status 3)."""

from __future__ import annotations

from app.errors import DeviceError


class DeviceUnavailable(DeviceError):
    """The device cannot be opened, or it went away (unplugged, port closed)."""


class DeviceTimeout(DeviceError):
    """The device did not answer, or stopped answering, within the timeout."""


class ProtocolError(DeviceError):
    """The device answered something the protocol does not allow (bad checksum, bad framing)."""


class DeviceStatusError(DeviceError):
    """The device answered correctly but reported an error status.

    Attributes:
        status: the device's status (a SCIP status string, or Dynamixel error bits).
    """

    def __init__(self, message: str, status: str | int = "") -> None:
        super().__init__(message)
        self.status = status


class ServoFault(DeviceStatusError):
    """The servo's status packet carried error bits (``status`` is the error byte)."""


class ServoOverload(ServoFault):
    """Overload (bit 5): the load cannot be held with the set torque."""


class ServoOverheating(ServoFault):
    """Overheating (bit 2): the internal temperature is above the limit."""


class ServoAngleLimit(ServoFault):
    """Angle limit (bit 1): a goal outside the CW/CCW angle limits."""


class ServoVoltage(ServoFault):
    """Input voltage (bit 0): the supply is outside the voltage limits."""


class WrongDevice(DeviceError):
    """Something answered, but it is not the device expected (model number, product)."""
