"""Open-loop onset point (OLOP) of rate limiting (Duda, "Prediction of pilot-in-the-loop
oscillations due to rate saturation", J. Guidance, Control, and Dynamics 20(3), 1997).

Loop structure. Break the loop at the rate limiter's output v. With the limiter linear,
its input is ``x = F(s) δ - L(s) v``: δ is the pilot-side input (the attitude command
θ_c for a pilot model closing the loop, or the stick for a pilot gain), F the path from
δ to the limiter input with the loop open, and L the open loop from the limiter output
round to (minus) its input, including the pilot. Closed loop from δ to the limiter input:
``x/δ = F / (1 + L)``.

Onset frequency ω_onset (Duda 1997): for a sinusoidal input of amplitude A_δ the limiter
input's rate amplitude is ``ω |F/(1+L)| A_δ``; ω_onset is the lowest frequency at which it
reaches the rate limit R. The OLOP is the open-loop frequency response ``L(jω_onset)``
on the Nichols chart: its continuous phase (deg, unwrapped from low frequency) and gain
(dB).

Boundary. Duda's criterion predicts a PIO when the OLOP lies above a boundary on the
Nichols chart drawn from flight-test data. The default, :data:`DUDA_BOUNDARY`, is the
published line as reproduced in Gilbreath's AFIT OLOP study (2001): through (open-loop
phase deg, gain dB) (-180, 0), (-160, 0), (-140, 1.1), (-120, 2.5), (-100, 5.5),
(-90, 7.5), (-60, 13.5). An OLOP whose phase lies outside the chart's range
(-180°...-60°) is not judged: ``olop_predicts_pio`` is NaN and ``reason`` says why.
:func:`df_locus_boundary` (the -1/N locus of the rate-limiter describing function,
extended left at 0 dB to -220°) stays available through ``boundary``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from harness.scoring.criteria._response import Response
from harness.scoring.criteria._system import (
    FlatResult,
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)
from harness.scoring.criteria.describing import RHO_TRIANGLE, rate_limiter_df_rho

UNIT = ([1.0], [1.0])  # the unit transfer function


@functools.cache
def df_locus_boundary() -> tuple[tuple[float, float], ...]:
    """The describing-function locus as a boundary (phase deg, gain dB), ascending phase
    (made at first use: it needs ``scipy.optimize``, 0.27 s to import, which no run
    needs)."""
    rho = np.concatenate(
        [np.linspace(0.999, RHO_TRIANGLE, 40), np.geomspace(RHO_TRIANGLE, 0.02, 40)[1:]]
    )
    pts = [(-220.0, 0.0), (-180.0, 0.0)]
    for r in rho:
        n = rate_limiter_df_rho(float(r))
        pts.append((float(-180.0 - np.rad2deg(np.angle(n))), float(-20 * np.log10(abs(n)))))
    return tuple(pts)


DUDA_BOUNDARY: tuple[tuple[float, float], ...] = (
    (-180.0, 0.0),
    (-160.0, 0.0),
    (-140.0, 1.1),
    (-120.0, 2.5),
    (-100.0, 5.5),
    (-90.0, 7.5),
    (-60.0, 13.5),
)
"""Duda's published OLOP boundary (phase deg, gain dB), the default; module docstring."""


@dataclass(frozen=True)
class OlopResult(FlatResult):
    """OLOP figures (NaN when the limiter never reaches onset in the range).

    Attributes
    ----------
    olop_frequency_rad_s : float
        ω_onset (rad/s).
    olop_phase_deg : float
        Continuous phase of L at ω_onset (deg).
    olop_gain_db : float
        Gain of L at ω_onset (dB).
    boundary_gain_db : float
        Boundary gain at the OLOP phase (dB; NaN outside the boundary's phase range).
    olop_predicts_pio : float
        1.0 when the OLOP lies above the boundary, 0.0 below it or when the limiter never
        reaches onset, NaN when the OLOP is off the chart (see ``reason``).
    reason : str
        Why the OLOP is not judged or not defined ("" when judged).
    """

    olop_frequency_rad_s: float
    olop_phase_deg: float
    olop_gain_db: float
    boundary_gain_db: float
    olop_predicts_pio: float
    reason: str = ""


