"""Workers started before a fresh campaign is validated, warming up meanwhile.

A ``harness run`` into a folder without a results store (or ``--fresh``) will fly: its
local workers are forked as soon as the config sections are imported, and each loads
what its first task would load anyway (numba and its CPU target, through the envelope
kernel every run calls; ``scipy.linalg``, for the ZOH of every linear block; Rerun and
the recorder, unless the file says ``record: none``) while this process validates the
campaign and imports the engine. On two cores the workers' start
then overlaps the parent's start instead of following it. A resume (a store there) starts
its workers as before, when it finds something to fly, and so does a campaign with
``plugins:`` (imported as it is validated: a worker forked before would not know them).
Results do not depend on it.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from harness.core.paths import DB_NAME

if TYPE_CHECKING:
    from harness.execution.workers import Workers


@contextmanager
def early_workers(
    args: argparse.Namespace, text: bytes | None, out: Path | None
) -> Iterator[Workers | None]:
    """Local workers started now, when ``harness run`` of the campaign file ``text`` will
    surely fly into ``out`` on more than one; stopped with the context (killed if it ends
    by an exception). Not for a file that may name ``plugins:`` (code a worker forked
    before it is imported would not know)."""
    n = args.workers or os.cpu_count() or 1
    fresh = out is not None and (args.fresh or not (out / DB_NAME).exists())
    unsure = text is None or b"plugins" in text  # unreadable, or it may name plugins
    if text is None or unsure or args.dask or args.flightgear or n <= 1 or not fresh:
        yield None
        return
    import harness.campaign.keys  # noqa: F401 (the sections: imported once, then forked)
    from harness.execution.workers import WORKER_MODULES, Workers

    records = may_record(text)
    with Workers(n, WORKER_MODULES) as workers:
        for _ in range(n):
            workers.pool.submit(warm_up, records)  # starts the processes; each warms up
        yield workers


def may_record(text: bytes) -> bool:
    """Whether the campaign file ``text`` may record a run: all but ``record: none``
    (the default, ``pio``, records the runs with PIO). True when in doubt."""
    from harness.campaign.yamlfile import decode, parse
    from harness.core.errors import UserError

    try:
        data, _ = parse(decode(text, "<campaign>"))
    except UserError:
        return True
    return not (isinstance(data, dict) and data.get("record") == "none")


def warm_up(records: bool) -> int:
    """In a worker: load numba's CPU target and the envelope kernel (from its cache),
    ``scipy.linalg`` and, if the campaign ``records``, Rerun (its import is 0.4-0.6 s, at
    the worker's first recording otherwise); return the worker's pid."""
    import numpy as np
    import scipy.linalg  # noqa: F401

    if records:
        import harness.outputs.recording  # noqa: F401

    from harness.core.kernels import first_violation

    data, limits = np.zeros((2, 1, 1)), np.ones((1, 1))
    first_violation(data, np.zeros(1, dtype=np.int64), limits, np.full(1, 2, dtype=np.int64))
    return os.getpid()
