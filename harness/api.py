"""The harness's public Python API (``import harness``); every other module is internal.

The command line calls these functions too (``harness run``, ``summary``, ``export``,
``criteria``, ``rover``), so a notebook and a shell get the same numbers. Units follow
the harness's conventions: SI inside, angles in radians, names that carry their unit
(``theta_rad``, ``q_rad_s``, ``pio_level_pct``); bad input raises
``harness.core.errors.UserError`` (a ``ValueError``) with the CLI's one-line message.
Nothing here prints or exits.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ParamSpec, TypeVar

from harness.core.errors import UserError

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from harness.campaign.keys import Campaign
    from harness.campaign.spec import RunSpec
    from harness.execution.execute import Progress
    from harness.execution.runner import Outcome
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop
    from harness.scoring.rover import RoverScore, RoverThresholds

__all__ = [
    "Flight",
    "Results",
    "criteria",
    "fly",
    "identify",
    "load_campaign",
    "loop",
    "open_results",
    "rover",
    "run",
]

TEXT_LABEL = "<text>"  # how messages name a campaign given as YAML text
DICT_LABEL = "<dict>"  # ... and one given as a Python dict
FLY_NAME = "fly"  # campaign name ``fly`` gives a dict of run keys that has none

_P = ParamSpec("_P")
_R = TypeVar("_R")


def _on_one_blas_thread(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """``fn`` with BLAS on one thread: a notebook has numpy loaded with a thread per
    core, which only slows the harness's tiny matrices (``blas_on_one_thread``)."""

    @functools.wraps(fn)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        from harness.execution.workers import blas_on_one_thread

        with blas_on_one_thread():
            return fn(*args, **kwargs)

    return wrapper


def load_campaign(
    source: Campaign | str | Path | Mapping[str, Any], *, yes: bool = False
) -> Campaign:
    """Read, validate and expand a campaign: a file, YAML text or a dict.

    The same reader as ``harness run``: unknown keys, wrong types, bounds and
    ``max_runs`` are refused with the same one-line messages (a file's messages name
    its line; text is named ``<text>``, a dict ``<dict>``, without lines).

    Parameters
    ----------
    source : Campaign, str, Path or dict
        A loaded campaign (returned as is); a campaign file's path; YAML text (a
        ``str`` holding a newline or a ``:``); or the file's content as a dict
        (``{"name": ..., "plant": {"kind": "linear"}, ...}``).
        Quantities in it carry their unit in their key (``duration_s`` in s,
        ``dt_s`` in s, derivatives dimensionless).
    yes : bool
        Build a campaign above its ``max_runs`` (``harness run --yes``).

    Returns
    -------
    Campaign
        ``.name``, ``.runs`` (one validated ``RunSpec`` per run, in campaign order) and
        ``.keys`` (the campaign's own keys).

    Raises
    ------
    UserError
        Bad input, with file, line, key and what is allowed.
    """
    from harness.campaign import campaign_file
    from harness.campaign.keys import Campaign
    from harness.campaign.yamlfile import parse

    if isinstance(source, Campaign):
        return source
    if isinstance(source, Mapping):
        data = copy.deepcopy(dict(source))
        return campaign_file.load_campaign(DICT_LABEL, yes=yes, parsed=(data, {}))
    if isinstance(source, str) and ("\n" in source or ":" in source):
        return campaign_file.load_campaign(TEXT_LABEL, yes=yes, parsed=parse(source, TEXT_LABEL))
    if isinstance(source, str | Path):
        return campaign_file.load_campaign(source, yes=yes)
    raise UserError(f"load_campaign: a path, YAML text or a dict, got {type(source).__name__}")


def run(
    campaign: Campaign | str | Path | Mapping[str, Any],
    out: str | Path | None = None,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool | Progress = True,
    *,
    fresh: bool = False,
    yes: bool = False,
) -> Results:
    """Fly every run of a campaign not yet in its results store (``harness run``).

    Parameters
    ----------
    campaign : Campaign, str, Path or dict
        A loaded campaign, or anything ``load_campaign`` reads.
    out : str or Path, optional
        Results directory; default ``out/<campaign name>``. A store there of the same
        campaign is resumed: runs already stored are not flown again.
    workers : int, optional
        Local processes; None or 0: all cores.
    dask : str, optional
        Dask scheduler address, or ``local:N`` for a local cluster of N workers.
    progress : bool or Progress
        True: a progress bar (a notebook widget in Jupyter, text elsewhere); False:
        silent; or a ``harness.execution.execute.Progress`` told of every finished task.
    fresh : bool
        Discard what the store held and start over.
    yes : bool
        Fly a campaign above its ``max_runs``.

    Returns
    -------
    Results
        The campaign's table (one row per run; columns named with their unit, e.g.
        ``pio_level_pct`` in % of run time, ``k_crit`` dimensionless gain) and store.
    """
    from harness.execution.execute import Options, run_campaign
    from harness.outputs.recording_policy import RECORDER

    loaded = load_campaign(campaign, yes=yes)
    where = Path(out) if out is not None else Path("out") / loaded.name
    bar = (_progress_bar() if progress else None) if isinstance(progress, bool) else progress
    options = Options(out=where, workers=workers or 0, dask=dask, fresh=fresh, yes=yes,
                      progress=bar, recorder=RECORDER)  # fmt: skip
    table = run_campaign(loaded, options)
    return Results(where, loaded.name, table)


