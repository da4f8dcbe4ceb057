"""Local worker processes: started once per campaign, warm, and dying with their parent.

The pool forks its workers once, from this process (or from the warm server,
``warm_server``, which has loaded numba, the kernels and the engine already); each runs
``_start_worker`` first: it ignores SIGINT (a Ctrl-C reaches the whole process group:
the parent decides and stops the workers), asks Linux to kill it when its parent dies
(``PR_SET_PDEATHSIG``: a ``kill -9`` of the parent leaves no orphan), limits BLAS to one
thread (parallelism comes from processes) and imports what the campaign's plants need,
so no task pays for an import.
"""

from __future__ import annotations

import ctypes
import importlib
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import AbstractContextManager, contextmanager
from types import TracebackType
from typing import Any

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
PR_SET_PDEATHSIG = 1  # linux/prctl.h
# What every worker imports when it starts (a campaign adds its plant kinds' builders).
WORKER_MODULES = ("harness.execution.tasks", "harness.execution.onset", "harness.core.kernels")
# In the warm server and the workers forked from it: the server's pid (its preload sets it).
SERVER_PID: int | None = None
KILL_WAIT_S = 30.0  # bound on waiting for killed workers and the pool's thread (a hang guard)


def one_blas_thread_env() -> None:
    """Ask BLAS for one thread in this process and its children (unless the user set it).

    Every matrix here is tiny (at most 10 x 10): a multi-threaded BLAS only fights the
    worker processes for the cores. Takes effect for a BLAS loaded after the call.
    """
    for name in THREAD_VARIABLES:
        os.environ.setdefault(name, "1")


def one_blas_thread() -> AbstractContextManager[Any]:
    """Limit the BLAS already loaded to one thread; the limit ends with the context."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1)


@contextmanager
def blas_on_one_thread() -> Iterator[None]:
    """One BLAS thread for the work inside, whether BLAS is loaded yet or not.

    The environment asks a BLAS loaded later (``one_blas_thread_env``); one already
    loaded (numpy imported: a notebook, a test session) is limited for the duration. On
    a loaded machine a BLAS thread per core makes a 4 x 4 ``expm`` 100 times slower.
    """
    one_blas_thread_env()
    if "numpy" not in sys.modules:
        yield
        return
    with one_blas_thread():
        yield


def die_with_parent(parent_pid: int | None = None) -> None:
    """Ask Linux to kill this process when its parent dies (``PR_SET_PDEATHSIG``); exit
    now if the parent, ``parent_pid``, died before the request took effect."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the parent still stops its workers
            pass
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)


def _start_worker(parent_pid: int | None, modules: tuple[str, ...]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if parent_pid is None:  # forked by the warm server: it is the parent
        parent_pid = SERVER_PID or os.getppid()
    die_with_parent(parent_pid)
    one_blas_thread_env()
    one_blas_thread()  # for the whole life of the worker
    for name in modules:
        importlib.import_module(name)


def _tagged(fn: Callable[..., Any], i: int, item: tuple) -> tuple[int, Any]:
    return i, fn(*item)


def _forget(thread: Any) -> None:
    """Keep ``concurrent.futures``' exit hook away from a pool thread still running (the
    hook would write to a pipe the thread may be closing; a second Ctrl-C still ends
    the process at once)."""
    from concurrent.futures import process as futures_process

    wakeups = getattr(futures_process, "_threads_wakeups", None)
    if wakeups is not None:
        wakeups.pop(thread, None)


class Workers:
    """``n`` forked worker processes for one campaign (a context manager).

    Leaving the context normally waits for the workers; leaving it by an exception
    (an interrupt, a store that cannot be written) kills them at once.

    Parameters
    ----------
    n : int
        Processes.
    modules : iterable of str
        Modules every worker imports when it starts.
    warm : bool
        Fork the workers from the warm server (``warm_server.start``, which must have
        been called), each when the pool first needs it; else fork them all from this
        process at the first task.
    """

    def __init__(self, n: int, modules: Iterable[str] = (), *, warm: bool = False) -> None:
        context = multiprocessing.get_context("forkserver" if warm else "fork")
        self.pool = ProcessPoolExecutor(
            max_workers=n,
            mp_context=context,
            initializer=_start_worker,
            initargs=(None if warm else os.getpid(), tuple(modules)),
        )

    def map(self, fn: Callable[..., Any], items: Iterable[tuple]) -> list[Any]:
        """``fn(*item)`` for every item, in the order of ``items``."""
        got = dict(self.unordered(_tagged, [(fn, i, item) for i, item in enumerate(items)]))
        return [got[i] for i in range(len(got))]

    def unordered(self, fn: Callable[..., Any], items: Iterable[tuple]) -> Iterator[Any]:
        """``fn(*item)`` for every item, yielded as they finish."""
        futures: list[Future] = [self.pool.submit(fn, *item) for item in items]
        for future in as_completed(futures):
            yield future.result()

    def kill(self) -> None:
        """Stop every worker now (SIGKILL), forget the work not done, and wait for the
        pool's own thread to end.

        That thread closes the pool's wake-up pipe as it ends; if it were still running
        at exit, ``concurrent.futures``' exit hook could write to the pipe as it closes
        (Python 3.11: ``Exception ignored in: <module 'threading'> ... OSError: [Errno 9]
        Bad file descriptor`` after the one line). With the workers gone it ends at
        once; under load it may take a while, hence the generous bound.
        """
        processes = list((getattr(self.pool, "_processes", None) or {}).values())
        thread = getattr(self.pool, "_executor_manager_thread", None)
        for process in processes:
            if process.is_alive():
                process.kill()
        for process in processes:
            process.join(timeout=KILL_WAIT_S)
        self.pool.shutdown(wait=False, cancel_futures=True)
        if thread is not None:
            thread.join(timeout=KILL_WAIT_S)
            if thread.is_alive():  # a worker that will not die: leave it to the exit hook
                _forget(thread)

    def __enter__(self) -> Workers:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if kind is None:
            self.pool.shutdown(wait=True)
        else:
            self.kill()
