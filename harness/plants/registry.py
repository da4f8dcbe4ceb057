"""The plant registry: everything the harness needs to know about a plant kind.

A plant is one folder under ``harness/plants/`` (or any package of a user's) plus one
registration: a ``PlantKind`` passed to ``register_plant``. The declaration says which
``plant:`` section selects it, which controllers may fly it, how its runs are wired and
scored, where it leaves its envelope, which signals ROVER and the tracking metrics read,
how its signals are drawn in a recording and which report sections describe it. Nothing
outside the plant's folder names the plant.

Built-in plants are listed in ``BUILTIN``; other packages add theirs through the
``harness.plants`` entry-point group (the entry point names a module whose import
registers the plant), or by importing such a module from a campaign's ``plugins:``.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel

from harness.core.errors import UserError
from harness.core.simulation import Simulation
from harness.scoring.columns import Column
from harness.scoring.scorer import RunFacts, Scorer, columns_of
from harness.scoring.scorers import RoverScorer

if TYPE_CHECKING:  # the criteria (scipy.optimize) load only when a loop is built
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop

BUILTIN = ("harness.plants.linear.kind", "harness.plants.jsbsim.kind", "harness.plants.piezo.kind")
ENTRY_POINT_GROUP = "harness.plants"
DEFAULT_PLANT = "linear"
AIRCRAFT_SUMMARY = ("pio_level_pct", "rms_theta_err_deg", "max_abs_q_deg_s")


@dataclass(frozen=True)
class Channel:
    """Where a bus signal is drawn in a recording: entity path, factor from bus units
    (SI) to the unit shown, and that unit."""

    path: str
    scale: float
    unit: str


@dataclass(frozen=True)
class Built:
    """What a plant's builder returns: the wired simulation and, per run, what it
    decided (actuator limits, linear loop, the plant's own design), for the scorers."""

    simulation: Simulation
    facts: list[RunFacts]


# The report sections the report layer implements (``harness.outputs.report.sections``;
# a test checks the two agree). A plant names its sections from these; a name not here
# fails when the plant registers.
REPORT_SECTIONS = frozenset({"stage1", "stage2", "piezo"})


@dataclass(frozen=True)
class PlantKind:
    """One plant kind's declaration.

    Parameters
    ----------
    name : str
        The ``plant.kind`` value that selects it.
    config : type of pydantic model
        The ``plant:`` section (a pydantic model with a ``kind`` literal field).
    controllers : tuple of pydantic model types
        The ``controller:`` sections allowed on this plant (each with a ``kind`` field).
    build : callable ``(specs) -> Built``
        Wires the runs (all of one structure when ``batchable``) into one simulation and
        says what it decided for each run (``RunFacts``).
    batchable : bool
        Whether runs of one structure can share a batch.
    scorers : tuple of Scorer
        What turns a flown batch into result columns (``harness.scoring.scorer``); each
        declares its columns, so the plant's columns are known before anything flies.
    bounds : callable ``(specs) -> {signal: limits}``, optional
        Envelope: per signal, the largest allowed ``|value|`` per member (bus units).
        A run that exceeds one, or has a non-finite value in any signal, ends diverged.
    unused_sections : frozenset of str
        Run sections this plant ignores (left out of its results table).
    channels : mapping signal -> Channel
        How the plant's signals (and its controllers') are drawn in a recording.
    layout : str
        The recording layout family (``outputs.blueprint``): ``"aircraft"`` or ``"piezo"``.
    report : tuple of str
        The report sections of its runs, from ``REPORT_SECTIONS`` (checked on registration).
    linear_loop : callable ``(spec) -> PilotVehicleLoop``, optional
        The run's pilot-vehicle loop as linear models, for the onset search and the
        ``criteria`` command (the builder gives the same loop in ``RunFacts.loop``);
        None: the plant has no linear model.
    summary_columns : tuple of str
        The result columns that sum a run up, in the run tables of the summary and the
        report (default: PIO level, RMS θ error, max |q|).
    """

    name: str
    config: type[BaseModel]
    controllers: tuple[type[BaseModel], ...]
    build: Callable[[Sequence[Any]], Built]
    batchable: bool = True
    scorers: tuple[Scorer, ...] = ()
    bounds: Callable[[Sequence[Any]], dict[str, np.ndarray]] | None = None
    unused_sections: frozenset[str] = frozenset()
    channels: Mapping[str, Channel] = field(default_factory=dict)
    layout: str = "aircraft"
    report: tuple[str, ...] = ()
    linear_loop: Callable[[Any], PilotVehicleLoop] | None = None
    summary_columns: tuple[str, ...] = AIRCRAFT_SUMMARY

    def __post_init__(self) -> None:
        unknown = [r for r in self.report if r not in REPORT_SECTIONS]
        if unknown:
            raise ValueError(
                f"plant {self.name!r}: unknown report section(s) {unknown}; known: "
                f"{sorted(REPORT_SECTIONS)}"
            )

    def controller_kinds(self) -> tuple[str, ...]:
        """The ``controller.kind`` values allowed on this plant."""
        return tuple(section_kind(c) for c in self.controllers)

    @property
    def columns(self) -> tuple[Column, ...]:
        """Every result column its scorers declare, in order."""
        return columns_of(self.scorers)

    @property
    def rover(self) -> RoverScorer | None:
        """Its ROVER scorer (None: its runs get no ROVER score)."""
        return next((s for s in self.scorers if isinstance(s, RoverScorer)), None)


def summary_columns(kinds: Sequence[str]) -> list[str]:
    """The summary columns of the plant kinds (unknown kinds: the aircraft ones), each
    once, in order."""
    known = plant_kinds()
    cols = [
        c for k in kinds for c in (known[k].summary_columns if k in known else AIRCRAFT_SUMMARY)
    ]
    return list(dict.fromkeys(cols or AIRCRAFT_SUMMARY))


_PLANTS: dict[str, PlantKind] = {}
_LISTENERS: list[Callable[[], None]] = []
_loaded = False


def section_kind(section: type[BaseModel]) -> str:
    """The default of a section's ``kind`` field (its tag in the campaign file)."""
    return str(section.model_fields["kind"].default)


def register_plant(kind: PlantKind) -> PlantKind:
    """Add (or replace) a plant kind; listeners (the run schema) are told."""
    _PLANTS[kind.name] = kind
    for listener in _LISTENERS:
        listener()
    return kind


def unregister_plant(name: str) -> None:
    """Remove a plant kind added with ``register_plant`` (tests, interactive use)."""
    _PLANTS.pop(name, None)
    for listener in _LISTENERS:
        listener()


def on_register(listener: Callable[[], None]) -> None:
    """Call ``listener()`` after every later registration."""
    _LISTENERS.append(listener)


def plant_kinds() -> dict[str, PlantKind]:
    """Every registered plant kind, built-ins and entry points loaded on first use."""
    global _loaded
    if not _loaded:
        _loaded = True
        for module in BUILTIN:
            importlib.import_module(module)
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            importlib.import_module(ep.value.split(":")[0])
    return dict(_PLANTS)


def plant_kind(name: str) -> PlantKind:
    """The plant kind ``name``; a clear error with the nearest name otherwise."""
    kinds = plant_kinds()
    if name not in kinds:
        near = difflib.get_close_matches(name, kinds, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise UserError(f"unknown plant kind {name!r}{hint}; known: {', '.join(sorted(kinds))}")
    return kinds[name]