def open_results(out: str | Path) -> Results:
    """The results of a campaign already run (``harness summary OUT``).

    Parameters
    ----------
    out : str or Path
        The results directory of ``harness run`` or ``run``.

    Returns
    -------
    Results
        Its table (the runs of the campaign file as last run, in campaign order).

    Raises
    ------
    UserError
        No results store there, or one holding no runs.
    """
    from harness.outputs.report.context import open_results as open_store

    where = Path(out)
    store = open_store(where)
    try:
        return Results(where, store.campaign or where.name, store.frame(current=True))
    finally:
        store.close()


@dataclass(frozen=True, eq=False)  # a table has no truth value to compare by
class Results:
    """A campaign's results: its table and the store it came from.

    Attributes
    ----------
    out : Path
        The results directory (``results.sqlite``, ``results.parquet``, recordings).
    campaign : str
        The campaign's name.
    table : pandas.DataFrame
        One row per run, the columns of ``results.parquet``: ``run_id``, ``name``,
        ``status``, ``reason``, the run's parameters (``pilot.gain``, ...) and its
        scores, each named with its unit (``pio_level_pct`` in % of run time,
        ``omega_crit_rad_s`` in rad/s, ``phase_delay_s`` in s, ...).
    """

    out: Path
    campaign: str
    table: pd.DataFrame = field(repr=False)

    def history(self, run_id: str) -> pd.DataFrame:
        """One run's time history, re-flown from its stored spec (``harness export``).

        Parameters
        ----------
        run_id : str
            A run id of ``table``.

        Returns
        -------
        pandas.DataFrame
            ``time_s`` (s) then every bus signal in SI units, named with them
            (``theta_rad`` rad, ``q_rad_s`` rad/s, ``pilot_cmd`` normalised to ±1),
            one row per tick flown.
        """
        from harness.execution.history import time_history

        return time_history(self.out, run_id)

    def show(self, run_id: str) -> Figure:
        """An inline figure of one run's time history, PIO intervals shaded.

        Parameters
        ----------
        run_id : str
            A run id of ``table``.

        Returns
        -------
        matplotlib.figure.Figure
            The plant's main signals against time (s), in the units its recording
            shows (deg, deg/s for an aircraft; µm, V for the piezo).
        """
        from harness.execution.history import refly

        return _flight(refly(self.out, run_id)).show()

    def view(self, run_id: str, width: int | None = None, height: int | None = None) -> Any:
        """The run's Rerun recording embedded in the notebook (rerun-sdk's notebook
        viewer; the stored ``.rrd``, else the run re-flown and recorded to a temporary
        file, the store untouched).

        Parameters
        ----------
        run_id : str
            A run id of ``table``.
        width, height : int, optional
            Viewer size in pixels.

        Returns
        -------
        rerun.notebook.Viewer or Message
            The viewer (time on the ``sim_time`` timeline, s), or, without the notebook
            extra (``pip install -e ".[notebook]"``), a message saying how to get it.
        """
        from harness.core.paths import recording_file
        from harness.execution.history import refly, stored_spec
        from harness.outputs.notebook import recording_viewer

        kind = stored_spec(self.out, run_id).plant.kind  # refuses an id the store lacks
        stored = recording_file(self.out, run_id)
        source = stored if stored.is_file() else refly(self.out, run_id)
        return recording_viewer(kind, source, width, height)

    def __len__(self) -> int:
        return len(self.table)

    def _repr_html_(self) -> str:
        from harness.outputs.notebook import results_html

        return results_html(self.campaign, self.out, self.table)


