"""The criteria columns of a run from its pilot–vehicle loop (``vehicle_loop.py``): per
batch, each loop's results once and each aircraft's once (its attitude criteria, ``θ/p``
and the rate loop's gain-free parts, kept across batches by value)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from harness.core.memo import Memo, arrays_key
from harness.scoring.criteria._response import Response, refine
from harness.scoring.criteria._stacked import ResponseStack, phase_crossings
from harness.scoring.criteria._system import Rational, as_rational
from harness.scoring.criteria.attitude_batch import attitude_criteria_many
from harness.scoring.criteria.bandwidth import BandwidthResult
from harness.scoring.criteria.cap import airframe_eigenvalues, cap_from_longitudinal, short_period
from harness.scoring.criteria.describing import saturation_df
from harness.scoring.criteria.gibson import PhaseRateResult
from harness.scoring.criteria.loop import LoopResult, loop_analysis
from harness.scoring.criteria.loop_batch import loop_analysis_many
from harness.scoring.criteria.olop import OlopResult
from harness.scoring.criteria.rate_loop import olop_gains, olop_vehicles
from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop, VehicleLoop

if TYPE_CHECKING:  # python-control (it loads matplotlib): only for the rate-limiter loops
    import control

# Loops here roll off well before 100 rad/s, so no crossing above it can set k_crit.
OMEGA_RANGE_RAD_S = (1e-3, 1e2)
# The band of the attitude criteria starts at this fraction of the airframe's
# short-period frequency: above the phugoid (0.07 rad/s for the Etkin 747, whose short
# period is 0.96 rad/s), below anything the pilot closes a loop on.
BAND_FRACTION_OF_SHORT_PERIOD = 0.25


def loop_analysis_of(loop: PilotVehicleLoop) -> LoopResult:
    """Margins, crossover and ``k_crit`` of the loop with the pilot's exact delay."""
    return loop_analyses(loop.vehicle, [loop.gain])[0]


def loop_analyses(vehicle: VehicleLoop, gains: Sequence[float]) -> list[LoopResult]:
    """``loop_analysis_of`` at several gains of one vehicle loop (its response once), by
    the batch path (``loop_analysis_many``) of one loop: a run alone gets what its batch
    gets, to the last bit."""
    loop = (controlled_element(vehicle), vehicle.pilot_num, vehicle.pilot_den, vehicle.delay_s)
    return loop_analysis_many([loop], [gains], omega_range_rad_s=OMEGA_RANGE_RAD_S)[0]


def short_period_columns(vehicle: VehicleLoop) -> dict[str, float]:
    """The airframe's short period, CAP and its Level for the loop's category
    (``cap.py``); NaN without an airframe model or a short-period pair, CAP NaN where
    n/α is not positive (a reversed lift slope)."""
    nan = math.nan
    out = {"omega_sp_rad_s": nan, "zeta_sp": nan, "cap_per_g_s2": nan, "level_cap": nan}
    if vehicle.airframe_a is None or not math.isfinite(vehicle.u0_m_s):
        return out
    try:
        lam = airframe_eigenvalues(vehicle.airframe_a)
        w_sp, z_sp = short_period(lam)
    except ValueError:
        return out
    out |= {"omega_sp_rad_s": w_sp, "zeta_sp": z_sp}
    try:
        sp = cap_from_longitudinal(vehicle.airframe_a, vehicle.u0_m_s, vehicle.category,
                                   eigenvalues=lam)  # fmt: skip
    except ValueError:
        return out
    return out | {"cap_per_g_s2": sp.cap_per_g_s2, "level_cap": sp.level}


def short_period_scale_rad_s(airframe_a: np.ndarray | None) -> float:
    """``sqrt(|λ1 λ2|)`` of the airframe's two largest-magnitude eigenvalues (rad/s): ω_sp
    for a short-period pair, the same scale for a statically unstable airframe (two real
    roots of opposite sign); 0 without an airframe (then the band is the whole grid)."""
    if airframe_a is None:
        return 0.0
    lam = airframe_eigenvalues(airframe_a)
    pair = lam[np.argsort(-np.abs(lam))[:2]]
    return float(np.sqrt(abs(np.real(pair[0] * pair[1]))))


