"""Prandtl–Ishlinskii (PI) hysteresis: play operators, Kuhnen's inverse, identification.

A PI operator is a weighted sum of play (backlash) operators

    y_i(k) = max(x(k) − r_i, min(x(k) + r_i, y_i(k−1))),   y_i(−1) = y0_i,
    H[x](k) = Σ_i w_i y_i(k),

with thresholds ``0 = r_0 < r_1 < … < r_{m−1}``. Input and output units are whatever
the caller uses (V → m for the piezo; m → V for the inverse).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.errors import UserError
from harness.core.jit import njit


@dataclass(frozen=True)
class PIModel:
    """PI operator parameters.

    Parameters
    ----------
    w : ndarray, shape (m,)
        Weights (output unit per input unit).
    r : ndarray, shape (m,)
        Thresholds (input unit), ``r[0] == 0`` and strictly increasing.
    y0 : ndarray, shape (m,)
        Initial play-operator states (input unit).
    """

    w: np.ndarray
    r: np.ndarray
    y0: np.ndarray

    def __post_init__(self) -> None:
        w, r, y0 = (np.asarray(a, dtype=float) for a in (self.w, self.r, self.y0))
        object.__setattr__(self, "w", w)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "y0", y0)
        if w.ndim != 1 or w.shape != r.shape or w.shape != y0.shape or w.size == 0:
            raise UserError(
                f"PI model: w, r and y0 must be 1-D of one length, got shapes "
                f"{w.shape}, {r.shape}, {y0.shape}"
            )
        if r[0] != 0.0 or np.any(np.diff(r) <= 0):
            raise UserError(
                f"PI model: thresholds r must start at 0 and increase strictly, got {r.tolist()}"
            )
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(y0))):
            raise UserError("PI model: weights w and initial states y0 must be finite")

    @property
    def n_operators(self) -> int:
        return int(self.w.size)

    def apply(self, x: np.ndarray) -> np.ndarray:
        """Output ``H[x]`` for a whole signal, starting from ``y0``."""
        return self.apply_with_states(x)[0]

    def apply_with_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Output and the final play states (to continue streaming from)."""
        state = self.y0.copy()
        y = pi_signal(np.ascontiguousarray(x, dtype=float), self.r, self.w, state)
        return y, state


