"""ROVER PIO detector (Mitchell, Arencibia & Muñoz 2004), causal and streaming.

Runs on the pilot command ``p`` (normalised, elevator sense: positive asks for nose-down,
``|p| <= 1``) and the pitch rate ``q`` (rad/s, positive nose-up). Four flags (pitch-rate
amplitude, pitch-rate frequency, command amplitude, phase of q behind p); the PIO signal
is all four; the PIO level is the percentage of the run's time the signal is on. See
``docs/rover.md`` for the algorithm, the time weighting and why 180° works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
import pydantic

from harness.core.config import EvolvingSection
from harness.core.errors import UserError
from harness.scoring import rover_kernel as rk

if TYPE_CHECKING:  # pandas is imported by the functions that build tables
    import pandas as pd

FLAG_NAMES = ("q_amp", "freq", "cmd_amp", "phase")
PIO = len(FLAG_NAMES)  # index of the PIO signal in the flags axis
Q_UNITS = {"rad/s": 1.0, "deg/s": math.pi / 180.0}
CMD_SENSES = {"elevator": 1.0, "stick": -1.0}  # stick: positive pulls the nose up
# How ``q_amp_deg_s`` is read: the factor the measured peak-to-peak is multiplied by
# before the comparison (magnitude: half the peak-to-peak, the oscillation's amplitude).
Q_AMP_READINGS = {"peak_to_peak": 1.0, "magnitude": 0.5}
QAmpReading = Literal["peak_to_peak", "magnitude"]
_FLOAT_FIELDS = (
    "q_amp_deg_s",
    "freq_min_rad_s",
    "freq_max_rad_s",
    "cmd_amp",
    "phase_min_deg",
    "q_deadband_deg_s",
    "cmd_deadband",
)


class RoverThresholds(EvolvingSection):
    """ROVER thresholds: the campaign YAML section ``rover:`` (defaults: seed Table 1).

    Peak-to-peak values are between the last two opposite peaks; the dead bands are how
    far a signal must come back from an extreme before that extreme counts as a peak.
    ``q_amp_reading`` says how the pitch-rate threshold is read: ``"peak_to_peak"``
    (default) flags when the peak-to-peak is at least ``q_amp_deg_s``; ``"magnitude"``
    when the oscillation's amplitude, half the peak-to-peak, is (so twice the swing).
    """

    added_fields = ("q_amp_reading",)

    q_amp_deg_s: float = 12.0  # pitch-rate peak-to-peak >= (deg/s)
    freq_min_rad_s: float = 1.0  # pitch-rate frequency band, inclusive (rad/s)
    freq_max_rad_s: float = 10.0
    cmd_amp: float = 1.2  # pilot command peak-to-peak >= (normalised; 1.2 = 60 % of 2)
    phase_min_deg: float = 180.0  # lag of q behind p >= (deg, in [0, 360))
    q_deadband_deg_s: float = 0.5  # about 4 % of the amplitude threshold
    cmd_deadband: float = 0.02  # about 2 % of the amplitude threshold
    q_amp_reading: QAmpReading = "peak_to_peak"  # or "magnitude" (half the peak-to-peak)

    @pydantic.field_validator(*_FLOAT_FIELDS)
    @classmethod
    def _finite(cls, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError(f"must be a finite number, got {value}")
        return value

    @pydantic.field_validator("q_amp_deg_s", "freq_min_rad_s", "freq_max_rad_s", "cmd_amp")
    @classmethod
    def _positive(cls, value: float) -> float:
        if value <= 0.0:
            raise ValueError(f"must be > 0, got {value}")
        return value

    @pydantic.field_validator("q_deadband_deg_s", "cmd_deadband")
    @classmethod
    def _non_negative(cls, value: float) -> float:
        if value < 0.0:
            raise ValueError(f"must be >= 0, got {value}")
        return value

    @pydantic.field_validator("phase_min_deg")
    @classmethod
    def _phase_range(cls, value: float) -> float:
        if not 0.0 <= value <= 360.0:
            raise ValueError(f"must be in [0, 360] degrees (360 never flags), got {value}")
        return value

    @pydantic.model_validator(mode="after")
    def _consistent(self) -> RoverThresholds:
        if not self.freq_min_rad_s < self.freq_max_rad_s:
            raise ValueError(
                f"freq_min_rad_s ({self.freq_min_rad_s}) must be < freq_max_rad_s "
                f"({self.freq_max_rad_s})"
            )
        if not self.q_deadband_deg_s < self.q_amp_deg_s:
            raise ValueError(
                f"q_deadband_deg_s ({self.q_deadband_deg_s}) must be < q_amp_deg_s "
                f"({self.q_amp_deg_s})"
            )
        if not self.cmd_deadband < self.cmd_amp:
            raise ValueError(
                f"cmd_deadband ({self.cmd_deadband}) must be < cmd_amp ({self.cmd_amp})"
            )
        return self

    def hold_s(self) -> float:
        """How long a flag is held without a new peak: one period of ``freq_min`` (s)."""
        return 2.0 * math.pi / self.freq_min_rad_s

    def as_kernel_params(self) -> np.ndarray:
        """Column of the kernel's parameter array, SI units."""
        par = np.empty(rk.N_PAR)
        par[rk.P_Q_PP] = math.radians(self.q_amp_deg_s)
        par[rk.P_W_MIN] = self.freq_min_rad_s
        par[rk.P_W_MAX] = self.freq_max_rad_s
        par[rk.P_CMD_PP] = self.cmd_amp
        par[rk.P_PHASE] = math.radians(self.phase_min_deg)
        par[rk.P_Q_DB] = math.radians(self.q_deadband_deg_s)
        par[rk.P_CMD_DB] = self.cmd_deadband
        par[rk.P_HOLD] = self.hold_s()
        par[rk.P_Q_READ] = Q_AMP_READINGS[self.q_amp_reading]
        return par


