"""M-MRAC pitch controller: modified-reference-model adaptive control (DESIGN 3.6).

Stepanyan & Krishnakumar's M-MRAC in Lavretsky & Wise's notation. Plant state
``x̄ = [du, w, q, theta, z]`` (SI perturbations; ``z`` integrates ``r - C x`` here),
error ``e = x̄ - x_m`` and

- reference model ``x_m' = A_m x_m + B_m r + λ e`` (the LQR closed loop of the run's
  linear model), discretised exactly with ``r`` and ``x̄`` held over a step (ZOH);
- control ``δe = δe_trim + K_xᵀ x̄ + K_r r`` with ``K_x(0) = -K_lqr``, ``K_r(0) = 0``;
- adaptation ``K_x' = -Γ_x x̄ eᵀPB``, ``K_r' = -Γ_r r eᵀPB`` (forward Euler at the base
  step), ``A_mᵀP + P A_m = -Q_L``, ``B`` the linear model's elevator column with 0 for z.

Saturation (``saturation: freeze``, the default): at a tick where the actuator cannot do
what the law asks (the step it would take is beyond its rate limit, or the position
beyond a position limit), the gains are not updated. The error then contains the part
of the command the surface did not make, and adapting on it would wind the gains up
against a surface that is not moving (docs/stage2.md). ``saturation: off`` adapts
regardless (the law as published). The block needs the actuator's limits for this.

Projection: after each update every gain is clipped to its box
``|K_i - K_i(0)| <= bound_i``. For a box this clip is the Euclidean projection onto the
admissible set, so the Lyapunov argument of the unconstrained law still holds (the
projected step never increases the parameter error). ``λ = 0`` is classic MRAC.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from harness.control.lqr import LQRConfig, Servo, design_servo
from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.core.statespace import zoh_matrices
from harness.plants.linear.model import LinearModel

STATE_NAMES = ("du", "w", "q", "theta", "z")
StateName = Literal["du", "w", "q", "theta", "z"]


class MMRACConfig(LQRConfig):
    """Campaign section ``controller: {kind: mmrac, ...}``.

    The LQR fields (``Q``, ``R``, ``k_stick_deg``, ``track``) design the reference model
    and the initial gains; the rest tune the adaptation.
    """

    kind: Literal["mmrac"] = "mmrac"  # type: ignore[assignment]
    adapt_states: list[StateName] = Field(
        default_factory=lambda: list[StateName](["q", "theta", "z"]),
        description="states whose gains adapt; the others keep their LQR gain",
    )
    gamma_x: float | list[float] = Field(
        0.05, description="adaptation rate of K_x: one value for all adapt_states, or 5"
    )
    gamma_r: float = Field(0.05, ge=0, description="adaptation rate of K_r")
    Q_L: list[float] = Field(
        default_factory=lambda: [1.0] * 5, description="diagonal of Q_L in A_mᵀP + PA_m = -Q_L"
    )
    lambda_rule: Literal["fixed", "sqrt_gamma", "eq19"] = "fixed"
    lambda_per_s: float = Field(2.0, ge=0, description="λ (1/s) of lambda_rule: fixed")
    c0: float = Field(10.0, ge=0, description="λ = c0·√Γ of lambda_rule: sqrt_gamma")
    kappa: float = Field(1.0, ge=0, description="α = kappa·sup|r|² of lambda_rule: eq19")
    kx_bound: float | list[float] = Field(
        1.0, description="projection: |K_x,i - K_x,i(0)| <= bound (rad per unit of state)"
    )
    kr_bound: float = Field(1.0, ge=0, description="projection: |K_r| <= bound (rad/rad)")
    saturation: Literal["freeze", "off"] = Field(
        "freeze", description="freeze the adaptation while the actuator saturates, or not"
    )

    @field_validator("adapt_states")
    @classmethod
    def _unique(cls, names: list[str]) -> list[str]:
        if len(set(names)) != len(names):
            raise ValueError(f"adapt_states lists a state twice: {names}")
        return names

    @field_validator("gamma_x", "kx_bound")
    @classmethod
    def _per_state(cls, v: float | list[float]) -> float | list[float]:
        values = [v] if isinstance(v, float | int) else v
        if len(values) not in (1, 5) or any(x < 0 for x in values):
            raise ValueError(f"one value >= 0 or five (one per {list(STATE_NAMES)}), got {v}")
        return v

    @field_validator("Q_L")
    @classmethod
    def _q_l(cls, q: list[float]) -> list[float]:
        if len(q) != 5 or any(v <= 0 for v in q):
            raise ValueError(
                f"Q_L is the diagonal of a positive definite matrix: 5 values > 0, got {q}"
            )
        return q


@dataclass(frozen=True)
class MMRACDesign:
    """Everything the kernel needs for one member (SI, rad).

    Attributes
    ----------
    servo : Servo
        The LQR design: ``A_m``, ``B_m`` and the initial gains.
    P : ndarray (5, 5)
        Solution of ``A_mᵀP + P A_m = -Q_L``.
    PB : ndarray (5,)
        ``P`` times the augmented elevator column (rad⁻¹).
    lambda_per_s : float
        Error feedback gain of the reference model (1/s).
    gamma_x : ndarray (5,)
        Per-state adaptation rate (0 where the gain is fixed).
    gamma_r : float
    kx0 : ndarray (5,)
        ``K_x(0) = -[K_lqr, K_z]``.
    kx_bound : ndarray (5,)
    kr_bound : float
    Ad, Bd : ndarray (5, 5), (5, 6)
        Exact ZOH discretisation of the reference model: ``x_m+ = Ad x_m + Bd [r; x̄]``.
    k_stick_rad : float
        Pitch command per unit pilot command (rad).
    """

    servo: Servo
    P: np.ndarray
    PB: np.ndarray
    lambda_per_s: float
    gamma_x: np.ndarray
    gamma_r: float
    kx0: np.ndarray
    kx_bound: np.ndarray
    kr_bound: float
    Ad: np.ndarray
    Bd: np.ndarray
    k_stick_rad: float


def lyapunov(A_m: np.ndarray, Q_L: np.ndarray) -> np.ndarray:
    """``P`` with ``A_mᵀP + P A_m = -Q_L`` (``A_m`` Hurwitz, so ``P`` > 0)."""
    import scipy.linalg  # scipy only when a controller is designed

    P = scipy.linalg.solve_continuous_lyapunov(A_m.T, -Q_L)
    return 0.5 * (P + P.T)


def choose_lambda(config: MMRACConfig, gamma_x: np.ndarray, P: np.ndarray) -> float:
    """λ (1/s) by ``config.lambda_rule``.

    - ``fixed``: ``lambda_per_s``.
    - ``sqrt_gamma``: ``c0·√Γ``, Γ the largest adaptation rate (Stepanyan's guideline).
    - ``eq19``: the seed's Eq. (19), ``λ = 2αΓ_r λ_max(B_mᵀPB_m)``; the definition of α
      is partly lost in our copy ("α = x sup_t ‖r(t)‖²"), read as
      ``α = kappa·sup_t |r|²`` with ``sup|r| = k_stick`` (the pilot command is clipped
      to ±1). ``B_m`` is the reference model's command column, so ``B_mᵀPB_m = P[4, 4]``.
    """
    if config.lambda_rule == "fixed":
        return config.lambda_per_s
    if config.lambda_rule == "sqrt_gamma":
        return config.c0 * math.sqrt(max(float(gamma_x.max()), config.gamma_r))
    r_sup = math.radians(config.k_stick_deg)
    alpha = config.kappa * r_sup**2
    return 2.0 * alpha * config.gamma_r * float(P[4, 4])


def _per_state(v: float | list[float]) -> np.ndarray:
    return np.full(5, float(v)) if isinstance(v, float | int) else np.asarray(v, dtype=float)


def design_mmrac(model: LinearModel, config: MMRACConfig, dt_s: float) -> MMRACDesign:
    """LQR reference model, Lyapunov ``P``, λ and the discretised reference model."""
    servo = design_servo(model, config)
    P = lyapunov(servo.A_m, np.diag(config.Q_L))
    B = np.append(model.B, 0.0)
    mask = np.array([s in config.adapt_states for s in STATE_NAMES], dtype=float)
    gamma_x = _per_state(config.gamma_x) * mask
    lam = choose_lambda(config, gamma_x, P)
    Ad, Bd = zoh_matrices(
        servo.A_m - lam * np.eye(5), np.column_stack([servo.B_m, lam * np.eye(5)]), dt_s
    )
    return MMRACDesign(
        servo=servo,
        P=P,
        PB=P @ B,
        lambda_per_s=lam,
        gamma_x=gamma_x,
        gamma_r=config.gamma_r,
        kx0=-np.append(servo.K_x, servo.K_z),
        kx_bound=_per_state(config.kx_bound),
        kr_bound=config.kr_bound,
        Ad=Ad,
        Bd=Bd,
        k_stick_rad=math.radians(config.k_stick_deg),
    )


# --------------------------------------------------------------------------- kernel

# Columns of the per-member state array.
XM, Z, KX, KR = 0, 5, 6, 11
N_STATE = 12
# Columns of the per-member parameter row: one array, so a tick's call into the kernel
# type-checks few arguments (numba's dispatch costs ~0.1 µs per argument).
P_DT, P_TRIM, P_KSTICK, P_GR, P_KRB, P_PB, P_GX, P_KX0, P_KXB, P_AD, P_BD = (
    0, 1, 2, 3, 4, 5, 10, 15, 20, 25, 50,
)  # fmt: skip
# Actuator seen by the saturation rule: position limits (rad), lag factor, largest step
# (rad) and whether to freeze the adaptation while it saturates (1.0) or not (0.0).
P_LO, P_HI, P_ALPHA, P_MAXD, P_FREEZE = 80, 81, 82, 83, 84
N_PARAM = 85


@njit(cache=True)
def _mmrac_step(track, par, s, p, du, w, q, th, pos, y):
    xb = np.empty(5)
    xm = np.empty(5)
    for j in range(s.shape[0]):
        a = par[j]
        dt = a[P_DT]
        r = -a[P_KSTICK] * p[j]
        xb[0], xb[1], xb[2], xb[3], xb[4] = du[j], w[j], q[j], th[j], s[j, Z]
        de = a[P_TRIM] + s[j, KR] * r
        ePB = 0.0
        for i in range(5):
            de += s[j, KX + i] * xb[i]
            ePB += (xb[i] - s[j, XM + i]) * a[P_PB + i]
        y[0, j] = r
        y[1, j] = de
        y[2, j] = s[j, XM + 3]
        y[3, j] = s[j, XM + 2]
        for i in range(5):
            y[4 + i, j] = s[j, KX + i]
        y[9, j] = s[j, KR]
        # Would the actuator saturate on this command? (its own step rule, actuator.py)
        delta = a[P_ALPHA] * (de - pos[j])
        target = pos[j] + delta
        saturated = abs(delta) > a[P_MAXD] or target > a[P_HI] or target < a[P_LO]
        y[10, j] = 1.0 if saturated else 0.0
        if saturated and a[P_FREEZE] > 0.0:
            ePB = 0.0  # no adaptation this tick
        # Adaptation (forward Euler), then projection onto the gain box.
        for i in range(5):
            k = s[j, KX + i] - dt * a[P_GX + i] * xb[i] * ePB
            lo, hi = a[P_KX0 + i] - a[P_KXB + i], a[P_KX0 + i] + a[P_KXB + i]
            s[j, KX + i] = lo if k < lo else (hi if k > hi else k)
        k = s[j, KR] - dt * a[P_GR] * r * ePB
        krb = a[P_KRB]
        s[j, KR] = -krb if k < -krb else (krb if k > krb else k)
        # Reference model, exact ZOH with r and x̄ held: x_m+ = Ad x_m + Bd [r; x̄].
        for i in range(5):
            xm[i] = s[j, XM + i]
        for i in range(5):
            v = a[P_BD + 6 * i] * r
            for c in range(5):
                v += a[P_AD + 5 * i + c] * xm[c] + a[P_BD + 6 * i + 1 + c] * xb[c]
            s[j, XM + i] = v
        s[j, Z] += dt * (r - xb[track])


@dataclass(frozen=True)
class ActuatorModel:
    """What the saturation rule knows of the actuator (``harness.control.actuator``).

    Attributes
    ----------
    lo_rad, hi_rad : float
        Position limits (rad).
    alpha : float
        Lag factor per step, ``1 - exp(-dt/tau)``.
    max_step_rad : float
        Largest position change per step (rad): rate limit × dt.
    """

    lo_rad: float
    hi_rad: float
    alpha: float
    max_step_rad: float


NO_ACTUATOR = ActuatorModel(-math.inf, math.inf, 1.0, math.inf)


def pack(
    design: MMRACDesign,
    dt_s: float,
    trim_rad: float,
    actuator: ActuatorModel = NO_ACTUATOR,
    freeze: bool = False,
) -> np.ndarray:
    """One member's parameter row for the kernel (layout ``P_*``)."""
    row = np.zeros(N_PARAM)
    row[[P_LO, P_HI, P_ALPHA, P_MAXD, P_FREEZE]] = (
        actuator.lo_rad, actuator.hi_rad, actuator.alpha, actuator.max_step_rad, float(freeze),
    )  # fmt: skip
    row[[P_DT, P_TRIM, P_KSTICK, P_GR, P_KRB]] = (
        dt_s, trim_rad, design.k_stick_rad, design.gamma_r, design.kr_bound,
    )  # fmt: skip
    row[P_PB : P_PB + 5] = design.PB
    row[P_GX : P_GX + 5] = design.gamma_x
    row[P_KX0 : P_KX0 + 5] = design.kx0
    row[P_KXB : P_KXB + 5] = design.kx_bound
    row[P_AD : P_AD + 25] = design.Ad.ravel()
    row[P_BD : P_BD + 30] = design.Bd.ravel()
    return row


class MMRACBlock(Block):
    """M-MRAC elevator law, vectorised over members (all tracking the same state).

    Outputs at tick ``k``: the pitch command ``r``, the elevator command, the reference
    model's θ_m and q_m, the gains used at that tick and ``elevator_saturating`` (1 when
    the actuator cannot follow that command: rate or position limit). The plant integrator ``z``
    runs forward Euler at the base step, as in ``ServoBlock``.

    Parameters
    ----------
    designs : list of MMRACDesign
        One per member.
    dt_s : float
        Base step (s); the reference model was discretised at it.
    trim_rad : float
        Trim elevator δe_trim (rad).
    actuator : ActuatorModel, optional
        The actuator the law drives; with it the block reads ``elevator_rad`` (the
        surface position) to tell saturation. Without it nothing saturates.
    freeze : list of bool, optional
        Per member: freeze the adaptation while the actuator saturates
        (``MMRACConfig.saturation == "freeze"``). Default: no member freezes.
    """

    inputs: tuple[str, ...] = ("pilot_cmd", "du_m_s", "w_m_s", "q_rad_s", "theta_rad")
    outputs = (
        "pitch_cmd_rad", "elevator_cmd_rad", "theta_m_rad", "q_m_rad_s",
        "kx_0", "kx_1", "kx_2", "kx_3", "kx_4", "kr", "elevator_saturating",
    )  # fmt: skip
    dt_s: float  # the step the block was built for (s)

    def __init__(
        self,
        designs: list[MMRACDesign],
        dt_s: float,
        trim_rad: float = 0.0,
        actuator: ActuatorModel | None = None,
        freeze: list[bool] | None = None,
    ) -> None:
        self.n = len(designs)
        if len({d.servo.track for d in designs}) != 1:
            raise ValueError("all members of one M-MRAC block must track the same state")
        self.track = designs[0].servo.track
        self.designs = designs
        self.dt_s, self.trim_rad = float(dt_s), float(trim_rad)
        freeze = freeze or [False] * self.n
        self.params = np.stack([
            pack(d, dt_s, trim_rad, actuator or NO_ACTUATOR, f)
            for d, f in zip(designs, freeze, strict=True)
        ])  # fmt: skip
        self.kx0 = self.params[:, P_KX0 : P_KX0 + 5]
        self._has_actuator = actuator is not None
        if self._has_actuator:
            self.inputs = (*MMRACBlock.inputs, "elevator_rad")
        self._no_position = np.zeros(self.n)

    def reset(self, rngs: list[np.random.Generator]) -> np.ndarray:
        """State ``(n, 12)``: x_m (5), z, K_x (5), K_r; starts at trim with the LQR gains."""
        state = np.zeros((self.n, N_STATE))
        state[:, KX : KX + 5] = self.kx0
        return state

    def step(self, k: int, state: np.ndarray, u: Inputs, y: np.ndarray) -> None:
        if self._has_actuator:
            _mmrac_step(self.track, self.params, state, *u, y)
        else:
            _mmrac_step(self.track, self.params, state, *u, self._no_position, y)
