"""Paths derived from a results store: one check for all of them.

A run id names files (``OUT/recordings/<id>.rrd``, ``OUT/exports/<id>.csv``), and a
stored row or a command-line argument may hold anything, so every such path is built
by ``run_file``: the id must be a plain id (``check_run_id``, as the results table
writes them), and no symbolic link on the way may lead out of ``OUT``.
"""

from __future__ import annotations

import re
from pathlib import Path

from harness.core.errors import UserError
from harness.core.shown import terminal

DB_NAME = "results.sqlite"  # the results store (``harness.execution.store``)
EXPORTS = ("results.parquet", "results.csv")  # its tables, rewritten when it changed
LOCK_NAME = ".harness.lock"  # held by the store's one writer
RECORDINGS_DIR = "recordings"
EXPORTS_DIR = "exports"
RUN_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")  # a file name, never a path


def check_run_id(run_id: str) -> str:
    """``run_id`` if it is a plain id (letters, digits, ``_``, ``-``), else a one-line
    ``UserError`` (``../x``, ``/abs``, an empty or control-character id)."""
    if not RUN_ID.fullmatch(str(run_id)):
        raise UserError(
            f"run id {terminal(repr(run_id))}: a run id is letters, digits, _ and - (as in "
            "the results table), not a path"
        )
    return str(run_id)


def inside(out: str | Path, path: Path) -> Path:
    """``path`` if, symbolic links followed, it stays inside ``out``; else a one-line
    ``UserError`` (a link in the results folder never leads the harness elsewhere)."""
    root = Path(out).resolve()
    if not path.resolve().is_relative_to(root):
        raise UserError(
            f"{terminal(path)}: a symbolic link leads out of {terminal(out)} (to "
            f"{terminal(path.resolve())}); the harness reads and writes only inside its "
            "results folder: remove the link"
        )
    return path


def run_file(out: str | Path, folder: str, run_id: str, suffix: str) -> Path:
    """``OUT/<folder>/<run id><suffix>``, checked by ``check_run_id`` and ``inside``."""
    return inside(out, Path(out) / folder / f"{check_run_id(run_id)}{suffix}")


def recording_file(out: str | Path, run_id: str) -> Path:
    """Where the Rerun recording of ``run_id`` lives: ``OUT/recordings/<run id>.rrd``."""
    return run_file(out, RECORDINGS_DIR, run_id, ".rrd")
