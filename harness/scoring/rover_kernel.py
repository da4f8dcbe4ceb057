"""Numba kernel of the streaming ROVER PIO detector (see ``harness.scoring.rover``).

State lives in plain float64 arrays so that a run fed in chunks continues exactly where
the previous chunk stopped:

- ``det[j, s, :]``: the peak detector of signal ``s`` (``SIG_Q`` or ``SIG_P``) of member
  ``j``; indices ``D_*`` below. Absent times are NaN.
- ``mem[j, :]``: the four held flags (0/1) and the latest measurements; indices ``M_*``.
- ``par[:, j]``: the thresholds of member ``j`` in SI units; indices ``P_*``.
"""

from __future__ import annotations

import math

import numpy as np

from harness.core.jit import njit

SIG_Q = 0
SIG_P = 1

# Peak detector state (per signal, per member).
D_SEEN = 0  # 1 once a first sample has been seen
D_DIR = 1  # +1 looking for a maximum, -1 for a minimum, 0 undecided
D_REF = 2  # first sample: the reference while undecided
D_EXT_X = 3  # running extreme since the last peak
D_EXT_T0 = 4  # time of its first sample
D_EXT_T1 = 5  # time of its last exactly-equal sample (a plateau, e.g. a clipped command)
D_BEF_X = 6  # sample just before the extreme
D_BEF_T = 7
D_AFT_X = 8  # first sample after the extreme (or its plateau)
D_AFT_T = 9
D_HAS_AFT = 10
D_PREV_X = 11  # previous sample
D_PREV_T = 12
D_NPK = 13  # number of peaks confirmed
D_PK_X = 14  # latest peak (refined value and time)
D_PK_T = 15
D_PPK_X = 16  # the peak before it (always of the opposite sign)
D_PPK_T = 17
D_MAX_T = 18  # time of the latest maximum
D_MIN_T = 19  # time of the latest minimum
D_CONF_T = 20  # time at which the latest peak was confirmed
N_DET = 21

# Per-member flags and measurements.
M_Q_AMP = 0  # flag: pitch-rate peak-to-peak >= threshold
M_FREQ = 1  # flag: pitch-rate frequency inside the band
M_CMD = 2  # flag: command peak-to-peak >= threshold
M_PHASE = 3  # flag: phase lag >= threshold
M_Q_PP = 4  # latest pitch-rate peak-to-peak (rad/s)
M_Q_W = 5  # latest pitch-rate frequency (rad/s)
M_P_PP = 6  # latest command peak-to-peak (normalised)
M_PHASE_RAD = 7  # latest lag of q behind p (rad, in [0, 2 pi))
N_MEM = 8

# Thresholds (rows of ``par``), SI units.
P_Q_PP = 0  # rad/s
P_W_MIN = 1  # rad/s
P_W_MAX = 2  # rad/s
P_CMD_PP = 3
P_PHASE = 4  # rad
P_Q_DB = 5  # rad/s
P_CMD_DB = 6
P_HOLD = 7  # s: one period of the band's lowest frequency
P_Q_READ = 8  # factor on the measured q peak-to-peak: 1 peak-to-peak, 0.5 magnitude
N_PAR = 9

TWO_PI = 2.0 * math.pi
BLOCK = 16  # samples per cache block in the kernel (16: fastest over paper_stage1)


