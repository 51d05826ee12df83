"""Reading a YAML file a user wrote: one clear error line for every way it can be wrong.

The reader trusts nothing: only a regular file is opened (a FIFO or a device would hang or
never end), at most :data:`MAX_BYTES` of it; the document may hold at most :data:`MAX_NODES`
nodes, counting every alias as the whole node it repeats (so an alias bomb is refused before
it is built), at most :data:`MAX_ALIASES` aliases, none of them recursive, and nest at most
:data:`MAX_DEPTH` levels. Messages quote at most a short prefix of a value (:func:`short`).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, SequenceNode

from app.errors import InputError

MAX_BYTES = 1024 * 1024      # a configuration, scene or trial script is a few kilobytes
MAX_NODES = 100_000          # scalars, lists and mappings, aliases counted in full
MAX_ALIASES = 100
MAX_DEPTH = 50               # nested lists and mappings
QUOTE_CHARS = 40             # the longest part of a value quoted in a message


def short(value: Any, limit: int = QUOTE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters (with "..."), on one line.

    Containers are summarised before ``repr`` so a huge value is never formatted whole.
    """
    if isinstance(value, (list, tuple, dict, set)) and len(value) > limit:
        return f"a {type(value).__name__} of {len(value):,} items"
    text = repr(value) if not isinstance(value, str) or len(value) <= 4 * limit \
        else repr(value[:limit + 1])
    text = text.replace("\n", "\\n")
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _Refused(yaml.YAMLError):
    """The document is too big, too deep or abuses aliases (the message says which)."""

    def __init__(self, problem: str, mark: Any) -> None:
        super().__init__(problem)
        self.problem = problem
        self.problem_mark = mark


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader that counts nodes, depth and aliases while it composes."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._sizes: dict[int, int] = {}
        self._total = 0
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            target = self.anchors.get(event.anchor)
            if target is not None:
                self._aliases += 1
                if self._aliases > MAX_ALIASES:
                    raise _Refused(f"more than {MAX_ALIASES} aliases", event.start_mark)
                size = self._sizes.get(id(target))
                if size is None:
                    raise _Refused(f"the alias *{event.anchor[:QUOTE_CHARS]} is recursive",
                                   event.start_mark)
                self._count(size, event.start_mark)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(f"nested more than {MAX_DEPTH} levels deep",
                           self.peek_event().start_mark)
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        if isinstance(node, SequenceNode):
            size = 1 + sum(self._sizes.get(id(n), 1) for n in node.value)
        elif isinstance(node, MappingNode):
            size = 1 + sum(self._sizes.get(id(k), 1) + self._sizes.get(id(v), 1)
                           for k, v in node.value)
        else:
            size = 1
        self._sizes[id(node)] = size
        self._count(1, node.start_mark if node is not None else None)
        return node

    def _count(self, n: int, mark: Any) -> None:
        self._total += n
        if self._total > MAX_NODES:
            raise _Refused(f"more than {MAX_NODES:,} values (aliases counted in full)", mark)


def _read_text(path: Path, where: str, error: type[InputError], what: str,
               expected: str) -> str:
    """The file's text; only a regular file of at most MAX_BYTES (never blocks on a FIFO)."""
    data = read_regular_file(path, error, where=where, what=what, expected=expected,
                             max_bytes=MAX_BYTES)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{where}: not a text file; expected {expected}") from None


def read_regular_file(path: Path, error: type[InputError], *, where: str, what: str,
                      expected: str, max_bytes: int) -> bytes:
    """The bytes of a regular file of at most ``max_bytes``, without ever blocking.

    A FIFO, a device or a folder is refused before a byte is read (opening is non-blocking),
    and so is a file larger than ``max_bytes``.

    Raises:
        error: missing, a folder, not a regular file, too large or unreadable (one line).
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise error(f"{where}: no such {what} file; expected {expected}") from None
    except IsADirectoryError:
        raise error(f"{where}: a folder, not a file; expected {expected}") from None
    except OSError as exc:
        raise error(f"{where}: cannot read it ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(f"{where}: a folder, not a file; expected {expected}")
        if not stat.S_ISREG(info.st_mode):
            raise error(f"{where}: not a regular file (a pipe or a device); expected "
                        f"{expected}")
        if info.st_size > max_bytes:
            raise error(f"{where}: {info.st_size:,} bytes is too large; expected at most "
                        f"{max_bytes:,} bytes of {expected}")
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"{where}: cannot read it ({exc.strerror})") from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        raise error(f"{where}: more than {max_bytes:,} bytes; expected at most "
                    f"{max_bytes:,} bytes of {expected}")
    return data


def parse_yaml(text: str, where: str, error: type[InputError], *, expected: str) -> Any:
    """Parse YAML text with the bounds of this module (one line for any error).

    Raises:
        error: not valid YAML, or too big, too deep or an alias abused (with line, column).
    """
    loader = _BoundedLoader(text)
    try:
        return loader.get_single_data()
    except _Refused as exc:
        mark = exc.problem_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise error(f"{where}: refused{at}: {exc.problem}; expected {expected}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise error(f"{where}: not valid YAML{at}; expected {expected}") from None
    except RecursionError:   # cannot happen below MAX_DEPTH; kept as the last guard
        raise error(f"{where}: nested too deep; expected {expected}") from None
    finally:
        loader.dispose()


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
        error: the file is missing, unreadable, not a regular file, too large, not text, not
            YAML, or too big, too deep or full of aliases once parsed (one line, with the
            line and column of a YAML error).
    """
    where = f"{prefix}{path}"
    text = _read_text(Path(path), where, error, what, expected)
    return parse_yaml(text, where, error, expected=expected)
