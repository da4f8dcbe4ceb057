"""Pilot models: discrete response vs the continuous transfer function, exact delay."""

from __future__ import annotations

import control
import numpy as np
import pytest

from harness.core.errors import UserError
from harness.core.simulation import Block, Simulation
from pilots.base import (
    PILOT_MODELS,
    PilotBlock,
    PilotModel,
    discretise,
    register_pilot,
)
from pilots.registry import pilot_model

DT = 1.0 / 120.0


@pytest.mark.parametrize("name", ["tustin", "crossover", "precision"])
def test_discrete_pilot_matches_continuous_frequency_response(name):
    model, gain = pilot_model(name)(), 2.0
    disc = discretise(model, gain, 0.3, DT)
    num, den = model.transfer_function()
    w = np.logspace(-1, 1, 25)
    continuous = control.tf(gain * np.asarray(num), den)(1j * w) * np.exp(-0.3j * w)
    z = np.exp(1j * w * DT)
    rational = np.array(
        [disc.C @ np.linalg.solve(zi * np.eye(len(disc.A)) - disc.A, disc.B) + disc.D for zi in z]
    )
    discrete = rational * z ** (-disc.delay)
    # The hold of a ZOH discretisation lags the input by at most half a step, so the
    # response may differ from the continuous one by at most that phase: w*dt/2.
    relative_error = np.abs(discrete - continuous) / np.abs(continuous)
    assert np.all(relative_error <= 0.5 * w * DT + 1e-3)
    assert relative_error[0] < 1e-3  # and they agree at low frequency


def test_delay_is_exactly_36_samples_at_120_hz():
    disc = discretise(pilot_model("crossover")(), 1.0, 0.3, DT)
    assert disc.delay == 36
    out = _respond(PilotBlock([disc]), np.r_[np.ones(200)])
    assert np.all(out[:37] == 0.0)  # 36 samples of delay plus the filter's own step
    assert out[37] != 0.0


def test_output_is_elevator_sense_and_clipped():
    disc = discretise(pilot_model("tustin")(), 50.0, 0.3, DT)
    out = _respond(PilotBlock([disc]), np.ones(600))  # theta_cmd above theta: e > 0
    assert out.min() == -1.0  # nose-up command, clipped at full deflection
    assert out.max() <= 0.0


def test_delay_that_is_not_a_whole_number_of_steps_is_refused():
    with pytest.raises(UserError, match="not a whole number of base steps"):
        discretise(pilot_model("tustin")(), 1.0, 0.301, DT)


def test_a_new_pilot_model_registers_without_editing_the_harness():
    @register_pilot("pure-gain-test")
    class PureGain(PilotModel):
        def transfer_function(self):
            return [1.0], [1.0]

    try:
        disc = discretise(pilot_model("pure-gain-test")(), 0.5, 0.0, DT)
        out = _respond(PilotBlock([disc]), np.full(10, 0.2))
        np.testing.assert_allclose(out, -0.1)
    finally:
        del PILOT_MODELS["pure-gain-test"]


def test_unknown_pilot_model_suggests_the_nearest():
    with pytest.raises(UserError, match="did you mean 'tustin'"):
        pilot_model("tustn")


class _Source(Block):
    outputs = ("theta_cmd_rad", "theta_rad")

    def __init__(self, values: np.ndarray) -> None:
        self.values = values
        self.n = 1 if values.ndim == 1 else values.shape[1]

    def reset(self, rngs):
        return None

    def step(self, k, state, u, y):
        y[0] = self.values[k]
        y[1] = 0.0


def _respond(block: PilotBlock, error: np.ndarray) -> np.ndarray:
    record = Simulation([_Source(error), block], DT).run(len(error))
    return record.signal("pilot_cmd")


def test_a_pilot_model_from_a_campaign_plugin_flies_without_editing_the_harness(
    tmp_path, monkeypatch, campaign_file
):
    (tmp_path / "my_pilots.py").write_text(
        "from pilots.base import PilotModel, register_pilot\n\n"
        "@register_pilot('delay-only')\n"
        "class DelayOnly(PilotModel):\n"
        "    def transfer_function(self):\n"
        "        return [1.0], [1.0]\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    path = campaign_file(
        "name: plugin\nduration_s: 10\nplugins: [my_pilots]\n"
        "pilot: {model: delay-only, gain: 3.0}\n"
    )
    from harness.campaign.campaign_file import load_campaign
    from harness.execution.runner import fly

    try:
        (spec,) = load_campaign(path).runs
        record = fly(spec).record
    finally:
        PILOT_MODELS.pop("delay-only", None)
    error = record.signal("theta_cmd_rad") - record.signal("theta_rad")
    expected = np.clip(-3.0 * np.r_[np.zeros(36), error[:-36]], -1.0, 1.0)
    np.testing.assert_allclose(record.signal("pilot_cmd"), expected, atol=1e-12)


def test_pilots_of_different_models_share_a_block_and_each_responds_as_alone():
    """A batch may hold pilots of different filter orders (tustin 1, precision 4): each
    member steps over its own order only, so it gives exactly what it gives alone."""
    models = (("precision", 3.0), ("tustin", 2.0), ("crossover", 6.0))
    pilots = [discretise(pilot_model(name)(), gain, 0.3, DT) for name, gain in models]
    error = np.sin(np.arange(400) * 0.05)
    record = Simulation([_Source(np.tile(error[:, None], 3)), PilotBlock(pilots)], DT).run(400)
    together = record.data[:, record.signals.index("pilot_cmd"), :]
    for j, pilot in enumerate(pilots):
        np.testing.assert_array_equal(together[:, j], _respond(PilotBlock([pilot]), error))
    assert len({p.A.shape[0] for p in pilots}) == 2  # the orders do differ
