"""Pilot–vehicle loop analysis: margins, crossover and the critical pilot gain.

Loop convention. The controlled element ``Y_c = theta / p`` is given as the vehicle sees
the pilot's output p. The pilot law is ``p = pilot_sense * K * Y_p(s) e^{-τs} (θ_c - θ)``;
in this harness ``pilot_sense = -1`` (elevator sense: positive p is nose-down, so
``Y_c`` has a negative DC gain and the pilot's sign flips it). Then

    θ = L (θ_c - θ),   L(s) = pilot_sense · K · Y_p(s) · Y_c(s) · e^{-τs},

a standard negative-feedback loop ``θ/θ_c = L / (1 + L)``.

* ``phase_margin_deg``: ``180° + ∠L`` at a gain crossover ``|L| = 1`` (the smallest over
  crossovers, wrapped to (-180°, 180°]); ``crossover_rad_s`` is that crossover;
* ``k_crit``: the pilot gain at which the loop is neutrally stable. With the exact delay
  (no Padé) the phase of ``L1 = pilot_sense · Y_p Y_c e^{-jωτ}`` falls without bound, so it
  crosses -180° - n·360° infinitely often; at each crossing ``ω_n`` the gain
  ``1 / |L1(jω_n)|`` puts the Nyquist curve through -1; ``k_crit`` is the smallest over the
  crossings in the frequency range. ``gain_margin_db = 20 log10(k_crit / K)``.

Assumption (checked): the loop is stable at small gain, i.e. ``Y_p Y_c`` has no poles in
the open right half plane and the poles at the origin are approached from the stable
side (low-frequency phase of L1 in [-180°, 0°] for type ≤ 2). Then by the Nyquist
criterion the loop is stable for ``0 < K < k_crit`` and first loses stability at
``k_crit`` (at frequency ``omega_crit_rad_s``). Otherwise ``small_gain_stable = 0`` and
``k_crit`` is NaN: for an unstable open loop, count encirclements instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from harness.core.memo import Memo, arrays_key
from harness.core.statespace import StateSpace, series, tf2ss
from harness.scoring.criteria._response import Response
from harness.scoring.criteria._system import (
    FlatResult,
    Rational,
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)


@dataclass(frozen=True)
class LoopResult(FlatResult):
    """Pilot–vehicle loop margins (NaN where undefined).

    Attributes
    ----------
    gain : float
        Pilot gain K analysed.
    crossover_rad_s : float
        Gain crossover with the smallest phase margin (rad/s).
    phase_margin_deg : float
    phase_crossover_rad_s : float
        First -180° crossing of L (rad/s).
    gain_margin_db : float
        ``20 log10(k_crit / K)`` (dB).
    k_crit : float
        Neutral-stability pilot gain.
    omega_crit_rad_s : float
        Frequency of the neutral oscillation at ``k_crit`` (rad/s).
    small_gain_stable : float
        1.0 when the small-gain stability assumption holds.
    """

    gain: float
    crossover_rad_s: float
    phase_margin_deg: float
    phase_crossover_rad_s: float
    gain_margin_db: float
    k_crit: float
    omega_crit_rad_s: float
    small_gain_stable: float


# one entry per pilot law: its values on each grid computed once, its realization
_PILOTS: Memo[tuple[Rational, StateSpace]] = Memo(64)


def open_loop(
    controlled_element: SystemLike,
    pilot_num: Sequence[float],
    pilot_den: Sequence[float],
    pilot_sense: float = -1.0,
) -> Rational:
    """Rational part of the unit-gain loop ``pilot_sense · Y_p · Y_c`` (delay excluded);
    a state-space ``Y_c`` gives a state-space loop whose values are the product of the
    pilot's and ``Y_c``'s (``Rational.factors``: a ``Y_c`` given as one ``Rational`` to
    several pilots is evaluated on their grid once)."""
    yc = as_rational(controlled_element, "controlled_element")
    if pilot_sense not in (-1.0, 1.0):
        raise ValueError(f"pilot_sense must be +1 or -1, got {pilot_sense!r}")
    num, den = np.asarray(pilot_num, float), np.asarray(pilot_den, float)
    pilot, pilot_ss = _PILOTS.get(arrays_key(num, den, np.array(pilot_sense)),
                                          lambda: _signed_pilot(num, den, pilot_sense))  # fmt: skip
    product = (np.convolve(pilot.num, yc.num), np.convolve(pilot.den, yc.den))
    loop = as_rational(product, "pilot * controlled_element")
    if yc.ss is None:
        return loop
    both = series(pilot_ss, StateSpace(*yc.ss))
    return replace(loop, ss=(both.A, both.B, both.C, both.D), factors=(pilot, yc))


def _signed_pilot(
    num: np.ndarray, den: np.ndarray, pilot_sense: float
) -> tuple[Rational, StateSpace]:
    """``pilot_sense · Y_p`` validated (values from its polynomials) and realized."""
    yp = as_rational((num, den), "pilot")
    ss = tf2ss(yp.num, yp.den)
    signed = StateSpace(ss.A, pilot_sense * ss.B, ss.C, pilot_sense * ss.D)
    return as_rational((pilot_sense * yp.num, yp.den), "pilot"), signed


def _small_gain_stable(
    poles: np.ndarray, origin_order: int, low_frequency_gain: float, low_phase_deg: float
) -> bool:
    """Stable for small K > 0: no open-loop RHP poles, and the roots that start at the
    origin (integrators) leave it into the left half plane."""
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    at_origin = np.abs(poles) <= 1e-8 * scale
    if np.any(poles[~at_origin].real > 1e-9 * scale):
        return False
    return _origin_stable(origin_order, low_frequency_gain, low_phase_deg)


def small_gain_stable_many(
    structures: Sequence[tuple[np.ndarray, int, float]], low_phases_deg: Sequence[float]
) -> list[bool]:
    """``_small_gain_stable`` of many loops (``(poles, origin order, low-frequency
    gain)`` and low-frequency phase each): the poles' tests of all at once, on their
    poles zero-padded to one length (a zero pole is at the origin, so the tests skip it
    and it leaves the scale ``max(1, max |p|)`` unchanged)."""
    width = max((len(poles) for poles, _, _ in structures), default=0)
    padded = np.zeros((len(structures), width), dtype=complex)
    for v, (poles, _, _) in enumerate(structures):
        padded[v, : len(poles)] = poles
    if not np.all(np.isfinite(padded)):  # not met by eigenvalues of finite matrices
        return [
            _small_gain_stable(*st, low) for st, low in zip(structures, low_phases_deg, strict=True)
        ]
    mag = np.abs(padded)
    scale = np.maximum(1.0, mag.max(axis=1, initial=0.0))
    at_origin = mag <= 1e-8 * scale[:, None]
    rhp = np.any((padded.real > 1e-9 * scale[:, None]) & ~at_origin, axis=1).tolist()
    return [
        not right and _origin_stable(order, gain, low)
        for right, (_, order, gain), low in zip(rhp, structures, low_phases_deg, strict=True)
    ]


def _origin_stable(n: int, low_frequency_gain: float, low_phase_deg: float) -> bool:
    """``_small_gain_stable``'s test of the roots that start at the origin."""
    if n <= 0:
        return True
    if n == 1:
        return low_frequency_gain > 0
    # type 2: the pair leaves the origin along the imaginary axis; the next term decides,
    # i.e. whether the low-frequency phase lies just above -180 deg
    return n == 2 and low_frequency_gain > 0 and low_phase_deg > -180.0


