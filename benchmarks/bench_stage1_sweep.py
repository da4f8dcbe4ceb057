"""The stage-1 sweep: batch engine vs the one-run loop vs python-control; 2 workers vs 1.

Measured in one run, on ``campaigns/paper_stage1.yaml``:
- the whole campaign (onset searches included) with the batch engine, all cores;
- the one-run loop (``max_batch = 1``) on 1 and on 2 workers, on a sample of runs;
- the python-control loop of ``bench_stage1_single`` on a few runs.
Prints runs/s and simulated steps/s of each and their ratios.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import control as ct
import numpy as np
from bench_line import bench_line

sys.path.insert(0, str(Path(__file__).parent))
from bench_stage1_single import python_control_loop

from harness.campaign.campaign_file import load_campaign
from harness.execution.execute import Options, run_campaign
from harness.execution.onset import resolve_onsets
from harness.execution.runner import fly_batch, fly_batches
from harness.execution.tasks import fly_task, make_tasks
from harness.execution.workers import Workers, one_blas_thread

CAMPAIGN = Path(__file__).parents[1] / "campaigns" / "paper_stage1.yaml"


def best_of(n: int, fn) -> float:
    """Fastest of ``n`` timings, each starting with empty design caches."""
    times = []
    for _ in range(n):
        times.append(timed(fn))
    return min(times)


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    campaign = load_campaign(CAMPAIGN)
    n_runs, n_steps = len(campaign.runs), campaign.runs[0].n_ticks
    runs, _ = resolve_onsets(campaign.runs, campaign.bases, campaign.keys.onset)
    fly_batch(runs[:2], 1)  # compile before timing
    with tempfile.TemporaryDirectory() as tmp:
        whole = timed(lambda: run_campaign(campaign, Options(Path(tmp) / "b")))
        sample = runs[:: max(1, n_runs // 96)][:96]
        # the batch engine as a worker runs it: batch after batch into one record buffer
        batch_1w = timed(lambda: list(fly_batches(runs, reuse_records=True)))
        one_1w = best_of(3, lambda: list(fly_batches(sample, 1, reuse_records=True)))

        def pool(workers: int) -> None:
            """The one-run loop as a campaign flies it: here for one worker, else on
            ``workers`` forked workers."""
            flights = [(task, tmp, "none") for task in make_tasks(sample, workers, 1)]
            if workers == 1:
                with one_blas_thread():
                    for flight in flights:
                        fly_task(*flight)
                return
            with Workers(workers, ["harness.execution.runner"]) as started:
                list(started.unordered(fly_task, flights))

        one_pool_1w = best_of(2, lambda: pool(1))
        one_pool_2w = best_of(2, lambda: pool(2))
    pc_runs = runs[:3]
    t = np.arange(n_steps) * runs[0].dt_s
    pc = 0.0
    for spec in pc_runs:
        loop, theta_cmd = python_control_loop(spec)
        pc += timed(lambda loop=loop, u=theta_cmd: ct.input_output_response(loop, t, u))

    def rate(n: int, seconds: float) -> str:
        return f"{n / seconds:9.1f} runs/s  {n * n_steps / seconds:12.3g} steps/s"

    print(f"paper_stage1: {n_runs} runs of {n_steps} steps")
    print(f"  whole campaign, batch engine, all cores: {whole:6.2f} s (target < 30 s)")
    print(f"  batch engine, 1 process      {rate(n_runs, batch_1w)}")
    print(f"  one-run loop, 1 process      {rate(len(sample), one_1w)}")
    print(f"  python-control loop          {rate(len(pc_runs), pc)}")
    print(f"  batch / one-run loop         {one_1w / len(sample) / (batch_1w / n_runs):9.1f}x"
          "  (target >= 20x)")  # fmt: skip
    print(f"  batch / python-control       {pc / len(pc_runs) / (batch_1w / n_runs):9.1f}x")
    print(f"  one-run loop, 2 workers vs 1 {one_pool_1w / one_pool_2w:9.2f}x  (target >= 1.8x;"
          f" {len(sample)} runs)")  # fmt: skip
    per_batch, per_one = batch_1w / n_runs * 1e3, one_1w / len(sample) * 1e3
    per_pc = pc / len(pc_runs) * 1e3
    bench_line(
        f"paper_stage1 whole campaign ({n_runs} runs), all cores",
        whole,
        "s",
        target="ours < 30",
        met=whole < 30,
    )
    bench_line(
        "paper_stage1 per run, batch engine vs one-run loop (1 process)",
        per_batch,
        "ms",
        per_one,
        target="ratio <= 0.05 (>= 20x)",
        met=per_batch / per_one <= 0.05,
    )
    bench_line("paper_stage1 per run, batch engine vs python-control", per_batch, "ms", per_pc)
    bench_line(
        f"one-run loop, {len(sample)} runs, 2 workers vs 1",
        one_pool_2w,
        "s",
        one_pool_1w,
        target="ratio <= 0.556 (>= 1.8x)",
        met=one_pool_2w / one_pool_1w <= 1 / 1.8,
    )


if __name__ == "__main__":
    main()
