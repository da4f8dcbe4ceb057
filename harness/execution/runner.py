"""Fly run specs (batched where the plant allows) and turn records into result rows."""

from __future__ import annotations

import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.campaign.spec import RunSpec, flat_params
from harness.core.errors import TrimError, UserError
from harness.core.kernels import first_violation
from harness.core.simulation import Record, Simulation
from harness.execution.build import build, plant_of, structure_key
from harness.plants.registry import Built, Channel
from harness.scoring.columns import names
from harness.scoring.outcome import outcome_columns
from harness.scoring.rover import PIO
from harness.scoring.scorer import Batch, check_declared
from harness.scoring.scorers import ROVER_FLAGS

MAX_BATCH = 256  # members per batch: bounds the record's memory (~160 MB at 60 s)


@dataclass
class Outcome:
    """One finished run: its record (None if it failed before flying) and its row."""

    spec: RunSpec
    record: Record | None
    rover_flags: np.ndarray | None  # (n_valid, 5): the four flags, then the PIO signal
    row: dict[str, Any]

    @property
    def status(self) -> str:
        return self.row["status"]


def fly(spec: RunSpec) -> Outcome:
    """Fly one run."""
    return fly_batch([spec])[0]


def fly_batch(
    specs: list[RunSpec], max_batch: int = MAX_BATCH, columns: frozenset[str] | None = None
) -> list[Outcome]:
    """Fly runs, sharing one batch between runs of the same structure; keeps order.

    ``columns``: score only with the scorers that produce one of these (the onset search
    needs the ROVER level, not the criteria); default every scorer of the plant.
    """
    outcomes: dict[int, Outcome] = {}
    for done in fly_batches(specs, max_batch, columns=columns):
        outcomes.update(done)
    return [outcomes[i] for i in range(len(specs))]


def fly_batches(
    specs: list[RunSpec],
    max_batch: int = MAX_BATCH,
    reuse_records: bool = False,
    columns: frozenset[str] | None = None,
) -> Iterator[list[tuple[int, Outcome]]]:
    """Fly runs batch by batch, yielding ``(index in specs, outcome)`` per finished batch.

    With ``reuse_records`` every batch records into one buffer, so fresh memory is not
    paged in for each batch (on a VM that costs as much as the simulation); an outcome's
    ``record`` and ``rover_flags`` are then valid only until the next batch is yielded.
    """
    buffer = RecordBuffer() if reuse_records else None
    for indices in batches(specs, max_batch):
        group = [specs[i] for i in indices]
        yield list(zip(indices, _fly_group(group, buffer, columns), strict=True))


class RecordBuffer:
    """One growing float64 buffer handed out as the record array of each batch."""

    def __init__(self) -> None:
        self._flat = np.empty(0)

    def get(self, shape: tuple[int, ...]) -> np.ndarray:
        size = int(np.prod(shape))
        if self._flat.size < size:
            self._flat = np.empty(size)
        return self._flat[:size].reshape(shape)


def batches(specs: list[RunSpec], max_batch: int = MAX_BATCH) -> Iterator[list[int]]:
    """Indices of runs that can share a batch, in chunks of at most ``max_batch``; runs
    of one loop stay next to each other (``loop_mates_together``)."""
    groups: dict[tuple, list[int]] = {}
    for i, spec in enumerate(specs):
        batchable = plant_of(spec).batchable
        key = structure_key(spec) if batchable else ("single", i)
        groups.setdefault(key, []).append(i)
    for members in groups.values():
        members = loop_mates_together(specs, members)
        for start in range(0, len(members), max_batch):
            yield members[start : start + max_batch]


# What runs of one aircraft may differ in (their pilots), and what runs of one linear
# loop may differ in (the pilot's gain): the criteria compute what depends on the
# aircraft once for its runs and the loop's results once per loop in a batch, so a
# campaign's runs of an aircraft should share one batch.
_NOT_THE_AIRCRAFT: Any = {"name": True, "scenario": True, "seed": True, "pilot": True}
_GAINS = frozenset({"gain", "gain_onset_factor", "gain_kcrit_factor"})


def loop_mates_together(specs: list[RunSpec], members: list[int]) -> list[int]:
    """``members`` reordered so that runs of one aircraft are adjacent, and among them
    runs that differ only in name, seed and pilot gain (in order of first appearance):
    cut into batches or tasks, they still share one batch, so their linear loop is
    analysed once and their aircraft's criteria are computed once. A run's results do
    not depend on its batch-mates."""
    if len(members) <= 1:
        return members
    aircraft: dict[str, dict[tuple, list[int]]] = {}
    for i in members:
        family = aircraft.setdefault(specs[i].model_dump_json(exclude=_NOT_THE_AIRCRAFT), {})
        family.setdefault(specs[i].pilot.key(exclude=_GAINS), []).append(i)  # one loop
    return [i for family in aircraft.values() for mates in family.values() for i in mates]


