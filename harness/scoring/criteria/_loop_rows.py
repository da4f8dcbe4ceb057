"""The frequency responses of many loops on one grid as arrays (loop × frequency), and
their crossing searches vectorised over the loops.

A loop is the product of one or two validated systems, its ``parts`` (the signed pilot
and the aircraft's ``θ/p``, as ``loop.open_loop`` forms them; or the loop as one
system), with an exact delay. Its row holds what ``Response`` holds for the loop alone
(``log10 |L|``, the phase unwrapped from the low-frequency asymptote's branch, the
delay's ``-ωτ`` added exactly), by the same operations on a 2-D array; the searches are
``Response.phase_crossings_every``, ``gain_crossings`` and ``phase_deg_within`` of every
row at once: brackets from the rows, all refined together (``refine``), each evaluation
of the parts at the open brackets one vectorised back substitution per state dimension
(``ResolventStack``). Frequencies in rad/s, phases in degrees, gains in dB.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from harness.scoring.criteria._kernels import level_brackets, period_brackets
from harness.scoring.criteria._resolvent import ResolventStack
from harness.scoring.criteria._response import refine_rows, unwrap_rows
from harness.scoring.criteria._system import Rational


class PartValues:
    """``(log10 |G|, principal angle of G in rad)`` of many systems at ``(system, s)``
    pairs: systems given in state space (no factors) of one state dimension share one
    ``ResolventStack``, those given by polynomials one ``PolynomialStack``; products
    are evaluated one by one.

    Parameters
    ----------
    systems : sequence of Rational
    """

    def __init__(self, systems: Sequence[Rational]) -> None:
        self.systems = list(systems)
        self._group = np.full(len(systems), -1)
        self._position = np.zeros(len(systems), dtype=int)
        by_n: dict[int, list[int]] = {}
        for k, system in enumerate(systems):
            if system.ss is not None and not system.factors and system.ss[0].shape[0] > 0:
                by_n.setdefault(system.ss[0].shape[0], []).append(k)
        self._stacks = []
        for g, members in enumerate(by_n.values()):
            self._group[members] = g
            self._position[members] = np.arange(len(members))
            self._stacks.append(ResolventStack([self.systems[k].resolvent for k in members]))
        polynomial = [k for k, system in enumerate(systems)
                      if system.ss is None and not system.factors]  # fmt: skip
        self._polys = PolynomialStack([systems[k] for k in polynomial]) if polynomial else None
        self._poly_position = np.full(len(systems), -1)
        self._poly_position[polynomial] = np.arange(len(polynomial))
        self._others = [k for k in range(len(systems))
                        if self._group[k] < 0 and self._poly_position[k] < 0]  # fmt: skip

    def log10_abs_angle(self, which: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values of ``systems[which[i]]`` at ``s[i]`` for every pair i."""
        log_abs, angle = np.empty(which.size), np.empty(which.size)
        group = self._group[which]
        for g, stack in enumerate(self._stacks):
            rows = np.flatnonzero(group == g)
            if rows.size:
                h = stack.values(self._position[which[rows]], s[rows])
                with np.errstate(divide="ignore"):
                    log_abs[rows], angle[rows] = np.log10(np.abs(h)), np.angle(h)
        at = self._poly_position[which]
        rows = np.flatnonzero(at >= 0)
        if rows.size and self._polys is not None:
            log_abs[rows], angle[rows] = self._polys.log10_abs_angle(at[rows], s[rows])
        for k in self._others:
            rows = np.flatnonzero(which == k)
            if rows.size:
                log_abs[rows], angle[rows] = self.systems[k].log10_abs_angle(s[rows])
        return log_abs, angle


