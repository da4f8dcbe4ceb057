"""Which runs share a batch, and how a batch is built: the plant kind's own builder.

Runs whose specs share a *structure* (plant section, controller kind, step, length) are
built as one batch: every block holds one member per run (pilots of different models
too: ``PilotBlock``). The builder, its
batching rule and its extra columns are the plant's declaration
(``harness.plants.registry``); nothing here names a plant.
"""

from __future__ import annotations

from dataclasses import replace

from harness.campaign.spec import RunSpec
from harness.core.errors import UserError
from harness.core.simulation import Block, Simulation
from harness.plants.registry import Built, PlantKind, plant_kind
from pilots.stick import COMMAND_SIGNAL, RecordedStick


def structure_key(spec: RunSpec) -> tuple:
    """Runs with equal keys can be simulated as members of one batch."""
    return (
        spec.plant.key(),
        spec.controller.kind,
        getattr(spec.controller, "track", None),
        spec.dt_s,
        spec.n_ticks,
        spec.stick is not None and spec.stick.recorded_cmd is not None,
    )


def plant_of(spec: RunSpec) -> PlantKind:
    """The declaration of the run's plant kind."""
    return plant_kind(spec.plant.kind)


def build(specs: list[RunSpec]) -> Built:
    """Wire runs of one structure into one simulation, with what the plant's builder
    decided for each run; runs with a recorded stick (``stick.recorded_cmd``, a piloted
    flight) fly it instead of their pilot model."""
    built = plant_of(specs[0]).build(specs)
    histories = [s.stick.recorded_cmd for s in specs if s.stick is not None]
    recorded = [h for h in histories if h is not None]
    if recorded:  # all or none of a batch (structure_key)
        stick = RecordedStick(recorded, specs[0].dt_s, specs[0].n_ticks)
        built = replace(built, simulation=with_block(built.simulation, COMMAND_SIGNAL, stick))
    return built


def with_block(sim: Simulation, signal: str, block: Block) -> Simulation:
    """``sim`` with the block that writes ``signal`` replaced by ``block`` (same outputs)."""
    old = [b for b in sim.blocks if signal in b.outputs]
    if not old:
        raise UserError(f"this plant's loop has no {signal!r} signal to fly a stick on")
    if tuple(old[0].outputs) != tuple(block.outputs):
        raise UserError(f"{type(block).__name__} writes {block.outputs}, the loop's "
                        f"{type(old[0]).__name__} writes {old[0].outputs}")  # fmt: skip
    return Simulation([block if b is old[0] else b for b in sim.blocks], sim.dt_s)
