"""One warm process that a campaign's local workers are forked from.

multiprocessing's forkserver: ``start`` spawns it at once, in the background. It imports
``harness.execution._preload`` (what every worker's first task would load: the config
sections its runs are unpickled into, the engine, ``scipy.linalg``, numba's CPU target
and a first kernel from its cache) and any extra modules (the recorder, when the
campaign records) while this process goes on, validating the campaign. Workers made
with ``Workers(n, warm=True)`` are then forked from it, each with all of that already
loaded: on two cores the warm-up is paid once, on the core the parent leaves idle, not
once per worker after the parent's imports.

The server ignores SIGINT and SIGTERM (the parent decides and stops the workers) and
ends when the process that started it ends; a worker dies with the server
(``PR_SET_PDEATHSIG``). Only for workers that need nothing the parent imported after
the server started (no plugins): a forked server knows only what it imported itself.
As with any forkserver, each worker runs the main module again as ``__mp_main__`` (for
``harness`` and ``python -m harness.cli``, definitions only): a script that calls
``harness.cli.main`` must do it under ``if __name__ == "__main__":``.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Iterable

PRELOAD = "harness.execution._preload"


def usable() -> bool:
    """Whether workers of this process can be forked from a warm server: each runs the
    main module again from its file, so a main module read from stdin (``<stdin>``) or
    from a file gone since cannot be (they are forked from this process instead)."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    return path is None or os.path.isfile(path)


def start(extra: Iterable[str] = ()) -> None:
    """Start the warm server now (a no-op if this process has one running), preloading
    ``_preload`` and the modules ``extra``; returns without waiting for it to warm up."""
    from multiprocessing import forkserver

    from harness.execution.workers import one_blas_thread_env

    one_blas_thread_env()  # the server and its workers: one BLAS thread each
    multiprocessing.get_context("forkserver").set_forkserver_preload([PRELOAD, *extra])
    ignored = (signal.SIGINT, signal.SIGTERM)
    handlers = [signal.signal(sig, signal.SIG_IGN) for sig in ignored]  # inherited by exec
    try:
        forkserver.ensure_running()
    finally:
        for sig, handler in zip(ignored, handlers, strict=True):
            signal.signal(sig, handler)
