"""The linear 747 as a vectorised plant block (exact ZOH discretisation)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.kernels import state_space_step
from harness.core.memo import Memo, frozen_array
from harness.core.simulation import Block, Inputs
from harness.plants.linear.model import STATE_NAMES, LinearModel


def zoh(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x' = A x + B u`` (single input), each
    distinct ``(A, B, dt_s)`` computed once per process (read-only arrays): the batches
    of a campaign fly the same aircraft with other pilots."""
    key = (A.shape, A.tobytes(), B.tobytes(), float(dt_s))
    return _ZOH.get(key, lambda: _zoh(A, B, dt_s))


_ZOH: Memo[tuple[np.ndarray, np.ndarray]] = Memo(4096)  # as aircraft.DESIGNS_KEPT


def _zoh(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    m = A.shape[0]
    M = np.zeros((m + 1, m + 1))
    M[:m, :m], M[:m, m] = A, B
    from scipy.linalg import expm  # scipy only when a plant is built

    E = expm(M * dt_s)
    return frozen_array(E[:m, :m]), frozen_array(E[:m, m])


@dataclass
class LinearState:
    x: np.ndarray  # (n, 4) perturbation state


class LinearPlant(Block):
    """Linear longitudinal aircraft, one model per member.

    Input ``elevator_rad`` is the absolute deflection; ``elevator_trim_rad`` (per member)
    is subtracted so the model sees the perturbation.
    """

    inputs = ("elevator_rad",)
    outputs = STATE_NAMES
    dt_s: float  # the step the block was built for (s)
    feedthrough = False

    def __init__(
        self, models: list[LinearModel], dt_s: float, elevator_trim_rad: float = 0.0
    ) -> None:
        self.n = len(models)
        self.dt_s = float(dt_s)
        pairs = [zoh(m.A, m.B, dt_s) for m in models]
        self.Ad = np.stack([p[0] for p in pairs])
        self.Bd = np.stack([p[1] for p in pairs])
        self.elevator_trim_rad = float(elevator_trim_rad)
        self._rows = np.arange(4)

    def reset(self, rngs: list[np.random.Generator]) -> LinearState:
        return LinearState(x=np.zeros((self.n, 4)))

    def initial_output(self, state: LinearState, y: np.ndarray) -> None:
        y[:] = state.x.T

    def step(self, k: int, state: LinearState, u: Inputs, y: np.ndarray) -> None:
        state_space_step(self.Ad, self.Bd, state.x, u[0], self.elevator_trim_rad, y, self._rows)
