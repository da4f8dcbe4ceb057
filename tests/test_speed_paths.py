"""The run path's fast numerics (issue 19): the same answers as independent constructions,
and ``harness run`` without python-control or matplotlib."""

from __future__ import annotations

import subprocess
import sys

import control
import numpy as np
import pytest
from conftest import REPO
from scipy.stats import ortho_group

from harness.control.lqr import TRACK_INDEX, LQRConfig, design_servo
from harness.core.statespace import StateSpace, pade, series, tf2ss
from harness.plants.linear.model import build_model
from harness.scoring.criteria._resolvent import Resolvent
from pilots.base import discretise
from pilots.models import Precision, Tustin

NO_PLOTTING = """
import sys
from harness.cli import main
code = main(["run", sys.argv[1], "--workers", "1", "--quiet", "--out", sys.argv[2]])
loaded = sorted(m for m in sys.modules if m.split(".")[0] in ("matplotlib", "control"))
print(code, loaded)
"""


def test_harness_run_imports_neither_python_control_nor_matplotlib(tmp_path):
    """The quick start (its runs shortened to 10 s) flown, scored and recorded in this
    process (one worker: LQR, pilots, criteria, recordings all here) loads neither."""
    text = (REPO / "campaigns" / "quickstart.yaml").read_text()
    assert "duration_s: 60\n" in text
    campaign = tmp_path / "quickstart.yaml"
    campaign.write_text(text.replace("duration_s: 60\n", "duration_s: 10\n"))
    done = subprocess.run([sys.executable, "-c", NO_PLOTTING, str(campaign), str(tmp_path / "out")],
                          cwd=REPO, capture_output=True, text=True, check=True)  # fmt: skip
    assert done.stdout.strip().splitlines()[-1] == "0 []", done.stdout + done.stderr


@pytest.mark.parametrize("n_inputs", [1, 2])
def test_resolvent_equals_a_product_of_lags_in_any_basis(n_inputs):
    """Six first-order lags in series, ``prod a_i / (s + a_i)``, hidden in a dense basis
    (an orthogonal similarity): the Schur back substitution gives the product at 2000
    frequencies over six decades, and the dense path at a few, to 1e-12 of the peak
    gain (a backward-stable solve: the 1e-16 values of the roll-off at 1000 rad/s carry
    roundoff of the peak's size, as a dense LU's do)."""
    lags = np.array([0.05, 0.3, 1.0, 4.0, 20.0, 90.0])
    n = lags.size
    a = np.diag(-lags) + np.diag(lags[1:], -1)  # x_i' = -a_i x_i + a_i x_{i-1}
    b = np.zeros((n, n_inputs))
    b[0, 0] = lags[0]
    c = np.zeros((1, n))
    c[0, -1] = 1.0
    t = ortho_group.rvs(n, random_state=3)
    res = Resolvent(t @ a @ t.T, t @ b, c @ t.T, np.zeros((1, n_inputs)))
    for w in (np.logspace(-3, 3, 2000), np.array([0.1, 7.0])):
        s = 1j * w
        exact = np.prod(lags / (s[:, None] + lags), axis=1)
        got = res.values(s)
        assert got.shape == (w.size, 1, n_inputs)
        np.testing.assert_allclose(got[:, 0, 0], exact, rtol=1e-12, atol=1e-12)
        if n_inputs == 2:
            assert np.all(got[:, 0, 1] == 0.0)


def _same(ours, theirs) -> None:
    for x, y in zip(ours, theirs, strict=True):
        assert np.shape(x) == np.shape(y) and np.array_equal(x, y)


