"""``harness run`` again on a campaign it finished: the answer without validating it.

After a ``harness run`` that ends normally, every run of the campaign is in its store, so
running the same command again flies nothing and prints what it printed (the resume
line, the summary). ``remember`` writes that answer to ``OUT/.harness.resume.json``
under a key of everything it depends on; ``replay`` prints it when the key still holds,
without importing pydantic, numpy or pandas.

The key is a SHA-256 of:

- the campaign file's bytes (so any edit, even a space, validates the file again);
- ``--out`` as typed and ``--yes`` (a campaign above its ``max_runs``);
- the store as it is: size, modification time (ns) and inode of ``results.sqlite``, its
  ``-wal`` file, both exports and the ``recordings/`` folder (a run added, removed or
  re-flown, a deleted export: the slow path, which flies or exports what is missing);
- the code: Python, and size and modification time of every file of the ``harness``,
  ``pilots`` and ``aircraft`` packages and of every folder on ``sys.path`` (a package
  installed, upgraded or removed changes its folder).

A campaign with ``plugins:`` (code the key cannot see) is never remembered, and
``--fresh``, ``--dask``, ``--flightgear`` and ``--workers`` below 0 always take the
full path. Any doubt (no record, an unreadable one, another writer holding the store's
lock) is the full path, which answers as before.
"""

from __future__ import annotations

import argparse
import fcntl
import functools
import hashlib
import importlib.util
import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from harness.campaign.yamlfile import MAX_FILE_BYTES, decode, parse, read_bytes
from harness.core.atomic import write_text
from harness.core.errors import UserError
from harness.core.paths import DB_NAME, EXPORTS, LOCK_NAME, RECORDINGS_DIR

RECORD_NAME = ".harness.resume.json"
STORE_FILES = (DB_NAME, f"{DB_NAME}-wal", *EXPORTS, RECORDINGS_DIR)
PACKAGES = ("harness", "pilots", "aircraft")
VERSION = 1  # of the record's layout


@dataclass(frozen=True)
class Answer:
    """What ``harness run`` printed after flying the campaign's last run.

    Attributes
    ----------
    name : str
        The campaign's name (the progress bar's label).
    stored : int
        Runs of the campaign in the store (the resume line's count).
    warning : str or None
        The disk-use warning printed before flying (``record: all``).
    lines : list of str
        The summary (stdout).
    error : str or None
        The line printed when every run failed (exit 1).
    """

    name: str
    stored: int
    warning: str | None
    lines: list[str]
    error: str | None


def eligible(args: argparse.Namespace) -> bool:
    """Whether the options of ``harness run`` allow the remembered answer at all."""
    return not (args.fresh or args.dask or args.flightgear) and args.workers >= 0


class CampaignFile:
    """The campaign file of ``harness run``, read once, before the full path loads it.

    ``text`` is its bytes (None: unreadable, or larger than a campaign file may be: the
    full path refuses it with its message); ``data`` its top-level YAML mapping, parsed
    when first asked for (the remembered answer given ``--out`` never parses it).
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            raw: bytes | None = read_bytes(path)
        except UserError:
            raw = None
        self.text = raw if raw is not None and len(raw) <= MAX_FILE_BYTES else None

    @functools.cached_property
    def data(self) -> dict[str, Any] | None:
        """The file's top-level mapping by the full path's bounded reader (a hostile file
        costs no more here); None when it is no campaign YAML: the full path says why."""
        if self.text is None:
            return None
        try:
            data, _ = parse(decode(self.text, self.path), self.path)
        except UserError:
            return None
        return data if isinstance(data, dict) else None


def replay(args: argparse.Namespace, file: CampaignFile) -> Answer | None:
    """The remembered answer of this command, or None when it must run in full."""
    if not eligible(args):
        return None
    try:
        out = out_dir(args, file) if file.text is not None else None
        if file.text is None or out is None or not os.access(out, os.W_OK | os.X_OK):
            return None  # a folder the full path refuses to run into (a read-only medium)
        record = json.loads((out / RECORD_NAME).read_text(encoding="utf-8"))
        with _shared_lock(out) as locked:
            if not locked or record.get("key") != _key(args, file.text, out):
                return None
            return Answer(**record["answer"])
    except Exception:  # any doubt (a damaged record, unreadable YAML): the full path
        return None


def remember(
    args: argparse.Namespace, text: bytes | None, out: Path, plugins: list[str], answer: Answer
) -> None:
    """Write ``answer`` for a later ``replay``, keyed by ``text`` (the file's bytes read
    before it was loaded). Nothing when the file changed since (the answer is of what
    was loaded), for a campaign with plugins, or when the folder cannot be written: the
    next run is then a full one."""
    if text is None or plugins or not eligible(args):
        return
    try:
        with _shared_lock(out) as locked:
            if not locked or Path(args.campaign).read_bytes() != text:
                return
            record = {"version": VERSION, "key": _key(args, text, out), "answer": asdict(answer)}
            write_text(out / RECORD_NAME, json.dumps(record))  # whole, or none at all
    except (OSError, UserError):
        return


def out_dir(args: argparse.Namespace, file: CampaignFile) -> Path | None:
    """``--out``, else ``out/<name>`` with the name read from the file (a record there
    holds the key of these very bytes, so a name the full path would refuse has none).
    None when the file is no campaign YAML: the full path says why."""
    if args.out is not None:
        return Path(args.out)
    name = file.data.get("name") if file.data is not None else None
    return Path("out") / name if isinstance(name, str) and name else None


def _key(args: argparse.Namespace, text: bytes, out: Path) -> str:
    digest = hashlib.sha256()
    digest.update(text)
    parts: list[object] = [VERSION, str(args.out), bool(args.yes), sys.version, sys.executable]
    parts += [_stat(out / name) for name in STORE_FILES]
    parts += _code()
    digest.update(json.dumps(parts).encode())
    return digest.hexdigest()


def _stat(path: Path) -> list[int] | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns, st.st_ino]


def _code() -> list[object]:
    """Size and modification time of every file of the harness's packages, and of every
    folder on ``sys.path``."""
    found: list[object] = []
    for package in PACKAGES:
        spec = importlib.util.find_spec(package)
        for root in (spec.submodule_search_locations or []) if spec else []:
            found += _tree(root)
    found += [[p, _stat(Path(p))] for p in sys.path if p]
    return found


def _tree(root: str) -> list[object]:
    found: list[object] = []
    with os.scandir(root) as entries:
        for entry in sorted(entries, key=lambda e: e.name):
            if entry.name == "__pycache__":
                continue
            if entry.is_dir(follow_symlinks=False):
                found += _tree(entry.path)
            else:
                st = entry.stat()
                found.append([entry.path, st.st_size, st.st_mtime_ns])
    return found


@contextmanager
def _shared_lock(out: Path) -> Iterator[bool]:
    """The store's writer lock, shared: False while a writer (another ``harness run``)
    holds it, or when there is none (no store written there)."""
    try:
        fd = os.open(out / LOCK_NAME, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        yield False
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            yield False
            return
        yield True
    finally:
        os.close(fd)
