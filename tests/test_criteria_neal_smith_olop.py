"""Neal–Smith pilot optimisation and OLOP against their defining conditions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from harness.scoring.criteria import neal_smith, neal_smith_level, olop
from harness.scoring.criteria.olop import df_locus_boundary


def _closed_loop(r, num, den, w, tau=0.3):
    p = np.polyval(num, 1j * w) / np.polyval(den, 1j * w) * np.exp(-1j * w * tau)
    c = r.pilot_gain * (1j * w * r.pilot_lead_s + 1) / (1j * w * r.pilot_lag_s + 1)
    return c * p / (1 + c * p)


@pytest.mark.parametrize(
    ("num", "den"),
    [([1.0], [1.0, 0.0]), ([4.0], [0.5, 1.0, 0.0]), ([16.0, 8.0], [1.0, 4.8, 16.0, 0.0])],
)
def test_neal_smith_conditions(num, den):
    """Neal & Smith (1970): the optimised pilot puts the closed-loop phase at -90° at
    ω_BW = 3.5 rad/s with droop ≥ -3 dB below ω_BW; with the minimum peak the droop
    constraint is active (= -3 dB). The reported compensation is the lead/lag phase at
    ω_BW, and T_lead T_lag = 1/ω_BW² (our centring convention)."""
    r = neal_smith((num, den))
    assert r.feasible == 1.0
    w_bw = 3.5
    cl = _closed_loop(r, num, den, np.array([w_bw]))[0]
    assert np.rad2deg(np.angle(cl)) == pytest.approx(-90.0, abs=1e-6)
    w = np.logspace(np.log10(w_bw) - 3, np.log10(w_bw), 4000)
    mag = 20 * np.log10(np.abs(_closed_loop(r, num, den, w)))
    assert mag.min() >= -3.0 - 1e-3
    assert r.droop_db == pytest.approx(-3.0, abs=0.02)
    comp = np.angle((1j * w_bw * r.pilot_lead_s + 1) / (1j * w_bw * r.pilot_lag_s + 1), deg=True)
    assert r.pilot_compensation_deg == pytest.approx(comp, abs=1e-9)
    assert r.pilot_lead_s * r.pilot_lag_s == pytest.approx(1 / w_bw**2, rel=1e-9)
    wall = np.logspace(-2, 2.5, 20000)
    peak = 20 * np.log10(np.abs(_closed_loop(r, num, den, wall)).max())
    assert r.resonance_peak_db == pytest.approx(peak, abs=0.05)


def test_neal_smith_ideal_integrator_is_level_1():
    """K/s, the ideal attitude controlled element, needs modest lead and has no
    resonance: Level 1 on the Neal–Smith chart."""
    r = neal_smith(([1.0], [1.0, 0.0]))
    assert 0.0 < r.pilot_compensation_deg < 30.0
    assert r.resonance_peak_db < 1.0
    assert r.level == 1.0


def test_neal_smith_chart():
    """Points against the tabulated boundaries ("new" set)."""
    assert neal_smith_level(0.0, 0.0) == 1.0
    assert neal_smith_level(0.0, 5.0) == 2.0
    assert neal_smith_level(0.0, 15.0) == 3.0
    assert neal_smith_level(60.0, 0.0) == 2.0  # Level-1 line is at -4.3 dB there
    assert neal_smith_level(-60.0, -6.0) == 1.0  # clipped onto -30°
    assert neal_smith_level(0.0, 10.5, "old") == 2.0
    assert neal_smith_level(0.0, 11.5, "old") == 3.0


def test_olop_closed_form():
    """Limiter input x = K(δ - θ), θ = v e^{-τs}/s: F = K, L = K e^{-τs}/s. For τ = 0
    x/δ = K s/(s + K); onset when ω |x/δ| A = R, i.e. ω² K A = R √(ω² + K²), solved in
    closed form: ω² = (R² + √(R⁴ + 4 K⁴ A² R²))/(2 K² A²). OLOP: phase -90°, gain
    20 log10(K/ω) (Duda 1997 definitions)."""
    k, a, r = 2.0, 1.0, 1.0
    w2 = (r**2 + np.sqrt(r**4 + 4 * k**4 * a**2 * r**2)) / (2 * k**2 * a**2)
    res = olop(([k], [1.0, 0.0]), r, a, feedforward=([k], [1.0]))
    assert res.olop_frequency_rad_s == pytest.approx(np.sqrt(w2), rel=1e-10)
    assert res.olop_phase_deg == pytest.approx(-90.0, abs=1e-9)
    assert res.olop_gain_db == pytest.approx(20 * np.log10(k / np.sqrt(w2)), rel=1e-10)


def test_olop_with_delay_and_boundary():
    """With a delay, onset from brentq on the analytic |x/δ|; the PIO flag compares the
    OLOP gain with the boundary interpolated at its phase."""
    k, a, r, tau = 3.0, 1.0, 2.0, 0.3

    def ratio(w):
        lw = k * np.exp(-1j * w * tau) / (1j * w)
        return w * abs(k / (1 + lw)) * a / r - 1.0

    w_on = brentq(ratio, 1e-2, 1e2)
    res = olop(
        ([k], [1.0, 0.0]),
        r,
        a,
        feedforward=([k], [1.0]),
        open_loop_delay_s=tau,
        boundary=df_locus_boundary(),
    )
    assert res.olop_frequency_rad_s == pytest.approx(w_on, rel=1e-9)
    assert res.olop_phase_deg == pytest.approx(-90.0 - np.rad2deg(w_on * tau), rel=1e-9)
    pts = np.asarray(df_locus_boundary())
    b = np.interp(res.olop_phase_deg, pts[:, 0], pts[:, 1])
    assert res.boundary_gain_db == pytest.approx(b)
    assert res.olop_predicts_pio == float(res.olop_gain_db > b)
    low = olop(
        ([k], [1.0, 0.0]),
        r,
        a,
        feedforward=([k], [1.0]),
        open_loop_delay_s=tau,
        boundary=[(-400.0, 60.0), (0.0, 60.0)],
    )
    assert low.olop_predicts_pio == 0.0


def test_olop_never_reaches_onset():
    """A small input never rate-limits in the range: NaN and no PIO predicted."""
    res = olop(([1.0], [1.0, 1.0]), 10.0, 1e-3)
    assert np.isnan(res.olop_frequency_rad_s) and res.olop_predicts_pio == 0.0
