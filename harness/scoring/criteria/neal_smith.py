"""Neal–Smith criterion (Neal & Smith, "An in-flight investigation to develop control
system design criteria for fighter airplanes", AFFDL-TR-70-74, 1970; MIL-STD-1797A
App. A 4.2.1.2 alternative criteria).

The pilot ``Y_p = K e^{-τ_p s} (T_lead s + 1)/(T_lag s + 1)`` with ``τ_p = 0.3 s`` closes
the attitude loop around ``θ/F`` (positive sense). He is assumed to choose K and the
lead/lag so that

1. the closed loop ``θ/θ_c = L/(1+L)`` has phase -90° at the target bandwidth ω_BW
   (Neal & Smith's definition of bandwidth);
2. the droop is no worse than -3 dB: ``|θ/θ_c| ≥ -3 dB`` for all ω ≤ ω_BW;
3. the resonance peak ``max_ω |θ/θ_c|`` (dB) is as small as possible.

Our convention (not Neal & Smith's, who left T_lead and T_lag free): the lead/lag is
centred on ω_BW, ``T_lead T_lag = 1/ω_BW²``, so it gives its extreme phase there and the
search is one-dimensional (the closed-loop gain at ω_BW). Reported: the resonance peak and
the pilot compensation ``∠(jω_BW T_lead + 1)/(jω_BW T_lag + 1)`` (deg, > 0 = lead).

Target bandwidth by flight-phase category (``NEAL_SMITH_BANDWIDTH_RAD_S``): 3.5 rad/s for
Category A (Neal & Smith 1970, fighter tracking, as used in MIL-STD-1797A), 1.5 rad/s for
Category B and 2.5 rad/s for Category C, as the relaxed values are commonly quoted from
MIL-STD-1797A App. A; the B and C values are *not verified* against the handbook here.

Level chart: piecewise-linear boundaries on (compensation deg, resonance peak dB) as
tabulated in C. Regan's public flying-qualities MATLAB toolbox (``NealSmithCrit.m``, 2006,
marked there "TODO: check boundary values"), sets "new" (default) and "old". Level 1
below the Level-1 polyline, Level 2 below the Level-2 line, else Level 3; compensation
outside [-30°, 90°] is clipped onto the chart's range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.statespace import pade
from harness.scoring.criteria._response import log_grid
from harness.scoring.criteria._system import (
    FlatResult,
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)

# set: (Level-1 polyline, Level-2 polyline), points (compensation deg, peak dB)
NEAL_SMITH_BOUNDARIES: dict[str, tuple[tuple[tuple[float, float], ...], ...]] = {
    "new": (
        ((-30.0, -5.0), (-15.0, 3.0), (30.0, 3.0), (45.0, 2.0), (90.0, -17.0)),
        ((-30.0, 12.1875), (90.0, 5.4375)),
    ),
    "old": (
        ((-30.0, -5.0), (-15.0, 3.0), (15.0, 3.0), (42.5, 7.0 / 6.0), (90.0, -18.8889)),
        ((-30.0, 11.0), (0.0, 11.0), (90.0, 6.5)),
    ),
}
NEAL_SMITH_PILOT_DELAY_S = 0.3
NEAL_SMITH_BANDWIDTH_CAT_A_RAD_S = 3.5
NEAL_SMITH_BANDWIDTH_RAD_S = {"A": NEAL_SMITH_BANDWIDTH_CAT_A_RAD_S, "B": 1.5, "C": 2.5}


@dataclass(frozen=True)
class NealSmithResult(FlatResult):
    """Neal–Smith pilot and closed-loop figures (NaN when no pilot meets the rules).

    Attributes
    ----------
    bandwidth_rad_s : float
        Target ω_BW (rad/s).
    feasible : float
        1.0 when a stable closed loop meets the phase and droop conditions.
    pilot_gain : float
    pilot_lead_s, pilot_lag_s : float
        T_lead, T_lag (s).
    pilot_compensation_deg : float
        Phase of the lead/lag at ω_BW (deg).
    resonance_peak_db : float
        ``max |θ/θ_c|`` (dB).
    droop_db : float
        ``min |θ/θ_c|`` for ω ≤ ω_BW (dB).
    level : float
    """

    bandwidth_rad_s: float
    feasible: float
    pilot_gain: float
    pilot_lead_s: float
    pilot_lag_s: float
    pilot_compensation_deg: float
    resonance_peak_db: float
    droop_db: float
    level: float


def neal_smith_level(
    compensation_deg: float, resonance_peak_db: float, boundaries: str = "new"
) -> float:
    """Level (1, 2, 3) on the Neal–Smith chart."""
    if boundaries not in NEAL_SMITH_BOUNDARIES:
        raise ValueError(f"boundaries must be one of {sorted(NEAL_SMITH_BOUNDARIES)}")
    if not (np.isfinite(compensation_deg) and np.isfinite(resonance_peak_db)):
        return float("nan")
    x = float(np.clip(compensation_deg, -30.0, 90.0))
    for level, line in enumerate(NEAL_SMITH_BOUNDARIES[boundaries], start=1):
        xs, ys = zip(*line, strict=True)
        if resonance_peak_db <= np.interp(x, xs, ys):
            return float(level)
    return 3.0


def neal_smith(
    system: SystemLike,
    delay_s: float = 0.0,
    bandwidth_rad_s: float | None = None,
    pilot_delay_s: float = NEAL_SMITH_PILOT_DELAY_S,
    droop_db: float = -3.0,
    boundaries: str = "new",
    category: str = "A",
) -> NealSmithResult:
    """Neal–Smith pilot compensation and resonance peak of an attitude response.

    Parameters
    ----------
    system : TransferFunction, StateSpace or (num, den)
        ``θ/F``, positive sense, proper.
    delay_s : float
        Vehicle pure delay (s), exact.
    bandwidth_rad_s : float, optional
        Target closed-loop bandwidth ω_BW (rad/s); default the category's.
    pilot_delay_s : float
        Pilot delay (s), 0.3 in Neal & Smith.
    droop_db : float
        Allowed droop below 0 dB for ω ≤ ω_BW (dB, negative).
    boundaries : {"new", "old"}
        Level chart, see the module docstring.
    category : {"A", "B", "C"}
        Flight-phase category: the target bandwidth when ``bandwidth_rad_s`` is not given.

    Returns
    -------
    NealSmithResult
    """
    plant = as_rational(system)
    tau = check_delay(delay_s) + check_delay(pilot_delay_s, "pilot_delay_s")
    if category not in NEAL_SMITH_BANDWIDTH_RAD_S:
        raise ValueError(f"category must be one of A, B, C, got {category!r}")
    if bandwidth_rad_s is None:
        bandwidth_rad_s = NEAL_SMITH_BANDWIDTH_RAD_S[category]
    w_bw = check_positive(bandwidth_rad_s, "bandwidth_rad_s")
    if not (np.isfinite(droop_db) and droop_db < 0):
        raise ValueError(f"droop_db must be finite and < 0 dB, got {droop_db!r}")
    if boundaries not in NEAL_SMITH_BOUNDARIES:
        raise ValueError(f"boundaries must be one of {sorted(NEAL_SMITH_BOUNDARIES)}")
    w = log_grid(w_bw * 1e-3, w_bw * 1e2, per_decade=200)
    w = np.sort(np.append(w, w_bw))
    p_w = plant(1j * w) * np.exp(-1j * w * tau)
    p_bw = complex(plant(1j * w_bw) * np.exp(-1j * w_bw * tau))
    num_d, den_d = pade(tau, 8) if tau > 0 else ([1.0], [1.0])

    def design(t_db: float) -> tuple[float, float, float, float, float, float, bool] | None:
        t = 10 ** (t_db / 20.0)
        l_bw = -1j * t / (1 + 1j * t)  # closed loop -j t at ω_BW
        c_bw = l_bw / p_bw
        phi = float(np.angle(c_bw))
        if not -np.pi / 2 < phi < np.pi / 2:
            return None
        x = np.tan((phi + np.pi / 2) / 2)  # ω_BW T_lead
        t1, t2 = x / w_bw, 1.0 / (x * w_bw)
        k = abs(c_bw) / x
        cl = 1.0 / (1.0 + 1.0 / (k * (1j * w * t1 + 1) / (1j * w * t2 + 1) * p_w))
        mag = 20 * np.log10(np.abs(cl))
        den_cl = np.polyadd(
            np.polymul(np.polymul([t2, 1.0], plant.den), den_d),
            k * np.polymul(np.polymul([t1, 1.0], plant.num), num_d),
        )
        stable = bool(np.all(np.roots(den_cl).real < 0))
        return (
            k,
            t1,
            t2,
            float(np.rad2deg(phi)),
            float(mag.max()),
            float(mag[w <= w_bw].min()),
            stable,
        )

    def cost(t_db: float) -> float:
        d = design(t_db)
        if d is None or not d[6] or d[5] < droop_db - 1e-9:
            return np.inf
        return d[4]

    grid = np.linspace(droop_db, 30.0, 331)
    costs = np.array([cost(t) for t in grid])
    nan = float("nan")
    if not np.any(np.isfinite(costs)):
        return NealSmithResult(w_bw, 0.0, nan, nan, nan, nan, nan, nan, nan)
    i = int(np.argmin(costs))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = grid[i]
    if hi > lo:
        from scipy.optimize import minimize_scalar  # not at import: 0.27 s

        res = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
        if np.isfinite(res.fun) and res.fun <= costs[i]:
            best = float(res.x)
    d = design(best)
    if d is None:  # cannot happen: best has a finite cost
        raise RuntimeError("Neal-Smith search lost its feasible design")
    k, t1, t2, comp, peak, droop, _ = d
    return NealSmithResult(
        bandwidth_rad_s=w_bw,
        feasible=1.0,
        pilot_gain=k,
        pilot_lead_s=t1,
        pilot_lag_s=t2,
        pilot_compensation_deg=comp,
        resonance_peak_db=peak,
        droop_db=droop,
        level=neal_smith_level(comp, peak, boundaries),
    )
