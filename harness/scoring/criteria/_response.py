"""Frequency responses with an exact delay, continuous (unwrapped) phase and refined
crossings, of the validated systems of ``_system.py``.

Pure numerics on ``numpy``; angles in degrees in the public results (``*_deg``) and
radians inside unless the name says otherwise; frequencies in rad/s (``*_rad_s``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from harness.core.memo import Memo, frozen_array
from harness.scoring.criteria._kernels import illinois_points, illinois_update, unwrap_into
from harness.scoring.criteria._system import Rational, check_delay

MAX_GRID_POINTS = 40_000  # frequency grid size cap (a 100-decade span still gets 400/decade)


def log_grid(lo_rad_s: float, hi_rad_s: float, per_decade: int = 400) -> np.ndarray:
    """Dense logarithmic frequency grid (rad/s); one read-only array per distinct
    ``(lo, hi, per_decade)`` (the loops of a batch share their range's)."""
    key = (float(lo_rad_s), float(hi_rad_s), int(per_decade))
    return _GRIDS.get(key, lambda: frozen_array(_log_grid(*key)))


_GRIDS: Memo[np.ndarray] = Memo(64)


def _log_grid(lo_rad_s: float, hi_rad_s: float, per_decade: int) -> np.ndarray:
    if not (0 < lo_rad_s < hi_rad_s) or not np.isfinite(hi_rad_s):
        raise ValueError(f"frequency range must satisfy 0 < lo < hi, got {lo_rad_s}, {hi_rad_s}")
    n = max(int(np.ceil(np.log10(hi_rad_s / lo_rad_s) * per_decade)) + 1, 16)
    if n > MAX_GRID_POINTS:
        raise ValueError(
            f"frequency range {lo_rad_s:.3g}-{hi_rad_s:.3g} rad/s needs {n} grid points "
            f"(more than {MAX_GRID_POINTS}): the system's dynamics span too many decades"
        )
    return np.logspace(np.log10(lo_rad_s), np.log10(hi_rad_s), n)


GRID_MARGIN = 100.0  # the grid reaches this factor beyond the slowest and fastest dynamics


def system_range(rational: Rational, delay_s: float = 0.0) -> tuple[float, float]:
    """Frequency range (rad/s) that holds all of the system's dynamics: from 1/100 of the
    smallest non-zero pole or zero magnitude to 100 times the largest (and of ``1/delay``).

    Outside it the response is its asymptote (``k s^-n`` below, ``k' s^-m e^{-τs}``
    above) to within a degree, so no crossing there is missed except those the delay's
    phase makes at high frequency, which the criteria take from the range's top.
    """
    mags = np.abs(rational.roots())
    scales = [float(m) for m in mags if m > 0 and np.isfinite(m)]
    if delay_s > 0:
        scales.append(1.0 / delay_s)
    if not scales:  # pure gains and integrators: no scale of their own
        return (1e-3, 1e3)
    return (min(scales) / GRID_MARGIN, max(scales) * GRID_MARGIN)


def frequency_grid(
    rational: Rational, lo_rad_s: float, hi_rad_s: float, per_decade: int = 400
) -> np.ndarray:
    """Log grid on ``[lo, hi]`` plus dense points around each lightly damped pole or zero
    (±10 half-power widths, 0.25 of a width apart), where the phase turns fastest."""
    grid = [log_grid(lo_rad_s, hi_rad_s, per_decade)]
    for r in rational.roots():
        w0, width = abs(r), abs(r.real)
        if r.imag > 0 and width < 0.05 * w0 and lo_rad_s < w0 < hi_rad_s:
            half = max(width, 1e-9 * w0)
            local = w0 + half * np.linspace(-10.0, 10.0, 81)
            grid.append(local[(local > lo_rad_s) & (local < hi_rad_s)])
    if len(grid) == 1 and np.all(grid[0][1:] > grid[0][:-1]):
        return grid[0]  # np.unique's values already (read-only: shared by log_grid)
    return np.unique(np.concatenate(grid))


class Response:
    """Frequency response of ``G(s) e^{-delay s}`` with a continuous phase.

    The phase of the rational part is unwrapped on a grid chosen from the system (its
    poles, zeros and delay, ``system_range``/``frequency_grid``) starting from the branch
    of the low-frequency asymptote (``-90°`` per integrator, ``-180°`` more for a
    negative low-frequency gain); the delay's phase ``-ωτ`` is added exactly, so it needs
    no grid density. Values between grid points are the principal phase moved to the
    branch of the interpolated grid phase (exact, not interpolated).

    Parameters
    ----------
    rational : Rational
    delay_s : float
        Pure time delay (s), applied exactly as ``exp(-j ω delay_s)``.
    omega_range_rad_s : (float, float), optional
        Grid range (rad/s); default ``system_range``.
    """

    def __init__(
        self,
        rational: Rational,
        delay_s: float = 0.0,
        omega_range_rad_s: tuple[float, float] | None = None,
        per_decade: int = 400,
    ) -> None:
        self.rational = rational
        self.delay_s = check_delay(delay_s)
        if omega_range_rad_s is None:
            omega_range_rad_s = system_range(rational, self.delay_s)
        self.omega = frequency_grid(rational, *omega_range_rad_s, per_decade=per_decade)
        log_abs, angle = rational.log10_abs_angle(1j * self.omega)
        raw = unwrap_rows(angle[None, :])[0]  # np.unwrap's, to the bit, cheaper
        ref = np.deg2rad(rational.low_frequency_phase_deg())
        raw += 2 * np.pi * np.round((ref - raw[0]) / (2 * np.pi))
        self._rational_phase_rad = raw
        self.phase_rad = raw - self.omega * self.delay_s
        self.mag_db = 20.0 * log_abs
        self._phase_crossings: dict[float, list[float]] = {}

    def value(self, omega: np.ndarray | float) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = np.asarray(omega, dtype=float)
        return self.rational(1j * w) * np.exp(-1j * w * self.delay_s)

    def gain_db(self, omega: float) -> float:
        """Gain (dB) at ``omega`` (rad/s)."""
        return float(20.0 * self.rational.log10_abs_angle(1j * float(omega))[0])

    def phase_deg(self, omega: float) -> float:
        """Continuous phase (deg) at ``omega`` (rad/s)."""
        w = float(omega)
        if w > self.omega[-1]:  # continue the unwrapping beyond the grid
            ext = log_grid(self.omega[-1], w, per_decade=400)
            ph = np.unwrap(self.rational.log10_abs_angle(1j * ext)[1])
            guess = float(ph[-1] + self._rational_phase_rad[-1] - ph[0])
        elif w < self.omega[0]:
            guess = float(self._rational_phase_rad[0])
        else:
            guess = float(np.interp(np.log(w), np.log(self.omega), self._rational_phase_rad))
        p = float(self.rational.log10_abs_angle(1j * w)[1])
        p += 2 * np.pi * np.round((guess - p) / (2 * np.pi))
        return float(np.rad2deg(p - w * self.delay_s))

    def phase_deg_within(self, omega: np.ndarray) -> np.ndarray:
        """``phase_deg`` at frequencies inside the grid (rad/s), vectorised."""
        w = np.asarray(omega, dtype=float)
        guess = np.interp(np.log(w), np.log(self.omega), self._rational_phase_rad)
        p = self.rational.log10_abs_angle(1j * w)[1]  # log form: no underflow to 0
        p = p + 2 * np.pi * np.round((guess - p) / (2 * np.pi))
        return np.rad2deg(p - w * self.delay_s)  # the delay's phase exactly

    def phase_crossings(self, target_deg: float) -> list[float]:
        """All frequencies (rad/s, ascending) where the continuous phase equals target
        (each target searched once per response)."""
        if target_deg not in self._phase_crossings:
            self._phase_crossings[target_deg] = self._search_phase(target_deg)
        return list(self._phase_crossings[target_deg])

    def prime_phase_crossings(self, target_deg: float, freqs_rad_s: list[float]) -> None:
        """Store the crossings of ``target_deg`` found for this response elsewhere
        (``_stacked.phase_crossings``, many responses at once)."""
        self._phase_crossings[target_deg] = list(freqs_rad_s)

    def _search_phase(self, target_deg: float) -> list[float]:
        return crossings(
            self.omega,
            np.rad2deg(self.phase_rad) - target_deg,
            lambda w: self.phase_deg_within(w) - target_deg,
        )

    def phase_crossings_every(
        self, base_deg: float, period_deg: float = 360.0, with_targets: bool = False
    ) -> Any:
        """All frequencies (rad/s, ascending) where the continuous phase equals
        ``base_deg + n * period_deg`` for any integer n, refined together; with
        ``with_targets`` also the phase (deg) each one crosses, as ``(freqs, targets)``."""
        phase = np.rad2deg(self.phase_rad)
        u = (phase - base_deg) / period_deg
        level = np.floor(u)
        zeros = np.flatnonzero(u == level)
        i = np.flatnonzero(level[:-1] != level[1:])
        target = base_deg + period_deg * np.maximum(level[i], level[i + 1])
        v_lo, v_hi = phase[i] - target, phase[i + 1] - target
        keep = v_lo * v_hi < 0
        i, target, v_lo, v_hi = i[keep], target[keep], v_lo[keep], v_hi[keep]
        found = [(float(self.omega[j]), float(base_deg + period_deg * level[j])) for j in zeros]
        if i.size:
            lo, hi = self.omega[i], self.omega[i + 1]
            roots = refine(lambda w: self.phase_deg_within(w) - target, lo, hi, v_lo, v_hi)
            found += [(float(r), float(t)) for r, t in zip(roots, target, strict=True)]
        found.sort()
        freqs = [w for w, _ in found]
        return (freqs, [t for _, t in found]) if with_targets else freqs

    def gain_crossings(self, target_db: float) -> list[float]:
        """All frequencies (rad/s, ascending) where the gain equals ``target_db``."""
        return crossings(
            self.omega,
            self.mag_db - target_db,
            lambda w: 20.0 * self.rational.log10_abs_angle(1j * w)[0] - target_db,
        )


def crossings(
    grid: np.ndarray, values: np.ndarray, f: Callable[[np.ndarray], np.ndarray]
) -> list[float]:
    """Roots of ``f`` bracketed by sign changes of ``values`` on ``grid``.

    ``f`` takes an array of points: every bracket is refined at once (``refine``). A grid
    point that is exactly zero counts once.
    """
    s = np.sign(values)
    zeros = np.flatnonzero(s == 0)
    changes = np.flatnonzero(s[:-1] * s[1:] < 0)
    found = [float(grid[i]) for i in zeros]
    if changes.size:
        roots = refine(f, grid[changes], grid[changes + 1], values[changes], values[changes + 1])
        found += [float(r) for r in roots]
    return sorted(found)


def refine(
    f: Callable[[np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    f_lo: np.ndarray,
    f_hi: np.ndarray,
    xtol: float = 1e-13,
    rtol: float = 1e-12,
    max_iter: int = 100,
) -> np.ndarray:
    """Roots of ``f`` in brackets ``[lo, hi]`` (``f_lo``, ``f_hi`` of opposite signs), all
    brackets at once by the Illinois variant of regula falsi (superlinear, never leaves
    its bracket), to ``|error| <= xtol + rtol |root|`` as ``scipy.optimize.brentq``."""
    return refine_rows(lambda x, rows: f(x), lo, hi, f_lo, f_hi, xtol, rtol, max_iter, True)


def refine_rows(
    f: Callable[[np.ndarray, np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    f_lo: np.ndarray,
    f_hi: np.ndarray,
    xtol: float = 1e-13,
    rtol: float = 1e-12,
    max_iter: int = 100,
    every: bool = False,
) -> np.ndarray:
    """``refine`` with ``f(x, rows)`` the function of bracket ``rows[i]`` at ``x[i]``:
    each step evaluates the brackets still open only (about half of them, summed over
    the steps), unless ``every`` (then ``rows`` is all of them, for an ``f`` of every
    bracket at once). Each bracket's value must not depend on the others'."""
    shape = np.shape(lo)
    a, b = np.array(lo, float).reshape(-1), np.array(hi, float).reshape(-1)
    fa, fb = np.array(f_lo, float).reshape(-1), np.array(f_hi, float).reshape(-1)
    every_row = np.arange(a.size)
    open_, c = np.empty(a.size, dtype=bool), np.empty(a.size)
    for _ in range(max_iter):
        # the step's arithmetic as one compiled pass each (``_kernels``): numpy's
        # elementwise operations, in its order, so the same iterates to the bit
        if not illinois_points(a, b, fa, fb, float(xtol), float(rtol), open_, c):
            break
        if every:
            fc = np.where(open_, f(c, every_row), fb)
        else:
            rows = np.flatnonzero(open_)
            fc = fb.copy()
            fc[rows] = f(c[rows], rows)
        illinois_update(a, b, fa, fb, c, np.asarray(fc, float), open_)
    return b.reshape(shape)


def unwrap_rows(phase: np.ndarray) -> np.ndarray:
    """``np.unwrap(phase, axis=1)`` (rad, 2-D), to the last bit, in one compiled pass
    (``_kernels.unwrap_into``: numpy's correction at the steps it keeps, ``|step| >= π``,
    summed along each row as numpy's ``cumsum`` of the corrections does)."""
    phase = np.ascontiguousarray(phase, dtype=float)
    out = np.empty_like(phase)
    unwrap_into(phase, out)
    return out
