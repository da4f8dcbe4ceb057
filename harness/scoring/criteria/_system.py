"""Shared helpers: validated rational systems, frequency responses with an exact delay,
continuous (unwrapped) phase and refined crossings.

Everything here is pure numerics on ``numpy``/``scipy``/``control``; no harness imports.
Angles are in degrees in the public results (``*_deg``) and radians inside unless the
name says otherwise; frequencies are in rad/s (``*_rad_s``) unless named ``*_hz``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from harness.core.memo import Memo
from harness.core.statespace import StateSpace
from harness.scoring.criteria._resolvent import Resolvent

if TYPE_CHECKING:  # python-control is accepted, never imported here (it loads matplotlib)
    import control

SystemLike: TypeAlias = (
    "control.TransferFunction | control.StateSpace | StateSpace"
    " | Rational | tuple[Sequence[float], Sequence[float]]"
)
"""A SISO system: a python-control TF or SS, a :class:`StateSpace`, a validated
:class:`Rational`, or ``(num, den)`` (highest power first)."""


def _control_types() -> tuple[Any, Any] | None:
    """python-control's ``(StateSpace, TransferFunction)`` if something loaded it: an
    object of those types can only exist then."""
    module = sys.modules.get("control")
    return None if module is None else (module.StateSpace, module.TransferFunction)


_SS_ROUNDOFF = 1e-12  # state-space conversion only: coefficients at its roundoff level
MAX_GRID_POINTS = 40_000  # frequency grid size cap (a 100-decade span still gets 400/decade)
_GRID_POINTS = 64  # evaluations at this many points or more are grids, kept per system
_GRIDS_KEPT = 4  # grids a system keeps its values on (the least recently used dropped)


@dataclass(frozen=True)
class Rational:
    """A validated, proper SISO rational transfer function ``num(s)/den(s)``.

    The coefficients are kept exactly as given (only exact zeros at the leading end are
    removed). Values are computed in log form from the normalised polynomials, so neither
    very large nor very small coefficients (1e-320, 1e10/(s+100)^5) under- or overflow.

    A system given in state space keeps its realization ``ss = (A, B, C, D)``, and its
    values come from it (``C (sI - A)^-1 B + D``): the polynomials of a model with a dozen
    states are too ill-conditioned to evaluate (a 15-state loop with a Padé delay is 50 %
    off at 50 rad/s through them). The polynomials then serve the structure only (poles
    and zeros at the origin, low-frequency gain, the grid).

    A product of systems (``factors``, e.g. a pilot and the aircraft it flies) takes its
    values and roots from its factors, so an aircraft shared by several pilots is
    evaluated on a grid once (every system keeps its values on the last few grids it was
    evaluated on).

    Attributes
    ----------
    num, den : ndarray
        Polynomial coefficients, highest power first, leading coefficients non-zero.
    ss : tuple of ndarray, optional
        ``(A, B, C, D)`` of a state-space system.
    factors : tuple of Rational
        Systems whose product this one is (empty: none).
    """

    num: np.ndarray
    den: np.ndarray
    ss: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    factors: tuple[Rational, ...] = ()
    _on_grid: Memo[tuple[np.ndarray, np.ndarray]] = field(
        default_factory=lambda: Memo(_GRIDS_KEPT), compare=False, repr=False
    )

    def __call__(self, s: np.ndarray | complex) -> np.ndarray:
        """Value at complex ``s`` (vectorised)."""
        log_abs, angle = self.log10_abs_angle(s)
        return np.asarray(10.0**log_abs * np.exp(1j * angle))

    def log10_abs_angle(self, s: np.ndarray | complex) -> tuple[np.ndarray, np.ndarray]:
        """``(log10 |G(s)|, principal angle of G(s) in rad)`` at complex ``s``, exact in
        floating point for any coefficient scale (no under- or overflow)."""
        if self.factors:
            parts = [f.log10_abs_angle(s) for f in self.factors]
            log_abs = np.sum([p[0] for p in parts], axis=0)
            return log_abs, np.angle(np.exp(1j * np.sum([p[1] for p in parts], axis=0)))
        s = np.asarray(s, dtype=complex)
        if s.size < _GRID_POINTS:
            return self._log10_abs_angle(s)
        return self._on_grid.get(s.tobytes(), lambda: self._log10_abs_angle(s))

    def _log10_abs_angle(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.ss is not None:
            h = self.resolvent.values(s.reshape(-1))[:, 0, 0].reshape(s.shape)
            with np.errstate(divide="ignore"):
                return np.log10(np.abs(h)), np.angle(h)
        ln, an = _log_poly(self.num, s)
        ld, ad = _log_poly(self.den, s)
        return ln - ld, np.angle(np.exp(1j * (an - ad)))

    @cached_property
    def resolvent(self) -> Resolvent:
        """The realization's values at many frequencies (one Schur reduction)."""
        if self.ss is None:
            raise ValueError("a Rational without a realization has no resolvent")
        return Resolvent(*self.ss)

    def negated(self) -> Rational:
        """``-G``: the numerator and the realization's output negated, exactly."""
        ss = None if self.ss is None else (self.ss[0], self.ss[1], -self.ss[2], -self.ss[3])
        factors = (self.factors[0].negated(), *self.factors[1:]) if self.factors else ()
        return Rational(num=-self.num, den=self.den, ss=ss, factors=factors)

    def roots(self) -> np.ndarray:
        """Zeros and poles together (for choosing the frequency grid)."""
        return self._roots

    @cached_property
    def _roots(self) -> np.ndarray:
        if self.factors:
            return np.concatenate([f.roots() for f in self.factors])
        return np.concatenate([np.roots(self.num), self.poles()])

    def poles(self) -> np.ndarray:
        """The poles: the factors' together, the realization's eigenvalues, or the roots
        of the denominator."""
        return self._poles

    @cached_property
    def _poles(self) -> np.ndarray:
        if self.factors:
            return np.concatenate([f.poles() for f in self.factors])
        return np.linalg.eigvals(self.ss[0]) if self.ss is not None else np.roots(self.den)

    def origin_order(self) -> int:
        """Poles minus zeros at ``s = 0`` (the system type; negative for differentiators)."""
        return _trailing_zeros(self.den) - _trailing_zeros(self.num)

    def low_frequency_gain(self) -> float:
        """Coefficient ``k`` of the low-frequency asymptote ``k / s**origin_order``."""
        n = self.num[: len(self.num) - _trailing_zeros(self.num)]
        d = self.den[: len(self.den) - _trailing_zeros(self.den)]
        return float(n[-1] / d[-1])

    def low_frequency_phase_deg(self) -> float:
        """Phase of the low-frequency asymptote: ``-90 * type`` (``-180`` more if k < 0)."""
        base = -90.0 * self.origin_order()
        return base if self.low_frequency_gain() > 0 else base - 180.0

    def tf(self) -> control.TransferFunction:
        """The same system as a python-control transfer function."""
        import control

        return control.tf(self.num, self.den)


