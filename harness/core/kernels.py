"""numba kernels shared by the vectorised blocks (one member per outer iteration)."""

from __future__ import annotations

import numpy as np

from harness.core.jit import njit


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

    data (n_ticks, n_signals, n); rows (r,); limits (r, n); n_valid (n,). Ticks are the
    outer loop: members are contiguous in ``data``.
    """
    n_ticks, _, n = data.shape
    for k in range(n_ticks):
        for i in range(rows.shape[0]):
            for j in range(n):
                if k < n_valid[j] and not (abs(data[k, rows[i], j]) <= limits[i, j]):  # NaN too
                    n_valid[j] = k + 1
