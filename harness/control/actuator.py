"""Elevator actuator: first-order lag with rate and position saturation (DESIGN 3.2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import Field

from harness.core.config import Section
from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.scoring.actuation import ActuatorLimits


class ActuatorConfig(Section):
    """Campaign section ``actuator:`` (degrees at the edge, converted once)."""

    tau_s: float = Field(0.1, gt=0, description="lag time constant (s)")
    rate_limit_deg_s: float = Field(30.0, gt=0, description="rate limit (deg/s)")
    position_limit_deg: float = Field(20.0, gt=0, description="position limit about 0 (deg)")


@njit(cache=True)
def _actuator_step(pos, cmd, alpha, max_delta, lo, hi, y):
    for j in range(pos.shape[0]):
        delta = alpha[j] * (cmd[j] - pos[j])
        if delta > max_delta[j]:
            delta = max_delta[j]
        elif delta < -max_delta[j]:
            delta = -max_delta[j]
        p = pos[j] + delta
        if p > hi[j]:
            p = hi[j]
        elif p < lo[j]:
            p = lo[j]
        pos[j] = p
        y[0, j] = p


@dataclass
class ActuatorState:
    pos_rad: np.ndarray  # (n,)


class Actuator(Block):
    """Vectorised elevator servo.

    The linear lag is discretised exactly (``alpha = 1 - exp(-dt/tau)``); the step it
    asks for is then clipped to ``rate * dt`` and the position to ``centre ± limit``.

    Parameters
    ----------
    configs : list of ActuatorConfig
        One per member.
    dt_s : float
        Base step (s).
    centre_rad : float
        Position the limits are centred on and the servo starts at (the trim
        deflection for JSBSim, 0 for the linear model).
    bounds_rad : (float, float), optional
        A range of the surface the limits may not leave (rad): the position limits
        become ``[max(centre - limit, lo), min(centre + limit, hi)]`` (JSBSim's FCS
        range, so that the harness never commands a deflection JSBSim clips).
    """

    inputs = ("elevator_cmd_rad",)
    outputs = ("elevator_rad",)
    dt_s: float  # the step the block was built for (s)
    feedthrough = False

    def __init__(
        self,
        configs: list[ActuatorConfig],
        dt_s: float,
        centre_rad: float = 0.0,
        bounds_rad: tuple[float, float] | None = None,
    ):
        self.n = len(configs)
        self.dt_s = float(dt_s)
        tau = np.array([c.tau_s for c in configs])
        self.alpha = 1.0 - np.exp(-dt_s / tau)
        self.rate_limit_rad_s = np.radians([c.rate_limit_deg_s for c in configs])
        self.max_delta_rad = self.rate_limit_rad_s * dt_s
        lo_hi = np.array([position_limits(c, centre_rad, bounds_rad) for c in configs])
        self.lo_rad, self.hi_rad = lo_hi[:, 0], lo_hi[:, 1]
        self.centre_rad = float(centre_rad)

    def limits(self, member: int) -> ActuatorLimits:
        """Member ``member``'s position limits (rad) and rate limit (rad/s), as flown."""
        return ActuatorLimits(
            float(self.lo_rad[member]),
            float(self.hi_rad[member]),
            float(self.rate_limit_rad_s[member]),
        )

    def reset(self, rngs: list[np.random.Generator]) -> ActuatorState:
        return ActuatorState(pos_rad=np.full(self.n, self.centre_rad))

    def initial_output(self, state: ActuatorState, y: np.ndarray) -> None:
        y[0] = state.pos_rad

    def step(self, k: int, state: ActuatorState, u: Inputs, y: np.ndarray) -> None:
        _actuator_step(
            state.pos_rad, u[0], self.alpha, self.max_delta_rad, self.lo_rad, self.hi_rad, y
        )


def position_limits(
    config: ActuatorConfig, centre_rad: float, bounds_rad: tuple[float, float] | None = None
) -> tuple[float, float]:
    """The position limits (rad) ``Actuator`` uses for one member (see its ``bounds_rad``)."""
    limit = float(np.radians(config.position_limit_deg))
    lo, hi = centre_rad - limit, centre_rad + limit
    if bounds_rad is not None:
        lo, hi = max(lo, bounds_rad[0]), min(hi, bounds_rad[1])
    return lo, hi
