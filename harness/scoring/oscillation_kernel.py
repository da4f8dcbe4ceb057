"""numba kernels of ``harness.scoring.oscillation``: smoothing, peaks and the envelope fit
of every member of a batch in one call.

The arithmetic is that of the numpy/scipy definitions they replace, operation for
operation (the same sums in the same order), so the results are equal to the last bit:
the smoother folds the symmetric weights as ``scipy.ndimage.correlate1d`` does, means are
numpy's pairwise sums, a median is the middle value (or the mean of the two middle ones).
Only the least-squares slope's two dot products are left to numpy (BLAS), by the caller.
Each member is a contiguous row (members, ticks): the loops over ticks vectorise.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Columns of the per-member output of ``summaries`` (NaN: not measurable).
OUT_FREQ = 0  # q_osc_freq_rad_s
OUT_LC_AMP = 1  # limit_cycle_q_amp_deg_s
OUT_LC_FREQ = 2  # limit_cycle_freq_rad_s
OUT_LAST_AMP = 3  # last_q_amp_deg_s
OUT_N_USED = 4  # n_half_cycles
OUT_SETTLED = 5  # 1.0 if settled
OUT_WIN_START = 6  # growth_window_start_s
OUT_WIN_END = 7  # growth_window_end_s
OUT_N_FIT = 8  # half-cycles in the slope fit (0: no fit); their tc, yc are in the buffers
OUT_LENGTH = 9  # samples analysed: the finite prefix of the valid ones
N_OUT = 10

SATURATION_FRACTION = 0.9  # of the largest half-cycle amplitude: the growth has stopped
MAD_TO_STD = 1.4826  # std of a Gaussian / its median absolute deviation
D2_NOISE_GAIN = math.sqrt(6.0)  # std of a second difference of white noise / noise std
_DEG = math.pi / 180.0


@njit(cache=True)
def members_major(q, out):
    """``out[j, k] = q[k, j]``: a batch's (ticks, members) signal as contiguous member
    rows, in blocks of ticks (``q`` may be a strided view of a record)."""
    m, n = q.shape
    for k0 in range(0, m, 64):
        k1 = min(k0 + 64, m)
        for j in range(n):
            for k in range(k0, k1):
                out[j, k] = q[k, j]


@njit(cache=True)
def _smooth(x, n, w, mode, out):
    """``out[:n]``: ``x[:n]`` correlated with the odd weights ``w`` (2h + 1) where the
    window fits, its raw values in the first and last ``h`` samples.

    ``mode`` is ``scipy.ndimage.correlate1d``'s, and so is the arithmetic: 1 symmetric
    weights (``x[k] w[h] + sum_{i<h} (x[k-h+i] + x[k+h-i]) w[i]``), -1 antisymmetric
    (the same with ``-``), 0 any (``x[k+h] w[2h] + sum_{i<2h} x[k-h+i] w[i]``); ``i``
    ascending. The loops run over ticks from 0 (views), so they vectorise.
    """
    h = w.shape[0] // 2
    out[:n] = x[:n]
    inner = n - 2 * h
    o = out[h:]
    if mode == 0:
        xc = x[2 * h :]
        for k in range(inner):
            o[k] = xc[k] * w[2 * h]
        for i in range(2 * h):
            xa = x[i:]
            wi = w[i]
            for k in range(inner):
                o[k] += xa[k] * wi
        return
    xc = x[h:]
    for k in range(inner):
        o[k] = xc[k] * w[h]
    for i in range(h):
        xa = x[i:]
        xb = x[2 * h - i :]
        wi = w[i]
        if mode > 0:
            for k in range(inner):
                o[k] += (xa[k] + xb[k]) * wi
        else:
            for k in range(inner):
                o[k] += (xa[k] - xb[k]) * wi


@njit(cache=True)
def _noise(x, n, buf):
    """``oscillation._noise_std`` of ``x[:n]`` (n >= 5): 1.4826 times the median absolute
    second difference (every third) over sqrt(6)."""
    c = 0
    for i in range(0, n - 2, 3):
        buf[c] = abs(x[i + 2] - 2.0 * x[i + 1] + x[i])
        c += 1
    part = np.partition(buf[:c], c // 2)
    med = part[c // 2]
    if c % 2 == 0:
        med = (part[: c // 2].max() + med) / 2.0
    return MAD_TO_STD * med / D2_NOISE_GAIN


@njit(cache=True)
def _pairwise_sum(a, lo, hi):
    """numpy's pairwise sum of ``a[lo:hi]`` (``np.add.reduce`` of a contiguous array)."""
    n = hi - lo
    if n < 8:
        res = 0.0
        for i in range(lo, hi):
            res += a[i]
        return res
    if n <= 128:
        r = np.empty(8)
        for j in range(8):
            r[j] = a[lo + j]
        i = 8
        while i < n - n % 8:
            for j in range(8):
                r[j] += a[lo + i + j]
            i += 8
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        while i < n:
            res += a[lo + i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise_sum(a, lo, lo + n2) + _pairwise_sum(a, lo + n2, hi)


@njit(cache=True)
def _median(a):
    """``np.median`` of a 1-D array without NaN."""
    s = np.sort(a)
    n = s.shape[0]
    if n % 2:
        return s[n // 2]
    return (s[n // 2 - 1] + s[n // 2]) / 2.0


@njit(cache=True)
def peaks(x, n, deadband, idx_out, val_out):
    """The confirmed peaks of ``x[:n]`` (``oscillation._peaks``): their fractional sample
    index and refined value into ``idx_out``, ``val_out``; returns how many.

    Extrema (a plateau counts once, at its middle; the ends never) are walked by a
    dead-band detector that starts from ``x[0]`` as a pseudo-extreme of the kind opposite
    to the first extremum's; each confirmed peak is refined by the parabola through it
    and its neighbours.
    """
    count = 0
    cur_i = -1
    cur_v = x[0]
    cur_k = 0.0
    first = True
    last_i = -1  # index of the last nonzero slope and its sign
    last_s = 0.0
    for i in range(n - 1):
        d = x[i + 1] - x[i]
        s = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else 0.0)
        if s == 0.0:
            continue
        if last_i >= 0 and s != last_s:  # an extremum of kind last_s
            e = (last_i + 1 + i) // 2
            k = last_s
            v = x[e]
            if first:
                cur_k = -k
                first = False
            if k == cur_k:
                if k * (v - cur_v) > 0.0:
                    cur_i = e
                    cur_v = v
            elif cur_k * (cur_v - v) > deadband:
                if cur_i >= 0:
                    idx_out[count] = cur_i
                    count += 1
                cur_i = e
                cur_v = v
                cur_k = k
        last_i = i
        last_s = s
    if cur_i >= 0 and cur_k * (cur_v - x[n - 1]) > deadband:
        idx_out[count] = cur_i
        count += 1
    for p in range(count):
        c = int(idx_out[p])
        y0 = x[c - 1]
        y1 = x[c]
        y2 = x[c + 1]
        den = y0 - 2.0 * y1 + y2
        delta = 0.0
        if den != 0.0:
            delta = min(max(0.5 * (y0 - y2) / den, -0.5), 0.5)
        val_out[p] = y1 - 0.25 * (y0 - y2) * delta
        idx_out[p] = c + delta
    return count


@njit(cache=True)
def envelopes(x, n_valid, w, mode, dt_s, par, starts, starts_at, out, tc_out, yc_out):
    """``oscillation.envelope_growth`` of every row of ``x`` (members, ticks) but the
    slope: ``out[j, OUT_*]`` and, for the ``out[j, OUT_N_FIT]`` fitted half-cycles, their
    centred mid times and log amplitudes in ``tc_out[j]``, ``yc_out[j]`` (the slope is
    ``tc @ yc / tc @ tc``).

    Row ``j`` counts up to its first non-finite sample among its first ``n_valid[j]``
    (``out[j, OUT_LENGTH]``). ``w``: the smoother's correlation weights (empty: none) and
    ``mode`` their symmetry (``_smooth``). ``par``: min_amplitude_deg_s, deadband_deg_s,
    skip_s, noise_factor, min_half_cycles, settle_cycles, settle_s, settle_tol.
    ``starts[starts_at[j]:starts_at[j + 1]]``: 0 and member ``j``'s breaks (s), ascending.
    """
    n_members, m = x.shape
    xs = np.empty(m)
    buf = np.empty(m // 3 + 1)
    idx = np.empty(m)
    val = np.empty(m)
    for j in range(n_members):
        out[j, :] = np.nan
        out[j, OUT_N_USED] = 0.0
        out[j, OUT_SETTLED] = 0.0
        out[j, OUT_N_FIT] = 0.0
        row = x[j]
        n = min(max(n_valid[j], 0), m)
        for k in range(n):
            if not math.isfinite(row[k]):
                n = k
                break
        out[j, OUT_LENGTH] = n
        if n < 5:
            continue
        if 5 <= w.shape[0] <= n:
            _smooth(row, n, w, mode, xs)
        else:
            xs[:n] = row[:n]
        noise = _noise(row, n, buf)
        deadband = max(par[1] * _DEG, par[3] * noise)
        floor = max(par[0] * _DEG, 2.5 * par[3] * noise)
        npk = peaks(xs, n, deadband, idx, val)
        if npk >= 2:
            member_starts = starts[starts_at[j] : starts_at[j + 1]]
            _member(idx[:npk] * dt_s, val[:npk], n, dt_s, floor, par, member_starts, j, out,
                    tc_out, yc_out)  # fmt: skip


@njit(cache=True)
def _member(t, val, n, dt_s, floor, par, starts, j, out, tc_out, yc_out):
    """The fit and limit cycle of one member from its peak times ``t`` and values."""
    skip_s = par[2]
    min_points = max(par[4], 2.0)
    nh = t.shape[0] - 1
    amp = np.abs(val[1:] - val[:-1])
    half = t[1:] - t[:-1]
    mid = 0.5 * (t[1:] + t[:-1])
    big = amp >= floor
    seg = np.searchsorted(starts, t, side="right") - 1
    use = np.zeros(nh, dtype=np.bool_)
    for i in range(nh):
        nxt = seg[i + 2] if i + 2 <= nh else seg[nh]
        same = seg[i + 1] == seg[i] and nxt == seg[i + 1]
        use[i] = big[i] and same and t[i] >= starts[seg[i]] + skip_s
    _growth_window(use, amp, min_points)
    used = np.flatnonzero(use)
    n_used = used.shape[0]
    out[j, OUT_N_USED] = n_used
    if n_used >= 2:
        out[j, OUT_FREQ] = math.pi / _median(half[used])
    if n_used >= min_points:
        out[j, OUT_WIN_START] = mid[used[0]]
        out[j, OUT_WIN_END] = mid[used[-1]]
        _centre(mid[used], np.log(amp[used]), seg[1:][used], j, tc_out, yc_out)
        out[j, OUT_N_FIT] = n_used
    for i in range(nh - 1, -1, -1):
        if big[i]:
            out[j, OUT_LAST_AMP] = amp[i] / _DEG
            break
    t_end = (n - 1) * dt_s
    late = 0
    for i in range(nh):
        late += mid[i] >= t_end - par[6]
    k = max(2 * int(par[5]), late, 1)
    if nh >= k and big[nh - k :].all():
        a = amp[nh - k :]
        period = 2.0 * (_pairwise_sum(half, nh - k, nh) / k)
        recent = t[nh] >= t_end - period
        mean = _pairwise_sum(amp, nh - k, nh) / k
        if recent and (a.max() - a.min()) <= par[7] * mean:
            out[j, OUT_SETTLED] = 1.0
            out[j, OUT_LC_AMP] = mean / _DEG
            out[j, OUT_LC_FREQ] = 2.0 * math.pi / period


@njit(cache=True)
def _growth_window(use, amp, min_points):
    """``use`` cut (in place) before the first used half-cycle at ``SATURATION_FRACTION``
    of the largest used amplitude, if at least ``min_points`` come before it."""
    used = np.flatnonzero(use)
    if used.shape[0] == 0:
        return
    a = amp[used]
    top = SATURATION_FRACTION * a.max()
    first_sat = 0
    while not a[first_sat] >= top:
        first_sat += 1
    if first_sat >= min_points:
        use[used[first_sat] :] = False


@njit(cache=True)
def _centre(tu, yu, s, j, tc_out, yc_out):
    """``tu`` and ``yu`` less their segment's mean (sums in order, as ``np.bincount``)."""
    n_seg = s.max() + 1
    count = np.zeros(n_seg)
    t_sum = np.zeros(n_seg)
    y_sum = np.zeros(n_seg)
    for i in range(s.shape[0]):
        count[s[i]] += 1.0
        t_sum[s[i]] += tu[i]
        y_sum[s[i]] += yu[i]
    for i in range(s.shape[0]):
        nz = max(count[s[i]], 1.0)
        tc_out[j, i] = tu[i] - t_sum[s[i]] / nz
        yc_out[j, i] = yu[i] - y_sum[s[i]] / nz
