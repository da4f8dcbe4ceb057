"""numba kernels shared by the vectorised blocks (one member per outer iteration)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def state_space_step(Ad, Bd, x, u, u_offset, y, out_rows):
    """``x <- Ad x + Bd (u - u_offset)`` per member, then ``y[r] = x[out_rows[r]]``.

    Ad (n, m, m), Bd (n, m), x (n, m), u (n,), y (n_out, n).
    """
    n, m = x.shape
    tmp = np.empty(m)
    for j in range(n):
        for i in range(m):
            s = Bd[j, i] * (u[j] - u_offset)
            for c in range(m):
                s += Ad[j, i, c] * x[j, c]
            tmp[i] = s
        for i in range(m):
            x[j, i] = tmp[i]
        for r in range(out_rows.shape[0]):
            y[r, j] = x[j, out_rows[r]]


@njit(cache=True)
def first_violation(data, rows, limits, n_valid):
    """Per member, the tick count up to and including the first sample where a row in
    ``rows`` is non-finite or beyond ``limits[r, member]`` (``n_valid`` is lowered in place).

    data (n_ticks, n_signals, n); rows (r,); limits (r, n); n_valid (n,).
    """
    n_ticks, _, n = data.shape
    for j in range(n):
        for k in range(min(n_ticks, n_valid[j])):
            hit = False
            for i in range(rows.shape[0]):
                v = data[k, rows[i], j]
                if not (abs(v) <= limits[i, j]):  # also true for NaN
                    hit = True
            if hit:
                n_valid[j] = k + 1
                break


@njit(cache=True)
def tracking_error(data, cmd_row, theta_row, q_row, n_valid, out):
    """Per member: RMS of ``cmd - theta`` and max |q| over its valid ticks -> out (n, 2)."""
    n = data.shape[2]
    for j in range(n):
        s = 0.0
        q_max = 0.0
        for k in range(n_valid[j]):
            e = data[k, cmd_row, j] - data[k, theta_row, j]
            s += e * e
            q = abs(data[k, q_row, j])
            if q > q_max:
                q_max = q
        out[j, 0] = np.sqrt(s / n_valid[j]) if n_valid[j] > 0 else np.nan
        out[j, 1] = q_max if n_valid[j] > 0 else np.nan