def new_state(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Fresh ``(det, mem)`` state arrays for ``n`` members."""
    det = np.zeros((n, 2, N_DET))
    for i in (D_BEF_T, D_AFT_T, D_PK_T, D_PPK_T, D_MAX_T, D_MIN_T, D_CONF_T):
        det[:, :, i] = np.nan
    mem = np.zeros((n, N_MEM))
    mem[:, M_Q_PP:] = np.nan
    return det, mem


@njit(cache=True, inline="always")
def _start_extreme(s: np.ndarray, direction: float, t: float, x: float) -> None:
    s[D_DIR] = direction
    s[D_EXT_X] = x
    s[D_EXT_T0] = t
    s[D_EXT_T1] = t
    s[D_BEF_X] = s[D_PREV_X]
    s[D_BEF_T] = s[D_PREV_T]
    s[D_HAS_AFT] = 0.0


@njit(cache=True, inline="always")
def _confirm(s: np.ndarray, t: float) -> None:
    """Record the running extreme as a peak, refined by a parabola through 3 samples."""
    d = s[D_DIR]
    xe = s[D_EXT_X]
    t0 = s[D_EXT_T0]
    tp = t0
    xp = xe
    if s[D_EXT_T1] > t0:
        tp = 0.5 * (t0 + s[D_EXT_T1])  # middle of a flat top
    elif s[D_HAS_AFT] > 0.0 and not math.isnan(s[D_BEF_T]):
        a = s[D_BEF_T] - t0
        b = s[D_AFT_T] - t0
        ya = s[D_BEF_X] - xe
        yb = s[D_AFT_X] - xe
        den = a * b * (b - a)
        if den != 0.0:
            c1 = (ya * b * b - yb * a * a) / den
            c2 = (yb * a - ya * b) / den
            if d * c2 < 0.0:
                tau = min(max(-c1 / (2.0 * c2), a), b)
                tp = t0 + tau
                xp = xe + c1 * tau + c2 * tau * tau
    s[D_PPK_X] = s[D_PK_X]
    s[D_PPK_T] = s[D_PK_T]
    s[D_PK_X] = xp
    s[D_PK_T] = tp
    s[D_NPK] += 1.0
    if d > 0.0:
        s[D_MAX_T] = tp
    else:
        s[D_MIN_T] = tp
    s[D_CONF_T] = t


@njit(cache=True, inline="always")
def detect(s: np.ndarray, t: float, x: float, deadband: float) -> int:
    """Feed one sample to a peak detector.

    A peak is confirmed when the signal has come back from its running extreme by more
    than ``deadband``. Returns +1 when a maximum was confirmed, -1 for a minimum, else 0.
    Non-finite samples are skipped.
    """
    found = 0
    if not math.isfinite(x):  # a missing sample (e.g. a diverged member): skip it
        return found
    if s[D_SEEN] == 0.0:
        s[D_SEEN] = 1.0
        s[D_REF] = x
    elif s[D_DIR] == 0.0:
        if x > s[D_REF] + deadband:
            _start_extreme(s, 1.0, t, x)
        elif x < s[D_REF] - deadband:
            _start_extreme(s, -1.0, t, x)
    else:
        d = s[D_DIR]
        if d * (x - s[D_EXT_X]) > 0.0:
            _start_extreme(s, d, t, x)
        elif x == s[D_EXT_X]:
            s[D_EXT_T1] = t
        else:
            if s[D_HAS_AFT] == 0.0:
                s[D_AFT_X] = x
                s[D_AFT_T] = t
                s[D_HAS_AFT] = 1.0
            if d * (s[D_EXT_X] - x) > deadband:
                _confirm(s, t)
                found = int(d)
                _start_extreme(s, -d, t, x)
    s[D_PREV_X] = x
    s[D_PREV_T] = t
    return found


@njit(cache=True)
def rover_kernel(
    time_s: np.ndarray,
    cmd: np.ndarray,
    q_rad_s: np.ndarray,
    par: np.ndarray,
    det: np.ndarray,
    mem: np.ndarray,
    flags: np.ndarray,
) -> None:
    """Run ROVER over ``m`` samples of ``n`` members, updating state in place.

    Parameters
    ----------
    time_s : (m,) strictly increasing times (s).
    cmd, q_rad_s : (m, n) pilot command (normalised) and pitch rate (rad/s).
    par : (N_PAR, n) thresholds; det, mem : state from ``new_state``.
    flags : (m, 5, n) bool output: the four flags, then the PIO signal.
    """
    m = time_s.shape[0]
    n = cmd.shape[1]
    # Blocks of samples, then members, then the samples of the block: the rows of a
    # block stay in cache while each member walks down its column.
    for k0 in range(0, m, BLOCK):
        k1 = min(k0 + BLOCK, m)
        for j in range(n):
            sq = det[j, SIG_Q]
            sp = det[j, SIG_P]
            hold_s = par[P_HOLD, j]
            for k in range(k0, k1):
                t = time_s[k]
                # Command first, so that a p peak at this sample is there for the phase.
                if detect(sp, t, cmd[k, j], par[P_CMD_DB, j]) != 0 and sp[D_NPK] >= 2.0:
                    pp = abs(sp[D_PK_X] - sp[D_PPK_X])
                    mem[j, M_P_PP] = pp
                    mem[j, M_CMD] = 1.0 if pp >= par[P_CMD_PP, j] else 0.0
                kind = detect(sq, t, q_rad_s[k, j], par[P_Q_DB, j])
                if kind != 0 and sq[D_NPK] >= 2.0:
                    qpp = abs(sq[D_PK_X] - sq[D_PPK_X])
                    half_s = sq[D_PK_T] - sq[D_PPK_T]
                    w = math.pi / half_s if half_s > 0.0 else math.inf
                    mem[j, M_Q_PP] = qpp
                    mem[j, M_Q_W] = w
                    mem[j, M_Q_AMP] = 1.0 if qpp * par[P_Q_READ, j] >= par[P_Q_PP, j] else 0.0
                    inside = par[P_W_MIN, j] <= w <= par[P_W_MAX, j]
                    mem[j, M_FREQ] = 1.0 if inside else 0.0
                    tp_same = sp[D_MAX_T] if kind > 0 else sp[D_MIN_T]
                    lag_s = sq[D_PK_T] - tp_same
                    # A p peak more than one period away belongs to another oscillation.
                    if not math.isnan(lag_s) and abs(lag_s) * w <= TWO_PI:
                        x = w * lag_s
                        lag = x - TWO_PI * math.floor(x / TWO_PI)
                        if lag >= TWO_PI:
                            lag = 0.0
                        mem[j, M_PHASE_RAD] = lag
                        mem[j, M_PHASE] = 1.0 if lag >= par[P_PHASE, j] else 0.0
                    else:
                        mem[j, M_PHASE_RAD] = math.nan
                        mem[j, M_PHASE] = 0.0
                if t - sq[D_CONF_T] > hold_s:
                    mem[j, M_Q_AMP] = 0.0
                    mem[j, M_FREQ] = 0.0
                    mem[j, M_PHASE] = 0.0
                if t - sp[D_CONF_T] > hold_s:
                    mem[j, M_CMD] = 0.0
                on = True
                for f in range(4):
                    v = mem[j, f] > 0.0
                    flags[k, f, j] = v
                    on = on and v
                flags[k, 4, j] = on


@njit(cache=True)
def on_runs(flag, n_valid, first, count, runs):
    """Runs of on-samples of ``flag`` (m, n) bool per member, over its first ``n_valid``:
    ``first[j]`` the first on-sample (-1: none), ``count[j]`` how many, and ``runs``
    (n_runs, 3): member, first on-sample and the sample after the last of each run, in
    the order they end. Returns ``n_runs`` (at most ``runs.shape[0]`` are written: call
    again with room for the returned number). Samples outer: members are contiguous."""
    m, n = flag.shape
    first[:] = -1
    count[:] = 0
    length = np.minimum(np.maximum(n_valid, 0), m)
    on = np.zeros(n, dtype=np.bool_)
    start = np.zeros(n, dtype=np.int64)
    n_runs = 0
    for k in range(m + 1):
        for j in range(n):
            if k < length[j] and flag[k, j]:
                count[j] += 1
                if first[j] < 0:
                    first[j] = k
                if not on[j]:
                    start[j] = k
                    on[j] = True
            elif on[j] and k <= length[j]:
                if n_runs < runs.shape[0]:
                    runs[n_runs, 0] = j
                    runs[n_runs, 1] = start[j]
                    runs[n_runs, 2] = k
                n_runs += 1
                on[j] = False
    return n_runs


@njit(cache=True)
def flagged_time(time_s, flags, n_valid, on_s, total_s):
    """Per member, the time each flag is on and the time that counts (s): sample ``k``
    weighs ``t[k+1] - t[k]`` up to the member's last sample (which weighs nothing), summed
    over ``k`` in order into ``on_s`` (5, n) and ``total_s`` (n,). Members innermost
    (contiguous in ``flags``, (m, 5, n)); an off flag or a sample that does not count
    adds 0.0, so the loops have no branch and vectorise."""
    m, n_flags, n = flags.shape
    last = n_valid - 1
    total_s[:] = 0.0
    for k in range(m - 1):
        dt = time_s[k + 1] - time_s[k]
        for j in range(n):
            total_s[j] += dt if k < last[j] else 0.0
    for f in range(n_flags):
        acc = on_s[f]
        acc[:] = 0.0
        for k in range(m - 1):
            dt = time_s[k + 1] - time_s[k]
            row = flags[k, f]
            for j in range(n):
                acc[j] += dt if (row[j] and k < last[j]) else 0.0
