"""What the aircraft plants (linear 747, JSBSim 747) share: the ``aircraft:`` section,
the linear design behind them, the task and pilot at the front of the loop, and how
aircraft signals are drawn.

Stage 1 flies the linear model closed by the LQR servo; stage 2 uses the same closed
loop as M-MRAC's reference model, so both plants start from ``linear_design``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from harness.control.lqr import LQRConfig, Servo, design_servo
from harness.core.config import Section
from harness.core.memo import Memo, frozen_array
from harness.core.statespace import StateSpace
from harness.plants.linear.model import (
    AIRCRAFT_MODELS,
    LinearModel,
    aircraft_data,
    build_model,
    derivatives,
)
from harness.plants.pilot_fit import PILOT_FIT
from harness.plants.registry import Channel, PlantKind
from harness.scoring.scorer import RunFacts
from harness.scoring.scorers import (
    ActuationScorer,
    CriteriaScorer,
    OscillationScorer,
    RoverScorer,
    TrackingScorer,
)
from pilots.base import DiscretePilot, PilotBlock, discretise
from pilots.task import TaskSource

if TYPE_CHECKING:  # the criteria load only when a loop is built
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop, VehicleLoop

_ROVER = RoverScorer(command="pilot_cmd", rate="q_rad_s")  # normalised command, rad/s
AIRCRAFT_SCORERS = (
    _ROVER,
    TrackingScorer(command="theta_cmd_rad", attitude="theta_rad", rate="q_rad_s"),
    OscillationScorer(rover=_ROVER),
    CriteriaScorer(),
    ActuationScorer(command="elevator_cmd_rad", position="elevator_rad"),
    PILOT_FIT,  # piloted flights only
)
_RAD_TO_DEG = 180.0 / np.pi

# Bus signal -> entity; angles are drawn in degrees, the unit people read.
CHANNELS: dict[str, Channel] = {
    "theta_cmd_rad": Channel("pitch/theta_cmd", _RAD_TO_DEG, "deg"),
    "theta_rad": Channel("pitch/theta", _RAD_TO_DEG, "deg"),
    "theta_m_rad": Channel("pitch/theta_m", _RAD_TO_DEG, "deg"),
    "q_rad_s": Channel("rate/q", _RAD_TO_DEG, "deg/s"),
    "q_m_rad_s": Channel("rate/q_m", _RAD_TO_DEG, "deg/s"),
    "pilot_cmd": Channel("pilot/cmd", 1.0, "1"),
    "elevator_cmd_rad": Channel("elevator/cmd", _RAD_TO_DEG, "deg"),
    "elevator_rad": Channel("elevator/pos", _RAD_TO_DEG, "deg"),
    "du_m_s": Channel("state/du", 1.0, "m/s"),
    "w_m_s": Channel("state/w", 1.0, "m/s"),
    "h_m": Channel("state/h", 1.0, "m"),
    "alpha_rad": Channel("state/alpha", _RAD_TO_DEG, "deg"),
    "mach": Channel("state/mach", 1.0, "1"),
    "nz_g": Channel("state/nz", 1.0, "g"),
    "kr": Channel("mrac/kr", 1.0, "1"),
    **{f"kx_{i}": Channel(f"mrac/kx_{i}", 1.0, "1") for i in range(5)},
    "pitch_cmd_rad": Channel("lqr/pitch_cmd", _RAD_TO_DEG, "deg"),
}


class AircraftConfig(Section):
    """``aircraft:``: the linear model (stage 1 plant, stage 2 reference model)."""

    model: str = "b747-etkin"
    derivatives: dict[str, float] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _known(self) -> AircraftConfig:
        if self.model not in AIRCRAFT_MODELS:
            raise ValueError(f"unknown aircraft {self.model!r}; known: {list(AIRCRAFT_MODELS)}")
        derivatives(self.model, **self.derivatives)  # raises with the nearest name
        self.derivatives = dict(sorted(self.derivatives.items()))  # canonical: see run_id
        return self


class CriteriaConfig(Section):
    """``criteria:``: what the criteria would otherwise read from the controller (the
    response type, hence the bandwidth rule) and the aircraft's data file (the flight-phase
    category of the Levels). Unset: theirs."""

    response_type: Literal["attitude", "rate"] | None = None
    category: Literal["A", "B", "C"] | None = None


@dataclass(frozen=True)
class LinearDesign:
    """A run's linear model, its LQR servo, and the largest real part of the open- and
    closed-loop poles (1/s; > 0 is unstable).

    ``key``: what the design was computed from, ``(aircraft.key(), LQR key without
    k_stick_deg)``, for one from ``linear_designs`` (its arrays are then read-only: the
    process shares it between runs); None for one made otherwise (another airframe)."""

    model: LinearModel
    servo: Servo
    open_loop_max_real: float
    closed_loop_max_real: float
    key: tuple | None = field(default=None, compare=False)


# Distinct designs (and servo loops) a process remembers: paper_stage1 has 221, flown by
# 3 pilot models in 6 batches, each of which used to redesign its aircraft.
DESIGNS_KEPT = 4096
_DESIGNS: Memo[LinearDesign] = Memo(DESIGNS_KEPT)
_NOT_THE_DESIGN = frozenset({"kind", "k_stick_deg"})  # LQR fields design_servo ignores


def _design(aircraft: AircraftConfig, controller: LQRConfig, key: tuple) -> LinearDesign:
    model = build_model(aircraft.model, **aircraft.derivatives)
    servo = design_servo(model, controller)
    for a in (model.A, model.B, servo.K_x, servo.A_m, servo.B_m):
        frozen_array(a)
    return LinearDesign(
        model,
        servo,
        float(np.linalg.eigvals(model.A).real.max()),
        float(np.linalg.eigvals(servo.A_m).real.max()),
        key,
    )


def _lqr_of(spec: Any) -> LQRConfig:
    """The LQR fields of the run's controller (M-MRAC's reference model uses them too)."""
    if isinstance(spec.controller, LQRConfig):
        return spec.controller
    fields = set(LQRConfig.model_fields) - {"kind"}
    return LQRConfig(**spec.controller.model_dump(include=fields))


def linear_designs(specs: Sequence[Any]) -> list[LinearDesign]:
    """The linear design of each run from its ``aircraft`` and the LQR fields of its
    ``controller``: each distinct design is computed once per process (``DESIGNS_KEPT``
    remembered) and the same object is returned for every run that has it."""
    out = []
    for spec in specs:
        lqr = _lqr_of(spec)
        key = (spec.aircraft.key(), lqr.key(exclude=_NOT_THE_DESIGN))
        out.append(_DESIGNS.get(key, partial(_design, spec.aircraft, lqr, key)))
    return out


def linear_design(spec: Any) -> LinearDesign:
    """The run's linear design (``linear_designs`` of one run)."""
    return linear_designs([spec])[0]


