"""The builder computes what runs share once per process: one linear design per
(aircraft, LQR), one servo loop and ``θ/p`` per (design, actuator, k_stick), shared by
runs of other pilots and other batches; what it shares is read-only."""

from __future__ import annotations

import numpy as np
import pytest

from harness.campaign.spec import RunSpec
from harness.core.memo import Memo
from harness.execution.build import build
from harness.plants.aircraft import linear_design, servo_loop, theta_per_pilot_cmd


def spec(**over) -> RunSpec:
    return RunSpec.model_validate({"duration_s": 1.0, **over})


def test_runs_of_one_aircraft_share_its_design_and_theta_per_cmd_across_pilots_and_batches():
    cmq = {"aircraft": {"derivatives": {"Cmq": -15.0}}}
    tustin = spec(pilot={"model": "tustin", "gain": 2.0}, **cmq)
    precision = spec(pilot={"model": "precision", "gain": 5.0}, seed=4, **cmq)
    (a,), (b,) = build([tustin]).facts, build([precision]).facts  # two batches
    assert a.plant is b.plant  # the LinearDesign
    assert a.loop.vehicle.theta_per_cmd is b.loop.vehicle.theta_per_cmd
    assert a.loop.vehicle.servo_a is b.loop.vehicle.servo_a
    assert theta_per_pilot_cmd(tustin) is a.loop.vehicle.theta_per_cmd


def test_what_changes_the_loop_gets_its_own_and_k_stick_does_not_redesign():
    base = spec()
    stick = spec(controller={"kind": "lqr", "k_stick_deg": 10.0})
    slower = spec(actuator={"tau_s": 0.2})
    other = spec(aircraft={"derivatives": {"Cma": -1.0}})
    heavier_q = spec(controller={"kind": "lqr", "Q": [1e-4, 1e-4, 2.0, 10.0, 5.0]})
    assert linear_design(stick) is linear_design(base)  # the LQR gains ignore k_stick
    assert linear_design(other) is not linear_design(base)
    assert linear_design(heavier_q) is not linear_design(base)
    thetas = [theta_per_pilot_cmd(s) for s in (base, stick, slower, other)]
    assert len({id(t) for t in thetas}) == 4
    # each equals what it is computed from: k_stick scales the input column
    np.testing.assert_allclose(thetas[1].B, thetas[0].B / 2, rtol=1e-15)
    np.testing.assert_array_equal(thetas[1].A, thetas[0].A)


def test_shared_arrays_are_read_only():
    design, loop = linear_design(spec()), servo_loop(spec(), linear_design(spec()))
    for a in (design.model.A, design.servo.K_x, loop.a, loop.rate_row, loop.theta_per_cmd.A):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0


def test_the_memo_keeps_the_most_recently_used_and_is_bounded():
    memo: Memo[int] = Memo(2)
    made: list[str] = []

    def make(key: str) -> int:
        made.append(key)
        return len(made)

    assert memo.get("a", lambda: make("a")) == 1
    assert memo.get("b", lambda: make("b")) == 2
    assert memo.get("a", lambda: make("a")) == 1  # kept, and now the most recent
    memo.get("c", lambda: make("c"))  # evicts b, the least recently used
    assert len(memo) == 2 and made == ["a", "b", "c"]
    assert memo.get("b", lambda: make("b")) == 4  # made again
    assert memo.get("c", lambda: make("c")) == 3


def test_runs_of_one_aircraft_are_cut_into_tasks_and_batches_together():
    """``loop_mates_together``: all pilots of an aircraft next to each other, and among
    them the runs of one loop (gains only differ); aircraft and loops in order of first
    appearance, whatever order the campaign lists them in."""
    from harness.execution.runner import loop_mates_together

    cmq = [{"aircraft": {"derivatives": {"Cmq": c}}} for c in (-15.0, -20.0)]
    runs = [
        spec(pilot={"model": model, "gain": gain}, **aircraft)
        for gain in (1.0, 2.0)
        for model in ("tustin", "precision")
        for aircraft in cmq
    ]  # gain-major, as a campaign's onset and severe scenarios come
    order = loop_mates_together(runs, list(range(len(runs))))
    keys = [
        (r.aircraft.derivatives["Cmq"], r.pilot.model, r.pilot.gain)
        for r in (runs[i] for i in order)
    ]
    assert keys == [
        (-15.0, "tustin", 1.0), (-15.0, "tustin", 2.0),
        (-15.0, "precision", 1.0), (-15.0, "precision", 2.0),
        (-20.0, "tustin", 1.0), (-20.0, "tustin", 2.0),
        (-20.0, "precision", 1.0), (-20.0, "precision", 2.0),
    ]  # fmt: skip
