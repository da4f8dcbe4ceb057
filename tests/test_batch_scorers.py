"""The batch paths of the scorers (every member of a batch at once) give exactly the
numbers of their one-run definitions: actuation, envelope growth, ROVER summaries and
flag times, also for members that stopped early, hold no samples or carry NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.scoring.actuation import ActuatorLimits, actuation_batch, actuation_columns
from harness.scoring.oscillation import envelope_growth, envelope_growth_batch, flag_times
from harness.scoring.rover import PIO, RoverStream, RoverThresholds, summarize, summarize_batch

DT_S = 1.0 / 120.0


def _nan(value: object) -> bool:
    return isinstance(value, float) and math.isnan(value)


def _same(a: dict, b: dict) -> bool:
    """Equal dicts, NaN equal to NaN (no tolerance)."""
    return list(a) == list(b) and all(a[k] == b[k] or (_nan(a[k]) and _nan(b[k])) for k in a)


def test_actuation_batch_equals_each_run_alone() -> None:
    rng = np.random.default_rng(3)
    m, n = 600, 6
    t = np.arange(m) * DT_S
    cmd = 0.5 * np.sin(np.outer(t, [6.0, 2.0, 5.0, 3.0, 7.0, 4.0])) + rng.uniform(-0.1, 0.1, n)
    limits = [ActuatorLimits(-0.3, 0.25, 0.9), None, ActuatorLimits(-0.2, 0.2, 2.0),
              ActuatorLimits(-0.3, 0.3, 0.5), ActuatorLimits(-0.1, 0.1, 1.0),
              ActuatorLimits(-0.3, 0.3, 0.7)]  # fmt: skip
    pos = np.empty_like(cmd)
    for j, lim in enumerate(limits):  # a rate- and position-limited surface
        lim = lim or ActuatorLimits(-1.0, 1.0, 10.0)
        p = 0.0
        for k in range(m):
            step = np.clip(cmd[k, j] - p, -lim.rate_rad_s * DT_S, lim.rate_rad_s * DT_S)
            p = pos[k, j] = np.clip(p + step, lim.lo_rad, lim.hi_rad)
    pos[400, 5] = np.nan  # a diverged member's last valid sample
    data = np.stack([cmd, pos], axis=1)
    n_valid = np.array([m, m, 300, 1, 0, 401])
    rows = actuation_batch(data, (0, 1), n_valid, limits, DT_S)
    assert rows[0]["elevator_saturated_pct"] > 0.0 and rows[0]["elevator_rate_limited_pct"] > 0.0
    for j, (row, lim) in enumerate(zip(rows, limits, strict=True)):
        k = n_valid[j]
        alone = (actuation_columns(cmd[:k, j], pos[:k, j], lim, DT_S) if lim is not None
                 else dict.fromkeys(row, math.nan))  # fmt: skip
        assert _same(row, alone), j


def _signals(m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Pilot command and pitch rate of ``n`` members that oscillate, grow or decay."""
    rng = np.random.default_rng(7)
    t = np.arange(m)[:, None] * DT_S
    w = rng.uniform(1.5, 6.0, n)
    sigma = rng.uniform(-0.15, 0.15, n)
    q = 0.2 * np.exp(sigma * t) * np.sin(w * t) + 1e-4 * rng.standard_normal((m, n))
    cmd = np.clip(0.9 * np.sin(w * t + 3.5), -0.8, 0.8)  # q lags it by 200 deg
    return cmd, np.clip(q, -0.6, 0.6)


def test_envelope_growth_batch_with_each_members_breaks_equals_each_alone() -> None:
    m, n = 4800, 7
    _, q = _signals(m, n)
    q[3000:, 2] = np.nan  # a member that diverged
    n_valid = np.array([m, m, m, 2000, 3, m, m])
    breaks = [None, (10.0, 25.0), (5.0,), None, None, (30.0, 12.0), ()]
    out = envelope_growth_batch(q, DT_S, n_valid, member_breaks_s=breaks, skip_s=1.5)
    assert any(math.isfinite(r.q_growth_rate_1_s) for r in out)
    for j, r in enumerate(out):
        alone = envelope_growth(q[: n_valid[j], j], DT_S, breaks_s=breaks[j], skip_s=1.5)
        assert _same(r.as_dict(), alone.as_dict()), j
    with pytest.raises(ValueError, match="member_breaks_s"):
        envelope_growth_batch(q, DT_S, member_breaks_s=breaks[:2])


def test_rover_summaries_and_flag_times_of_a_batch_equal_each_member_alone() -> None:
    m, n = 3600, 5
    cmd, q = _signals(m, n)
    t = np.arange(m) * DT_S
    flags = RoverStream(RoverThresholds(q_amp_deg_s=4.0, cmd_amp=0.8), n).update(t, cmd, q)
    n_valid = np.array([m, 1800, 1, 0, m])
    scores = summarize_batch(t, flags, n_valid)
    times = flag_times(flags[:, PIO, :], DT_S, n_valid)
    assert any(s.intervals for s in scores)
    for j, score in enumerate(scores):
        k = n_valid[j]
        if k >= 2:
            alone = summarize(t[:k], flags[:k, :, j])
            assert score.to_dict() == alone.to_dict(), j
        one = flag_times(flags[:k, PIO, j], DT_S)
        assert _same({key: float(v[j]) for key, v in times.items()}, one), j  # type: ignore[index]
