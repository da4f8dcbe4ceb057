"""Pilot-model registry and the vectorised pilot block.

A pilot model is a continuous rational transfer function (without gain and delay) built
from named coefficients. To add one without touching the harness, subclass
``PilotModel`` with pydantic fields for its coefficients (defaults in seconds) and
register it::

    from pilots.base import PilotModel, register_pilot

    @register_pilot("my-pilot")
    class MyPilot(PilotModel):
        lead_s: float = 2.0

        def transfer_function(self):
            return [self.lead_s, 1.0], [1.0, 0.0]   # (num, den), highest power first

and list the module under ``plugins:`` in a campaign file (or import it before running).
The full law is ``p = clip(-K * Y(s) * exp(-delay_s * s) * e, -1, 1)`` with
``e = theta_cmd - theta`` (elevator sense: positive p asks for nose-down).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from harness.core.config import Section
from harness.core.errors import UserError
from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.core.statespace import tf2ss, zoh

PILOT_MODELS: dict[str, type[PilotModel]] = {}


class PilotModel(Section):
    """Coefficients of a pilot model's rational part; subclasses add fields."""

    def transfer_function(self) -> tuple[list[float], list[float]]:
        """``(num, den)`` of the rational part, highest power of s first."""
        raise NotImplementedError


def register_pilot(name: str) -> Callable[[type[PilotModel]], type[PilotModel]]:
    """Class decorator adding a pilot model under ``name``."""

    def add(cls: type[PilotModel]) -> type[PilotModel]:
        PILOT_MODELS[name] = cls
        return cls

    return add


def delay_steps(delay_s: float, dt_s: float) -> int:
    """The delay as a whole number of base steps; refuse anything else."""
    steps = delay_s / dt_s
    if abs(steps - round(steps)) > 1e-6 or steps < 0:
        raise UserError(
            f"pilot delay {delay_s} s is not a whole number of base steps of {dt_s:.6g} s "
            f"({steps:.4f} steps); use a multiple of {dt_s:.6g} s, e.g. "
            f"{round(steps) * dt_s:.6g} s"
        )
    return round(steps)


@dataclass(frozen=True)
class DiscretePilot:
    """Exact ZOH discretisation of ``K Y(s)`` and the delay in samples."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    delay: int
    dt_s: float


def discretise(model: PilotModel, gain: float, delay_s: float, dt_s: float) -> DiscretePilot:
    """State-space ZOH realisation of ``gain * Y(s)`` at ``dt_s`` and the delay."""
    num, den = model.transfer_function()
    ss = zoh(tf2ss(gain * np.asarray(num, float), np.asarray(den, float)), dt_s)
    return DiscretePilot(
        A=ss.A,
        B=ss.B[:, 0],
        C=ss.C[0],
        D=float(ss.D[0, 0]),
        delay=delay_steps(delay_s, dt_s),
        dt_s=float(dt_s),
    )


@njit(cache=True)
def _pilot_step(k, A, B, C, D, order, delay, x, fifo, theta_cmd, theta, y):
    n = x.shape[0]
    length = fifo.shape[1]
    tmp = np.empty(x.shape[1])
    for j in range(n):
        m = order[j]  # the member's own filter order: the rest of its rows are padding
        e = theta_cmd[j] - theta[j]
        v = D[j] * e
        for i in range(m):
            v += C[j, i] * x[j, i]
        for i in range(m):
            s = B[j, i] * e
            for c in range(m):
                s += A[j, i, c] * x[j, c]
            tmp[i] = s
        for i in range(m):
            x[j, i] = tmp[i]
        fifo[j, k % length] = v
        out = fifo[j, (k - delay[j]) % length] if k >= delay[j] else 0.0
        p = -out
        y[0, j] = 1.0 if p > 1.0 else (-1.0 if p < -1.0 else p)


@dataclass
class PilotState:
    x: np.ndarray  # (n, order) filter state
    fifo: np.ndarray  # (n, max delay + 1) ring buffer of filter outputs


class PilotBlock(Block):
    """Vectorised pilot: error, rational filter, delay FIFO, clip to ±1.

    Members may differ in everything: model (filter order), gain, coefficients, delay. A
    member's filter is stored in the first rows of arrays sized for the largest order and
    steps over its own order only, so it computes what it would alone.
    """

    inputs = ("theta_cmd_rad", "theta_rad")
    outputs = ("pilot_cmd",)
    dt_s: float  # the step the block was built for (s)

    def __init__(self, pilots: list[DiscretePilot]) -> None:
        self.n = len(pilots)
        steps = {p.dt_s for p in pilots}
        if len(steps) != 1:
            raise ValueError(f"pilots discretised at different steps: {sorted(steps)}")
        self.dt_s = steps.pop()
        self.order = np.array([p.A.shape[0] for p in pilots], dtype=np.int64)
        size = int(self.order.max())
        self.A = np.zeros((self.n, size, size))
        self.B = np.zeros((self.n, size))
        self.C = np.zeros((self.n, size))
        for j, (p, m) in enumerate(zip(pilots, self.order, strict=True)):
            self.A[j, :m, :m], self.B[j, :m], self.C[j, :m] = p.A, p.B, p.C
        self.D = np.array([p.D for p in pilots])
        self.delay = np.array([p.delay for p in pilots], dtype=np.int64)

    def reset(self, rngs: list[np.random.Generator]) -> PilotState:
        return PilotState(
            x=np.zeros((self.n, self.A.shape[1])),
            fifo=np.zeros((self.n, int(self.delay.max()) + 1)),
        )

    def step(self, k: int, state: PilotState, u: Inputs, y: np.ndarray) -> None:
        _pilot_step(k, self.A, self.B, self.C, self.D, self.order, self.delay, state.x,
                    state.fifo, u[0], u[1], y)  # fmt: skip
