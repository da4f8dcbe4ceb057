"""Start-up as typed: ``harness --help``, every sub-command's ``--help``, ``harness plan``
on every committed campaign, a pytest session that collects no campaign file (with and
without the harness plugin), and ``harness run`` of paper_stage1 again once it has
finished (as it is, and after an edit of the file that changes no run: validated
again), each a fresh process, best and median of a few.

Targets (issue 11): ``--help`` under 0.5 s, ``plan`` under 1.5 s, the pytest plugin
under 0.3 s on top of a session without it; (issue 19) the resume that flies nothing
under 1 s.
Run: ``.venv/bin/python benchmarks/bench_startup.py``.
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_line import bench_line

REPO = Path(__file__).resolve().parents[1]
REPEATS = 3
COMMANDS = ["plan", "run", "check", "rover", "modes", "report", "replay", "record", "onset"]


def timed(args: list[str], cwd: Path) -> tuple[float, float]:
    """Best and median wall time (s) of ``args`` run ``REPEATS`` times."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        subprocess.run(args, cwd=cwd, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def resumes(py: str, tmp: Path) -> list[tuple[str, float, float, float]]:
    """``harness run paper_stage1`` again after it finished: as it is (the remembered
    answer), and after an edit that changes no run (a comment, a new one every time:
    the file is validated again and the store read, nothing flies)."""
    campaign, out = tmp / "paper_stage1.yaml", tmp / "out"
    text = (REPO / "campaigns" / "paper_stage1.yaml").read_text()
    campaign.write_text(text)
    args = [py, "-m", "harness.cli", "run", str(campaign), "--out", str(out), "--quiet"]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    subprocess.run(args, cwd=REPO, env=env, check=True, capture_output=True)  # flies it
    rows = [("harness run paper_stage1 again", *timed(args, REPO), 1.0)]
    times = []
    for i in range(REPEATS):
        campaign.write_text(f"{text}# edit {i}\n")
        start = time.perf_counter()
        subprocess.run(args, cwd=REPO, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    rows.append(("harness run paper_stage1, file edited", min(times),
                 statistics.median(times), float("nan")))  # fmt: skip
    return rows


def main() -> None:
    py = sys.executable
    rows: list[tuple[str, float, float, float]] = []
    rows.append(("harness --help", *timed([py, "-m", "harness.cli", "--help"], REPO), 0.5))
    for command in COMMANDS:
        args = [py, "-m", "harness.cli", command, "--help"]
        rows.append((f"harness {command} --help", *timed(args, REPO), 0.5))
    for campaign in sorted((REPO / "campaigns").glob("*.yaml")):
        args = [py, "-m", "harness.cli", "plan", str(campaign)]
        rows.append((f"harness plan {campaign.name}", *timed(args, REPO), 1.5))
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "test_one.py").write_text("def test_one():\n    assert True\n")
        base = [py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_one.py"]
        without = timed([*base, "-p", "no:harness"], Path(tmp))
        with_plugin = timed(base, Path(tmp))
    rows.append(("pytest, no harness plugin", *without, float("nan")))
    rows.append(("pytest, harness plugin", *with_plugin, without[1] + 0.3))
    with tempfile.TemporaryDirectory() as tmp:
        rows += resumes(py, Path(tmp))
    print(f"{'as typed':<38}{'best s':>8}{'median s':>10}{'target s':>10}")
    for name, best, median, target in rows:
        print(f"{name:<38}{best:>8.2f}{median:>10.2f}{target:>10.2f}")
    bare = timed([py, "-c", "pass"], REPO)[0]
    for name, best, _, target in rows:
        if name.endswith("--help") and name != "harness --help":
            continue  # the table keeps one --help line; the list above has them all
        goal = f"ours < {target:g}" if math.isfinite(target) else "-"
        met = best < target if math.isfinite(target) else None
        bench_line(name, best, "s", bare, target=goal, met=met, kind="as typed")


if __name__ == "__main__":
    main()
