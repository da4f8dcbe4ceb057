"""A stored run's time history, re-flown from its spec (deterministic: same spec, same
samples), as a table with ``time_s`` and one column per bus signal."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from harness.campaign.spec import RunSpec
from harness.core.errors import UserError
from harness.core.paths import DB_NAME
from harness.execution.runner import Outcome, fly_batch
from harness.execution.store import ResultsStore


def stored_spec(out: str | Path, run_id: str) -> RunSpec:
    """The spec of run ``run_id`` in the results store in ``out``; a one-line
    ``UserError`` when there is no store or no such run."""
    out = Path(out)
    if not (out / DB_NAME).is_file():
        raise UserError(f"{out} holds no results (results.sqlite); run a campaign first")
    store = ResultsStore(out)
    try:
        return store.spec(run_id)
    finally:
        store.close()


def refly(out: str | Path, run_id: str, columns: frozenset[str] | None = None) -> Outcome:
    """Fly run ``run_id`` of the store in ``out`` again from its stored spec; a one-line
    ``UserError`` if it fails before flying (no record). ``columns``: score only with the
    scorers that produce one of these (``runner.fly_batch``; empty: the record alone)."""
    outcome = fly_batch([stored_spec(out, run_id)], columns=columns)[0]
    if outcome.record is None:
        raise UserError(f"run {run_id} failed before flying: {outcome.row.get('reason')}")
    return outcome


def time_history(out: str | Path, run_id: str) -> pd.DataFrame:
    """Re-fly run ``run_id`` of the store in ``out`` and return its time history.

    Returns
    -------
    DataFrame
        ``time_s`` (s) then every bus signal in bus order, in the bus's SI units (the
        names carry them: ``theta_rad``, ``q_rad_s``, ...), one row per tick flown; a
        run that left its envelope ends at the tick it left.
    """
    record = refly(out, run_id, columns=frozenset()).record  # the record, unscored
    assert record is not None  # refly refuses a run without one
    return record.to_frame()
