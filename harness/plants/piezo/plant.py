"""Piezo stage plant: true PI hysteresis, first-order dynamics, capacitive sensor.

Per tick (10 kHz), with the voltage ``v_k`` held over the tick:

    h_k = H_true[clip(v_k)],  g_k = h_k (1 − b h_k / s) / (1 − b)          (static, m)
    T(q) = T_min + (T_max − T_min) · clip(q / s, 0, 1)                     (s)
    q_{k+1} = g_k + d_k + (q_k − g_k − d_k) · exp(−dt / T(q_k))            (exact, T frozen)
    y = fast pole pair ω²/(s² + 2ζωs + ω²) driven by (q_k + q_{k+1}) / 2    (unmodelled)
    y_meas = quantise(y + noise, lsb)

so ``T(1+Δ) q̇ + q = H[v] + d`` with ``T(1+Δ)`` between T_min and T_max.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.plants.piezo.config import PlantConfig
from harness.plants.piezo.hysteresis import PIModel

_NOISE_CHUNK = 4096


def true_hysteresis(cfg: PlantConfig) -> PIModel:
    """The plant's own PI operator (V → m), before the concave bow."""
    hc = cfg.hysteresis
    r = np.arange(hc.n_operators) * hc.r_max_volt / hc.n_operators
    dens = np.exp(-r / hc.decay_volt)
    dens[0] = 0.0
    w = np.zeros_like(r)
    w[0] = hc.linear_weight_fraction
    if hc.n_operators > 1:
        w[1:] = dens[1:] / dens[1:].sum() * (1.0 - hc.linear_weight_fraction)
    v = cfg.amplifier.v_max_volt
    h_top = float(np.sum(w * np.maximum(v - r, 0.0)))  # first loading curve at v_max
    return PIModel(w=w * hc.stroke_m / h_top, r=r, y0=np.zeros_like(r))


