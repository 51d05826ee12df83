"""Reading a YAML file a user wrote: one clear error line for every way it can be wrong."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from app.errors import InputError


def read_yaml(path: Path, error: type[InputError], *, what: str, expected: str,
              prefix: str = "") -> Any:
    """Parse ``path`` as YAML.

    Args:
        path: the file.
        error: the error type to raise (ConfigError, SceneError, ...).
        what: what the file should be, for "no such ... file" ("configuration", "scene").
        expected: what a valid file holds, for the YAML error ("a scene mapping").
        prefix: put before the path in every message ("trial script ").

    Returns:
        The parsed document (None for an empty file).

    Raises:
        error: the file is missing, unreadable, not text or not YAML (one line, with the
            line and column of a YAML error).
    """
    where = f"{prefix}{path}"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{where}: no such {what} file; expected {expected}") from None
    except UnicodeDecodeError:
        raise error(f"{where}: not a text file; expected {expected}") from None
    except OSError as exc:
        raise error(f"{where}: cannot read it ({exc.strerror})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise error(f"{where}: not valid YAML{at}; expected {expected}") from None