def _log_poly(p: np.ndarray, s: np.ndarray | complex) -> tuple[np.ndarray, np.ndarray]:
    """``(log10 |p(s)|, angle p(s))``: Horner on the normalised coefficients for
    ``|s| <= 1``, and ``p(s) = s^n q(1/s)`` (reversed coefficients) above, so every
    partial sum stays of order one."""
    s = np.asarray(s, dtype=complex)
    scale = float(np.max(np.abs(p)))
    q = p / scale
    n = len(p) - 1
    big = np.abs(s) > 1.0
    with np.errstate(divide="ignore"):
        inv = np.where(big, 1.0 / np.where(big, s, 1.0), 0.0)
        v_small = np.polyval(q, np.where(big, 0.0, s))
        v_big = np.polyval(q[::-1], inv)
        log_abs = np.where(
            big,
            n * np.log10(np.abs(np.where(big, s, 1.0))) + np.log10(np.abs(v_big)),
            np.log10(np.abs(v_small)),
        )
    angle = np.where(big, n * np.angle(s) + np.angle(v_big), np.angle(v_small))
    return log_abs + np.log10(scale), angle


def _trailing_zeros(p: np.ndarray) -> int:
    k = 0
    while k < len(p) - 1 and p[len(p) - 1 - k] == 0.0:
        k += 1
    return k


