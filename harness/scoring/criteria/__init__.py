"""Handling-qualities and PIO-prediction criteria on linear systems.

Pure functions of linear models (``control.TransferFunction``, ``control.StateSpace``,
``harness.core.statespace.StateSpace`` or ``(num, den)``) plus, where it matters, a pure
time delay in seconds applied exactly. Only numpy and scipy are used (python-control
systems are accepted, never imported). Each function returns a frozen dataclass whose
``as_dict()`` is a flat ``{name: float}`` (NaN where a quantity is undefined).
Definitions, sources and conventions: ``docs/criteria.md``.
"""

from harness.scoring.criteria.bandwidth import (
    BANDWIDTH_LEVELS,
    BandwidthResult,
    bandwidth,
    bandwidth_level,
)
from harness.scoring.criteria.cap import (
    CAP_LEVELS,
    ShortPeriodResult,
    cap,
    cap_from_longitudinal,
    cap_level,
    short_period,
)
from harness.scoring.criteria.describing import (
    LimitCycle,
    LimitCycleResult,
    limit_cycles,
    rate_limiter_df,
    rate_limiter_df_rho,
    saturation_df,
)
from harness.scoring.criteria.gibson import (
    DropbackResult,
    PhaseRateResult,
    dropback,
    phase_rate,
)
from harness.scoring.criteria.loop import LoopResult, loop_analysis, open_loop
from harness.scoring.criteria.neal_smith import NealSmithResult, neal_smith, neal_smith_level
from harness.scoring.criteria.olop import DUDA_BOUNDARY, OlopResult, df_locus_boundary, olop

__all__ = [
    "BANDWIDTH_LEVELS",
    "CAP_LEVELS",
    "DUDA_BOUNDARY",
    "BandwidthResult",
    "DropbackResult",
    "LimitCycle",
    "LimitCycleResult",
    "LoopResult",
    "NealSmithResult",
    "OlopResult",
    "PhaseRateResult",
    "ShortPeriodResult",
    "bandwidth",
    "bandwidth_level",
    "cap",
    "cap_from_longitudinal",
    "cap_level",
    "df_locus_boundary",
    "dropback",
    "limit_cycles",
    "loop_analysis",
    "neal_smith",
    "neal_smith_level",
    "olop",
    "open_loop",
    "phase_rate",
    "rate_limiter_df",
    "rate_limiter_df_rho",
    "saturation_df",
    "short_period",
]
