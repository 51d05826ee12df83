"""Output files, checked before any work and written all together or not at all.

Every command that writes files builds one :class:`Outputs` from its output flags and its
input files *before* it starts: an output that is an input (the same file by inode, through a
link or another name), the same file as another output, a folder, a device or pipe, or a file
in a missing or unwritable folder is refused with :class:`~app.errors.InputError` (exit 2) and
one line. Then :meth:`Outputs.writing` hands out temporary names next to each output; when the
block ends without an error they are all renamed into place, and on any error they are all
removed, so a failed ``--map`` leaves no ``--out`` behind and no partial file is ever seen
under the requested name. :func:`check_log_path` checks an append-only log the same way.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from app.errors import InputError

#: Written to standard output instead of a file (``--csv -``).
STDOUT = "-"


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        info = path.stat()
    except OSError:
        return None
    return info.st_dev, info.st_ino


def _same(a: Path, b: Path) -> bool:
    ida, idb = _identity(a), _identity(b)
    if ida is not None and ida == idb:
        return True
    return os.path.abspath(a) == os.path.abspath(b)


def check_output_path(flag: str, path: str | Path, inputs: Iterable[str | Path] = ()) -> Path:
    """Check that ``path`` can be written as a new regular file and is none of ``inputs``.

    Args:
        flag: the flag that named it, for the message ("--out").
        path: the output file.
        inputs: files the command reads (a scene, a cloud, a script, logs).

    Returns:
        ``path`` as a Path.

    Raises:
        InputError: a folder, a pipe or device, a missing or unwritable folder, or an input.
    """
    p = Path(path)
    if not p.name or str(path).endswith(os.sep):
        raise InputError(f"{flag} {path}: a folder name; expected a file name")
    for source in inputs:
        if source is not None and _same(p, Path(source)):
            raise InputError(f"{flag} {path}: is the input {source}; expected another file "
                             "name (the input is never overwritten)")
    try:
        info = p.stat()
    except FileNotFoundError:
        info = None
    except OSError as exc:
        raise InputError(f"{flag} {path}: cannot write there ({exc.strerror})") from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise InputError(f"{flag} {path}: is a folder; expected a file name")
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise InputError(f"{flag} {path}: not a regular file (a device or a pipe); expected a "
                         "file name")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(f"{flag} {path}: the folder {folder} does not exist; expected a file "
                         "in an existing folder (none is created)")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{flag} {path}: the folder {folder} is not writable")
    return p


def check_log_path(flag: str, path: str | Path, inputs: Iterable[str | Path] = ()) -> Path:
    """Check an append-only log: like :func:`check_output_path`, and an existing log must be
    a writable regular file (it is appended to, never replaced).

    Raises:
        InputError: as :func:`check_output_path`, or an existing file that cannot be written.
    """
    p = check_output_path(flag, path, inputs)
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(f"{flag} {path}: cannot append to it (not writable)")
    return p


class Outputs:
    """A command's output files, checked together; written with :meth:`writing`.

    Args:
        outputs: flag -> path (None or absent: not asked for; ``-``: standard output, not
            checked).
        inputs: the files the command reads.

    Raises:
        InputError: a path :func:`check_output_path` refuses, or two outputs that are the
            same file.
    """

    def __init__(self, outputs: Mapping[str, str | Path | None],
                 inputs: Iterable[str | Path | None] = ()) -> None:
        ins = [Path(i) for i in inputs if i is not None and str(i) != STDOUT]
        self.paths: dict[str, Path] = {}
        for flag, path in outputs.items():
            if path is None or str(path) == STDOUT:
                continue
            p = check_output_path(flag, path, ins)
            for other_flag, other in self.paths.items():
                if _same(p, other):
                    raise InputError(f"{flag} {path}: the same file as {other_flag} {other}; "
                                     "expected two different file names")
            self.paths[flag] = p

    def __contains__(self, flag: str) -> bool:
        return flag in self.paths

    @contextmanager
    def writing(self) -> Iterator[dict[str, Path]]:
        """Temporary names (flag -> path, same folder and extension) to write to.

        On a clean exit every temporary file that exists is renamed to its output; on an
        error (or a missing temporary file) none is, and every one is removed.

        Raises:
            InputError: a rename failed (the message names the output).
        """
        temps = {flag: p.with_name(f".{p.name}.{os.getpid()}.part{p.suffix}")
                 for flag, p in self.paths.items()}
        try:
            yield temps
            for flag, tmp in temps.items():
                if not tmp.exists():
                    raise InputError(f"{flag} {self.paths[flag]}: nothing was written")
            for flag, tmp in temps.items():
                try:
                    os.replace(tmp, self.paths[flag])
                except OSError as exc:
                    raise InputError(f"{flag} {self.paths[flag]}: cannot write it "
                                     f"({exc.strerror})") from None
        finally:
            for tmp in temps.values():
                try:
                    tmp.unlink()
                except OSError:
                    pass


def input_files(args: object, *names: str) -> list[str]:
    """The files a command reads: its arguments ``names`` that name existing files, and the
    ``--config`` file (never to be overwritten by an output)."""
    found = []
    for name in (*names, "config"):
        value = getattr(args, name, None)
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, str) and v != STDOUT and os.path.exists(v):
                found.append(v)
    return found


def write_text(flag: str, path: Path, text: str) -> None:
    """Write ``text`` to ``path`` (a temporary name), one clear line if it fails.

    Raises:
        InputError: the disk is full, or another write error (the flag named).
    """
    try:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputError(f"{flag}: cannot write it ({exc.strerror})") from None
