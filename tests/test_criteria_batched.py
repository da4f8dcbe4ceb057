"""Criteria of many loops at once (``_stacked.py``, ``loop_batch.loop_analysis_many``,
``olop_vehicles``) against each loop alone and against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.core.statespace import StateSpace, pade, tf2ss
from harness.scoring.criteria._loop_rows import PolynomialStack, unwrap_rows
from harness.scoring.criteria._response import Response
from harness.scoring.criteria._stacked import ResponseStack, phase_crossings
from harness.scoring.criteria._system import as_rational
from harness.scoring.criteria.attitude_batch import attitude_criteria_many
from harness.scoring.criteria.bandwidth import bandwidth_of
from harness.scoring.criteria.gibson import phase_rate_of
from harness.scoring.criteria.loop import loop_analysis
from harness.scoring.criteria.loop_batch import loop_analysis_many
from harness.scoring.criteria.rate_loop import RateLoopResponse, olop_gains, olop_vehicles

DELAYS_S = (0.1, 0.2, 0.35)


def _integrator() -> StateSpace:
    """``θ/p = -1/s`` (elevator sense) in state space."""
    return StateSpace(np.zeros((1, 1)), np.ones((1, 1)), -np.ones((1, 1)), np.zeros((1, 1)))


def test_many_loops_at_once_give_the_closed_form_k_crit_and_phase_margin() -> None:
    """``L = K e^{-τs}/s``: -180° at ω = π/(2τ), so k_crit = π/(2τ); crossover ω = K,
    phase margin 90° - Kτ (in degrees)."""
    loops = [(_integrator(), [1.0], [1.0], tau) for tau in DELAYS_S]
    gains = [[1.0, 2.0], [0.5], [1.5, 3.0]]
    results = loop_analysis_many(loops, gains, omega_range_rad_s=(1e-2, 1e2))
    for tau, ks, rows in zip(DELAYS_S, gains, results, strict=True):
        for k, r in zip(ks, rows, strict=True):
            assert r.k_crit == pytest.approx(math.pi / (2 * tau), rel=1e-9)
            assert r.omega_crit_rad_s == pytest.approx(math.pi / (2 * tau), rel=1e-9)
            assert r.crossover_rad_s == pytest.approx(k, rel=1e-9)
            assert r.phase_margin_deg == pytest.approx(90.0 - math.degrees(k * tau), rel=1e-9)


def test_many_loops_at_once_equal_each_loop_alone() -> None:
    """Different state dimensions, a polynomial loop, loops sharing one aircraft and one
    pilot, and a lightly damped aircraft and pilot (grids of their own, so several grid
    groups) in one call, with and without a given range: each result equals
    ``loop_analysis`` of that loop alone (its own ``Response``) to the roots' tolerance
    (1e-12 of ω; the phase margin's slope near the lightly damped pair carries it to
    ~1e-10)."""
    second = tf2ss(np.array([-2.0, -1.0]), np.array([1.0, 1.4, 1.0, 0.0]))
    light = tf2ss(np.array([-4.0, -4.0]), np.array([1.0, 0.04, 4.0, 0.0]))  # ζ = 0.01
    loops = [
        (_integrator(), [1.0], [1.0], 0.2),
        (second, [1.0, 1.0], [0.2, 1.0], 0.25),
        (([-1.0], [1.0, 0.8, 0.0]), [1.0], [1.0], 0.3),
        (second, [1.0], [1.0], 0.25),
        (light, [1.0, 1.0], [0.2, 1.0], 0.3),
        (second, [1.0], [1.0, 0.06, 9.0], 0.2),  # a lightly damped pilot
        (light, [1.0], [1.0], 0.1),
    ]
    gains = [[1.0], [0.7, 1.3], [0.4], [0.2, 5.0], [0.05, 0.3], [2.0], [0.01, 0.2]]
    for omega_range in (None, (1e-3, 1e2)):
        results = loop_analysis_many(loops, gains, omega_range_rad_s=omega_range)
        for (yc, num, den, tau), ks, rows in zip(loops, gains, results, strict=True):
            for k, r in zip(ks, rows, strict=True):
                alone = loop_analysis(yc, num, den, k, tau, omega_range_rad_s=omega_range)
                for name, value in r.as_dict().items():
                    np.testing.assert_allclose(value, alone.as_dict()[name], rtol=1e-9,
                                               atol=1e-12, err_msg=name)  # fmt: skip
        assert all(math.isfinite(rows[0].k_crit) for rows in results)
        assert sum(math.isfinite(r.crossover_rad_s) for rows in results for r in rows) >= 8


def test_joint_phase_crossings_equal_each_response_alone() -> None:
    """``phase_crossings`` over a stack of mixed responses (state space of two sizes and
    a polynomial) equals each response's own search."""
    systems = [
        tf2ss(np.array([1.0]), np.array([1.0, 0.5, 1.0, 0.0])),
        tf2ss(np.array([1.0, 2.0]), np.array([1.0, 1.0, 4.0, 2.0, 0.0])),
        ([1.0], [1.0, 2.0, 1.0, 0.0]),
    ]
    joint = [Response(as_rational(s), 0.1) for s in systems]
    alone = [Response(as_rational(s), 0.1) for s in systems]
    found = phase_crossings(ResponseStack(joint), -180.0)
    for freqs, resp, primed in zip(found, alone, joint, strict=True):
        own = resp._search_phase(-180.0)
        assert own, "each response crosses -180 deg"
        np.testing.assert_allclose(freqs, own, rtol=1e-12)
        assert primed.phase_crossings(-180.0) == freqs


