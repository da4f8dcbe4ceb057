"""The criteria columns of a run from its pilot–vehicle loop (``vehicle_loop.py``): per
batch, each loop's results once and each aircraft's once (its attitude criteria, ``θ/p``
and the rate loop's gain-free parts, kept across batches by value)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from harness.core.memo import Memo
from harness.scoring.criteria._resolvent import DENSE_BELOW, dense_values
from harness.scoring.criteria._response import refine
from harness.scoring.criteria._system import Rational
from harness.scoring.criteria.aircraft_columns import (
    attitude_columns,
    attitude_key,
    batch_attitude_columns,
    controlled_element,
    controlled_elements,
)
from harness.scoring.criteria.describing import saturation_df
from harness.scoring.criteria.loop import LoopResult, loop_analysis
from harness.scoring.criteria.loop_batch import loop_analysis_many
from harness.scoring.criteria.olop import OlopResult
from harness.scoring.criteria.rate_loop import olop_gains, olop_vehicles
from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop, VehicleLoop

if TYPE_CHECKING:  # python-control (it loads matplotlib): only for the rate-limiter loops
    import control

# Loops here roll off well before 100 rad/s, so no crossing above it can set k_crit.
OMEGA_RANGE_RAD_S = (1e-3, 1e2)
# An aircraft's attitude columns, kept by value (``core/memo.py``): the runner puts an
# aircraft's runs next to each other, but where a batch is cut they span two.
_ATTITUDE: Memo[dict[str, float | str]] = Memo(4096)


def loop_analysis_of(loop: PilotVehicleLoop) -> LoopResult:
    """Margins, crossover and ``k_crit`` of the loop with the pilot's exact delay."""
    return loop_analyses(loop.vehicle, [loop.gain])[0]


def loop_analyses(vehicle: VehicleLoop, gains: Sequence[float]) -> list[LoopResult]:
    """``loop_analysis_of`` at several gains of one vehicle loop (its response once), by
    the batch path (``loop_analysis_many``) of one loop: a run alone gets what its batch
    gets, to the last bit."""
    loop = (controlled_element(vehicle), vehicle.pilot_num, vehicle.pilot_den, vehicle.delay_s)
    return loop_analysis_many([loop], [gains], omega_range_rad_s=OMEGA_RANGE_RAD_S)[0]


def loop_columns(
    loop: PilotVehicleLoop, attitude: dict[str, float | str] | None = None
) -> dict[str, float | str]:
    """The criteria result columns of one run (NaN where undefined).

    ``attitude``: the run's ``attitude_columns`` if the caller has them already (runs of
    one aircraft share them), else they are computed here.
    """
    att = attitude if attitude is not None else attitude_columns(loop.vehicle)
    return vehicle_columns(loop.vehicle, [loop.gain], att)[0]


def distinct_gains(gains: Sequence[float]) -> list[float]:
    """The pilot gains of ``gains``, each once, in their first order."""
    return list(dict.fromkeys(float(g) for g in gains))


