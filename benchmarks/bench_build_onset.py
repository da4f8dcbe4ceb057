"""paper_stage1's builder and onset searches, CPU time in this process (issue 19).

- onset, cold: ``resolve_onsets`` of the campaign first thing in a fresh process (the
  imports and numba loads a worker pays once, included), then warm: best of
  ``--repeat`` more;
- build: ``build`` of every batch of the resolved runs (``runner.batches``), the first
  time in the process (each design computed) and warm (best of ``--repeat``).

CPU time (``time.process_time``) with BLAS on one thread, as a worker runs: the machine
may be shared. Targets: none of their own; they are parts of bench_runners' whole
campaign on 2 workers <= 3.5 s.
Run: ``.venv/bin/python benchmarks/bench_build_onset.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")  # before numpy loads BLAS, as in a worker

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from bench_line import bench_line  # noqa: E402

CAMPAIGN = REPO / "campaigns" / "paper_stage1.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    start = time.process_time()
    from harness.campaign.campaign_file import load_campaign
    from harness.execution.build import build
    from harness.execution.onset import resolve_onsets
    from harness.execution.runner import batches

    campaign = load_campaign(CAMPAIGN)
    load_s = time.process_time() - start

    def onsets() -> tuple[float, list]:
        start = time.process_time()
        runs, _ = resolve_onsets(campaign.runs, campaign.bases, campaign.keys.onset)
        return time.process_time() - start, runs

    cold_s, runs = onsets()
    warm_s = min(onsets()[0] for _ in range(args.repeat))
    groups = [[runs[i] for i in idx] for idx in batches(runs)]

    def build_all() -> float:
        start = time.process_time()
        for group in groups:
            build(group)
        return time.process_time() - start

    first_s = build_all()
    again_s = min(build_all() for _ in range(args.repeat))
    print(f"# load {load_s:.2f} s; {len(runs)} runs in {len(groups)} batches")
    bench_line("paper_stage1 onset searches, cold process", cold_s, "s CPU")
    bench_line("paper_stage1 onset searches, warm", warm_s, "s CPU")
    bench_line("paper_stage1 build of every batch, first", first_s, "s CPU")
    bench_line("paper_stage1 build of every batch, warm", again_s, "s CPU")


if __name__ == "__main__":
    main()
