"""Work a task finishes in the background while it goes on, waited for before it returns.

A recording's last steps wait rather than compute: Rerun's own threads encode and write
what was sent, then the file reaches the disk (``fsync``) and gets its name. ``Later``
runs such steps in one background thread, in order, while the task's thread sends the
next recording; leaving the context waits for all of them, so a task still returns
only runs whose recordings are complete.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from types import TracebackType
from typing import Any


class Later:
    """Calls run one after another in a background thread (a context manager).

    The thread is started by the first call and ends with the context, so nothing is
    left running across a fork. Leaving the context waits for every call; the first
    one that raised raises there (after the others have finished), unless the context
    is already being left by an exception.
    """

    def __init__(self) -> None:
        self._pool: ThreadPoolExecutor | None = None
        self._pending: list[Future[Any]] = []

    def __call__(self, step: Callable[[], Any]) -> None:
        """Run ``step()`` in the background, after the steps given before it."""
        if self._pool is None:
            self._pool = ThreadPoolExecutor(1, thread_name_prefix="harness-later")
        self._pending.append(self._pool.submit(step))

    def wait(self) -> None:
        """Wait for every step given so far; raise the first error among them."""
        pending, self._pending = self._pending, []
        errors = [f.exception() for f in pending]  # waits for each
        first = next((e for e in errors if e is not None), None)
        if first is not None:
            raise first

    def __enter__(self) -> Later:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        try:
            if kind is None:
                self.wait()
            else:  # already failing: finish the steps, keep the first error
                for future in self._pending:
                    future.exception()
                self._pending = []
        finally:
            if self._pool is not None:
                self._pool.shutdown(wait=True)
                self._pool = None
