"""Issue 20 and 22.12: the criteria applied as the handbooks define them, checked against
closed forms and independent constructions (never against the code's own output).

* bandwidth rule by response type, crossings searched in the band above the phugoid;
* Levels by class and flight-phase category (Category B: no bandwidth boundary), CAP's;
* Duda's published OLOP boundary, NaN with a reason off the chart;
* numerics: no coefficient dropped, grid from the system, long delays, tiny gains;
* the growth rate fitted over the growing, unsaturated window.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest
from scipy.optimize import brentq

from harness.campaign.spec import RunSpec
from harness.plants.aircraft import pilot_vehicle_loop
from harness.plants.linear.model import build_model
from harness.scoring.criteria import bandwidth, olop, phase_rate
from harness.scoring.criteria.pilot_vehicle import attitude_columns, loop_columns
from harness.scoring.oscillation import envelope_growth

SIX_DB = 10 ** (6.0 / 20.0)


# ------------------------------------------------------------------ 1. response type rule


def _resonant(w: np.ndarray | float, wn: float = 2.0, zeta: float = 0.05, tau: float = 0.05):
    """Analytic response of wn² e^{-τs} / (s (s² + 2ζ wn s + wn²)) at s = jω."""
    s = 1j * np.asarray(w, dtype=float)
    return wn**2 * np.exp(-s * tau) / (s * (s**2 + 2 * zeta * wn * s + wn**2))


def _phase_deg(w: float, wn: float = 2.0, zeta: float = 0.05, tau: float = 0.05) -> float:
    """Continuous phase: -90° - the pair's lag (0 to 180°) - the delay's."""
    pair = math.degrees(math.atan2(2 * zeta * wn * w, wn**2 - w**2))
    return -90.0 - pair - math.degrees(w * tau)


def test_bandwidth_rule_follows_the_response_type():
    """A resonance near ω180 makes the gain bandwidth the smaller: a rate response takes
    it (gain-margin limited), an attitude response takes the phase bandwidth. Both from
    brentq on the analytic phase and gain."""
    sys = ([4.0], [1.0, 0.2, 4.0, 0.0])
    w180 = brentq(lambda w: _phase_deg(w) + 180.0, 1.0, 3.0)
    w135 = brentq(lambda w: _phase_deg(w) + 135.0, 0.5, w180)
    g180 = abs(_resonant(w180))
    w_gain = brentq(lambda w: abs(_resonant(w)) - SIX_DB * g180, 0.01, 0.5)
    assert w_gain < w135  # the case the rule is about
    rate = bandwidth(sys, delay_s=0.05, response_type="rate")
    att = bandwidth(sys, delay_s=0.05, response_type="attitude")
    for r in (rate, att):
        assert r.omega_180_rad_s == pytest.approx(w180, rel=1e-9)
        assert r.bandwidth_phase_rad_s == pytest.approx(w135, rel=1e-9)
        assert r.bandwidth_gain_rad_s == pytest.approx(w_gain, rel=1e-9)
    assert rate.bandwidth_rad_s == pytest.approx(w_gain, rel=1e-9)
    assert rate.gain_margin_limited == 1.0
    assert att.bandwidth_rad_s == pytest.approx(w135, rel=1e-9)
    assert att.gain_margin_limited == 0.0


def test_lqr_attitude_servo_is_an_attitude_response():
    """The stage-1 LQR tracks θ: an attitude-command response, so ω_BW is its phase
    bandwidth; tracking q makes it a rate response."""
    assert RunSpec().controller.response_type == "attitude"
    assert RunSpec(controller={"kind": "lqr", "track": "q"}).controller.response_type == "rate"
    cols = attitude_columns(pilot_vehicle_loop(RunSpec()).vehicle)
    assert cols["response_type"] == "attitude"
    assert cols["bandwidth_rad_s"] == cols["bandwidth_phase_rad_s"]
    assert cols["bandwidth_gain_rad_s"] < cols["bandwidth_phase_rad_s"]  # rate rule differs


# ------------------------------------------------------------------ 2. band of crossings


def _bare_747_elevator_response(w: np.ndarray) -> np.ndarray:
    """-θ/δe (positive sense) of the bare Etkin 747 with the 0.1 s actuator and a 0.3 s
    delay, evaluated directly from its state space (batched solves, no polynomials)."""
    m = build_model()
    s = 1j * np.asarray(w)
    b = np.broadcast_to(m.B.reshape(4, 1), (s.size, 4, 1))
    x = np.linalg.solve(s[:, None, None] * np.eye(4) - m.A, b)
    return -x[:, 3, 0] / (0.1 * s + 1.0) * np.exp(-0.3 * s)


def test_bare_airframe_bandwidth_is_in_the_short_period_region():
    """The phugoid's -180° lies below the band; the band's ω180 and phase bandwidth are
    the short period's: crossings of the directly evaluated phase, unwrapped on a dense
    grid from 1e-4 rad/s (anchored on the DC branch, 0° or -180°)."""
    m = build_model()
    w_sp = float(np.max(np.abs(np.linalg.eigvals(m.A))))
    w = np.geomspace(1e-4, 20.0, 400001)
    h = _bare_747_elevator_response(w)
    phase = np.rad2deg(np.unwrap(np.angle(h)))
    ref = -180.0 if abs(phase[0]) > 90.0 else 0.0
    phase += 360.0 * np.round((ref - phase[0]) / 360.0)
    band = w >= 0.25 * w_sp
    i180 = int(np.flatnonzero(band[:-1] & (np.diff(np.sign(phase + 180.0)) != 0))[0])
    i135 = int(np.flatnonzero(band[:-1] & (np.diff(np.sign(phase + 135.0)) != 0))[0])
    ss = control.ss(m.A, m.B.reshape(4, 1), [[0, 0, 0, -1.0]], 0.0)
    g = control.tf(ss) * control.tf([1.0], [0.1, 1.0])
    r = bandwidth(g, delay_s=0.3, band_lo_rad_s=0.25 * w_sp)
    assert r.omega_180_rad_s == pytest.approx(w[i180], rel=1e-4)
    assert r.bandwidth_phase_rad_s == pytest.approx(w[i135], rel=1e-4)
    assert r.bandwidth_rad_s > 0.9  # about 1.0 rad/s (issue 20: 0.014 rad/s before)
    # without the band the phugoid's gain crossing is taken: the defect the band removes
    assert bandwidth(g, delay_s=0.3).bandwidth_rad_s < 0.1


@pytest.mark.parametrize(
    "derivatives",
    [{"Cmde": -1.444 / 3}, {"Cmde": -1.444 * 3}, {"Cma": -1.023 / 3}, {"Cma": -1.023 * 2.33},
     {"Cmq": -23.92 / 3}, {"Cmq": -23.92 * 2.33}, {"Czde": 0.36}, {"Cza": -4.92 / 3},
     {"Cza": 4.92 / 3}, {"Cma": 1.023}, {"Cmq": 23.92}],
)  # fmt: skip
def test_sweep_extremes_have_no_phugoid_bandwidth(derivatives):
    """The stage-1 sweep's extreme aircraft (``stage1_duration``: -1x to 3x): no ω_BW
    below 0.1 rad/s unless the short period itself is that slow; where the band has no
    crossing (the reversed lift slope Cza = +1.64, which gave ω_BW 0.008 rad/s and
    τ_p 14.9 s from the phugoid before) NaN with the reason. The band edge is a quarter
    of ω_sp, the two largest-magnitude airframe eigenvalues."""
    cols = attitude_columns(
        pilot_vehicle_loop(RunSpec(aircraft={"derivatives": derivatives})).vehicle
    )
    lam = np.linalg.eigvals(build_model(**derivatives).A)
    pair = lam[np.argsort(-np.abs(lam))[:2]]
    w_sp = math.sqrt(abs(float(np.real(pair[0] * pair[1]))))  # Cma > 0: two real roots
    assert cols["bandwidth_band_lo_rad_s"] == pytest.approx(0.25 * w_sp, rel=1e-9)
    if math.isnan(cols["bandwidth_rad_s"]):
        assert "no -135 deg crossing" in cols["bandwidth_reason"]
    else:
        assert cols["bandwidth_rad_s"] >= min(0.1, 0.25 * w_sp)
    assert not cols["phase_delay_s"] > 2.0  # 14.9 s came from a phugoid ω180


def test_no_crossing_in_the_band_is_said():
    """1/(s(s+1)) never reaches -180°: NaN ω180 and phase delay, and the reason says so."""
    r = bandwidth(([1.0], [1.0, 1.0, 0.0]))
    assert math.isnan(r.omega_180_rad_s) and math.isnan(r.phase_delay_s)
    assert "no -180 deg crossing" in r.reason
    assert r.bandwidth_rad_s == pytest.approx(1.0, rel=1e-9)  # -135° at ω = 1 exactly


# ------------------------------------------------------------------ 3. class and category


def test_747_cruise_levels_use_class_iii_category_b():
    """Class III, Category B: no bandwidth boundary (NaN, reason), CAP and ζ_sp inside
    MIL-F-8785C's Category B Level-1 limits (0.085 ≤ CAP ≤ 3.6, 0.30 ≤ ζ ≤ 2.0)."""
    cols = loop_columns(pilot_vehicle_loop(RunSpec()))
    assert (cols["hq_class"], cols["hq_category"]) == ("III", "B")
    assert math.isnan(cols["level_bandwidth"])
    assert "no bandwidth boundary defined for Category B" in cols["bandwidth_reason"]
    m = build_model()
    lam = np.linalg.eigvals(m.A)
    pair = lam[np.argsort(-np.abs(lam))[:2]]
    w_sp = float(abs(pair[0]))
    zeta = float(-pair[0].real / w_sp)
    n_alpha = -235.9 * m.A[1, 1] / 9.80665  # g/rad, Z_w of the [u, w, q, θ] model
    cap = w_sp**2 / n_alpha
    assert cols["cap_per_g_s2"] == pytest.approx(cap, rel=1e-9)
    assert 0.085 <= cap <= 3.6 and 0.30 <= zeta <= 2.0
    assert cols["level_cap"] == 1.0
    assert cap < 0.16  # Category A's Level-2 floor: a fighter Level would be 3


