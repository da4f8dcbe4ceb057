"""Atomic file writes: every output is written to a temporary name beside it and
renamed into place, so a crash, ``kill -9`` or a full disk never leaves a partial file
under the final name (the previous file, if any, stays whole)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.core.errors import UserError


def partial_name(path: Path) -> Path:
    """The temporary name ``path`` is written under: a hidden file in the same folder
    ending in ``.partial`` (never the final name or suffix)."""
    return path.with_name(f".{path.name}.{os.getpid()}.partial")


def atomic_write(path: str | Path, write: Callable[[Path], Any]) -> Path:
    """Write ``path`` by calling ``write(tmp)`` on a temporary file, then renaming it.

    The data reach the disk (``fsync``) before the rename. An ``OSError`` (full disk,
    read-only folder) is a one-line ``UserError`` and leaves no file behind; the
    temporary file is removed whatever happens.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    tmp = partial_name(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as exc:
        raise write_error(path, exc) from None
    finally:
        tmp.unlink(missing_ok=True)
    return path


def write_error(path: Path, exc: OSError) -> UserError:
    """The one-line error of a write of ``path`` that failed with ``exc``."""
    return UserError(f"cannot write {path}: {exc.strerror or exc}; free some space, "
                     "make the folder writable or choose another path")  # fmt: skip


def write_text(path: str | Path, text: str) -> Path:
    """``atomic_write`` of a UTF-8 text."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
