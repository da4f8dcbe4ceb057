"""What ``harness run`` imports when it has nothing to fly (a resume): no python-control
(which imports ``matplotlib.pyplot``), no matplotlib and no Rerun, even for a campaign
that records (a property, not a timing: timings are in benchmarks/)."""

from __future__ import annotations

import json
import subprocess
import sys

CAMPAIGN = """\
name: resumed
seed: 1
duration_s: 20
plant: {kind: linear}
record: pio
scenarios:
  - {pilot: {model: tustin, gain: 1.0}}
  - {pilot: {model: tustin, gain_onset_factor: 1.0}}
onset: {rel_tol: 0.2, points: 2}
"""

RESUME = """\
import json, sys
from harness.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "modules": sorted({m.split(".")[0] for m in sys.modules})}))
"""


def test_a_resume_with_nothing_to_fly_imports_no_control_matplotlib_or_rerun(
    cli, campaign_file, tmp_path
):
    path = campaign_file(CAMPAIGN)
    out = tmp_path / "o"
    code, _, err = cli("run", path, "--out", out, "--quiet", "--workers", "1")
    assert code == 0, err
    assert len(list((out / "recordings").glob("*.rrd"))) == 1  # the PIO run recorded
    # an edited file (a comment) is validated again: the full path, not the remembered answer
    path.write_text(CAMPAIGN + "# edited\n")
    args = ["run", str(path), "--out", str(out), "--quiet"]
    done = subprocess.run([sys.executable, "-c", RESUME, *args], capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    got = json.loads(done.stdout.splitlines()[-1])
    assert got["code"] == 0
    assert "harness" in got["modules"] and "pandas" in got["modules"]
    heavy = {"control", "matplotlib", "rerun", "mpl_toolkits"}
    assert not heavy & set(got["modules"]), sorted(heavy & set(got["modules"]))
