"""Runs: bit-identical repeats, batch equals one-run loop, onset bracket, failures."""

from __future__ import annotations

import numpy as np
import pytest

from harness.campaign.onset_config import OnsetConfig
from harness.campaign.spec import RunSpec
from harness.execution.onset import find_onset, find_onsets
from harness.execution.runner import fly, fly_batch

SHORT = {"duration_s": 20.0}


def spec(**over) -> RunSpec:
    data = {**SHORT, **over}
    return RunSpec.model_validate(data)


def test_same_scenario_and_seed_give_bit_identical_results():
    s = spec(pilot={"model": "tustin", "gain": 3.0},
             task={"sines": [{"amplitude_deg": 1.0, "omega_rad_s": 1.3}]})  # fmt: skip
    a, b = fly(s), fly(s)
    np.testing.assert_array_equal(a.record.data, b.record.data)
    np.testing.assert_array_equal(a.rover_flags, b.rover_flags)
    keep = {k: v for k, v in a.row.items() if k != "wall_time_s"}
    again = {k: v for k, v in b.row.items() if k != "wall_time_s"}
    assert keep.keys() == again.keys()
    for key, value in keep.items():  # NaN equals NaN here: the same undefined value
        assert value == again[key] or (value != value and again[key] != again[key]), key
    # the random sine phase comes from the seed: another seed, another command
    c = fly(s.model_copy(update={"seed": s.seed + 1}))
    assert not np.array_equal(c.record.signal("theta_cmd_rad"), a.record.signal("theta_cmd_rad"))


def test_batch_engine_equals_the_one_run_loop_on_a_random_sample_of_sweep_members():
    rng = np.random.default_rng(11)
    names = ["Cmq", "Cma", "Czde", "Cmde", "Czq", "Cmad"]
    specs = []
    for _ in range(12):
        name = str(rng.choice(names))
        specs.append(
            spec(
                pilot={"model": "precision", "gain": float(rng.uniform(2, 12))},
                aircraft={"derivatives": {name: float(rng.uniform(-2, 3)) * -1.0}},
                actuator={"rate_limit_deg_s": float(rng.uniform(10, 60))},
                rover={"q_amp_deg_s": float(rng.uniform(6, 14))},
                seed=int(rng.integers(1000)),
            )
        )
    batch = fly_batch(specs)
    for s, b in zip(specs, batch, strict=True):
        one = fly(s)
        np.testing.assert_allclose(b.record.data, one.record.data, rtol=1e-9, atol=1e-12)
        assert b.row["pio_level_pct"] == pytest.approx(one.row["pio_level_pct"], abs=1e-9)
        assert b.row["status"] == one.row["status"]


def test_onset_gain_brackets_the_change_from_no_pio_to_pio():
    reference = RunSpec.model_validate({"pilot": {"model": "tustin"}})
    result = find_onset(reference, OnsetConfig(rel_tol=0.02))
    assert result.lower is not None and result.upper is not None
    assert result.level_lower_pct == 0.0 < result.level_upper_pct
    assert (result.upper - result.lower) / result.upper <= 0.02
    # flying the two ends again gives the same verdicts
    lo, hi = (fly(reference.model_copy(update={"pilot": reference.pilot.model_copy(
        update={"gain": g})})) for g in (result.lower, result.upper))  # fmt: skip
    assert lo.row["pio_level_pct"] == 0.0
    assert hi.row["pio_level_pct"] > 0.0


def test_a_run_that_raises_and_a_run_that_diverges_are_recorded_and_the_others_complete():
    good = spec(pilot={"model": "tustin", "gain": 1.0})
    # A derivative so large that the state matrix overflows: the LQR design raises.
    raises = spec(aircraft={"derivatives": {"Cma": 1e308}})
    # A tight attitude bound and a violent pilot: the run leaves its envelope.
    diverges = spec(plant={"kind": "linear", "max_theta_deg": 1.0},
                    pilot={"model": "tustin", "gain": 20.0})  # fmt: skip
    rows = [o.row for o in fly_batch([good, raises, diverges])]
    assert rows[0]["status"] == "ok" and rows[0]["reason"] == ""
    assert rows[1]["status"] == "failed"
    assert "Cma=1e+308" in rows[1]["reason"] and "not finite" in rows[1]["reason"]
    assert rows[2]["status"] == "diverged"
    assert "|theta|" in rows[2]["reason"] and "above limit 1 deg" in rows[2]["reason"]
    assert rows[2]["duration_flown_s"] < 20.0


def test_run_id_is_canonical_and_changes_with_any_parameter():
    a = spec(aircraft={"derivatives": {"Cmq": -10.0, "Cma": -1.0}})
    b = spec(aircraft={"derivatives": {"Cma": -1.0, "Cmq": -10.0}}, name="another label")
    assert a.run_id() == b.run_id()  # key order and the name are not parameters
    assert spec(aircraft={"derivatives": {"Cmq": -10.0, "Cma": -1.01}}).run_id() != a.run_id()
    assert a.model_copy(update={"seed": a.seed + 1}).run_id() != a.run_id()


def test_a_run_that_overflows_to_non_finite_values_is_recorded_as_diverged():
    # Statically unstable (Cma > 0) with an elevator that can barely move: the state grows
    # until it overflows; the bounds are too wide to catch it first.
    s = spec(
        duration_s=60.0,
        plant={"kind": "linear", "max_theta_deg": 1.7e308, "max_q_deg_s": 1.7e308},
        aircraft={"derivatives": {"Cma": 5000.0}},
        actuator={"position_limit_deg": 0.1},
    )
    row = fly(s).row
    assert row["status"] == "diverged"
    assert row["reason"].startswith("non-finite")  # names the signals that overflowed
    assert row["duration_flown_s"] < 60.0


def test_a_resumed_campaign_reuses_the_onset_gains_it_stored():
    from harness.execution.onset import (
        OnsetResult,
        known_onsets,
        onset_table,
        resolve_onsets,
        search_key,
    )
    from harness.execution.onset import with_gain as at_gain

    config = OnsetConfig(rel_tol=0.05)
    base = spec(pilot={"model": "crossover", "gain_onset_factor": 2.0})
    runs, found = resolve_onsets([base], [base], config)
    (key,) = found
    assert key == search_key(at_gain(base, config.gain_min), config)
    assert runs[0].pilot.gain == pytest.approx(2.0 * found[key][1].gain)
    # What the store keeps round-trips, and a stored result is used instead of a search.
    assert known_onsets(onset_table(found)) == {key: found[key][1]}
    stored = {key: OnsetResult(3.0, 3.21, 0.0, 1.0, 16)}
    again, _ = resolve_onsets([base], [base], config, stored)
    assert again[0].pilot.gain == pytest.approx(2.0 * 3.21)


def test_onset_searches_in_lockstep_find_what_each_finds_alone():
    """The searches of three pilot models fly each round as one batch (``find_onsets``):
    brackets, levels and runs are those of each search flown on its own."""
    config = OnsetConfig(rel_tol=0.05, points=4)
    refs = [spec(pilot={"model": m, "gain": 1.0}) for m in ("tustin", "precision", "crossover")]
    told: list[list[tuple]] = [[], [], []]
    together = find_onsets(refs, config, [lambda lo, hi, i=i: told[i].append((lo, hi))
                                          for i in range(3)])  # fmt: skip
    for ref, found, seen in zip(refs, together, told, strict=True):
        alone: list[tuple] = []
        assert found == find_onset(ref, config, lambda lo, hi, a=alone: a.append((lo, hi)))
        assert seen == alone
    assert all(r.upper is not None for r in together)
