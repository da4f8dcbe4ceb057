"""Synthetic pitch-tracking task: attitude holds plus optional sum of sines (DESIGN 3.4)."""

from __future__ import annotations

import itertools

import numpy as np
from pydantic import Field, field_validator

from harness.core.config import EvolvingSection, Section
from harness.core.simulation import Block, Inputs

DEFAULT_HOLDS = [[0.0, 0.0], [2.0, 3.0], [12.0, -3.0], [22.0, 2.0], [32.0, -2.0], [42.0, 3.0],
                 [52.0, 0.0]]  # fmt: skip


class Sine(Section):
    amplitude_deg: float
    omega_rad_s: float = Field(gt=0)
    phase_deg: float | None = Field(None, description="None: drawn from the run's seed")


class TaskConfig(EvolvingSection):
    """Campaign section ``task:``. ``holds`` are ``[time_s, theta_deg]`` pairs: the
    command jumps to ``theta_deg`` at ``time_s`` and holds it."""

    added_fields = ("max_rms_err_deg",)

    holds: list[tuple[float, float]] = Field(
        default_factory=lambda: [(t, theta) for t, theta in DEFAULT_HOLDS]
    )
    sines: list[Sine] = Field(default_factory=list)
    # 10 deg: a severe PIO at twice the onset gain still tracks at 6-7 deg RMS; a run
    # that departs from the task (e.g. Cxu > 0 at 17 deg) does not (docs/stage1.md).
    max_rms_err_deg: float = Field(
        10.0,
        gt=0,
        description="a run whose RMS attitude error exceeds this does not fly the task "
        "(column tracking_ok false): it is never counted as low PIO proneness",
    )

    @field_validator("holds")
    @classmethod
    def _increasing(cls, holds: list[tuple[float, float]]) -> list[tuple[float, float]]:
        times = [t for t, _ in holds]
        if any(b <= a for a, b in itertools.pairwise(times)):
            raise ValueError(f"hold times must increase, got {times}")
        return holds

    def theta_cmd_rad(self, time_s: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The command at each time (rad)."""
        out = np.zeros_like(time_s)
        if self.holds:
            times = np.array([t for t, _ in self.holds])
            values = np.radians([v for _, v in self.holds])
            idx = np.searchsorted(times, time_s, side="right") - 1
            out = np.where(idx >= 0, values[np.clip(idx, 0, None)], 0.0)
        for s in self.sines:
            phase = rng.uniform(0, 2 * np.pi) if s.phase_deg is None else np.radians(s.phase_deg)
            out = out + np.radians(s.amplitude_deg) * np.sin(s.omega_rad_s * time_s + phase)
        return out


class TaskSource(Block):
    """Plays a precomputed command table; the table is drawn in ``reset``."""

    inputs = ()
    outputs = ("theta_cmd_rad",)
    dt_s: float  # the step the block was built for (s)

    def __init__(self, tasks: list[TaskConfig], dt_s: float, n_ticks: int) -> None:
        self.n = len(tasks)
        self.tasks, self.dt_s, self.n_ticks = tasks, float(dt_s), n_ticks

    def reset(self, rngs: list[np.random.Generator]) -> np.ndarray:
        time_s = np.arange(self.n_ticks) * self.dt_s
        table = np.empty((self.n_ticks, self.n))
        drawn: dict[str, np.ndarray] = {}  # a task without random phases is drawn once
        for j, (task, rng) in enumerate(zip(self.tasks, rngs, strict=True)):
            random = any(s.phase_deg is None for s in task.sines)
            key = "" if random else task.model_dump_json()
            if random or key not in drawn:
                drawn[key] = task.theta_cmd_rad(time_s, rng)
            table[:, j] = drawn[key]
        return table

    def step(self, k: int, state: np.ndarray, u: Inputs, y: np.ndarray) -> None:
        y[0] = state[k]
