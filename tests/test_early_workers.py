"""``harness run`` into a fresh folder starts a warm server before it validates the file
and forks its workers from it (``commands/_warm``, ``execution/warm_server``): the same
table as on one worker, workers warm at their start, and stopped whether the campaign
flies or is refused."""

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


def test_the_workers_load_rerun_early_unless_the_file_records_nothing(tmp_path):
    from harness.commands._resume import CampaignFile
    from harness.commands._warm import may_record

    def file(text: bytes) -> CampaignFile:
        path = tmp_path / "c.yaml"
        path.write_bytes(text)
        return CampaignFile(path)

    assert may_record(file(b"name: a\nrecord: none\n")) is False
    assert may_record(file(b"name: a\nrecord: all\n")) is True
    assert may_record(file(b"name: a\n")) is True  # the default, pio, records the PIO runs
    assert may_record(file(b"name: [unclosed\n")) is True  # in doubt: the full path says why


def _where() -> tuple[int, int | None, bool, bool, int]:
    """In a worker: its parent, the warm server's pid as it knows it, whether numba's
    dispatcher for the envelope kernel and scipy.linalg were there before its first task,
    and its own pid."""
    import os
    import sys

    from harness.core.kernels import first_violation
    from harness.execution import workers

    loaded = bool(getattr(first_violation, "signatures", None))
    return os.getppid(), workers.SERVER_PID, loaded, "scipy.linalg" in sys.modules, os.getpid()


def test_warm_workers_are_forked_from_the_server_with_its_kernels_loaded():
    import os

    from harness.execution import warm_server
    from harness.execution.workers import Workers

    warm_server.start()
    with Workers(2, warm=True) as workers:
        got = workers.map(_where, [(), (), (), ()])
    servers = {server for _, server, *_ in got}
    assert len(servers) == 1 and None not in servers and os.getpid() not in servers
    assert all(parent == server for parent, server, *_ in got)  # forked by the server
    assert all(loaded and linalg for _, _, loaded, linalg, _ in got)  # warm at their start
    assert len({pid for *_, pid in got}) <= 2
    assert not multiprocessing.active_children()  # stopped with the context


def test_no_warm_server_for_a_main_module_read_from_stdin(monkeypatch):
    import sys
    import types

    from harness.execution import warm_server

    main = types.ModuleType("__main__")
    monkeypatch.setitem(sys.modules, "__main__", main)
    assert warm_server.usable()  # python -c: no file to run again
    main.__file__ = __file__
    assert warm_server.usable()
    main.__file__ = "<stdin>"  # python - < script.py
    assert not warm_server.usable()
