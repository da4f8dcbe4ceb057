"""numba kernels shared by the vectorised blocks (one member per outer iteration)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def state_space_step(Ad, Bd, x, u, y, out_rows):  # noqa: N803 - matrix names
    """``x <- Ad x + Bd u`` per member, then ``y[out_rows[i]] = x[i]``.

    Ad (n, m, m), Bd (n, m), x (n, m), u (n,), y (n_out, n).
    """
    n, m = x.shape
    tmp = np.empty(m)
    for j in range(n):
        for i in range(m):
            s = Bd[j, i] * u[j]
            for c in range(m):
                s += Ad[j, i, c] * x[j, c]
            tmp[i] = s
        for i in range(m):
            x[j, i] = tmp[i]
        for r in range(out_rows.shape[0]):
            y[r, j] = x[j, out_rows[r]]
