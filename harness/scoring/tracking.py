"""Attitude-tracking columns: RMS pitch tracking error and peak pitch rate per member."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def tracking_error(data, cmd_row, theta_row, q_row, n_valid, out):
    """Per member: RMS of ``cmd - theta`` and max |q| over its valid ticks -> out (n, 2)."""
    n_ticks, _, n = data.shape
    sums = np.zeros(n)
    q_max = np.zeros(n)
    for k in range(n_ticks):
        for j in range(n):  # a tick past n_valid adds 0.0: selects, not branches
            valid = k < n_valid[j]
            e = data[k, cmd_row, j] - data[k, theta_row, j]
            sums[j] += e * e if valid else 0.0
            q = abs(data[k, q_row, j])
            if valid and q > q_max[j]:
                q_max[j] = q
    for j in range(n):
        out[j, 0] = np.sqrt(sums[j] / n_valid[j]) if n_valid[j] > 0 else np.nan
        out[j, 1] = q_max[j] if n_valid[j] > 0 else np.nan


def tracking_columns(
    data: np.ndarray, rows: tuple[int, int, int], n_valid: np.ndarray
) -> list[dict[str, float]]:
    """Per member: ``rms_theta_err_deg`` (RMS of command − attitude, deg) and
    ``max_abs_q_deg_s`` (peak |pitch rate|, deg/s) over its valid ticks.

    Parameters
    ----------
    data : ndarray, shape (n_ticks, n_signals, n)
        A run record's data (bus units: rad, rad/s).
    rows : (command, attitude, rate)
        Signal rows of the command (rad), the attitude (rad) and the pitch rate (rad/s).
    n_valid : ndarray of int, shape (n,)
        Ticks recorded per member.
    """
    out = np.empty((data.shape[2], 2))
    tracking_error(data, *rows, n_valid, out)
    with np.errstate(over="ignore"):  # a diverged member's error may overflow: inf is right
        out = np.degrees(out)
    return [{"rms_theta_err_deg": float(a), "max_abs_q_deg_s": float(b)} for a, b in out]