def _trim(p: np.ndarray) -> np.ndarray:
    """Leading exact zeros removed; nothing else is changed."""
    nz = np.flatnonzero(p)
    return p[nz[0] :].astype(float) if nz.size else np.zeros(1)


def _ss_roundoff_to_zero(p: np.ndarray) -> np.ndarray:
    """Coefficients of a state-space conversion at its roundoff level made exact zeros
    at the two ends only (spurious leading numerator terms, spurious tiny trailing terms
    where the model has integrators); interior coefficients are never touched."""
    p = np.array(p, dtype=float)
    scale = float(np.max(np.abs(p))) if p.size else 0.0
    tol = _SS_ROUNDOFF * scale
    i = 0
    while i < len(p) - 1 and abs(p[i]) <= tol:
        p[i] = 0.0
        i += 1
    j = len(p) - 1
    while j > i and abs(p[j]) <= tol:
        p[j] = 0.0
        j -= 1
    return p


def as_rational(system: SystemLike, name: str = "system") -> Rational:
    """Validate ``system`` and return it as a proper :class:`Rational`.

    Coefficients given as a transfer function or ``(num, den)`` are used exactly as given
    (leading exact zeros removed). A state-space model is converted with scipy's
    ``ss2tf``; coefficients at the ends that are below 1e-12 of the largest are that
    conversion's roundoff and become exact zeros.

    Parameters
    ----------
    system : TransferFunction, StateSpace or (num, den)
        SISO system, continuous time.
    name : str
        Used in error messages.

    Raises
    ------
    ValueError
        Non-finite coefficients, a zero denominator, a zero numerator, an improper system
        (numerator order above denominator order), a MIMO or discrete-time system.
    """
    if isinstance(system, Rational):
        return system
    types = _control_types()
    obj: Any = system  # a python-control object is known here only by its type
    from_ss = isinstance(obj, StateSpace) or (types is not None and isinstance(obj, types[0]))
    realization: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    if from_ss:
        if obj.ninputs != 1 or obj.noutputs != 1:
            raise ValueError(f"{name}: must be SISO, got {obj.noutputs}x{obj.ninputs}")
        mats = [np.asarray(m, dtype=float) for m in (obj.A, obj.B, obj.C, obj.D)]
        if not all(np.all(np.isfinite(m)) for m in mats):
            raise ValueError(f"{name}: state-space matrices contain non-finite values")
        # scipy's ss2tf: the same polynomials as control.tf(system), ten times faster
        from scipy.signal import ss2tf

        num_2d, den_ss = ss2tf(*mats)
        obj = (num_2d[0], den_ss)
        realization = (mats[0], mats[1], mats[2], mats[3])
    if types is not None and isinstance(obj, types[1]):
        if obj.ninputs != 1 or obj.noutputs != 1:
            raise ValueError(f"{name}: must be SISO, got {obj.noutputs}x{obj.ninputs}")
        if obj.dt not in (0, None):
            raise ValueError(f"{name}: must be continuous time (dt = 0), got dt = {obj.dt}")
        num = np.asarray(obj.num[0][0], dtype=float)
        den = np.asarray(obj.den[0][0], dtype=float)
    else:
        try:
            num_in, den_in = obj
            num = np.atleast_1d(np.asarray(num_in, dtype=float))
            den = np.atleast_1d(np.asarray(den_in, dtype=float))
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{name}: expected a control.TransferFunction, control.StateSpace or a "
                f"(num, den) pair of coefficient sequences, got {type(system).__name__}"
            ) from exc
    if num.ndim != 1 or den.ndim != 1:
        raise ValueError(f"{name}: num and den must be 1-D coefficient sequences")
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ValueError(f"{name}: coefficients must be finite, got num={num}, den={den}")
    if not np.any(den):
        raise ValueError(f"{name}: denominator is zero")
    if not np.any(num):
        raise ValueError(f"{name}: numerator is zero (no response)")
    if from_ss:
        num, den = _ss_roundoff_to_zero(num), _ss_roundoff_to_zero(den)
    num, den = _trim(num), _trim(den)
    if len(num) > len(den):
        raise ValueError(
            f"{name}: improper system, numerator order {len(num) - 1} > denominator order "
            f"{len(den) - 1}"
        )
    return Rational(num=num, den=den, ss=realization)


