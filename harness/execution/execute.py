"""Run a campaign: pending runs in batches on local processes or Dask, into the store.

Work is cut into *tasks* (runs of one structure, at most ``MAX_BATCH``); a task flies in
one worker, writes its recordings there, and sends back one row per run. The main
process is the store's only writer, so rows are committed one transaction each as tasks
finish, in whatever order; the exported tables are sorted in campaign order, so they
do not depend on the number of workers or on Dask.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from harness.campaign.keys import Campaign
from harness.campaign.onset_config import OnsetConfig
from harness.campaign.spec import RunSpec
from harness.core.errors import UserError
from harness.execution.dask_pool import DaskPool
from harness.execution.onset import (
    ONSET_TABLE,
    OnsetResult,
    find_onsets,
    known_onsets,
    onset_table,
    references,
    resolve_onsets,
)
from harness.execution.runner import MAX_BATCH
from harness.execution.store import ResultsStore
from harness.execution.tasks import Recorder, fly_task, make_tasks
from harness.execution.workers import WORKER_MODULES, Workers, blas_on_one_thread
from harness.plants.registry import plant_kind

# Runs of one onset round below which splitting it between workers costs more than it
# saves: a round's fixed cost (its steps) is ~70 ms, a member's ~1.5 ms (paper_stage1).
ROUND_MEMBERS = 64


class Progress:
    """What ``run_campaign`` tells its caller as it goes (the CLI draws a bar from it)."""

    def resumed(self, stored: int, to_fly: int) -> None:
        """The store already held ``stored`` of the campaign's runs; ``to_fly`` are left
        (told before ``start``, only when resuming)."""

    def start(self, name: str, total: int) -> None:
        """``total`` runs of campaign ``name`` are about to fly."""

    def advance(self, done: int, failed: int) -> None:
        """``done`` more runs finished, ``failed`` of all finished so far not ok."""

    def close(self) -> None:
        """The campaign finished or stopped."""


@dataclass(frozen=True)
class Options:
    """How to run: ``workers`` local processes, or a Dask address (``local:N``)."""

    out: Path
    workers: int = 0  # 0: all cores
    dask: str | None = None
    fresh: bool = False
    yes: bool = False
    progress: Progress | None = None  # told of every finished task; None: silent
    max_batch: int = MAX_BATCH  # members per simulation; 1 flies every run on its own
    recorder: Recorder | None = None  # writes a run's recording (the campaign's record:)
    started: Workers | None = None  # local workers the caller started (and stops)


def run_campaign(campaign: Campaign, options: Options) -> pd.DataFrame:
    """Fly every run not yet in the store and return the results table.

    Local workers (or the Dask cluster) start once, when there is something to fly: they
    search the onset gains the store does not know yet (``search_on``: the searches
    shared out between the workers, each worker's in lockstep), then fly the runs; each
    task's runs are committed to the store in one transaction as it returns.
    """
    runs = campaign.runs
    if options.workers < 0:
        raise UserError(f"--workers must be 0 (all cores) or more, got {options.workers}")
    if len(runs) > campaign.keys.max_runs and not options.yes:
        raise UserError(
            f"{campaign.path}: {len(runs)} runs is more than max_runs = "
            f"{campaign.keys.max_runs}; pass --yes to run them anyway or raise max_runs"
        )
    # a bad Dask address is refused before anything is written
    dask = DaskPool(options.dask) if options.dask is not None else None
    store = ResultsStore(options.out, campaign.name, fresh=options.fresh)
    try:
        if campaign.keys.plugins != (store.meta("plugins") or []):
            store.set_meta("plugins", campaign.keys.plugins)  # read back imports them
        workers = options.workers or os.cpu_count() or 1
        if dask is not None and dask.n_local is not None:
            workers = dask.n_local
        with ExitStack() as stack:
            pool: _Pool | DaskPool
            if dask is None:
                pool = _Pool(stack, workers, campaign, options)
            else:
                pool = stack.enter_context(dask)
            # a resumed campaign does not search again
            known = known_onsets(store.meta("onsets", ONSET_TABLE))
            searches = needed_searches(campaign, known)
            known |= search_on(pool, searches, campaign.keys.onset, workers)
            runs, onsets = resolve_onsets(runs, campaign.bases, campaign.keys.onset, known)
            if searches:
                store.set_meta("onsets", onset_table(onsets))
            ids = [spec.run_id() for spec in runs]  # once: each is a JSON dump and a hash
            done = store.done()
            unique: dict[str, RunSpec] = {}
            for run_id, spec in zip(ids, runs, strict=True):
                unique.setdefault(run_id, spec)  # the first run of each id
            pending = [spec for run_id, spec in unique.items() if run_id not in done]
            tasks = make_tasks(pending, workers, options.max_batch)
            record = campaign.keys.record
            out = str(options.out)
            flights = [(t, out, record, options.recorder) for t in tasks]
            results = pool.unordered(fly_task, flights)
            progress = options.progress or Progress()
            if len(pending) < len(unique):
                progress.resumed(len(unique) - len(pending), len(pending))
            progress.start(campaign.name, len(pending))
            failed = 0
            try:
                for flown in results:
                    store.add_encoded(((f.run_id, f.spec_json, f.row_json) for f in flown),
                                      (f.row for f in flown))  # fmt: skip
                    failed += sum(f.status != "ok" for f in flown)
                    progress.advance(len(flown), failed)
            finally:
                progress.close()
        store.export(order=ids)
        return named_as_now(store.frame(current=True), runs, ids)
    finally:
        store.close()


def search_on(
    pool: _Pool | DaskPool, searches: dict[str, RunSpec], config: OnsetConfig, workers: int
) -> dict[str, OnsetResult]:
    """The onset of every search (reference run by key) on ``pool``: the searches dealt
    round-robin into groups, each group flown in lockstep in one worker (``find_onsets``:
    a round of a group is one batch, whatever its number of searches).

    A round costs about one simulation until it holds some ``ROUND_MEMBERS`` runs, so
    there are only as many groups as rounds of that size (paper_stage1's 3 searches of
    16 gains: one group, 0.25 s in one worker against 0.31-0.37 s split between two).
    """
    keys = list(searches)
    scan = 2 * config.points * len(keys)  # the first round's runs, the largest
    n = min(len(keys), max(1, workers), max(1, math.ceil(scan / ROUND_MEMBERS)))
    groups = [keys[g::n] for g in range(n)]
    jobs = [([searches[k] for k in group], config) for group in groups]
    found: dict[str, OnsetResult] = {}
    for group, results in zip(groups, pool.map(find_onsets, jobs), strict=True):
        found |= dict(zip(group, results, strict=True))
    return {key: found[key] for key in keys}


def needed_searches(campaign: Campaign, known: dict[str, OnsetResult]) -> dict[str, RunSpec]:
    """The onset searches ``resolve_onsets`` would fly: reference run by search key."""
    bases = [b for r, b in zip(campaign.runs, campaign.bases, strict=True)
             if r.pilot.gain_onset_factor is not None]  # fmt: skip
    found: dict[str, RunSpec] = {}
    for reference, key in references(bases, campaign.keys.onset):
        if key not in known:
            found.setdefault(key, reference)
    return found


class _Pool:
    """Where tasks fly: forked workers started on first use, or this process."""

    def __init__(
        self, stack: ExitStack, workers: int, campaign: Campaign, options: Options
    ) -> None:
        self.stack, self.workers = stack, workers
        self.modules = _worker_modules(campaign)
        self._started: Workers | None = options.started

    def _local(self, n_items: int) -> Workers | None:
        if self._started is None and (self.workers == 1 or n_items <= 1):
            return None
        if self._started is None:
            self._started = self.stack.enter_context(Workers(self.workers, self.modules))
        return self._started

    def map(self, fn: Callable[..., Any], items: list[tuple]) -> list[Any]:
        """``fn(*item)`` for every item, in the order of ``items``."""
        workers = self._local(len(items))
        if workers is None:
            with blas_on_one_thread():  # also a BLAS first loaded inside
                return [fn(*item) for item in items]
        return workers.map(fn, items)

    def unordered(self, fn: Callable[..., Any], items: list[tuple]) -> Iterator[Any]:
        """``fn(*item)`` for every item, as they finish."""
        workers = self._local(len(items))
        if workers is None:
            with blas_on_one_thread():  # also a BLAS first loaded inside
                for item in items:
                    yield fn(*item)
        else:
            yield from workers.unordered(fn, items)


def _worker_modules(campaign: Campaign) -> list[str]:
    """What a worker imports when it starts: ``WORKER_MODULES`` (how a task and an onset
    search fly, the kernels) and the campaign's plant kinds (a plant that loads its
    simulator lazily loads it once per worker, on its first task; the recording writer
    is imported by the first recording)."""
    modules = list(WORKER_MODULES)
    kinds = sorted({spec.plant.kind for spec in campaign.runs})
    modules += [plant_kind(kind).build.__module__ for kind in kinds]
    return modules


def named_as_now(frame: pd.DataFrame, runs: list[RunSpec], ids: list[str]) -> pd.DataFrame:
    """The campaign's rows with the names and scenarios the file gives its runs now (a
    run keeps its id when only its name changed); ``ids``: the runs' ids."""
    if frame.empty:
        return frame
    first = dict(zip(reversed(ids), reversed(runs), strict=True))  # first name wins
    column = frame["run_id"]
    return frame.assign(name=column.map({k: s.name for k, s in first.items()}),
                        scenario=column.map({k: s.scenario for k, s in first.items()}))  # fmt: skip