def attitude_response(vehicle: VehicleLoop) -> Response:
    """The frequency response of ``-θ/p``: nose-up attitude per nose-up command."""
    return Response(controlled_element(vehicle).negated())


# What depends on the aircraft alone, kept by value (``core/memo.py``): the runner puts
# an aircraft's runs next to each other, but where a batch is cut they span two.
_CONTROLLED: Memo[Rational] = Memo(1024)
_ATTITUDE: Memo[dict[str, float | str]] = Memo(4096)


def controlled_element(vehicle: VehicleLoop) -> Rational:
    """``θ/p`` as a validated system, one object per aircraft (``aircraft_key``): the
    loops of every pilot that flies it share its values on their grid."""
    return _CONTROLLED.get(
        vehicle.aircraft_key, lambda: as_rational(vehicle.theta_per_cmd, "controlled_element")
    )


def attitude_key(vehicle: VehicleLoop) -> tuple:
    """What the attitude columns depend on, by value: vehicles with one key share them."""
    airframe = () if vehicle.airframe_a is None else arrays_key(vehicle.airframe_a)
    return (vehicle.aircraft_key, vehicle.response_type, vehicle.category,
            vehicle.aircraft_class, vehicle.criteria_model, airframe, vehicle.u0_m_s)  # fmt: skip


def attitude_columns(vehicle: VehicleLoop, resp: Response | None = None) -> dict[str, float | str]:
    """The columns that depend on the aircraft alone (pilot out of the loop): bandwidth by
    the loop's response type in the band above the phugoid, phase delay, their Level for
    the loop's class and category, the phase rate of ``-θ/p``, and the short period/CAP.
    ``resp``: its ``attitude_response`` if the caller has it."""
    sp = short_period_columns(vehicle)
    band_lo = band_lo_rad_s(vehicle)
    if resp is None:
        resp = attitude_response(vehicle)  # one response for both criteria
    # bandwidth_of and phase_rate_of, by the batch path of one (what a batch gets)
    settings = (vehicle.category, vehicle.response_type, vehicle.aircraft_class, band_lo)
    bw, rate = attitude_criteria_many(ResponseStack([resp]), [settings])[0]
    return attitude_row(vehicle, bw, rate, band_lo, sp)


def band_lo_rad_s(vehicle: VehicleLoop) -> float:
    """Where the band of the attitude criteria starts (rad/s)."""
    return BAND_FRACTION_OF_SHORT_PERIOD * short_period_scale_rad_s(vehicle.airframe_a)


def attitude_row(
    vehicle: VehicleLoop,
    bw: BandwidthResult,
    rate: PhaseRateResult,
    band_lo: float,
    sp: dict[str, float],
) -> dict[str, float | str]:
    """The attitude columns from the vehicle's bandwidth, phase rate, band and short
    period (``attitude_columns``)."""
    return {
        "omega_180_rad_s": bw.omega_180_rad_s,
        "bandwidth_rad_s": bw.bandwidth_rad_s,
        "bandwidth_gain_rad_s": bw.bandwidth_gain_rad_s,
        "bandwidth_phase_rad_s": bw.bandwidth_phase_rad_s,
        "phase_delay_s": bw.phase_delay_s,
        "level_bandwidth": bw.level,
        "bandwidth_band_lo_rad_s": float(band_lo),
        "bandwidth_reason": bw.reason,
        "phase_rate_deg_hz": rate.phase_rate_deg_hz,
        **sp,
        "response_type": vehicle.response_type,
        "hq_category": vehicle.category,
        "hq_class": vehicle.aircraft_class,
        "criteria_model": vehicle.criteria_model,
    }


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
    for k, pv, onset, cycle in zip(distinct, analyses, onsets, cycles, strict=True):
        out: dict[str, float | str] = {
            "k_crit": pv.k_crit,
            "omega_crit_rad_s": pv.omega_crit_rad_s,
            "gain_margin_db": pv.gain_margin_db,
            "phase_margin_deg": pv.phase_margin_deg,
            "crossover_rad_s": pv.crossover_rad_s,
        }
        out |= attitude
        out |= cycle
        out |= {
            "olop_frequency_rad_s": onset.olop_frequency_rad_s,
            "olop_phase_deg": onset.olop_phase_deg,
            "olop_gain_db": onset.olop_gain_db,
            "olop_predicts_pio": onset.olop_predicts_pio,
            "olop_reason": onset.reason,
        }
        by_gain[k] = {name: v if isinstance(v, str) else float(v) for name, v in out.items()}
    return [dict(by_gain[float(g)]) for g in gains]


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


