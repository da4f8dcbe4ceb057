"""Recordings finished in the background: a task returns only runs whose recordings are
complete, and a step that fails still fails its task, after the others have finished."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from harness.campaign.campaign_file import load_campaign
from harness.core.errors import UserError
from harness.execution.later import Later
from harness.execution.tasks import Task, fly_task
from harness.outputs.recording import read_recording
from harness.outputs.recording_policy import RECORDER

CAMPAIGN = """
name: later
seed: 3
duration_s: 4
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr}
record: all
scenarios:
  - name: low
    pilot: {model: tustin, gain: 1.0}
  - name: high
    pilot: {model: tustin, gain: 4.0}
  - name: crossover
    pilot: {model: crossover, gain: 4.0}
"""


def test_a_task_returns_only_runs_whose_recordings_are_complete(campaign_file, tmp_path):
    campaign = load_campaign(campaign_file(CAMPAIGN))
    out = tmp_path / "out"
    flown = fly_task(Task(campaign.runs), str(out), "all", RECORDER)
    folder = out / "recordings"
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{f.run_id}.rrd" for f in flown)
    for f in flown:  # each whole: its recording reads back to the run's last tick
        data = read_recording(folder / f"{f.run_id}.rrd")
        assert data.time_s["pitch/theta"][-1] == pytest.approx(4.0 - campaign.runs[0].dt_s)
        assert f'"recording": "recordings/{f.run_id}.rrd"' in f.row_json


def test_leaving_waits_for_every_step_and_raises_the_first_error():
    done: list[int] = []
    release = threading.Event()

    def slow() -> None:
        release.wait(5)
        done.append(1)

    def failing() -> None:
        done.append(2)
        raise UserError("disk full")

    with pytest.raises(UserError, match="disk full"), Later() as later:
        later(slow)
        later(failing)
        later(lambda: done.append(3))
        assert done == []  # still waiting in the background
        release.set()
    assert done == [1, 2, 3]  # in order, all of them, before the error is raised


def test_a_context_left_by_an_error_keeps_it_and_still_finishes_the_steps():
    done: list[int] = []
    with pytest.raises(KeyError), Later() as later:
        later(lambda: done.append(1))
        raise KeyError("first")
    assert done == [1]


def test_no_thread_is_left_running(tmp_path: Path):
    before = threading.active_count()
    with Later() as later:
        later(lambda: None)
    assert threading.active_count() == before
