"""The eigenvalue problems of many systems at once, each matrix's answer the same bits
as its own call: ``np.linalg.eigvals`` of a stack runs LAPACK on each matrix as a call
of its own does (the workspace depends on the size only), so a batch's aircraft share
one call per state dimension instead of one each. For ``as_rational(...,
eigenvalues=...)`` and ``Rational.roots`` (``aircraft_columns.controlled_elements``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from harness.core.statespace import StateSpace


def ss_eigenvalues(
    systems: Sequence[StateSpace],
) -> list[tuple[np.ndarray, np.ndarray] | None]:
    """``(eigvals(A), eigvals(A - B C))`` of each SISO realization with n >= 1 states
    and finite matrices (else None), those of one n by one stacked ``np.linalg.eigvals``
    each (LAPACK on each matrix, as a call of its own): what ``as_rational`` computes
    of them, for ``as_rational(system, eigenvalues=...)``."""
    out: list[tuple[np.ndarray, np.ndarray] | None] = [None] * len(systems)
    by_n: dict[int, list[int]] = {}
    for i, sys_ in enumerate(systems):
        if not isinstance(sys_, StateSpace):
            continue
        a, b, c = (np.asarray(m, dtype=float) for m in (sys_.A, sys_.B, sys_.C))
        n = a.shape[0] if a.ndim == 2 else 0
        if n and a.shape == (n, n) and b.shape == (n, 1) and c.shape == (1, n):
            if all(np.all(np.isfinite(m)) for m in (a, b, c)):
                by_n.setdefault(n, []).append(i)
    for members in by_n.values():
        mats = [[np.asarray(m, dtype=float) for m in (systems[i].A, systems[i].B, systems[i].C)]
                for i in members]  # fmt: skip
        own = np.linalg.eigvals(np.stack([a for a, _, _ in mats]))
        closed = np.linalg.eigvals(np.stack([a - b @ c for a, b, c in mats]))
        for k, i in enumerate(members):
            out[i] = (own[k], closed[k])
    return out


def polynomial_roots(polys: Sequence[np.ndarray]) -> list[np.ndarray]:
    """``np.roots`` of each real polynomial (highest power first), its operations: the
    companion matrices of one size by one stacked ``np.linalg.eigvals`` (LAPACK on each
    matrix, as a call of its own), the roots at zero appended."""
    out: list[np.ndarray] = [np.empty(0)] * len(polys)
    by_size: dict[int, list[tuple[int, np.ndarray, int]]] = {}
    for i, p in enumerate(polys):
        p = np.asarray(p, dtype=float)
        non_zero = np.nonzero(p)[0]
        if p.ndim != 1 or len(non_zero) < 2:
            out[i] = np.roots(p)  # a constant or a monomial: numpy's own
            continue
        trailing = len(p) - int(non_zero[-1]) - 1
        p = p[int(non_zero[0]) : int(non_zero[-1]) + 1]
        companion = np.diag(np.ones((len(p) - 2,), p.dtype), -1)
        companion[0, :] = -p[1:] / p[0]
        by_size.setdefault(len(p), []).append((i, companion, trailing))
    for group in by_size.values():
        roots = np.linalg.eigvals(np.stack([a for _, a, _ in group]))
        for (i, _, trailing), r in zip(group, roots, strict=True):
            out[i] = np.hstack((r, np.zeros(trailing, r.dtype)))
    return out
