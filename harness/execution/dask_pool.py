"""A Dask cluster as a campaign's pool: the same ``map`` / ``unordered`` as the local
workers, so onset searches and tasks both fly on the cluster, not in the client.

The cluster (``local:N``: a ``LocalCluster`` of N single-threaded worker processes forked
from this one, configured by ``LOCAL_CONFIG``; else the address of a running scheduler)
is reached on first use, so a campaign with nothing left to fly starts none, and closed
with the pool.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from types import TracebackType
from typing import Any

from harness.core.errors import UserError

DASK_SCHEMES = ("tcp", "tls", "ws", "wss")  # a scheduler another process can reach
DASK_CONNECT_S = 30.0  # generous: a loaded machine is slow to accept
# How a ``local:N`` cluster runs; none of it changes a result, and a scheduler given by
# address keeps its own configuration. Measured on paper_stage1 (2 workers, 2 cores):
# - workers forked from this process, like the local ones (Dask's default spawns fresh
#   interpreters: each imports Dask and the harness again, ~1.5 s of CPU, then pays the
#   interpreter's full teardown when the cluster closes, 2.6 s of the close here);
# - glibc's default heap: Dask sets MALLOC_TRIM_THRESHOLD_ for a spawned worker, which
#   sends every array over 128 kB to a fresh mmap, and a batch's large temporaries then
#   page-fault 10-20x more (+30-40 % CPU per task);
# - no statistical profiler (it samples the task's stack every 10 ms for a dashboard that
#   is off), and the event loops' periodic checks slowed down (the 20 ms loop tick, the
#   100 ms memory polls, the 500 ms system monitor, work stealing every 100 ms, which
#   single-threaded workers taking one queued task at a time never need): together 1.35 s
#   -> 0.44 s of this process's CPU over the campaign, and about 1 s less in each worker.
# A forked worker starts with this process's signal handlers; ``dask_setup`` (run in each
# worker as it starts, a Dask preload) gives it those of a local worker.
LOCAL_CONFIG = {
    "distributed.worker.multiprocessing-method": "fork",
    "distributed.worker.preload": [__name__],
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.scheduler.work-stealing": False,
}


def dask_setup(worker: Any) -> None:
    """In a ``local:N`` worker as it starts (Dask's preload hook): ignore SIGINT, which a
    Ctrl-C sends to the whole process group (the client decides and closes the cluster),
    and die on SIGTERM, as the local workers do."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def local_workers(address: str) -> int | None:
    """Workers of a ``local:N`` address (N >= 1), None for a scheduler's address, which
    must be ``[SCHEME://]HOST:PORT`` and answer (checked before anything is written)."""
    if not address.startswith("local:"):
        _check_scheduler(address)
        return None
    try:
        n = int(address.removeprefix("local:"))
    except ValueError:
        n = 0
    if n < 1:
        raise UserError(f"--dask local:N needs a number of workers N >= 1, got {address!r}")
    return n


def _check_scheduler(address: str) -> None:
    """A ``UserError`` unless ``address`` names a scheduler that accepts a connection."""
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, where = parse_address(address)
        if scheme not in DASK_SCHEMES:
            raise ValueError(f"{scheme}:// is not an address another process can reach")
        host, port = parse_host_port(where)
    except ValueError as exc:
        raise UserError(f"--dask {address!r}: {exc}; give HOST:PORT, tcp://HOST:PORT or "
                        "local:N") from None  # fmt: skip
    try:
        socket.create_connection((host, port), timeout=DASK_CONNECT_S).close()
    except OSError as exc:
        raise UserError(f"--dask {address!r}: cannot reach the Dask scheduler: "
                        f"{exc.strerror or exc}") from None  # fmt: skip


class DaskPool:
    """Tasks on the Dask cluster at ``address`` (a context manager).

    Parameters
    ----------
    address : str
        ``local:N`` or a scheduler's address (``tcp://host:port``).
    """

    def __init__(self, address: str) -> None:
        self.address = address
        self.n_local = local_workers(address)  # a bad address is refused here
        self._client: Any = None
        self._cluster: Any = None

    def _connect(self) -> Any:
        if self._client is not None:
            return self._client
        import dask
        from dask.distributed import Client, LocalCluster

        from harness.execution.warm_up import warm_up

        if self.n_local is not None:
            with dask.config.set(LOCAL_CONFIG):  # read as the nannies start their workers
                self._cluster = LocalCluster(n_workers=self.n_local, threads_per_worker=1,
                                             processes=True, dashboard_address=None)  # fmt: skip
            self._client = Client(self._cluster)
            # Every worker warms up now, at once (the onset searches may keep only one
            # busy, and the others would warm up in their first task, after them). A
            # warm-up that fails costs only time: the task then loads and reports it.
            self._client.run(warm_up, on_error="ignore")
        else:
            try:
                self._client = Client(self.address, timeout=f"{DASK_CONNECT_S:g}s")
            except (OSError, TimeoutError) as exc:
                raise UserError(
                    f"cannot reach the Dask scheduler at {self.address!r}: {exc}"
                ) from None
        return self._client

    def map(self, fn: Callable[..., Any], items: list[tuple]) -> list[Any]:
        """``fn(*item)`` for every item on the cluster, in the order of ``items``."""
        if not items:
            return []
        client = self._connect()
        return client.gather([client.submit(fn, *item, pure=False) for item in items])

    def unordered(self, fn: Callable[..., Any], items: list[tuple]) -> Iterator[Any]:
        """``fn(*item)`` for every item on the cluster, yielded as they finish."""
        if not items:
            return
        from dask.distributed import as_completed

        client = self._connect()
        futures = [client.submit(fn, *item, pure=False) for item in items]
        for future in as_completed(futures):
            yield future.result()

    def close(self) -> None:
        """Disconnect, and stop the cluster if this pool started it."""
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __enter__(self) -> DaskPool:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
