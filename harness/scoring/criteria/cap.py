"""Control anticipation parameter (CAP) and its Level boundaries.

``CAP = ω_sp² / (n/α)`` in 1/(g·s²) (Bihrle, "A handling qualities theory for precise
flight path control", AFFDL-TR-65-198, 1966; MIL-F-8785C 3.2.2.1.1; MIL-STD-1797A App. A
4.2.1.2 and MIL-HDBK-1797). ``n/α`` is the steady normal-load-factor change per unit
angle of attack (g/rad). From a longitudinal state matrix in stability axes with states
``[u, w, q, theta]`` (w in m/s), ``n/α ≈ -u0 Z_w / g`` where ``Z_w = A[1, 1]`` is the
normalised heave derivative (1/s): this is ``(V/g)(1/T_θ2)`` with the short-period
approximation ``1/T_θ2 ≈ -Z_w`` (Z_δe and Z_q neglected; Etkin & Reid, *Dynamics of
Flight*, 3rd ed.; MIL-HDBK-1797 gives both forms).

Level boundaries (MIL-STD-1797A App. A 4.2.1.2 short-period requirements, as tabulated in
C. Regan's public flying-qualities MATLAB toolbox, ``CapCrit.m``, 2006; the same numbers
as MIL-F-8785C Table IV):

==========  ==============================================  ==================================
Category    Level 1                                         Level 2
==========  ==============================================  ==================================
A           0.28 ≤ CAP ≤ 3.6 and 0.35 ≤ ζ_sp ≤ 1.30          0.16 ≤ CAP ≤ 10, 0.25 ≤ ζ_sp ≤ 2.0
B           0.085 ≤ CAP ≤ 3.6 and 0.30 ≤ ζ_sp ≤ 2.0          0.038 ≤ CAP ≤ 10, 0.20 ≤ ζ_sp ≤ 2.0
C           0.16 ≤ CAP ≤ 3.6 and 0.35 ≤ ζ_sp ≤ 1.30          0.05 ≤ CAP ≤ 10, 0.25 ≤ ζ_sp ≤ 2.0
==========  ==============================================  ==================================

Level 3: ζ_sp ≥ 0.15 (A, C) or 0.10 (B); otherwise ``level = 4`` (worse than Level 3).
The specification's minimum-ω_sp limits and its Class-dependent ω_sp bounds are not
applied here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.core.memo import Memo, arrays_key, frozen_array
from harness.scoring.criteria._system import FlatResult, check_positive

STANDARD_GRAVITY_M_S2 = 9.80665

# category: (Level-1 (cap lo, hi, zeta lo, hi), Level-2 (...), Level-3 zeta min)
CAP_LEVELS: dict[
    str, tuple[tuple[float, float, float, float], tuple[float, float, float, float], float]
] = {
    "A": ((0.28, 3.6, 0.35, 1.30), (0.16, 10.0, 0.25, 2.0), 0.15),
    "B": ((0.085, 3.6, 0.30, 2.0), (0.038, 10.0, 0.20, 2.0), 0.10),
    "C": ((0.16, 3.6, 0.35, 1.30), (0.05, 10.0, 0.25, 2.0), 0.15),
}


def cap(omega_sp_rad_s: float, n_alpha_g_per_rad: float) -> float:
    """``CAP = ω_sp² / (n/α)`` in 1/(g s²).

    Parameters
    ----------
    omega_sp_rad_s : float
        Short-period undamped natural frequency (rad/s), > 0.
    n_alpha_g_per_rad : float
        Normal load factor per angle of attack (g/rad), > 0.
    """
    w = check_positive(omega_sp_rad_s, "omega_sp_rad_s")
    na = check_positive(n_alpha_g_per_rad, "n_alpha_g_per_rad")
    return w * w / na


def cap_level(cap_per_g_s2: float, zeta_sp: float, category: str = "A") -> float:
    """Level (1, 2, 3, or 4 = worse than 3) from the CAP/ζ_sp boundaries."""
    if category not in CAP_LEVELS:
        raise ValueError(f"category must be one of {sorted(CAP_LEVELS)}, got {category!r}")
    if not (np.isfinite(cap_per_g_s2) and np.isfinite(zeta_sp)):
        return float("nan")
    l1, l2, z3 = CAP_LEVELS[category]
    for level, (c_lo, c_hi, z_lo, z_hi) in enumerate((l1, l2), start=1):
        if c_lo <= cap_per_g_s2 <= c_hi and z_lo <= zeta_sp <= z_hi:
            return float(level)
    return 3.0 if zeta_sp >= z3 else 4.0


@dataclass(frozen=True)
class ShortPeriodResult(FlatResult):
    """Short-period mode, n/α and CAP of a longitudinal model.

    Attributes
    ----------
    omega_sp_rad_s : float
    zeta_sp : float
    n_alpha_g_per_rad : float
        ``-u0 Z_w / g`` (g/rad).
    cap_per_g_s2 : float
    level : float
    """

    omega_sp_rad_s: float
    zeta_sp: float
    n_alpha_g_per_rad: float
    cap_per_g_s2: float
    level: float


def airframe_eigenvalues(a_matrix: np.ndarray) -> np.ndarray:
    """``np.linalg.eigvals(a_matrix)`` (1/s), once per matrix by value: the short period,
    CAP and the attitude band's scale of one airframe share them (read only)."""
    return _EIGENVALUES.get(arrays_key(a_matrix), lambda: frozen_array(np.linalg.eigvals(a_matrix)))


