"""Bandwidth and phase delay of the pitch-attitude response (Hoh & Hodgkinson).

Definitions (MIL-STD-1797A, Appendix A, 4.2.1.2 "Short-term pitch response", bandwidth
criterion; MIL-HDBK-1797 (1997) keeps the same text; Hoh, Mitchell & Hodgkinson,
"Bandwidth — a criterion for highly augmented airplanes", AGARD-CP-333, 1982), for the
attitude response ``theta/F`` to the pilot's control force or deflection:

* phase: continuous, unwrapped from the low-frequency asymptote;
* the **band**: crossings below ``band_lo_rad_s`` are not the criterion's (the caller
  passes a fraction of the short-period frequency, so a lightly damped phugoid's -180°
  is not taken for the short-period/pilot region's);
* ``omega_180_rad_s``: the first frequency in the band where the phase reaches -180°;
* ``bandwidth_phase_rad_s``: the first frequency in the band where the phase is -135°;
* ``bandwidth_gain_rad_s``: the first frequency in the band where the gain is 6 dB above
  the gain at ``omega_180`` (6 dB gain margin);
* ``bandwidth_rad_s`` by **response type**: an attitude-command response (e.g. an
  attitude-hold servo) takes the phase bandwidth; a rate-command response (bare airframe,
  rate loop) takes the lesser of the two, and the handbook calls it "gain-margin limited"
  when the gain bandwidth is the smaller (``gain_margin_limited = 1``), flagged as
  potentially PIO-prone. Without a -180° crossing the gain bandwidth is undefined and the
  phase bandwidth is used (MIL-STD-1797A App. A 4.2.1.2 discussion; the same rule is
  written out in ADS-33E-PRF 3.3 for rotorcraft; see docs/criteria.md);
* ``phase_delay_s = -(phi(2 omega_180) + 180°) / (57.3 * 2 omega_180)`` with phi in
  degrees; we use the exact ``180/pi`` for the handbook's 57.3 (0.0004 % apart).

Level boundaries (rectangular, as commonly reproduced from the MIL-STD-1797A bandwidth
figures for pitch; *not verified here against the original figures*, see docs/criteria.md):

==========  =========================================  ==========================================
Category    Level 1                                    Level 2
==========  =========================================  ==========================================
A           ω_BW ≥ 6.5 rad/s and τ_p ≤ 0.12 s          ω_BW ≥ 4.0 rad/s and τ_p ≤ 0.20 s
C           ω_BW ≥ 2.5 rad/s and τ_p ≤ 0.12 s          ω_BW ≥ 1.5 rad/s and τ_p ≤ 0.17 s
==========  =========================================  ==========================================

Otherwise Level 3. Category C is entered for Classes I and IV only (the handbook's
Class II-L/III line is not entered); Category B has no bandwidth boundary. Where none is
defined the Level is NaN and ``reason`` says so: never a fighter Level for a transport.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.scoring.criteria._response import Response
from harness.scoring.criteria._system import FlatResult, SystemLike, as_rational, check_delay

RESPONSE_TYPES = ("attitude", "rate")
CATEGORIES = ("A", "B", "C")
CLASSES = ("I", "II", "III", "IV")

# (category, classes it applies to): ((Level-1 min ω_BW rad/s, max τ_p s), (Level 2))
BANDWIDTH_LEVELS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "A": ((6.5, 0.12), (4.0, 0.20)),
    "C": ((2.5, 0.12), (1.5, 0.17)),
}
BANDWIDTH_CLASSES: dict[str, tuple[str, ...]] = {
    "A": CLASSES,  # the Category A figure does not distinguish classes
    "C": ("I", "IV"),  # Cat C: Class I, II-C, IV line; the II-L/III line is not entered
}


@dataclass(frozen=True)
class BandwidthResult(FlatResult):
    """Bandwidth criterion values (NaN where undefined).

    Attributes
    ----------
    omega_180_rad_s : float
        First -180° phase crossing in the band (rad/s).
    gain_180_db : float
        Gain at ``omega_180`` (dB).
    bandwidth_phase_rad_s : float
        First -135° crossing in the band (rad/s).
    bandwidth_gain_rad_s : float
        First frequency in the band with gain = gain_180 + 6 dB (rad/s).
    bandwidth_rad_s : float
        By the rule of the response type: the phase bandwidth for an attitude response;
        the lesser of the two (the phase one alone if the gain one is undefined) for a
        rate response.
    gain_margin_limited : float
        1.0 when the rate rule took the gain bandwidth (the smaller), else 0.0.
    phase_delay_s : float
        τ_p (s).
    level : float
        1, 2 or 3 from :data:`BANDWIDTH_LEVELS`; NaN where no boundary is defined for the
        class and category.
    band_lo_rad_s : float
        Lower edge of the band searched (rad/s).
    reason : str
        Why a value is NaN ("" when all are defined).
    """

    omega_180_rad_s: float
    gain_180_db: float
    bandwidth_phase_rad_s: float
    bandwidth_gain_rad_s: float
    bandwidth_rad_s: float
    gain_margin_limited: float
    phase_delay_s: float
    level: float
    band_lo_rad_s: float
    reason: str = ""


def _check(value: str, allowed: tuple[str, ...], name: str) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


def level_defined(category: str = "A", aircraft_class: str = "IV") -> str:
    """ "" when the bandwidth criterion has a Level boundary for this category and class,
    else the reason it has none."""
    _check(category, CATEGORIES, "category")
    _check(aircraft_class, CLASSES, "class")
    if category not in BANDWIDTH_LEVELS:
        return f"no bandwidth boundary defined for Category {category}"
    if aircraft_class not in BANDWIDTH_CLASSES[category]:
        return f"no bandwidth boundary entered for Class {aircraft_class} in Category {category}"
    return ""


def bandwidth_level(
    bandwidth_rad_s: float,
    phase_delay_s: float,
    category: str = "A",
    aircraft_class: str = "IV",
) -> float:
    """Level (1, 2, 3) from the bandwidth/phase-delay boundaries; NaN where the handbook
    defines none for the category and class (``level_defined``).

    An undefined phase delay (no -180° crossing) satisfies any phase-delay limit: only
    the bandwidth boundary applies. An undefined bandwidth gives NaN.
    """
    if level_defined(category, aircraft_class) or not np.isfinite(bandwidth_rad_s):
        return float("nan")
    tau = 0.0 if not np.isfinite(phase_delay_s) else phase_delay_s
    for level, (w_min, tau_max) in enumerate(BANDWIDTH_LEVELS[category], start=1):
        if bandwidth_rad_s >= w_min and tau <= tau_max:
            return float(level)
    return 3.0


def phase_delay_s(response: Response, omega_180_rad_s: float) -> float:
    """``τ_p = -(φ(2ω180) + 180°) / (2ω180)`` with φ converted to rad (s)."""
    if not np.isfinite(omega_180_rad_s):
        return float("nan")
    return phase_delay_of(response.phase_deg(2.0 * omega_180_rad_s), omega_180_rad_s)


def phase_delay_of(phase_2w180_deg: float, omega_180_rad_s: float) -> float:
    """``τ_p`` (s) from the phase at ``2 ω180`` (deg)."""
    w2 = 2.0 * omega_180_rad_s
    return float(-np.deg2rad(phase_2w180_deg + 180.0) / w2)


def bandwidth(
    system: SystemLike,
    delay_s: float = 0.0,
    category: str = "A",
    response_type: str = "rate",
    aircraft_class: str = "IV",
    band_lo_rad_s: float = 0.0,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> BandwidthResult:
    """Bandwidth criterion of an attitude response ``theta/F``.

    Parameters
    ----------
    system : TransferFunction, StateSpace or (num, den)
        Attitude response to the pilot's input, in the positive sense (nose-up attitude
        per nose-up input: pass ``-G`` for an elevator-sense command). Proper, SISO.
    delay_s : float
        Extra pure time delay (s) applied exactly.
    category : {"A", "B", "C"}
        Flight-phase category for the Level boundaries.
    response_type : {"attitude", "rate"}
        Which bandwidth rule applies (module docstring).
    aircraft_class : {"I", "II", "III", "IV"}
    band_lo_rad_s : float
        Crossings below this frequency (rad/s) are not the criterion's: e.g. a fraction of
        the short-period frequency, so a lightly damped phugoid's -180° is not taken.
    omega_range_rad_s : (float, float), optional
        Frequency grid (rad/s); default from the system's poles, zeros and delay.

    Returns
    -------
    BandwidthResult
    """
    resp = Response(as_rational(system), check_delay(delay_s), omega_range_rad_s)
    return bandwidth_of(resp, category, response_type, aircraft_class, band_lo_rad_s)


def bandwidth_of(
    resp: Response,
    category: str = "A",
    response_type: str = "rate",
    aircraft_class: str = "IV",
    band_lo_rad_s: float = 0.0,
) -> BandwidthResult:
    """``bandwidth`` of an attitude response already computed (parameters as there)."""
    lo = check_band(category, response_type, aircraft_class, band_lo_rad_s)
    w180s = [w for w in resp.phase_crossings(-180.0) if w >= lo]
    w135s = [w for w in resp.phase_crossings(-135.0) if w >= lo]
    g180 = resp.gain_db(w180s[0]) if w180s else float("nan")
    gains = resp.gain_crossings(g180 + 6.0) if w180s else []
    tau_p = phase_delay_s(resp, w180s[0] if w180s else float("nan"))
    band = (float(resp.omega[0]), float(resp.omega[-1]))
    return bandwidth_result(band, category, response_type, aircraft_class, lo,
                            (w180s, w135s, gains), g180, tau_p)  # fmt: skip


def check_band(
    category: str, response_type: str, aircraft_class: str, band_lo_rad_s: float
) -> float:
    """The band's lower edge (rad/s) once the criterion's settings are checked."""
    _check(response_type, RESPONSE_TYPES, "response_type")
    level_defined(category, aircraft_class)
    lo = float(band_lo_rad_s)
    if not (np.isfinite(lo) and lo >= 0):
        raise ValueError(f"band_lo_rad_s must be finite and >= 0, got {band_lo_rad_s!r}")
    return lo


def bandwidth_result(
    grid_rad_s: tuple[float, float],
    category: str,
    response_type: str,
    aircraft_class: str,
    lo: float,
    crossings: tuple[list[float], list[float], list[float]],
    g180: float,
    tau_p: float,
) -> BandwidthResult:
    """The criterion from the response's searches: ``crossings`` = (its -180° and
    -135° crossings in the band, its crossings of ``g180 + 6 dB``) (rad/s), ``g180``
    its gain at the first -180° crossing (dB), ``tau_p`` its phase delay (s);
    ``grid_rad_s`` its grid's ends (for the reasons)."""
    w180s, w135s, gains = crossings
    no_level = level_defined(category, aircraft_class)
    nan = float("nan")
    band = f"{max(lo, grid_rad_s[0]):.3g}-{grid_rad_s[1]:.3g} rad/s"
    reasons: list[str] = []
    w180 = w180s[0] if w180s else nan
    if not w180s:
        reasons.append(f"no -180 deg crossing in {band}")
    w_phase = w135s[0] if w135s and (not w180s or w135s[0] <= w180) else nan
    if not np.isfinite(w_phase):
        reasons.append(f"no -135 deg crossing in {band} below omega_180")
    w_gain = nan
    if w180s:
        below = [w for w in gains if lo <= w <= w180]
        w_gain = below[0] if below else nan
    if response_type == "attitude":
        bw, limited = w_phase, 0.0
    else:
        candidates = [w for w in (w_phase, w_gain) if np.isfinite(w)]
        bw = min(candidates) if candidates else nan
        limited = float(np.isfinite(w_gain) and np.isfinite(w_phase) and w_gain < w_phase)
    if no_level:
        reasons.append(no_level)
    return BandwidthResult(
        omega_180_rad_s=w180,
        gain_180_db=g180,
        bandwidth_phase_rad_s=w_phase,
        bandwidth_gain_rad_s=w_gain,
        bandwidth_rad_s=bw,
        gain_margin_limited=limited,
        phase_delay_s=tau_p,
        level=bandwidth_level(bw, tau_p, category, aircraft_class),
        band_lo_rad_s=lo,
        reason="; ".join(reasons),
    )
