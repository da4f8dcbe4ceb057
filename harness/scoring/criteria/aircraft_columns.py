"""The columns of a run that depend on the aircraft alone (pilot out of the loop): the
attitude criteria of ``-θ/p`` (bandwidth, phase delay, phase rate, their Levels) and the
airframe's short period and CAP, of one aircraft or of a batch's at once; ``θ/p`` itself
(``controlled_element``), one object per aircraft. ``pilot_vehicle.py`` assembles a
run's columns from these and its loop's."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from harness.core.memo import Memo, arrays_key
from harness.scoring.criteria._eigen import polynomial_roots, ss_eigenvalues
from harness.scoring.criteria._response import Response
from harness.scoring.criteria._stacked import ResponseStack, phase_crossings
from harness.scoring.criteria._system import Rational, as_rational
from harness.scoring.criteria.attitude_batch import attitude_criteria_many
from harness.scoring.criteria.bandwidth import BandwidthResult
from harness.scoring.criteria.cap import airframe_eigenvalues, cap_from_longitudinal, short_period
from harness.scoring.criteria.gibson import PhaseRateResult
from harness.scoring.criteria.vehicle_loop import VehicleLoop

# The band of the attitude criteria starts at this fraction of the airframe's
# short-period frequency: above the phugoid (0.07 rad/s for the Etkin 747, whose short
# period is 0.96 rad/s), below anything the pilot closes a loop on.
BAND_FRACTION_OF_SHORT_PERIOD = 0.25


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


def controlled_element(vehicle: VehicleLoop) -> Rational:
    """``θ/p`` as a validated system, one object per aircraft (``aircraft_key``): the
    loops of every pilot that flies it share its values on their grid."""
    return _CONTROLLED.get(
        vehicle.aircraft_key, lambda: as_rational(vehicle.theta_per_cmd, "controlled_element")
    )


def controlled_elements(vehicles: Sequence[VehicleLoop]) -> list[Rational]:
    """``controlled_element`` of every vehicle; the aircraft not yet kept are made
    together, their eigenvalues by one stacked solve per state dimension
    (``_system.ss_eigenvalues``: each the same bits as its own call)."""
    todo: dict[tuple, VehicleLoop] = {}
    for vehicle in vehicles:
        if vehicle.aircraft_key not in todo and _CONTROLLED.find(vehicle.aircraft_key) is None:
            todo[vehicle.aircraft_key] = vehicle
    systems = [v.theta_per_cmd for v in todo.values()]
    made = {}
    for key, system, eig in zip(todo, systems, ss_eigenvalues(systems), strict=True):
        try:
            made[key] = as_rational(system, "controlled_element", eigenvalues=eig)
        except ValueError:
            continue  # made, or failing, on its own when asked for
    # their zeros (for their grids) together too, as ``Rational.roots`` finds them
    zeros = polynomial_roots([yc.num for yc in made.values()])
    for (key, yc), z in zip(made.items(), zeros, strict=True):
        yc.__dict__["_roots"] = np.concatenate([z, yc.poles()])
        _CONTROLLED.put(key, yc)
    return [controlled_element(v) for v in vehicles]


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
