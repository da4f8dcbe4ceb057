"""The loop seen from the actuator's rate limiter at many pilot gains, from one set of
frequency responses: the OLOP (``olop.py``) of every gain of one vehicle loop at once.

The augmented aircraft (servo, actuator with its rate as an open input v, pitch command
r) is a state-space system ``X' = A X + B [v, r]`` with outputs θ (a state) and the
limiter input ``x = w X``. Its four responses ``G_θv, G_θr, G_xv, G_xr`` do not depend on
the pilot's gain K. With the pilot ``r = K P (θ_c - θ)``, ``P = k_stick Y_p D`` (D the
delay's Padé approximant, as ``VehicleLoop.rate_loops`` builds it), closing the pilot
gives, per frequency and per gain, in closed form:

    L = -(G_xv (1 + K P G_θr) - K P G_xr G_θv) / (1 + K P G_θr)     (limited rate → -x)
    F = K P G_xr / (1 + K P G_θr)                                     (θ_c → x, loop open)

the same L and F ``olop`` reads from the closed state-space models, without forming them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from harness.core.memo import Memo, arrays_key
from harness.scoring.criteria._kernels import closed_rate_loops, unwrapped_at
from harness.scoring.criteria._resolvent import Resolvent
from harness.scoring.criteria._response import log_grid, refine_rows
from harness.scoring.criteria.olop import DUDA_BOUNDARY, OlopResult, no_onset, verdict

OLOP_RANGE_RAD_S = (1e-2, 1e2)  # as ``olop``'s default
_LOW_RAD_S = (1e-7, 1e-6)  # where the low-frequency asymptote of L is read


class ServoParts:
    """The augmented aircraft's four responses ``[[G_θv, G_θr], [G_xv, G_xr]]``: what the
    rate loops of every pilot flying one aircraft share (one object per aircraft,
    ``servo_parts``), with its values on the last grids it was evaluated on.

    Parameters
    ----------
    a, b, c : ndarray
        ``(n, n)``, ``(n, 2)``, ``(2, n)``: states, inputs ``[v, r]``, outputs ``[θ, x]``.
    """

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
        self.a, self.b, self.c = a, b, c
        self.resolvent = Resolvent(a, b, c, np.zeros((2, 2)))
        self.on_grid: Memo[np.ndarray] = Memo(_GRIDS_KEPT)  # grid bytes -> (2, 2, F)


_GRIDS_KEPT = 2
_SERVOS: Memo[ServoParts] = Memo(512)  # ~100 kB each on the OLOP grid


def servo_parts(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> ServoParts:
    """The ``ServoParts`` of ``(a, b, c)``, one object per distinct aircraft (by value)."""
    return _SERVOS.get(arrays_key(a, b, c), lambda: ServoParts(a, b, c))


class RateLoopResponse:
    """Frequency responses of the rate loop's gain-free parts.

    Parameters
    ----------
    a, b : ndarray
        ``X' = a X + b [v, r]`` (v: actuator rate, rad/s; r: pitch command, rad).
    theta_index : int
        Index of θ in X.
    rate_row : ndarray
        ``rate_row @ X`` is the limiter input (rad/s).
    pilot_num, pilot_den : sequence of float
        The pilot's ``Y_p`` without gain.
    pade_num, pade_den : sequence of float
        The delay's approximant (``[1], [1]`` without delay).
    k_stick_rad : float
        ``r = k_stick_rad · (pilot output)``.
    """

    def __init__(
        self,
        a: np.ndarray,
        b: np.ndarray,
        theta_index: int,
        rate_row: np.ndarray,
        pilot_num: Sequence[float],
        pilot_den: Sequence[float],
        pade_num: Sequence[float],
        pade_den: Sequence[float],
        k_stick_rad: float,
    ) -> None:
        a, b = np.asarray(a, float), np.asarray(b, float)
        c = np.zeros((2, a.shape[0]))
        c[0, theta_index] = 1.0
        c[1] = rate_row
        self.servo = servo_parts(a, b, c)
        self.a, self.b, self.c = self.servo.a, self.servo.b, self.servo.c
        self.pilot = (np.asarray(pilot_num, float), np.asarray(pilot_den, float))
        self.pade = (np.asarray(pade_num, float), np.asarray(pade_den, float))
        self.k_stick_rad = float(k_stick_rad)
        self.resolvent = self.servo.resolvent


class RateLoopStack:
    """The rate loops of many vehicle loops of one state dimension, evaluated together:
    every response of the stack at a common grid as one array ``(vehicle, frequency)``
    and at ``(vehicle, frequency)`` pairs with one batched solve.

    Parameters
    ----------
    responses : sequence of RateLoopResponse
        All with the same number of states.
    """

    def __init__(self, responses: Sequence[RateLoopResponse]) -> None:
        self.servos = [r.servo for r in responses]
        self.a = np.stack([r.a for r in responses])  # (V, n, n)
        self.b = np.stack([r.b for r in responses])  # (V, n, 2)
        self.c = np.stack([r.c for r in responses])  # (V, 2, n)
        self.pilot = (_padded([r.pilot[0] for r in responses]),
                      _padded([r.pilot[1] for r in responses]))  # fmt: skip
        self.pade = (_padded([r.pade[0] for r in responses]),
                     _padded([r.pade[1] for r in responses]))  # fmt: skip
        self.k_stick_rad = np.array([r.k_stick_rad for r in responses])

    def _pilot_path(self, member: np.ndarray, s: np.ndarray) -> np.ndarray:
        """``P = k_stick Y_p D`` of each ``member`` at ``s`` (first axis along members)."""
        yp = _rows_polyval(self.pilot[0][member], s) / _rows_polyval(self.pilot[1][member], s)
        d = _rows_polyval(self.pade[0][member], s) / _rows_polyval(self.pade[1][member], s)
        k = self.k_stick_rad[member].reshape(-1, *([1] * (s.ndim - 1)))
        return k * yp * d

    def parts_grid(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(G, P)`` of every vehicle at the grid ``omega`` (rad/s): G ``(2, 2, V, F)``
        (``[[G_θv, G_θr], [G_xv, G_xr]]``), P ``(V, F)`` (``distinct_parts_grid``'s,
        one row per vehicle)."""
        g, g_row, p, p_row = self.distinct_parts_grid(omega)
        return g[:, :, g_row], p[p_row]

    def distinct_parts_grid(
        self, omega: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(G, g_row, P, p_row)``: G ``(2, 2, A, F)`` of each distinct aircraft at the
        grid ``omega`` (rad/s), once (``ServoParts``, its ``Resolvent``), P ``(D, F)`` of
        each distinct pilot path; vehicle v's are ``G[:, :, g_row[v]]``, ``P[p_row[v]]``."""
        omega = np.asarray(omega, float)
        s = 1j * omega
        key = omega.tobytes()
        distinct = {id(servo): servo for servo in self.servos}
        at = {key_: i for i, key_ in enumerate(distinct)}
        parts = []
        for servo in distinct.values():
            kept = servo.on_grid.find(key)
            if kept is None:
                g_servo = np.moveaxis(servo.resolvent.values(s), 0, -1)  # (2, 2, F)
                kept = servo.on_grid.put(key, g_servo)
            parts.append(kept)
        g_row = np.array([at[id(servo)] for servo in self.servos], dtype=np.int64)
        p, p_row = self._pilot_paths_grid(s)
        return np.stack(parts, axis=2), g_row, p, p_row

    def _pilot_paths_grid(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``P`` of each distinct pilot path (pilot, delay approximant, k_stick) at the
        grid ``s`` ``(D, F)``, each once, and the row of each vehicle's ``(V,)``."""
        rows = np.hstack([*self.pilot, *self.pade, self.k_stick_rad[:, None]])
        _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
        paths = self._pilot_path(first, np.broadcast_to(s, (first.size, s.size)))
        return paths, inverse.reshape(-1).astype(np.int64)

    def parts_at(self, member: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(G, P)`` of vehicle ``member[i]`` at ``omega[i]`` (rad/s): ``(2, 2, R)``,
        ``(R,)``, by one batched dense solve."""
        s = 1j * np.asarray(omega, float)
        n = self.a.shape[1]
        m = s[:, None, None] * np.eye(n) - self.a[member]
        g = self.c[member] @ np.linalg.solve(m, self.b[member])
        return np.moveaxis(g, 0, -1), self._pilot_path(member, s)

    def loops_grid(
        self, member: np.ndarray, gains: np.ndarray, omega: np.ndarray, scale: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``L`` of row i (vehicle ``member[i]`` at gain ``gains[i]``) at every grid
        frequency ``omega`` (rad/s), and the OLOP ratio ``ω |F / (1 + L)| scale[i]``:
        ``(R, F)`` each, by one compiled loop (``_kernels.closed_rate_loops``)."""
        g, g_row, p, p_row = self.distinct_parts_grid(omega)
        omega = np.asarray(omega, float)
        member = np.asarray(member, np.int64)
        big_l = np.empty((member.size, omega.size), dtype=complex)
        big_q = np.empty_like(big_l)
        closed_rate_loops(np.ascontiguousarray(g), np.ascontiguousarray(p), g_row[member],
                          p_row[member], np.asarray(gains, float), big_l, big_q)  # fmt: skip
        return big_l, omega * np.abs(big_q) * np.asarray(scale, float)[:, None]

    def loops_at(
        self, member: np.ndarray, gains: np.ndarray, omega: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(L, F)`` of vehicle ``member[i]`` at gain ``gains[i]`` and ``omega[i]``."""
        g, p = self.parts_at(member, omega)
        return _closed(g, p, np.asarray(gains, float))


def _closed(g: np.ndarray, p: np.ndarray, gains: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(L, F)`` from the gain-free parts (module docstring); ``gains`` broadcasts
    against ``p``."""
    (g_tv, g_tr), (g_xv, g_xr) = g
    kp = gains * p
    closing = 1.0 + kp * g_tr
    kp_xr = kp * g_xr
    return -(g_xv * closing - kp_xr * g_tv) / closing, kp_xr / closing


def _padded(polys: Sequence[np.ndarray]) -> np.ndarray:
    """Coefficient rows (highest power first) left-padded with zeros to one length."""
    width = max(len(p) for p in polys)
    out = np.zeros((len(polys), width))
    for row, p in enumerate(polys):
        out[row, width - len(p) :] = p
    return out


def _rows_polyval(coeffs: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Row i's polynomial at ``s[i]`` (Horner as ``np.polyval``; leading zeros leave the
    value exact)."""
    y = np.zeros_like(s)
    for column in coeffs.T:
        y = y * s + column.reshape(-1, *([1] * (s.ndim - 1)))
    return y


def _rows_interp(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(x[i], xp, fp[i])`` of every row i, by one ``np.interp`` (each row's
    ``xp`` shifted to a span of its own); ``x[i]`` within ``xp``'s ends."""
    span = float(xp[-1] - xp[0]) + 1.0
    shift = np.arange(fp.shape[0]) * span
    keyed = (xp - xp[0] + shift[:, None]).reshape(-1)
    return np.interp(x - xp[0] + shift, keyed, fp.reshape(-1))


def _unwrapped_reads(big_l: np.ndarray, on: np.ndarray, first: np.ndarray, top: int) -> np.ndarray:
    """``unwrap_rows(np.angle(big_l[on, :top]))`` where ``_olop_rows`` reads it (its
    first column and, about each onset's grid step ``first``, the columns the
    interpolation between ``first - 1`` and ``first`` may read), to the last bit; zero
    elsewhere (``_kernels.unwrapped_at``: the angles of the steps that can wrap only)."""
    reads = np.stack([np.zeros_like(first), first - 1, first, first + 1], axis=1)
    reads = np.where(reads < top, reads, -1).astype(np.int64)
    reads.sort(axis=1)
    raw = np.zeros((on.size, top))
    unwrapped_at(big_l, np.asarray(on, np.int64), reads, raw)
    return raw


def _low_frequency_phase_rad(
    stack: RateLoopStack, member: np.ndarray, gains: np.ndarray
) -> np.ndarray:
    """Phase of each row's L's low-frequency asymptote ``k / s^n``: ``-90° n``,
    ``-180°`` more when k < 0 (the branch ``Response`` unwraps from), rad."""
    w = np.array(_LOW_RAD_S)
    lw = stack.loops_at(np.repeat(member, 2), np.repeat(gains, 2), np.tile(w, member.size))[0]
    lw = lw.reshape(-1, 2)
    n = np.round(-np.log10(np.abs(lw[:, 1]) / np.abs(lw[:, 0])) / np.log10(w[1] / w[0]))
    k_sign = np.sign((lw[:, 0] * (1j * w[0]) ** n).real)
    return np.deg2rad(-90.0 * n - np.where(k_sign < 0, 180.0, 0.0))


def olop_gains(
    resp: RateLoopResponse,
    gains: Sequence[float],
    rate_limit_rad_s: float,
    command_amplitude_rad: float,
    boundary: Sequence[tuple[float, float]] = DUDA_BOUNDARY,
) -> list[OlopResult]:
    """``olop(L_K, R, A, feedforward=F_K)`` for every gain K, from one set of responses."""
    return olop_vehicles([resp], [gains], [rate_limit_rad_s], [command_amplitude_rad],
                         boundary)[0]  # fmt: skip


def olop_vehicles(
    responses: Sequence[RateLoopResponse],
    gains: Sequence[Sequence[float]],
    rate_limits_rad_s: Sequence[float],
    command_amplitudes_rad: Sequence[float],
    boundary: Sequence[tuple[float, float]] = DUDA_BOUNDARY,
) -> list[list[OlopResult]]:
    """``olop_gains`` of many vehicle loops at once: vehicles of one state dimension
    share one stacked evaluation (``RateLoopStack``) and one refinement of all their
    onsets. ``gains[v]``, ``rate_limits_rad_s[v]``, ``command_amplitudes_rad[v]``
    belong to ``responses[v]``; the result is per vehicle, per gain."""
    out: list[list[OlopResult]] = [[] for _ in responses]
    by_states: dict[int, list[int]] = {}
    for v, resp in enumerate(responses):
        by_states.setdefault(resp.a.shape[0], []).append(v)
    for group in by_states.values():
        stack = RateLoopStack([responses[v] for v in group])
        member = np.concatenate([np.full(len(gains[v]), i) for i, v in enumerate(group)])
        ks = np.concatenate([np.asarray(gains[v], float) for v in group])
        scale = np.concatenate([
            np.full(len(gains[v]), command_amplitudes_rad[v] / rate_limits_rad_s[v])
            for v in group
        ])  # fmt: skip
        results = iter(_olop_rows(stack, member.astype(int), ks, scale, boundary))
        for v in group:
            out[v] = [next(results) for _ in gains[v]]
    return out


def _olop_rows(
    stack: RateLoopStack,
    member: np.ndarray,
    ks: np.ndarray,
    scale: np.ndarray,
    boundary: Sequence[tuple[float, float]],
) -> list[OlopResult]:
    """The OLOP of each row: vehicle ``member[i]`` of ``stack`` at gain ``ks[i]``,
    ``scale[i]`` its command amplitude over its rate limit (s)."""
    pts = np.asarray(boundary, dtype=float)
    grid = log_grid(*OLOP_RANGE_RAD_S, per_decade=400)
    big_l, ratio = stack.loops_grid(member, ks, grid, scale)
    hit: np.ndarray = np.asarray(ratio >= 1.0)  # log(ratio) >= 0, the log only where read
    first = np.argmax(hit, axis=1)
    onset: np.ndarray = np.asarray(hit.any(axis=1))
    w_on = grid[first].astype(float)
    inside = onset & (first > 0)
    if inside.any():  # refine every row's onset at once, inside its grid step
        rows, i = np.flatnonzero(inside), first[inside]
        m_in, k_in, s_in = member[rows], ks[rows], scale[rows]

        def log_ratio(w: np.ndarray, at: np.ndarray) -> np.ndarray:
            lw, fw = stack.loops_at(m_in[at], k_in[at], w)
            return np.log(w * np.abs(fw / (1.0 + lw)) * s_in[at])

        with np.errstate(divide="ignore"):
            f_lo, f_hi = np.log(ratio[rows, i - 1]), np.log(ratio[rows, i])
        w_on[rows] = refine_rows(log_ratio, grid[i - 1], grid[i], f_lo, f_hi)
    on = np.flatnonzero(onset)
    phase_deg = np.full(ks.size, np.nan)
    gain_db = np.full(ks.size, np.nan)
    if on.size:
        top = int(first[on].max()) + 1  # the phase is read up to the last onset only
        raw = _unwrapped_reads(big_l, on, first[on], top)
        low = _low_frequency_phase_rad(stack, member[on], ks[on])
        raw += 2 * np.pi * np.round((low - raw[:, 0]) / (2 * np.pi))[:, None]
        guess = _rows_interp(np.log(w_on[on]), np.log(grid[:top]), raw)
        l_on = stack.loops_at(member[on], ks[on], w_on[on])[0]
        phase = np.angle(l_on)
        phase_deg[on] = np.rad2deg(phase + 2 * np.pi * np.round((guess - phase) / (2 * np.pi)))
        gain_db[on] = 20 * np.log10(np.abs(l_on))
    # ``verdict`` of every row on the chart at once (np.interp's value is per element)
    charted = onset & (pts[0, 0] <= phase_deg) & (phase_deg <= pts[-1, 0])
    bound = np.full(ks.size, np.nan)
    bound[charted] = np.interp(phase_deg[charted], pts[:, 0], pts[:, 1])
    out = []
    columns = (onset, w_on, phase_deg, gain_db, bound, charted)
    for found, w, ph, g, b, judged in zip(*(c.tolist() for c in columns), strict=True):
        if not found:
            out.append(no_onset(*OLOP_RANGE_RAD_S))
        elif judged:
            out.append(OlopResult(w, ph, g, b, float(g > b), ""))
        else:
            out.append(OlopResult(w, ph, g, *verdict(ph, g, pts)))
    return out