def check_delay(delay_s: float, name: str = "delay_s") -> float:
    """A finite, non-negative pure time delay (s)."""
    d = float(delay_s)
    if not np.isfinite(d) or d < 0:
        raise ValueError(f"{name} must be finite and >= 0 s, got {delay_s!r}")
    return d


def check_positive(value: float, name: str) -> float:
    """A finite, strictly positive number."""
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return v


def log_grid(lo_rad_s: float, hi_rad_s: float, per_decade: int = 400) -> np.ndarray:
    """Dense logarithmic frequency grid (rad/s)."""
    if not (0 < lo_rad_s < hi_rad_s) or not np.isfinite(hi_rad_s):
        raise ValueError(f"frequency range must satisfy 0 < lo < hi, got {lo_rad_s}, {hi_rad_s}")
    n = max(int(np.ceil(np.log10(hi_rad_s / lo_rad_s) * per_decade)) + 1, 16)
    if n > MAX_GRID_POINTS:
        raise ValueError(
            f"frequency range {lo_rad_s:.3g}-{hi_rad_s:.3g} rad/s needs {n} grid points "
            f"(more than {MAX_GRID_POINTS}): the system's dynamics span too many decades"
        )
    return np.logspace(np.log10(lo_rad_s), np.log10(hi_rad_s), n)


GRID_MARGIN = 100.0  # the grid reaches this factor beyond the slowest and fastest dynamics


def system_range(rational: Rational, delay_s: float = 0.0) -> tuple[float, float]:
    """Frequency range (rad/s) that holds all of the system's dynamics: from 1/100 of the
    smallest non-zero pole or zero magnitude to 100 times the largest (and of ``1/delay``).

    Outside it the response is its asymptote (``k s^-n`` below, ``k' s^-m e^{-τs}``
    above) to within a degree, so no crossing there is missed except those the delay's
    phase makes at high frequency, which the criteria take from the range's top.
    """
    mags = np.abs(rational.roots())
    scales = [float(m) for m in mags if m > 0 and np.isfinite(m)]
    if delay_s > 0:
        scales.append(1.0 / delay_s)
    if not scales:  # pure gains and integrators: no scale of their own
        return (1e-3, 1e3)
    return (min(scales) / GRID_MARGIN, max(scales) * GRID_MARGIN)


def frequency_grid(
    rational: Rational, lo_rad_s: float, hi_rad_s: float, per_decade: int = 400
) -> np.ndarray:
    """Log grid on ``[lo, hi]`` plus dense points around each lightly damped pole or zero
    (±10 half-power widths, 0.25 of a width apart), where the phase turns fastest."""
    grid = [log_grid(lo_rad_s, hi_rad_s, per_decade)]
    for r in rational.roots():
        w0, width = abs(r), abs(r.real)
        if r.imag > 0 and width < 0.05 * w0 and lo_rad_s < w0 < hi_rad_s:
            half = max(width, 1e-9 * w0)
            local = w0 + half * np.linspace(-10.0, 10.0, 81)
            grid.append(local[(local > lo_rad_s) & (local < hi_rad_s)])
    return np.unique(np.concatenate(grid))


