"""Stage 2 wiring: task → pilot → M-MRAC (or fixed LQR gains) → actuator → JSBSim.

The reference model and the initial gains come from the linear model of the run's
``aircraft:`` section (possibly altered derivatives); the elevator trim and the
actuator's centre come from JSBSim's own trim at the ``plant:`` condition, and the
actuator's position limits from the aircraft's own FCS (``fcs.elevator_map``), so the
surface is never commanded where JSBSim would clip it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.control.actuator import Actuator, ActuatorConfig
from harness.control.lqr import Servo, ServoBlock
from harness.control.mmrac import ActuatorModel, MMRACBlock, MMRACConfig, design_mmrac
from harness.core.simulation import Block, Record, Simulation
from harness.core.statespace import zoh_matrices
from harness.plants.aircraft import LinearDesign, aircraft_facts, linear_design, pilot_blocks
from harness.plants.jsbsim.fcs import elevator_map
from harness.plants.jsbsim.linearise import plant_linear_model
from harness.plants.jsbsim.plant import JSBSimPlant
from harness.plants.registry import Built
from harness.scoring.scorer import RunFacts


def fcs_range_rad(model: str) -> tuple[float, float]:
    """The elevator range JSBSim's FCS can make (rad), read from the aircraft's XML."""
    emap = elevator_map(model)
    return emap.min_rad, emap.max_rad


def actuator_model(
    config: ActuatorConfig, dt_s: float, lo_rad: float, hi_rad: float
) -> ActuatorModel:
    """What M-MRAC's saturation rule knows of the actuator (``Actuator``'s own numbers)."""
    alpha = 1.0 - math.exp(-dt_s / config.tau_s)
    return ActuatorModel(lo_rad, hi_rad, alpha, math.radians(config.rate_limit_deg_s) * dt_s)


@dataclass(frozen=True)
class JSBSimFacts:
    """What the stage-2 builder decided for a run: the linear design its reference model
    and initial gains come from, and JSBSim's elevator trim (rad)."""

    design: LinearDesign
    elevator_trim_rad: float


def controller_block(
    spec: Any, design: LinearDesign, trim_rad: float, limits_rad: tuple[float, float]
) -> Block:
    """The run's elevator law about ``trim_rad`` (rad): ``mmrac`` or fixed-gain ``lqr``
    (``RunSpec`` admits no other controller for this plant). ``limits_rad``: the
    actuator's position limits, for M-MRAC's saturation rule."""
    ctrl = spec.controller
    if isinstance(ctrl, MMRACConfig):
        act = actuator_model(spec.actuator, spec.dt_s, *limits_rad)
        mmrac = design_mmrac(design.model, ctrl, spec.dt_s)
        return MMRACBlock([mmrac], spec.dt_s, trim_rad, act, [ctrl.saturation == "freeze"])
    return ServoBlock([design.servo], [ctrl.k_stick_deg], spec.dt_s, trim_rad)


def build_jsbsim(specs: Sequence[Any]) -> Built:
    """One JSBSim run (a batch of one). Raises ``TrimError`` if JSBSim cannot trim."""
    if len(specs) != 1:
        raise ValueError(f"JSBSim runs are built one at a time, got {len(specs)} specs")
    spec = specs[0]
    design = linear_design(spec)
    plant = JSBSimPlant(spec.plant, n=1, dt_s=spec.dt_s)
    trim_rad = plant.elevator_trim_rad
    fcs = fcs_range_rad(spec.plant.model)
    actuator = Actuator([spec.actuator], spec.dt_s, centre_rad=trim_rad, bounds_rad=fcs)
    limits = actuator.limits(0)
    task, pilot = pilot_blocks(specs)
    blocks = [
        task,
        pilot,
        controller_block(spec, design, trim_rad, (limits.lo_rad, limits.hi_rad)),
        actuator,
        plant,
    ]
    # the criteria's loop: JSBSim's own linearisation at this trim, the run's LQR gains
    facts = aircraft_facts(specs, [design], actuator, [JSBSimFacts(design, trim_rad)],
                           airframe=plant_linear_model(spec.plant))  # fmt: skip
    return Built(Simulation(blocks, spec.dt_s), facts)


def score_jsbsim(spec: Any, facts: RunFacts, record: Record) -> dict[str, float]:
    """Stage-2 result columns: how well JSBSim followed the reference model.

    ``rms_model_err_deg`` and ``max_abs_model_err_deg``: θ − θ_m (deg; θ_m is the
    λ-modified reference model under M-MRAC, pulled toward the plant);
    ``rms_theta_err_rm_deg`` and ``max_abs_theta_err_rm_deg``: θ − θ_rm against the
    unmodified reference model (the LQR closed loop driven by the same pitch command:
    the error a reader means by "tracks its reference model");
    ``elevator_saturating_pct``: ticks (%) at which M-MRAC saw the actuator saturate;
    ``rms_elevator_rate_deg_s``: RMS rate of the elevator command;
    ``max_gain_change``: largest |K − K(0)| of the adaptive gains (0 for fixed gains).
    """
    out = {"rms_elevator_rate_deg_s": np.nan}
    de = record.signal("elevator_cmd_rad")
    if de.size > 1:
        out["rms_elevator_rate_deg_s"] = float(
            np.degrees(np.sqrt(np.mean((np.diff(de) / record.dt_s) ** 2)))
        )
    if "theta_m_rad" not in record.signals:
        return out
    err = np.degrees(record.signal("theta_rad") - record.signal("theta_m_rad"))
    k = np.array([record.signal(f"kx_{i}") for i in range(5)] + [record.signal("kr")])
    servo = facts.plant.design.servo
    err_rm = np.degrees(record.signal("theta_rad") - unmodified_theta_rad(servo, record))
    out |= {
        "rms_theta_err_rm_deg": float(np.sqrt(np.mean(err_rm**2))) if err.size else np.nan,
        "max_abs_theta_err_rm_deg": float(np.abs(err_rm).max()) if err.size else np.nan,
        "elevator_saturating_pct": float(100 * record.signal("elevator_saturating").mean())
        if err.size
        else np.nan,
    }
    return out | {
        "rms_model_err_deg": float(np.sqrt(np.mean(err**2))) if err.size else np.nan,
        "max_abs_model_err_deg": float(np.abs(err).max()) if err.size else np.nan,
        "max_gain_change": float(np.abs(k - k[:, :1]).max()) if err.size else np.nan,
    }


def unmodified_theta_rad(servo: Servo, record: Record) -> np.ndarray:
    """θ_rm (rad) of the unmodified reference model ``x' = A_m x + B_m r`` (no λ term),
    exact ZOH at the run's step, driven by the run's recorded pitch command ``r`` and
    aligned with the record (θ_rm at tick k is the state before r_k acts)."""
    ad, bd = zoh_matrices(servo.A_m, servo.B_m[:, None], record.dt_s)
    r = record.signal("pitch_cmd_rad")
    x = np.zeros(5)
    theta = np.empty(r.size)
    for k, rk in enumerate(r):
        theta[k] = x[3]
        x = ad @ x + bd[:, 0] * rk
    return theta
