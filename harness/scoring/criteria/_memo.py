"""Results kept across batches, keyed by the content of what they depend on.

A campaign flies each pilot model in batches of its own, so the runs of one aircraft
under three pilots meet the criteria in three batches (and often in one worker). What
depends on the aircraft alone (its attitude criteria, ``θ/p`` as a validated system,
the rate loop's gain-free responses) is kept here by the aircraft's matrices, so it is
computed once per process. The values are pure functions of their keys: a hit returns
exactly what a miss would compute, on any worker.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

import numpy as np

V = TypeVar("V")


class Memo(Generic[V]):
    """A bounded least-recently-used map from content keys to results.

    Parameters
    ----------
    maxsize : int
        Entries kept; the least recently used one is dropped beyond it.
    """

    def __init__(self, maxsize: int) -> None:
        self.maxsize = maxsize
        self._entries: OrderedDict[Hashable, V] = OrderedDict()

    def get(self, key: Hashable) -> V | None:
        """The entry of ``key`` (now the most recently used), or None."""
        if key not in self._entries:
            return None
        self._entries.move_to_end(key)
        return self._entries[key]

    def put(self, key: Hashable, value: V) -> V:
        """Keep ``value`` under ``key``; returns it."""
        self._entries[key] = value
        self._entries.move_to_end(key)
        while len(self._entries) > self.maxsize:
            self._entries.popitem(last=False)
        return value

    def get_or_make(self, key: Hashable, make: Callable[[], V]) -> V:
        """The entry of ``key``, made by ``make()`` and kept if there is none."""
        found = self.get(key)
        return found if found is not None else self.put(key, make())

    def __len__(self) -> int:
        return len(self._entries)


def arrays_key(*arrays: np.ndarray) -> tuple:
    """A hashable key equal for arrays of equal shapes and float64 values."""
    return tuple((a.shape, np.ascontiguousarray(a, dtype=float).tobytes()) for a in arrays)
