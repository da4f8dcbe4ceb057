"""Describing functions of a saturation and a rate limiter, and harmonic balance.

Sine-input describing function ``N = (b1 + j a1) / A``: the complex ratio of the output's
fundamental to the input ``x = A sin ωt`` (Gelb & Vander Velde, *Multiple-Input
Describing Functions and Nonlinear System Design*, McGraw-Hill 1968, ch. 2).

Saturation with slope ``k`` and limit ``a`` (Gelb & Vander Velde, ch. 2)::

    N(A) = k                                                  A ≤ a
    N(A) = (2k/π) [asin(a/A) + (a/A) sqrt(1 - (a/A)²)]        A > a

Rate limiter ``|dy/dt| ≤ R`` driven by ``A sin ωt``: N depends only on
``ρ = R / (A ω)`` (the limiter is active when ``A ω > R``, i.e. ρ < 1; Duda 1997 calls
``A ω = R`` the onset). We use the exact steady-state waveform:

* ``ρ ≥ 1``: ``N = 1``;
* ``ρ* < ρ < 1`` with ``ρ* = 1 / sqrt(1 + π²/4) ≈ 0.537``: the output leaves the input
  where the input rate reaches -R (``θ_L = π - acos ρ``), ramps at -R, and re-joins the
  input at ``θ_M`` (root of ``sin θ + sin θ_L = ρ (θ - θ_L + π)``); the Fourier integrals
  of the ramps and the followed arcs are taken in closed form;
* ``ρ ≤ ρ*``: the output is a triangle wave of amplitude ``π R / (2ω)``; its fundamental
  gives ``N = (4ρ/π) exp(-j acos(π ρ / 2))`` (amplitude ``4R/(π ω A)``; the phase lag
  tends to 90°). Both branches are derived here from the waveform and checked against a
  simulated rate limiter in the tests, not against a published table.

The two branches meet continuously at ρ*. Harmonic balance for a loop
``x = -G(s) e^{-τs} N x`` (the nonlinearity's output drives G, its input is minus G's
output: negative feedback) solves ``1 + G(jω) e^{-jωτ} N(A, ω) = 0`` for ``(A, ω)``.
Stability of a solution uses Loeb's criterion ``U_A V_ω - U_ω V_A > 0`` on
``1 + G N = U + jV`` (exact for frequency-independent N, an approximation for the rate
limiter whose N also depends on ω).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.scoring.criteria._system import (
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)

RHO_TRIANGLE = 1.0 / np.sqrt(1.0 + np.pi**2 / 4.0)


def saturation_df(amplitude: float, limit: float, slope: float = 1.0) -> float:
    """Describing function of a symmetric saturation (real, no phase).

    Parameters
    ----------
    amplitude : float
        Input sine amplitude A (input units), > 0.
    limit : float
        Input level at which the output saturates, > 0 (output saturates at slope*limit).
    slope : float
        Linear gain below the limit.
    """
    a_in = check_positive(amplitude, "amplitude")
    lim = check_positive(limit, "limit")
    if a_in <= lim:
        return float(slope)
    r = lim / a_in
    return float(slope * 2.0 / np.pi * (np.arcsin(r) + r * np.sqrt(1.0 - r * r)))


def _ramp(c: float, k: float, p: float, q: float) -> tuple[float, float]:
    """∫ (c + kθ) sin θ and ∫ (c + kθ) cos θ over [p, q]."""

    def s(t: float) -> float:
        return -(c + k * t) * np.cos(t) + k * np.sin(t)

    def co(t: float) -> float:
        return (c + k * t) * np.sin(t) + k * np.cos(t)

    return s(q) - s(p), co(q) - co(p)


def rate_limiter_df_rho(rho: float) -> complex:
    """Rate-limiter describing function as a function of ``ρ = R / (A ω)`` (> 0)."""
    rho = check_positive(rho, "rho")
    if rho >= 1.0:
        return complex(1.0)
    if rho <= RHO_TRIANGLE:
        return complex((4.0 * rho / np.pi) * np.exp(-1j * np.arccos(np.pi * rho / 2.0)))
    th_l = np.pi - np.arccos(rho)
    th_0 = th_l - np.pi
    s_l = np.sin(th_l)

    def gap(t: float) -> float:
        return np.sin(t) + s_l - rho * (t - th_0)

    grid = np.linspace(th_0, th_l, 257)[1:]
    vals = np.sin(grid) + s_l - rho * (grid - th_0)
    neg = np.nonzero(vals < 0)[0]
    if neg.size == 0:  # numerically at ρ*: the arc to follow has zero length
        th_m = th_l
    else:
        i = int(neg[0])
        lo = grid[i - 1] if i > 0 else th_0 + 1e-12
        from scipy.optimize import brentq  # not at import: 0.27 s

        th_m = brentq(gap, lo, grid[i], xtol=1e-14)
    i_s, i_c = _ramp(-s_l - rho * th_0, rho, th_0, th_m)
    i_s += (th_l - th_m) / 2.0 - (np.sin(2 * th_l) - np.sin(2 * th_m)) / 4.0
    i_c += (np.sin(th_l) ** 2 - np.sin(th_m) ** 2) / 2.0
    b1, a1 = 2.0 / np.pi * i_s, 2.0 / np.pi * i_c
    return complex(b1, a1)


def rate_limiter_df(amplitude: float, omega_rad_s: float, rate_limit: float) -> complex:
    """Rate-limiter describing function for the input ``A sin ωt``.

    Parameters
    ----------
    amplitude : float
        Input amplitude A (units), > 0.
    omega_rad_s : float
        Input frequency (rad/s), > 0.
    rate_limit : float
        Output rate limit R (units/s), > 0.

    Returns
    -------
    complex
        ``N``; ``angle(N) ≤ 0`` is the phase lag (rad).
    """
    a_in = check_positive(amplitude, "amplitude")
    w = check_positive(omega_rad_s, "omega_rad_s")
    r = check_positive(rate_limit, "rate_limit")
    return rate_limiter_df_rho(r / (a_in * w))


@dataclass(frozen=True)
class LimitCycle:
    """One harmonic-balance solution.

    Attributes
    ----------
    amplitude : float
        Amplitude of the nonlinearity's input (its units).
    omega_rad_s : float
    stable : bool
        Loeb's criterion.
    """

    amplitude: float
    omega_rad_s: float
    stable: bool


@dataclass(frozen=True)
class LimitCycleResult:
    """Predicted limit cycle: the stable solution of smallest amplitude (NaN if none).

    Attributes
    ----------
    found : float
        1.0 if a stable limit cycle is predicted.
    amplitude : float
    omega_rad_s : float
    period_s : float
    solutions : tuple of LimitCycle
        All solutions found, ascending amplitude (not in ``as_dict``).
    """

    found: float
    amplitude: float
    omega_rad_s: float
    period_s: float
    solutions: tuple[LimitCycle, ...] = ()

    def as_dict(self) -> dict[str, float]:
        """Flat ``{name: float}`` (the solution list is left out)."""
        return {
            "found": self.found,
            "amplitude": self.amplitude,
            "omega_rad_s": self.omega_rad_s,
            "period_s": self.period_s,
            "n_solutions": float(len(self.solutions)),
        }


def limit_cycles(
    linear: SystemLike,
    nonlinearity: str,
    level: float,
    delay_s: float = 0.0,
    omega_range_rad_s: tuple[float, float] = (1e-2, 1e2),
) -> LimitCycleResult:
    """Harmonic balance ``1 + G(jω) e^{-jωτ} N(A, ω) = 0`` over a grid of starts.

    Parameters
    ----------
    linear : TransferFunction, StateSpace or (num, den)
        G: from the nonlinearity's output to minus its input (negative feedback).
    nonlinearity : {"rate", "saturation"}
    level : float
        Rate limit R (units/s) or saturation limit (units), > 0.
    delay_s : float
        Pure delay in the loop (s).
    omega_range_rad_s : (float, float)
        Frequencies searched (rad/s).

    Returns
    -------
    LimitCycleResult
    """
    g = as_rational(linear, "linear")
    tau = check_delay(delay_s)
    lev = check_positive(level, "level")
    if nonlinearity not in ("rate", "saturation"):
        raise ValueError(f"nonlinearity must be 'rate' or 'saturation', got {nonlinearity!r}")
    w_lo, w_hi = omega_range_rad_s

    def n_of(a_in: float, w: float) -> complex:
        if nonlinearity == "rate":
            return rate_limiter_df_rho(lev / (a_in * w))
        return complex(saturation_df(a_in, lev))

    def p_of(a_in: float, w: float) -> complex:
        return complex(1.0 + g(1j * w) * np.exp(-1j * w * tau) * n_of(a_in, w))

    def resid(z: np.ndarray) -> list[float]:
        zc = np.clip(z, -30.0, 30.0)  # keep the solver's wanderings finite
        a_in, w = float(np.exp(zc[0])), float(np.exp(zc[1]))
        p = p_of(a_in, w)
        return [p.real, p.imag]

    found: list[tuple[float, float]] = []
    from scipy.optimize import root  # not at import: 0.27 s

    for w0 in np.logspace(np.log10(w_lo), np.log10(w_hi), 24):
        for frac in np.logspace(-2.0, -0.02, 8):
            a0 = lev / (frac * w0) if nonlinearity == "rate" else lev / frac
            sol = root(resid, [np.log(a0), np.log(w0)], method="hybr")
            if not sol.success:
                continue
            a_in, w = float(np.exp(sol.x[0])), float(np.exp(sol.x[1]))
            active = lev / (a_in * w) < 1.0 if nonlinearity == "rate" else a_in > lev
            if not (active and w_lo <= w <= w_hi and abs(p_of(a_in, w)) < 1e-9):
                continue
            if any(abs(a_in - a) <= 1e-5 * a and abs(w - b) <= 1e-5 * b for a, b in found):
                continue
            found.append((a_in, w))
    sols = []
    for a_in, w in sorted(found):
        ha, hw = 1e-6 * a_in, 1e-6 * w
        p_a = (p_of(a_in + ha, w) - p_of(a_in - ha, w)) / (2 * ha)
        p_w = (p_of(a_in, w + hw) - p_of(a_in, w - hw)) / (2 * hw)
        loeb = p_a.real * p_w.imag - p_w.real * p_a.imag
        sols.append(LimitCycle(a_in, w, bool(loeb > 0)))
    stable = [s for s in sols if s.stable]
    if not stable:
        nan = float("nan")
        return LimitCycleResult(0.0, nan, nan, nan, tuple(sols))
    best = stable[0]
    return LimitCycleResult(
        1.0, best.amplitude, best.omega_rad_s, 2 * np.pi / best.omega_rad_s, tuple(sols)
    )
