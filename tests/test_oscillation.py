"""Run-length-independent oscillation measures: flag times, envelope growth, limit cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.scoring.oscillation import (
    OscillationSummary,
    envelope_growth,
    envelope_growth_batch,
    flag_times,
    summaries_as_arrays,
)

DT_S = 1.0 / 120.0
KEYS = {
    "q_growth_rate_1_s",
    "growth_window_start_s",
    "growth_window_end_s",
    "q_osc_freq_rad_s",
    "limit_cycle_q_amp_deg_s",
    "limit_cycle_freq_rad_s",
    "last_q_amp_deg_s",
    "n_half_cycles",
    "settled",
    "valid_s",
}


def damped(sigma: float, w: float, pp_deg_s: float = 20.0, t_end_s: float = 60.0) -> np.ndarray:
    """q = (pp/2) exp(sigma t) sin(w t), rad/s, sampled at 120 Hz from t = 0."""
    t = np.arange(round(t_end_s / DT_S)) * DT_S
    return 0.5 * math.radians(pp_deg_s) * np.exp(sigma * t) * np.sin(w * t)


# flag_times


def test_flag_times_exact() -> None:
    flags = np.array([0, 0, 0, 1, 1, 0, 1, 1, 1, 0], dtype=bool)
    out = flag_times(flags, 0.25)
    assert out == {"time_to_pio_s": 0.75, "pio_time_s": 1.25}


def test_flag_times_none_on() -> None:
    out = flag_times(np.zeros(50, dtype=bool), DT_S)
    assert math.isnan(out["time_to_pio_s"])
    assert out["pio_time_s"] == 0.0


def test_flag_times_batch_and_n_valid() -> None:
    flags = np.zeros((8, 3), dtype=bool)
    flags[2:4, 0] = True
    flags[7, 1] = True  # beyond n_valid for member 1
    flags[0, 2] = True
    out = flag_times(flags, 0.5, n_valid=np.array([8, 7, 8]))
    np.testing.assert_array_equal(out["time_to_pio_s"], [1.0, np.nan, 0.0])
    np.testing.assert_array_equal(out["pio_time_s"], [1.0, 0.0, 0.5])


# envelope_growth: known signals


@pytest.mark.parametrize("w", [1.5, 2.0, 3.0])
def test_decaying(w: float) -> None:
    r = envelope_growth(damped(-0.1, w), DT_S)
    assert r.q_growth_rate_1_s == pytest.approx(-0.1, rel=0.05)
    assert r.q_osc_freq_rad_s == pytest.approx(w, rel=0.02)
    assert math.isnan(r.limit_cycle_q_amp_deg_s)
    assert math.isnan(r.limit_cycle_freq_rad_s)
    assert not r.settled


@pytest.mark.parametrize("w", [1.5, 2.0, 3.0])
def test_growing(w: float) -> None:
    r = envelope_growth(damped(0.05, w, t_end_s=40.0), DT_S)
    assert r.q_growth_rate_1_s == pytest.approx(0.05, rel=0.05)
    assert r.q_osc_freq_rad_s == pytest.approx(w, rel=0.02)
    assert math.isnan(r.limit_cycle_q_amp_deg_s)
    assert not r.settled


@pytest.mark.parametrize("w", [1.5, 2.0, 3.0])
def test_limit_cycle(w: float) -> None:
    r = envelope_growth(damped(0.0, w), DT_S)
    assert abs(r.q_growth_rate_1_s) < 0.005
    assert r.settled
    assert r.limit_cycle_q_amp_deg_s == pytest.approx(20.0, rel=0.02)
    assert r.limit_cycle_freq_rad_s == pytest.approx(w, rel=0.02)
    assert r.q_osc_freq_rad_s == pytest.approx(w, rel=0.02)
    assert r.last_q_amp_deg_s == pytest.approx(20.0, rel=0.02)


def test_slow_decay_at_high_frequency_is_not_a_limit_cycle() -> None:
    """3 % per cycle at 10 rad/s: settle_s (5 s) sees 22 % and refuses."""
    r = envelope_growth(damped(-0.05, 10.0, t_end_s=30.0), DT_S)
    assert r.q_growth_rate_1_s == pytest.approx(-0.05, rel=0.05)
    assert not r.settled


def test_as_dict_keys() -> None:
    d = envelope_growth(damped(0.0, 2.0), DT_S).as_dict()
    assert set(d) == KEYS
    assert d["settled"] is True


# robustness


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("sigma", [-0.1, 0.05, 0.0])
def test_noise(sigma: float, seed: int) -> None:
    """Gaussian noise of 2 % of the initial amplitude (10 deg/s)."""
    rng = np.random.default_rng(seed)
    q = damped(sigma, 2.0, t_end_s=40.0)
    q = q + 0.02 * math.radians(10.0) * rng.standard_normal(q.size)
    r = envelope_growth(q, DT_S)
    if sigma == 0.0:
        assert abs(r.q_growth_rate_1_s) < 0.005
        assert r.limit_cycle_q_amp_deg_s == pytest.approx(20.0, rel=0.10)
    else:
        assert r.q_growth_rate_1_s == pytest.approx(sigma, rel=0.10)
        assert not r.settled
    assert r.q_osc_freq_rad_s == pytest.approx(2.0, rel=0.10)


def test_nan_tail_uses_finite_prefix() -> None:
    q = damped(0.0, 2.0)
    q[3600:] = np.nan  # diverged at 30 s
    r = envelope_growth(q, DT_S)
    assert r.valid_s == pytest.approx(30.0)
    assert r.settled
    assert r.limit_cycle_q_amp_deg_s == pytest.approx(20.0, rel=0.02)
    g = damped(0.05, 2.0, t_end_s=40.0)
    g[2400:] = np.inf
    assert envelope_growth(g, DT_S).q_growth_rate_1_s == pytest.approx(0.05, rel=0.05)


@pytest.mark.parametrize(
    "q",
    [
        np.zeros(7200),
        np.full(7200, 0.1),
        np.linspace(-0.2, 0.3, 7200),  # monotonic
        0.2 * (1.0 - np.exp(-np.arange(7200) * DT_S)),  # a settling step response
        1e-3 * np.random.default_rng(3).standard_normal(7200),  # noise only
    ],
    ids=["zero", "constant", "ramp", "first-order", "noise"],
)
def test_no_oscillation(q: np.ndarray) -> None:
    r = envelope_growth(q, DT_S)
    assert math.isnan(r.q_growth_rate_1_s)
    assert math.isnan(r.q_osc_freq_rad_s)
    assert math.isnan(r.limit_cycle_q_amp_deg_s)
    assert r.n_half_cycles == 0


@pytest.mark.parametrize("n", [0, 1, 4, 5, 30, 200])
def test_short_signals(n: int) -> None:
    r = envelope_growth(damped(0.0, 2.0)[:n], DT_S)
    assert math.isnan(r.q_growth_rate_1_s)
    assert r.valid_s == pytest.approx(n * DT_S)


def test_too_few_peaks_gives_no_frequency() -> None:
    """One and a half periods, after the skip: 2 peaks, no frequency, no fit."""
    t = np.arange(round(5.0 / DT_S)) * DT_S
    q = np.where(t >= 2.0, np.sin(2.0 * (t - 2.0)), 0.0) * (t < 2.0 + 1.1 * math.pi)
    r = envelope_growth(0.1 * q, DT_S)
    assert math.isnan(r.q_osc_freq_rad_s)
    assert math.isnan(r.q_growth_rate_1_s)


def stepped_task(sigma: float = -0.1, w: float = 2.0) -> tuple[np.ndarray, list[float]]:
    """Attitude holds every 10 s: each step adds a pitch-rate pulse and re-excites a
    damped oscillation of rate ``sigma`` (the earlier ones keep ringing underneath)."""
    t = np.arange(7200) * DT_S
    steps = [2.0, 12.0, 22.0, 32.0, 42.0, 52.0]
    q = np.zeros_like(t)
    for i, ts in enumerate(steps):
        tau = np.clip(t - ts, 0.0, None)
        on = t >= ts
        sign = 1.0 if i % 2 == 0 else -1.0
        pulse = math.radians(8.0) * (tau / 0.3) * np.exp(1.0 - tau / 0.3)  # peaks 8 deg/s
        ring = math.radians(6.0) * np.exp(sigma * tau) * np.sin(w * tau)
        q += sign * on * (pulse + ring)
    return q, steps


def test_steps_with_breaks() -> None:
    q, steps = stepped_task()
    r = envelope_growth(q, DT_S, breaks_s=steps)
    assert r.q_growth_rate_1_s == pytest.approx(-0.1, rel=0.05)
    assert r.q_osc_freq_rad_s == pytest.approx(2.0, rel=0.02)
    assert not r.settled


def test_steps_without_breaks_are_biased_towards_zero() -> None:
    """Documents why ``breaks_s`` exists: one intercept for the whole run sees the
    re-excited envelope as nearly flat."""
    q, _ = stepped_task()
    r = envelope_growth(q, DT_S)
    assert r.q_growth_rate_1_s > -0.05


# batch and speed


def test_batch_matches_single() -> None:
    q = np.stack(
        [damped(-0.1, 2.0), damped(0.05, 3.0, t_end_s=60.0), damped(0.0, 1.5), np.zeros(7200)],
        axis=1,
    )
    q[5000:, 1] = np.nan  # a diverged member
    n_valid = np.array([7200, 7200, 6000, 7200])
    out = envelope_growth_batch(q, DT_S, n_valid=n_valid, skip_s=1.0)
    assert len(out) == 4 and all(isinstance(r, OscillationSummary) for r in out)
    for j, r in enumerate(out):
        single = envelope_growth(q[: n_valid[j], j], DT_S, skip_s=1.0)
        assert r.as_dict() == pytest.approx(single.as_dict(), nan_ok=True)
    arrays = summaries_as_arrays(out)
    assert set(arrays) == KEYS
    assert arrays["q_growth_rate_1_s"][0] == pytest.approx(-0.1, rel=0.05)
    assert arrays["valid_s"][2] == pytest.approx(50.0)


def test_batch_refuses_unknown_option() -> None:
    with pytest.raises(TypeError, match="no_such"):
        envelope_growth_batch(np.zeros((100, 2)), DT_S, no_such=1.0)


@pytest.mark.parametrize("width", [3, 5, 7, 9, 21, 41, 101, 201, 401])
def test_savgol_weights_are_scipys_to_the_bit(width):
    from scipy.signal import savgol_coeffs

    from harness.scoring.oscillation import savgol_weights

    ours, scipys = savgol_weights(width), savgol_coeffs(width, 2)
    assert ours.dtype == scipys.dtype and ours.shape == scipys.shape
    assert np.array_equal(ours, scipys)  # every bit, not approximately
