"""The disk-use warning ``run`` and ``check`` print before ``record: all`` flies."""

from __future__ import annotations

import sys
from pathlib import Path

from harness.campaign.keys import Campaign
from harness.execution.disk import WARN_BYTES, recording_bytes


def recordings_warning(campaign: Campaign, out: Path) -> str | None:
    """The estimate, when ``record: all`` may write more than 100 MB; else None."""
    if campaign.keys.record != "all":
        return None
    size = recording_bytes(campaign.runs)
    if size <= WARN_BYTES:
        return None
    return (f"warning: record: all writes up to about {size / 1e6:.0f} MB of recordings "
            f"({len(campaign.runs)} runs) in {out / 'recordings'}; record: pio or failed "
            "keeps only the runs worth replaying")  # fmt: skip


def warn_recordings(campaign: Campaign, out: Path) -> None:
    """On stderr: :func:`recordings_warning`, if there is one."""
    warning = recordings_warning(campaign, out)
    if warning:
        print(warning, file=sys.stderr)