def _fast_zoh(omega: float, zeta: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    a = np.array([[0.0, 1.0], [-(omega**2), -2.0 * zeta * omega]])
    b = np.array([0.0, omega**2])
    big = np.zeros((3, 3))
    big[:2, :2] = a * dt_s
    big[:2, 2] = b * dt_s
    from scipy.linalg import expm  # scipy only when a plant is built

    e = expm(big)
    return e[:2, :2].copy(), e[:2, 2].copy()


@dataclass
class PlantState:
    play: np.ndarray  # (n, m) play-operator states (V)
    q: np.ndarray  # (n,) first-order output (m)
    fast: np.ndarray  # (n, 2) fast pole pair state [y, ẏ]
    rngs: list[np.random.Generator]  # one per member
    noise: np.ndarray  # (chunk, n) standard normals
    pos: int


@njit(cache=True)
def plant_step(
    k, v, dt, r, w, vmin, vmax, stroke, bow, tmin, tmax, dbias, damp, dfreq,
    fast_on, ad, bd, play, q, fast, noise, sigma, lsb, y_out, meas_out,
):  # fmt: skip
    """Advance all members one tick; writes ``y_{k+1}`` and ``y_meas_{k+1}``."""
    n, m = play.shape
    d = dbias + damp * np.sin(2.0 * np.pi * dfreq * k * dt)
    for j in range(n):
        x = min(max(v[j], vmin), vmax)
        h = 0.0
        for i in range(m):
            s = play[j, i]
            if s < x - r[i]:
                s = x - r[i]
            elif s > x + r[i]:
                s = x + r[i]
            play[j, i] = s
            h += w[i] * s
        g = h * (1.0 - bow * h / stroke) / (1.0 - bow)
        frac = min(max(q[j] / stroke, 0.0), 1.0)
        tau = tmin + (tmax - tmin) * frac
        target = g + d
        q_new = target + (q[j] - target) * np.exp(-dt / tau)
        if fast_on:
            drive = 0.5 * (q[j] + q_new)
            p0 = ad[0, 0] * fast[j, 0] + ad[0, 1] * fast[j, 1] + bd[0] * drive
            p1 = ad[1, 0] * fast[j, 0] + ad[1, 1] * fast[j, 1] + bd[1] * drive
            fast[j, 0] = p0
            fast[j, 1] = p1
            y = p0
        else:
            y = q_new
        q[j] = q_new
        y_out[j] = y
        ym = y + sigma * noise[j]
        if lsb > 0.0:
            ym = np.round(ym / lsb) * lsb
        meas_out[j] = ym


def _draw(rngs: list[np.random.Generator], n_ticks: int) -> np.ndarray:
    """Standard normals (n_ticks, n): column ``j`` from member ``j``'s own generator."""
    return np.column_stack([g.standard_normal(n_ticks) for g in rngs])


class PiezoPlant(Block):
    """Piezo stage for ``n`` members sharing one plant data file.

    Parameters
    ----------
    cfg : PlantConfig
        Plant data (``aircraft/piezo_pst150.yaml``).
    n : int
        Members.
    dt_s : float
        Step (s), 1e-4 for the paper's 10 kHz.
    v_init_volt : float
        Voltage the stage rests at when the run starts (reached by monotone loading).
    """

    inputs = ("v_volt",)
    outputs = ("y_m", "y_meas_m")
    dt_s: float  # the step the block was built for (s)
    feedthrough = False

    def __init__(
        self, cfg: PlantConfig, n: int = 1, dt_s: float = 1e-4, v_init_volt: float = 0.0
    ) -> None:
        self.cfg = cfg
        self.n = int(n)
        self.dt_s = float(dt_s)
        self.v_init_volt = float(v_init_volt)
        self.model = true_hysteresis(cfg)
        dyn = cfg.dynamics
        self.fast_on = dyn.fast_omega_rad_s > 0
        omega = dyn.fast_omega_rad_s if self.fast_on else 1.0
        self.ad, self.bd = _fast_zoh(omega, dyn.fast_zeta, self.dt_s)
        hc, dist, amp = cfg.hysteresis, cfg.disturbance, cfg.amplifier
        self._consts = (
            self.dt_s, self.model.r, self.model.w, amp.v_min_volt, amp.v_max_volt,
            hc.stroke_m, hc.bow, dyn.t_min_s, dyn.t_max_s, dist.bias_m, dist.amp_m,
            dist.freq_hz, self.fast_on, self.ad, self.bd,
        )  # fmt: skip

    def static_output_m(self, v_volt: float) -> float:
        """Displacement at rest after loading monotonically from 0 V to ``v_volt``."""
        hc = self.cfg.hysteresis
        v = min(max(v_volt, self.cfg.amplifier.v_min_volt), self.cfg.amplifier.v_max_volt)
        h = float(np.sum(self.model.w * np.clip(0.0, v - self.model.r, v + self.model.r)))
        return h * (1.0 - hc.bow * h / hc.stroke_m) / (1.0 - hc.bow)

    def reset(self, rngs: list[np.random.Generator]) -> PlantState:
        v = self.v_init_volt
        r = self.model.r
        play = np.tile(np.clip(0.0, v - r, v + r), (self.n, 1))
        q0 = self.static_output_m(v) + self.cfg.disturbance.bias_m
        return PlantState(
            play=play,
            q=np.full(self.n, q0),
            fast=np.tile([q0, 0.0], (self.n, 1)),
            rngs=list(rngs),
            noise=_draw(rngs, _NOISE_CHUNK),
            pos=0,
        )

    def initial_output(self, state: PlantState, y: np.ndarray) -> None:
        y[0] = state.q
        y[1] = state.q  # the first sample is exact; noise starts with y_1

    def step(self, k: int, state: PlantState, u: Inputs, y: np.ndarray) -> None:
        if state.pos == _NOISE_CHUNK:
            state.noise = _draw(state.rngs, _NOISE_CHUNK)
            state.pos = 0
        noise = state.noise[state.pos]
        state.pos += 1
        sensor = self.cfg.sensor
        plant_step(
            k, u[0], *self._consts, state.play, state.q, state.fast, noise,
            sensor.noise_std_m, sensor.lsb_m, y[0], y[1],
        )  # fmt: skip

    def open_loop(self, v_volt: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Measured displacement ``y_meas_{k+1}`` (N,) for voltages ``v_k``, member 0."""
        state = self.reset([rng] * self.n)
        noise = rng.standard_normal(v_volt.size)
        sensor = self.cfg.sensor
        return _open_loop(
            np.ascontiguousarray(v_volt, dtype=float), self._consts, state.play[:1],
            state.q[:1], state.fast[:1], noise, sensor.noise_std_m, sensor.lsb_m,
        )  # fmt: skip


@njit(cache=True)
def _open_loop(v, consts, play, q, fast, noise, sigma, lsb):
    out = np.empty(v.size)
    y = np.empty(1)
    ym = np.empty(1)
    vk = np.empty(1)
    nk = np.empty(1)
    for k in range(v.size):
        vk[0] = v[k]
        nk[0] = noise[k]
        plant_step(k, vk, *consts, play, q, fast, nk, sigma, lsb, y, ym)
        out[k] = ym[0]
    return out
