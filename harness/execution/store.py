"""Results store: finished runs committed in batches to SQLite, tables exported from it.

SQLite in WAL mode with ``synchronous=FULL`` makes every committed transaction durable:
a crash or ``kill -9`` at any point leaves a readable store holding every run committed
before it (the runs of the batch being written are lost, never a committed one). The
engine commits each task's runs as one transaction. ``results.parquet`` and
``results.csv`` are exports, rewritten atomically and only when the store changed.

A writer (a store opened for a campaign) holds an exclusive ``flock`` on
``OUT/.harness.lock`` for as long as it is open: a second ``harness run`` on the same
folder is refused with one line instead of flying every run twice.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import sqlite3
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from harness.campaign.spec import RunSpec
from harness.core.atomic import atomic_write
from harness.core.errors import UserError
from harness.core.paths import DB_NAME, EXPORTS, LOCK_NAME, RECORDINGS_DIR, RUN_ID
from harness.core.shown import terminal

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    seq INTEGER NOT NULL,
    spec TEXT NOT NULL,
    row TEXT NOT NULL
);
"""
COLUMNS = {"meta": ("key", "value"), "runs": ("run_id", "seq", "spec", "row")}  # as SCHEMA


class ResultsStore:
    """The store of one campaign in directory ``out``.

    Parameters
    ----------
    out : path
        Directory; created if missing. The file system root is refused, and so is a
        folder holding ``results.csv`` or ``results.parquet`` but no results store
        (files the harness did not write).
    campaign : str, optional
        The campaign's name: the store is opened to write that campaign's runs (and
        locked). A store already holding another campaign is refused. Without it the
        store is opened read-only (SQLite ``mode=ro``; ``immutable`` on a read-only
        medium) and the ``plugins`` meta its campaign stored are imported.
    fresh : bool
        Drop everything stored before: the store's own files only (its database, its
        exports and the recordings of the runs it lists).
    """

    def __init__(self, out: str | Path, campaign: str | None = None, fresh: bool = False):
        self.out = Path(out)
        self.path = self.out / DB_NAME
        # the tables built from the store as it is (its ``_stamp``), all rows and current
        # ones: an export and the campaign's results after it decode the rows once
        self._frames: tuple[str, dict[bool, Any]] = ("", {})
        # rows this store wrote, decoded by whoever encoded them: run id -> (seq, row)
        self._decoded_rows: dict[str, tuple[int, dict[str, Any]]] = {}
        self._lock: int | None = None
        writer = campaign is not None
        existing = self.path.exists()
        _check_out(self.out, create=writer or not existing)
        if writer:
            self._lock = _take_lock(self.out)
        try:
            if writer:
                _refuse_foreign_exports(self.out)
            if fresh:
                _delete_own_files(self.out)
            read_only = not writer and existing
            self.db = _read_only(self.path) if read_only else _connect(self.path)
            query = "SELECT COALESCE(MAX(seq), -1) + 1 FROM runs"
            self._seq = self.db.execute(query).fetchone()[0]
            if not writer:  # read back: the campaign's plugins define what its specs name
                from harness.campaign.campaign_file import import_stored_plugins

                import_stored_plugins(self.meta("plugins"), terminal(self.path))
            if writer:
                held = self.campaign
                if held is None:
                    self._write(lambda db: db.execute(
                        "INSERT INTO meta VALUES ('campaign', ?)", (campaign,)))  # fmt: skip
                elif held != campaign:
                    raise UserError(
                        f"{self.out} holds results of campaign {held!r}, not {campaign!r}; "
                        "choose another --out or pass --fresh to start over"
                    )
        except BaseException:
            self._unlock()
            raise

    @property
    def campaign(self) -> str | None:
        row = self.db.execute("SELECT value FROM meta WHERE key = 'campaign'").fetchone()
        return row[0] if row else None

    def set_meta(self, key: str, value: Any) -> None:
        """Store a JSON-serialisable value under ``key`` (e.g. the onset gains found)."""
        text = json.dumps(value, default=_plain)
        self._write(lambda db: db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, text)))

    def meta(self, key: str, shape: Any = None) -> Any:
        """The value stored under ``key``, or None; with ``shape`` (a type such as
        ``list[str]``), a value of another shape is a ``UserError`` (an edited store)."""
        row = self.db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None:
            return None
        value = self._decoded(row[0], f"meta {key!r}")
        if shape is not None:
            from pydantic import TypeAdapter, ValidationError

            try:
                TypeAdapter(shape).validate_python(value, strict=True)
            except ValidationError as exc:
                first = exc.errors()[0]
                at = "".join(f"[{p!r}]" for p in first["loc"])
                raise self._edited(f"meta {key!r}{at}: {first['msg']}") from None
        return value

    def done(self) -> set[str]:
        """Ids of the runs already stored."""
        return {r[0] for r in self.db.execute("SELECT run_id FROM runs")}

    def add(self, spec: RunSpec, row: dict[str, Any]) -> None:
        """Store one finished run (one transaction)."""
        self.add_many([(spec.model_dump_json(), row)])

    def add_many(self, runs: Iterable[tuple[str, dict[str, Any]]]) -> None:
        """Store finished runs, given as ``(spec JSON, row)``, in one transaction."""
        self.add_encoded([(row["run_id"], spec, encode_row(row)) for spec, row in runs])

    def add_encoded(
        self, runs: Iterable[tuple[str, str, str]], decoded: Iterable[dict[str, Any]] = ()
    ) -> None:
        """Store finished runs, given as ``(run id, spec JSON, row JSON)`` (the row as
        ``encode_row`` writes it; a worker encodes its own), in one transaction.

        ``decoded``: each row JSON decoded again (``json.loads``; a worker has the time
        to), kept for ``rows`` so the table is built without decoding the rows here.
        """
        values = []
        for run_id, spec_json, row_json in runs:
            values.append((run_id, self._seq, spec_json, row_json))
            self._seq += 1
        if values:
            self._write(lambda db: db.executemany(
                "INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?)", values))  # fmt: skip
        for (run_id, seq, _, _), row in zip(values, decoded, strict=False):
            self._decoded_rows[run_id] = (seq, row)

    def spec(self, run_id: str) -> RunSpec:
        """The spec of a stored run, to fly it again."""
        got = self.db.execute("SELECT spec FROM runs WHERE run_id = ?", (run_id,)).fetchone()
        if got is None:
            known = [r[0] for r in self.db.execute("SELECT run_id FROM runs LIMIT 5")]
            raise UserError(f"{self.out}: no run {run_id!r}; some stored ids: {known}")
        from pydantic import ValidationError

        try:
            return RunSpec.model_validate_json(got[0])
        except ValidationError as exc:
            first = exc.errors()[0]
            key = ".".join(map(str, first["loc"])) or "spec"
            raise self._edited(f"run {run_id}: its spec has {key}: {first['msg']}") from None

    def rows(self, current: bool = False) -> list[dict[str, Any]]:
        """Every stored row: in the campaign's order once ``export`` has set it (runs it
        does not list last, by id), else in the order the runs were stored.

        ``current`` keeps only the runs of the last export's campaign file (a resumed
        store may also hold runs an earlier version of the file had).
        """
        query = "SELECT run_id, seq, row FROM runs ORDER BY seq"
        kept = self._decoded_rows
        rows = [
            dict(kept[rid][1]) if kept.get(rid, (None,))[0] == seq else self._row(rid, text)
            for rid, seq, text in self.db.execute(query)
        ]
        order = self.meta("order", list[str])
        if not order:
            return rows
        rank = {rid: i for i, rid in enumerate(order)}
        listed = sorted((r for r in rows if r["run_id"] in rank), key=lambda r: rank[r["run_id"]])
        if current:
            return listed
        return listed + sorted((r for r in rows if r["run_id"] not in rank), key=_run_id)

    def frame(self, current: bool = False) -> Any:
        """``rows`` as a table (a ``pandas.DataFrame``); its columns in the order the
        rows, in campaign order, first name them, so that the column order does not
        depend on which run was stored first or on the number of workers."""
        import pandas as pd

        stamp = self._stamp()
        if self._frames[0] != stamp:
            self._frames = (stamp, {})  # the store changed: what was built is stale
        built = self._frames[1]
        if current not in built:
            rows = self.rows(current)
            built[current] = pd.DataFrame(rows)
            order = set(self.meta("order", list[str]) or ())
            if not current and all(row["run_id"] in order for row in rows):
                built[True] = built[False]  # every stored run is current
        return built[current].copy()  # the caller's to change

    def export(self, order: list[str] | None = None) -> bool:
        """Write ``results.parquet`` and ``results.csv`` (atomically), unless they are
        already those of the store as it is; return whether they were written.

        ``order`` (run ids) sorts the rows as the campaign lists its runs, so the tables
        do not depend on which worker finished first; it is kept for ``frame``.
        """
        if order is not None and order != self.meta("order", list[str]):
            self.set_meta("order", order)
        stamp = self._stamp()
        if self.meta("exported", str) == stamp and all((self.out / n).is_file() for n in EXPORTS):
            return False
        frame = self.frame()
        atomic_write(self.out / EXPORTS[0], lambda p: frame.to_parquet(p, index=False))
        atomic_write(self.out / EXPORTS[1], lambda p: frame.to_csv(p, index=False))
        self.set_meta("exported", stamp)
        return True

    def _row(self, run_id: str, text: str) -> dict[str, Any]:
        row = self._decoded(text, f"run {run_id}: its row")
        if not isinstance(row, dict) or row.get("run_id") != run_id:
            raise self._edited(f"run {run_id}: its row is not a mapping with its run_id")
        return row

    def _decoded(self, text: Any, what: str) -> Any:
        """JSON a store holds, or a ``UserError`` saying the store was edited."""
        try:
            return json.loads(text)
        except (TypeError, ValueError):
            raise self._edited(f"{what} is not JSON") from None

    def _edited(self, what: str) -> UserError:
        return UserError(f"{self.path}: {what}: the store was edited or damaged (the harness "
                         "never writes that); move OUT away or run the campaign again with "
                         "--fresh")  # fmt: skip

    def _stamp(self) -> str:
        """What the exports depend on: the stored runs and the campaign's order."""
        query = "SELECT COUNT(*), COALESCE(MAX(seq), -1) FROM runs"
        count, last = self.db.execute(query).fetchone()
        order = self.db.execute("SELECT value FROM meta WHERE key = 'order'").fetchone()
        digest = hashlib.sha256((order[0] if order else "").encode()).hexdigest()[:16]
        return f"{count}:{last}:{digest}"

    def _write(self, change: Callable[[sqlite3.Connection], Any]) -> None:
        try:
            with self.db:
                change(self.db)
        except sqlite3.OperationalError as exc:
            raise UserError(
                f"{self.path}: cannot write the results store: {exc}; free some space, "
                "make the folder writable or choose another --out"
            ) from None

    def close(self) -> None:
        db = getattr(self, "db", None)
        if db is not None:
            db.close()
        self._unlock()

    def _unlock(self) -> None:
        if self._lock is not None:
            os.close(self._lock)  # closing the descriptor releases the flock
            self._lock = None


