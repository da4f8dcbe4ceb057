"""numba kernels of the criteria's frequency responses, one loop over the frequencies.

``back_substitute`` (``_resolvent``): the back substitution with ``sI - T`` at many
``s``, as the vectorised numpy version did it state by state: row i's products with the
rows below summed in order, ``rhs`` added, one division by ``s - T_ii``; a value moves
at most by the products' rounding (numpy's may fuse them). ``closed_rate_loops``
(``rate_loop``): L and F / (1 + L) from the gain-free parts, numpy's operations in
numpy's order. Complex divisions are written as numpy forms them (Smith's scaling by the
larger part of the divisor; a plain division by the squared modulus moved the
ill-conditioned OLOP gain 5e-9 relative). ``error_model="numpy"``: a division by zero
gives inf/nan, as in numpy.
"""

from __future__ import annotations

import numpy as np

from harness.core.jit import njit


@njit(cache=True, error_model="numpy")
def back_substitute(t, rhs, s, x):  # pragma: no cover - compiled
    """``x[:, :, f] = (s[f] I - t)^-1 rhs`` for every f: ``t`` ``(n, n)`` upper
    triangular complex, ``rhs`` ``(n, m)`` complex, ``s`` ``(F,)`` complex, ``x``
    ``(n, m, F)`` complex, written in place. Real and imaginary parts are kept apart
    (the loops over the frequencies vectorise)."""
    n, m = rhs.shape
    size = s.size
    xr, xi = np.empty((n, size)), np.empty((n, size))
    ar, ai = np.empty(size), np.empty(size)
    sr, si = s.real.copy(), s.imag.copy()
    for j in range(m):
        for i in range(n - 1, -1, -1):
            ar[:] = 0.0
            ai[:] = 0.0
            for k in range(i + 1, n):
                tr, ti = t[i, k].real, t[i, k].imag
                for f in range(size):
                    ar[f] += tr * xr[k, f] - ti * xi[k, f]
                    ai[f] += tr * xi[k, f] + ti * xr[k, f]
            rr, ri = rhs[i, j].real, rhs[i, j].imag
            dr, di = t[i, i].real, t[i, i].imag
            for f in range(size):
                z = _divide(complex(ar[f] + rr, ai[f] + ri), complex(sr[f] - dr, si[f] - di))
                xr[i, f], xi[i, f] = z.real, z.imag
        for i in range(n):
            for f in range(size):
                x[i, j, f] = complex(xr[i, f], xi[i, f])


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
    """``a / b`` (complex) as numpy's complex division forms it (Smith's: scaled by the
    larger part of ``b``; ``b = 0`` gives inf/nan), its branches as selects, so that a
    loop of divisions vectorises."""
    ar, ai, br, bi = a.real, a.imag, b.real, b.imag
    swap = abs(br) < abs(bi)
    big = bi if swap else br
    small = br if swap else bi
    rat = small / big
    scl = 1.0 / (big + small * rat)
    re = ((ai if swap else ar) + (ar if swap else ai) * rat) * scl
    im = ((ai * rat if swap else ai) - (ar if swap else ar * rat)) * scl
    zero = big == 0.0
    return complex(ar / abs(br) if zero else re, ai / abs(bi) if zero else im)
