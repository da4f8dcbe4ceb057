"""Load what a worker's first task would load: once, before the first task needs it."""

from __future__ import annotations


def warm_up() -> None:
    """Import the config sections a task's runs unpickle into, the engine and the
    built-in plants' builders and ``scipy.linalg``; load numba's CPU target and one
    kernel from its on-disk cache (the first kernel call's cost, ~0.25 s)."""
    import importlib

    import numpy as np
    import scipy.linalg  # noqa: F401 (the ZOH of every linear block)

    import harness.campaign.keys  # noqa: F401 (the sections a task's runs unpickle into)
    from harness.core.kernels import first_violation
    from harness.execution.workers import WORKER_MODULES
    from harness.plants.registry import plant_kinds

    for name in WORKER_MODULES:
        importlib.import_module(name)
    for kind in plant_kinds().values():
        importlib.import_module(kind.build.__module__)
    data, limits = np.zeros((2, 1, 1)), np.ones((1, 1))
    first_violation(data, np.zeros(1, dtype=np.int64), limits, np.full(1, 2, dtype=np.int64))
