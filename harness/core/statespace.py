"""A SISO state-space model on numpy/scipy alone, and the few operations the run path
needs (series connection, ``tf2ss``, the delay's Padé approximant).

python-control imports ``matplotlib.pyplot`` when it loads (0.5 s of a quick start), and
``scipy.signal`` is a slow import too, so the run path does without both. Each operation
gives the same matrices as python-control's without slycot (``scipy.signal.tf2ss``,
``cont2discrete``, ``StateSpace.__mul__``, ``control.pade``), so results do not change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.core.memo import Memo, arrays_key, frozen_array


@dataclass(frozen=True, eq=False)
class StateSpace:
    """``x' = A x + B u``, ``y = C x + D u`` (continuous time; float arrays, 2-D)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __post_init__(self) -> None:
        n = np.asarray(self.A).shape[0] if np.size(self.A) else 0
        a = np.asarray(self.A, dtype=float).reshape(n, n)
        d = np.atleast_2d(np.asarray(self.D, dtype=float))
        object.__setattr__(self, "A", a)
        object.__setattr__(self, "B", np.asarray(self.B, dtype=float).reshape(n, d.shape[1]))
        object.__setattr__(self, "C", np.asarray(self.C, dtype=float).reshape(d.shape[0], n))
        object.__setattr__(self, "D", d)

    @property
    def nstates(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        """Number of inputs."""
        return self.D.shape[1]

    @property
    def noutputs(self) -> int:
        """Number of outputs."""
        return self.D.shape[0]

    def __neg__(self) -> StateSpace:
        return StateSpace(self.A, self.B, -self.C, -self.D)

    def to_control(self) -> Any:
        """The same model as a ``control.StateSpace`` (python-control's arithmetic,
        ``bode_plot``, ``nichols_plot``); imports python-control."""
        import control

        return control.ss(self.A, self.B, self.C, self.D)

    def __call__(self, s: np.ndarray | complex) -> np.ndarray:
        """SISO value ``C (sI - A)^-1 B + D`` at complex ``s`` (shaped like ``s``)."""
        s_arr = np.asarray(s, dtype=complex)
        flat = s_arr.reshape(-1)
        if self.nstates == 0:
            return np.full(s_arr.shape, complex(self.D[0, 0]))
        m = flat[:, None, None] * np.eye(self.nstates) - self.A
        x = np.linalg.solve(m, np.broadcast_to(self.B, (flat.size, *self.B.shape)))
        value = (self.C @ x)[:, 0, 0] + self.D[0, 0]
        return value.reshape(s_arr.shape) if s_arr.ndim else value[0]


def series(second: StateSpace, first: StateSpace) -> StateSpace:
    """``first`` then ``second`` (python-control's ``second * first``): states of
    ``first`` first."""
    n1, n2 = first.nstates, second.nstates
    a = np.block([[first.A, np.zeros((n1, n2))], [second.B @ first.C, second.A]])
    b = np.concatenate((first.B, second.B @ first.D), axis=0)
    c = np.concatenate((second.D @ first.C, second.C), axis=1)
    return StateSpace(a, b, c, second.D @ first.D)


def tf2ss(num: np.ndarray, den: np.ndarray) -> StateSpace:
    """Controllable canonical realization of ``num/den``: ``scipy.signal.tf2ss``'s
    matrices (the same operations, without importing ``scipy.signal``, a slow import);
    a static gain has no states (as python-control's conversion)."""
    num, den = np.atleast_1d(np.asarray(num, float)), np.atleast_1d(np.asarray(den, float))
    if len(num) == 1 and len(den) == 1:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                          np.array([[num[0] / den[0]]]))  # fmt: skip
    if den[0] == 0 or len(num) > len(den) or np.isclose(num[0] / den[0], 0.0, rtol=0, atol=1e-14):
        from scipy.signal import tf2ss as scipy_tf2ss  # leading zeros: scipy's own rules

        return StateSpace(*scipy_tf2ss(num, den))
    num, den = num / den[0], den / den[0]
    k = len(den)
    num = np.hstack((np.zeros(k - len(num)), num))
    a = np.r_[-np.array([den[1:]]), np.eye(k - 2, k - 1)]
    c = np.array([num[1:]]) - np.outer(num[:1], den[1:])
    return StateSpace(a, np.eye(k - 1, 1), c, np.array([[num[0]]]))


def zoh(model: StateSpace, dt_s: float) -> StateSpace:
    """Zero-order-hold discretisation at ``dt_s``: ``scipy.signal.cont2discrete``'s
    ``zoh`` (one matrix exponential of ``[[A, B], [0, 0]] dt``), without ``scipy.signal``.

    The discrete A and B depend on the continuous A, B and ``dt_s`` alone: they are
    remembered by their exact values (``_EXPM``), so the pilots of an onset search, which
    differ only in gain (C and D), share one exponential. They are read-only."""
    ad, bd = zoh_matrices(model.A, model.B, dt_s)
    return StateSpace(ad, bd, model.C, model.D)


def zoh_matrices(a: np.ndarray, b: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Ad, Bd)`` of ``x' = A x + B u`` with ``u`` held over ``dt_s`` (``b`` ``(n, m)``),
    each distinct ``(A, B, dt_s)`` computed once per process; read-only."""
    n = a.shape[0]
    key = (*arrays_key(a, b), float(dt_s))
    ms = _EXPM.get(key, lambda: _zoh_rows(a, b, dt_s))
    return ms[:, :n], ms[:, n:]


# distinct (A, B, dt) of a process: a few pilot models, an aircraft's plant per design
_EXPM: Memo[np.ndarray] = Memo(4096)


def _zoh_rows(a: np.ndarray, b: np.ndarray, dt_s: float) -> np.ndarray:
    """``[Ad, Bd]``: the first n rows of ``expm([[A, B], [0, 0]] dt)`` (read-only)."""
    from scipy.linalg import expm

    n, m = b.shape
    em = np.vstack((np.hstack((a, b)), np.zeros((m, n + m))))
    return frozen_array(expm(dt_s * em)[:n, :])


def pade(delay_s: float, order: int) -> tuple[list[float], list[float]]:
    """Padé approximant ``(num, den)`` of ``e^{-τs}`` of equal orders, the same
    coefficients as ``control.pade`` (Golub & Van Loan, Alg. 11.3.1); ``([1], [1])``
    for τ = 0."""
    if not delay_s >= 0:
        raise ValueError(f"delay must be >= 0 s, got {delay_s!r}")
    if delay_s == 0:
        return [1.0], [1.0]
    n = order
    num = [0.0] * (n + 1)
    num[-1] = 1.0
    cn = 1.0
    for k in range(1, n + 1):
        cn *= -delay_s * (n - k + 1) / (n + n - k + 1) / k
        num[n - k] = cn
    den = [0.0] * (n + 1)
    den[-1] = 1.0
    cd = 1.0
    for k in range(1, n + 1):
        cd *= delay_s * (n - k + 1) / (n + n - k + 1) / k
        den[n - k] = cd
    return [c / den[0] for c in num], [c / den[0] for c in den]
