"""Gibson's phase rate and attitude dropback.

Phase rate (Gibson, "Piloted handling qualities design criteria for high order flight
control systems", AGARD-CP-333, 1982; Gibson, "The definition, understanding and design of
aircraft handling qualities", Delft University of Technology, report LR-756):
the average rate of phase roll-off between the -180° frequency and twice it,

    phase_rate = (φ(ω180) - φ(2 ω180)) / (f180)   [deg/Hz],  f180 = ω180 / 2π,

positive for a phase that falls with frequency. Gibson's Level-1 / PIO-resistant limit as
commonly quoted: phase rate below 100 deg/Hz (:data:`GIBSON_PHASE_RATE_LIMIT_DEG_HZ`).
The local derivative ``-dφ/df`` at ω180 is also reported; for a pure delay the two agree.

Dropback (Gibson 1982 and LR-756; reproduced in Mitchell & Hoh, AFRL-VA-WP-TR-2000-3046): the
attitude response to a rectangular pitch-rate command pulse held until the rate is steady,
then released. With ``q_ss`` the steady pitch rate per unit input during the hold:

* ``q_peak_ratio = q_peak / q_ss`` (peak pitch rate during the hold);
* ``dropback_ratio_s = DB / q_ss``: DB is the attitude peak after release minus the final
  attitude when the attitude overshoots its final value (dropback, > 0); otherwise the
  attitude at release minus the final attitude (≤ 0: the attitude keeps creeping on);
* ``dropback_release_ratio_s``: always (attitude at release - final attitude) / q_ss. For
  the second-order short-period model ``q = K(T_θ2 s+1)/(s²+2ζωs+ω²)`` this equals
  ``T_θ2 - 2ζ/ω`` exactly after a long hold (the first moment of the response).

Satisfactory region for precision tracking (Gibson's dropback chart as commonly
reproduced): ``0 ≤ DB/q_ss ≤ 0.25 s`` and ``q_peak/q_ss ≤ 3``. A negative dropback is
"sluggish", above 0.25 s "abrupt bobbling" for tracking (up to about 0.5 s is
accepted for landing). These numbers are not verified here against the original figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from harness.scoring.criteria._response import Response
from harness.scoring.criteria._system import (
    FlatResult,
    Rational,
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)

GIBSON_PHASE_RATE_LIMIT_DEG_HZ = 100.0
DROPBACK_TRACKING_RANGE_S = (0.0, 0.25)
Q_PEAK_RATIO_MAX = 3.0


@dataclass(frozen=True)
class PhaseRateResult(FlatResult):
    """Gibson's phase rate (NaN without a -180° crossing).

    Attributes
    ----------
    omega_180_rad_s : float
    frequency_180_hz : float
    phase_rate_deg_hz : float
        Average phase roll-off between ω180 and 2ω180 (deg/Hz).
    phase_rate_local_deg_hz : float
        ``-dφ/df`` at ω180 (deg/Hz).
    level1 : float
        1.0 if the phase rate is below the 100 deg/Hz limit.
    """

    omega_180_rad_s: float
    frequency_180_hz: float
    phase_rate_deg_hz: float
    phase_rate_local_deg_hz: float
    level1: float


def phase_rate(
    system: SystemLike,
    delay_s: float = 0.0,
    band_lo_rad_s: float = 0.0,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> PhaseRateResult:
    """Gibson's phase rate of an attitude response ``theta/F`` (positive sense).

    Parameters
    ----------
    system : TransferFunction, StateSpace or (num, den)
    delay_s : float
        Pure time delay (s).
    band_lo_rad_s : float
        ω180 is the first -180° crossing at or above this frequency (rad/s), as in
        ``bandwidth``.
    omega_range_rad_s : (float, float), optional
        Frequency grid (rad/s); default from the system's poles, zeros and delay.

    Returns
    -------
    PhaseRateResult
    """
    resp = Response(as_rational(system), check_delay(delay_s), omega_range_rad_s)
    return phase_rate_of(resp, band_lo_rad_s)


def phase_rate_of(resp: Response, band_lo_rad_s: float = 0.0) -> PhaseRateResult:
    """``phase_rate`` of an attitude response already computed (parameters as there)."""
    w180s = [w for w in resp.phase_crossings(-180.0) if w >= band_lo_rad_s]
    if not w180s:
        return phase_rate_result(float("nan"), [])
    w = w180s[0]
    return phase_rate_result(w, [resp.phase_deg(x) for x in phase_rate_points(w)])


def phase_rate_points(omega_180_rad_s: float) -> list[float]:
    """Where the phase rate reads the phase (rad/s): ω180, 2 ω180 and ω180 ± 1e-6 ω180."""
    w, h = omega_180_rad_s, 1e-6 * omega_180_rad_s
    return [w, 2 * w, w + h, w - h]


def phase_rate_result(omega_180_rad_s: float, phases_deg: Sequence[float]) -> PhaseRateResult:
    """The phase rate from the phase (deg) at each of ``phase_rate_points`` (NaN without
    a -180° crossing: ``omega_180_rad_s`` NaN, no phases)."""
    nan = float("nan")
    if not np.isfinite(omega_180_rad_s):
        return PhaseRateResult(nan, nan, nan, nan, nan)
    w = omega_180_rad_s
    f180 = w / (2 * np.pi)
    rate = (phases_deg[0] - phases_deg[1]) / f180
    h = 1e-6 * w
    dphi_dw = (phases_deg[2] - phases_deg[3]) / (2 * h)
    local = -dphi_dw * 2 * np.pi
    return PhaseRateResult(
        omega_180_rad_s=w,
        frequency_180_hz=f180,
        phase_rate_deg_hz=float(rate),
        phase_rate_local_deg_hz=float(local),
        level1=float(rate < GIBSON_PHASE_RATE_LIMIT_DEG_HZ),
    )


@dataclass(frozen=True)
class DropbackResult(FlatResult):
    """Gibson's pulse-response measures (NaN when the response has no steady rate).

    Attributes
    ----------
    q_ss_per_input : float
        Steady pitch rate per unit input (rad/s per unit).
    q_peak_ratio : float
        Peak pitch rate during the hold over ``q_ss``.
    dropback_ratio_s : float
        DB / q_ss (s), see the module docstring for DB.
    dropback_release_ratio_s : float
        (attitude at release - final attitude) / q_ss (s).
    hold_s : float
        Pulse length used (s).
    satisfactory_tracking : float
        1.0 inside Gibson's precision-tracking region.
    """

    q_ss_per_input: float
    q_peak_ratio: float
    dropback_ratio_s: float
    dropback_release_ratio_s: float
    hold_s: float
    satisfactory_tracking: float


def _simulate_pulse(rat: Rational, hold_s: float, total_s: float, dt_s: float) -> np.ndarray:
    """Exact (ZOH) response of ``rat`` to a unit pulse of length hold_s; samples at dt."""
    import control

    ss = control.ss(rat.tf())
    a = np.asarray(ss.A, dtype=float)
    b = np.asarray(ss.B, dtype=float).reshape(-1)
    c = np.asarray(ss.C, dtype=float).reshape(-1)
    d = float(np.asarray(ss.D).reshape(-1)[0])
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a * dt_s
    m[:n, n] = b * dt_s
    e = expm(m)
    ad, bd = e[:n, :n], e[:n, n]
    steps = round(total_s / dt_s) + 1
    k_release = round(hold_s / dt_s)
    x = np.zeros(n)
    y = np.empty(steps)
    for k in range(steps):
        u = 1.0 if k < k_release else 0.0
        y[k] = c @ x + d * u
        x = ad @ x + bd * u
    return y


def dropback(
    system: SystemLike,
    response: str = "q",
    hold_s: float | None = None,
    dt_s: float | None = None,
) -> DropbackResult:
    """Gibson's dropback and pitch-rate overshoot from a simulated rectangular pulse.

    Parameters
    ----------
    system : TransferFunction, StateSpace or (num, den)
        ``q/input`` (``response="q"``) or ``theta/input`` (``response="theta"``; then
        ``q = s theta`` must be proper), positive sense. A pure delay only shifts the
        response in time and does not change these measures, so none is taken.
    response : {"q", "theta"}
    hold_s : float, optional
        Pulse length (s); default: 20 times the slowest time constant of the non-zero
        poles, clipped to [5, 120] s, so that the rate is steady at release.
    dt_s : float, optional
        Simulation step (s); default: 1/50 of the fastest time constant, at most 0.01 s,
        and no finer than 1/100000 of the hold (the ZOH discretisation is exact, the step
        only sets how finely peaks are located).

    Returns
    -------
    DropbackResult
        NaN values when the steady pitch rate is zero or undefined (attitude-command
        systems, or a free integrator in ``q``).
    """
    if response not in ("q", "theta"):
        raise ValueError(f"response must be 'q' or 'theta', got {response!r}")
    rat = as_rational(system)
    if response == "theta":
        num_q = np.polymul(rat.num, [1.0, 0.0])
        rat = as_rational((num_q, rat.den), name="s * theta/input (pitch rate)")
    theta = as_rational((rat.num, np.polymul(rat.den, [1.0, 0.0])), name="theta")
    poles = np.roots(rat.den)
    nonzero = np.abs(poles[np.abs(poles) > 1e-9])
    nan = float("nan")
    slow = (
        float(1.0 / max(float(np.min(np.abs(poles[np.abs(poles) > 1e-9].real))), 1e-9))
        if nonzero.size
        else 1.0
    )
    fast = float(1.0 / np.max(nonzero)) if nonzero.size else 1.0
    if hold_s is None:
        hold = float(np.clip(20 * slow, 5.0, 120.0))
    else:
        hold = check_positive(hold_s, "hold_s")
    if dt_s is None:
        dt = max(min(fast / 50.0, 0.01), hold / 1e5)
    else:
        dt = check_positive(dt_s, "dt_s")
    q_ss = rat.low_frequency_gain() if rat.origin_order() == 0 else nan
    if not np.isfinite(q_ss) or abs(q_ss) < 1e-12 or np.any(poles.real > 1e-9):
        return DropbackResult(q_ss, nan, nan, nan, hold, nan)
    total = 2.0 * hold
    q = _simulate_pulse(rat, hold, total, dt)
    th = _simulate_pulse(theta, hold, total, dt)
    k_rel = round(hold / dt)
    q_peak = q[:k_rel][np.argmax(q[:k_rel] * np.sign(q_ss))]
    th_final = q_ss * k_rel * dt  # area of the rate response = DC gain * pulse area
    after = th[k_rel:] * np.sign(q_ss)
    peak_after = float(np.max(after)) * np.sign(q_ss)
    release = th[k_rel]
    if (peak_after - th_final) * np.sign(q_ss) > 1e-9 * abs(th_final):
        db = peak_after - th_final
    else:
        db = release - th_final
    ratio = float(db / q_ss)
    q_ratio = float(q_peak / q_ss)
    lo, hi = DROPBACK_TRACKING_RANGE_S
    ok = float(lo <= ratio <= hi and q_ratio <= Q_PEAK_RATIO_MAX)
    return DropbackResult(
        q_ss_per_input=float(q_ss),
        q_peak_ratio=q_ratio,
        dropback_ratio_s=ratio,
        dropback_release_ratio_s=float((release - th_final) / q_ss),
        hold_s=hold,
        satisfactory_tracking=ok,
    )
