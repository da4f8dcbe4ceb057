"""LQR pitch servo with integral action (DESIGN 3.5) and its closed loop.

Augmented state ``[x; z]`` with ``z' = r - C x`` (C picks θ or q); control
``u = -K_x x - K_z z`` from LQR (``design_servo``). The closed loop
``x_m' = A_m x_m + B_m r`` is the M-MRAC reference model. python-control's own
``integral_action`` integrates ``C x`` instead, which flips the sign of ``K_z``.

With ``track: q`` the integral of the rate error is an attitude error, and ``theta + z``
is an integrator that ``r`` cannot reach: the servo then holds a rate only while the
attitude weight lets it. The unit DC gain of the tests holds for ``track: theta``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from harness.core.config import Section
from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.plants.linear.model import LinearModel

TRACK_INDEX = {"theta": 3, "q": 2}


class LQRConfig(Section):
    """Campaign section ``controller:`` for the fixed-gain servo."""

    kind: Literal["lqr"] = "lqr"
    Q: list[float] = Field(default_factory=lambda: [1e-4, 1e-4, 1.0, 10.0, 5.0])
    R: float = Field(10.0, gt=0)
    # 20 deg, not the 10 deg of DESIGN 3.5: at 10 deg a saturated pilot command caps the
    # loop at q ≈ 12 deg/s peak-to-peak, just under ROVER's threshold, so the original 747
    # cannot show PIO at any gain (docs/stage1.md, "Choice of defaults").
    k_stick_deg: float = Field(20.0, gt=0, description="pitch command per unit pilot command (deg)")
    track: Literal["theta", "q"] = "theta"

    @property
    def response_type(self) -> Literal["attitude", "rate"]:
        """The response type the servo gives the pilot, for the bandwidth rule
        (docs/criteria.md): attitude command when it tracks theta, rate command when it
        tracks q."""
        return "attitude" if self.track == "theta" else "rate"

    @field_validator("Q")
    @classmethod
    def _q(cls, q: list[float]) -> list[float]:
        if len(q) != 5 or any(v < 0 for v in q):
            raise ValueError(f"Q is the diagonal [du, w, q, theta, z]: 5 values >= 0, got {q}")
        return q


@dataclass(frozen=True)
class Servo:
    """Designed gains and closed loop.

    Attributes
    ----------
    K_x : ndarray (4,)
    K_z : float
    A_m : ndarray (5, 5)
        Closed loop of ``[du, w, q, theta, z]``.
    B_m : ndarray (5,)
        Input column of the pitch command r (rad).
    track : int
        Index of the tracked state.
    """

    K_x: np.ndarray
    K_z: float
    A_m: np.ndarray
    B_m: np.ndarray
    track: int


def design_servo(model: LinearModel, config: LQRConfig) -> Servo:
    """LQR on the integrator-augmented model: the stabilising solution X of the
    continuous Riccati equation and ``K = R^-1 B^T X`` (scipy; what ``control.lqr``
    computes without slycot, without importing python-control and matplotlib)."""
    from scipy.linalg import solve_continuous_are

    i = TRACK_INDEX[config.track]
    A = np.zeros((5, 5))
    A[:4, :4] = model.A
    A[4, i] = -1.0
    B = np.append(model.B, 0.0)
    b, q, r = B[:, None], np.diag(np.asarray(config.Q, dtype=float)), np.array([[config.R]], float)
    K = np.linalg.solve(r, b.T @ solve_continuous_are(A, b, q, r))[0]
    B_r = np.zeros(5)
    B_r[4] = 1.0
    return Servo(K_x=K[:4], K_z=float(K[4]), A_m=A - np.outer(B, K), B_m=B_r, track=i)


@njit(cache=True)
def _servo_step(dt, K_x, K_z, k_stick, trim, track, z, p, du, w, q, theta, y):
    for j in range(z.shape[0]):
        r = -k_stick[j] * p[j]
        de = trim - K_x[j, 0] * du[j] - K_x[j, 1] * w[j] - K_x[j, 2] * q[j]
        de -= K_x[j, 3] * theta[j] + K_z[j] * z[j]
        y[0, j] = r
        y[1, j] = de
        z[j] += dt * (r - (theta[j] if track == 3 else q[j]))


class ServoBlock(Block):
    """Fixed-gain LQR servo: ``r = -k_stick p``, ``de = de_trim - K_x x - K_z z``.

    The integrator runs forward Euler at the base step.
    """

    inputs = ("pilot_cmd", "du_m_s", "w_m_s", "q_rad_s", "theta_rad")
    outputs = ("pitch_cmd_rad", "elevator_cmd_rad")
    dt_s: float  # the step the block was built for (s)

    def __init__(
        self, servos: list[Servo], k_stick_deg: list[float], dt_s: float, trim_rad: float = 0.0
    ) -> None:
        self.n = len(servos)
        if len({s.track for s in servos}) != 1:
            raise ValueError("all members of one servo block must track the same state")
        self.track = servos[0].track
        self.K_x = np.stack([s.K_x for s in servos])
        self.K_z = np.array([s.K_z for s in servos])
        self.k_stick_rad = np.radians(k_stick_deg)
        self.dt_s, self.trim_rad = float(dt_s), trim_rad

    def reset(self, rngs: list[np.random.Generator]) -> np.ndarray:
        return np.zeros(self.n)

    def step(self, k: int, state: np.ndarray, u: Inputs, y: np.ndarray) -> None:
        _servo_step(
            self.dt_s, self.K_x, self.K_z, self.k_stick_rad, self.trim_rad, self.track,
            state, *u, y,
        )  # fmt: skip