def test_bandwidth_level_by_class_and_category():
    """e^{-τs}/s with τ = 0.05: ω_BW = π/(4τ) = 15.7 rad/s, τ_p = τ/2 = 0.025 s: Level 1
    where a boundary exists (A any class, C Class IV), NaN otherwise."""
    sys, tau = ([1.0], [1.0, 0.0]), 0.05
    assert bandwidth(sys, tau, category="A", aircraft_class="III").level == 1.0
    assert bandwidth(sys, tau, category="C", aircraft_class="IV").level == 1.0
    for cat, cls in (("B", "IV"), ("B", "III"), ("C", "III")):
        r = bandwidth(sys, tau, category=cat, aircraft_class=cls)
        assert math.isnan(r.level) and "no bandwidth boundary" in r.reason
        assert r.bandwidth_rad_s == pytest.approx(math.pi / (4 * tau), rel=1e-9)


# ------------------------------------------------------------------ 4. OLOP boundary


def _olop_onset(k: float, tau: float, r: float, a: float = 1.0) -> tuple[float, float, float]:
    """x = K(δ - θ), θ = e^{-τs} v / s: onset where ω |K/(1 + L)| A = R, L = K e^{-τs}/s;
    returns (ω_onset, OLOP phase deg, OLOP gain dB)."""

    def ratio(w):
        return w * abs(k / (1 + k * np.exp(-1j * w * tau) / (1j * w))) * a / r - 1.0

    w = brentq(ratio, 1e-3, 1e3)
    return w, -90.0 - math.degrees(w * tau), 20 * math.log10(k / w)