def vehicle_columns(
    vehicle: VehicleLoop,
    gains: Sequence[float],
    attitude: dict[str, float | str],
    onsets: Sequence[OlopResult] | None = None,
    analyses: Sequence[LoopResult] | None = None,
    cycles: Sequence[dict[str, float]] | None = None,
) -> list[dict[str, float | str]]:
    """The criteria columns of one vehicle loop at each pilot gain: its response, phase
    crossings and ``k_crit`` once, the rate loop's responses once (``rate_loop.py``), the
    gain-dependent columns per gain. ``onsets``, ``analyses``, ``cycles``: the OLOP, the
    loop analysis and the pilot clip's cycle at each of ``distinct_gains(gains)`` where
    the caller has them (``batch_onsets``, ``batch_analyses``, ``clip_cycles``)."""
    distinct = distinct_gains(gains)
    if analyses is None:
        analyses = loop_analyses(vehicle, distinct)
    if cycles is None:
        cycles = clip_cycles([(vehicle, k, pv) for k, pv in zip(distinct, analyses, strict=True)])
    if onsets is None:
        onsets = olop_gains(vehicle.rate_response, distinct, vehicle.rate_limit_rad_s,
                            vehicle.command_amplitude_rad)  # fmt: skip
    by_gain = {}
    shared = _floats(attitude)  # the aircraft's columns, converted once for every gain
    for k, pv, onset, cycle in zip(distinct, analyses, onsets, cycles, strict=True):
        # one dict in ``_floats``' terms (every value but a string a float), keys in order
        by_gain[k] = {
            "k_crit": float(pv.k_crit),
            "omega_crit_rad_s": float(pv.omega_crit_rad_s),
            "gain_margin_db": float(pv.gain_margin_db),
            "phase_margin_deg": float(pv.phase_margin_deg),
            "crossover_rad_s": float(pv.crossover_rad_s),
            **shared,
            **_floats(cycle),
            "olop_frequency_rad_s": float(onset.olop_frequency_rad_s),
            "olop_phase_deg": float(onset.olop_phase_deg),
            "olop_gain_db": float(onset.olop_gain_db),
            "olop_predicts_pio": float(onset.olop_predicts_pio),
            "olop_reason": onset.reason,
        }
    return [dict(by_gain[float(g)]) for g in gains]


def _floats(columns: dict) -> dict[str, float | str]:
    """``columns`` with every value but a string as a Python float (bools 0/1)."""
    return {name: v if isinstance(v, str) else float(v) for name, v in columns.items()}


def loop_columns_batch(
    loops: Sequence[PilotVehicleLoop], columns: Sequence[str]
) -> list[dict[str, float | str]]:
    """``loop_columns`` of many runs, each loop-dependent result once per distinct loop.

    Runs sharing a ``vehicle`` share its results (``vehicle_columns``); runs of one
    aircraft (``attitude_key``, by value) share the attitude criteria. A loop with no
    answer (e.g. no pitch control, so no attitude response) gets NaN in every one of
    ``columns``.
    """
    groups: dict[int, list[int]] = {}
    for i, loop in enumerate(loops):
        groups.setdefault(id(loop.vehicle), []).append(i)
    out: list[dict[str, float | str]] = [{} for _ in loops]
    vehicles = [loops[m[0]].vehicle for m in groups.values()]
    gains_of = [[loops[i].gain for i in m] for m in groups.values()]
    onsets, analyses = batch_onsets(vehicles, gains_of), batch_analyses(vehicles, gains_of)
    cycles = batch_clip_cycles(vehicles, gains_of, analyses)
    keys = [attitude_key(v) for v in vehicles]
    todo = [(v, k) for v, k in zip(vehicles, keys, strict=True) if _ATTITUDE.find(k) is None]
    found = batch_attitude_columns([v for v, _ in todo], [k for _, k in todo])
    for members, onset, analysis, cycle, key in zip(groups.values(), onsets, analyses, cycles,
                                                    keys, strict=True):  # fmt: skip
        vehicle = loops[members[0]].vehicle
        try:
            attitude = _ATTITUDE.find(key)
            if attitude is None:
                attitude = _ATTITUDE.put(key, found.get(key) or attitude_columns(vehicle))
            gains = [loops[i].gain for i in members]
            rows = vehicle_columns(vehicle, gains, attitude, onset, analysis, cycle)
        except (ValueError, np.linalg.LinAlgError):
            rows = [dict.fromkeys(columns, math.nan) for _ in members]
        for i, row in zip(members, rows, strict=True):
            out[i] = row
    return out


def batch_onsets(
    vehicles: Sequence[VehicleLoop], gains: Sequence[Sequence[float]]
) -> list[list[OlopResult] | None]:
    """The OLOP of every vehicle at each of its ``distinct_gains``, all vehicles at once
    (``olop_vehicles``); where that fails (a vehicle without an answer), ``None`` for
    every vehicle, so each is computed, or fails, on its own."""
    distinct = [distinct_gains(g) for g in gains]
    try:
        return list(olop_vehicles([v.rate_response for v in vehicles], distinct,
                                  [v.rate_limit_rad_s for v in vehicles],
                                  [v.command_amplitude_rad for v in vehicles]))  # fmt: skip
    except (ValueError, np.linalg.LinAlgError):
        return [None] * len(vehicles)