class RoverStream:
    """Streaming ROVER for ``n`` members at once (numba kernel inside).

    Parameters
    ----------
    thresholds : RoverThresholds or list of them
        One for all members, or one per member (length ``n``).
    n : int
        Number of members.
    """

    def __init__(self, thresholds: RoverThresholds | list[RoverThresholds], n: int = 1) -> None:
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        parts = thresholds if isinstance(thresholds, list) else [thresholds] * n
        if len(parts) != n:
            raise ValueError(f"got {len(parts)} thresholds for n={n} members")
        self.n = n
        self.thresholds = list(parts)
        self._par = np.ascontiguousarray(np.stack([p.as_kernel_params() for p in parts], 1))
        self._det, self._mem = rk.new_state(n)
        self._t_last_s = -math.inf

    def update(self, time_s: np.ndarray, cmd: np.ndarray, q_rad_s: np.ndarray) -> np.ndarray:
        """Feed ``m`` more samples.

        Parameters
        ----------
        time_s : (m,) strictly increasing, after the previous call's last time (s).
        cmd : (m, n) pilot command (normalised, elevator sense).
        q_rad_s : (m, n) pitch rate (rad/s).

        Returns
        -------
        flags : (m, 5, n) bool
            The four flags (``FLAG_NAMES`` order), then the PIO signal, per sample. State
            persists, so a run fed in chunks gives exactly the flags of one call.
        """
        t = np.ascontiguousarray(time_s, dtype=np.float64)
        m = t.shape[0]
        p = self._members(cmd, m, "cmd")
        q = self._members(q_rad_s, m, "q_rad_s")
        if t.ndim != 1:
            raise ValueError(f"time_s must be 1-D, got shape {t.shape}")
        if m and not (t[0] > self._t_last_s and np.all(np.diff(t) > 0.0)):
            raise ValueError("time_s must be strictly increasing, also across calls")
        flags = np.empty((m, PIO + 1, self.n), dtype=np.bool_)  # the kernel sets each
        if m:
            rk.rover_kernel(t, p, q, self._par, self._det, self._mem, flags)
            self._t_last_s = float(t[-1])
        return flags

    def _members(self, x: np.ndarray, m: int, name: str) -> np.ndarray:
        a = np.asarray(x, dtype=np.float64)
        if a.ndim == 1 and self.n == 1:
            a = a[:, None]
        if a.shape != (m, self.n):
            raise ValueError(f"{name} must have shape ({m}, {self.n}), got {a.shape}")
        return a  # the kernel reads strided views (a record's rows) as they are

    def measurements(self) -> dict[str, np.ndarray]:
        """Latest measured values per member (NaN until measured).

        Keys: ``q_amp_deg_s`` (peak-to-peak), ``freq_rad_s``, ``cmd_amp`` (peak-to-peak),
        ``phase_deg`` (lag of q behind p, [0, 360)).
        """
        mem = self._mem
        return {
            "q_amp_deg_s": np.degrees(mem[:, rk.M_Q_PP]),
            "freq_rad_s": mem[:, rk.M_Q_W].copy(),
            "cmd_amp": mem[:, rk.M_P_PP].copy(),
            "phase_deg": np.degrees(mem[:, rk.M_PHASE_RAD]),
        }


