"""Typed errors, each with the exit status of ``cli.md``.

Every error a user can cause carries one clear line: what was wrong, where, and what was
expected. The command line prints that line and exits with the error's ``exit_code``.
"""

from __future__ import annotations


class GuidedogError(Exception):
    """Base of every error guidedog reports to the user (exit status 1)."""

    exit_code = 1


class InputError(GuidedogError):
    """The input or the command line was wrong (exit status 2)."""

    exit_code = 2


class ConfigError(InputError):
    """A configuration file or flag has an unknown key, a wrong type or a value out of range."""


class SceneError(InputError):
    """A scene file is malformed or describes impossible geometry."""


class CloudError(InputError):
    """A cloud file is missing, empty, truncated, non-numeric or absurdly large."""


class DeviceError(GuidedogError):
    """A device did not answer or went away (exit status 3)."""

    exit_code = 3
