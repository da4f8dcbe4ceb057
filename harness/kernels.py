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
