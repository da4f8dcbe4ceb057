"""Crossings of many frequency responses at once: the brackets of every response found
on its own grid, then refined together in one ``refine`` call, each evaluation of all
open brackets one batched solve over the responses' realizations.

The same crossings as ``Response.phase_crossings_every`` and ``Response.gain_crossings``
(same brackets, same iteration); only the number of numpy calls changes. Frequencies in
rad/s, phases in degrees, gains in dB.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import numpy as np

from harness.scoring.criteria._response import Response, refine_rows


class ResponseStack:
    """``log10 |G|`` and the principal angle of G for many ``Response`` objects at
    ``(member, ω)`` pairs: responses given in state space with one state dimension share
    one batched dense solve of ``(jω I - A) x = B``; others are evaluated one by one.

    Parameters
    ----------
    responses : sequence of Response
    """

    def __init__(self, responses: Sequence[Response]) -> None:
        self.responses = list(responses)
        self.delay_s = np.array([r.delay_s for r in responses])
        self._groups: dict[int | None, list[int]] = {}
        for v, r in enumerate(responses):
            ss = r.rational.ss
            self._groups.setdefault(None if ss is None else ss[0].shape[0], []).append(v)
        self._stacks = {
            n: tuple(np.stack([responses[v].rational.ss[k] for v in group]) for k in range(4))  # type: ignore[index]
            for n, group in self._groups.items()
            if n is not None
        }
        self._position = np.zeros(len(responses), dtype=int)
        self._group_of = np.zeros(len(responses), dtype=int)  # each response's group
        for g, group in enumerate(self._groups.values()):
            self._position[group] = np.arange(len(group))
            self._group_of[group] = g

    def log10_abs_angle(
        self, member: np.ndarray, omega: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(log10 |G_member[i](jω_i)|, angle in rad)`` for every pair i."""
        log_abs = np.empty(member.size)
        angle = np.empty(member.size)
        group_of = self._group_of[member]
        for g, n in enumerate(self._groups):
            rows = np.flatnonzero(group_of == g)
            if not rows.size:
                continue
            s = 1j * omega[rows]
            if n is None:
                for i in rows:
                    rat = self.responses[member[i]].rational
                    log_abs[i], angle[i] = (float(x) for x in rat.log10_abs_angle(1j * omega[i]))
                continue
            a, b, c, d = self._stacks[n]
            at = self._position[member[rows]]
            x = np.linalg.solve(s[:, None, None] * np.eye(n) - a[at], b[at])
            h = (c[at] @ x + d[at])[:, 0, 0]
            with np.errstate(divide="ignore"):
                log_abs[rows], angle[rows] = np.log10(np.abs(h)), np.angle(h)
        return log_abs, angle

    def values(self, member: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Complex ``G(jω) e^{-jωτ}`` of every pair (as ``Response.value``)."""
        log_abs, angle = self.log10_abs_angle(member, omega)
        return 10.0**log_abs * np.exp(1j * angle) * np.exp(-1j * omega * self.delay_s[member])

    def phase_deg(self, member: np.ndarray, omega: np.ndarray, guess_rad: np.ndarray) -> np.ndarray:
        """Continuous phase (deg) of every pair: the principal angle moved to the branch of
        ``guess_rad`` (the rational part's unwrapped phase nearby), minus ``ωτ``."""
        p = self.log10_abs_angle(member, omega)[1]
        p = p + 2 * np.pi * np.round((guess_rad - p) / (2 * np.pi))
        return np.rad2deg(p - omega * self.delay_s[member])

    def phase_deg_within(self, member: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """``Response.phase_deg_within`` of every pair (frequencies inside the grids)."""
        keyed, phases, lo, span = self._grids
        guess = np.interp(np.log(omega) - lo + member * span, keyed, phases)
        return self.phase_deg(member, omega, guess)

    @cached_property
    def flat(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(ω, phase deg, gain dB, starts)``: every response's grid (rad/s), continuous
        phase and gain on it, concatenated in member order; member v's are
        ``[starts[v], starts[v + 1])``."""
        sizes = [r.omega.size for r in self.responses]
        starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        omega = np.concatenate([r.omega for r in self.responses])
        phase = np.rad2deg(np.concatenate([r.phase_rad for r in self.responses]))
        return omega, phase, np.concatenate([r.mag_db for r in self.responses]), starts

    @cached_property
    def _grids(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        """Every response's ``log ω`` grid shifted to a span of its own, concatenated in
        member order, with its unwrapped rational phase: one ``np.interp`` then serves
        every member (a frequency inside member v's grid falls in v's span only)."""
        logs = [np.log(r.omega) for r in self.responses]
        lo = min(float(x[0]) for x in logs)
        span = max(float(x[-1]) for x in logs) - lo + 1.0
        keyed = np.concatenate([x - lo + v * span for v, x in enumerate(logs)])
        phases = np.concatenate([r._rational_phase_rad for r in self.responses])
        return keyed, phases, lo, span


def phase_crossings_every(
    stack: ResponseStack, base_deg: float, period_deg: float = 360.0
) -> list[tuple[list[float], list[float]]]:
    """``Response.phase_crossings_every(base, period, with_targets=True)`` of every
    response of ``stack``, all brackets refined together: ``(freqs, targets)`` each."""
    found: list[list[tuple[float, float]]] = [[] for _ in stack.responses]
    parts = []
    for v, r in enumerate(stack.responses):
        phase = np.rad2deg(r.phase_rad)
        u = (phase - base_deg) / period_deg
        level = np.floor(u)
        found[v] = [(float(r.omega[j]), float(base_deg + period_deg * level[j]))
                    for j in np.flatnonzero(u == level)]  # fmt: skip
        i = np.flatnonzero(level[:-1] != level[1:])
        target = base_deg + period_deg * np.maximum(level[i], level[i + 1])
        v_lo, v_hi = phase[i] - target, phase[i + 1] - target
        keep = v_lo * v_hi < 0
        parts.append((np.full(keep.sum(), v), i[keep], target[keep], v_lo[keep], v_hi[keep]))
    member, i, target, v_lo, v_hi = (np.concatenate(x) for x in zip(*parts, strict=True))
    member, i = member.astype(int), i.astype(int)
    if member.size:
        roots = _refine_phase(stack, member, i, target, v_lo, v_hi)
        for v, w, t in zip(member, roots, target, strict=True):
            found[v].append((float(w), float(t)))
    out = []
    for pairs in found:
        pairs.sort()
        out.append(([w for w, _ in pairs], [t for _, t in pairs]))
    return out


def _refine_phase(
    stack: ResponseStack,
    member: np.ndarray,
    i: np.ndarray,
    target: np.ndarray,
    v_lo: np.ndarray,
    v_hi: np.ndarray,
) -> np.ndarray:
    """Roots of ``phase - target`` in grid step ``i`` of each member's grid (rad/s)."""
    omega, _, _, starts = stack.flat
    at = starts[member] + i
    lo, hi = omega[at], omega[at + 1]
    return refine_rows(lambda w, at: stack.phase_deg_within(member[at], w) - target[at],
                       lo, hi, v_lo, v_hi)  # fmt: skip


def phase_crossings(stack: ResponseStack, target_deg: float) -> list[list[float]]:
    """``Response.phase_crossings(target_deg)`` of every response of ``stack``, all
    brackets refined together (rad/s, ascending); each response's cache of crossings
    for ``target_deg`` is filled, so its own later searches are free."""
    # every response's scan at once, on their phases concatenated (the steps between
    # two responses left out): numpy's elementwise operations, so the same brackets
    omega, phase, _, starts = stack.flat
    values = phase - target_deg
    s = np.sign(values)
    zeros = np.flatnonzero(s == 0)
    ch = np.flatnonzero(s[:-1] * s[1:] < 0)
    ch = ch[~np.isin(ch + 1, starts)]
    owner_zero = np.searchsorted(starts, zeros, side="right") - 1
    found: list[list[float]] = [[] for _ in stack.responses]
    for v, w in zip(owner_zero.tolist(), omega[zeros].tolist(), strict=True):
        found[v].append(w)
    member = np.searchsorted(starts, ch, side="right") - 1
    i, v_lo, v_hi = ch - starts[member], values[ch], values[ch + 1]
    if member.size:
        target = np.full(member.size, float(target_deg))
        for v, w in zip(member, _refine_phase(stack, member, i, target, v_lo, v_hi), strict=True):
            found[v].append(float(w))
    for r, freqs in zip(stack.responses, found, strict=True):
        freqs.sort()
        r.prime_phase_crossings(target_deg, freqs)
    return [list(x) for x in found]


def gain_crossings(
    stack: ResponseStack, member: Sequence[int], target_db: Sequence[float]
) -> list[list[float]]:
    """``stack.responses[member[k]].gain_crossings(target_db[k])`` for every k, all
    brackets refined together (frequencies rad/s, ascending)."""
    # every pair's scan at once, on their gains concatenated (the steps between two
    # pairs left out): numpy's elementwise operations, so the same brackets
    omega, _, mag, starts = stack.flat
    owners = np.asarray(member, dtype=int)
    sizes = starts[owners + 1] - starts[owners]
    begin = np.concatenate([[0], np.cumsum(sizes)]).astype(int)  # each pair's, here
    at = np.arange(begin[-1]) + np.repeat(starts[owners] - begin[:-1], sizes)
    values = mag[at] - np.repeat(np.asarray(target_db, float), sizes)
    s = np.sign(values)
    zeros = np.flatnonzero(s == 0)
    ch = np.flatnonzero(s[:-1] * s[1:] < 0)
    ch = ch[~np.isin(ch + 1, begin)]
    found: list[list[float]] = [[] for _ in owners]
    pair = np.searchsorted(begin, zeros, side="right") - 1
    for k, w in zip(pair.tolist(), omega[at[zeros]].tolist(), strict=True):
        found[k].append(w)
    row = np.searchsorted(begin, ch, side="right") - 1
    owner, tgt = owners[row], np.asarray(target_db, float)[row]
    lo, hi, f_lo, f_hi = omega[at[ch]], omega[at[ch] + 1], values[ch], values[ch + 1]
    if row.size:

        def f(w: np.ndarray, at: np.ndarray) -> np.ndarray:
            return 20.0 * stack.log10_abs_angle(owner[at], w)[0] - tgt[at]

        for k, w in zip(row.astype(int), refine_rows(f, lo, hi, f_lo, f_hi), strict=True):
            found[k].append(float(w))
    return [sorted(x) for x in found]
