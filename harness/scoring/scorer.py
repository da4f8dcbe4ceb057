"""Scorers: what turns a flown batch into result columns.

A scorer declares the columns it produces (``harness.scoring.columns.Column``: name,
unit, meaning; the one place a column is declared) and computes them for every member
of a batch at once. A plant lists its scorers (``PlantKind.scorers``); the runner
applies them in order and merges their columns into each run's row. Adding a column is
adding it to one scorer.

Scorers read a :class:`Batch`: the runs' specs, their record, what the builder decided
for each run (:class:`RunFacts`, typed) and each run's status. Scorers that need another
scorer's intermediate result (the ROVER flags) ask that scorer for it; the batch caches
it, so it is computed once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

from harness.scoring.columns import Column

if TYPE_CHECKING:
    from harness.core.simulation import Record
    from harness.scoring.actuation import ActuatorLimits
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop


@dataclass(frozen=True)
class RunFacts:
    """What a plant's builder decided for one run, for scorers and reports to read.

    Attributes
    ----------
    actuator : ActuatorLimits, optional
        The elevator's position limits (rad, absolute) and rate limit (rad/s) as built.
    loop : PilotVehicleLoop, optional
        The run's pilot-vehicle loop as linear models (criteria); runs of one batch with
        the same aircraft, actuator, controller and pilot structure share one
        ``loop.vehicle`` object, so loop-dependent results are computed once for them.
    command_steps_s : tuple of float, optional
        When the task steps its command (s); the oscillation fit restarts there.
    tracking_limit_deg : float, optional
        RMS attitude error (deg) above which the run does not fly the task.
    plant : object, optional
        The plant's own typed decisions (its design, trim), read by its own scorers.
    """

    actuator: ActuatorLimits | None = None
    loop: PilotVehicleLoop | None = None
    command_steps_s: tuple[float, ...] | None = None
    tracking_limit_deg: float | None = None
    plant: Any = None


@dataclass
class Batch:
    """A flown batch as scorers see it.

    Attributes
    ----------
    specs : sequence of RunSpec
        One per member.
    record : Record
        The batch's record (``n_valid`` per member ends at a departure).
    facts : sequence of RunFacts
        What the builder decided, one per member.
    status : list of str
        ``"ok"`` or ``"diverged"`` per member.
    cache : dict
        Intermediate results scorers share within the batch (e.g. ROVER flags).
    """

    specs: Sequence[Any]
    record: Record
    facts: Sequence[RunFacts]
    status: list[str]
    cache: dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of members."""
        return len(self.specs)

    def member(self, j: int) -> Record:
        """Member ``j``'s record, truncated to its valid ticks."""
        key = f"member:{j}"
        if key not in self.cache:
            self.cache[key] = self.record.member(j)
        return self.cache[key]

    def has(self, *signals: str) -> bool:
        """Whether every named signal is on the record."""
        return set(signals) <= set(self.record.signals)


class Scorer(Protocol):
    """Computes its declared columns for every member of a batch."""

    @property
    def columns(self) -> tuple[Column, ...]:
        """The columns it produces (the one place they are declared)."""
        ...

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        """One dict of (some of) ``columns`` per member, in member order."""
        ...


@dataclass(frozen=True)
class PerRun:
    """A scorer from a function of one run: ``fn(spec, facts, member_record) -> dict``.

    Applied to members that flew at least one tick; ``fn`` returns only columns of
    ``columns`` (a run has only the columns that apply to it).
    """

    columns: tuple[Column, ...]
    fn: Callable[[Any, RunFacts, Record], dict[str, Any]]

    def score(self, batch: Batch) -> list[dict[str, Any]]:
        out: list[dict[str, Any]] = []
        for j, (spec, facts) in enumerate(zip(batch.specs, batch.facts, strict=True)):
            out.append(self.fn(spec, facts, batch.member(j)) if batch.record.n_valid[j] else {})
        return out


def columns_of(scorers: Sequence[Scorer]) -> tuple[Column, ...]:
    """Every column the scorers declare, in order, each once (by name)."""
    seen: dict[str, Column] = {}
    for scorer in scorers:
        for column in scorer.columns:
            seen.setdefault(column.name, column)
    return tuple(seen.values())


def check_declared(scorer: Scorer, rows: list[dict[str, Any]], n: int) -> None:
    """A scorer returns one row per member with only columns it declares."""
    if len(rows) != n:
        raise RuntimeError(f"{type(scorer).__name__} returned {len(rows)} rows for {n} runs")
    declared = {c.name for c in scorer.columns}
    for row in rows:
        extra = set(row) - declared
        if extra:
            raise RuntimeError(f"{type(scorer).__name__} returned undeclared {sorted(extra)}")