class Response:
    """Frequency response of ``G(s) e^{-delay s}`` with a continuous phase.

    The phase of the rational part is unwrapped on a grid chosen from the system (its
    poles, zeros and delay, ``system_range``/``frequency_grid``) starting from the branch
    of the low-frequency asymptote (``-90°`` per integrator, ``-180°`` more for a
    negative low-frequency gain); the delay's phase ``-ωτ`` is added exactly, so it needs
    no grid density. Values between grid points are the principal phase moved to the
    branch of the interpolated grid phase (exact, not interpolated).

    Parameters
    ----------
    rational : Rational
    delay_s : float
        Pure time delay (s), applied exactly as ``exp(-j ω delay_s)``.
    omega_range_rad_s : (float, float), optional
        Grid range (rad/s); default ``system_range``.
    """

    def __init__(
        self,
        rational: Rational,
        delay_s: float = 0.0,
        omega_range_rad_s: tuple[float, float] | None = None,
        per_decade: int = 400,
    ) -> None:
        self.rational = rational
        self.delay_s = check_delay(delay_s)
        if omega_range_rad_s is None:
            omega_range_rad_s = system_range(rational, self.delay_s)
        self.omega = frequency_grid(rational, *omega_range_rad_s, per_decade=per_decade)
        log_abs, angle = rational.log10_abs_angle(1j * self.omega)
        raw = np.unwrap(angle)
        ref = np.deg2rad(rational.low_frequency_phase_deg())
        raw += 2 * np.pi * np.round((ref - raw[0]) / (2 * np.pi))
        self._rational_phase_rad = raw
        self.phase_rad = raw - self.omega * self.delay_s
        self.mag_db = 20.0 * log_abs
        self._phase_crossings: dict[float, list[float]] = {}

    def value(self, omega: np.ndarray | float) -> np.ndarray:
        """Complex response at ``omega`` (rad/s)."""
        w = np.asarray(omega, dtype=float)
        return self.rational(1j * w) * np.exp(-1j * w * self.delay_s)

    def gain_db(self, omega: float) -> float:
        """Gain (dB) at ``omega`` (rad/s)."""
        return float(20.0 * self.rational.log10_abs_angle(1j * float(omega))[0])

    def phase_deg(self, omega: float) -> float:
        """Continuous phase (deg) at ``omega`` (rad/s)."""
        w = float(omega)
        if w > self.omega[-1]:  # continue the unwrapping beyond the grid
            ext = log_grid(self.omega[-1], w, per_decade=400)
            ph = np.unwrap(self.rational.log10_abs_angle(1j * ext)[1])
            guess = float(ph[-1] + self._rational_phase_rad[-1] - ph[0])
        elif w < self.omega[0]:
            guess = float(self._rational_phase_rad[0])
        else:
            guess = float(np.interp(np.log(w), np.log(self.omega), self._rational_phase_rad))
        p = float(self.rational.log10_abs_angle(1j * w)[1])
        p += 2 * np.pi * np.round((guess - p) / (2 * np.pi))
        return float(np.rad2deg(p - w * self.delay_s))

    def phase_deg_within(self, omega: np.ndarray) -> np.ndarray:
        """``phase_deg`` at frequencies inside the grid (rad/s), vectorised."""
        w = np.asarray(omega, dtype=float)
        guess = np.interp(np.log(w), np.log(self.omega), self._rational_phase_rad)
        p = self.rational.log10_abs_angle(1j * w)[1]  # log form: no underflow to 0
        p = p + 2 * np.pi * np.round((guess - p) / (2 * np.pi))
        return np.rad2deg(p - w * self.delay_s)  # the delay's phase exactly

    def phase_crossings(self, target_deg: float) -> list[float]:
        """All frequencies (rad/s, ascending) where the continuous phase equals target
        (each target searched once per response)."""
        if target_deg not in self._phase_crossings:
            self._phase_crossings[target_deg] = self._search_phase(target_deg)
        return list(self._phase_crossings[target_deg])

    def prime_phase_crossings(self, target_deg: float, freqs_rad_s: list[float]) -> None:
        """Store the crossings of ``target_deg`` found for this response elsewhere
        (``_stacked.phase_crossings``, many responses at once)."""
        self._phase_crossings[target_deg] = list(freqs_rad_s)

    def _search_phase(self, target_deg: float) -> list[float]:
        return crossings(
            self.omega,
            np.rad2deg(self.phase_rad) - target_deg,
            lambda w: self.phase_deg_within(w) - target_deg,
        )

    def phase_crossings_every(
        self, base_deg: float, period_deg: float = 360.0, with_targets: bool = False
    ) -> Any:
        """All frequencies (rad/s, ascending) where the continuous phase equals
        ``base_deg + n * period_deg`` for any integer n, refined together; with
        ``with_targets`` also the phase (deg) each one crosses, as ``(freqs, targets)``."""
        phase = np.rad2deg(self.phase_rad)
        u = (phase - base_deg) / period_deg
        level = np.floor(u)
        zeros = np.flatnonzero(u == level)
        i = np.flatnonzero(level[:-1] != level[1:])
        target = base_deg + period_deg * np.maximum(level[i], level[i + 1])
        v_lo, v_hi = phase[i] - target, phase[i + 1] - target
        keep = v_lo * v_hi < 0
        i, target, v_lo, v_hi = i[keep], target[keep], v_lo[keep], v_hi[keep]
        found = [(float(self.omega[j]), float(base_deg + period_deg * level[j])) for j in zeros]
        if i.size:
            lo, hi = self.omega[i], self.omega[i + 1]
            roots = refine(lambda w: self.phase_deg_within(w) - target, lo, hi, v_lo, v_hi)
            found += [(float(r), float(t)) for r, t in zip(roots, target, strict=True)]
        found.sort()
        freqs = [w for w, _ in found]
        return (freqs, [t for _, t in found]) if with_targets else freqs

    def gain_crossings(self, target_db: float) -> list[float]:
        """All frequencies (rad/s, ascending) where the gain equals ``target_db``."""
        return crossings(
            self.omega,
            self.mag_db - target_db,
            lambda w: 20.0 * self.rational.log10_abs_angle(1j * w)[0] - target_db,
        )


