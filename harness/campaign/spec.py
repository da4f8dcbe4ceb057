"""One fully resolved run (``RunSpec``) and its stable id."""

from __future__ import annotations

import hashlib
import json
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Union

from pydantic import BaseModel, Discriminator, Field, Tag, field_validator, model_validator
from pydantic.fields import FieldInfo

from harness.control.actuator import ActuatorConfig
from harness.core.config import EvolvingSection, kind_of, located
from harness.plants.aircraft import AircraftConfig, CriteriaConfig
from harness.plants.piezo.config import ReferenceConfig
from harness.plants.registry import (
    DEFAULT_PLANT,
    on_register,
    plant_kind,
    plant_kinds,
    section_kind,
)
from harness.scoring.rover import RoverThresholds
from pilots.base import delay_steps
from pilots.config import PilotConfig
from pilots.stick import StickConfig
from pilots.task import TaskConfig

DEFAULT_DT_S = 1.0 / 120.0
LABELS = {"name", "scenario"}  # fields that label a run and never enter its id
# A run keeps every tick of every signal in memory (8 bytes x about 30 signals x ticks:
# 240 MB at this bound); 1e6 ticks is 2.3 h at 120 Hz or 100 s at 10 kHz.
MAX_TICKS = 1_000_000


def _tagged_union(sections: list[type[BaseModel]], default: str) -> Any:
    """``sections`` as a union chosen by each one's ``kind`` (missing: ``default``)."""
    unique = list({section_kind(s): s for s in sections}.items())
    if len(unique) == 1:
        return unique[0][1]
    members = tuple(Annotated[s, Tag(k)] for k, s in unique)
    return Annotated[Union[members], Discriminator(kind_of(default))]  # noqa: UP007


def _plant_sections() -> list[type[BaseModel]]:
    return [k.config for k in plant_kinds().values()]


def _controller_sections() -> list[type[BaseModel]]:
    return [c for k in plant_kinds().values() for c in k.controllers]


_DEFAULT = plant_kind(DEFAULT_PLANT)
if TYPE_CHECKING:
    PlantSection = Any
    ControllerSection = Any
else:
    PlantSection = _tagged_union(_plant_sections(), DEFAULT_PLANT)
    ControllerSection = _tagged_union(_controller_sections(), section_kind(_DEFAULT.controllers[0]))


