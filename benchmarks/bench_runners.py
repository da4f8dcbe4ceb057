"""paper_stage1 on each runner: 2 workers vs 1 (in-process and as typed),
``--dask local:2`` vs ``--workers 2`` as typed with the same results, the whole campaign
in-process on 2 workers, and the batch engine vs the one-run loop.

- in-process: ``run_campaign`` warm (imports done, kernels compiled), a fresh ``--out``
  each time, on 1 and on 2 local workers;
- as typed: ``harness run campaigns/paper_stage1.yaml`` in a new process with
  ``--workers 1``, ``--workers 2`` and ``--dask local:2`` (a real LocalCluster), onset
  searches included; the Dask results table must equal the local one (else it exits 1);
- batch engine vs one-run loop: the resolved runs flown batch after batch in this
  process (``fly_batches``, every column scored) against a sample flown one run per
  batch, per run.

Runs are interleaved (a change of load hits every configuration), best of ``--repeat``.
Targets (issue 19): 2 workers vs 1 >= 1.8x; Dask within 1.3x of ``--workers 2``; the
whole campaign in-process on 2 workers <= 3.5 s; batch engine >= 20x the one-run loop.
Run: ``.venv/bin/python benchmarks/bench_runners.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # this checkout's harness, in process as in the subprocess
sys.path.insert(0, str(REPO / "benchmarks"))
from bench_line import bench_line  # noqa: E402

CAMPAIGN = REPO / "campaigns" / "paper_stage1.yaml"
SPEEDUP = 1.8  # 2 workers vs 1
DASK_RATIO = 1.3  # --dask local:2 vs --workers 2
WHOLE_S = 3.5  # the whole campaign in-process on 2 workers
BATCH_SPEEDUP = 20.0  # batch engine vs one-run loop, per run
ONE_RUN_SAMPLE = 48  # runs flown one per batch


def as_typed(out: Path, *runner: str) -> float:
    """Seconds of ``harness run CAMPAIGN --out OUT RUNNER...`` in a new process."""
    command = [sys.executable, "-m", "harness.cli", "run", str(CAMPAIGN), "--quiet",
               "--out", str(out), *runner]  # fmt: skip
    start = time.perf_counter()
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"harness run {runner} failed ({done.returncode}): {done.stderr[-2000:]}")
    return seconds


def in_process(out: Path, workers: int) -> float:
    """Seconds of ``run_campaign`` on ``workers`` local workers in this process (warm)."""
    from harness.campaign.campaign_file import load_campaign
    from harness.core.memo import forget_all
    from harness.execution.execute import Options, run_campaign

    campaign = load_campaign(CAMPAIGN)
    forget_all()  # as in a fresh process: designs and criteria are computed again
    start = time.perf_counter()
    run_campaign(campaign, Options(out, workers=workers))
    return time.perf_counter() - start


def engine_per_run_s() -> tuple[float, float]:
    """Seconds per run of the batch engine (every resolved run, batch after batch into
    one record buffer, every column scored) and of the one-run loop (a sample)."""
    from harness.campaign.campaign_file import load_campaign
    from harness.core.memo import forget_all
    from harness.execution.onset import resolve_onsets
    from harness.execution.runner import fly_batches

    campaign = load_campaign(CAMPAIGN)
    runs, _ = resolve_onsets(campaign.runs, campaign.bases, campaign.keys.onset)
    sample = runs[:: max(1, len(runs) // ONE_RUN_SAMPLE)][:ONE_RUN_SAMPLE]
    forget_all()
    start = time.perf_counter()
    flown = [o for batch in fly_batches(runs, reuse_records=True) for _, o in batch]
    batch_s = (time.perf_counter() - start) / len(runs)
    forget_all()  # the one-run loop computes its designs and criteria too
    start = time.perf_counter()
    one = [o for batch in fly_batches(sample, 1, reuse_records=True) for _, o in batch]
    one_s = (time.perf_counter() - start) / len(sample)
    if any(o.status != "ok" for o in flown + one):
        raise SystemExit("batch engine vs one-run loop: a run failed")
    return batch_s, one_s


def table(out: Path):
    import pandas as pd

    return pd.read_parquet(out / "results.parquet").drop(columns=["wall_time_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="best of N (default 1)")
    args = parser.parse_args()
    import pandas as pd

    in_process(Path(tempfile.mkdtemp()) / "warm", 1)  # imports, compiled kernels
    times: dict[str, list[float]] = {k: [] for k in ("ip1", "ip2", "w1", "w2", "dask")}
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        for i in range(args.repeat):
            times["ip1"].append(in_process(tmp / f"ip1_{i}", 1))
            times["ip2"].append(in_process(tmp / f"ip2_{i}", 2))
            times["w1"].append(as_typed(tmp / f"w1_{i}", "--workers", "1"))
            times["w2"].append(as_typed(tmp / f"w2_{i}", "--workers", "2"))
            times["dask"].append(as_typed(tmp / f"dask_{i}", "--dask", "local:2"))
        from harness.execution.workers import blas_on_one_thread

        with blas_on_one_thread():  # as in a worker: small solves on many BLAS threads crawl
            batch_s, one_s = engine_per_run_s()
        pd.testing.assert_frame_equal(table(tmp / "w2_0"), table(tmp / "dask_0"))
        pd.testing.assert_frame_equal(table(tmp / "w2_0"), table(tmp / "w1_0"))
    best = {k: min(v) for k, v in times.items()}
    print(f"paper_stage1, best of {args.repeat}: " + ", ".join(f"{k} {v:.2f} s" for k, v in
                                                             best.items()))  # fmt: skip
    print("results: --dask local:2, --workers 1 and --workers 2 tables identical")
    bench_line("paper_stage1 whole campaign, 2 workers vs 1", best["ip2"], "s", best["ip1"],
               target=f"ratio <= {1 / SPEEDUP:.3g} (>= {SPEEDUP:g}x)",
               met=best["ip2"] / best["ip1"] <= 1 / SPEEDUP)  # fmt: skip
    bench_line("paper_stage1 whole campaign in-process, 2 workers (vs 1 worker)", best["ip2"],
               "s", best["ip1"], target=f"ours <= {WHOLE_S:g}",
               met=best["ip2"] <= WHOLE_S)  # fmt: skip
    speedup = f"ratio <= {1 / BATCH_SPEEDUP:.3g} (>= {BATCH_SPEEDUP:g}x)"
    bench_line("paper_stage1 per run, batch engine vs one-run loop, every column", batch_s * 1e3,
               "ms", one_s * 1e3, target=speedup,
               met=batch_s / one_s <= 1 / BATCH_SPEEDUP)  # fmt: skip
    bench_line("`harness run campaigns/paper_stage1.yaml --workers 2` (vs --workers 1)",
               best["w2"], "s", best["w1"], target=f"ratio <= {1 / SPEEDUP:.3g} (>= {SPEEDUP:g}x)",
               met=best["w2"] / best["w1"] <= 1 / SPEEDUP, kind="as typed")  # fmt: skip
    bench_line("`harness run campaigns/paper_stage1.yaml --dask local:2` (vs --workers 2)",
               best["dask"], "s", best["w2"], target=f"ratio <= {DASK_RATIO:g}",
               met=best["dask"] / best["w2"] <= DASK_RATIO, kind="as typed")  # fmt: skip


if __name__ == "__main__":
    main()