@dataclass
class RoverScore:
    """ROVER result of one run.

    ``pio_level_pct`` and ``flags_pct`` are time-weighted percentages (see
    ``summarize``); ``intervals`` are the PIO intervals ``[t0, t1]`` (s).
    """

    pio_level_pct: float
    flags_pct: dict[str, float]
    intervals: list[tuple[float, float]]

    def to_dict(self) -> dict:
        """JSON-ready ``{"pio_level_pct", "flags_pct", "intervals"}``."""
        return {
            "pio_level_pct": self.pio_level_pct,
            "flags_pct": dict(self.flags_pct),
            "intervals": [[t0, t1] for t0, t1 in self.intervals],
        }


def summarize(time_s: np.ndarray, flags_one_member: np.ndarray) -> RoverScore:
    """Score one member from ``RoverStream.update`` output.

    Each sample ``k`` counts for ``[t_k, t_{k+1})``; the last sample counts for nothing,
    so the total is ``t_last - t_first``. An interval runs from the first on-sample's
    time to the time of the sample after its last on-sample (or to ``t_last``); the
    interval lengths add up to the PIO time exactly.

    Parameters
    ----------
    time_s : (m,) sample times (s).
    flags_one_member : (m, 5) or (m, 5, 1) bool.
    """
    t = np.asarray(time_s, dtype=np.float64)
    f = np.asarray(flags_one_member, dtype=bool)
    if f.ndim == 2:
        f = f[:, :, None]
    if f.shape != (t.shape[0], PIO + 1, 1):
        raise ValueError(f"flags must have shape ({t.shape[0]}, {PIO + 1}), got {f.shape[:2]}")
    return summarize_batch(t, f, np.array([t.shape[0]]))[0]


def summarize_batch(time_s: np.ndarray, flags: np.ndarray, n_valid: np.ndarray) -> list[RoverScore]:
    """``summarize`` for every member of ``RoverStream.update``'s output at once.

    Parameters
    ----------
    time_s : (m,) sample times (s).
    flags : (m, 5, n) bool.
    n_valid : (n,) samples that count per member (a member that stopped early).
    """
    t = np.ascontiguousarray(time_s, dtype=np.float64)
    _, n_flags, n = flags.shape
    nv = np.asarray(n_valid, dtype=np.int64)
    # sample k of member j counts for t[k+1] - t[k], up to its last sample; summed in
    # order over k (as the weighted sums of numpy's einsum and sum did before)
    on_s, total_s = np.empty((n_flags, n)), np.empty(n)
    rk.flagged_time(t, flags, nv, on_s, total_s)
    on_s = on_s.T
    with np.errstate(divide="ignore", invalid="ignore"):  # members without time: below
        pct = (100.0 * on_s / total_s[:, None]).tolist()
    intervals = _pio_intervals(t, flags[:, PIO, :], nv)
    scores = []
    for j, nj in enumerate(nv.tolist()):
        if nj < 2 or total_s[j] <= 0:
            scores.append(RoverScore(0.0, dict.fromkeys(FLAG_NAMES, 0.0), []))
            continue
        scores.append(RoverScore(pct[j][PIO], dict(zip(FLAG_NAMES, pct[j], strict=False)),
                                 intervals[j]))  # fmt: skip
    return scores