def test_olop_uses_dudas_published_boundary():
    """K = 3, τ = 0.3 s, R = 2: OLOP at -113.3°; the published line there is the
    interpolation of (-120°, 2.5 dB) and (-100°, 5.5 dB)."""
    _, ph, gain = _olop_onset(3.0, 0.3, 2.0)
    res = olop(([3.0], [1.0, 0.0]), 2.0, 1.0, feedforward=([3.0], [1.0]), open_loop_delay_s=0.3)
    assert res.olop_phase_deg == pytest.approx(ph, rel=1e-9)
    b = 2.5 + (ph + 120.0) / 20.0 * (5.5 - 2.5)
    assert res.boundary_gain_db == pytest.approx(b, rel=1e-12)
    assert res.olop_predicts_pio == float(gain > b) and res.reason == ""


def test_olop_off_the_chart_is_not_judged():
    """A long delay puts the OLOP left of -180°: NaN with the reason, never "no PIO"."""
    _, ph, _ = _olop_onset(3.0, 1.5, 2.0)
    assert ph < -180.0
    res = olop(([3.0], [1.0, 0.0]), 2.0, 1.0, feedforward=([3.0], [1.0]), open_loop_delay_s=1.5)
    assert res.olop_phase_deg == pytest.approx(ph, rel=1e-9)
    assert math.isnan(res.olop_predicts_pio)
    assert "outside the chart" in res.reason


