"""Elevator actuation columns: how far the surface went and how often it was at a limit.

Plant-agnostic: the plant declares which bus signals are the actuator's command and
position (``PlantKind.actuator_signals``) and the limits of each run
(``PlantKind.actuator_limits``); a plant without an elevator gets NaN columns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.core.jit import njit
from harness.scoring.columns import ACTUATION_COLUMNS, names

COLUMNS = names(ACTUATION_COLUMNS)

# A position within this of a limit counts as on it (rad; the actuator clips exactly).
ON_LIMIT_RAD = 1e-9


@dataclass(frozen=True)
class ActuatorLimits:
    """Position and rate limits of one run's actuator (rad, rad/s)."""

    lo_rad: float
    hi_rad: float
    rate_rad_s: float


def actuation_columns(
    command_rad: np.ndarray, position_rad: np.ndarray, limits: ActuatorLimits, dt_s: float
) -> dict[str, float]:
    """Actuation columns of one run.

    Parameters
    ----------
    command_rad : ndarray (n,)
        Elevator command at each tick (rad).
    position_rad : ndarray (n,)
        Surface position at each tick (rad), the actuator's output.
    limits : ActuatorLimits
        The run's actuator limits.
    dt_s : float
        Base step (s).

    Returns
    -------
    dict
        ``elevator_min_deg``, ``elevator_max_deg``: extremes of the surface position
        (deg); ``elevator_saturated_pct``: ticks (%) at which the position sits on a
        limit while the command asks for more; ``elevator_rate_limited_pct``: steps (%)
        the position moved at the rate limit.
    """
    n = min(command_rad.size, position_rad.size)
    if n == 0:
        return dict.fromkeys(COLUMNS, math.nan)
    cmd, pos = command_rad[:n], position_rad[:n]
    at_hi = (pos >= limits.hi_rad - ON_LIMIT_RAD) & (cmd >= limits.hi_rad - ON_LIMIT_RAD)
    at_lo = (pos <= limits.lo_rad + ON_LIMIT_RAD) & (cmd <= limits.lo_rad + ON_LIMIT_RAD)
    step = np.abs(np.diff(pos))
    rate_limited = step >= limits.rate_rad_s * dt_s * (1.0 - 1e-9)
    return {
        "elevator_min_deg": math.degrees(float(pos.min())),
        "elevator_max_deg": math.degrees(float(pos.max())),
        "elevator_saturated_pct": 100.0 * float(np.mean(at_hi | at_lo)),
        "elevator_rate_limited_pct": 100.0 * float(rate_limited.mean()) if step.size else 0.0,
    }


def actuation_batch(
    data: np.ndarray,
    rows: tuple[int, int],
    n_valid: np.ndarray,
    limits: list[ActuatorLimits | None],
    dt_s: float,
) -> list[dict[str, float]]:
    """``actuation_columns`` of every member of a batch in one pass (the same numbers).

    Parameters
    ----------
    data : ndarray, shape (n_ticks, n_signals, n)
        A run record's data (bus units: rad).
    rows : (command, position)
        Signal rows of the elevator command and surface position (rad).
    n_valid : ndarray of int, shape (n,)
        Ticks recorded per member.
    limits : list of ActuatorLimits or None
        Each member's limits; None: no elevator (``no_actuation``).
    dt_s : float
        Base step (s).
    """
    n = data.shape[2]
    par = np.full((3, n), np.nan)  # hi and lo less the tolerance, the rate limit's step
    for j, lim in enumerate(limits):
        if lim is not None:
            par[:, j] = (lim.hi_rad - ON_LIMIT_RAD, lim.lo_rad + ON_LIMIT_RAD,
                         lim.rate_rad_s * dt_s * (1.0 - 1e-9))  # fmt: skip
    nv = np.asarray(n_valid, dtype=np.int64)
    extremes = np.empty((2, n))
    counts = np.zeros((2, n), dtype=np.int64)
    _actuation(data, rows[0], rows[1], nv, par, extremes, counts)
    out = []
    for lim, ticks, lo, hi, on_limit, at_rate in zip(
        limits, nv.tolist(), *extremes.tolist(), *counts.tolist(), strict=True
    ):
        if lim is None or ticks == 0:
            out.append(no_actuation())
            continue
        out.append({
            "elevator_min_deg": math.degrees(lo),
            "elevator_max_deg": math.degrees(hi),
            "elevator_saturated_pct": 100.0 * (on_limit / ticks),
            "elevator_rate_limited_pct": 100.0 * (at_rate / (ticks - 1)) if ticks > 1 else 0.0,
        })  # fmt: skip
    return out


@njit(cache=True)
def _actuation(data, cmd_row, pos_row, n_valid, par, extremes, counts):
    """Per member over its valid ticks: smallest and largest position (NaN if one is
    NaN) -> ``extremes``, ticks on a limit with the command beyond it and steps at the
    rate limit -> ``counts`` (``par``: hi - tol, lo + tol, the rate limit's step). Ticks
    outer: members are contiguous in ``data``."""
    n_ticks, _, n = data.shape
    extremes[0, :] = np.inf
    extremes[1, :] = -np.inf
    nan = np.zeros(n, dtype=np.bool_)
    for k in range(n_ticks):
        for j in range(n):  # a tick past n_valid changes nothing: selects, not branches
            valid = k < n_valid[j]
            pos = data[k, pos_row, j]
            cmd = data[k, cmd_row, j]
            nan[j] |= valid and math.isnan(pos)
            extremes[0, j] = min(extremes[0, j], pos) if valid else extremes[0, j]
            extremes[1, j] = max(extremes[1, j], pos) if valid else extremes[1, j]
            hi, lo = par[0, j], par[1, j]
            on_limit = (pos >= hi and cmd >= hi) or (pos <= lo and cmd <= lo)
            counts[0, j] += valid and on_limit
            at_rate = k > 0 and abs(pos - data[k - 1, pos_row, j]) >= par[2, j]
            counts[1, j] += valid and at_rate
    for j in range(n):
        if nan[j]:
            extremes[:, j] = np.nan


def no_actuation() -> dict[str, float]:
    """The columns of a plant without an elevator: NaN."""
    return dict.fromkeys(COLUMNS, math.nan)