def batch_analyses(
    vehicles: Sequence[VehicleLoop], gains: Sequence[Sequence[float]]
) -> list[list[LoopResult] | None]:
    """``loop_analyses`` of every vehicle at each of its ``distinct_gains``, all vehicles
    at once (``loop_analysis_many``); where that fails, ``None`` for every vehicle, so
    each is computed, or fails, on its own."""
    elements = controlled_elements(vehicles)
    loops = [
        (yc, v.pilot_num, v.pilot_den, v.delay_s) for yc, v in zip(elements, vehicles, strict=True)
    ]
    distinct = [distinct_gains(g) for g in gains]
    try:
        return list(loop_analysis_many(loops, distinct, omega_range_rad_s=OMEGA_RANGE_RAD_S))
    except (ValueError, np.linalg.LinAlgError):
        return [None] * len(vehicles)


DF_OMEGA_RANGE_RAD_S = (0.3, 20.0)  # around ROVER's 1-10 rad/s band; no phugoid cycles


def saturation_cycle(
    linear: control.StateSpace, level: float, delay_s: float = 0.0
) -> tuple[float, float]:
    """Limit cycle of ``linear`` closed through a saturation of ``level``: (amplitude of
    the saturation's input, frequency rad/s), NaN if none.

    A saturation's describing function is real and at most 1, so harmonic balance
    ``1 + G N(A) = 0`` holds at a -180° crossing of G where ``|G| > 1``, with
    ``N(A) = 1/|G|``: the crossing that sets G's critical gain ``k_crit = min 1/|G|``
    (the stable cycle for a loop that is stable at small gain), found with the exact delay.
    """
    crit = loop_analysis(
        linear, [1.0], [1.0], 1.0, delay_s, pilot_sense=1.0, omega_range_rad_s=DF_OMEGA_RANGE_RAD_S
    )
    if not (math.isfinite(crit.k_crit) and crit.k_crit < 1.0):
        return math.nan, math.nan
    # N(A) decreases from 1 at A = level towards 0: bracket and solve N(A) = k_crit
    from scipy.optimize import brentq  # not at import: 0.27 s

    amp = brentq(lambda a: saturation_df(a, level) - crit.k_crit, level, level * 1e6)
    return float(amp), crit.omega_crit_rad_s


def pilot_clip_cycle(loop: PilotVehicleLoop, k_crit: float, omega_crit_rad_s: float) -> dict:
    """The limit cycle the pilot command's clip at ``|p| = 1`` sets when the loop's gain K
    is above ``k_crit``: harmonic balance needs ``N(A) = k_crit / K`` at ``omega_crit``
    (``saturation_cycle``). Keys ``df_pilot_cmd_amp`` (the unclipped command's
    amplitude), ``df_pilot_freq_rad_s``, ``df_pilot_q_pp_deg_s`` (the pitch-rate
    peak-to-peak it gives); NaN when K <= k_crit (no cycle)."""
    nan = math.nan
    result = LoopResult(loop.gain, nan, nan, nan, nan, k_crit, omega_crit_rad_s, 1.0)
    return clip_cycles([(loop.vehicle, loop.gain, result)])[0]


