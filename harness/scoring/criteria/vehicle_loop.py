"""One run's pilot–vehicle loop as linear models: what the criteria read.

A plant that has a linear (or linearised) model declares how to build a
``PilotVehicleLoop`` for a run (``PlantKind.linear_loop``); scoring only reads it, so it
stays free of plants. Sign conventions (DESIGN §2): the pilot law is
``p = -K Y_p(s) e^{-τs} e`` with ``e = θ_c - θ``, so ``pilot_sense = -1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from harness.core.memo import arrays_key
from harness.core.statespace import StateSpace, pade
from harness.scoring.criteria.rate_loop import RateLoopResponse

if TYPE_CHECKING:  # python-control (it loads matplotlib): only for the rate-limiter loops
    import control


@dataclass(frozen=True)
class VehicleLoop:
    """The gain-free part of a pilot-vehicle loop (SI units, rad): what runs that differ
    only in the pilot's gain share, so loop results are computed once for them.

    Attributes
    ----------
    theta_per_cmd : StateSpace
        ``θ/p``: attitude (rad) per unit pilot command, pilot out of the loop, the
        actuator linear (no saturation).
    pilot_num, pilot_den : tuple of float
        The pilot's rational part ``Y_p`` (highest power first), without gain or delay.
    delay_s : float
        Pilot delay τ (s).
    servo_a, servo_b : ndarray
        The augmented aircraft with the actuator's rate as an open input: states X,
        ``X' = servo_a X + servo_b [v, r]`` with v the (limited) actuator rate (rad/s)
        and r the pitch command (rad).
    rate_row : ndarray
        ``rate_row @ X`` is the rate the linear actuator asks for (the limiter input).
    theta_index : int
        Index of θ (rad) in X.
    k_stick_rad : float
        Pitch command per unit pilot command: ``r = k_stick_rad · v_pilot`` (rad).
    rate_limit_rad_s : float
        The actuator's rate limit.
    command_amplitude_rad : float
        Amplitude of the attitude command used for the onset point (the task's largest hold).
    response_type : {"attitude", "rate"}
        The response type the controller gives (the bandwidth rule).
    category : {"A", "B", "C"}
        Flight-phase category of the flight condition (the Levels).
    aircraft_class : {"I", "II", "III", "IV"}
    airframe_a : ndarray (4, 4), optional
        The bare airframe's state matrix, states ``[u, w, q, theta]`` (SI, stability axes):
        its short period sets the band and CAP.
    u0_m_s : float
        Trim airspeed (m/s) for CAP's n/α.
    criteria_model : str
        Which linear model the loop comes from: ``plant_linear`` (the plant's own, or
        JSBSim's linearisation), ``reference`` (a reference model standing in for it).
    """

    theta_per_cmd: StateSpace
    pilot_num: tuple[float, ...]
    pilot_den: tuple[float, ...]
    delay_s: float
    servo_a: np.ndarray
    servo_b: np.ndarray
    rate_row: np.ndarray
    theta_index: int
    k_stick_rad: float
    rate_limit_rad_s: float
    command_amplitude_rad: float
    response_type: str = "rate"
    category: str = "A"
    aircraft_class: str = "IV"
    airframe_a: np.ndarray | None = None
    u0_m_s: float = math.nan
    criteria_model: str = "plant_linear"

    @cached_property
    def aircraft_key(self) -> tuple:
        """``theta_per_cmd`` by value: vehicle loops with equal keys fly one aircraft."""
        ss = self.theta_per_cmd
        return arrays_key(ss.A, ss.B, ss.C, ss.D)

    @cached_property
    def rate_response(self) -> RateLoopResponse:
        """The rate loop's gain-free frequency responses (``rate_loop.py``)."""
        num, den = ([1.0], [1.0]) if self.delay_s <= 0 else pade(self.delay_s, PADE_ORDER)
        return RateLoopResponse(
            self.servo_a, self.servo_b, self.theta_index, self.rate_row,
            self.pilot_num, self.pilot_den, num, den, self.k_stick_rad,
        )  # fmt: skip

    def rate_loops(self, gain: float) -> tuple[control.StateSpace, control.StateSpace]:
        """The loop seen from the rate limiter at pilot gain K, pilot closed (its delay a
        Padé approximant: the loop has two paths back to the limiter input, the servo's
        without delay and the pilot's with it): ``(L, F)``, L from the limited rate to
        minus the limiter input (rad/s per rad/s), F from θ_c (rad) to the limiter input
        (rad/s) with the loop open."""
        import control

        a, b, w_row, k_stick = self.servo_a, self.servo_b, self.rate_row, self.k_stick_rad
        m = a.shape[0]
        yp = as_ss(tuple(gain * np.asarray(self.pilot_num, float)), self.pilot_den)
        pd = pade_delay(self.delay_s)
        # pilot: v = K Y_p e, e = θ_c - θ; delayed v_d; r = -k_stick p = k_stick v_d
        ap, bp, cp, dp = (np.atleast_2d(np.asarray(x, float)) for x in (yp.A, yp.B, yp.C, yp.D))
        ad, bd, cd, dd = (np.atleast_2d(np.asarray(x, float)) for x in (pd.A, pd.B, pd.C, pd.D))
        n_p, n_d = yp.nstates, pd.nstates
        n = m + n_p + n_d
        theta = np.zeros(n)
        theta[self.theta_index] = 1.0
        e_x, e_c = -theta, 1.0  # e = e_x @ X + e_c θ_c
        v_x = np.zeros(n)
        v_x[m : m + n_p] = cp.reshape(-1)[:n_p]
        v_x += dp[0, 0] * e_x
        v_c = dp[0, 0] * e_c
        vd_x = np.zeros(n)
        vd_x[m + n_p :] = cd.reshape(-1)[:n_d]
        vd_x += dd[0, 0] * v_x
        vd_c = dd[0, 0] * v_c
        big_a = np.zeros((n, n))
        big_a[:m, :m] = a
        big_a[:m, :] += np.outer(b[:, 1], k_stick * vd_x)
        big_a[m : m + n_p, m : m + n_p] = ap[:n_p, :n_p]
        big_a[m : m + n_p, :] += np.outer(bp.reshape(-1)[:n_p], e_x)
        big_a[m + n_p :, m + n_p :] = ad[:n_d, :n_d]
        big_a[m + n_p :, :] += np.outer(bd.reshape(-1)[:n_d], v_x)
        b_rate = np.zeros((n, 1))
        b_rate[:m, 0] = b[:, 0]
        b_cmd = np.zeros((n, 1))
        b_cmd[:m, 0] = b[:, 1] * k_stick * vd_c
        b_cmd[m : m + n_p, 0] = bp.reshape(-1)[:n_p] * e_c
        b_cmd[m + n_p :, 0] = bd.reshape(-1)[:n_d] * v_c
        w = np.zeros((1, n))
        w[0, :m] = w_row
        return control.ss(big_a, b_rate, -w, 0.0), control.ss(big_a, b_cmd, w, 0.0)


@dataclass(frozen=True)
class PilotVehicleLoop:
    """One run's loop as the criteria see it: the gain-free ``vehicle`` and the pilot
    gain K. Runs of one batch that differ only in K share one ``vehicle`` object."""

    vehicle: VehicleLoop
    gain: float

    @property
    def theta_per_cmd(self) -> StateSpace:
        """``θ/p`` (rad per unit pilot command), pilot out of the loop."""
        return self.vehicle.theta_per_cmd

    @property
    def pilot_num(self) -> tuple[float, ...]:
        """Numerator of ``Y_p`` (highest power first)."""
        return self.vehicle.pilot_num

    @property
    def pilot_den(self) -> tuple[float, ...]:
        """Denominator of ``Y_p`` (highest power first)."""
        return self.vehicle.pilot_den

    @property
    def delay_s(self) -> float:
        """Pilot delay τ (s)."""
        return self.vehicle.delay_s

    @property
    def rate_limit_rad_s(self) -> float:
        """The actuator's rate limit (rad/s)."""
        return self.vehicle.rate_limit_rad_s

    @property
    def command_amplitude_rad(self) -> float:
        """Attitude command amplitude for the onset point (rad)."""
        return self.vehicle.command_amplitude_rad

    @cached_property
    def _rate_loops(self) -> tuple[control.StateSpace, control.StateSpace]:
        return self.vehicle.rate_loops(self.gain)

    @property
    def rate_loop(self) -> control.StateSpace:
        """L seen from the rate limiter, pilot closed (``VehicleLoop.rate_loops``)."""
        return self._rate_loops[0]

    @property
    def rate_feedforward(self) -> control.StateSpace:
        """F from θ_c to the limiter input, loop open (``VehicleLoop.rate_loops``)."""
        return self._rate_loops[1]


PADE_ORDER = 8  # of the delay's approximant in the loop seen from the rate limiter


def pade_delay(delay_s: float, order: int = PADE_ORDER) -> control.StateSpace:
    """A Padé state-space approximant of ``e^{-τs}`` (unit gain when τ = 0)."""
    import control

    if delay_s <= 0.0:
        return control.ss([], [], [], [[1.0]])
    num, den = control.pade(delay_s, order)
    return control.ss(control.tf(num, den))


def as_ss(num: tuple[float, ...], den: tuple[float, ...]) -> control.StateSpace:
    """``num/den`` as a state-space model (a static gain has no states)."""
    import control

    return control.ss(control.tf(np.asarray(num, float), np.asarray(den, float)))
