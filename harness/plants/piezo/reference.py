"""Reference trajectory source: desired displacement and its analytic rate."""

from __future__ import annotations

import numpy as np

from harness.core.jit import njit
from harness.core.simulation import Block, Inputs
from harness.plants.piezo.config import ReferenceConfig

KINDS = {"sine": 0, "profile": 1, "sweep": 2}
_FIELDS = (
    "center_m", "amp_m", "freq_hz", "amp2_m", "freq2_hz", "mod_hz", "freq_end_hz",
    "sweep_s", "ramp_s", "start_m",
)  # fmt: skip


@njit(cache=True)
def _wave(kind, t, c, a, f, a2, f2, fm, f1, tsw):
    """Waveform value (m) and rate (m/s) at waveform time ``t`` (s)."""
    two_pi = 2.0 * np.pi
    if kind == 0:
        ph = two_pi * f * t
        return c - a * np.cos(ph), a * two_pi * f * np.sin(ph)
    if kind == 1:
        pm = two_pi * fm * t
        a1 = 0.5 * a * (1.0 - np.cos(pm))
        a1d = 0.5 * a * two_pi * fm * np.sin(pm)
        b2 = 0.5 * a2 * (1.0 + np.cos(pm))
        b2d = -0.5 * a2 * two_pi * fm * np.sin(pm)
        s1, s2 = np.sin(two_pi * f * t), np.sin(two_pi * f2 * t)
        c1, c2 = np.cos(two_pi * f * t), np.cos(two_pi * f2 * t)
        y = c + a1 * s1 + b2 * s2
        yd = a1d * s1 + a1 * two_pi * f * c1 + b2d * s2 + b2 * two_pi * f2 * c2
        return y, yd
    tt = min(t, tsw)
    fi = f + (f1 - f) * tt / tsw  # instantaneous frequency (Hz)
    ph = two_pi * (f * tt + 0.5 * (f1 - f) * tt * tt / tsw)
    return c - a * np.cos(ph), a * two_pi * fi * np.sin(ph) if t < tsw else 0.0


@njit(cache=True)
def reference_step(t, kind, p, y_out, yd_out):
    """All members at time ``t``; ``p`` is (n, 10) in the order of ``_FIELDS``."""
    for j in range(kind.shape[0]):
        c, a, f, a2, f2, fm, f1, tsw, ramp, start = p[j]
        if t < ramp:
            w0, _ = _wave(kind[j], 0.0, c, a, f, a2, f2, fm, f1, tsw)
            s = t / ramp
            y_out[j] = start + (w0 - start) * (3.0 * s * s - 2.0 * s * s * s)
            yd_out[j] = (w0 - start) * 6.0 * s * (1.0 - s) / ramp
        else:
            y_out[j], yd_out[j] = _wave(kind[j], t - ramp, c, a, f, a2, f2, fm, f1, tsw)


class Reference(Block):
    """Source of ``y_ref_m`` and ``y_ref_dot_m_s``, one :class:`ReferenceConfig` per member."""

    inputs = ()
    outputs = ("y_ref_m", "y_ref_dot_m_s")
    dt_s: float  # the step the block was built for (s)

    def __init__(self, configs: list[ReferenceConfig], dt_s: float) -> None:
        self.n = len(configs)
        self.dt_s = float(dt_s)
        self.kind = np.array([KINDS[c.kind] for c in configs], dtype=np.int64)
        self.params = np.array([[getattr(c, f) for f in _FIELDS] for c in configs], float)

    def reset(self, rngs: list[np.random.Generator]) -> None:
        return None

    def step(self, k: int, state: None, u: Inputs, y: np.ndarray) -> None:
        reference_step(k * self.dt_s, self.kind, self.params, y[0], y[1])

    def signal(self, n_ticks: int, member: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """The whole reference of one member: ``(y_ref_m, y_ref_dot_m_s)``, each (n_ticks,)."""
        y = np.empty((2, self.n))
        out = np.empty((2, n_ticks))
        for k in range(n_ticks):
            self.step(k, None, (), y)
            out[:, k] = y[:, member]
        return out[0], out[1]
