"""The standard scorers: ROVER, attitude tracking, oscillation, actuation, PIO criteria.

Each is configured with the bus signals it reads (a plant names its own) and imports its
numerics only when it scores, so declaring a plant stays cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from harness.scoring.columns import (
    ACTUATION_COLUMNS,
    CRITERIA_COLUMNS,
    OSCILLATION_COLUMNS,
    ROVER_COLUMNS,
    TRACKING_COLUMNS,
    Column,
    names,
)
from harness.scoring.scorer import Batch

ROVER_FLAGS = "rover_flags"  # Batch.cache key: (n_ticks, 5, n) flags, or None


@dataclass(frozen=True)
class RoverScorer:
    """ROVER on a normalised command and the pitch rate (``harness.scoring.rover``).

    A run that departed has no level over the whole run (``pio_level_pct`` NaN, not
    "no PIO"); its level on the part it flew is ``pio_level_flown_pct``.
    """

    command: str
    rate: str
    columns: tuple[Column, ...] = ROVER_COLUMNS

    def flags(self, batch: Batch) -> Any:
        """The batch's ROVER flags, (n_ticks, 5, n) bool (four flags, then PIO); cached."""
        if ROVER_FLAGS not in batch.cache:
            batch.cache[ROVER_FLAGS] = None
            if batch.has(self.command, self.rate):
                from harness.scoring.rover import RoverStream

                rec = batch.record
                rover = RoverStream([s.rover for s in batch.specs], batch.n)
                cmd = rec.data[:, rec.signals.index(self.command), :]
                q = rec.data[:, rec.signals.index(self.rate), :]
                batch.cache[ROVER_FLAGS] = rover.update(rec.time_s, cmd, q)
        return batch.cache[ROVER_FLAGS]

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        from harness.scoring.rover import FLAG_NAMES, summarize_batch

        flags = self.flags(batch)
        if flags is None:
            return [{} for _ in batch.specs]
        rec = batch.record
        out = []
        for score, status in zip(summarize_batch(rec.time_s, flags, rec.n_valid), batch.status,
                                 strict=True):  # fmt: skip
            row: dict[str, Any] = {
                "pio_level_pct": score.pio_level_pct if status == "ok" else math.nan,
                "pio_level_flown_pct": score.pio_level_pct,
            }
            row |= {f"flag_{name}_pct": score.flags_pct[name] for name in FLAG_NAMES}
            row["pio_intervals"] = ";".join(f"{a:.3f}-{b:.3f}" for a, b in score.intervals)
            out.append(row)
        return out


@dataclass(frozen=True)
class TrackingScorer:
    """RMS attitude error and peak pitch rate (``harness.scoring.tracking``), and whether
    the run flew the task (its ``RunFacts.tracking_limit_deg``)."""

    command: str
    attitude: str
    rate: str
    columns: tuple[Column, ...] = TRACKING_COLUMNS

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        if not batch.has(self.command, self.attitude, self.rate):
            return [{} for _ in batch.specs]
        from harness.scoring.tracking import tracking_columns

        rec = batch.record
        rows = tuple(rec.signals.index(s) for s in (self.command, self.attitude, self.rate))
        out = tracking_columns(rec.data, rows, rec.n_valid)  # type: ignore[arg-type]
        for row, facts in zip(out, batch.facts, strict=True):
            if facts.tracking_limit_deg is not None:
                row["tracking_ok"] = bool(row["rms_theta_err_deg"] <= facts.tracking_limit_deg)
        return out


@dataclass(frozen=True)
class OscillationScorer:
    """Run-length-independent PIO measures: when ROVER first flags PIO and for how long
    (s), the pitch-rate envelope's growth rate (1/s) and, once it settles, its limit
    cycle (``harness.scoring.oscillation``)."""

    rover: RoverScorer
    columns: tuple[Column, ...] = OSCILLATION_COLUMNS

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        import numpy as np

        from harness.scoring.oscillation import envelope_growth_batch, flag_times
        from harness.scoring.rover import PIO

        flags = self.rover.flags(batch)
        if flags is None:
            return [{} for _ in batch.specs]
        rec = batch.record
        times = flag_times(flags[:, PIO, :], rec.dt_s, rec.n_valid)
        q = rec.data[:, rec.signals.index(self.rover.rate), :]
        breaks = [facts.command_steps_s for facts in batch.facts]
        summaries = envelope_growth_batch(q, rec.dt_s, rec.n_valid, member_breaks_s=breaks)
        first_s, total_s = (np.asarray(times[k]).tolist() for k in ("time_to_pio_s", "pio_time_s"))
        return [
            {
                "time_to_pio_s": first,
                "pio_time_s": total,
                "q_growth_rate_1_s": osc.q_growth_rate_1_s,
                "q_growth_window_start_s": osc.growth_window_start_s,
                "q_growth_window_end_s": osc.growth_window_end_s,
                "q_osc_freq_rad_s": osc.q_osc_freq_rad_s,
                "limit_cycle_q_pp_deg_s": osc.limit_cycle_q_amp_deg_s,
                "limit_cycle_freq_rad_s": osc.limit_cycle_freq_rad_s,
            }
            for first, total, osc in zip(first_s, total_s, summaries, strict=True)
        ]


@dataclass(frozen=True)
class ActuationScorer:
    """Elevator travel and time at its limits (``harness.scoring.actuation``), from the
    command and position signals and the limits the builder set (``RunFacts.actuator``);
    NaN for a run without them."""

    command: str
    position: str
    columns: tuple[Column, ...] = ACTUATION_COLUMNS

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        from harness.scoring.actuation import actuation_batch, no_actuation

        limits = [facts.actuator for facts in batch.facts]
        if not batch.has(self.command, self.position) or all(lim is None for lim in limits):
            return [no_actuation() for _ in batch.specs]
        rec = batch.record
        rows = (rec.signals.index(self.command), rec.signals.index(self.position))
        return actuation_batch(rec.data, rows, rec.n_valid, limits, rec.dt_s)


@dataclass(frozen=True)
class CriteriaScorer:
    """The PIO criteria and pilot-vehicle loop columns (``harness.scoring.criteria``) of
    runs whose builder gave a linear loop (``RunFacts.loop``).

    Computed once per distinct loop of the batch (runs that share ``loop.vehicle``): the
    attitude criteria and ``k_crit`` once, the gain-dependent columns per gain. NaN where a
    criterion has no answer (e.g. no pitch control at all)."""

    columns: tuple[Column, ...] = CRITERIA_COLUMNS

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        loops = [facts.loop for facts in batch.facts]
        if all(loop is None for loop in loops):
            return [{} for _ in batch.specs]
        from harness.scoring.criteria.pilot_vehicle import loop_columns_batch

        given = [loop for loop in loops if loop is not None]
        rows = iter(loop_columns_batch(given, names(self.columns)))
        return [next(rows) if loop is not None else {} for loop in loops]
