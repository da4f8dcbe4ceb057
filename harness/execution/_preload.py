"""Imported by the warm server (``warm_server``) only: load what a worker's first task
loads, once, so that every worker forked from the server starts with it."""

from __future__ import annotations

import contextlib
import os

from harness.execution import workers
from harness.execution.warm_up import warm_up

workers.SERVER_PID = os.getpid()
# Its workers die with it, and it with the process that started it (a kill -9 of that
# leaves nothing behind). Had that one died before this line, the server has no worker
# yet and ends by itself (multiprocessing's "alive" pipe is closed).
workers.die_with_parent()


# A warm-up that fails costs nothing but time: each worker then loads (and reports) it.
with contextlib.suppress(Exception):
    warm_up()