def _check_out(out: Path, create: bool) -> None:
    """Refuse an ``--out`` the harness must not write into."""
    resolved = out.resolve()
    if resolved == Path(resolved.anchor):
        raise UserError(f"--out {out}: refusing the file system root; give a folder of its own")
    if resolved.exists() and not resolved.is_dir():
        raise UserError(f"--out {out} is a file, not a folder; choose a folder for the results")
    if not create:
        return
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"--out {out}: cannot create the folder: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UserError(f"--out {terminal(out)}: the folder is not writable (permissions, or a "
                        "read-only medium): runs cannot be added; its results can still be "
                        "read (harness summary, export --csv FILE); choose another --out "
                        "to run")  # fmt: skip


def _take_lock(out: Path) -> int:
    path = out / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        raise UserError(f"--out {out}: cannot write in the folder: {exc.strerror or exc}; "
                        "choose another --out") from None  # fmt: skip
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
        os.close(fd)
        raise UserError(
            f"{out} is in use by another harness run (pid {holder}); wait for it to finish "
            "or choose another --out"
        ) from None
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    except OSError:  # the pid is only shown to a second run; the lock is what counts
        pass
    return fd


def _refuse_foreign_exports(out: Path) -> None:
    """Exports next to no results store are a user's own files: never overwrite them."""
    if (out / DB_NAME).exists():
        return
    for name in EXPORTS:
        if (out / name).exists():
            raise UserError(
                f"--out {out}: {out / name} exists and no results store lists it (it was "
                "not written by the harness); choose another --out or move the file away"
            )


