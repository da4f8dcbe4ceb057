"""Default Rerun viewer layouts stored in every recording (one per run kind)."""

from __future__ import annotations

import rerun.blueprint as rrb

KINDS = ("aircraft", "piezo")


def _run_panels() -> rrb.Container:
    """Events log next to the run's status and parameters."""
    return rrb.Horizontal(
        rrb.TextLogView(origin="events", name="Events (PIO, failure)"),
        rrb.Tabs(
            rrb.TextDocumentView(origin="run/status", name="Status"),
            rrb.TextDocumentView(origin="run/params", name="Parameters"),
        ),
    )


def aircraft_blueprint() -> rrb.Blueprint:
    """Pitch tracking, rate, pilot/elevator and ROVER flags beside a 3D attitude view."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.TimeSeriesView(origin="pitch", name="Pitch: task θ_c, θ, model θ_m (deg)"),
                rrb.TimeSeriesView(origin="rate", name="Pitch rate q (deg/s)"),
                rrb.TimeSeriesView(
                    origin="/",
                    contents=["pilot/**", "elevator/**"],
                    name="Pilot command and elevator (deg)",
                ),
                rrb.TimeSeriesView(origin="rover", name="ROVER flags (0/1)"),
            ),
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="Attitude (θ), altitude change"),
                rrb.Tabs(
                    rrb.TimeSeriesView(origin="state", name="State"),
                    rrb.TimeSeriesView(origin="mrac", name="Adaptive gains"),
                    rrb.TimeSeriesView(origin="signals", name="Other signals"),
                ),
                _run_panels(),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=False,
    )


def piezo_blueprint() -> rrb.Blueprint:
    """Reference vs measured displacement, error, drive voltage and ROVER flags."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.TimeSeriesView(
                    origin="piezo",
                    contents=["$origin/y_ref", "$origin/y", "$origin/y_meas"],
                    name="Displacement (µm)",
                ),
                rrb.TimeSeriesView(
                    origin="piezo", contents="$origin/error", name="Error y_ref − y (µm)"
                ),
                rrb.TimeSeriesView(origin="drive", name="Drive voltage (V)"),
                rrb.TimeSeriesView(origin="rover", name="ROVER flags (0/1)"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="signals", name="Other signals"),
                _run_panels(),
            ),
            column_shares=[3, 2],
        ),
    )


def default_blueprint(kind: str) -> rrb.Blueprint:
    """The layout for a run of ``kind`` (one of ``KINDS``)."""
    return aircraft_blueprint() if kind == "aircraft" else piezo_blueprint()