def command_steps_s(spec: Any) -> tuple[float, ...]:
    """The times (s) at which the task steps its attitude command."""
    return tuple(float(t) for t, _ in spec.task.holds)


def pilot_blocks(specs: Sequence[Any]) -> tuple[TaskSource, PilotBlock]:
    """The task and the pilot of a batch (each distinct pilot discretised once)."""
    dt, n_ticks = specs[0].dt_s, specs[0].n_ticks
    done: dict[tuple, DiscretePilot] = {}
    pilots = []
    for s in specs:
        key = s.pilot.key()
        if key not in done:
            done[key] = discretise(s.pilot.coefficients(), s.pilot.gain, s.pilot.delay_s, dt)
        pilots.append(done[key])
    return TaskSource([s.task for s in specs], dt, n_ticks), PilotBlock(pilots)


_GAINS = frozenset({"gain", "gain_onset_factor", "gain_kcrit_factor"})


def aircraft_facts(
    specs: Sequence[Any],
    designs: Sequence[Any],
    actuator: Any,
    plant: Sequence[Any],
    airframe: tuple[LinearModel, float] | None = None,
) -> list[RunFacts]:
    """What an aircraft builder decided for each run: the actuator's limits as built,
    the pilot-vehicle loop (one ``VehicleLoop`` per distinct loop of the batch), the
    task's steps and tracking limit, and the plant's own typed decisions ``plant``.
    ``airframe``: ``(model, u0_m_s)`` of the plant that flies when the loop is to use it
    instead of the run's ``aircraft:`` model (JSBSim's linearisation)."""
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop

    vehicles: dict[tuple, VehicleLoop] = {}
    out = []
    for j, (spec, design) in enumerate(zip(specs, designs, strict=True)):
        key = (id(design), spec.actuator.key(), spec.controller.k_stick_deg,
               spec.pilot.key(exclude=_GAINS), spec.task.key(),
               None if spec.criteria is None else spec.criteria.key())  # fmt: skip
        if key not in vehicles:
            vehicles[key] = vehicle_loop(spec, design, airframe)
        out.append(
            RunFacts(
                actuator=actuator.limits(j),
                loop=PilotVehicleLoop(vehicles[key], float(spec.pilot.gain)),
                command_steps_s=command_steps_s(spec),
                tracking_limit_deg=float(spec.task.max_rms_err_deg),
                plant=plant[j],
            )
        )
    return out


