"""Frequency responses ``C (sI - A)^-1 B + D`` of one state-space model at many ``s``.

``A`` is reduced once to complex Schur form ``T = U^H A U`` (unitary U, upper triangular
T, scipy's LAPACK ``gees``), so each frequency costs one back substitution with
``sI - T``: n divisions and one row of products per state, vectorised over the
frequencies, without pivoting (a triangular solve needs none) and without a LAPACK call
per frequency. A unitary similarity and a triangular solve are both backward stable,
as a dense LU of ``sI - A`` is. Few frequencies at once (root refinement) take numpy's
batched dense solve, which is cheaper there.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import schur

from harness.scoring.criteria._kernels import back_substitute, stacked_back_substitute

DENSE_BELOW = 24  # frequencies: fewer than this take numpy's batched dense solve


class Resolvent:
    """``C (sI - A)^-1 B + D`` of ``(A, B, C, D)`` (any number of inputs and outputs).

    Parameters
    ----------
    a, b, c, d : ndarray
        ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> None:
        a = np.asarray(a, dtype=float)
        self.n = a.shape[0]
        self.a = a
        self.b = np.asarray(b, dtype=float)
        self.c = np.asarray(c, dtype=float)
        self.d = np.asarray(d, dtype=float)
        if self.n:
            t, u = schur(a, output="complex")
            self.t, self.ub, self.cu = np.asarray(t), u.conj().T @ self.b, self.c @ u

    def negated(self) -> Resolvent:
        """The resolvent of ``(A, B, -C, -D)``: the same Schur form, ``C U`` negated."""
        out = Resolvent.__new__(Resolvent)
        out.n, out.a, out.b, out.c, out.d = self.n, self.a, self.b, -self.c, -self.d
        if self.n:
            out.t, out.ub, out.cu = self.t, self.ub, -self.cu
        return out

    def values(self, s: np.ndarray) -> np.ndarray:
        """Responses at each complex ``s`` (1-D): shape ``(len(s), p, m)``."""
        s = np.asarray(s, dtype=complex).reshape(-1)
        if self.n == 0:
            return np.broadcast_to(self.d.astype(complex), (s.size, *self.d.shape)).copy()
        if s.size < DENSE_BELOW:
            m = s[:, None, None] * np.eye(self.n) - self.a
            x = np.linalg.solve(m, np.broadcast_to(self.b, (s.size, *self.b.shape)))
            return self.c @ x + self.d
        x = triangular_solve(self.t, self.ub, s).reshape(self.n, -1)
        y = (self.cu @ x).reshape(self.c.shape[0], self.b.shape[1], s.size)
        return np.moveaxis(y, 2, 0) + self.d  # (p, m, F) -> (F, p, m)


def siso_values(resolvent: Resolvent, s: np.ndarray) -> np.ndarray:
    """``resolvent.values(s)[:, 0, 0]`` of a single-input single-output resolvent, the
    same operations without the ``(F, 1, 1)`` layout (s 1-D, complex)."""
    if resolvent.n == 0 or s.size < DENSE_BELOW:
        return resolvent.values(s)[:, 0, 0]
    x = triangular_solve(resolvent.t, resolvent.ub, s).reshape(resolvent.n, -1)
    return (resolvent.cu @ x)[0] + resolvent.d[0, 0]


def dense_values(resolvents: list[Resolvent], s: np.ndarray) -> np.ndarray:
    """``resolvents[i].values(s[i])`` of SISO resolvents of one state dimension n >= 1,
    every pair by one batched dense solve (``(len(s),)`` complex): what ``values`` computes
    below ``DENSE_BELOW`` frequencies (each matrix its own LAPACK solve), to the bit."""
    a = np.stack([r.a for r in resolvents])
    b, c = np.stack([r.b for r in resolvents]), np.stack([r.c for r in resolvents])
    d = np.stack([r.d for r in resolvents])
    m = np.asarray(s, complex)[:, None, None] * np.eye(a.shape[1]) - a
    return (c @ np.linalg.solve(m, b) + d)[:, 0, 0]


def triangular_solve(t: np.ndarray, rhs: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``(sI - t)^-1 rhs`` for each ``s`` (1-D), ``t`` ``(n, n)`` upper triangular,
    ``rhs`` ``(n, m)``: shape ``(n, m, len(s))``, by back substitution over the states
    (the compiled loop of ``_kernels``)."""
    n, m = rhs.shape
    x = np.empty((n, m, s.size), dtype=complex)
    back_substitute(
        np.ascontiguousarray(t, dtype=complex),
        np.ascontiguousarray(rhs, dtype=complex),
        np.ascontiguousarray(s, dtype=complex),
        x,
    )
    return x


class ResolventStack:
    """The SISO values of many ``Resolvent`` objects of one state dimension n >= 1 at
    ``(member, s)`` pairs: the same back substitution with ``sI - T``, vectorised over
    the pairs (each pair its own system's Schur form), for root refinements.

    Parameters
    ----------
    resolvents : sequence of Resolvent
        Single-input single-output, all with the same ``n >= 1``.
    """

    def __init__(self, resolvents: list[Resolvent]) -> None:
        self.t = np.stack([r.t for r in resolvents]).astype(complex)  # (V, n, n)
        self.ub = np.stack([r.ub[:, 0] for r in resolvents]).astype(complex)  # (V, n)
        self.cu = np.stack([r.cu[0] for r in resolvents]).astype(complex)  # (V, n)
        self.d = np.array([r.d[0, 0] for r in resolvents], dtype=float)

    def values(self, member: np.ndarray, s: np.ndarray) -> np.ndarray:
        """``C (s_i I - A)^-1 B + D`` of system ``member[i]`` at ``s[i]`` (complex): the
        back substitution of every pair in one compiled loop (``_kernels``), the
        operations of the numpy form (row products summed by ``einsum``, numpy's
        division), to the bit."""
        out = np.empty(np.size(member), dtype=complex)
        stacked_back_substitute(self.t, self.ub, self.cu, self.d,
                                np.asarray(member, np.int64).reshape(-1),
                                np.asarray(s, complex).reshape(-1), out)  # fmt: skip
        return out