def _rate_loop(omega_n: float, zeta: float, lags: int) -> RateLoopResponse:
    """Actuator δ' = v (v the limited rate), ``q' = -2ζω q - ω² δ``, the pitch command
    r through ``lags`` first-order filters (20 rad/s) to c, the actuator asking for
    ``12 (c - δ)`` (rad/s); pilot ``Y_p = 1`` with a 0.2 s delay (Padé 4)."""
    n = 3 + lags
    a = np.zeros((n, n))
    a[0, 1] = 1.0  # θ' = q
    a[1, 1], a[1, 2] = -2 * zeta * omega_n, -(omega_n**2)
    b = np.zeros((n, 2))
    b[2, 0] = 1.0  # δ' = v
    b[3, 1] = 20.0  # the first filter takes r
    for j in range(lags):
        a[3 + j, 3 + j] = -20.0
        if j:
            a[3 + j, 2 + j] = 20.0
    rate_row = np.zeros(n)
    rate_row[2], rate_row[-1] = -12.0, 12.0
    num, den = pade(0.2, 4)
    return RateLoopResponse(a, b, 0, rate_row, [1.0], [1.0], num, den, 0.3)


def test_onsets_of_many_vehicles_at_once_equal_each_vehicle_alone() -> None:
    """``olop_vehicles`` over vehicles of two state dimensions equals ``olop_gains``
    one vehicle at a time, onsets found."""
    vehicles = [_rate_loop(2.0, 0.5, 1), _rate_loop(3.0, 0.3, 2), _rate_loop(1.5, 0.7, 1)]
    gains = [[0.5, 1.0], [0.8], [1.2, 2.0]]
    limits, amplitudes = [0.2, 0.3, 0.15], [0.1, 0.2, 0.1]
    joint = olop_vehicles(vehicles, gains, limits, amplitudes)
    for v, rows in enumerate(joint):
        alone = olop_gains(vehicles[v], gains[v], limits[v], amplitudes[v])
        for a, b in zip(rows, alone, strict=True):
            assert a.reason == b.reason
            for name, value in a.as_dict().items():
                np.testing.assert_allclose(value, b.as_dict()[name], rtol=1e-12, err_msg=name)
    assert any(math.isfinite(r.olop_frequency_rad_s) for rows in joint for r in rows)