def crossings(
    grid: np.ndarray, values: np.ndarray, f: Callable[[np.ndarray], np.ndarray]
) -> list[float]:
    """Roots of ``f`` bracketed by sign changes of ``values`` on ``grid``.

    ``f`` takes an array of points: every bracket is refined at once (``refine``). A grid
    point that is exactly zero counts once.
    """
    s = np.sign(values)
    zeros = np.flatnonzero(s == 0)
    changes = np.flatnonzero(s[:-1] * s[1:] < 0)
    found = [float(grid[i]) for i in zeros]
    if changes.size:
        roots = refine(f, grid[changes], grid[changes + 1], values[changes], values[changes + 1])
        found += [float(r) for r in roots]
    return sorted(found)


def refine(
    f: Callable[[np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    f_lo: np.ndarray,
    f_hi: np.ndarray,
    xtol: float = 1e-13,
    rtol: float = 1e-12,
    max_iter: int = 100,
) -> np.ndarray:
    """Roots of ``f`` in brackets ``[lo, hi]`` (``f_lo``, ``f_hi`` of opposite signs), all
    brackets at once by the Illinois variant of regula falsi (superlinear, never leaves
    its bracket), to ``|error| <= xtol + rtol |root|`` as ``scipy.optimize.brentq``."""
    a, b = np.array(lo, float), np.array(hi, float)
    fa, fb = np.array(f_lo, float), np.array(f_hi, float)
    for _ in range(max_iter):
        open_ = np.abs(b - a) > 2 * (xtol + rtol * np.abs(b))
        if not open_.any():
            break
        with np.errstate(divide="ignore", invalid="ignore"):  # closed brackets: unused
            c = np.where(open_, b - fb * (b - a) / (fb - fa), b)
        c = np.where(np.isfinite(c) & (c > np.minimum(a, b)) & (c < np.maximum(a, b)),
                     c, 0.5 * (a + b))  # fmt: skip
        fc = np.where(open_, f(c), fb)
        flip = fc * fb < 0  # the root lies between b and c: a takes b's place
        a, fa = np.where(flip, b, a), np.where(flip, fb, 0.5 * fa)
        b, fb = np.where(open_, c, b), np.where(open_, fc, fb)
        done = fc == 0
        a, fa = np.where(done, c, a), np.where(done, fc, fa)
    return b


def flat_dict(obj: Any) -> dict[str, float]:
    """``{field: float}`` of a dataclass of numbers (bools become 0/1, None becomes NaN)."""
    out: dict[str, float] = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, (tuple, list, str)):  # strings (reasons) are not numbers
            continue
        out[f.name] = float("nan") if v is None else float(v)
    return out


class FlatResult:
    """Base of the criteria's result dataclasses: ``as_dict()`` is a flat
    ``{name: float}`` (JSON-ready, NaN where undefined)."""

    def as_dict(self) -> dict[str, float]:
        """Flat ``{name: float}``."""
        return flat_dict(self)
