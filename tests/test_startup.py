"""Start-up: the command line and the pytest plugin import no numerical library until a
command runs or a campaign file is collected (a property, not a timing: timings are in
benchmarks/)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

HEAVY = ("numpy", "pandas", "scipy", "numba", "jsbsim", "rerun", "matplotlib", "control")


def imported_after(code: str) -> set[str]:
    """Top-level modules a fresh interpreter holds after running ``code``."""
    script = f"{code}\nimport sys, json\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True,
                         text=True, check=True).stdout  # fmt: skip
    return {name.split(".")[0] for name in json.loads(out.splitlines()[-1])}


def test_building_the_parser_imports_no_numerical_library():
    got = imported_after("from harness.cli import build_parser\nbuild_parser()")
    assert "harness" in got
    assert not got & set(HEAVY), sorted(got & set(HEAVY))


def test_the_pytest_plugin_imports_no_numerical_library():
    got = imported_after("import harness.pytest_plugin")
    assert "pytest" in got
    assert not got & set(HEAVY), sorted(got & set(HEAVY))


@pytest.mark.parametrize("command", ["", "plan", "run", "check", "rover", "modes", "report",
                                     "replay", "record", "onset"])  # fmt: skip
def test_help_of_every_command_works(command):
    args = [sys.executable, "-m", "harness.cli", *([command] if command else []), "--help"]
    done = subprocess.run(args, cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "usage: harness" in done.stdout


def test_the_constants_the_parser_repeats_agree_with_their_modules():
    from harness.commands import modes, report, rover
    from harness.outputs.report.stage1 import MARGIN_PP
    from harness.plants.linear.model import AIRCRAFT_MODELS
    from harness.scoring import rover as scoring

    assert modes.AIRCRAFT_MODELS == AIRCRAFT_MODELS
    assert report.MARGIN_PP == MARGIN_PP
    assert rover.THRESHOLDS == tuple(scoring.RoverThresholds.model_fields)
    assert rover.Q_UNITS == tuple(scoring.Q_UNITS)
    assert rover.CMD_SENSES == tuple(scoring.CMD_SENSES)


def test_validating_a_campaign_imports_no_numba():
    """The blocks' modules hold the config sections; their kernels load numba when they
    are first called, not when a campaign is validated (``harness.core.jit``)."""
    got = imported_after(
        "from harness.campaign.campaign_file import load_campaign\n"
        "load_campaign('campaigns/paper_stage1.yaml')\n"
        "load_campaign('campaigns/piezo_table1.yaml')\n"
        "import harness.execution.execute"
    )
    assert "pydantic" in got
    assert "numba" not in got


def test_a_lazy_kernel_is_numba_kernel_and_calls_kernels_it_names():
    """A kernel calling other kernels (the ROVER detector's inlined helpers) compiles
    with real dispatchers in place, and computes what the plain Python function does."""
    code = (
        "import numpy as np\n"
        "from harness.scoring import rover_kernel as rk\n"
        "lazy = rk.rover_kernel\n"
        "assert lazy.signatures == []\n"
        "s = rk.new_state(1)[0][0, 0].copy()\n"
        "x = np.sin(np.linspace(0.0, 20.0, 400))\n"
        "compiled = [rk.detect(s, 0.05 * i, v, 0.1) for i, v in enumerate(x)]\n"
        "import numba\n"
        "assert isinstance(rk.detect, numba.core.registry.CPUDispatcher)\n"
        "s2 = rk.new_state(1)[0][0, 0].copy()\n"
        "plain = [rk.detect.py_func(s2, 0.05 * i, v, 0.1) for i, v in enumerate(x)]\n"
        "assert compiled == plain and any(compiled), (compiled, plain)\n"
        "assert isinstance(rk._confirm, numba.core.registry.CPUDispatcher)\n"
    )
    assert "numba" in imported_after(code)
