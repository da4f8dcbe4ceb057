"""Tasks: runs of one structure cut for the workers, and how a worker flies one.

Kept apart from ``execute`` (the parent's side, which imports pandas for the results
table) so that a worker imports only what flying needs.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, Protocol

from harness.campaign.spec import RunSpec
from harness.execution.later import Later
from harness.execution.runner import MAX_BATCH, Outcome, batches, fly_batches
from harness.execution.store import encode_row


@dataclass(frozen=True)
class Task:
    """Runs of one structure for one worker, flown as batches of at most ``max_batch``
    members. The specs travel pickled, as the validated objects they are: cheaper to
    ship than JSON a worker would parse and validate again."""

    specs: list[RunSpec]
    max_batch: int = MAX_BATCH


class Flown(NamedTuple):
    """One finished run as a task sends it back: what the store keeps, encoded by the
    worker (``ResultsStore.add_encoded``), its status, and its row as the store's JSON
    decodes (cheaper to unpickle here than JSON to decode)."""

    run_id: str
    status: str
    spec_json: str
    row_json: str
    row: dict[str, Any]


class Recorder(Protocol):
    """What writes a finished run's recording in the worker that flew it (the outputs
    layer's ``recording_policy.RECORDER``): picklable; it imports its writer (Rerun, half
    a second) on its first recording, so a worker that records nothing never does."""

    def __call__(
        self, outcome: Outcome, out: Path, policy: str, later: Later | None = None
    ) -> Path | None:
        """Write ``outcome``'s recording under ``out`` if ``policy`` asks for it; with
        ``later``, its last steps (the waiting ones) are left to ``later``."""


def make_tasks(specs: list[RunSpec], workers: int, max_batch: int = MAX_BATCH) -> list[Task]:
    """Cut runs into tasks: runs of one structure, enough tasks to keep all workers busy.

    Each structure's runs are cut into chunks of equal size (within one run), about two
    per worker, and their number a multiple of the workers where the runs allow it, so
    that the workers finish together (6 runs on 2 workers: 3 and 3, not 2, 2 and 2 with
    one worker flying two). A task's runs fly as batches of at most ``max_batch``.
    """
    workers = max(1, workers)
    limit = MAX_BATCH if max_batch > 1 else 16  # one run per simulation: small tasks
    per_task = max(1, min(limit, math.ceil(len(specs) / (2 * workers))))
    tasks = []
    for group in batches(specs, max(1, len(specs))):
        chunks = _even_chunks(len(group), math.ceil(len(group) / per_task), workers, limit)
        start = 0
        for k in range(chunks):
            size = len(group) // chunks + (k < len(group) % chunks)
            tasks.append(Task([specs[i] for i in group[start : start + size]], max_batch))
            start += size
    return tasks


def _even_chunks(n: int, chunks: int, workers: int, limit: int) -> int:
    """``chunks`` moved to a multiple of ``workers``: down if no chunk then holds more
    than ``limit`` runs, else up (at most ``n``); unchanged if fewer than two rounds."""
    if chunks <= workers or chunks % workers == 0:
        return chunks
    down = chunks - chunks % workers
    if math.ceil(n / down) <= limit:
        return down
    return min(n, down + workers)


def fly_task(task: Task, out: str, record: str, recorder: Recorder | None = None) -> list[Flown]:
    """Fly one task (in a worker) and return each run as the store keeps it, in the
    task's order; ``recorder`` writes the recordings the campaign's ``record`` policy
    asks for (before the run is returned: a stored run has its recording)."""
    specs = task.specs
    flown: dict[int, Flown] = {}
    # Records are reused batch to batch: each is recorded before the next batch flies;
    # a recording's waiting steps run in the background while the next one is sent,
    # and all of them are done before the task returns.
    with Later() as later:
        for done in fly_batches(specs, task.max_batch, reuse_records=True):
            for i, outcome in done:
                if recorder is not None and record != "none":
                    recorder(outcome, Path(out), record, later)
                row = outcome.row
                text = encode_row(row)
                flown[i] = Flown(row["run_id"], row["status"], specs[i].model_dump_json(),
                                 text, json.loads(text))  # fmt: skip
    return [flown[i] for i in range(len(specs))]