def test_attitude_criteria_of_many_responses_equal_each_response_alone() -> None:
    """``attitude_criteria_many`` over state-space responses of two sizes, a polynomial
    one and one without a -180° crossing, under both response types and band edges:
    each bandwidth and phase rate equals ``bandwidth_of`` and ``phase_rate_of`` of that
    response alone (the reasons too)."""
    sp = ([-1.0, -2.0], [1.0, 1.4, 4.0, 0.0])  # -θ/p: nose-up per nose-up command
    lagged = np.polymul(sp[1], [0.05, 1.0])
    systems = [
        tf2ss(np.array(sp[0]) * -1.0, np.array(sp[1])),
        tf2ss(-np.array(sp[0]), lagged),
        ([2.0, 1.0], list(np.polymul(lagged, [0.1, 1.0]))),
        ([1.0], [1.0, 0.0]),  # an integrator: no -180 deg crossing
    ]
    settings = [("A", "rate", "IV", 0.0), ("C", "attitude", "I", 0.5),
                ("A", "rate", "IV", 0.3), ("B", "rate", "II", 0.0)]  # fmt: skip
    responses = [Response(as_rational(system)) for system in systems]
    found = attitude_criteria_many(ResponseStack(responses), settings)
    for system, setting, (bw, rate) in zip(systems, settings, found, strict=True):
        alone = Response(as_rational(system))
        want_bw, want_rate = bandwidth_of(alone, *setting), phase_rate_of(alone, setting[3])
        assert bw.reason == want_bw.reason
        for got, want in ((bw.as_dict(), want_bw.as_dict()), (rate.as_dict(), want_rate.as_dict())):
            for name, value in got.items():
                np.testing.assert_allclose(value, want[name], rtol=1e-12, err_msg=name)
    assert [math.isfinite(bw.omega_180_rad_s) for bw, _ in found] == [True, True, True, False]


def test_row_unwrap_equals_numpys_to_the_last_bit() -> None:
    """``unwrap_rows`` on phases with many and with no wraps, extra whole turns, a NaN and
    a step of exactly π: ``np.unwrap(..., axis=1)`` bit for bit."""
    rng = np.random.default_rng(7)
    for scale in (0.05, 0.5, 2.0):
        x = np.cumsum(rng.normal(scale=scale, size=(40, 500)), axis=1)
        turns = rng.choice([0.0, 2 * np.pi, -4 * np.pi], size=x.shape) * (
            rng.random(x.shape) < 0.02
        )
        p = np.angle(np.exp(1j * x)) + turns
        p[3, 50], p[4, 10], p[4, 11] = np.nan, np.pi, 0.0
        assert np.array_equal(unwrap_rows(p), np.unwrap(p, axis=1), equal_nan=True)
    smooth = np.linspace(0.0, -3.0, 500)[None, :]
    assert np.array_equal(unwrap_rows(smooth), smooth)


def test_polynomial_stack_equals_each_systems_own_values_to_the_last_bit() -> None:
    """Pilots of three orders and a badly scaled system at 600 frequencies spanning
    |s| < 1 and |s| > 1, in mixed order: each pair's value is its system's own."""
    systems = [as_rational(s) for s in (([6.0, 1.0], [0.00075, 0.02875, 0.5195, 3.17, 1.0]),
                                        ([5.0, 1.0], [1.0, 0.0]), ([1.0], [0.2, 1.0]),
                                        ([-1.0, 1e-3], [1e4, 3.0, 1e-2]))]  # fmt: skip
    member = np.random.default_rng(3).integers(0, len(systems), 600)
    s = 1j * np.logspace(-3, 3, 600)
    log_abs, angle = PolynomialStack(systems).log10_abs_angle(member, s)
    for k, system in enumerate(systems):
        own = system.log10_abs_angle(s[member == k])
        assert np.array_equal(log_abs[member == k], own[0])
        assert np.array_equal(angle[member == k], own[1])