def _delete_own_files(out: Path) -> None:
    """``--fresh``: delete the store's database, its exports and its runs' recordings.

    Only files the harness writes, by their own names: ``recordings/<run id>.rrd`` for
    each run id the store lists that is a plain id, each a regular file (not a link) in
    a real ``recordings/`` folder (not a link to elsewhere); nothing a row names.
    """
    db_path = out / DB_NAME
    if not db_path.exists():
        return
    recordings = out / RECORDINGS_DIR
    if recordings.is_symlink():  # deleting through it would delete outside OUT
        raise UserError(f"--fresh: {recordings} is a symbolic link, not the folder the harness "
                        "wrote; nothing was deleted: remove the link, then run again")  # fmt: skip
    db = _connect(db_path, create=False)
    try:
        listed = [r[0] for r in db.execute("SELECT run_id FROM runs")]
    finally:
        db.close()
    if recordings.is_dir():
        for rid in listed:
            path = recordings / f"{rid}.rrd"
            if isinstance(rid, str) and RUN_ID.fullmatch(rid) and _regular(path):
                path.unlink()
        if not any(recordings.iterdir()):
            recordings.rmdir()
    for name in (*EXPORTS, DB_NAME, f"{DB_NAME}-wal", f"{DB_NAME}-shm"):
        (out / name).unlink(missing_ok=True)


