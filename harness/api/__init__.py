"""The harness's public Python API (``import harness``); every other module is internal.

The command line calls these functions too (``harness run``, ``summary``, ``export``,
``criteria``, ``rover``), so a notebook and a shell get the same numbers. Units follow
the harness's conventions: SI inside, angles in radians, names that carry their unit
(``theta_rad``, ``q_rad_s``, ``pio_level_pct``); bad input raises
``harness.core.errors.UserError`` (a ``ValueError``) with the CLI's one-line message.
Nothing here prints or exits.
"""

from harness.api._analysis import CRITERIA_META as CRITERIA_META  # for ``harness criteria``
from harness.api._analysis import criteria, identify, loop, rover
from harness.api._campaigns import fly, load_campaign, open_results, run
from harness.api._results import Flight, Results

__all__ = [
    "Flight",
    "Results",
    "criteria",
    "fly",
    "identify",
    "load_campaign",
    "loop",
    "open_results",
    "rover",
    "run",
]
