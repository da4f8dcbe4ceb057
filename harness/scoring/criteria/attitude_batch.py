"""The attitude criteria of many attitude responses at once: ``bandwidth.bandwidth_of``
and ``gibson.phase_rate_of`` of each response of a ``ResponseStack``, the gain
crossings of all refined together and the phases and gains the criteria read evaluated
for all in one call. The same searches and formulas as one response at a time
(``bandwidth_result``, ``phase_rate_result``); only the number of numpy calls changes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from harness.scoring.criteria._stacked import ResponseStack, gain_crossings
from harness.scoring.criteria.bandwidth import (
    BandwidthResult,
    bandwidth_result,
    check_band,
    phase_delay_of,
)
from harness.scoring.criteria.gibson import PhaseRateResult, phase_rate_points, phase_rate_result

Settings = tuple[str, str, str, float]  # category, response type, class, band_lo_rad_s


def attitude_criteria_many(
    stack: ResponseStack, settings: Sequence[Settings]
) -> list[tuple[BandwidthResult, PhaseRateResult]]:
    """``(bandwidth_of(r, *settings[v]), phase_rate_of(r, settings[v][3]))`` of every
    response ``r = stack.responses[v]``."""
    nan = float("nan")
    los = [check_band(*s) for s in settings]
    w180s = [[w for w in r.phase_crossings(-180.0) if w >= lo]
             for r, lo in zip(stack.responses, los, strict=True)]  # fmt: skip
    w135s = [[w for w in r.phase_crossings(-135.0) if w >= lo]
             for r, lo in zip(stack.responses, los, strict=True)]  # fmt: skip
    have = [v for v, found in enumerate(w180s) if found]
    members = np.array(have, dtype=int)
    w180 = np.array([w180s[v][0] for v in have], dtype=float)
    g180 = (20.0 * stack.log10_abs_angle(members, w180)[0]).tolist() if have else []
    gains = gain_crossings(stack, have, [g + 6.0 for g in g180]) if have else []
    phases = _phases(stack, members, [phase_rate_points(w) for w in w180.tolist()])
    found = {v: (g, c, p) for v, g, c, p in zip(have, g180, gains, phases, strict=True)}
    out = []
    for v, (resp, setting, lo) in enumerate(zip(stack.responses, settings, los, strict=True)):
        band = (float(resp.omega[0]), float(resp.omega[-1]))
        g, crossings, ph = found.get(v, (nan, [], []))
        w = w180s[v][0] if w180s[v] else nan
        tau_p = phase_delay_of(ph[1], w) if w180s[v] else nan
        bw = bandwidth_result(band, setting[0], setting[1], setting[2], lo,
                              (w180s[v], w135s[v], crossings), g, tau_p)  # fmt: skip
        out.append((bw, phase_rate_result(w, ph)))
    return out


def _phases(
    stack: ResponseStack, members: np.ndarray, points: list[list[float]]
) -> list[list[float]]:
    """``stack.responses[members[i]].phase_deg(w)`` at each ``w`` of ``points[i]`` (deg):
    those inside the response's grid all at once, any outside it one by one."""
    owner = np.repeat(members, [len(p) for p in points])
    w = np.array([x for p in points for x in p], dtype=float)
    lo = np.array([stack.responses[v].omega[0] for v in owner.tolist()], dtype=float)
    hi = np.array([stack.responses[v].omega[-1] for v in owner.tolist()], dtype=float)
    inside = (lo <= w) & (w <= hi)
    phase = np.empty(w.size)
    if inside.any():
        phase[inside] = stack.phase_deg_within(owner[inside], w[inside])
    for i in np.flatnonzero(~inside):
        phase[i] = stack.responses[owner[i]].phase_deg(float(w[i]))
    flat, out, at = phase.tolist(), [], 0
    for p in points:
        out.append(flat[at : at + len(p)])
        at += len(p)
    return out
