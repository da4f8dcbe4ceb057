"""Integral sliding-mode controller (seed Eqs. 7–20) and inverse-PI feed-forward.

Nominal plant ``T ẏ + y = u`` with everything else lumped into ``φ``:
``ẏ = (u − y)/T + φ``. With ``e = y_d − y``:

    u   = y + T (λ e + ẏ_d) + T ψ_av                       (9), u_c = T ψ_av (19)
    ż   = −λ e − ψ_av + ψ,   z(0) = e(0)                     (11)
    S   = z − e                                             (10)
    ψ   = −η sgn(S)                                         (12)
    τ ψ̇_av + ψ_av = ψ                                       (20)

Then ``ė = −λ e − ψ_av − φ`` and ``Ṡ = ż − ė = ψ + φ``, so ``S Ṡ < 0`` when
``η > |φ|``: S stays at 0, the equivalent ``ψ`` is ``−φ``, ψ_av estimates it and
``ė + λ e = −(ψ_av + φ) ≈ 0``. Sign convention: ψ is *minus* η sgn(S) (the seed's
print lost the sign); with ``+η sgn(S)`` S runs away.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.plants.piezo.config import IsmcConfig
from harness.plants.piezo.hysteresis import PIModel, pi_batch_step


@dataclass
class IsmcState:
    z: np.ndarray  # (n,) auxiliary integral state (m)
    psi_av: np.ndarray  # (n,) filtered switching action (m/s)
    started: np.ndarray  # (1,) bool: z(0) = e(0) done


@njit(cache=True)
def ismc_step(
    dt, yd, yd_dot, y, lam, eta, tau, t_nom, boundary, z, psi_av, started, u_out, s_out, e_out
):  # fmt: skip
    """One tick of the law for all members; writes ``u``, ``S`` and ``e``."""
    for j in range(yd.shape[0]):
        e = yd[j] - y[j]
        if not started[0]:
            z[j] = e
        s = z[j] - e
        if boundary[j] > 0.0:
            psi = -eta[j] * min(max(s / boundary[j], -1.0), 1.0)
        elif s > 0.0:
            psi = -eta[j]
        elif s < 0.0:
            psi = eta[j]
        else:
            psi = 0.0
        u_out[j] = y[j] + t_nom[j] * (lam[j] * e + yd_dot[j] + psi_av[j])
        s_out[j] = s
        e_out[j] = e
        z[j] += dt * (-lam[j] * e - psi_av[j] + psi)
        psi_av[j] += (1.0 - np.exp(-dt / tau[j])) * (psi - psi_av[j])
    started[0] = True


class IsmcController(Block):
    """ISMC for ``n`` members, one :class:`IsmcConfig` each (``t_nominal_s`` set).

    Inputs ``y_ref_m``, ``y_ref_dot_m_s``, ``y_meas_m``; outputs ``u_m`` (the command in
    displacement units, before the inverse), ``s_m`` (S) and ``e_m`` (e = y_d − y_meas).
    """

    inputs = ("y_ref_m", "y_ref_dot_m_s", "y_meas_m")
    outputs = ("u_m", "s_m", "e_m")
    dt_s: float  # the step the block was built for (s)

    def __init__(self, configs: list[IsmcConfig], dt_s: float, t_nominal_s: float) -> None:
        self.n = len(configs)
        self.dt_s = float(dt_s)

        def col(name: str) -> np.ndarray:
            return np.array([getattr(c, name) for c in configs], dtype=float)

        self.lam, self.eta, self.tau = col("lambda_1_s"), col("eta_m_s"), col("tau_s")
        self.boundary = col("boundary_m")
        self.t_nom = np.array(
            [c.t_nominal_s if c.t_nominal_s is not None else t_nominal_s for c in configs]
        )

    def reset(self, rngs: list[np.random.Generator]) -> IsmcState:
        return IsmcState(np.zeros(self.n), np.zeros(self.n), np.zeros(1, dtype=np.bool_))

    def step(self, k: int, state: IsmcState, u: Inputs, y: np.ndarray) -> None:
        ismc_step(
            self.dt_s, u[0], u[1], u[2], self.lam, self.eta, self.tau, self.t_nom,
            self.boundary, state.z, state.psi_av, state.started, y[0], y[1], y[2],
        )  # fmt: skip


@njit(cache=True)
def _linear(u, enabled, gain, v_out):
    for j in range(u.shape[0]):
        if not enabled[j]:
            v_out[j] = u[j] / gain[j]


class InverseFeedforward(Block):
    """``v = H⁻¹[u]`` (identified inverse PI, m → V) or, switched off, ``v = u / k``.

    Parameters
    ----------
    inverse_models : list of PIModel
        Inverse operator per member (same number of operators), from
        :func:`harness.plants.piezo.hysteresis.inverse`.
    enabled : list of bool
        Per member: use the inverse (True) or the linear gain (False).
    gain_m_per_volt : list of float
        Linear fit slope of the identified loop, used when switched off.
    """

    inputs = ("u_m",)
    outputs = ("v_volt",)

    def __init__(
        self, inverse_models: list[PIModel], enabled: list[bool], gain_m_per_volt: list[float]
    ) -> None:
        self.n = len(inverse_models)
        self.w = np.array([m.w for m in inverse_models])
        self.r = np.array([m.r for m in inverse_models])
        self.y0 = np.array([m.y0 for m in inverse_models])
        self.enabled = np.array(enabled, dtype=np.bool_)
        self.gain = np.array(gain_m_per_volt, dtype=float)

    def reset(self, rngs: list[np.random.Generator]) -> np.ndarray:
        return self.y0.copy()

    def step(self, k: int, state: np.ndarray, u: Inputs, y: np.ndarray) -> None:
        pi_batch_step(u[0], self.r, self.w, state, y[0])  # always run: keeps memory aligned
        _linear(u[0], self.enabled, self.gain, y[0])