# ------------------------------------------------------------------ 22.12 numerics


def test_small_leading_coefficients_are_kept():
    """1e10/(s+100)^5: phase -5 atan(ω/100), so ω180 = 100 tan 36°; the -135° crossing at
    100 tan 27°; gain ∝ cos^5 of the pole angle, so the 6 dB point has
    cos φ = cos 36° · (10^0.3)^(1/5)."""
    r = bandwidth(([1e10], np.poly([-100.0] * 5)))
    assert r.omega_180_rad_s == pytest.approx(100 * math.tan(math.radians(36)), rel=1e-9)
    assert r.bandwidth_phase_rad_s == pytest.approx(100 * math.tan(math.radians(27)), rel=1e-9)
    phi = math.acos(math.cos(math.radians(36)) * SIX_DB ** (1 / 5))
    assert r.bandwidth_gain_rad_s == pytest.approx(100 * math.tan(phi), rel=1e-9)


def test_high_order_lag():
    """1/(s+1)^40: -135° where 40 atan ω = 135°; as a 40-state chain too."""
    exact = math.tan(math.radians(135 / 40))
    assert bandwidth(([1.0], np.poly([-1.0] * 40))).bandwidth_phase_rad_s == pytest.approx(
        exact, rel=1e-9
    )
    a = -np.eye(40) + np.eye(40, k=-1)
    b = np.zeros((40, 1))
    b[0, 0] = 1.0
    c = np.zeros((1, 40))
    c[0, -1] = 1.0
    chain = bandwidth(control.ss(a, b, c, 0.0))
    assert chain.bandwidth_phase_rad_s == pytest.approx(exact, rel=1e-9)
    assert chain.omega_180_rad_s == pytest.approx(math.tan(math.radians(4.5)), rel=1e-9)


@pytest.mark.parametrize("tau", [1e-4, 0.3, 1e5])
def test_long_and_short_delays(tau):
    """e^{-τs}/s: ω180 = π/(2τ), phase bandwidth π/(4τ), τ_p = τ/2, phase rate 360τ deg/Hz,
    whatever the scale of τ (the grid comes from the delay)."""
    sys = ([1.0], [1.0, 0.0])
    r = bandwidth(sys, delay_s=tau)
    assert r.omega_180_rad_s == pytest.approx(math.pi / (2 * tau), rel=1e-9)
    assert r.bandwidth_phase_rad_s == pytest.approx(math.pi / (4 * tau), rel=1e-9)
    assert r.phase_delay_s == pytest.approx(tau / 2, rel=1e-9)
    assert phase_rate(sys, delay_s=tau).phase_rate_deg_hz == pytest.approx(360 * tau, rel=1e-9)


