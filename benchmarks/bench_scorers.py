"""The non-criteria scorers and row assembly per run over campaigns/paper_stage1.yaml,
and their values.

Flies the resolved runs of paper_stage1 (1326) batch after batch in this process
(``fly_batches``, one record buffer) scoring every column but the criteria (the runner's
``columns``: ROVER, tracking, oscillation, actuation, the plant's own, status, outcome
and the parameter columns), and times ``score_batch`` with ``time.process_time``: the
figure is that time over the campaign divided by its runs, against the whole flight's.

Every column of every row except the criteria and ``wall_time_s`` must equal the copy
in ``benchmarks/reference/`` (strings exactly, numbers within rtol 1e-12, NaN equal to
NaN) for paper_stage1, the quick start and a few JSBSim runs of paper_stage2 (made
before issue 19's scorer changes; regenerate with ``--store`` only where a definition
changes on purpose): else exit 1.
Run: ``.venv/bin/python benchmarks/bench_scorers.py [--store] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from bench_line import bench_line

from harness.campaign.campaign_file import load_campaign
from harness.execution import runner
from harness.execution.build import plant_of
from harness.execution.onset import resolve_onsets
from harness.execution.workers import blas_on_one_thread
from harness.scoring.columns import CRITERIA_COLUMNS, names

CAMPAIGNS = Path(__file__).parents[1] / "campaigns"
REFERENCE = Path(__file__).parent / "reference"
RTOL = 1e-12
JSBSIM_RUNS = 3  # of paper_stage2, spread over it
# score_batch without criteria before issue 19's scorer work (ms per run, this benchmark,
# 2 cores, 23 December 2026): the target is a third of it
BEFORE_MS = 1.90
SKIPPED = set(names(CRITERIA_COLUMNS)) | {"wall_time_s"}


class Timed:
    """``runner.score_batch`` wrapped to add up its process time (s)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._score = runner.score_batch

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return self._score(*args, **kwargs)
        finally:
            self.seconds += time.process_time() - start


def resolved(name: str) -> list:
    """The runs of campaign ``name``, onsets resolved."""
    campaign = load_campaign(CAMPAIGNS / f"{name}.yaml")
    runs, _ = resolve_onsets(campaign.runs, campaign.bases, campaign.keys.onset)
    return runs


def fly(runs: list) -> tuple[pd.DataFrame, float, float]:
    """Every non-criteria column of ``runs`` (in their order), the process time of
    ``score_batch`` and of the whole flight (s)."""
    columns = frozenset(names(plant_of(runs[0]).columns)) - SKIPPED
    timed = Timed()
    runner.score_batch = timed
    rows: dict[int, dict] = {}
    start = time.process_time()
    try:
        for batch in runner.fly_batches(runs, reuse_records=True, columns=columns):
            rows.update((i, outcome.row) for i, outcome in batch)
    finally:
        runner.score_batch = timed._score
    total_s = time.process_time() - start
    frame = pd.DataFrame([rows[i] for i in range(len(runs))])
    return frame.drop(columns=[c for c in frame.columns if c in SKIPPED]), timed.seconds, total_s


def check(name: str, frame: pd.DataFrame, store: bool) -> tuple[int, float]:
    """Compare ``frame`` with the stored reference (or store it): the number of
    mismatched columns and the largest relative difference of a numeric one."""
    path = REFERENCE / f"scorers_{name}.parquet"
    if store:
        frame.to_parquet(path, compression="zstd")
        frame = pd.read_parquet(path)  # what a later run compares against
    ref = pd.read_parquet(path)
    if list(ref.columns) != list(frame.columns) or len(ref) != len(frame):
        print(f"{name}: columns (or their order) or rows differ from {path.name}'s:",
              sorted(set(ref.columns) ^ set(frame.columns)), len(ref), len(frame))  # fmt: skip
        return 1, np.inf
    bad, worst = 0, 0.0
    for col in ref.columns:
        same, diff = _same(ref[col], frame[col])
        worst = max(worst, diff)
        if not same:
            bad += 1
            print(f"{name}: {col} differs from {path.name} (max rel diff {diff:.2e})")
    return bad, worst


def _same(a: pd.Series, b: pd.Series) -> tuple[bool, float]:
    """Whether two columns are equal (numbers within ``RTOL``), and the largest relative
    difference of numbers."""
    if pd.api.types.is_numeric_dtype(a) and pd.api.types.is_numeric_dtype(b):
        if pd.api.types.is_bool_dtype(a) != pd.api.types.is_bool_dtype(b):
            return False, np.inf
        x, y = a.to_numpy(float), b.to_numpy(float)
        same = bool(np.allclose(x, y, rtol=RTOL, atol=0.0, equal_nan=True))
        with np.errstate(invalid="ignore"):
            rel = np.abs(x - y) / np.maximum(np.abs(x), 1e-300)
        return same, float(np.nanmax(rel, initial=0.0))
    x, y = a.to_numpy(object), b.to_numpy(object)
    return all(_same_value(u, v) for u, v in zip(x, y, strict=True)), 0.0


def _same_value(u: Any, v: Any) -> bool:
    missing = pd.isna(u) if np.ndim(u) == 0 else False
    if missing or (pd.isna(v) if np.ndim(v) == 0 else False):
        return bool(missing and pd.isna(v))
    return type(u) is type(v) and bool(np.all(u == v))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--store", action="store_true", help="write the reference copies")
    parser.add_argument("--repeat", type=int, default=1, help="best of N (default 1)")
    parser.add_argument("--no-jsbsim", action="store_true", help="skip the JSBSim runs")
    args = parser.parse_args()
    with blas_on_one_thread():  # as in a worker
        measure(args.store, args.repeat, not args.no_jsbsim)


def measure(store: bool, repeat: int, jsbsim: bool) -> None:
    """Time the scorers, check them against the reference, print the BENCH line."""
    runs = resolved("paper_stage1")
    fly(runs[:8])  # imports and compiled kernels out of the timing
    best = (np.inf, np.inf)
    for _ in range(repeat):
        frame, score_s, total_s = fly(runs)
        best = min(best, (score_s, total_s))
    score_s, total_s = best
    n = len(runs)
    print(f"paper_stage1: {n} runs, score_batch (no criteria) {score_s:.3f} s "
          f"({score_s / n * 1e3:.3f} ms per run), fly_batches {total_s:.2f} s "
          f"({total_s / n * 1e3:.2f} ms per run), process time")  # fmt: skip
    bad, worst = check("paper_stage1", frame, store)
    others = [("quickstart", resolved("quickstart"))]
    if jsbsim:
        stage2 = resolved("paper_stage2")
        others.append(("paper_stage2_jsbsim", stage2[:: len(stage2) // JSBSIM_RUNS][:JSBSIM_RUNS]))
    for name, group in others:
        b, w = check(name, fly(group)[0], store)
        bad, worst = bad + b, max(worst, w)
    print(f"largest relative difference from the reference: {worst:.3g}")
    bench_line(
        f"non-criteria scoring and row assembly per run over paper_stage1 ({n} runs)"
        " (vs flying and scoring it)",
        score_s / n * 1e3,
        "ms",
        total_s / n * 1e3,
        target=f"ours <= {BEFORE_MS / 3:.2f} (1/3 of {BEFORE_MS} before)",
        met=score_s / n * 1e3 <= BEFORE_MS / 3,
    )
    if bad:
        sys.exit(f"{bad} columns differ from benchmarks/reference/")


if __name__ == "__main__":
    main()
