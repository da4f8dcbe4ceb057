"""A bounded memo for what a process computes again and again from the same inputs (an
aircraft's LQR design, a pilot's discretisation), and read-only arrays to keep in it.

A campaign builds its batches one after another, and runs of different batches (other
pilot models, other gains) often share a design: remembering the last few thousand in
the process computes each once. Entries are kept least recently used first out, so
memory stays bounded however long the process lives.
"""

from __future__ import annotations

import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, Generic, TypeVar

import numpy as np

V = TypeVar("V")


class Memo(Generic[V]):
    """At most ``size`` values by hashable key; the least recently used goes first.

    Parameters
    ----------
    size : int
        Entries kept (>= 1).
    """

    def __init__(self, size: int) -> None:
        if size < 1:
            raise ValueError(f"a memo keeps at least one entry, got size {size}")
        self.size = size
        self._values: OrderedDict[Hashable, V] = OrderedDict()
        _ALL.add(self)

    def get(self, key: Hashable, make: Callable[[], V]) -> V:
        """The value kept under ``key``, else ``make()`` (kept under ``key``)."""
        found = self.find(key)
        return found if found is not None else self.put(key, make())

    def find(self, key: Hashable) -> V | None:
        """The value kept under ``key`` (now the most recently used), or None."""
        values = self._values
        if key not in values:
            return None
        values.move_to_end(key)
        return values[key]

    def put(self, key: Hashable, value: V) -> V:
        """Keep ``value`` under ``key`` (made elsewhere, e.g. many at once); returns it."""
        values = self._values
        values[key] = value
        values.move_to_end(key)
        if len(values) > self.size:
            values.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._values)

    def clear(self) -> None:
        """Forget every entry."""
        self._values.clear()


_ALL: weakref.WeakSet[Memo[Any]] = weakref.WeakSet()


def forget_all() -> None:
    """Empty every memo of the process: what follows computes everything anew, as a
    fresh process would (benchmarks that repeat a campaign in one process, tests)."""
    for memo in list(_ALL):
        memo.clear()


def frozen_array(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only (in place) and returned: a value shared through a memo must
    not be changed by one of its users behind the others' backs."""
    a.flags.writeable = False
    return a


def arrays_key(*arrays: np.ndarray) -> tuple:
    """A hashable key equal for arrays of equal shapes and float64 values."""
    return tuple((a.shape, np.ascontiguousarray(a, dtype=float).tobytes()) for a in arrays)
