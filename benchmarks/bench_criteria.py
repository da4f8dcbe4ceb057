"""The criteria columns amortised over campaigns/paper_stage1.yaml, and their values.

The criteria scorer as the runner applies it (batches of one structure, each loop's
results once, gains in closed form) against the one-run path (each run's loop built
and analysed on its own, as before scorers), both measured here in one process. The
figure is the scorer's time over all of the campaign's batches divided by its runs
(1326; the batches hold 663 distinct pilot-vehicle loops, as the runner forms them:
onset and severe runs of one aircraft and pilot share one).

Every criteria column of paper_stage1 and of the quick start must equal the copy in
``benchmarks/reference/`` within rtol 1e-9 (made before issue 19's numerics changed;
regenerate with ``--store`` only where a definition changes on purpose): else exit 1.
Run: ``.venv/bin/python benchmarks/bench_criteria.py [--store]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from bench_line import bench_line

from harness.campaign.campaign_file import load_campaign
from harness.core.memo import forget_all
from harness.execution.build import build
from harness.execution.onset import resolve_onsets
from harness.execution.runner import batches
from harness.execution.workers import blas_on_one_thread
from harness.plants.aircraft import pilot_vehicle_loop
from harness.scoring.columns import CRITERIA_COLUMNS, names
from harness.scoring.criteria.pilot_vehicle import loop_columns, loop_columns_batch

CAMPAIGNS = Path(__file__).parents[1] / "campaigns"
REFERENCE = Path(__file__).parent / "reference"
RTOL = 1e-9


def loops_of(name: str) -> tuple[list, list, list]:
    """The runs of campaign ``name`` (onsets resolved), the runner's batches (run
    indices) and each batch's loops."""
    campaign = load_campaign(CAMPAIGNS / f"{name}.yaml")
    runs, _ = resolve_onsets(campaign.runs, campaign.bases, campaign.keys.onset)
    index = list(batches(runs))
    return runs, index, [[f.loop for f in build([runs[i] for i in idx]).facts] for idx in index]


def by_run(runs: list, index: list, rows: list) -> pd.DataFrame:
    """Rows computed batch by batch, in the campaign's run order, with the run's name."""
    order = [i for idx in index for i in idx]
    frame = pd.DataFrame(rows, index=order).sort_index()
    frame.insert(0, "run", [s.name for s in runs])
    return frame.reset_index(drop=True)


def check(name: str, frame: pd.DataFrame, store: bool) -> int:
    """Compare ``frame`` with the stored reference (or store it); the number of
    mismatched columns."""
    path = REFERENCE / f"criteria_{name}.parquet"
    if store:
        frame.to_parquet(path, compression="zstd")
        return 0
    ref = pd.read_parquet(path)
    if list(ref["run"]) != list(frame["run"]):
        print(f"{name}: the runs differ from {path.name}'s")
        return 1
    bad = 0
    for col in ref.columns:
        a, b = ref[col], frame[col]
        if not pd.api.types.is_numeric_dtype(a):
            same = bool((a == b).all())
        else:
            x, y = a.to_numpy(float), b.to_numpy(float)
            same = bool(np.allclose(x, y, rtol=RTOL, atol=0.0, equal_nan=True))
            worst = np.nanmax(np.abs(x - y) / np.maximum(np.abs(x), 1e-300), initial=0.0)
            print(f"{name}: {col:26s} max rel diff {worst:.2e}")
        if not same:
            bad += 1
            print(f"{name}: {col} differs from {path.name} beyond rtol {RTOL:g}")
    return bad


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--store", action="store_true", help="write the reference copies")
    args = parser.parse_args()
    with blas_on_one_thread():  # as in a worker: small solves on many BLAS threads crawl
        measure(args.store)


def measure(store: bool) -> None:
    """Time the criteria, check them against the reference, print the BENCH line."""
    columns = names(CRITERIA_COLUMNS)
    runs, index, loops = loops_of("paper_stage1")
    loop_columns(loops[0][0])  # imports and first-call costs out of the timing
    forget_all()  # ...but no aircraft's results kept
    start = time.perf_counter()
    rows = [row for group in loops for row in loop_columns_batch(group, columns)]
    total_s = time.perf_counter() - start
    ours_s = total_s / len(runs)
    distinct = sum(len({id(lp.vehicle) for lp in group}) for group in loops)
    sample = runs[:: max(1, len(runs) // 60)][:60]
    forget_all()
    start = time.perf_counter()
    for spec in sample:
        loop_columns(pilot_vehicle_loop(spec))
    one_s = (time.perf_counter() - start) / len(sample)
    per_loop_ms = total_s / distinct * 1e3
    print(f"paper_stage1: {len(runs)} runs, {distinct} distinct loops in {len(loops)} "
          f"batches, criteria {total_s:.2f} s ({per_loop_ms:.2f} ms per loop)")  # fmt: skip
    q_runs, q_index, quick = loops_of("quickstart")
    quick_rows = [row for group in quick for row in loop_columns_batch(group, columns)]
    bad = check("paper_stage1", by_run(runs, index, rows), store)
    bad += check("quickstart", by_run(q_runs, q_index, quick_rows), store)
    bench_line(
        f"criteria per run over paper_stage1 ({len(runs)} runs), once per loop (vs each run alone)",
        ours_s * 1e3,
        "ms",
        one_s * 1e3,
        target="ours < 0.5",
        met=ours_s * 1e3 < 0.5,
    )
    if bad:
        sys.exit(f"{bad} criteria columns differ from benchmarks/reference/")


if __name__ == "__main__":
    main()