def _pio_intervals(
    t: np.ndarray, pio: np.ndarray, nv: np.ndarray
) -> list[list[tuple[float, float]]]:
    """Each member's PIO intervals ``(t0, t1)``: from the time of a first on-sample to
    that of the sample after its last one (at most the member's last sample), for runs
    of on-samples that start before the member's last sample."""
    runs = on_runs(pio, nv)[2]
    member, start, end = runs.T
    last = nv[member] - 1
    keep = start < last
    t0 = t[start[keep]].tolist()
    t1 = t[np.minimum(end, last)[keep]].tolist()
    out: list[list[tuple[float, float]]] = [[] for _ in range(pio.shape[1])]
    for j, a, b in zip(member[keep].tolist(), t0, t1, strict=True):
        out[j].append((a, b))
    return out


def on_runs(flag: np.ndarray, n_valid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per member of ``flag`` (m, n) bool, over its first ``n_valid`` samples: the first
    on-sample (-1: none), the number of on-samples, and the runs of on-samples as rows
    (member, first sample, sample after the last), by member then time (``rk.on_runs``)."""
    n = flag.shape[1]
    nv = np.asarray(n_valid, dtype=np.int64)
    first, count = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    runs = np.empty((64 * n, 3), dtype=np.int64)
    n_runs = rk.on_runs(flag, nv, first, count, runs)
    if n_runs > runs.shape[0]:
        runs = np.empty((n_runs, 3), dtype=np.int64)
        rk.on_runs(flag, nv, first, count, runs)
    runs = runs[:n_runs]
    return first, count, runs[np.argsort(runs[:, 0], kind="stable")]


def check_signals(
    time_s: np.ndarray, cmd: np.ndarray, q_rad_s: np.ndarray, where: str = "signals"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate one signal pair; raise ``UserError`` naming ``where`` and the signal."""
    arrays = {}
    for name, x in (("time", time_s), ("command", cmd), ("pitch rate", q_rad_s)):
        a = np.asarray(x, dtype=np.float64)
        if a.ndim != 1:
            raise UserError(f"{where}: {name} must be one column, got shape {a.shape}")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise UserError(
                f"{where}: {name} has {bad.size} NaN or infinite value(s), first at row "
                f"{bad[0]}; ROVER needs every sample"
            )
        arrays[name] = a
    t, p, q = arrays.values()
    if not t.shape == p.shape == q.shape:
        raise UserError(f"{where}: time, command and pitch rate differ in length")
    if t.shape[0] < 2:
        raise UserError(f"{where}: need at least 2 samples, got {t.shape[0]}")
    step = np.flatnonzero(np.diff(t) <= 0.0)
    if step.size:
        k = int(step[0])
        raise UserError(
            f"{where}: time must be strictly increasing, but row {k + 1} ({t[k + 1]}) "
            f"follows row {k} ({t[k]})"
        )
    return t, p, q


def score(
    time_s: np.ndarray,
    cmd: np.ndarray,
    q_rad_s: np.ndarray,
    thresholds: RoverThresholds | None = None,
) -> RoverScore:
    """ROVER score of one signal pair (time in s, command normalised, q in rad/s)."""
    t, p, q = check_signals(time_s, cmd, q_rad_s)
    stream = RoverStream(thresholds if thresholds is not None else RoverThresholds())
    return summarize(t, stream.update(t, p[:, None], q[:, None])[:, :, 0])


def read_table(path: str | Path) -> pd.DataFrame:
    """A CSV (``.csv``) or Parquet (``.parquet``, ``.pq``) file as a frame."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such file")
    suffix = path.suffix.lower()
    import pandas as pd

    try:
        if suffix == ".csv":
            return pd.read_csv(path)
        if suffix in (".parquet", ".pq"):
            return pd.read_parquet(path)
    except Exception as exc:  # the reader's own message says what is wrong
        raise UserError(f"{path}: cannot read it as {suffix[1:]}: {exc}") from exc
    raise UserError(f"{path}: unknown file type {suffix!r}; allowed: .csv, .parquet, .pq")


def score_file(
    path: str | Path,
    time_col: str = "time_s",
    cmd_col: str = "pilot_cmd",
    q_col: str = "q_rad_s",
    q_unit: str = "rad/s",
    thresholds: RoverThresholds | None = None,
    cmd_sense: str = "elevator",
) -> RoverScore:
    """ROVER score of a recorded run (CSV or Parquet; time in s, any time steps).

    Parameters
    ----------
    q_unit : ``"rad/s"`` or ``"deg/s"``, the unit of the pitch-rate column.
    cmd_sense : ``"elevator"`` (positive asks for nose-down, the harness's own) or
        ``"stick"`` (positive pulls the nose up; negated before scoring).
    """
    frame = read_table(path)
    return score_table(frame, str(path), time_col, cmd_col, q_col, q_unit, thresholds, cmd_sense)


def score_table(
    frame: pd.DataFrame,
    source: str,
    time_col: str = "time_s",
    cmd_col: str = "pilot_cmd",
    q_col: str = "q_rad_s",
    q_unit: str = "rad/s",
    thresholds: RoverThresholds | None = None,
    cmd_sense: str = "elevator",
) -> RoverScore:
    """ROVER score of a recorded run held in a table (``score_file``'s checks and
    messages, naming ``source``)."""
    path = source
    if q_unit not in Q_UNITS:
        raise UserError(f"q_unit: {q_unit!r} is not allowed; allowed: {', '.join(Q_UNITS)}")
    if cmd_sense not in CMD_SENSES:
        raise UserError(
            f"cmd_sense: {cmd_sense!r} is not allowed; allowed: {', '.join(CMD_SENSES)}"
        )
    missing = [c for c in (time_col, cmd_col, q_col) if c not in frame.columns]
    if missing:
        raise UserError(
            f"{path}: missing column(s) {', '.join(map(repr, missing))}; "
            f"columns present: {', '.join(map(repr, map(str, frame.columns)))}"
        )
    columns = {}
    for col in (time_col, cmd_col, q_col):
        try:
            columns[col] = frame[col].to_numpy(dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise UserError(f"{path}: column {col!r} is not numeric ({exc})") from exc
    for col, values in columns.items():  # name the column, not the role, in messages
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise UserError(
                f"{path}: column {col!r} has {bad.size} NaN or infinite value(s), "
                f"first at row {bad[0]}"
            )
    step = np.flatnonzero(np.diff(columns[time_col]) <= 0.0)
    if step.size:
        k = int(step[0])
        t = columns[time_col]
        raise UserError(
            f"{path}: column {time_col!r} must be strictly increasing, but row {k + 1} "
            f"({t[k + 1]}) follows row {k} ({t[k]})"
        )
    q = columns[q_col] * Q_UNITS[q_unit]
    p = columns[cmd_col] * CMD_SENSES[cmd_sense]
    t, p, q = check_signals(columns[time_col], p, q, where=str(path))
    return score(t, p, q, thresholds)
