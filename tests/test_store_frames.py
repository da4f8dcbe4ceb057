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


def test_rows_kept_decoded_by_the_writer_give_the_table_a_reader_decodes(tmp_path):
    from harness.execution.store import encode_row

    rows = [{"run_id": "a", "status": "ok", "x": float("nan"), "v": [1, 2]},
            {"run_id": "b", "status": "failed", "x": 1e-300, "v": None}]  # fmt: skip
    texts = [encode_row(r) for r in rows]
    store = ResultsStore(tmp_path, "c")
    try:
        import json

        store.add_encoded([(r["run_id"], "{}", t) for r, t in zip(rows, texts, strict=True)],
                          [json.loads(t) for t in texts])  # fmt: skip
        store.add_encoded([("a", "{}", encode_row(rows[0] | {"x": 2.0}))])  # a again: stored anew
        store.export(order=["b", "a"])
        written = store.frame()
    finally:
        store.close()
    reader = ResultsStore(tmp_path)
    try:
        pd.testing.assert_frame_equal(written, reader.frame())
        assert list(written["x"]) == [1e-300, 2.0]
    finally:
        reader.close()