def clip_cycles(rows: Sequence[tuple[VehicleLoop, float, LoopResult]]) -> list[dict[str, float]]:
    """``pilot_clip_cycle`` of every ``(vehicle, gain K, its loop analysis)`` at once: the
    amplitudes of all rows with ``K > k_crit`` by one vectorised root refinement of
    ``N(A) = k_crit / K`` on ``1 <= A <= 1e6``."""
    nan = math.nan
    out = [{"df_pilot_cmd_amp": nan, "df_pilot_freq_rad_s": nan, "df_pilot_q_pp_deg_s": nan}
           for _ in rows]  # fmt: skip
    cycling = [i for i, (_, k, pv) in enumerate(rows) if math.isfinite(pv.k_crit) and k > pv.k_crit]
    if not cycling:
        return out
    ratio = np.array([rows[i][2].k_crit / rows[i][1] for i in cycling])
    lo, hi = np.ones_like(ratio), np.full_like(ratio, 1e6)

    def excess(a: np.ndarray) -> np.ndarray:
        return _saturation_df_unit(a) - ratio

    amp = refine(excess, lo, hi, excess(lo), excess(hi))
    p_fundamental = _saturation_df_unit(amp) * amp
    omegas = [rows[i][2].omega_crit_rad_s for i in cycling]
    theta = _values_by_system([controlled_element(rows[i][0]) for i in cycling], omegas)
    for i, a, p, w, g in zip(cycling, amp, p_fundamental, omegas, theta, strict=True):
        q_amp = abs(1j * w * g) * p
        out[i] = {"df_pilot_cmd_amp": float(a), "df_pilot_freq_rad_s": w,
                  "df_pilot_q_pp_deg_s": 2.0 * math.degrees(q_amp)}  # fmt: skip
    return out


def _values_by_system(systems: Sequence[Rational], omegas: Sequence[float]) -> list[complex]:
    """``systems[i](jω_i)`` for every i, each distinct system evaluated once at all of
    its frequencies (rad/s)."""
    rows: dict[int, list[int]] = {}
    for i, system in enumerate(systems):
        rows.setdefault(id(system), []).append(i)
    dims = {0 if s.ss is None or s.factors else s.ss[0].shape[0] for s in systems}
    if len(dims) == 1 and 0 not in dims and max(len(m) for m in rows.values()) < DENSE_BELOW:
        # what each system's own call computes (a dense solve each), all in one call
        h = dense_values([s.resolvent for s in systems], 1j * np.asarray(omegas, float))
        with np.errstate(divide="ignore"):
            log_abs, angle = np.log10(np.abs(h)), np.angle(h)
        return [complex(g) for g in 10.0**log_abs * np.exp(1j * angle)]
    out: list[complex] = [0j] * len(systems)
    for members in rows.values():
        w = np.array([omegas[i] for i in members])
        for i, g in zip(members, systems[members[0]](1j * w), strict=True):
            out[i] = complex(g)
    return out


def _saturation_df_unit(amplitude: np.ndarray) -> np.ndarray:
    """``saturation_df(A, 1.0)`` of every amplitude ``A >= 1`` (vectorised)."""
    r = 1.0 / np.maximum(amplitude, 1.0)
    return 2.0 / np.pi * (np.arcsin(r) + r * np.sqrt(1.0 - r * r))


def batch_clip_cycles(
    vehicles: Sequence[VehicleLoop],
    gains: Sequence[Sequence[float]],
    analyses: Sequence[Sequence[LoopResult] | None],
) -> list[list[dict[str, float]] | None]:
    """``clip_cycles`` of every vehicle at each of its ``distinct_gains``, all at once;
    ``None`` for a vehicle without its analyses (it computes its own)."""
    rows = [
        (v, k, pv)
        for v, g, found in zip(vehicles, gains, analyses, strict=True)
        if found is not None
        for k, pv in zip(distinct_gains(g), found, strict=True)
    ]
    flat = iter(clip_cycles(rows))
    return [None if found is None else [next(flat) for _ in found] for found in analyses]


def rate_limit_cycle(loop: PilotVehicleLoop) -> dict[str, float]:
    """Describing-function prediction of the limit cycle the actuator's rate limit sets
    (the pilot command's clip is in ``loop_columns``): ``df_rate_input_amp_rad_s``, the
    limiter input's amplitude, and ``df_rate_freq_rad_s``, from the loop seen from the
    rate limiter; NaN where none."""
    rate_amp, rate_w = saturation_cycle(loop.rate_loop, loop.rate_limit_rad_s)
    return {"df_rate_input_amp_rad_s": rate_amp, "df_rate_freq_rad_s": rate_w}
