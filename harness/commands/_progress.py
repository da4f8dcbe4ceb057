"""The progress bar commands draw for a campaign (tqdm on stderr)."""

from __future__ import annotations

from typing import Any

from harness.commands._bar import open_bar, tell_resumed
from harness.execution.execute import Progress


class Bar(Progress):
    """``harness.execution.execute.Progress`` drawn as a tqdm bar."""

    def __init__(self) -> None:
        self._bar: Any = None

    def resumed(self, stored: int, to_fly: int) -> None:
        tell_resumed(stored, to_fly)

    def start(self, name: str, total: int) -> None:
        self._bar = open_bar(name, total)

    def advance(self, done: int, failed: int) -> None:
        self._bar.update(done)
        self._bar.set_postfix(done=self._bar.n, failed=failed)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
