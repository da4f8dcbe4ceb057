"""numba kernel of ``_resolvent``: the back substitution with ``sI - T`` at many ``s``.

The arithmetic is the vectorised numpy version's, state by state: row i's products with
the rows below summed in order, ``rhs`` added, then one complex division by ``s - T_ii``
written as numpy's (Smith's scaling by the larger part of the divisor), so a value moves
at most by the summation order of the products (a few ulp).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def back_substitute(t, rhs, s, x):  # pragma: no cover - compiled
    """``x[:, :, f] = (s[f] I - t)^-1 rhs`` for every f: ``t`` ``(n, n)`` upper
    triangular complex, ``rhs`` ``(n, m)`` complex, ``s`` ``(F,)`` complex, ``x``
    ``(n, m, F)`` complex, written in place."""
    n, m = rhs.shape
    size = s.size
    acc = np.empty(size, dtype=np.complex128)
    for i in range(n - 1, -1, -1):
        d = t[i, i]
        for j in range(m):
            for f in range(size):
                acc[f] = 0.0
            for k in range(i + 1, n):
                tk = t[i, k]
                for f in range(size):
                    acc[f] += tk * x[k, j, f]
            r = rhs[i, j]
            for f in range(size):
                num = acc[f] + r
                den = s[f] - d
                x[i, j, f] = _divide(num.real, num.imag, den.real, den.imag)


@njit(cache=True, inline="always")
def _divide(ar, ai, br, bi):  # pragma: no cover - compiled
    """``(ar + i ai) / (br + i bi)`` as numpy's complex division forms it."""
    abs_br, abs_bi = abs(br), abs(bi)
    if abs_br >= abs_bi:
        if abs_br == 0.0 and abs_bi == 0.0:
            return complex(ar / abs_br, ai / abs_bi)
        rat = bi / br
        scl = 1.0 / (br + bi * rat)
        return complex((ar + ai * rat) * scl, (ai - ar * rat) * scl)
    rat = br / bi
    scl = 1.0 / (bi + br * rat)
    return complex((ar * rat + ai) * scl, (ai * rat - ar) * scl)
