"""PIO onset gain: the smallest pilot gain whose ROVER level exceeds a threshold.

The paper tuned each pilot's gain to PIO onset by hand; here a log-spaced scan
brackets it and repeated k-section refines the bracket. Every scan is one batch of
runs, so a search costs a handful of batched simulations; searches fly in lockstep
(``find_onsets``), so several cost about what one does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any

import numpy as np
from typing_extensions import TypedDict

from harness.campaign.onset_config import OnsetConfig
from harness.campaign.spec import RunSpec
from harness.core.errors import UserError
from harness.execution.runner import fly_batch
from harness.plants.registry import plant_kind

OnsetProgress = Callable[[int, int, str, float | None, float | None], None]
"""Told as a search narrows: ``(search number from 1, searches, scenario name, lower,
upper)``; the bracket ends are gains, ``None`` while not yet found."""


@dataclass(frozen=True)
class OnsetResult:
    """Bracket of the onset gain.

    Attributes
    ----------
    lower, upper : float
        Largest gain found at or below the threshold and smallest above it; ``None`` if
        the range holds no such gain.
    level_lower_pct, level_upper_pct : float
        ROVER levels there.
    runs : int
        Simulations flown.
    """

    lower: float | None
    upper: float | None
    level_lower_pct: float
    level_upper_pct: float
    runs: int

    @property
    def gain(self) -> float | None:
        """The onset gain: the upper end of the bracket (PIO just present)."""
        return self.upper


def find_onset(
    spec: RunSpec,
    config: OnsetConfig | None = None,
    progress: Callable[[float | None, float | None], None] | None = None,
) -> OnsetResult:
    """Bracket and refine the onset gain of ``spec``'s pilot (other parameters fixed).

    ``progress(lower, upper)`` is told the bracket after the scan and after each
    refinement (``None`` for an end not found).
    """
    return find_onsets([spec], config, [progress])[0]


Tell = Callable[[float | None, float | None], None]


def find_onsets(
    specs: list[RunSpec],
    config: OnsetConfig | None = None,
    progress: list[Tell | None] | None = None,
) -> list[OnsetResult]:
    """``find_onset`` of each of ``specs``, the searches in lockstep: each round flies
    the gains of every unfinished search as one ``fly_batch`` (runs of other pilot models
    share its batches), so a round costs about one simulation whatever the number of
    searches. Each search flies the gains it would alone, so its result is the same.

    ``progress[i]`` is told search i's bracket as ``find_onset``'s ``progress``.
    """
    config = config or OnsetConfig()
    tells = progress or [None] * len(specs)
    searches = [_search(config, tell or _silent) for tell in tells]
    results: list[OnsetResult | None] = [None] * len(specs)
    asked = {i: next(search) for i, search in enumerate(searches)}  # the scans
    while asked:
        levels = _levels_of([(specs[i], gains) for i, gains in asked.items()])
        for (i, _), got in zip(list(asked.items()), levels, strict=True):
            try:
                asked[i] = searches[i].send(got)
            except StopIteration as done:
                results[i] = done.value
                del asked[i]
    return [r for r in results if r is not None]


def _silent(lower: float | None, upper: float | None) -> None:
    pass


def _search(config: OnsetConfig, tell: Tell) -> Generator[np.ndarray, np.ndarray, OnsetResult]:
    """One onset search: yields the gains to fly next, is sent their ROVER levels, and
    returns the bracket (a log-spaced scan, then k-section while the bracket is wider
    than ``rel_tol``)."""
    tell(None, None)
    gains = np.geomspace(config.gain_min, config.gain_max, config.points * 2)
    levels = yield gains
    runs = len(gains)
    above = np.flatnonzero(levels > config.threshold_pct)
    if above.size == 0:
        return OnsetResult(float(gains[-1]), None, float(levels[-1]), np.nan, runs)
    if above[0] == 0:
        return OnsetResult(None, float(gains[0]), np.nan, float(levels[0]), runs)
    i = above[0]
    lo, hi, level_lo, level_hi = gains[i - 1], gains[i], levels[i - 1], levels[i]
    tell(float(lo), float(hi))
    while (hi - lo) / hi > config.rel_tol:
        inner = np.geomspace(lo, hi, config.points + 2)[1:-1]
        inner_levels = yield inner
        runs += len(inner)
        exceed = np.flatnonzero(inner_levels > config.threshold_pct)
        j = exceed[0] if exceed.size else len(inner)
        if j > 0:
            lo, level_lo = inner[j - 1], inner_levels[j - 1]
        if j < len(inner):
            hi, level_hi = inner[j], inner_levels[j]
        tell(float(lo), float(hi))
    return OnsetResult(float(lo), float(hi), float(level_lo), float(level_hi), runs)


LEVEL = frozenset({"pio_level_pct"})  # all a probe needs: its scorers alone run


def _levels_of(probes: list[tuple[RunSpec, np.ndarray]]) -> list[np.ndarray]:
    """ROVER level of each ``(spec, gains)`` at each of its gains, all flown in one
    ``fly_batch``; a run that left its envelope counts as ``inf``.

    A departure counts as PIO (conservative: in these loops it is the oscillation that
    takes the aircraft out). A run that *failed* says nothing about PIO: it is an error.
    """
    specs = [with_gain(spec, g) for spec, gains in probes for g in gains]
    rows = iter([o.row for o in fly_batch(specs, columns=LEVEL)])
    out = []
    for spec, gains in probes:
        levels = []
        for gain in gains:
            row = next(rows)
            if row["status"] == "failed":
                raise UserError(f"onset search of {spec.name!r}: the run at gain {gain:.4g} "
                                f"failed: {row['reason']}")  # fmt: skip
            levels.append(row["pio_level_pct"] if row["status"] == "ok" else np.inf)
        out.append(np.array(levels))
    return out


def onset_key(reference: RunSpec) -> str:
    """Scenarios that differ only in name, seed or gain share one onset search."""
    return reference.model_copy(update={"seed": 0}).run_id()


def with_gain(spec: RunSpec, gain: float) -> RunSpec:
    """``spec`` flown at pilot gain ``gain`` (and no onset factor left to resolve)."""
    pilot = spec.pilot.model_copy(update={"gain": float(gain), "gain_onset_factor": None})
    return spec.model_copy(update={"pilot": pilot})


def search_onsets(
    bases: list[RunSpec],
    config: OnsetConfig,
    known: dict[str, OnsetResult] | None = None,
    progress: OnsetProgress | None = None,
) -> dict[str, tuple[RunSpec, OnsetResult]]:
    """The onset of each distinct scenario in ``bases``, by ``search_key``.

    Each scenario is searched once, unless ``known`` (from a resumed store) has it; the
    searches fly in lockstep (``find_onsets``). ``progress`` is told each search's
    bracket as it narrows (``OnsetProgress``). A
    scenario whose plant has no ROVER score has no onset: a ``UserError``.
    """
    known = known or {}
    for base in bases:
        if plant_kind(base.plant.kind).rover is None:
            raise UserError(
                f"scenario {base.name!r}: plant.kind {base.plant.kind!r} has no ROVER score, "
                "so it has no PIO onset to search (onset needs an aircraft plant)"
            )
    todo: dict[str, RunSpec] = {}
    for reference, key in references(bases, config):
        todo.setdefault(key, reference)
    searches = [key for key in todo if key not in known]

    def teller(n: int, ref: RunSpec) -> Tell:
        def tell(lo: float | None, hi: float | None) -> None:
            if progress is not None:
                progress(n, len(searches), ref.name, lo, hi)

        return tell

    tells: list[Tell | None] = [teller(n, todo[k]) for n, k in enumerate(searches, 1)]
    results = dict(zip(searches, find_onsets([todo[k] for k in searches], config, tells),
                       strict=True))  # fmt: skip
    return {key: (reference, known[key] if key in known else results[key])
            for key, reference in todo.items()}  # fmt: skip


def k_crit_of(run: RunSpec) -> float | None:
    """The gain at which the run's linear pilot-vehicle loop is neutrally stable; None if
    its plant has no linear model or the loop has no such gain."""
    build_loop = plant_kind(run.plant.kind).linear_loop
    if build_loop is None:
        return None
    from harness.scoring.criteria.pilot_vehicle import loop_analysis_of  # python-control

    k_crit = loop_analysis_of(build_loop(run)).k_crit
    return k_crit if math.isfinite(k_crit) else None


def with_kcrit_gain(run: RunSpec) -> RunSpec:
    """``run`` flown at ``pilot.gain_kcrit_factor × k_crit``, the gain at which its linear
    pilot-vehicle loop is neutrally stable (no flying needed); unchanged without a factor."""
    factor = run.pilot.gain_kcrit_factor
    if factor is None:
        return run
    if plant_kind(run.plant.kind).linear_loop is None:
        raise UserError(
            f"run {run.name!r}: pilot.gain_kcrit_factor needs a plant with a linear model; "
            f"plant.kind {run.plant.kind!r} has none"
        )
    k_crit = k_crit_of(run)
    if k_crit is None:
        raise UserError(
            f"run {run.name!r}: its pilot-vehicle loop has no critical gain (k_crit is "
            f"undefined: the loop is unstable at small gain or never neutrally stable); "
            f"set pilot.gain instead of gain_kcrit_factor"
        )
    pilot = run.pilot.model_copy(update={"gain": factor * k_crit, "gain_kcrit_factor": None})
    return run.model_copy(update={"pilot": pilot})


def resolve_onsets(
    runs: list[RunSpec],
    bases: list[RunSpec],
    config: OnsetConfig,
    known: dict[str, OnsetResult] | None = None,
    progress: OnsetProgress | None = None,
) -> tuple[list[RunSpec], dict[str, tuple[RunSpec, OnsetResult]]]:
    """Replace every ``gain_onset_factor`` by ``factor × onset gain`` of its scenario,
    and every ``gain_kcrit_factor`` by ``factor × k_crit`` of its run (``with_kcrit_gain``).

    Returns the resolved runs and ``search_onsets``' result for their scenarios. A
    scenario whose pilot never reaches PIO in the searched range is a user error (widen
    ``onset.gain_max``).
    """
    runs = [with_kcrit_gain(run) for run in runs]
    searched = [
        b for r, b in zip(runs, bases, strict=True) if r.pilot.gain_onset_factor is not None
    ]
    keys = iter(references(searched, config))  # one per searched run, in order
    found = search_onsets(searched, config, known, progress)
    resolved = []
    for run, base in zip(runs, bases, strict=True):
        factor = run.pilot.gain_onset_factor
        if factor is None:
            resolved.append(run)
            continue
        onset = found[next(keys)[1]][1]
        if onset.gain is None or onset.lower is None:
            raise UserError(
                f"scenario {base.name!r}: no PIO onset of pilot {base.pilot.model!r} in "
                f"[{config.gain_min}, {config.gain_max}] (level {onset.level_lower_pct:.3g} % "
                f"at the top); widen onset.gain_min/gain_max or set pilot.gain"
            )
        pilot = run.pilot.model_copy(update={"gain": factor * onset.gain})
        resolved.append(run.model_copy(update={"pilot": pilot}))
    return resolved, found


def references(bases: list[RunSpec], config: OnsetConfig) -> list[tuple[RunSpec, str]]:
    """Per base: the reference run of its onset search and the search's key (computed
    once per distinct base object: a sweep's runs share their scenario's base)."""
    seen: dict[int, tuple[RunSpec, str]] = {}
    out = []
    for base in bases:
        if id(base) not in seen:
            reference = with_gain(base, config.gain_min)
            seen[id(base)] = (reference, search_key(reference, config))
        out.append(seen[id(base)])
    return out


def search_key(reference: RunSpec, config: OnsetConfig) -> str:
    """What an onset search depends on: the scenario (``onset_key``) and the search."""
    return f"{onset_key(reference)}:{config.model_dump_json()}"


class OnsetRow(TypedDict):
    """One row of ``onset_table`` as the store keeps it (``store.meta("onsets", ...)``)."""

    key: str
    scenario: str
    pilot: str
    onset_gain: float | None
    lower: float | None
    upper: float | None
    level_lower_pct: float | None
    level_upper_pct: float | None
    runs: int


ONSET_TABLE = list[OnsetRow]  # the shape of the stored onset table


def known_onsets(table: list[dict[str, Any]] | None) -> dict[str, OnsetResult]:
    """``onset_table`` rows stored by an earlier start, by search key."""
    fields = ("lower", "upper", "level_lower_pct", "level_upper_pct", "runs")
    return {row["key"]: OnsetResult(*(row[f] for f in fields)) for row in table or []}


def onset_table(found: dict[str, tuple[RunSpec, OnsetResult]]) -> list[dict[str, Any]]:
    """One row per onset search: scenario, pilot, bracket and levels (for the report)."""
    return [
        {
            "key": key,
            "scenario": ref.name,
            "pilot": ref.pilot.model,
            "onset_gain": res.gain,
            "lower": res.lower,
            "upper": res.upper,
            "level_lower_pct": res.level_lower_pct,
            "level_upper_pct": res.level_upper_pct,
            "runs": res.runs,
        }
        for key, (ref, res) in found.items()
    ]
