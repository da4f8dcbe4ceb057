"""Shared helpers: validated rational systems (``Rational``, ``as_rational``), their
checks and the criteria's flat results; frequency responses and crossings are in
``_response.py``.

Everything here is pure numerics on ``numpy``/``scipy``/``control``; no harness imports.
Angles are in degrees in the public results (``*_deg``) and radians inside unless the
name says otherwise; frequencies are in rad/s (``*_rad_s``) unless named ``*_hz``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np

from harness.core.memo import Memo
from harness.core.statespace import StateSpace
from harness.scoring.criteria._resolvent import Resolvent, siso_values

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
            h = siso_values(self.resolvent, s.reshape(-1)).reshape(s.shape)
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
        out = Rational(num=-self.num, den=self.den, ss=ss, factors=factors)
        # a negation moves no root and keeps the realization's Schur form: what this
        # system has computed of them is the negated one's, to the bit
        for name in ("_roots", "_poles"):
            if name in self.__dict__:
                out.__dict__[name] = self.__dict__[name]
        if "resolvent" in self.__dict__:
            out.__dict__["resolvent"] = self.resolvent.negated()
        return out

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


def _ss2tf(
    a: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    eigenvalues: np.ndarray | None = None,
    closed_eigenvalues: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The polynomials of a SISO realization as scipy's ``ss2tf`` (the same as
    ``control.tf``) gives them: ``den = det(sI - A)``, ``num = det(sI - A + B C) +
    (D - 1) den``, both from ``np.poly``; scipy itself for a static gain.
    ``eigenvalues``, ``closed_eigenvalues``: ``np.linalg.eigvals`` of ``a`` and of
    ``a - b @ c`` if the caller has them (``np.poly`` of a matrix is ``np.poly`` of its
    eigenvalues, the same bits)."""
    if a.shape[0] == 0:
        from scipy.signal import ss2tf

        num_2d, den = ss2tf(a, b, c, d)
        return num_2d[0], den
    den = np.poly(a if eigenvalues is None else eigenvalues)
    closed = a - b @ c if closed_eigenvalues is None else closed_eigenvalues
    return np.poly(closed) + (d[0] - 1.0) * den, den


def as_rational(
    system: SystemLike,
    name: str = "system",
    eigenvalues: tuple[np.ndarray, np.ndarray] | None = None,
) -> Rational:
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
    eigenvalues : (ndarray, ndarray), optional
        A state-space model's ``ss_eigenvalues`` if the caller has them (many at once).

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
    poles: np.ndarray | None = None
    if from_ss:
        if obj.ninputs != 1 or obj.noutputs != 1:
            raise ValueError(f"{name}: must be SISO, got {obj.noutputs}x{obj.ninputs}")
        mats = [np.asarray(m, dtype=float) for m in (obj.A, obj.B, obj.C, obj.D)]
        if not all(np.all(np.isfinite(m)) for m in mats):
            raise ValueError(f"{name}: state-space matrices contain non-finite values")
        # the realization's poles, for the denominator and kept (``Rational.poles``)
        closed = None
        if eigenvalues is not None and mats[0].shape[0]:
            poles, closed = eigenvalues
        else:
            poles = np.linalg.eigvals(mats[0]) if mats[0].shape[0] else None
        obj = _ss2tf(mats[0], mats[1], mats[2], mats[3], eigenvalues=poles,
                     closed_eigenvalues=closed)  # fmt: skip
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
    out = Rational(num=num, den=den, ss=realization)
    if poles is not None:
        out.__dict__["_poles"] = poles  # what ``_poles`` computes: eigvals of A
    return out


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
