"""Interrupts and a second writer, with real processes and real signals.

``harness run`` is started in its own session; a signal goes to the parent alone (as
``kill``, ``timeout`` and job schedulers send it) or to its whole process group (a real
Ctrl-C). It must stop with one line and 130 / 143, leave no worker behind, and resume
without flying a stored run twice.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
# 100 runs of different lengths: each its own batch and its own task, ~2 s on 2 workers
SLOW = """\
name: slow
seed: 3
duration_s: 20
plant: {kind: linear}
record: none
sweep:
  axes:
    duration_s: {linspace: [10.0, 20.0, 100]}
"""
RUNS = 100
# Hang guards, not timings: generous enough for a machine under full load (how fast a
# signal stops a campaign is measured in benchmarks/bench_interrupts.py).
STOP_S = 120.0
START_S = 600.0


def start(path: Path, out: Path, *extra: str, env: dict[str, str] | None = None):
    args = [sys.executable, "-m", "harness.cli", "run", str(path), "--out", str(out),
            "--quiet", "--workers", "2", *extra]  # fmt: skip
    return subprocess.Popen(args, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, env=env)  # fmt: skip


def stored(out: Path) -> int:
    try:
        with sqlite3.connect(out / "results.sqlite") as db:
            return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    except sqlite3.Error:
        return 0


def wait_for_runs(proc: subprocess.Popen, out: Path, n: int = 1) -> None:
    deadline = time.monotonic() + START_S
    while stored(out) < n:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline, "no run stored"
        time.sleep(0.05)


def descendants(pid: int) -> list[int]:
    """Pids of the processes ``pid`` started, and of theirs (from /proc): the workers, and
    the warm server they were forked from if there is one."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry)] = int(fields[1])
    found, frontier = [], [pid]
    while frontier:
        below = [p for p, parent in parents.items() if parent in frontier]
        found += below
        frontier = below
    return found


def alive(pids: list[int]) -> list[int]:
    def running(pid: int) -> bool:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return False
        return state != "Z"

    return [p for p in pids if running(p)]


def wait_gone(pids: list[int], timeout_s: float = STOP_S) -> list[int]:
    deadline = time.monotonic() + timeout_s
    while alive(pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return alive(pids)


@pytest.fixture
def slow(tmp_path):
    path = tmp_path / "slow.yaml"
    path.write_text(SLOW)
    return path


def assert_resumes_without_duplicates(path: Path, out: Path, before: int) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "harness.cli", "run", str(path), "--out", str(out), "--quiet",
         "--workers", "2"], cwd=REPO, capture_output=True, text=True, timeout=START_S,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    table = pd.read_csv(out / "results.csv")
    assert len(table) == RUNS and table["run_id"].is_unique
    assert stored(out) == RUNS and before <= RUNS


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_to_the_parent_alone_stops_the_campaign_with_one_line(
    slow, tmp_path, signum, code
):
    out = tmp_path / "o"
    proc = start(slow, out)
    wait_for_runs(proc, out)
    workers = descendants(proc.pid)
    assert len(workers) >= 2  # the two workers (and the warm server)
    os.kill(proc.pid, signum)
    assert proc.wait(timeout=STOP_S) == code
    err = proc.stderr.read().decode()
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert wait_gone(workers) == []
    kept = stored(out)
    assert 0 < kept < RUNS
    assert_resumes_without_duplicates(slow, out, kept)


def test_ctrl_c_to_the_whole_group_prints_one_line_and_no_worker_traceback(slow, tmp_path):
    out = tmp_path / "o"
    proc = start(slow, out)
    wait_for_runs(proc, out)
    workers = descendants(proc.pid)
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=STOP_S) == 130
    err = proc.stderr.read().decode()
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert wait_gone(workers) == []


def test_ctrl_c_while_the_campaign_is_loading_prints_one_line(tmp_path):
    (tmp_path / "slow_plugin.py").write_text(
        "import pathlib, time\npathlib.Path(__file__).with_suffix('.started').touch()\n"
        "time.sleep(600)\n"
    )
    path = tmp_path / "c.yaml"
    path.write_text("name: loading\nduration_s: 5\nplugins: [slow_plugin]\n")
    env = dict(os.environ, PYTHONPATH=f"{tmp_path}{os.pathsep}{REPO}")
    proc = start(path, tmp_path / "o", env=env)
    deadline = time.monotonic() + START_S
    while not (tmp_path / "slow_plugin.started").exists():
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    assert proc.wait(timeout=STOP_S) == 130
    err = proc.stderr.read().decode()
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err


def test_the_workers_die_with_a_killed_parent_and_the_store_resumes(slow, tmp_path):
    out = tmp_path / "o"
    proc = start(slow, out)
    wait_for_runs(proc, out)
    workers = descendants(proc.pid)
    assert len(workers) >= 2  # the two workers (and the warm server)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=STOP_S)
    assert wait_gone(workers) == []
    assert_resumes_without_duplicates(slow, out, stored(out))


def test_a_second_run_on_the_same_out_is_refused_with_one_line(tmp_path):
    longer = tmp_path / "longer.yaml"  # still flying however long the second takes to start
    longer.write_text(SLOW.replace("[10.0, 20.0, 100]", "[10.0, 30.0, 1500]"))
    out = tmp_path / "o"
    first = start(longer, out)
    try:
        wait_for_runs(first, out)
        second = subprocess.run(
            [sys.executable, "-m", "harness.cli", "run", str(longer), "--out", str(out),
             "--quiet", "--workers", "1"], cwd=REPO, capture_output=True, text=True,
            timeout=START_S,
        )  # fmt: skip
        assert first.poll() is None, "the first run ended: the test proves nothing"
        assert second.returncode == 2
        assert len(second.stderr.strip().splitlines()) == 1
        assert "in use by another harness run" in second.stderr
        assert f"pid {first.pid}" in second.stderr
    finally:
        os.kill(first.pid, signal.SIGTERM)
        first.wait(timeout=STOP_S)
    from harness.execution.store import ResultsStore

    ResultsStore(out, "slow").close()  # once the first has stopped, the folder is free again
