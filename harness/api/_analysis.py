"""The API's analyses: a run's linear loop, PIO criteria, a ROVER score, pilot identification."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from harness.api._campaigns import on_one_blas_thread
from harness.api._results import Flight, Results
from harness.core.errors import UserError

if TYPE_CHECKING:
    import pandas as pd

    from harness.campaign.spec import RunSpec
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop
    from harness.scoring.rover import RoverScore, RoverThresholds


@on_one_blas_thread
def loop(source: RunSpec | Flight) -> PilotVehicleLoop:
    """The run's pilot–vehicle loop as linear models (plants with a linear model).

    Parameters
    ----------
    source : RunSpec or Flight
        The run; a ``gain_kcrit_factor`` is resolved, a ``gain_onset_factor`` needs the
        run flown first (``fly``), which finds the gain.

    Returns
    -------
    PilotVehicleLoop
        ``theta_per_cmd`` (θ/p, rad per unit pilot command: a state-space model, callable
        at complex ``s``; ``.to_control()`` gives python-control's), the pilot's ``pilot_num``
        / ``pilot_den`` (highest power first), ``gain``, ``delay_s`` (s), the loop seen
        from the actuator's rate limiter (rad/s per rad/s) and its ``rate_limit_rad_s``.
    """
    from harness.execution.onset import with_kcrit_gain
    from harness.plants.registry import plant_kind

    spec = source.spec if isinstance(source, Flight) else with_kcrit_gain(source)
    if spec.pilot.gain_onset_factor is not None:
        raise UserError(
            f"run {spec.name!r}: its pilot gain is found by flying (gain_onset_factor); "
            "pass fly(run) instead of the run"
        )
    build = plant_kind(spec.plant.kind).linear_loop
    if build is None:
        raise UserError(f"run {spec.name!r}: plant.kind {spec.plant.kind!r} has no linear model")
    return build(spec)


@on_one_blas_thread
def criteria(
    system: Any,
    delay_s: float = 0.0,
    *,
    category: str = "A",
    response_type: str = "rate",
    aircraft_class: str = "IV",
    band_lo_rad_s: float = 0.0,
) -> dict[str, Any]:
    """PIO criteria of a transfer function or of a run's pilot–vehicle loop
    (``harness criteria``; definitions and sources in ``docs/criteria.md``).

    Parameters
    ----------
    system : (num, den), control.TransferFunction or StateSpace, PilotVehicleLoop, RunSpec or Flight
        An attitude response θ/δ (rad per unit command, positive sense; coefficients
        highest power first), or a run's loop (``loop``).
    delay_s : float
        Pure delay (s) added to a transfer function; a loop carries its pilot's delay.
    category, response_type, aircraft_class : str
        For a transfer function, the MIL-HDBK-1797 bandwidth rule: flight-phase
        category ``A``/``B``/``C``, ``rate`` or ``attitude`` response, class ``I``-``IV``.
    band_lo_rad_s : float
        For a transfer function, crossings below this frequency (rad/s) are ignored.

    Returns
    -------
    dict of str to float
        For a transfer function: ``omega_180_rad_s``, ``bandwidth_gain_rad_s``,
        ``bandwidth_phase_rad_s``, ``bandwidth_rad_s`` (rad/s), ``phase_delay_s`` (s),
        ``level_bandwidth_cat_a`` / ``_cat_c`` (MIL-HDBK-1797 Level 1-3),
        ``phase_rate_deg_hz`` (deg/Hz). For a loop: the criteria columns of a results
        table (``k_crit``, ``gain_margin_db`` dB, ``phase_margin_deg`` deg,
        ``crossover_rad_s`` rad/s, OLOP, describing-function cycles, ...). NaN where
        undefined.
    """
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop

    if isinstance(system, Flight) or _is_spec(system):
        system = loop(system)
    if isinstance(system, PilotVehicleLoop):
        from harness.scoring.criteria.pilot_vehicle import loop_columns, rate_limit_cycle

        return loop_columns(system) | rate_limit_cycle(system)
    return _transfer_criteria(
        system,
        delay_s,
        category=category,
        response_type=response_type,
        aircraft_class=aircraft_class,
        band_lo_rad_s=band_lo_rad_s,
    )


def _is_spec(value: Any) -> bool:
    from harness.campaign.spec import RunSpec

    return isinstance(value, RunSpec)


CRITERIA_META = ("response_type", "category", "class", "bandwidth_reason")


def _transfer_criteria(system: Any, delay_s: float, **rule: Any) -> dict[str, Any]:
    from harness.scoring.criteria import bandwidth, bandwidth_level, phase_rate

    try:
        bw = bandwidth(system, delay_s, **rule)
        rate = phase_rate(system, delay_s, band_lo_rad_s=rule.get("band_lo_rad_s", 0.0))
    except ValueError as exc:
        raise UserError(f"criteria --num/--den: {exc}") from None
    return {
        "omega_180_rad_s": bw.omega_180_rad_s,
        "bandwidth_gain_rad_s": bw.bandwidth_gain_rad_s,
        "bandwidth_phase_rad_s": bw.bandwidth_phase_rad_s,
        "bandwidth_rad_s": bw.bandwidth_rad_s,
        "phase_delay_s": bw.phase_delay_s,
        "level_bandwidth": bw.level,
        "level_bandwidth_cat_a": bandwidth_level(bw.bandwidth_rad_s, bw.phase_delay_s, "A"),
        "level_bandwidth_cat_c": bandwidth_level(bw.bandwidth_rad_s, bw.phase_delay_s, "C"),
        "phase_rate_deg_hz": rate.phase_rate_deg_hz,
        "response_type": rule.get("response_type", "rate"),
        "category": rule.get("category", "A"),
        "class": rule.get("aircraft_class", "IV"),
        "bandwidth_reason": bw.reason,
    }


@on_one_blas_thread
def rover(
    history: pd.DataFrame | Flight | str | Path,
    *,
    time_col: str = "time_s",
    cmd_col: str = "pilot_cmd",
    q_col: str = "q_rad_s",
    q_unit: str = "rad/s",
    thresholds: RoverThresholds | Mapping[str, float | str] | None = None,
    cmd_sense: str = "elevator",
) -> RoverScore:
    """ROVER PIO score of a time history (``harness rover``).

    Parameters
    ----------
    history : pandas.DataFrame, Flight, str or Path
        A table (``Results.history``, ``Flight.history`` or your own data), a flown run,
        or a CSV / Parquet file.
    time_col, cmd_col, q_col : str
        Columns of time (s), pilot command (normalised, ±1) and pitch rate.
    q_unit : {"rad/s", "deg/s"}
        Unit of the pitch-rate column.
    thresholds : RoverThresholds or dict, optional
        Thresholds to override (``q_amp_deg_s`` deg/s, ``freq_min_rad_s`` rad/s, ...).
    cmd_sense : {"elevator", "stick"}
        ``elevator``: positive command asks for nose-down (the harness's); ``stick``:
        positive pulls the nose up.

    Returns
    -------
    RoverScore
        ``pio_level_pct`` (% of run time), ``flags_pct`` (% per flag), ``intervals``
        (PIO intervals ``(t0, t1)`` in s).
    """
    import pydantic

    from harness.scoring.rover import RoverThresholds, score_file, score_table

    if isinstance(thresholds, Mapping):
        try:
            thresholds = RoverThresholds(**thresholds)
        except pydantic.ValidationError as exc:
            problems = "; ".join(
                f"{'.'.join(map(str, e['loc'])) or 'thresholds'}: {e['msg']}" for e in exc.errors()
            )
            raise UserError(f"rover thresholds: {problems}") from None
    if isinstance(history, str | Path):
        return score_file(history, time_col, cmd_col, q_col, q_unit, thresholds, cmd_sense)
    frame, source = (
        (history.history, history.spec.name) if isinstance(history, Flight) else (history, "table")
    )
    return score_table(frame, source, time_col, cmd_col, q_col, q_unit, thresholds, cmd_sense)


@on_one_blas_thread
def identify(results: Results | str | Path, run_id: str, model: str = "all") -> dict[str, Any]:
    """Who was flying a stored run: each pilot model fitted to its error → command record.

    Time-domain least squares on each model's simulated output with the delay searched
    (``harness identify``, ``docs/piloted.md``).

    Parameters
    ----------
    results : Results, str or Path
        A campaign's results (``run``, ``open_results``) or its output directory.
    run_id : str
        The run to identify (a piloted flight or a model run).
    model : {"all", "tustin", "crossover", "precision"}
        The pilot model(s) to fit.

    Returns
    -------
    dict
        JSON-ready: ``fits`` (per model: gain K (1), delay ``delay_s`` (s), its time
        constants (s), their standard errors, VAF (%), ``gain_over_k_crit`` (1) and
        whether the fit is good), ``best`` (the best good model or None) and, for a
        sum-of-sines task, ``describing_function`` (gain dB and phase deg at the input
        frequencies (rad/s), the crossover fit's ω_c (rad/s) and τ_e (s)).
    """
    from harness.core.paths import check_run_id
    from harness.execution.history import refly
    from harness.plants.pilot_fit import identify_run

    out = results.out if isinstance(results, Results) else Path(results)
    outcome = refly(out, check_run_id(run_id), columns=frozenset())  # the record, unscored
    if outcome.record is None:
        raise UserError(f"run {run_id}: no record to identify ({outcome.row.get('reason')})")
    return identify_run(outcome.spec, outcome.record, None if model == "all" else (model,))