def batch_attitudes(
    vehicles: Sequence[VehicleLoop], keys: Sequence[tuple] | None = None
) -> dict[tuple, Response]:
    """The ``attitude_response`` of each distinct ``attitude_key`` (``keys``: the
    vehicles' if the caller has them), with the -180° and -135° crossings the attitude
    criteria search found for all at once (``_stacked.phase_crossings``). A vehicle whose
    response fails is left out (it is computed, or fails, on its own); if the joint
    search fails, each searches alone."""
    return _stacked_attitudes(vehicles, keys)[0]


def _stacked_attitudes(
    vehicles: Sequence[VehicleLoop], keys: Sequence[tuple] | None
) -> tuple[dict[tuple, Response], ResponseStack | None]:
    """``batch_attitudes`` and the stack of its responses (in its order)."""
    out: dict[tuple, Response] = {}
    for vehicle, key in zip(vehicles, keys or [attitude_key(v) for v in vehicles], strict=True):
        if key not in out:
            try:
                out[key] = attitude_response(vehicle)
            except (ValueError, np.linalg.LinAlgError):
                continue
    if not out:
        return out, None
    stack = ResponseStack(list(out.values()))
    for target_deg in ATTITUDE_PHASES_DEG:
        try:
            phase_crossings(stack, target_deg)
        except (ValueError, np.linalg.LinAlgError):
            pass
    return out, stack


ATTITUDE_PHASES_DEG = (-180.0, -135.0)  # the phases bandwidth and phase rate search


def batch_attitude_columns(
    vehicles: Sequence[VehicleLoop], keys: Sequence[tuple] | None = None
) -> dict[tuple, dict[str, float | str]]:
    """``attitude_columns`` of each distinct ``attitude_key`` of ``vehicles`` (``keys``:
    theirs if the caller has them), all at once (``attitude_batch``'s
    ``attitude_criteria_many``); a vehicle left out (its response or the joint search
    failed) computes its own, or fails, alone."""
    keys = keys or [attitude_key(v) for v in vehicles]
    responses, stack = _stacked_attitudes(vehicles, keys)
    first: dict[tuple, VehicleLoop] = {}
    for vehicle, key in zip(vehicles, keys, strict=True):
        first.setdefault(key, vehicle)
    keys = list(responses)
    if stack is None:
        return {}
    try:
        sps = [short_period_columns(first[k]) for k in keys]
        los = [band_lo_rad_s(first[k]) for k in keys]
        settings = [(first[k].category, first[k].response_type, first[k].aircraft_class, lo)
                    for k, lo in zip(keys, los, strict=True)]  # fmt: skip
        criteria = attitude_criteria_many(stack, settings)  # the stack's order is keys'
    except (ValueError, np.linalg.LinAlgError):
        return {}
    return {k: attitude_row(first[k], bw, rate, lo, sp)
            for k, (bw, rate), lo, sp in zip(keys, criteria, los, sps, strict=True)}  # fmt: skip


def batch_analyses(
    vehicles: Sequence[VehicleLoop], gains: Sequence[Sequence[float]]
) -> list[list[LoopResult] | None]:
    """``loop_analyses`` of every vehicle at each of its ``distinct_gains``, all vehicles
    at once (``loop_analysis_many``); where that fails, ``None`` for every vehicle, so
    each is computed, or fails, on its own."""
    loops = [(controlled_element(v), v.pilot_num, v.pilot_den, v.delay_s) for v in vehicles]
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