def test_statespace_helpers_equal_python_control_bitwise():
    """Padé coefficients, ``tf2ss`` (static gains without states) and the series
    connection: python-control's matrices, bit for bit."""
    for delay_s in (0.0, 0.1, 0.37):
        for order in (3, 8):
            assert pade(delay_s, order) == tuple(map(list, control.pade(delay_s, order)))
    for num, den in [([2.0], [4.0]), ([1.0, 2.0], [0.5, 1.0]), ([3.0, 1.0], [1.0, 2.0, 5.0])]:
        ours, theirs = tf2ss(np.array(num), np.array(den)), control.tf2ss(num, den)
        _same((ours.A, ours.B, ours.C, ours.D), (theirs.A, theirs.B, theirs.C, theirs.D))
    first = tf2ss(np.array([1.0, 3.0]), np.array([1.0, 2.0, 5.0]))
    second = tf2ss(np.array([2.0]), np.array([0.5, 1.0]))
    ours = series(second, first)
    theirs = control.tf2ss([2.0], [0.5, 1.0]) * control.tf2ss([1.0, 3.0], [1.0, 2.0, 5.0])
    _same((ours.A, ours.B, ours.C, ours.D), (theirs.A, theirs.B, theirs.C, theirs.D))
    value = StateSpace(ours.A, ours.B, ours.C, ours.D)(2.0j)
    assert value == pytest.approx(complex(theirs(2.0j)), rel=1e-14)


def test_servo_and_pilots_equal_python_control_bitwise():
    """The LQR gains (scipy's Riccati solution) and the pilots' ZOH realisations are
    ``control.lqr``'s and ``control.c2d``'s, bit for bit."""
    for over in ({}, {"Cmq": -11.96}):
        model = build_model("b747-etkin", **over)
        for track in ("theta", "q"):
            cfg = LQRConfig(track=track)
            ours = design_servo(model, cfg)
            a = np.zeros((5, 5))
            a[:4, :4] = model.A
            a[4, TRACK_INDEX[track]] = -1.0
            b = np.append(model.B, 0.0)[:, None]
            k = np.asarray(control.lqr(a, b, np.diag(cfg.Q), np.array([[cfg.R]]))[0])[0]
            assert np.array_equal(ours.K_x, k[:4]) and ours.K_z == k[4]
    for pilot in (Tustin(), Precision()):
        ours = discretise(pilot, 2.5, 0.2, 1.0 / 120)
        num, den = pilot.transfer_function()
        theirs = control.c2d(control.tf2ss(2.5 * np.asarray(num), den), 1.0 / 120, "zoh")
        _same((ours.A, ours.B, ours.C, ours.D),
              (theirs.A, theirs.B[:, 0], theirs.C[0], theirs.D[0, 0]))  # fmt: skip


def test_the_public_loop_hands_python_control_the_same_model():
    """``harness.loop(run).theta_per_cmd`` is the harness's own state space; its
    ``to_control()`` is python-control's model of it: the same value at every ``s``."""
    import harness
    from harness.campaign.spec import RunSpec

    theta_per_cmd = harness.loop(RunSpec(name="x", duration_s=1.0)).theta_per_cmd
    s = 1j * np.logspace(-2, 2, 9)
    np.testing.assert_allclose(control.evalfr(theta_per_cmd.to_control(), s[0]),
                               theta_per_cmd(s[0]), rtol=1e-12)  # fmt: skip
    np.testing.assert_allclose(theta_per_cmd.to_control()(s), theta_per_cmd(s), rtol=1e-12)


def test_realization_polynomials_and_negated_resolvent_equal_their_constructions():
    """``_ss2tf`` gives scipy's ``ss2tf`` polynomials bit for bit (1 to 8 states, with
    and without a feedthrough, and a static gain), and ``Resolvent.negated`` the values
    of the resolvent of ``(A, B, -C, -D)`` bit for bit, on both of its paths."""
    from scipy.signal import ss2tf

    from harness.scoring.criteria._system import _ss2tf

    rng = np.random.default_rng(5)
    for n in range(1, 9):
        for feedthrough in (0.0, 0.7):
            a, b, c = rng.normal(size=(n, n)), rng.normal(size=(n, 1)), rng.normal(size=(1, n))
            d = np.array([[feedthrough]])
            num, den = ss2tf(a, b, c, d)
            ours = _ss2tf(a, b, c, d)
            assert np.array_equal(ours[0], num[0]) and np.array_equal(ours[1], den)
            for w in (np.logspace(-2, 2, 40), np.array([0.3, 3.0])):
                got = Resolvent(a, b, c, d).negated().values(1j * w)
                assert np.array_equal(got, Resolvent(a, b, -c, -d).values(1j * w))
    gain = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[2.0]]))
    assert float(_ss2tf(*gain)[0]) == 2.0