def loop_analysis(
    controlled_element: SystemLike,
    pilot_num: Sequence[float],
    pilot_den: Sequence[float],
    gain: float,
    delay_s: float,
    pilot_sense: float = -1.0,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> LoopResult:
    """Margins and critical gain of the pilot–vehicle loop.

    Parameters
    ----------
    controlled_element : TransferFunction, StateSpace or (num, den)
        ``θ/p`` of the augmented aircraft (pilot out of the loop), proper.
    pilot_num, pilot_den : sequence of float
        Pilot model's rational part ``Y_p`` (without gain and delay), highest power first.
    gain : float
        Pilot gain K (> 0).
    delay_s : float
        Pilot time delay τ (s), exact.
    pilot_sense : {-1, +1}
        Sign in ``p = pilot_sense K Y_p e^{-τs} (θ_c - θ)``; -1 in this harness.
    omega_range_rad_s : (float, float), optional
        Frequencies searched for crossings (rad/s); default from the loop's poles, zeros
        and delay (``_response.system_range``).

    Returns
    -------
    LoopResult
    """
    return loop_analysis_gains(
        controlled_element, pilot_num, pilot_den, [gain], delay_s, pilot_sense, omega_range_rad_s
    )[0]


def loop_analysis_gains(
    controlled_element: SystemLike,
    pilot_num: Sequence[float],
    pilot_den: Sequence[float],
    gains: Sequence[float],
    delay_s: float,
    pilot_sense: float = -1.0,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> list[LoopResult]:
    """``loop_analysis`` at several pilot gains of one loop: the frequency response, its
    phase crossings and ``k_crit`` are computed once; only the gain crossovers (and the
    margins they set) depend on K. Parameters as ``loop_analysis``, ``gains`` each > 0.

    The definition, one loop at a time, on its own ``Response``;
    ``loop_batch.loop_analysis_many`` computes the same for many loops at once (to the
    roots' tolerance) and is what the criteria columns use, for one run as for a batch.
    """
    ks = [check_positive(g, "gain") for g in gains]
    l1 = open_loop(controlled_element, pilot_num, pilot_den, pilot_sense)
    resp = Response(l1, check_delay(delay_s), omega_range_rad_s)
    cross, targets = resp.phase_crossings_every(-180.0, 360.0, with_targets=True)
    k_at = [float(x) for x in 1.0 / np.abs(resp.value(np.asarray(cross, float)))]
    low_phase_deg = float(np.rad2deg(resp.phase_rad[0]))
    structure = (l1.poles(), l1.origin_order(), l1.low_frequency_gain())
    critical = critical_gain(structure, low_phase_deg, cross, targets, k_at)
    out = []
    for k in ks:
        w_gcs = resp.gain_crossings(-20.0 * np.log10(k))
        pms = wrap_phase_margin(resp.phase_deg_within(np.asarray(w_gcs, float)))
        out.append(loop_result(k, w_gcs, [float(x) for x in pms], critical))
    return out


def critical_gain(
    structure: tuple[np.ndarray, int, float],
    low_phase_deg: float,
    cross: Sequence[float],
    targets: Sequence[float],
    k_at: Sequence[float],
    stable: bool | None = None,
) -> tuple[float, float, float, bool]:
    """``(first -180° crossing, k_crit, ω_crit, small-gain stable)`` of a loop from its
    phase crossings ``cross`` at ``targets`` = -180° - n 360° (rad/s) and the gains
    ``k_at`` = 1/|L1| there. ``structure``: L1's poles, origin order and low-frequency
    gain; ``low_phase_deg``: its phase at the grid's first frequency; ``stable``: its
    ``_small_gain_stable`` if the caller has it."""
    nan = float("nan")
    poles, order, low_gain = structure
    # the first -180 deg crossing (not -540 ...) is among them: not searched again
    first = [w for w, t in zip(cross, targets, strict=True) if t == -180.0]
    if stable is None:
        stable = _small_gain_stable(poles, order, low_gain, low_phase_deg)
    cross, k_at = list(cross), list(k_at)
    if order == 0 and low_gain < 0:
        # the Nyquist curve starts on the negative real axis: neutral at ω = 0
        cross.insert(0, 0.0)
        k_at.insert(0, 1.0 / abs(low_gain))
    k_crit, w_crit = nan, nan
    if cross and stable:
        i = first_argmin(k_at)
        k_crit, w_crit = float(k_at[i]), float(cross[i])
    return (first[0] if first else nan), k_crit, w_crit, stable


def first_argmin(values: Sequence[float]) -> int:
    """``np.argmin`` of a non-empty sequence of floats (the first NaN if any, else the
    first smallest), without making an array of it."""
    values = [float(v) for v in values]
    for i, v in enumerate(values):
        if v != v:
            return i
    return min(range(len(values)), key=values.__getitem__)


def wrap_phase_margin(phase_deg: np.ndarray) -> np.ndarray:
    """Phase margin (deg, wrapped to [-180, 180)) from the loop's phase at crossovers."""
    return (np.asarray(phase_deg, float) + 180.0 + 180.0) % 360.0 - 180.0


def loop_result(
    k: float,
    w_gcs: Sequence[float],
    pms: Sequence[float],
    critical: tuple[float, float, float, bool],
) -> LoopResult:
    """The ``LoopResult`` at gain ``k`` from its gain crossovers ``w_gcs`` (rad/s), their
    phase margins ``pms`` (deg) and the loop's ``critical_gain``."""
    w_pc, k_crit, w_crit, stable = critical
    w_gc, pm = float("nan"), float("nan")
    if len(w_gcs):
        j = first_argmin(pms)
        w_gc, pm = float(w_gcs[j]), float(pms[j])
    gm = float("nan")
    if math.isfinite(k_crit):
        ratio = k_crit / k  # math.log10 is libm's, as np.log10's float64 loop (same bits)
        gm = 20 * math.log10(ratio) if ratio > 0 else float(20 * np.log10(ratio))
    return LoopResult(
        gain=k,
        crossover_rad_s=w_gc,
        phase_margin_deg=pm,
        phase_crossover_rad_s=w_pc,
        gain_margin_db=gm,
        k_crit=k_crit,
        omega_crit_rad_s=w_crit,
        small_gain_stable=float(stable),
    )
