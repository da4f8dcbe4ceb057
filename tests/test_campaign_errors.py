"""Bad campaign files are refused before anything runs: exit 2, file:line: key, no trace."""

from __future__ import annotations

import pytest

BASE = """\
name: bad
seed: 1
duration_s: 5
plant: {kind: linear}
pilot:
  model: tustin
  gain: 2.0
"""

CASES = [
    # (replace this text, by this, expected line, expected fragments)
    ("  gain: 2.0\n", "  gian: 2.0\n", 7, ["pilot.gian", "did you mean 'gain'"]),
    ("  gain: 2.0\n", "  gain: lots\n", 7, ["pilot.gain", "valid number"]),
    ("name: bad\n", "", None, ["name", "required key is missing"]),
    ("duration_s: 5\n", "duration_s: 5\ndt_s: -0.01\n", 4, ["dt_s", "greater than 0"]),
    ("duration_s: 5\n", "duration_s: 5\ndt_s: 0\n", 4, ["dt_s", "greater than 0"]),
    (
        "  gain: 2.0\n",
        "  gain: 2.0\n  delay_s: 0.301\n",
        None,
        ["not a whole number of base steps"],
    ),
    ("  model: tustin\n", "  model: tustn\n", 6, ["pilot.model", "did you mean 'tustin'"]),
    (
        "plant: {kind: linear}\n",
        "plant: {kind: linear}\naircraft: {model: b737}\n",
        5,
        ["aircraft", "unknown aircraft 'b737'"],
    ),
    ("  gain: 2.0\n", "  gain: .nan\n", 7, ["pilot.gain", "finite"]),
    ("  gain: 2.0\n", "  gain: .inf\n", 7, ["pilot.gain", "finite"]),
    ("seed: 1\n", "seed: 1\nscenarois: []\n", 3, ["scenarois", "did you mean 'scenarios'"]),
    ("plant: {kind: linear}\n", "plant: {kind: boeing}\n", 4, ["plant"]),
    (
        "plant: {kind: linear}\n",
        "plant: {kind: linear}\naircraft: {derivatives: {Cmqq: 1}}\n",
        5,
        ["did you mean 'Cmq'"],
    ),
]


@pytest.mark.parametrize(("old", "new", "line", "fragments"), CASES)
def test_bad_campaign_is_refused_with_file_line_and_key(
    cli, campaign_file, tmp_path, old, new, line, fragments
):
    assert old in BASE
    path = campaign_file(BASE.replace(old, new))
    out = tmp_path / "out"
    code, _, err = cli("run", path, "--out", out, "--quiet")
    assert code == 2
    assert "Traceback" not in err
    assert str(path) in err
    if line is not None:
        assert f"{path}:{line}:" in err
    for fragment in fragments:
        assert fragment in err
    assert not out.exists()  # refused before anything ran


def test_scenario_error_points_at_the_scenario_line(cli, campaign_file):
    path = campaign_file(BASE + "scenarios:\n  - name: a\n    pilot: {gain: -1}\n")
    code, _, err = cli("plan", path)
    assert code == 2
    assert f"{path}:10: pilot.gain" in err
    assert "greater than 0" in err


def test_missing_file_and_broken_yaml(cli, campaign_file, tmp_path):
    code, _, err = cli("run", tmp_path / "nope.yaml")
    assert code == 2 and "cannot read" in err
    code, _, err = cli("run", campaign_file("name: [unclosed\n"))
    assert code == 2 and "not valid YAML" in err and "Traceback" not in err