# ---------------------------------------------------------------- linear pilot-vehicle loop


@dataclass(frozen=True, eq=False)
class ServoLoop:
    """The augmented aircraft (linear model, LQR servo, linear actuator) with the
    actuator's rate as an open input, and ``θ/p`` with the pilot out of the loop.

    Runs with one ``LinearDesign.key``, one ``actuator:`` section and one
    ``controller.k_stick_deg`` share one object per process (``servo_loop``), so what
    depends on it alone (the attitude criteria) can be computed once for all of them.

    Attributes
    ----------
    a : ndarray (6, 6)
        States ``X = [du, w, q, theta, de, z]``.
    b : ndarray (6, 2)
        Input columns: the actuator rate (rad/s) and the pitch command r (rad).
    rate_row : ndarray (6,)
        ``rate_row @ X`` is the rate the linear actuator asks for, ``(de_cmd - de) / tau``.
    k_stick_rad : float
        Pitch command per unit pilot command (rad).
    theta_per_cmd : StateSpace
        ``θ/p``: rad of attitude per unit pilot command (``theta_per_pilot_cmd``).
    """

    a: np.ndarray
    b: np.ndarray
    rate_row: np.ndarray
    k_stick_rad: float
    theta_per_cmd: StateSpace


_SERVO_LOOPS: Memo[ServoLoop] = Memo(DESIGNS_KEPT)


def servo_loop(spec: Any, design: LinearDesign) -> ServoLoop:
    """The run's ``ServoLoop`` on ``design.model`` (the airframe used): one object per
    ``(design.key, actuator.key(), k_stick_deg)`` in the process, arrays read-only; a
    design without a key (another airframe) gets a fresh one."""
    if design.key is None:
        return _servo_loop(design, spec.actuator.tau_s, spec.controller.k_stick_deg)
    key = (design.key, spec.actuator.key(), float(spec.controller.k_stick_deg))
    return _SERVO_LOOPS.get(
        key, partial(_servo_loop, design, spec.actuator.tau_s, spec.controller.k_stick_deg)
    )


def _servo_loop(design: LinearDesign, tau_s: float, k_stick_deg: float) -> ServoLoop:
    model, servo = design.model, design.servo
    tau = float(tau_s)
    a = np.zeros((6, 6))
    a[:4, :4] = model.A
    a[:4, 4] = model.B
    a[5, servo.track] = -1.0  # z' = r - tracked state
    b = np.zeros((6, 2))
    b[4, 0] = 1.0  # de' = actuator rate
    b[5, 1] = 1.0  # z' += r
    w_row = np.zeros(6)
    w_row[:4] = -servo.K_x / tau
    w_row[4] = -1.0 / tau
    w_row[5] = -servo.K_z / tau
    k_stick = float(np.radians(k_stick_deg))
    a_cl = a + np.outer(b[:, 0], w_row)  # the actuator moves at the rate it asks for
    b_p = b[:, 1:] * -k_stick  # r = -k_stick p
    c = np.zeros((1, 6))
    c[0, 3] = 1.0
    theta = StateSpace(a_cl, b_p, c, np.zeros((1, 1)))
    for m in (a, b, w_row, theta.A, theta.B, theta.C, theta.D):
        frozen_array(m)
    return ServoLoop(a, b, w_row, k_stick, theta)