class RunSpec(EvolvingSection):
    """Everything that decides one run. Identical specs give identical results."""

    name: str = ""
    scenario: str = Field("", description="the scenario's name, without sweep suffix")
    seed: int = Field(0, ge=0)
    dt_s: float = Field(DEFAULT_DT_S, gt=0, description="base step (s)")
    duration_s: float = Field(60.0, gt=0)
    # Factories, not instances: pydantic deep-copies a default instance on every run it
    # validates (half the time of expanding a campaign of a thousand runs).
    plant: PlantSection = Field(default_factory=_DEFAULT.config)
    aircraft: AircraftConfig = Field(default_factory=AircraftConfig)
    actuator: ActuatorConfig = Field(default_factory=ActuatorConfig)
    controller: ControllerSection = Field(default_factory=_DEFAULT.controllers[0])
    pilot: PilotConfig = Field(default_factory=PilotConfig)
    task: TaskConfig = Field(default_factory=TaskConfig)
    rover: RoverThresholds = Field(default_factory=RoverThresholds)
    reference: ReferenceConfig = Field(default_factory=ReferenceConfig)
    criteria: CriteriaConfig | None = None  # overrides of the criteria (plants/aircraft.py)
    stick: StickConfig | None = Field(None, description="a piloted flight's stick (harness fly)")
    added_fields: ClassVar[tuple[str, ...]] = ("criteria", "stick")

    @field_validator("dt_s")
    @classmethod
    def _dt(cls, dt: float) -> float:
        if dt > 1.0:
            raise ValueError(f"dt_s is the base step in seconds; {dt} s is too coarse (<= 1)")
        return dt

    @model_validator(mode="after")
    def _controller_fits_plant(self) -> RunSpec:
        allowed = plant_kind(self.plant.kind).controller_kinds()
        if self.controller.kind not in allowed:
            raise ValueError(
                f"controller.kind {self.controller.kind!r} cannot fly plant.kind "
                f"{self.plant.kind!r}; allowed: {', '.join(allowed)}"
            )
        return self

    @model_validator(mode="after")
    def _gain_factor_fits_plant(self) -> RunSpec:
        """A gain factor needs what it is a multiple of: a ROVER score to search the onset
        in, a linear model for k_crit (refused at load, not after the store is made)."""
        kind = plant_kind(self.plant.kind)
        if self.pilot.gain_onset_factor is not None and kind.rover is None:
            raise located(("pilot", "gain_onset_factor"), f"plant.kind {self.plant.kind!r} "
                          "has no ROVER score, so it has no PIO onset to multiply; give "
                          "pilot.gain instead")  # fmt: skip
        if self.pilot.gain_kcrit_factor is not None and kind.linear_loop is None:
            raise located(("pilot", "gain_kcrit_factor"), f"plant.kind {self.plant.kind!r} "
                          "has no linear model, so it has no k_crit to multiply; give "
                          "pilot.gain instead")  # fmt: skip
        return self

    @model_validator(mode="after")
    def _ticks(self) -> RunSpec:
        ticks = self.duration_s / self.dt_s
        if round(ticks) < 1:
            raise located(("duration_s",), f"{self.duration_s} s is shorter than one step "
                          f"(dt_s = {self.dt_s} s): nothing would fly")  # fmt: skip
        if ticks > MAX_TICKS:
            raise located(("duration_s",), f"duration_s / dt_s = {ticks:.3g} steps is more "
                          f"than {MAX_TICKS} (a run holds every step in memory): shorten "
                          "duration_s or raise dt_s")  # fmt: skip
        return self

    @model_validator(mode="after")
    def _delay(self) -> RunSpec:
        try:
            delay_steps(self.pilot.delay_s, self.dt_s)
        except Exception as exc:
            raise located(("pilot", "delay_s"), str(exc)) from None
        return self

    @property
    def n_ticks(self) -> int:
        return round(self.duration_s / self.dt_s)

    def run_id(self) -> str:
        """Stable id from the parameters (name and scenario are labels, not parameters).

        Fields serialise in declaration order and the one free-form mapping
        (``aircraft.derivatives``) is sorted on validation, so the JSON is canonical.
        """
        payload = self.model_dump_json(exclude=LABELS)
        return hashlib.sha256(payload.encode()).hexdigest()[:12]


def flat_params(spec: RunSpec) -> dict[str, Any]:
    """Dotted-path parameters for the results table (lists as JSON text); sections the
    run's plant does not use are left out."""
    out: dict[str, Any] = {}

    def walk(prefix: str, value: dict[str, Any]) -> None:  # prefix: "" or "section."
        for k, v in value.items():
            if isinstance(v, dict):
                walk(f"{prefix}{k}.", v)
            elif isinstance(v, list | tuple):
                out[f"{prefix}{k}"] = json.dumps(v)
            else:
                out[f"{prefix}{k}"] = v

    data = spec.model_dump(exclude=set(plant_kind(spec.plant.kind).unused_sections))
    if data.get("stick") is not None:  # a flown history is the run's data, not a column
        data["stick"].pop("recorded_cmd", None)
    walk("", data)
    return out


def _rebuild() -> None:
    """A plant registered after import (a plugin) joins the ``plant:`` and
    ``controller:`` unions: the two fields get new types and the schema is rebuilt."""
    global PlantSection, ControllerSection
    PlantSection = _tagged_union(_plant_sections(), DEFAULT_PLANT)
    ControllerSection = _tagged_union(_controller_sections(), section_kind(_DEFAULT.controllers[0]))
    fields = RunSpec.__pydantic_fields__
    for name, union in (("plant", PlantSection), ("controller", ControllerSection)):
        old = fields[name]
        default = Field(default_factory=old.default_factory) if old.default_factory else old.default
        fields[name] = FieldInfo.from_annotated_attribute(union, default)
    RunSpec.model_rebuild(force=True)


on_register(_rebuild)
