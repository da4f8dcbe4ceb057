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

The others replace numpy forms to the bit (their tests compare them bit for bit):
``unwrap_into`` (``np.unwrap`` along rows) and ``unwrapped_at`` (the same at chosen
columns only, the angles of the steps that can wrap only); ``level_brackets`` and
``period_brackets`` (``_loop_rows``' crossing scans); ``illinois_points`` and
``illinois_update`` (``refine_rows``' step); ``stacked_back_substitute``
(``ResolventStack.values``: ``einsum``'s sums, numpy's division).
"""

from __future__ import annotations

import math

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
def closed_rate_loops(g, p, g_row, p_row, gains, big_l, big_q):  # pragma: no cover - compiled
    """Row r (aircraft ``g_row[r]``, pilot path ``p_row[r]``, gain ``gains[r]``) at every
    grid frequency: ``big_l[r, f] = L``, ``big_q[r, f] = F / (1 + L)`` (``rate_loop``'s
    module docstring), from ``g`` ``(2, 2, A, F)`` and ``p`` ``(P, F)``, in place (the
    modulus is left to numpy: numba's complex ``abs`` is ten times slower)."""
    for r in range(g_row.size):
        v, w = g_row[r], p_row[r]
        k = complex(gains[r], 0.0)  # numpy's real * complex: the real made complex
        for f in range(p.shape[1]):
            g_tv, g_tr, g_xv, g_xr = g[0, 0, v, f], g[0, 1, v, f], g[1, 0, v, f], g[1, 1, v, f]
            kp = k * p[w, f]
            closing = 1.0 + kp * g_tr
            kp_xr = kp * g_xr
            loop = _divide(-(g_xv * closing - kp_xr * g_tv), closing)
            big_l[r, f] = loop
            big_q[r, f] = _divide(_divide(kp_xr, closing), 1.0 + loop)


@njit(cache=True, error_model="numpy")
def unwrapped_at(values, rows, reads, out):  # pragma: no cover - compiled
    """``out[k, j] = unwrap_rows(np.angle(values[rows]))[k, j]`` at each ``j`` of
    ``reads[k]`` (ascending, ``-1`` unused), to the last bit; ``out`` elsewhere untouched.

    ``np.unwrap`` corrects a step only where ``|Δ angle| >= π``; two values in one closed
    quadrant (by the signs of their parts, zeros' signs included, as ``atan2`` reads
    them) are at most π/2 apart, so only steps that change quadrant (or meet a NaN) need
    their angles. Their corrections are summed in order, as ``np.cumsum`` does.
    """
    pi, two_pi = np.pi, 2.0 * np.pi
    width = reads.shape[1]
    for k in range(rows.size):
        r = rows[k]
        total = 0.0
        at = 0
        while at < width and reads[k, at] < 0:
            at += 1
        while at < width and reads[k, at] == 0:
            out[k, 0] = math.atan2(values[r, 0].imag, values[r, 0].real)
            at += 1
        for j in range(1, reads[k, width - 1] + 1):
            zr, zi = values[r, j].real, values[r, j].imag
            pr, pj = values[r, j - 1].real, values[r, j - 1].imag
            if not (_quadrant(zr, zi) == _quadrant(pr, pj) and zr == zr and zi == zi
                    and pr == pr and pj == pj):  # fmt: skip
                d = math.atan2(zi, zr) - math.atan2(pj, pr)
                if not (abs(d) < pi):
                    mod = _remainder(d + pi, two_pi) + -pi
                    if mod == -pi and d > 0:
                        mod = pi
                    total = total + (mod - d)
            while at < width and reads[k, at] == j:
                out[k, j] = math.atan2(zi, zr) + total
                at += 1


@njit(cache=True, error_model="numpy", inline="always")
def _quadrant(re, im):  # pragma: no cover - compiled
    """The closed quadrant of ``re + j im`` by the signs of its parts (a zero's sign
    included, as ``atan2`` reads it): 0 to 3."""
    return 2 * (math.copysign(1.0, im) < 0) + (math.copysign(1.0, re) < 0)


@njit(cache=True, error_model="numpy", inline="always")
def _remainder(a, b):  # pragma: no cover - compiled
    """``np.mod(a, b)`` of floats (``b != 0``) as numpy forms it: ``fmod``, moved into
    ``b``'s sign; a zero takes ``b``'s sign."""
    mod = np.fmod(a, b)  # exact, as C's fmod
    if mod:
        if (b < 0) != (mod < 0):
            mod += b
    else:
        mod = math.copysign(0.0, b)
    return mod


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


@njit(cache=True, error_model="numpy")
def level_brackets(values, owner, targets, count_only, at, bracket):  # pragma: no cover
    """Where row ``owner[k]`` of ``values`` meets ``targets[k]``, for every k, in
    ``np.nonzero``'s order (k, then the grid index j): ``at`` ``(2, A)`` the points equal
    to it, ``bracket`` ``(2, B)`` the steps ``(j, j + 1)`` from strictly above to strictly
    below it or back (NaN neither). ``count_only``: only count; returns ``(A, B)``."""
    n_at, n_br = 0, 0
    size = values.shape[1]
    for k in range(owner.size):
        row, t = owner[k], targets[k]
        for j in range(size):
            v = values[row, j]
            if v == t:
                if not count_only:
                    at[0, n_at], at[1, n_at] = k, j
                n_at += 1
            if j + 1 < size:
                w = values[row, j + 1]
                if (v > t and w < t) or (v < t and w > t):
                    if not count_only:
                        bracket[0, n_br], bracket[1, n_br] = k, j
                    n_br += 1
    return n_at, n_br


@njit(cache=True, error_model="numpy")
def period_brackets(phase, base, period, count_only, at, bracket, target):  # pragma: no cover
    """``LoopRows.phase_crossings_every``'s scan of every row of ``phase`` (deg), in
    ``np.nonzero``'s order: ``at`` ``(2, A)`` the points on a level ``base + n period``
    (row, j), ``bracket`` ``(2, B)`` the steps between two levels whose ends lie strictly
    on either side of the higher one, ``target`` ``(3, B)`` that level and the ends'
    differences from it. ``count_only``: only count; returns ``(A, B)``."""
    n_at, n_br = 0, 0
    rows, size = phase.shape
    for r in range(rows):
        u_next = (phase[r, 0] - base) / period
        level_next = np.floor(u_next)
        for j in range(size):
            u, level = u_next, level_next
            if u == level:
                if not count_only:
                    at[0, n_at], at[1, n_at] = r, j
                n_at += 1
            if j + 1 < size:
                u_next = (phase[r, j + 1] - base) / period
                level_next = np.floor(u_next)
                if level != level_next:
                    top = base + period * (level if level > level_next else level_next)
                    v_lo, v_hi = phase[r, j] - top, phase[r, j + 1] - top
                    if v_lo * v_hi < 0:
                        if not count_only:
                            bracket[0, n_br], bracket[1, n_br] = r, j
                            target[0, n_br], target[1, n_br], target[2, n_br] = top, v_lo, v_hi
                        n_br += 1
    return n_at, n_br


@njit(cache=True, error_model="numpy")
def illinois_points(a, b, fa, fb, xtol, rtol, open_, c):  # pragma: no cover - compiled
    """``refine_rows``' step before its evaluations: ``open_`` the brackets not yet within
    tolerance, ``c`` each bracket's regula falsi point (the midpoint where that point is
    not strictly inside, closed brackets' included), numpy's operations in numpy's order;
    returns the number open."""
    n_open = 0
    for k in range(a.size):
        ak, bk = a[k], b[k]
        is_open = abs(bk - ak) > 2 * (xtol + rtol * abs(bk))
        open_[k] = is_open
        n_open += is_open
        ck = bk - fb[k] * (bk - ak) / (fb[k] - fa[k]) if is_open else bk
        nan = ak != ak or bk != bk  # np.minimum / np.maximum propagate NaN
        lo = np.nan if nan else (ak if ak < bk else bk)
        hi = np.nan if nan else (ak if ak > bk else bk)
        inside = np.isfinite(ck) and ck > lo and ck < hi
        c[k] = ck if inside else 0.5 * (ak + bk)
    return n_open


@njit(cache=True, error_model="numpy")
def illinois_update(a, b, fa, fb, c, fc, open_):  # pragma: no cover - compiled
    """``refine_rows``' update after its evaluations ``fc`` at ``c`` (``fb`` for closed
    brackets), in place: the Illinois step, numpy's selections element by element."""
    for k in range(a.size):
        flip = fc[k] * fb[k] < 0  # the root lies between b and c: a takes b's place
        a_k = b[k] if flip else a[k]
        fa_k = fb[k] if flip else 0.5 * fa[k]
        if open_[k]:
            b[k], fb[k] = c[k], fc[k]
        if fc[k] == 0:
            a_k, fa_k = c[k], fc[k]
        a[k], fa[k] = a_k, fa_k


@njit(cache=True, error_model="numpy")
def unwrap_into(phase, out):  # pragma: no cover - compiled
    """``out = np.unwrap(phase, axis=1)`` (rad, 2-D), to the last bit: a step's correction
    where ``|step| >= π`` (numpy's ``mod``, its tie rule), the corrections summed along
    the row in order (``np.cumsum``'s), each added to its element."""
    pi, two_pi = np.pi, 2.0 * np.pi
    for r in range(phase.shape[0]):
        total = 0.0
        if phase.shape[1]:
            out[r, 0] = phase[r, 0]
        for j in range(1, phase.shape[1]):
            d = phase[r, j] - phase[r, j - 1]
            if not (abs(d) < pi):
                mod = _remainder(d + pi, two_pi) + -pi
                if mod == -pi and d > 0:
                    mod = pi
                total = total + (mod - d)
            out[r, j] = phase[r, j] + total


@njit(cache=True, error_model="numpy")
def stacked_back_substitute(t, ub, cu, d, member, s, out):  # pragma: no cover - compiled
    """``out[p] = cu_v (s_p I - t_v)^-1 ub_v + d_v`` with ``v = member[p]``, for every
    pair p (``ResolventStack.values``: ``t`` ``(V, n, n)`` upper triangular, ``ub``,
    ``cu`` ``(V, n)``, ``d`` ``(V,)``), numpy's operations in numpy's order: each row's
    products summed from zero in order, as ``einsum`` sums them, added to ``ub``; the
    division as numpy's; ``d`` added to the output's sum."""
    n = t.shape[1]
    x = np.empty(n, dtype=np.complex128)
    for p in range(member.size):
        v = member[p]
        for i in range(n - 1, -1, -1):
            acc_re, acc_im = 0.0, 0.0
            for j in range(i + 1, n):
                a, b = t[v, i, j], x[j]
                acc_re += a.real * b.real - a.imag * b.imag
                acc_im += a.real * b.imag + a.imag * b.real
            acc = ub[v, i] + complex(0.0 + acc_re, 0.0 + acc_im)
            x[i] = _divide(acc, s[p] - t[v, i, i])
        acc_re, acc_im = 0.0, 0.0
        for j in range(n):
            a, b = cu[v, j], x[j]
            acc_re += a.real * b.real - a.imag * b.imag
            acc_im += a.real * b.imag + a.imag * b.real
        out[p] = complex((0.0 + acc_re) + d[v], (0.0 + acc_im) + 0.0)