class PolynomialStack:
    """``Rational.log10_abs_angle`` of many systems given by polynomials (no realization,
    no factors) at ``(member, s)`` pairs: ``_system._log_poly``'s operations for all
    pairs at once, each system's normalised coefficients a row left-padded with zeros
    (Horner's values stay exact).

    Parameters
    ----------
    systems : sequence of Rational
    """

    def __init__(self, systems: Sequence[Rational]) -> None:
        self.num = _PolynomialRows([system.num for system in systems])
        self.den = _PolynomialRows([system.den for system in systems])

    def log10_abs_angle(self, member: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``systems[member[i]].log10_abs_angle(s[i])`` for every pair i."""
        ln, an = self.num.log_abs_angle(member, s)
        ld, ad = self.den.log_abs_angle(member, s)
        return ln - ld, np.angle(np.exp(1j * (an - ad)))


class _PolynomialRows:
    """Polynomials (highest power first) as rows for ``PolynomialStack``."""

    def __init__(self, polys: Sequence[np.ndarray]) -> None:
        width = max(len(p) for p in polys)
        self.q = np.zeros((len(polys), width))
        self.reversed = np.zeros((len(polys), width))
        self.order = np.array([len(p) - 1 for p in polys])
        self.log_scale = np.empty(len(polys))
        for row, p in enumerate(polys):
            scale = float(np.max(np.abs(p)))
            q = p / scale
            self.q[row, width - len(p) :] = q
            self.reversed[row, width - len(p) :] = q[::-1]
            self.log_scale[row] = np.log10(scale)

    def log_abs_angle(self, member: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``_log_poly(p_member[i], s[i])`` for every pair i: each pair's branch only
        (``|s| <= 1``: Horner at s; above: the reversed coefficients at 1/s), its
        operations those of ``_log_poly``'s on its element."""
        big = np.abs(s) > 1.0
        log_abs, angle = np.empty(s.size), np.empty(s.size)
        small, large = np.flatnonzero(~big), np.flatnonzero(big)
        with np.errstate(divide="ignore"):
            if small.size:
                v_small = _horner(self.q[member[small]], s[small])
                log_abs[small], angle[small] = np.log10(np.abs(v_small)), np.angle(v_small)
            if large.size:
                s_big, n = s[large], self.order[member[large]]
                v_big = _horner(self.reversed[member[large]], 1.0 / s_big)
                log_abs[large] = n * np.log10(np.abs(s_big)) + np.log10(np.abs(v_big))
                angle[large] = n * np.angle(s_big) + np.angle(v_big)
        return log_abs + self.log_scale[member], angle


def _horner(rows: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Row i's polynomial at ``x[i]``, as ``np.polyval`` computes it."""
    y = np.zeros_like(x)
    for column in rows.T:
        y = y * x + column
    return y


class LoopRows:
    """The responses of loops sharing one frequency grid, one row each.

    Parameters
    ----------
    parts : sequence of tuple of Rational
        Each loop's one or two factors.
    delays_s : sequence of float
        Each loop's exact delay (s).
    low_phase_deg : sequence of float
        Each loop's low-frequency asymptote phase (deg), the branch its phase starts on.
    omega : ndarray
        The common grid (rad/s).
    """

    def __init__(
        self,
        parts: Sequence[tuple[Rational, ...]],
        delays_s: Sequence[float],
        low_phase_deg: Sequence[float],
        omega: np.ndarray,
    ) -> None:
        ids: dict[int, int] = {}
        systems: list[Rational] = []
        for row in parts:
            for system in row:
                if id(system) not in ids:
                    ids[id(system)] = len(systems)
                    systems.append(system)
        self.index = np.array([[ids[id(row[0])], ids[id(row[-1])] if len(row) > 1 else -1]
                               for row in parts]).reshape(-1, 2)  # fmt: skip
        self.parts = PartValues(systems)
        self.omega = omega
        self.delay_s = np.asarray(delays_s, float)
        s = 1j * omega
        grid = [system.log10_abs_angle(s) for system in systems]
        log_abs_k, angle_k = np.array([g[0] for g in grid]), np.array([g[1] for g in grid])
        first, second = self.index[:, 0], self.index[:, 1]
        if np.all(second >= 0):
            log_abs = log_abs_k[first] + log_abs_k[second]
            angle = angle_k[first] + angle_k[second]
        else:
            two = second >= 0
            log_abs, angle = log_abs_k[first], angle_k[first]
            log_abs[two] += log_abs_k[second[two]]
            angle[two] += angle_k[second[two]]
        # the factors' angles summed need no wrapping: unwrapping removes any 2π step and
        # the branch is set from the asymptote below
        raw = unwrap_rows(angle)
        ref = np.deg2rad(np.asarray(low_phase_deg, float))
        raw += 2 * np.pi * np.round((ref - raw[:, 0]) / (2 * np.pi))[:, None]
        self.rational_phase_rad = raw
        self.phase_rad = raw - omega * self.delay_s[:, None]
        self.mag_db = 20.0 * log_abs
        log_w = np.log(omega)
        self._lo, self._span = float(log_w[0]), float(log_w[-1] - log_w[0]) + 1.0
        rows = np.arange(len(parts))[:, None]
        self._keyed = (log_w - self._lo + rows * self._span).reshape(-1)

    def log10_abs_angle(
        self, member: np.ndarray, omega: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(log10 |L|, angle of L without the delay, rad)`` of row ``member[i]`` at
        ``omega[i]`` (rad/s); the angle is the factors' principal angles summed (on any
        branch: its readers move it to theirs)."""
        s = 1j * omega
        first, second = self.index[member, 0], self.index[member, 1]
        log_abs, angle = self.parts.log10_abs_angle(first, s)
        two = np.flatnonzero(second >= 0)
        if two.size:
            la, an = self.parts.log10_abs_angle(second[two], s[two])
            log_abs[two] += la
            angle[two] += an
        return log_abs, angle

    def values(self, member: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Complex ``L(jω) e^{-jωτ}`` of every pair (as ``Response.value``)."""
        log_abs, angle = self.log10_abs_angle(member, omega)
        rational = 10.0**log_abs * np.exp(1j * angle)
        return rational * np.exp(-1j * omega * self.delay_s[member])

    def phase_deg_within(self, member: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """``Response.phase_deg_within`` of every pair (frequencies inside the grid)."""
        x = np.log(omega) - self._lo + member * self._span
        guess = np.interp(x, self._keyed, self.rational_phase_rad.reshape(-1))
        p = self.log10_abs_angle(member, omega)[1]
        p = p + 2 * np.pi * np.round((guess - p) / (2 * np.pi))
        return np.rad2deg(p - omega * self.delay_s[member])

    def phase_crossings_every(
        self, base_deg: float, period_deg: float = 360.0
    ) -> list[tuple[list[float], list[float]]]:
        """``Response.phase_crossings_every(base, period, with_targets=True)`` of every
        row: ``(freqs, targets)`` each, ascending."""
        phase = np.rad2deg(self.phase_rad)
        (r0, j0), (r, i), (target, v_lo, v_hi) = _period_brackets(phase, base_deg, period_deg)
        roots = np.empty(0)
        if r.size:
            roots = refine_rows(lambda w, at: self.phase_deg_within(r[at], w) - target[at],
                                self.omega[i], self.omega[i + 1], v_lo, v_hi)  # fmt: skip
        rows = np.concatenate([r0, r])
        freqs = np.concatenate([self.omega[j0], roots])
        on_level = base_deg + period_deg * np.floor((phase[r0, j0] - base_deg) / period_deg)
        targets = np.concatenate([on_level, target])
        return _per_row(len(self.index), rows, freqs, targets)

    def gain_crossings(
        self, member: Sequence[int], target_db: Sequence[float]
    ) -> list[list[float]]:
        """``Response.gain_crossings(target_db[k])`` of row ``member[k]`` for every k
        (rad/s, ascending)."""
        owner, tgt = np.asarray(member, dtype=np.int64), np.asarray(target_db, float)
        (k0, j0), (k, i) = _level_brackets(self.mag_db, owner, tgt)
        roots = np.empty(0)
        if k.size:
            own, tk = owner[k], tgt[k]

            def f(w: np.ndarray, at: np.ndarray) -> np.ndarray:
                return 20.0 * self.log10_abs_angle(own[at], w)[0] - tk[at]

            f_lo, f_hi = self.mag_db[own, i] - tk, self.mag_db[own, i + 1] - tk
            roots = refine_rows(f, self.omega[i], self.omega[i + 1], f_lo, f_hi)
        found = np.concatenate([k0, k])
        freqs = np.concatenate([self.omega[j0], roots])
        return [w for w, _ in _per_row(owner.size, found, freqs, freqs)]


def _level_brackets(
    values: np.ndarray, owner: np.ndarray, targets: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(k0, j0)``, ``(k, i)``: as ``np.nonzero`` of ``values[owner] == targets[:, None]``
    and of the steps from above to below ``targets`` or back (``_kernels.level_brackets``,
    one pass over the rows instead of their comparisons as arrays)."""
    empty = np.empty((2, 0), dtype=np.int64)
    n_at, n_br = level_brackets(values, owner, targets, True, empty, empty)
    at, bracket = np.empty((2, n_at), dtype=np.int64), np.empty((2, n_br), dtype=np.int64)
    level_brackets(values, owner, targets, False, at, bracket)
    return at, bracket


def _period_brackets(
    phase: np.ndarray, base_deg: float, period_deg: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_kernels.period_brackets`` of ``phase`` (deg): its points on a level, its
    brackets ``(rows, steps)`` and ``(levels, v_lo, v_hi)``."""
    empty, none = np.empty((2, 0), dtype=np.int64), np.empty((3, 0))
    n_at, n_br = period_brackets(phase, base_deg, period_deg, True, empty, empty, none)
    at, bracket = np.empty((2, n_at), dtype=np.int64), np.empty((2, n_br), dtype=np.int64)
    target = np.empty((3, n_br))
    period_brackets(phase, base_deg, period_deg, False, at, bracket, target)
    return at, bracket, target


def _per_row(
    n_rows: int, rows: np.ndarray, freqs: np.ndarray, targets: np.ndarray
) -> list[tuple[list[float], list[float]]]:
    """``(freqs, targets)`` of each row, sorted by frequency, then target."""
    order = np.lexsort((targets, freqs, rows))
    rows, freqs, targets = rows[order], freqs[order], targets[order]
    cuts = np.searchsorted(rows, np.arange(n_rows + 1)).tolist()
    w_list, t_list = freqs.tolist(), targets.tolist()
    return [(w_list[a:b], t_list[a:b]) for a, b in itertools.pairwise(cuts)]