def theta_per_pilot_cmd(spec: Any, design: LinearDesign | None = None) -> StateSpace:
    """``θ/p`` of the run's augmented aircraft (LQR servo, linear actuator, k_stick),
    pilot out of the loop: rad of attitude per unit pilot command (negative DC gain:
    positive p asks for nose-down). The object ``servo_loop`` shares."""
    design = design if design is not None else linear_design(spec)
    return servo_loop(spec, design).theta_per_cmd


def vehicle_loop(
    spec: Any,
    design: LinearDesign | None = None,
    airframe: tuple[LinearModel, float] | None = None,
) -> VehicleLoop:
    """The gain-free part of the run's pilot-vehicle loop (``harness.scoring.criteria``).

    ``airframe``: ``(model, u0_m_s)`` of a linear model of the aircraft other than the
    run's ``aircraft:`` one (JSBSim's linearisation for stage 2), closed by the run's LQR
    gains: ``criteria_model`` is then ``plant_linear``; a JSBSim run without it has the
    reference model's loop (``reference``).
    """
    from harness.scoring.criteria.vehicle_loop import VehicleLoop

    design = design if design is not None else linear_design(spec)
    data = aircraft_data(spec.aircraft.model)
    u0_m_s = float(data["flight_condition"]["u0_m_s"])
    if airframe is not None:
        design = replace(design, model=airframe[0], key=None)
        u0_m_s = airframe[1]
    hq = data["handling_qualities"]
    override = spec.criteria or CriteriaConfig()
    num, den = spec.pilot.coefficients().transfer_function()
    loop = servo_loop(spec, design)
    holds = [abs(theta_deg) for _, theta_deg in spec.task.holds] or [1.0]
    return VehicleLoop(
        theta_per_cmd=loop.theta_per_cmd,
        pilot_num=tuple(float(c) for c in num),
        pilot_den=tuple(float(c) for c in den),
        delay_s=float(spec.pilot.delay_s),
        servo_a=loop.a,
        servo_b=loop.b,
        rate_row=loop.rate_row,
        theta_index=3,
        k_stick_rad=loop.k_stick_rad,
        rate_limit_rad_s=float(np.radians(spec.actuator.rate_limit_deg_s)),
        command_amplitude_rad=float(np.radians(max(holds))),
        response_type=override.response_type or spec.controller.response_type,
        category=override.category or str(hq["category"]),
        aircraft_class=str(hq["class"]),
        airframe_a=design.model.A,
        u0_m_s=u0_m_s,
        criteria_model="plant_linear"
        if spec.plant.kind == "linear" or airframe is not None
        else "reference",
    )


def pilot_vehicle_loop(
    spec: Any, airframe: tuple[LinearModel, float] | None = None
) -> PilotVehicleLoop:
    """The run's pilot-vehicle loop for the criteria (``harness.scoring.criteria``);
    ``airframe`` as ``vehicle_loop``."""
    from harness.scoring.criteria.vehicle_loop import PilotVehicleLoop

    return PilotVehicleLoop(vehicle_loop(spec, None, airframe), float(spec.pilot.gain))


def aircraft_kind(**declaration: Any) -> PlantKind:
    """A ``PlantKind`` for an aircraft plant: what every aircraft plant declares the same
    way (channels, layout, the linear pilot-vehicle loop, the scorers of an aircraft:
    ROVER, tracking, oscillation, criteria, elevator actuation, the pilot identified from
    a piloted flight) plus ``declaration``
    (its ``scorers`` come after the aircraft ones)."""
    common: dict[str, Any] = {
        "channels": CHANNELS,
        "layout": "aircraft",
        "linear_loop": pilot_vehicle_loop,
        "scorers": AIRCRAFT_SCORERS + tuple(declaration.pop("scorers", ())),
    }
    return PlantKind(**(common | declaration))
