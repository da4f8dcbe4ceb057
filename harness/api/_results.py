"""What the API returns: a campaign's ``Results`` and one ``Flight``, with their
notebook display (HTML summaries, inline figures, the Rerun viewer)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from harness.core.errors import UserError

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

    from harness.campaign.spec import RunSpec
    from harness.execution.runner import Outcome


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

        return flight_of(refly(self.out, run_id)).show()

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


def flight_of(outcome: Outcome) -> Flight:
    """The ``Flight`` of a run flown in this process (its record as a table)."""
    import pandas as pd

    history = outcome.record.to_frame() if outcome.record is not None else pd.DataFrame()
    return Flight(outcome.spec, history, dict(outcome.row), outcome)