def test_tiny_gain_is_not_a_crossing():
    """1e-320/(s+1): phase never below -90°, so no -180° crossing; gain exact in dB."""
    r = bandwidth(([1e-320], [1.0, 1.0]))
    assert math.isnan(r.omega_180_rad_s) and "no -180 deg crossing" in r.reason
    from harness.scoring.criteria._response import Response
    from harness.scoring.criteria._system import as_rational

    resp = Response(as_rational(([1e-320], [1.0, 1.0])))
    # 1e-320 is subnormal: divide in logs, as a subnormal quotient loses digits
    exact_db = 20 * (math.log10(1e-320) - 0.5 * math.log10(2.0))
    assert resp.gain_db(1.0) == pytest.approx(exact_db, rel=1e-12)


def test_cli_flags_and_keys(cli):
    """`harness criteria --num --den` with the new flags: e^{-0.3s}/s closed forms, and
    Category B has no Level (null)."""
    code, out, _ = cli(
        "criteria", "--num", "1", "--den", "1", "0", "--delay-s", "0.3", "--json",
        "--response-type", "attitude", "--category", "B", "--class", "III",
    )  # fmt: skip
    assert code == 0
    found = json.loads(out)
    assert found["bandwidth_rad_s"] == pytest.approx(math.pi / 1.2, rel=1e-9)
    assert found["bandwidth_phase_rad_s"] == pytest.approx(math.pi / 1.2, rel=1e-9)
    assert found["bandwidth_gain_rad_s"] == pytest.approx(math.pi / 0.6 / SIX_DB, rel=1e-9)
    assert found["omega_180_rad_s"] == pytest.approx(math.pi / 0.6, rel=1e-9)
    assert found["phase_delay_s"] == pytest.approx(0.15, rel=1e-9)
    assert found["phase_rate_deg_hz"] == pytest.approx(108.0, rel=1e-9)
    assert found["level_bandwidth"] is None and found["class"] == "III"


# ------------------------------------------------------------------ 7. growth window


def _grow_then_saturate(duration_s: float, sigma: float = 0.1, dt: float = 0.01):
    """q = A(t) sin 2t with A growing as e^{σt} from 0.5 deg/s until 20 deg/s, then held."""
    t = np.arange(0.0, duration_s, dt)
    amp = np.minimum(math.radians(0.5) * np.exp(sigma * t), math.radians(20.0))
    t_sat = math.log(40.0) / sigma
    return amp * np.sin(2.0 * t), t_sat


@pytest.mark.parametrize("duration_s", [60.0, 120.0, 240.0])
def test_growth_rate_is_fitted_before_saturation(duration_s):
    """The growth rate of a grow-then-saturate oscillation is σ at every run length, and
    the window ends before the saturation (t = ln 40 / σ = 36.9 s)."""
    q, t_sat = _grow_then_saturate(duration_s)
    s = envelope_growth(q, 0.01)
    assert s.q_growth_rate_1_s == pytest.approx(0.1, rel=0.03)
    assert s.growth_window_end_s < t_sat
    assert s.growth_window_start_s < 10.0


def test_campaign_criteria_section_overrides_the_rule_and_category():
    """``criteria: {response_type: rate, category: A}`` gives the rate rule (the lesser,
    here the gain bandwidth) and Category A Levels (CAP 0.122 < 0.16: Level 3); without
    the section a run serialises (and so is identified) as before the section existed."""
    plain = RunSpec()
    assert "criteria" not in plain.model_dump_json()  # so its run id is unchanged
    spec = RunSpec(criteria={"response_type": "rate", "category": "A"})
    assert spec.run_id() != plain.run_id()
    cols = attitude_columns(pilot_vehicle_loop(spec).vehicle)
    assert cols["response_type"] == "rate" and cols["hq_category"] == "A"
    assert cols["bandwidth_rad_s"] == min(
        cols["bandwidth_gain_rad_s"], cols["bandwidth_phase_rad_s"]
    )
    assert cols["level_cap"] == 3.0 and cols["level_bandwidth"] == 3.0