_EIGENVALUES: Memo[np.ndarray] = Memo(1024)


def short_period(eigenvalues: np.ndarray) -> tuple[float, float]:
    """``(ω_sp rad/s, ζ_sp)`` from the two eigenvalues of largest magnitude.

    For a complex pair this is the usual ``|λ|`` and ``-Re λ / |λ|``; for two real roots
    (overdamped) ``ω = sqrt(λ1 λ2)`` and ``ζ = -(λ1 + λ2) / (2ω)``.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    if lam.size < 2:
        raise ValueError("need at least two eigenvalues")
    pair = lam[np.argsort(-np.abs(lam))[:2]]
    prod = float(np.real(pair[0] * pair[1]))
    if prod <= 0:
        raise ValueError(f"no oscillatory or stable short-period pair in {lam}")
    w = float(np.sqrt(prod))
    return w, float(-np.real(pair[0] + pair[1]) / (2 * w))


def cap_from_longitudinal(
    a_matrix: np.ndarray,
    u0_m_s: float,
    category: str = "A",
    g_m_s2: float = STANDARD_GRAVITY_M_S2,
    eigenvalues: np.ndarray | None = None,
) -> ShortPeriodResult:
    """CAP of a 4-state longitudinal model ``[u, w, q, theta]`` (stability axes, SI).

    Parameters
    ----------
    a_matrix : ndarray (4, 4)
        State matrix; ``a_matrix[1, 1]`` is the normalised ``Z_w`` (1/s).
    u0_m_s : float
        Trim airspeed (m/s).
    category : {"A", "B", "C"}
    g_m_s2 : float
        Gravity (m/s²).
    eigenvalues : ndarray, optional
        ``np.linalg.eigvals(a_matrix)`` if the caller has them (1/s).

    Returns
    -------
    ShortPeriodResult
    """
    a = np.asarray(a_matrix, dtype=float)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise ValueError(f"a_matrix must be a finite 4x4 array, got shape {a.shape}")
    u0 = check_positive(u0_m_s, "u0_m_s")
    g = check_positive(g_m_s2, "g_m_s2")
    w_sp, z_sp = short_period(np.linalg.eigvals(a) if eigenvalues is None else eigenvalues)
    n_alpha = -u0 * a[1, 1] / g
    if n_alpha <= 0:
        raise ValueError(f"n/alpha = -u0 Z_w / g must be > 0, got {n_alpha} (Z_w = {a[1, 1]})")
    c = cap(w_sp, n_alpha)
    return ShortPeriodResult(w_sp, z_sp, n_alpha, c, cap_level(c, z_sp, category))
