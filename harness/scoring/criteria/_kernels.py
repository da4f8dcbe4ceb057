"""numba kernels of the criteria's frequency responses, one loop over the frequencies.

``back_substitute`` (``_resolvent``): the back substitution with ``sI - T`` at many
``s``, as the vectorised numpy version did it state by state: row i's products with the
rows below summed in order, ``rhs`` added, one complex division by ``s - T_ii``; a
value moves at most by the products' summation order (a few ulp). ``closed_rate_loops``
(``rate_loop``): L and the OLOP ratio from the gain-free parts, numpy's operations in
numpy's order. Complex divisions are written as numpy forms them (Smith's scaling by the
larger part of the divisor); ``error_model="numpy"``: a division by zero gives inf/nan.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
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
                x[i, j, f] = _divide(num, den)


@njit(cache=True, error_model="numpy")
def closed_rate_loops(g, p, member, gains, big_l, big_q):  # pragma: no cover - compiled
    """Row r (vehicle ``member[r]`` at gain ``gains[r]``) at every grid frequency:
    ``big_l[r, f] = L``, ``big_q[r, f] = F / (1 + L)`` (``rate_loop``'s module
    docstring), from ``g`` ``(2, 2, V, F)`` and ``p`` ``(V, F)``, in place (the modulus
    is left to numpy: numba's complex ``abs`` is ten times slower)."""
    for r in range(member.size):
        v = member[r]
        k = complex(gains[r], 0.0)  # numpy's real * complex: the real made complex
        for f in range(p.shape[1]):
            g_tv, g_tr, g_xv, g_xr = g[0, 0, v, f], g[0, 1, v, f], g[1, 0, v, f], g[1, 1, v, f]
            kp = k * p[v, f]
            closing = 1.0 + kp * g_tr
            kp_xr = kp * g_xr
            loop = _divide(-(g_xv * closing - kp_xr * g_tv), closing)
            big_l[r, f] = loop
            big_q[r, f] = _divide(_divide(kp_xr, closing), 1.0 + loop)


@njit(cache=True, error_model="numpy", inline="always")
def _divide(a, b):  # pragma: no cover - compiled
    """``a / b`` (complex) as numpy's complex division forms it."""
    ar, ai, br, bi = a.real, a.imag, b.real, b.imag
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
