"""The store's results table is decoded once per state of the store: a table asked for
again is the same as one built afresh, and a stored run makes it new."""

from __future__ import annotations

import pandas as pd

from harness.execution.store import ResultsStore


def _row(run_id: str, level: float) -> tuple[str, dict]:
    return "{}", {"run_id": run_id, "status": "ok", "pio_level_pct": level}


def test_a_table_asked_for_again_equals_one_built_afresh_until_a_run_is_stored(tmp_path):
    store = ResultsStore(tmp_path, "c")
    try:
        store.add_many([_row("a", 1.0), _row("b", 2.0)])
        store.export(order=["b", "a"])
        first = store.frame(current=True)
        first.loc[0, "pio_level_pct"] = 99.0  # the caller's copy, not the store's
        again = store.frame(current=True)
        assert list(again["run_id"]) == ["b", "a"]
        assert list(again["pio_level_pct"]) == [2.0, 1.0]
        store.add_many([_row("c", 3.0)])  # not in the campaign's order: not current
        assert list(store.frame()["run_id"]) == ["b", "a", "c"]
        assert list(store.frame(current=True)["run_id"]) == ["b", "a"]
    finally:
        store.close()
    reader = ResultsStore(tmp_path)
    try:
        pd.testing.assert_frame_equal(reader.frame(), pd.DataFrame(reader.rows()))
        assert list(reader.frame()["run_id"]) == ["b", "a", "c"]
    finally:
        reader.close()
