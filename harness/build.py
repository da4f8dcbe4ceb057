"""From run specs to a wired ``Simulation``: one builder per plant kind.

Runs whose specs share a *structure* (plant kind, pilot model, controller kind, step,
length) are built as one batch: every block holds one member per run. To add a plant,
write a builder ``(specs) -> Simulation`` and register it in ``BUILDERS`` with whether
its runs can share a batch.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from harness.actuator import Actuator
from harness.core import Simulation
from harness.linear747 import build_model
from harness.linear_plant import LinearPlant
from harness.lqr import ServoBlock, design_servo
from harness.spec import RunSpec
from harness.task import TaskSource
from pilots.base import PilotBlock, discretise


@dataclass(frozen=True)
class Builder:
    """How to build runs of one plant kind."""

    build: Callable[[list[RunSpec]], Simulation]
    batchable: bool


def structure_key(spec: RunSpec) -> tuple:
    """Runs with equal keys can be simulated as members of one batch."""
    return (
        spec.plant.kind,
        spec.pilot.model,
        spec.controller.kind,
        getattr(spec.controller, "track", None),
        spec.dt_s,
        spec.n_ticks,
    )


def pilot_blocks(specs: list[RunSpec]) -> tuple[TaskSource, PilotBlock]:
    """The task and the pilot of a batch."""
    dt, n_ticks = specs[0].dt_s, specs[0].n_ticks
    pilots = [
        discretise(s.pilot.coefficients(), s.pilot.gain, s.pilot.delay_s, s.dt_s) for s in specs
    ]
    return TaskSource([s.task for s in specs], dt, n_ticks), PilotBlock(pilots)


def build_linear(specs: list[RunSpec]) -> Simulation:
    """Stage 1: task → pilot → LQR servo → actuator → linear 747."""
    dt = specs[0].dt_s
    task, pilot = pilot_blocks(specs)
    models = [build_model(s.aircraft.model, **s.aircraft.derivatives) for s in specs]
    servos = [design_servo(m, s.controller) for m, s in zip(models, specs, strict=True)]
    blocks = [
        task,
        pilot,
        ServoBlock(servos, [s.controller.k_stick_deg for s in specs], dt),
        Actuator([s.actuator for s in specs], dt),
        LinearPlant(models, dt),
    ]
    return Simulation(blocks, dt)


def build_jsbsim(specs: list[RunSpec]) -> Simulation:
    """Stage 2: JSBSim under M-MRAC (or fixed LQR gains); one run per simulation."""
    from harness.build_jsbsim import build_jsbsim as build

    return build(specs)


BUILDERS: dict[str, Builder] = {
    "linear": Builder(build_linear, batchable=True),
    "jsbsim": Builder(build_jsbsim, batchable=False),
}
