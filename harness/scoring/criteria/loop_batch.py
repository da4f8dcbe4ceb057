"""``loop.loop_analysis_gains`` of many pilot–vehicle loops at once: the loops sharing a
frequency grid as the rows of one array (``_loop_rows.LoopRows``), their phase
crossings, critical gains, gain crossovers and phase margins searched over all rows
together. The same definitions and operations as the one-loop path in ``loop.py``; only
the number of numpy calls changes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from harness.core.memo import arrays_key
from harness.scoring.criteria._loop_rows import LoopRows
from harness.scoring.criteria._response import frequency_grid, log_grid, system_range
from harness.scoring.criteria._system import (
    Rational,
    SystemLike,
    as_rational,
    check_delay,
    check_positive,
)
from harness.scoring.criteria.loop import (
    _PILOTS,
    LoopResult,
    _signed_pilot,
    critical_gain,
    loop_result,
    open_loop,
    small_gain_stable_many,
    wrap_phase_margin,
)

Loop = tuple[SystemLike, Sequence[float], Sequence[float], float]


def loop_analysis_many(
    loops: Sequence[Loop],
    gains: Sequence[Sequence[float]],
    pilot_sense: float = -1.0,
    omega_range_rad_s: tuple[float, float] | None = None,
) -> list[list[LoopResult]]:
    """``loop_analysis_gains`` of many loops ``(controlled_element, pilot_num,
    pilot_den, delay_s)``, ``gains[v]`` those of ``loops[v]``: the loops of one grid as
    one array, every search over all its rows at once."""
    ks = [[check_positive(g, "gain") for g in row] for row in gains]
    delays = [check_delay(loop[3]) for loop in loops]
    parts = [loop_parts(loop, pilot_sense) for loop in loops]
    grids = _Grids()
    by_grid: dict[int, list[int]] = {}
    omegas: dict[int, np.ndarray] = {}
    for v, (loop, factors) in enumerate(zip(loops, parts, strict=True)):
        lo, hi = omega_range_rad_s or system_range(
            open_loop(loop[0], loop[1], loop[2], pilot_sense), delays[v]
        )
        omega = grids.of(factors, lo, hi)
        by_grid.setdefault(id(omega), []).append(v)
        omegas[id(omega)] = omega
    out: list[list[LoopResult]] = [[] for _ in loops]
    for key, group in by_grid.items():
        found = _analyse([parts[v] for v in group], [delays[v] for v in group],
                         [ks[v] for v in group], omegas[key])  # fmt: skip
        for v, results in zip(group, found, strict=True):
            out[v] = results
    return out


def loop_parts(loop: Loop, pilot_sense: float = -1.0) -> tuple[Rational, ...]:
    """The loop's rational part ``pilot_sense · Y_p · Y_c`` as factors: ``(pilot, Y_c)``
    where ``open_loop`` gives a product of the two (``Y_c`` in state space), else the
    product alone (its values from its polynomials, as ``open_loop``'s)."""
    yc = as_rational(loop[0], "controlled_element")
    if yc.ss is None:
        return (open_loop(yc, loop[1], loop[2], pilot_sense),)
    if pilot_sense not in (-1.0, 1.0):
        raise ValueError(f"pilot_sense must be +1 or -1, got {pilot_sense!r}")
    num, den = np.asarray(loop[1], float), np.asarray(loop[2], float)
    pilot, _ = _PILOTS.get(arrays_key(num, den, np.array(pilot_sense)),
                           lambda: _signed_pilot(num, den, pilot_sense))  # fmt: skip
    return (pilot, yc)


class _Grids:
    """``frequency_grid`` of loops from their factors' grids: a product's roots are its
    factors', so its grid is the union of theirs; one array per distinct grid."""

    def __init__(self) -> None:
        self._grids: dict[tuple, np.ndarray] = {}

    def of(self, factors: tuple[Rational, ...], lo: float, hi: float) -> np.ndarray:
        """The grid of the product of ``factors`` on ``[lo, hi]`` (rad/s)."""
        own = [self._own(f, lo, hi) for f in factors]
        plain = self._get((None, lo, hi), lambda: log_grid(lo, hi))
        extra = tuple(id(f) for f, g in zip(factors, own, strict=True) if g.size != plain.size)
        if len(factors) == 1:
            return own[0] if extra else plain
        if not extra:
            return plain
        return self._get((extra, lo, hi), lambda: np.unique(np.concatenate(own)))

    def _own(self, factor: Rational, lo: float, hi: float) -> np.ndarray:
        return self._get((id(factor), lo, hi), lambda: frequency_grid(factor, lo, hi))

    def _get(self, key: tuple, make: Callable[[], np.ndarray]) -> np.ndarray:
        if key not in self._grids:
            self._grids[key] = make()
        return self._grids[key]


def _structure(
    factors: tuple[Rational, ...], lowest: dict[int, tuple[float, float]]
) -> tuple[np.ndarray, int, float]:
    """The product's poles, origin order and low-frequency gain from its factors' (the
    product's polynomials' lowest non-zero coefficients are its factors' products);
    ``lowest``: each factor's lowest non-zero numerator and denominator coefficients,
    filled as met."""
    if len(factors) == 1:
        f = factors[0]
        return f.poles(), f.origin_order(), f.low_frequency_gain()
    num, den = 1.0, 1.0
    for f in factors:
        if id(f) not in lowest:
            lowest[id(f)] = (float(f.num[np.flatnonzero(f.num)[-1]]),
                             float(f.den[np.flatnonzero(f.den)[-1]]))  # fmt: skip
        n, d = lowest[id(f)]
        num, den = num * n, den * d
    poles = np.concatenate([f.poles() for f in factors])
    return poles, sum(f.origin_order() for f in factors), num / den


def _analyse(
    parts: list[tuple[Rational, ...]],
    delays: list[float],
    ks: list[list[float]],
    omega: np.ndarray,
) -> list[list[LoopResult]]:
    """``loop_analysis_gains`` of loops sharing the grid ``omega``."""
    lowest: dict[int, tuple[float, float]] = {}
    structures = [_structure(f, lowest) for f in parts]
    low = [-90.0 * order - (0.0 if gain > 0 else 180.0) for _, order, gain in structures]
    rows = LoopRows(parts, delays, low, omega)
    phases = rows.phase_crossings_every(-180.0, 360.0)
    owner = np.array([v for v, (cross, _) in enumerate(phases) for _ in cross], dtype=int)
    w_at = np.array([w for cross, _ in phases for w in cross], dtype=float)
    k_flat = (1.0 / np.abs(rows.values(owner, w_at))).tolist() if owner.size else []
    low_phase = np.rad2deg(rows.phase_rad[:, 0]).tolist()
    stable = small_gain_stable_many(structures, low_phase)
    criticals, at = [], 0
    for v, (cross, targets) in enumerate(phases):
        k_at = k_flat[at : at + len(cross)]
        at += len(cross)
        criticals.append(critical_gain(structures[v], low_phase[v], cross, targets, k_at,
                                       stable[v]))  # fmt: skip
    member = [v for v, row in enumerate(ks) for _ in row]
    flat_k = [k for row in ks for k in row]
    gcs = rows.gain_crossings(member, [-20.0 * np.log10(k) for k in flat_k])
    gc_owner = np.array([v for v, row in zip(member, gcs, strict=True) for _ in row], dtype=int)
    w_gc = np.array([w for row in gcs for w in row], dtype=float)
    pm_flat = wrap_phase_margin(rows.phase_deg_within(gc_owner, w_gc)).tolist()
    out: list[list[LoopResult]] = [[] for _ in parts]
    at = 0
    for v, k, w_gcs in zip(member, flat_k, gcs, strict=True):
        pms = pm_flat[at : at + len(w_gcs)]
        at += len(w_gcs)
        out[v].append(loop_result(k, w_gcs, pms, criticals[v]))
    return out
