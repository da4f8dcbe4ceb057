"""What the criteria keep per aircraft across batches (``_memo.py``): a hit returns what a
miss computes, pilots of one aircraft share one evaluation, and the memo stays bounded."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from harness.campaign.campaign_file import load_campaign
from harness.core import memo as _memo
from harness.core.statespace import StateSpace, tf2ss
from harness.execution.build import build
from harness.execution.onset import with_gain
from harness.scoring.columns import CRITERIA_COLUMNS, names
from harness.scoring.criteria import pilot_vehicle, rate_loop
from harness.scoring.criteria._system import as_rational
from harness.scoring.criteria.loop import open_loop

CAMPAIGN = Path(__file__).parents[1] / "campaigns" / "paper_stage1.yaml"
COLUMNS = names(CRITERIA_COLUMNS)


def _forget() -> None:
    """Empty every memo: the next batch computes everything anew."""
    _memo.forget_all()
    assert len(pilot_vehicle._ATTITUDE) == len(rate_loop._SERVOS) == 0


@pytest.fixture(scope="module")
def two_pilots_one_aircraft() -> list[list]:
    """The nominal aircraft under two pilot models, each pilot's runs as its own batch
    (as the runner forms them: a pilot model is part of a batch's structure)."""
    campaign = load_campaign(CAMPAIGN)
    first = {}
    for spec in campaign.runs:
        first.setdefault((spec.pilot.model, spec.aircraft.key()), spec)
    aircraft = campaign.runs[0].aircraft.key()
    groups = [
        [with_gain(first[(model, aircraft)], gain) for gain in (1.0, 3.0)]
        for model in ("tustin", "precision")
    ]
    return [[f.loop for f in build(g).facts] for g in groups]


def test_a_batch_after_another_pilots_batch_gets_what_it_gets_alone(
    two_pilots_one_aircraft: list[list],
) -> None:
    """The precision pilot's batch after the Tustin pilot's (aircraft results kept) equals
    the precision pilot's batch computed with nothing kept, column for column."""
    tustin, precision = two_pilots_one_aircraft
    assert tustin[0].vehicle.aircraft_key == precision[0].vehicle.aircraft_key
    assert tustin[0].vehicle is not precision[0].vehicle  # built in separate batches
    _forget()
    alone = pilot_vehicle.loop_columns_batch(precision, COLUMNS)
    _forget()
    pilot_vehicle.loop_columns_batch(tustin, COLUMNS)
    kept = len(pilot_vehicle._ATTITUDE), len(rate_loop._SERVOS)
    after = pilot_vehicle.loop_columns_batch(precision, COLUMNS)
    assert kept == (len(pilot_vehicle._ATTITUDE), len(rate_loop._SERVOS)) == (1, 1)
    for row_alone, row_after in zip(alone, after, strict=True):
        assert row_alone.keys() == row_after.keys()
        for name, value in row_alone.items():
            if isinstance(value, str):
                assert row_after[name] == value, name
            else:
                assert row_after[name] == value or (
                    math.isnan(value) and math.isnan(row_after[name])
                ), name


def test_pilots_of_one_aircraft_share_its_controlled_element(
    two_pilots_one_aircraft: list[list],
) -> None:
    """One validated ``θ/p`` object per aircraft, whichever batch asks first."""
    tustin, precision = two_pilots_one_aircraft
    first = pilot_vehicle.controlled_element(tustin[0].vehicle)
    assert pilot_vehicle.controlled_element(precision[0].vehicle) is first


def test_a_product_loop_takes_the_values_of_its_combined_realization() -> None:
    """``open_loop`` of a state-space ``Y_c`` evaluates as the product of its factors:
    equal to the values of the combined (series) realization to rounding, with the
    zeros and poles of both factors."""
    yc = tf2ss(np.array([-2.0, -1.0]), np.array([1.0, 1.4, 1.0, 0.0]))
    loop = open_loop(yc, [5.0, 1.0], [1.0, 0.0])
    assert len(loop.factors) == 2
    s = 1j * np.logspace(-2, 2, 200)
    combined = as_rational(StateSpace(*loop.ss))
    np.testing.assert_allclose(loop(s), combined(s), rtol=1e-12)
    np.testing.assert_allclose(
        np.sort_complex(loop.roots()), np.sort_complex(combined.roots()), rtol=1e-9, atol=1e-12
    )


def test_the_memo_keeps_the_most_recently_used_entries() -> None:
    memo: _memo.Memo[int] = _memo.Memo(2)
    memo.put("a", 1)
    memo.put("b", 2)
    assert memo.find("a") == 1  # "a" is now the most recent
    memo.put("c", 3)
    assert (memo.find("b"), memo.find("a"), memo.find("c"), len(memo)) == (None, 1, 3, 2)
    assert memo.get("a", lambda: 99) == 1
    assert memo.get("d", lambda: 4) == 4 and memo.find("c") is None


def test_arrays_key_tells_values_and_shapes_apart() -> None:
    a = np.arange(4.0)
    assert _memo.arrays_key(a) == _memo.arrays_key(a.copy())
    assert _memo.arrays_key(a) != _memo.arrays_key(a.reshape(2, 2))
    assert _memo.arrays_key(a) != _memo.arrays_key(a + 1e-15)
