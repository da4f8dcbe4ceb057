"""``harness run`` again after it finished answers from what it remembered, and only
while nothing it depends on changed: an edited file is validated again, a store that
lost runs flies them, another writer is refused as before (``commands/_resume``)."""

from __future__ import annotations

import fcntl
import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

from harness.commands._resume import RECORD_NAME

CAMPAIGN = """\
name: remembered
seed: 3
duration_s: 10
plant: {kind: linear}
controller: {kind: lqr}
record: none
sweep:
  axes:
    pilot.gain: {linspace: [1.0, 4.0, 2]}
"""

RUN = """\
import json, sys
from harness.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted({m.split(".")[0] for m in sys.modules})}))
"""


def run_apart(*args: str | Path) -> tuple[int, str, str, set[str]]:
    """``harness ARGS`` in a fresh interpreter: exit code, stdout (without the line of
    modules), stderr, and the top-level modules it imported."""
    done = subprocess.run([sys.executable, "-c", RUN, *map(str, args)], capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    *lines, last = done.stdout.splitlines()
    got = json.loads(last)
    return got["code"], "".join(f"{line}\n" for line in lines), done.stderr, set(got["modules"])


def test_the_same_command_again_answers_as_the_full_path_without_validating(
    cli, campaign_file, tmp_path
):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    args = ("run", path, "--out", out, "--workers", "1")
    code, first, _, _ = run_apart(*args, "--quiet")  # as typed: the key holds sys.path
    assert code == 0 and (out / RECORD_NAME).is_file()
    code, again, err, modules = run_apart(*args)
    assert code == 0
    assert again == first
    assert "resuming: 2 stored, 0 to fly" in err
    assert not {"pydantic", "numpy", "pandas", "numba"} & modules  # nothing validated
    (out / RECORD_NAME).unlink()  # the full path, for comparison
    code, full, full_err, _ = run_apart(*args)
    assert code == 0
    assert full == again
    assert full_err.splitlines()[0] == err.splitlines()[0]  # the resume line
    assert (out / RECORD_NAME).is_file()  # remembered again


def test_an_edited_file_is_validated_again(cli, campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    assert run_apart("run", path, "--out", out, "--quiet", "--workers", "1")[0] == 0
    _, _, _, modules = run_apart("run", path, "--out", out, "--quiet")
    assert "pydantic" not in modules  # unedited: the remembered answer
    path.write_text(CAMPAIGN + "# a comment changes no run\n")
    code, _, _, modules = run_apart("run", path, "--out", out, "--quiet")
    assert code == 0
    assert "pydantic" in modules  # validated again, though it flies nothing
    path.write_text(CAMPAIGN + "bogus: 1\n")
    code, out_text, err = cli("run", path, "--out", out, "--quiet")
    assert code == 2
    assert "unknown key" in err and out_text == ""


def test_a_store_that_lost_runs_flies_them_again(cli, campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    code, first, _ = cli("run", path, "--out", out, "--quiet", "--workers", "1")
    assert code == 0
    with sqlite3.connect(out / "results.sqlite") as db:  # as a run killed before its commit
        db.execute("DELETE FROM runs WHERE seq = (SELECT MAX(seq) FROM runs)")
    db.close()
    code, again, err = cli("run", path, "--out", out, "--workers", "1")
    assert code == 0
    assert "resuming: 1 stored, 1 to fly" in err
    assert again == first
    with sqlite3.connect(out / "results.sqlite") as db:
        assert db.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 2
    db.close()


def test_a_wider_sweep_flies_the_new_runs(cli, campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    assert cli("run", path, "--out", out, "--quiet", "--workers", "1")[0] == 0
    path.write_text(CAMPAIGN.replace("4.0, 2]", "4.0, 3]"))  # 1.0 and 4.0 stored, 2.5 new
    code, text, err = cli("run", path, "--out", out, "--workers", "1")
    assert code == 0
    assert "resuming: 2 stored, 1 to fly" in err
    assert text.startswith("3 runs: 3 ok")


def test_a_store_another_run_is_writing_is_refused_as_before(campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    assert run_apart("run", path, "--out", out, "--quiet", "--workers", "1")[0] == 0
    fd = os.open(out / ".harness.lock", os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # another writer holds the store
        code, _, _, _ = run_apart("run", path, "--out", out, "--quiet")
    finally:
        os.close(fd)
    assert code == 2


def test_a_campaign_with_plugins_is_never_remembered(cli, campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN + "plugins: [json]\n"), tmp_path / "out"
    assert cli("run", path, "--out", out, "--quiet", "--workers", "1")[0] == 0
    assert not (out / RECORD_NAME).exists()


def test_fresh_never_answers_from_the_record(campaign_file, tmp_path):
    path, out = campaign_file(CAMPAIGN), tmp_path / "out"
    assert run_apart("run", path, "--out", out, "--quiet", "--workers", "1")[0] == 0
    code, _, err, modules = run_apart("run", path, "--out", out, "--workers", "1", "--fresh")
    assert code == 0
    assert "resuming" not in err and "pydantic" in modules  # flown again from scratch
