"""Where guidedog's files are: the bundled data, the user's own data, settings and logs.

The bundled data (``config/default.yaml``, ``voices/``, ``scenes/``, ``trials/``) is part of
the package, at ``app/data/`` (links to the repository's top-level folders in a checkout,
copies in a wheel), and is found through :mod:`importlib.resources`, so an installed
``guidedog`` starts from any folder. The user's own files follow the XDG base directories:

- settings: ``$XDG_CONFIG_HOME/guidedog/config.yaml`` (default ``~/.config``);
- their own voices and scenes: ``$XDG_DATA_HOME/guidedog/voices|scenes|trials``
  (default ``~/.local/share``);
- session and trial logs: ``$XDG_STATE_HOME/guidedog/logs`` (default ``~/.local/state``).

A NAME (``office``) is looked up among the bundled files first, then the user's own; anything
else is a path.
"""

from __future__ import annotations

import datetime as dt
import os
from importlib import resources
from pathlib import Path
from typing import Literal

Kind = Literal["config", "voices", "scenes", "trials"]
KINDS: tuple[Kind, ...] = ("config", "voices", "scenes", "trials")
APP_NAME = "guidedog"
SUFFIXES = (".yaml", ".yml")


def bundled(kind: Kind) -> Path:
    """The bundled folder of ``kind`` inside the installed package."""
    return Path(str(resources.files("app").joinpath("data", kind)))


def _xdg(variable: str, fallback: str) -> Path:
    """An XDG base directory: ``$variable`` when it is an absolute path, else ``~/fallback``
    (the specification ignores relative values)."""
    value = os.environ.get(variable, "")
    if value and Path(value).is_absolute():
        return Path(value)
    return Path.home() / fallback


def user_config_file() -> Path:
    """The user's settings file, ``$XDG_CONFIG_HOME/guidedog/config.yaml``."""
    return _xdg("XDG_CONFIG_HOME", ".config") / APP_NAME / "config.yaml"


def user_data(kind: Kind) -> Path:
    """The user's own folder of ``kind``, ``$XDG_DATA_HOME/guidedog/KIND``."""
    return _xdg("XDG_DATA_HOME", ".local/share") / APP_NAME / kind


def logs_dir() -> Path:
    """The default folder of session and trial logs, ``$XDG_STATE_HOME/guidedog/logs``."""
    return _xdg("XDG_STATE_HOME", ".local/state") / APP_NAME / "logs"


def log_folder(configured: str) -> Path:
    """The folder of session and trial logs: ``configured`` (``trial.log_dir``) when it is
    set, else :func:`logs_dir`."""
    return Path(configured).expanduser() if configured else logs_dir()


def stamped_log(configured: str, *parts: str) -> Path:
    """A new log's path in :func:`log_folder`: ``PART-PART-YYYYMMDDTHHMMSS.jsonl`` (UTC)."""
    stamp = dt.datetime.now(dt.UTC).strftime("%Y%m%dT%H%M%S")
    return log_folder(configured) / ("-".join([*parts, stamp]) + ".jsonl")


def folders(kind: Kind) -> tuple[Path, Path]:
    """Where NAMEs of ``kind`` are looked up, in order: the bundled folder, the user's."""
    return bundled(kind), user_data(kind)


def is_file(path: Path) -> bool:
    """Whether ``path`` is a regular file; a folder that cannot be read (no permission) is
    no file, never an error."""
    try:
        return path.is_file()
    except OSError:
        return False


def is_name(text: str) -> bool:
    """Whether ``text`` is a bare NAME (``office``): no folder, no suffix, not hidden."""
    return bool(text) and "/" not in text and os.sep not in text and not text.startswith(".") \
        and Path(text).suffix == ""


def find(kind: Kind, text: str) -> Path | None:
    """The file a NAME or a path means, or None when there is none.

    A NAME (``office``) is ``office.yaml`` in the bundled folder, then in the user's; a file
    name (``office.yaml``) is that file where it is given, then in the same two folders; a
    relative path that starts with the folder's name (``scenes/office.yaml``, as the
    repository writes them) is also looked up in the two folders. Any other path is itself.
    """
    given = Path(text).expanduser()
    if is_name(text):
        candidates = [folder / f"{text}{s}" for folder in folders(kind) for s in SUFFIXES]
        candidates.append(given)
    else:
        candidates = [given]
        parts = given.parts
        if not given.is_absolute() and len(parts) == 1:
            candidates += [folder / parts[0] for folder in folders(kind)]
        elif not given.is_absolute() and len(parts) > 1 and parts[0] == kind:
            candidates += [folder.joinpath(*parts[1:]) for folder in folders(kind)]
    return next((c for c in candidates if is_file(c)), None)


def names(kind: Kind) -> dict[str, Path]:
    """Every NAME of ``kind`` and its file, sorted: the bundled ones, then the user's own
    (a user's file of the same name as a bundled one is not listed: the bundled one wins)."""
    found: dict[str, Path] = {}
    for folder in folders(kind):
        try:
            paths = sorted(folder.iterdir()) if folder.is_dir() else []
        except OSError:             # a folder of the user's that cannot be read: none there
            paths = []
        for path in paths:
            if path.suffix in SUFFIXES and is_file(path) and not path.name.startswith("."):
                found.setdefault(path.stem, path)
    return dict(sorted(found.items()))
