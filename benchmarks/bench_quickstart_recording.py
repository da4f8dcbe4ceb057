"""The quick-start campaign with and without recordings, in-process and as typed.

In-process: ``campaigns/quickstart.yaml`` flown by ``run_campaign`` on one worker with
``record: none`` and ``record: all`` (the recorder ``harness run`` uses), interleaved, best
of ``REPEAT`` each, after a warm-up (imports done, kernels compiled, Rerun's first file).
As typed: ``harness run`` of the same campaign in a fresh process (all cores, as a user
types it), interleaved, best of ``TYPED_REPEAT`` each. Target: recording adds at most
15 %.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_line import bench_line

from harness.campaign.campaign_file import load_campaign
from harness.execution.execute import Options, run_campaign
from harness.outputs.recording_policy import RECORDER

CAMPAIGN = Path(__file__).parents[1] / "campaigns" / "quickstart.yaml"
REPEAT = 7
TYPED_REPEAT = 5
TARGET = 1.15


def in_process(policy: str, out: Path) -> float:
    campaign = load_campaign(CAMPAIGN)
    campaign.keys = campaign.keys.model_copy(update={"record": policy})
    start = time.perf_counter()
    run_campaign(campaign, Options(out, workers=1, fresh=True, recorder=RECORDER))
    return time.perf_counter() - start


def as_typed(path: Path, out: Path) -> float:
    """``harness run`` of the quick start as a user types it (fresh process, all cores)."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "harness.cli", "run", str(path), "--quiet",
                    "--out", str(out)], check=True, stdout=subprocess.DEVNULL)  # fmt: skip
    return time.perf_counter() - start


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        in_process("all", tmp / "warm")  # imports, compiled kernels, Rerun's first file
        times: dict[str, list[float]] = {"none": [], "all": []}
        for i in range(REPEAT):  # interleaved: a change of load hits both
            for policy in times:
                times[policy].append(in_process(policy, tmp / f"{policy}{i}"))
        typed: dict[str, list[float]] = {"none": [], "all": []}
        for policy in typed:
            text = CAMPAIGN.read_text().replace("record: pio", f"record: {policy}")
            (tmp / f"quickstart_{policy}.yaml").write_text(text)
        for i in range(TYPED_REPEAT):
            for policy in typed:
                path = tmp / f"quickstart_{policy}.yaml"
                typed[policy].append(as_typed(path, tmp / f"cli_{policy}{i}"))
    n_runs = len(load_campaign(CAMPAIGN).runs)
    without, with_all = min(times["none"]), min(times["all"])
    typed_without, typed_with = min(typed["none"]), min(typed["all"])
    per_ms = (with_all - without) / n_runs * 1e3
    print(f"quick start: {n_runs} runs of 60 s; in-process one worker best of {REPEAT}")
    print(f"  record: none   {without:7.3f} s")
    print(f"  record: all    {with_all:7.3f} s   (+{100 * (with_all / without - 1):.1f} %,"
          f" {per_ms:.1f} ms per recording; target <= +15 %)")  # fmt: skip
    print(f"  `harness run` as typed, best of {TYPED_REPEAT}: none {typed_without:.2f} s,"
          f" all {typed_with:.2f} s (+{100 * (typed_with / typed_without - 1):.1f} %)")  # fmt: skip
    bench_line(
        f"quick start ({n_runs} runs), record: all (vs record: none), 1 worker",
        with_all,
        "s",
        without,
        target=f"ratio <= {TARGET}",
        met=with_all / without <= TARGET,
    )
    bench_line(
        "`harness run campaigns/quickstart.yaml`, record: all (vs none)",
        typed_with,
        "s",
        typed_without,
        target=f"ratio <= {TARGET}",
        met=typed_with / typed_without <= TARGET,
        kind="as typed",
    )


if __name__ == "__main__":
    main()
