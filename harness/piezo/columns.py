"""Campaign plugin: declares the piezo amplitude and bandwidth columns to ``expect:``.

List it under ``plugins:`` of a campaign whose checks name ``amp_ratio``,
``amp_meas_nm``, ``amp_true_nm`` or ``bandwidth_hz`` (``harness.expect.PLANT_COLUMNS``
lists only the original piezo columns).
"""

from __future__ import annotations

from harness.expect import register_columns
from harness.piezo.bandwidth import COLUMNS

register_columns(*COLUMNS)