def olop(
    open_loop: SystemLike,
    rate_limit: float,
    input_amplitude: float,
    feedforward: SystemLike | None = None,
    open_loop_delay_s: float = 0.0,
    feedforward_delay_s: float = 0.0,
    boundary: Sequence[tuple[float, float]] | None = None,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> OlopResult:
    """Open-loop onset point of a rate limiter in a closed loop.

    Parameters
    ----------
    open_loop : TransferFunction, StateSpace or (num, den)
        L: limiter output to minus limiter input, loop broken at the limiter output.
    rate_limit : float
        R (limiter units per s), > 0.
    input_amplitude : float
        Amplitude A_δ of the sinusoidal input (δ units), > 0.
    feedforward : TransferFunction, StateSpace or (num, den), optional
        F: δ to the limiter input with the loop open (default: 1).
    open_loop_delay_s, feedforward_delay_s : float
        Pure delays (s) in L and F, exact.
    boundary : sequence of (phase deg, gain dB), optional
        Polyline with ascending phase; PIO is predicted above it. Default
        :data:`DUDA_BOUNDARY`; its phase range is the chart's.
    omega_range_rad_s : (float, float), optional
        Frequencies searched for the onset (rad/s); default from L's poles and zeros.

    Returns
    -------
    OlopResult
    """
    lr = as_rational(open_loop, "open_loop")
    fr = as_rational(feedforward if feedforward is not None else UNIT, "feedforward")
    r = check_positive(rate_limit, "rate_limit")
    a_in = check_positive(input_amplitude, "input_amplitude")
    tau_l = check_delay(open_loop_delay_s, "open_loop_delay_s")
    tau_f = check_delay(feedforward_delay_s, "feedforward_delay_s")
    pts = np.asarray(DUDA_BOUNDARY if boundary is None else boundary, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or np.any(np.diff(pts[:, 0]) <= 0):
        raise ValueError("boundary must be >= 2 (phase_deg, gain_db) points, phase ascending")
    resp = Response(lr, tau_l, omega_range_rad_s)

    def log_ratio(w: float | np.ndarray) -> np.ndarray:
        lw = resp.value(w)
        fw = fr(1j * np.asarray(w)) * np.exp(-1j * np.asarray(w) * tau_f)
        return np.log(np.asarray(w) * np.abs(fw / (1.0 + lw)) * a_in / r)

    grid = resp.omega
    vals = log_ratio(grid)
    above = np.nonzero(vals >= 0)[0]
    if above.size == 0:
        return no_onset(float(grid[0]), float(grid[-1]))
    i = int(above[0])
    if i == 0:
        w_on = float(grid[0])
    else:
        from scipy.optimize import brentq  # not at import: 0.27 s

        w_on = float(brentq(lambda w: float(log_ratio(w)), grid[i - 1], grid[i], xtol=1e-13))
    phase = resp.phase_deg(w_on)
    gain = resp.gain_db(w_on)
    return OlopResult(w_on, phase, gain, *verdict(phase, gain, pts))


def no_onset(lo_rad_s: float, hi_rad_s: float) -> OlopResult:
    """The OLOP of a limiter that never reaches onset between ``lo`` and ``hi`` (rad/s):
    undefined, and no rate-limit PIO predicted."""
    nan = float("nan")
    reason = f"the limiter does not reach onset in {lo_rad_s:.3g}-{hi_rad_s:.3g} rad/s"
    return OlopResult(nan, nan, nan, nan, 0.0, reason)


def verdict(phase_deg: float, gain_db: float, boundary: np.ndarray) -> tuple[float, float, str]:
    """``(boundary gain at the OLOP's phase (dB), 1.0 if the OLOP lies above it, reason)``;
    outside the boundary's phase range (the chart) ``(NaN, NaN, why)``: not judged.
    ``boundary``: (phase deg, gain dB) rows, ascending phase."""
    if boundary[0, 0] <= phase_deg <= boundary[-1, 0]:
        b = float(np.interp(phase_deg, boundary[:, 0], boundary[:, 1]))
        return b, float(gain_db > b), ""
    lo, hi = float(boundary[0, 0]), float(boundary[-1, 0])
    why = f"OLOP phase {phase_deg:.1f} deg is outside the chart ({lo:g} to {hi:g} deg)"
    return float("nan"), float("nan"), why
