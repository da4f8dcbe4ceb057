"""Workers for a fresh campaign, warming up before it is validated.

A ``harness run`` into a folder without a results store (or ``--fresh``) will fly: before
this process imports the engine and validates the campaign, it starts the warm server
(``execution.warm_server``), which loads what a worker's first task would load (numba and
its CPU target, ``scipy.linalg``, the config sections and the engine; Rerun and the
recorder too unless the file says ``record: none``) on the other core. The local workers
are forked from it when the campaign first needs them, warm: on two cores the warm-up
is paid once and overlaps the parent's start instead of following it. A resume (a store
there) forks its workers from this process as before, when it finds something to fly,
and so does a campaign with ``plugins:`` (imported as it is validated: the server would
not know them). Results do not depend on it.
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
    from harness.commands._resume import CampaignFile
    from harness.execution.workers import Workers

# Rerun (0.4-0.6 s to import), and pandas, which pyarrow imports at a run's first
# recording (``pa.array`` checks for pandas objects): 0.4 s there otherwise.
RECORDER_MODULES = ("harness.outputs.recording", "pandas")


@contextmanager
def early_workers(
    args: argparse.Namespace, file: CampaignFile, out: Path | None
) -> Iterator[Workers | None]:
    """Local workers for ``harness run`` of the campaign ``file``, forked from a warm
    server started now, when the run will surely fly into ``out`` on more than one;
    stopped with the context (killed if it ends by an exception). Not for a file that
    may name ``plugins:`` (code imported after the server started: it would not know)."""
    n = args.workers or os.cpu_count() or 1
    fresh = out is not None and (args.fresh or not (out / DB_NAME).exists())
    text = file.text
    unsure = text is None or b"plugins" in text  # unreadable, or it may name plugins
    if text is None or unsure or args.dask or args.flightgear or n <= 1 or not fresh:
        yield None
        return
    from harness.execution import warm_server
    from harness.execution.workers import WORKER_MODULES, Workers

    if not warm_server.usable():  # a main module the server's workers cannot run again
        yield None
        return
    warm_server.start(RECORDER_MODULES if may_record(file) else ())
    with Workers(n, WORKER_MODULES, warm=True) as workers:
        yield workers


def may_record(file: CampaignFile) -> bool:
    """Whether the campaign ``file`` may record a run: all but ``record: none`` (the
    default, ``pio``, records the runs with PIO). True when in doubt."""
    return not (file.data is not None and file.data.get("record") == "none")
