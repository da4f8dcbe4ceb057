"""``harness run`` into a fresh folder starts its workers before it validates the file
(``commands/_warm``): the same table as on one worker, and the workers stopped whether
the campaign flies or is refused."""

from __future__ import annotations

import multiprocessing

import pandas as pd

CAMPAIGN = """\
name: early
seed: 4
duration_s: 10
plant: {kind: linear}
scenarios:
  - {pilot: {model: tustin, gain: 1.0}}
  - {pilot: {model: tustin, gain_onset_factor: 1.0}}
sweep:
  axes:
    aircraft.derivatives.Cmq: [-23.92, -11.96]
onset: {rel_tol: 0.2, points: 2}
"""


def _table(out) -> pd.DataFrame:
    return pd.read_parquet(out / "results.parquet").drop(columns=["wall_time_s"])


def test_a_fresh_run_on_early_workers_equals_one_worker(cli, campaign_file, tmp_path):
    path = campaign_file(CAMPAIGN)
    code, _, err = cli("run", path, "--out", tmp_path / "two", "--quiet", "--workers", "2")
    assert code == 0, err
    assert not multiprocessing.active_children()  # stopped with the command
    code, _, err = cli("run", path, "--out", tmp_path / "one", "--quiet", "--workers", "1")
    assert code == 0, err
    pd.testing.assert_frame_equal(_table(tmp_path / "two"), _table(tmp_path / "one"))


def test_a_refused_file_stops_the_early_workers(cli, campaign_file, tmp_path):
    path = campaign_file(CAMPAIGN + "bogus: 1\n")
    code, out, err = cli("run", path, "--out", tmp_path / "o", "--quiet", "--workers", "2")
    assert code == 2 and "unknown key" in err and out == ""
    assert not multiprocessing.active_children()
    assert not (tmp_path / "o").exists()  # refused before anything was written


def test_the_workers_load_rerun_early_unless_the_file_records_nothing():
    from harness.commands._warm import may_record

    assert may_record(b"name: a\nrecord: none\n") is False
    assert may_record(b"name: a\nrecord: all\n") is True
    assert may_record(b"name: a\n") is True  # the default, pio, records the PIO runs
    assert may_record(b"name: [unclosed\n") is True  # in doubt: the full path says why
