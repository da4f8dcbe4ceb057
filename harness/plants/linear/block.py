"""The linear 747 as a vectorised plant block (exact ZOH discretisation)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.kernels import state_space_step
from harness.core.simulation import Block, Inputs
from harness.core.statespace import zoh_matrices
from harness.plants.linear.model import STATE_NAMES, LinearModel


def zoh(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x' = A x + B u`` (single input; B and
    Bd 1-D): ``core.statespace.zoh_matrices``, once per distinct aircraft and step in a
    process (read-only arrays), as the batches of a campaign fly it with other pilots."""
    ad, bd = zoh_matrices(A, B[:, None], dt_s)
    return ad, bd[:, 0]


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
