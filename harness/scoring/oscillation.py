"""Run-length-independent oscillation measures: PIO timing and the pitch-rate envelope.

ROVER's PIO level is the percentage of a run that is flagged, so it depends on how long
the run is. The functions here give measures that do not:

- ``flag_times``: when the PIO signal first came on and for how long it was on (s);
- ``envelope_growth``: the growth rate of the pitch-rate oscillation's envelope (1/s),
  its frequency, and its limit-cycle amplitude and frequency when it has settled.

Pure: numpy, scipy and the numba kernels of ``oscillation_kernel`` (every member of a
batch at once), no printing. Time of sample ``k`` is ``t = k * dt_s`` as in
``harness.core``. See ``docs/oscillation.md`` for the definitions.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = [
    "OscillationSummary",
    "envelope_growth",
    "envelope_growth_batch",
    "flag_times",
    "summaries_as_arrays",
]


def flag_times(
    pio_flag: np.ndarray, dt_s: float, n_valid: np.ndarray | int | None = None
) -> dict[str, float | np.ndarray]:
    """Time to the first flagged sample and total flagged time.

    Parameters
    ----------
    pio_flag : ndarray of bool, shape (n_ticks,) or (n_ticks, n_members)
        The PIO signal per sample (e.g. ``flags[:, PIO, :]`` of ``RoverStream.update``).
    dt_s : float
        Sample step (s); sample ``k`` is at ``t = k * dt_s``.
    n_valid : int or ndarray of int, optional
        Samples that count (per member for 2-D input); later samples are ignored.

    Returns
    -------
    dict
        ``time_to_pio_s``: time of the first True sample (s), NaN if none;
        ``pio_time_s``: number of True samples times ``dt_s`` (s). Floats for a 1-D
        input, ``(n_members,)`` arrays for a 2-D one.

    Notes
    -----
    ``pio_time_s`` counts every flagged sample for ``dt_s``. ``harness.rover.summarize``
    gives the last sample of a run no weight, so the two differ by ``dt_s`` when the last
    sample is flagged.
    """
    if not dt_s > 0.0:
        raise ValueError(f"dt_s must be > 0, got {dt_s}")
    f = np.asarray(pio_flag, dtype=bool)
    one = f.ndim == 1
    if one:
        f = f[:, None]
    if f.ndim != 2:
        raise ValueError(f"pio_flag must be 1-D or 2-D, got shape {f.shape}")
    from harness.scoring.rover_kernel import on_runs

    m, n = f.shape
    nv = np.full(n, m) if n_valid is None else np.asarray(n_valid, dtype=np.int64)
    nv = np.ascontiguousarray(np.broadcast_to(nv, (n,)))
    first_k, count = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    on_runs(f, nv, first_k, count, np.empty((0, 3), dtype=np.int64))
    first = np.where(first_k >= 0, first_k * dt_s, np.nan)
    total = count * dt_s
    if one:
        return {"time_to_pio_s": float(first[0]), "pio_time_s": float(total[0])}
    return {"time_to_pio_s": first, "pio_time_s": total}


@dataclass(frozen=True)
class OscillationSummary:
    """Envelope measures of one run's pitch-rate oscillation (NaN: not measurable).

    Attributes
    ----------
    q_growth_rate_1_s : float
        Envelope growth rate sigma (1/s): the oscillation goes as ``exp(sigma t)``;
        > 0 growing, < 0 decaying.
    q_osc_freq_rad_s : float
        Dominant oscillation frequency over the fit window (rad/s).
    limit_cycle_q_amp_deg_s : float
        Peak-to-peak pitch rate of the settled oscillation at the end of the run
        (deg/s, as ROVER's ``q_amp_deg_s`` threshold); NaN unless settled.
    limit_cycle_freq_rad_s : float
        Frequency of that settled oscillation (rad/s); NaN unless settled.
    last_q_amp_deg_s : float
        Peak-to-peak of the last half-cycle above the amplitude floor (deg/s).
    n_half_cycles : int
        Half-cycles used in the growth fit.
    settled : bool
        Whether the limit-cycle rule held (see ``envelope_growth``).
    valid_s : float
        Length of the finite prefix of the signal that was analysed (s).
    growth_window_start_s, growth_window_end_s : float
        Mid times of the first and last half-cycles of the growth fit (s); NaN without a
        fit. A growing oscillation that saturates is fitted up to its saturation only.
    """

    q_growth_rate_1_s: float
    q_osc_freq_rad_s: float
    limit_cycle_q_amp_deg_s: float
    limit_cycle_freq_rad_s: float
    last_q_amp_deg_s: float
    n_half_cycles: int
    settled: bool
    valid_s: float
    growth_window_start_s: float = math.nan
    growth_window_end_s: float = math.nan

    def as_dict(self) -> dict[str, float | int | bool]:
        """JSON-ready dict of the fields."""
        return asdict(self)


def _empty(valid_s: float) -> OscillationSummary:
    """The summary of a signal with no measurable oscillation."""
    nan = math.nan
    return OscillationSummary(nan, nan, nan, nan, nan, 0, False, valid_s)


def savgol_weights(width: int) -> np.ndarray:
    """``scipy.signal.savgol_coeffs(width, 2)`` for an odd ``width``: the same least
    squares by ``scipy.linalg.lstsq`` with the same cutoff, so the same bits (tested),
    without importing ``scipy.signal`` (0.75 s, paid by every worker at its first run)."""
    from scipy.linalg import lstsq

    half = width // 2
    x = np.arange(-half, width - half, dtype=np.float64)[::-1]
    powers = x ** np.arange(3, dtype=np.float64).reshape(-1, 1)
    unit = np.zeros(3)
    unit[0] = 1.0
    return lstsq(powers, unit, cond=np.finfo(np.float64).eps * max(powers.shape))[0]


@functools.lru_cache(maxsize=16)
def _smoother(width: int) -> tuple[np.ndarray, int]:
    """Quadratic Savitzky-Golay smoothing over ``width`` samples (odd) as correlation
    weights (reversed, as ``scipy.ndimage.convolve1d`` applies them), and their symmetry
    as ``scipy.ndimage.correlate1d`` tells it (1 symmetric, -1 antisymmetric, 0 neither,
    within ``DBL_EPSILON``): the arithmetic it would use."""
    w = np.ascontiguousarray(savgol_weights(width)[::-1], dtype=np.float64)
    h, eps = width // 2, np.finfo(float).eps
    if np.all(np.abs(w[h + 1 :] - w[h - 1 :: -1]) <= eps):
        return w, 1
    return w, -1 if np.all(np.abs(w[h + 1 :] + w[h - 1 :: -1]) <= eps) else 0


def envelope_growth(
    q_rad_s: np.ndarray,
    dt_s: float,
    *,
    min_amplitude_deg_s: float = 1.0,
    deadband_deg_s: float = 0.5,
    skip_s: float = 2.0,
    breaks_s: Sequence[float] | np.ndarray | None = None,
    smooth_s: float = 0.2,
    noise_factor: float = 4.0,
    min_half_cycles: int = 3,
    settle_cycles: int = 3,
    settle_s: float = 5.0,
    settle_tol: float = 0.10,
) -> OscillationSummary:
    """Growth rate, frequency and limit cycle of a pitch-rate oscillation.

    Parameters
    ----------
    q_rad_s : ndarray, shape (n_ticks,)
        Pitch rate (rad/s). Analysis stops at the first non-finite sample (a diverged
        run is scored on its finite prefix).
    dt_s : float
        Sample step (s); sample ``k`` is at ``t = k * dt_s``.
    min_amplitude_deg_s : float
        Amplitude floor: half-cycles with a smaller peak-to-peak (deg/s) are not used.
        Raised to ``2.5 * noise_factor`` times the estimated noise level if that is larger.
    deadband_deg_s : float
        Minimum prominence of a peak (deg/s), as ROVER's ``q_deadband_deg_s``. Raised to
        ``noise_factor`` times the estimated noise level if that is larger.
    skip_s : float
        Peaks in the first ``skip_s`` seconds of the run and of each segment (after each
        time in ``breaks_s``) are left out of the growth fit: the transient of a step.
    breaks_s : sequence of float, optional
        Times (s) at which the task re-excites the loop (e.g. the task's hold times). The
        fit then has one intercept per segment and a common slope, so a decaying
        response re-excited by every step is still fitted as decaying. The last
        half-cycle before each break is left out (the new excitation cuts it short).
    smooth_s : float
        Width (s) of the quadratic Savitzky-Golay smoother applied before peak picking
        (0: none). 0.2 s lowers a 10 rad/s peak by about 0.4 %.
    noise_factor : float
        Multiplier of the noise level for the dead band (see above).
    min_half_cycles : int
        Fewer usable half-cycles than this: growth rate NaN.
    settle_cycles : int
        Cycles at the end of the run examined by the limit-cycle rule.
    settle_s : float
        The limit-cycle rule examines at least the last ``settle_s`` seconds (s).
    settle_tol : float
        Limit-cycle rule tolerance on the relative spread of the amplitudes.

    Returns
    -------
    OscillationSummary

    Notes
    -----
    Half-cycle amplitude: the peak-to-peak ``|x_{i+1} - x_i|`` of consecutive opposite
    peaks, at the mid time of the two. For ``A exp(sigma t) sin(w t)`` its logarithm is
    exactly linear in time with slope ``sigma``, which is fitted by least squares
    (``ln a = c_segment + sigma t``). The frequency is ``pi`` over the median half-period
    of the fitted half-cycles.

    Growth window: an oscillation that grows and then saturates (a limit cycle) would
    have its growth rate diluted by the saturated part, more the longer the run. The fit
    therefore ends before the first usable half-cycle whose amplitude reaches
    ``oscillation_kernel.SATURATION_FRACTION`` (0.9) of the largest, when at least
    ``min_half_cycles`` half-cycles come before it; otherwise (a decaying or immediately saturated
    oscillation) all usable half-cycles are fitted. The window's first and last mid
    times are reported.

    Limit cycle (``settled``): take the last half-cycles of the run, as many as cover
    ``settle_cycles`` cycles or ``settle_s`` seconds, whichever are more. All must be
    above the amplitude floor, the last peak must lie within one period of the end of
    the finite signal, and their peak-to-peak amplitudes must vary by at most
    ``settle_tol`` of their mean (``(max - min) / mean <= settle_tol``). Then the limit
    cycle amplitude is their mean peak-to-peak and its frequency ``pi`` over their mean
    half-period.
    """
    opts = _Options(
        min_amplitude_deg_s, deadband_deg_s, skip_s,
        tuple(sorted(float(b) for b in (breaks_s if breaks_s is not None else ()))),
        smooth_s, noise_factor, min_half_cycles, settle_cycles, settle_s, settle_tol,
    )  # fmt: skip
    if not dt_s > 0.0:
        raise ValueError(f"dt_s must be > 0, got {dt_s}")
    x = np.asarray(q_rad_s, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"q_rad_s must be 1-D, got shape {x.shape}")
    bad = ~np.isfinite(x)
    n = int(np.argmax(bad)) if bad.any() else x.size
    if n < 5:
        return _empty(n * dt_s)
    return _summaries(x[:n, None], np.array([n]), dt_s, opts, [opts.breaks_s])[0]


@dataclass(frozen=True)
class _Options:
    min_amplitude_deg_s: float
    deadband_deg_s: float
    skip_s: float
    breaks_s: tuple[float, ...]
    smooth_s: float
    noise_factor: float
    min_half_cycles: int
    settle_cycles: int
    settle_s: float
    settle_tol: float


def envelope_growth_batch(
    q_rad_s: np.ndarray,
    dt_s: float,
    n_valid: np.ndarray | None = None,
    member_breaks_s: Sequence[Sequence[float] | None] | None = None,
    **options: Any,
) -> list[OscillationSummary]:
    """``envelope_growth`` for every member of a batch, in one pass.

    Parameters
    ----------
    q_rad_s : ndarray, shape (n_ticks, n_members)
        Pitch rate (rad/s), one column per member: ``Record.data[:, i_q, :]`` of
        ``harness.core.Record`` (whose layout is ``data[tick, signal, member]``).
    dt_s : float
        Sample step (s).
    n_valid : ndarray of int, shape (n_members,), optional
        Ticks recorded per member (``Record.n_valid``); later samples are ignored.
    member_breaks_s : sequence, optional
        Each member's ``breaks_s`` (s; None: none), instead of the ``breaks_s`` option.
    **options
        Keyword options of ``envelope_growth``.

    Returns
    -------
    list of OscillationSummary
        One per member, in column order (see ``summaries_as_arrays``), each equal to
        ``envelope_growth`` of its column's first ``n_valid`` samples.
    """
    if not dt_s > 0.0:
        raise ValueError(f"dt_s must be > 0, got {dt_s}")
    q = np.asarray(q_rad_s, dtype=np.float64)
    if q.ndim != 2:
        raise ValueError(f"q_rad_s must be (n_ticks, n_members), got shape {q.shape}")
    m, n = q.shape
    nv = np.full(n, m) if n_valid is None else np.asarray(n_valid, dtype=np.int64)
    if nv.shape != (n,):
        raise ValueError(f"n_valid must have shape ({n},), got {nv.shape}")
    opts = _options(options)
    if member_breaks_s is None:
        breaks = [opts.breaks_s] * n
    elif len(member_breaks_s) != n:
        raise ValueError(f"member_breaks_s has {len(member_breaks_s)} entries for {n} members")
    else:
        breaks = [
            tuple(sorted(float(b) for b in (() if mb is None else mb))) for mb in member_breaks_s
        ]
    return _summaries(q, nv, dt_s, opts, breaks)


def _summaries(
    q: np.ndarray, n_valid: np.ndarray, dt_s: float, o: _Options, breaks: list[tuple[float, ...]]
) -> list[OscillationSummary]:
    """``envelope_growth`` of each column of ``q`` up to its first non-finite sample among
    its first ``n_valid[j]``, with ``breaks[j]``: one kernel call for every member, then
    each fit's slope (``tc @ yc / tc @ tc``, numpy's dot as before)."""
    from harness.scoring import oscillation_kernel as ok

    m, n = q.shape
    x = np.empty((n, m))  # a member's samples contiguous
    ok.members_major(q, x)
    width = round(o.smooth_s / dt_s)
    width += 1 - width % 2  # odd
    w, mode = _smoother(width) if o.smooth_s > 0.0 and width >= 5 else (np.empty(0), 1)
    starts = np.array([v for b in breaks for v in (0.0, *b)], dtype=np.float64)
    starts_at = np.cumsum([0] + [len(b) + 1 for b in breaks])
    par = np.array([o.min_amplitude_deg_s, o.deadband_deg_s, o.skip_s, o.noise_factor,
                    o.min_half_cycles, o.settle_cycles, o.settle_s, o.settle_tol])  # fmt: skip
    out = np.empty((n, ok.N_OUT))
    tc, yc = np.empty((n, m // 2 + 1)), np.empty((n, m // 2 + 1))
    nv = np.asarray(n_valid, dtype=np.int64)
    ok.envelopes(x, nv, w, mode, dt_s, par, starts, starts_at, out, tc, yc)
    summaries = []
    for j, row in enumerate(out.tolist()):
        sigma = math.nan
        n_fit = int(row[ok.OUT_N_FIT])
        if n_fit:
            tc_j, yc_j = tc[j, :n_fit], yc[j, :n_fit]
            sxx = float(tc_j @ tc_j)
            if sxx > 0.0:
                sigma = float(tc_j @ yc_j) / sxx
        summaries.append(OscillationSummary(
            sigma, row[ok.OUT_FREQ], row[ok.OUT_LC_AMP], row[ok.OUT_LC_FREQ],
            row[ok.OUT_LAST_AMP], int(row[ok.OUT_N_USED]), bool(row[ok.OUT_SETTLED]),
            int(row[ok.OUT_LENGTH]) * dt_s, row[ok.OUT_WIN_START], row[ok.OUT_WIN_END],
        ))  # fmt: skip
    return summaries


def _options(options: dict[str, Any]) -> _Options:
    """``_Options`` from ``envelope_growth`` keywords (its defaults for the others)."""
    kw = {
        name: p.default
        for name, p in inspect.signature(envelope_growth).parameters.items()
        if p.kind is inspect.Parameter.KEYWORD_ONLY
    }
    unknown = set(options) - set(kw)
    if unknown:
        raise TypeError(f"unknown option(s): {', '.join(sorted(unknown))}")
    kw.update(options)
    breaks = kw["breaks_s"] if kw["breaks_s"] is not None else ()
    kw["breaks_s"] = tuple(sorted(float(b) for b in breaks))
    return _Options(**kw)


def summaries_as_arrays(summaries: list[OscillationSummary]) -> dict[str, np.ndarray]:
    """Field-wise arrays (one entry per member) of a list of summaries."""
    if not summaries:
        return {}
    rows = [s.as_dict() for s in summaries]
    return {key: np.array([r[key] for r in rows]) for key in rows[0]}