def _fly_group(
    specs: list[RunSpec],
    buffer: RecordBuffer | None = None,
    columns: frozenset[str] | None = None,
) -> list[Outcome]:
    start = time.perf_counter()
    try:
        built = build(specs)
        sim = built.simulation
        envelope = Envelope(specs, sim)
        n_ticks = specs[0].n_ticks
        out = buffer.get((n_ticks, len(sim.signals), sim.n)) if buffer is not None else None
        record = sim.run(n_ticks, seeds=[s.seed for s in specs], out=out)
        envelope.truncate(record)
    except Exception as exc:
        if len(specs) > 1:  # isolate the run that fails; the others still fly
            return [o for s in specs for o in _fly_group([s], buffer, columns)]
        return [_failed(specs[0], exc, time.perf_counter() - start)]
    wall_s = (time.perf_counter() - start) / len(specs)
    return score_batch(specs, built, record, envelope, wall_s, columns)


def _failed(spec: RunSpec, exc: Exception, wall_s: float) -> Outcome:
    if isinstance(exc, UserError):
        reason = str(exc)
        status = "diverged" if isinstance(exc, TrimError) else "failed"
    else:
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        reason = f"{type(exc).__name__}: {exc} ({frame.filename.rsplit('/', 1)[-1]}:{frame.lineno})"
        status = "failed"
    row = base_row(spec) | {"status": status, "reason": reason, "wall_time_s": wall_s}
    return Outcome(spec, None, None, row | outcome_columns(row))


class Envelope:
    """Where each member of a batch left its envelope: non-finite values anywhere, or a
    signal beyond the bounds its plant declares (``PlantKind.bounds``).

    Checked on the record after the loop, so the loop itself stays lean; members are
    independent, so one that diverges does not disturb the others.
    """

    def __init__(self, specs: list[RunSpec], sim: Simulation) -> None:
        plant = plant_of(specs[0])
        bounds = plant.bounds(specs) if plant.bounds is not None else {}
        self.channels = plant.channels
        self.names = [name for name in bounds if name in sim.signals]
        self.rows = [sim.signals.index(name) for name in self.names]
        self.limits = (
            np.array([bounds[name] for name in self.names], dtype=float)
            if self.names
            else np.zeros((0, len(specs)))
        )

    def truncate(self, record: Record) -> None:
        """Shorten ``record.n_valid`` to end at each member's first violation.

        A plant with bounds has a NaN anywhere reach its bounded signals within a tick,
        so those rows are enough; other plants check every signal for non-finite values.
        """
        if self.rows:
            rows, limits = np.array(self.rows), self.limits
        else:
            rows = np.arange(len(record.signals))
            limits = np.full((len(rows), record.data.shape[2]), np.inf)
        first_violation(record.data, rows, limits, record.n_valid)

    def reason(self, record: Record, member: int) -> str:
        k = int(record.n_valid[member]) - 1
        bus = record.data[k, :, member]
        t = k * record.dt_s
        if not np.isfinite(bus).all():
            bad = [s for s, v in zip(record.signals, bus, strict=True) if not np.isfinite(v)]
            return f"non-finite {', '.join(bad)} at t = {t:.3f} s"
        for name, row, lim in zip(self.names, self.rows, self.limits[:, member], strict=True):
            if abs(bus[row]) > lim:
                ch = self.channels.get(name, Channel(name, 1.0, ""))
                label, unit = ch.path.rsplit("/", 1)[-1], ch.unit
                return (
                    f"|{label}| = {abs(bus[row]) * ch.scale:.4g} {unit} above limit "
                    f"{lim * ch.scale:.4g} {unit} at t = {t:.3f} s"
                )
        return f"stopped at t = {t:.3f} s"


def score_batch(
    specs: list[RunSpec],
    built: Built,
    record: Record,
    envelope: Envelope,
    wall_s: float,
    columns: frozenset[str] | None = None,
) -> list[Outcome]:
    """Status of every member of a batch, then the columns of its plant's scorers (those
    that produce one of ``columns``, if given)."""
    plant = plant_of(specs[0])
    rows: list[dict[str, Any]] = []
    status: list[str] = []
    for j, spec in enumerate(specs):
        n = int(record.n_valid[j])
        row: dict[str, Any] = base_row(spec) | {
            "wall_time_s": wall_s,
            "duration_flown_s": n * record.dt_s,
        }
        if record.failure is not None:
            row |= {"status": "diverged", "reason": f"{record.failure}"}
        elif n < spec.n_ticks:
            row |= {"status": "diverged", "reason": envelope.reason(record, j)}
        else:
            row |= {"status": "ok", "reason": ""}
        rows.append(row)
        status.append(row["status"])
    batch = Batch(specs, record, built.facts, status)
    for scorer in plant.scorers:
        if columns is not None and not columns & set(names(scorer.columns)):
            continue
        scored = scorer.score(batch)
        check_declared(scorer, scored, len(specs))
        for row, values in zip(rows, scored, strict=True):
            row |= values
    flags = batch.cache.get(ROVER_FLAGS)
    outcomes = []
    for j, (spec, row) in enumerate(zip(specs, rows, strict=True)):
        row |= outcome_columns(row)  # from status and the scored columns
        member_flags = None if flags is None else flags[: record.n_valid[j], :, j]
        outcomes.append(Outcome(spec, batch.member(j), member_flags, row))
    return outcomes


def base_row(spec: RunSpec) -> dict[str, Any]:
    """Identity and parameters of a run (the columns every row has)."""
    return {"run_id": spec.run_id(), **flat_params(spec)}


__all__ = ["PIO", "Outcome", "batches", "fly", "fly_batch"]