@dataclass(frozen=True, eq=False)
class Flight:
    """One run flown in this process, without a store (``fly``).

    Attributes
    ----------
    spec : RunSpec
        The run as flown (a gain found by an onset search filled in).
    history : pandas.DataFrame
        ``time_s`` (s) then every bus signal in SI units (``theta_rad`` rad,
        ``q_rad_s`` rad/s, ``pilot_cmd`` normalised), one row per tick flown; empty if
        the run failed before flying.
    scores : dict
        The run's row of a results table: ``status``, ``reason`` and every score
        column, named with its unit (``pio_level_pct`` in % of run time, ...).
    """

    spec: RunSpec
    history: pd.DataFrame = field(repr=False)
    scores: dict[str, Any] = field(repr=False)
    _outcome: Outcome = field(repr=False, compare=False)

    @property
    def status(self) -> str:
        """``ok``, ``diverged`` or ``failed``."""
        return str(self.scores["status"])

    def show(self) -> Figure:
        """An inline figure of the time history, PIO intervals (s) shaded.

        Returns
        -------
        matplotlib.figure.Figure
            The plant's main signals against time (s), in the units its recording
            shows (deg, deg/s for an aircraft; µm, V for the piezo).
        """
        from harness.outputs.notebook import history_figure

        flags = self._outcome.rover_flags
        intervals = []
        if flags is not None and len(self.history):
            from harness.scoring.rover import summarize

            intervals = summarize(self.history["time_s"].to_numpy(), flags).intervals
        return history_figure(self.history, self.spec.plant.kind, self.spec.name, intervals)

    def view(self, width: int | None = None, height: int | None = None) -> Any:
        """The run's Rerun recording embedded in the notebook (``Results.view``).

        Parameters
        ----------
        width, height : int, optional
            Viewer size in pixels.

        Returns
        -------
        rerun.notebook.Viewer or Message
            The viewer, or a message saying how to get the notebook extra.
        """
        from harness.outputs.notebook import recording_viewer

        if self._outcome.record is None:
            raise UserError(
                f"run {self.spec.name!r} failed before flying: {self.scores.get('reason')}"
            )
        return recording_viewer(self.spec.plant.kind, self._outcome, width, height)

    def _repr_html_(self) -> str:
        from harness.outputs.notebook import flight_html

        return flight_html(self.spec.name, self.scores, len(self.history), self.spec.plant.kind)


@_on_one_blas_thread
def fly(
    source: RunSpec | Campaign | str | Path | Mapping[str, Any], run: int | str | None = None
) -> Flight:
    """Fly one run in this process and score it, without a results store.

    Parameters
    ----------
    source : RunSpec, Campaign, str, Path or dict
        A run (``campaign.runs[i]``), a campaign, or anything ``load_campaign`` reads; a
        dict of run keys without ``name`` is named ``fly``. Durations in s, gains
        dimensionless, angles in the units their keys name.
    run : int or str, optional
        Which of the campaign's runs: its index or name; needed when it has several.

    Returns
    -------
    Flight
        ``.history`` (``time_s`` in s, signals in SI units) and ``.scores`` (the run's
        results row: ``pio_level_pct`` in % of run time, ...), equal to what ``run``
        stores for the same run.
    """
    from harness.campaign.spec import RunSpec
    from harness.execution.onset import resolve_onsets
    from harness.execution.runner import fly as fly_one

    if isinstance(source, RunSpec):
        spec, base, config = source, source, None
    else:
        if isinstance(source, Mapping) and "name" not in source:
            source = {"name": FLY_NAME, **source}
        campaign = load_campaign(source)
        index = _run_index(campaign, run)
        spec, base, config = campaign.runs[index], campaign.bases[index], campaign.keys.onset
    from harness.campaign.onset_config import OnsetConfig

    (resolved,), _ = resolve_onsets([spec], [base], config or OnsetConfig())
    return _flight(fly_one(resolved))


def _run_index(campaign: Campaign, run: int | str | None) -> int:
    n = len(campaign.runs)
    if run is None:
        if n != 1:
            raise UserError(
                f"{campaign.path}: {n} runs; say which to fly: fly(..., run=INDEX or NAME)"
            )
        return 0
    if isinstance(run, int) and not isinstance(run, bool):
        if not 0 <= run < n:
            raise UserError(f"{campaign.path}: run index {run} is out of range 0..{n - 1}")
        return run
    names = [s.name for s in campaign.runs]
    if run not in names:
        raise UserError(f"{campaign.path}: no run named {run!r}; runs: {', '.join(names[:10])}")
    return names.index(run)


def _flight(outcome: Outcome) -> Flight:
    import pandas as pd

    history = outcome.record.to_frame() if outcome.record is not None else pd.DataFrame()
    return Flight(outcome.spec, history, dict(outcome.row), outcome)


@_on_one_blas_thread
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


@_on_one_blas_thread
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


@_on_one_blas_thread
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


@_on_one_blas_thread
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


def _progress_bar() -> Progress:
    """A ``Progress`` drawn with ``tqdm.auto`` (a widget in Jupyter, text elsewhere)."""
    from tqdm.auto import tqdm

    from harness.execution.execute import Progress

    class Bar(Progress):
        def __init__(self) -> None:
            self._bar: Any = None
            self._stored = 0

        def resumed(self, stored: int, to_fly: int) -> None:
            self._stored = stored

        def start(self, name: str, total: int) -> None:
            self._bar = tqdm(total=total, unit="run", desc=name)
            if self._stored:
                self._bar.set_postfix(stored=self._stored)

        def advance(self, done: int, failed: int) -> None:
            self._bar.update(done)
            self._bar.set_postfix(done=self._bar.n, failed=failed)

        def close(self) -> None:
            if self._bar is not None:
                self._bar.close()

    return Bar()