def _regular(path: Path) -> bool:
    return path.is_file() and not path.is_symlink()


def _read_only(path: Path) -> sqlite3.Connection:
    """Open the store at ``path`` to read, never writing to it (SQLite ``mode=ro``; where
    that cannot open it, a read-only medium or a full disk, ``immutable=1``: nothing can
    be writing it there, and SQLite then needs no lock or ``-shm`` file)."""
    uri = path.resolve().as_uri()
    writable = os.access(path.parent, os.W_OK) and os.access(path, os.W_OK)
    try:
        if not writable:
            raise UserError("read-only")
        db = _connect(path, create=False, uri=f"{uri}?mode=ro")
    except UserError:  # a read-only medium, or a full disk (no room for the -shm file)
        db = _connect(path, create=False, uri=f"{uri}?mode=ro&immutable=1")
    tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    if not {"meta", "runs"} <= tables:
        db.close()
        raise UserError(f"{terminal(path)} holds no harness results (an empty SQLite file); "
                        "run a campaign into this folder first")  # fmt: skip
    return db


def _connect(path: Path, create: bool = True, uri: str | None = None) -> sqlite3.Connection:
    """Open (or create) the store at ``path``, or read it through the SQLite ``uri``; a
    file that is not one is a ``UserError``."""
    fresh = not path.exists() or path.stat().st_size == 0
    db = None
    try:
        db = (
            sqlite3.connect(uri, uri=True, timeout=30) if uri else sqlite3.connect(path, timeout=30)
        )
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not fresh:
            check = db.execute("PRAGMA quick_check").fetchone()
            if check is None or check[0] != "ok":
                raise sqlite3.DatabaseError(f"damaged ({check[0] if check else 'no answer'})")
            if tables and not {"meta", "runs"} <= tables:
                raise sqlite3.DatabaseError(
                    f"an SQLite file with tables {sorted(tables)}, not meta and runs"
                )
            for table, columns in COLUMNS.items():
                have = [r[1] for r in db.execute(f"PRAGMA table_info({table})")]
                if tables and have != list(columns):
                    raise sqlite3.DatabaseError(
                        f"table {table} has columns {have}, not {list(columns)}"
                    )
        if create:
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            if not tables:
                db.executescript(SCHEMA)
        return db
    except sqlite3.DatabaseError as exc:
        if db is not None:
            db.close()
        if isinstance(exc, sqlite3.OperationalError) and ("full" in str(exc) or "I/O" in str(exc)):
            raise UserError(f"{path}: cannot write the results store: {exc}; free some "
                            "space or choose another --out") from None  # fmt: skip
        if isinstance(exc, sqlite3.OperationalError):  # the file may be fine: say why not
            raise UserError(
                f"{terminal(path)}: cannot open the results store ({exc}); check that the "
                "folder and the file can be read (and written, to add runs)"
            ) from None
        raise UserError(
            f"{terminal(path)} is not a readable harness results store ({exc}); move it "
            "away or delete it, then run the campaign again"
        ) from None


def encode_row(row: dict[str, Any]) -> str:
    """A result row as the store keeps it (JSON; numpy scalars as Python numbers)."""
    return json.dumps(row, default=_plain)


def _run_id(row: dict[str, Any]) -> str:
    return str(row["run_id"])


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
