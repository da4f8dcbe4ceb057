"""Imported by the warm server (``warm_server``) only: load what a worker's first task
loads, once, so that every worker forked from the server starts with it."""

from __future__ import annotations

import contextlib
import os

from harness.execution import warm_server
from harness.execution.workers import die_with_parent

warm_server.SERVER_PID = os.getpid()
# Its workers die with it, and it with the process that started it (a kill -9 of that
# leaves nothing behind). Had that one died before this line, the server has no worker
# yet and ends by itself (multiprocessing's "alive" pipe is closed).
die_with_parent()


def _warm_up() -> None:
    import importlib

    import numpy as np
    import scipy.linalg  # noqa: F401 (the ZOH of every linear block)

    import harness.campaign.keys  # noqa: F401 (the sections a task's runs unpickle into)
    from harness.core.kernels import first_violation
    from harness.execution.workers import WORKER_MODULES
    from harness.plants.registry import plant_kinds

    for name in WORKER_MODULES:
        importlib.import_module(name)
    for kind in plant_kinds().values():  # the built-in plants' builders
        importlib.import_module(kind.build.__module__)
    # numba's CPU target and one kernel from the on-disk cache (the first call's cost)
    data, limits = np.zeros((2, 1, 1)), np.ones((1, 1))
    first_violation(data, np.zeros(1, dtype=np.int64), limits, np.full(1, 2, dtype=np.int64))


# A warm-up that fails costs nothing but time: each worker then loads (and reports) it.
with contextlib.suppress(Exception):
    _warm_up()