@njit(cache=True)
def pi_signal(x: np.ndarray, r: np.ndarray, w: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Stream a signal ``x`` (N,) through one PI operator; ``state`` (m,) is updated."""
    n_t = x.shape[0]
    m = r.shape[0]
    out = np.empty(n_t)
    for k in range(n_t):
        acc = 0.0
        xk = x[k]
        for i in range(m):
            s = state[i]
            lo = xk - r[i]
            hi = xk + r[i]
            if s < lo:
                s = lo
            elif s > hi:
                s = hi
            state[i] = s
            acc += w[i] * s
        out[k] = acc
    return out


@njit(cache=True)
def pi_batch_step(
    x: np.ndarray, r: np.ndarray, w: np.ndarray, state: np.ndarray, out: np.ndarray
) -> None:
    """One tick for ``n`` members: ``x`` (n,), ``r``/``w``/``state`` (n, m), ``out`` (n,)."""
    n, m = r.shape
    for j in range(n):
        acc = 0.0
        xk = x[j]
        for i in range(m):
            s = state[j, i]
            lo = xk - r[j, i]
            hi = xk + r[j, i]
            if s < lo:
                s = lo
            elif s > hi:
                s = hi
            state[j, i] = s
            acc += w[j, i] * s
        out[j] = acc


def play_matrix(x: np.ndarray, r: np.ndarray, y0: np.ndarray | None = None) -> np.ndarray:
    """Play-operator outputs, shape (N, m): the regressors of the identification."""
    r = np.asarray(r, dtype=float)
    x = np.ascontiguousarray(x, dtype=float)
    y0 = np.zeros_like(r) if y0 is None else np.asarray(y0, dtype=float)
    cols = np.empty((x.size, r.size))
    for i in range(r.size):
        state = y0[i : i + 1].copy()
        cols[:, i] = pi_signal(x, r[i : i + 1], np.ones(1), state)
    return cols


def admissible(model: PIModel) -> bool:
    """Whether ``y0`` is a state some input history can produce:
    ``|y0_i − y0_{i−1}| ≤ r_i − r_{i−1}``. The inverse is exact only from such states."""
    return bool(np.all(np.abs(np.diff(model.y0)) <= np.diff(model.r) * (1 + 1e-12)))


def inverse(model: PIModel) -> PIModel:
    """Kuhnen's analytic inverse, itself a PI operator (output unit → input unit).

    ``w'_0 = 1/w_0``, ``w'_i = −w_i / (W_i W_{i−1})`` with ``W_i = w_0 + … + w_i``,
    ``r'_i = Σ_{j≤i} w_j (r_i − r_j)``, ``y'0_i = Σ_{j≤i} w_j y0_i + Σ_{j>i} w_j y0_j``.

    Raises
    ------
    UserError
        When a partial sum ``W_i`` is not positive (the PI operator is then not
        strictly increasing and has no inverse).
    """
    w, r, y0 = model.w, model.r, model.y0
    big_w = np.cumsum(w)
    bad = np.flatnonzero(big_w <= 0)
    if bad.size:
        i = int(bad[0])
        raise UserError(
            f"PI model: weights w have no inverse: the partial sum W_{i} = w_0 + … + w_{i} = "
            f"{big_w[i]:.6g} is not positive; every partial sum must be > 0 (w_0 > 0 and "
            f"non-negative weights always qualify)"
        )
    w_inv = np.empty_like(w)
    w_inv[0] = 1.0 / w[0]
    w_inv[1:] = -w[1:] / (big_w[1:] * big_w[:-1])
    r_inv = np.array([np.sum(w[: i + 1] * (r[i] - r[: i + 1])) for i in range(r.size)])
    tail = np.concatenate([np.cumsum((w * y0)[::-1])[::-1][1:], [0.0]])  # Σ_{j>i} w_j y0_j
    y0_inv = big_w * y0 + tail
    return PIModel(w=w_inv, r=r_inv, y0=y0_inv)


def equal_thresholds(span: float, n_operators: int) -> np.ndarray:
    """Thresholds ``r_i = i · span / (2 m)``: play operators wider than half the input
    span never turn round on a full loop, so they carry no hysteresis information."""
    if n_operators < 1:
        raise UserError(f"n_operators must be >= 1, got {n_operators}")
    if not span > 0:
        raise UserError(f"identification input must vary (span {span})")
    return np.arange(n_operators) * span / (2.0 * n_operators)


@dataclass(frozen=True)
class Identification:
    """Result of :func:`identify`: the model and its fit residual (output unit)."""

    model: PIModel
    rms_residual: float
    max_residual: float


def identify(
    x: np.ndarray, y: np.ndarray, n_operators: int, r: np.ndarray | None = None
) -> Identification:
    """Least-squares PI weights (non-negative, ``scipy.optimize.nnls``) from a loop.

    Parameters
    ----------
    x, y : ndarray, shape (N,)
        Input and measured output, starting from zero play states.
    n_operators : int
        Number of play operators ``m``.
    r : ndarray, optional
        Thresholds; default :func:`equal_thresholds` over the input span.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise UserError(f"identify: x and y must be 1-D of one length, got {x.shape}, {y.shape}")
    r = equal_thresholds(float(np.ptp(x)), n_operators) if r is None else np.asarray(r, float)
    phi = play_matrix(x, r)
    from scipy.optimize import nnls  # scipy only when a model is identified

    w, _ = nnls(phi, y)
    if w[0] <= 0:
        raise UserError("identify: the fitted linear weight w_0 is 0; the loop has no slope")
    res = y - phi @ w
    model = PIModel(w=w, r=r, y0=np.zeros_like(r))
    return Identification(model, float(np.sqrt(np.mean(res**2))), float(np.max(np.abs(res))))
