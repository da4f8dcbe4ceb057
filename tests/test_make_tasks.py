"""Tasks are cut so that the workers finish together: equal sizes (within one run), a
number of tasks that is a multiple of the workers where the runs allow it, and every
run once, in the order its batches keep (runs of one aircraft together)."""

from __future__ import annotations

import pytest

from harness.campaign.campaign_file import load_campaign
from harness.execution.runner import MAX_BATCH, batches
from harness.execution.tasks import make_tasks

SWEEP = """
name: tasks
seed: 1
duration_s: 2
plant: {kind: linear}
aircraft: {model: b747-etkin}
controller: {kind: lqr}
scenarios:
  - name: tustin
    pilot: {model: tustin, gain: 1.0}
  - name: crossover
    pilot: {model: crossover, gain: 4.0}
  - name: precision
    pilot: {model: precision, gain: 2.0}
sweep:
  mode: each
  axes:
    aircraft.derivatives.Cmq: {relative: [0.5, 1.5, N]}
"""


@pytest.mark.parametrize(("values", "workers"), [(2, 2), (3, 2), (5, 2), (7, 3), (11, 4)])
def test_tasks_are_even_a_multiple_of_the_workers_and_keep_the_batch_order(
    campaign_file, values, workers
):
    runs = load_campaign(campaign_file(SWEEP.replace("N", str(values)))).runs
    tasks = make_tasks(runs, workers)
    sizes = [len(t.specs) for t in tasks]
    assert max(sizes) - min(sizes) <= 1 and max(sizes) <= MAX_BATCH
    if len(runs) >= 2 * workers:
        assert len(tasks) % workers == 0, sizes
    (order,) = batches(runs, len(runs))
    assert [id(s) for t in tasks for s in t.specs] == [id(runs[i]) for i in order]