def test_neal_smith_target_bandwidth_by_category():
    """Category B's target is 1.5 rad/s (A: 3.5): the pilot found for 1/s puts the closed
    loop's phase at -90° there, recomputed from his gain, lead/lag and 0.3 s delay."""
    from harness.scoring.criteria import neal_smith

    r = neal_smith(([1.0], [1.0, 0.0]), category="B")
    assert r.bandwidth_rad_s == 1.5 and r.feasible == 1.0
    s = 1.5j
    loop = r.pilot_gain * (r.pilot_lead_s * s + 1) / (r.pilot_lag_s * s + 1) * np.exp(-0.3 * s) / s
    assert math.degrees(np.angle(loop / (1 + loop))) == pytest.approx(-90.0, abs=1e-6)
    assert neal_smith(([1.0], [1.0, 0.0])).bandwidth_rad_s == 3.5


# ------------------------------------------------------------------ 5. stage-2 criteria


def test_stage2_criteria_come_from_jsbsims_linear_model():
    """A JSBSim run's loop uses JSBSim's own linearisation at its trim (not Etkin's model),
    and its k_crit predicts the onset gains flown on JSBSim by ROVER (`harness onset
    campaigns/stage2_onset.yaml` at Etkin's weight, docs/stage2.md: 1.7722 / 9.0963 /
    4.9497): neutral stability lies below a 60 s ROVER onset (1.3-4.0 % below it here,
    10-11 % in stage 1), within 5 %, where the Etkin reference model is 15-17 % low."""
    from harness.plants.jsbsim.linearise import linearize
    from harness.plants.registry import plant_kind

    build = plant_kind("jsbsim").linear_loop
    flown = {"tustin": 1.7722, "crossover": 9.0963, "precision": 4.9497}
    for pilot, onset in flown.items():
        spec = RunSpec(plant={"kind": "jsbsim"}, controller={"kind": "lqr"}, pilot={"model": pilot})
        loop = build(spec)
        assert np.array_equal(loop.vehicle.airframe_a, linearize(spec.plant)[0])
        cols = loop_columns(loop)
        assert cols["criteria_model"] == "plant_linear"
        assert 0.95 * onset < cols["k_crit"] < onset
        reference = loop_columns(pilot_vehicle_loop(spec))
        assert reference["criteria_model"] == "reference"
        assert reference["k_crit"] < 0.87 * onset


# ------------------------------------------------------------------ 6. Etkin's weight


def test_etkin_weight_through_a_run_time_variant(cli, tmp_path, monkeypatch):
    """`weight_n: etkin` trims JSBSim's B747 at Etkin's 2.83176e6 N (636,600 lb) through a
    variant generated from the installed B747.xml into a cache named by that file's
    SHA-256, with one payload point mass at the CG: α ≈ 6.1°, elevator ≈ -9.8° (issue
    20's measurement), inside the FCS range; the repository holds no copy of the file."""
    import hashlib
    import subprocess
    import xml.etree.ElementTree as ET

    from harness.plants.jsbsim.fcs import aircraft_xml
    from harness.plants.jsbsim.variant import payload_variant

    monkeypatch.setenv("HARNESS_JSBSIM_CACHE", str(tmp_path))
    code, out, _ = cli("modes", "jsbsim:B747", "--weight-n", "etkin", "--json")
    assert code == 0
    assert json.loads(out)["jsbsim"]["weight_n"] == pytest.approx(2.83176e6, rel=0.005)
    digest = hashlib.sha256(aircraft_xml("B747").read_bytes()).hexdigest()[:16]
    root = payload_variant("B747")
    assert root == tmp_path / f"B747-payload-{digest}"
    masses = ET.parse(root / "B747" / "B747.xml").getroot().findall("mass_balance/pointmass")
    assert len(masses) == 1
    from harness.plants.jsbsim.config import JSBSimConfig
    from harness.plants.jsbsim.plant import trimmed_fdm

    _, point = trimmed_fdm(JSBSimConfig(weight_n="etkin"))
    assert math.degrees(point.alpha_rad) == pytest.approx(6.1, abs=0.05)
    assert math.degrees(point.elevator_trim_rad) == pytest.approx(-9.8, abs=0.05)
    tracked = subprocess.run(["git", "ls-files"], capture_output=True, text=True).stdout
    assert not any(line.endswith("B747.xml") for line in tracked.splitlines())
