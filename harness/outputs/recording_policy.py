"""Which runs get a Rerun recording (campaign key ``record``), written in the worker."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from harness.core.paths import recording_file
from harness.execution.runner import Outcome


def wants_recording(policy: str, row: dict) -> bool:
    """``all``; ``pio``: PIO level above zero or not ok; ``failed``: not ok; ``none``."""
    failed = row["status"] != "ok"
    if policy == "all":
        return True
    if policy == "failed":
        return failed
    if policy == "pio":
        return failed or row.get("pio_level_pct", 0.0) > 0.0
    return False


def maybe_record(
    outcome: Outcome,
    out: Path,
    policy: str,
    later: Callable[[Callable[[], Any]], None] | None = None,
) -> Path | None:
    """Write ``OUT/recordings/<run id>.rrd`` if the policy asks for it; with ``later``
    (``write_recording``'s) the file is complete once ``later``'s steps have run."""
    if outcome.record is None or not wants_recording(policy, outcome.row):
        return None
    from harness.outputs.recording import write_recording

    params = {k: v for k, v in outcome.row.items() if "." in k or k in ("name", "seed")}
    path = write_recording(
        recording_file(out, outcome.row["run_id"]),
        outcome.record,
        rover_flags=outcome.rover_flags,
        params=params,
        status=outcome.row["status"],
        reason=outcome.row.get("reason") or None,
        plant=outcome.spec.plant.kind,
        later=later,
    )
    outcome.row["recording"] = str(path.relative_to(out))
    return path


class RunRecorder:
    """``maybe_record`` as the recorder ``harness.execution.execute.Options`` takes: a
    picklable object (workers and Dask get it). Rerun is imported by a worker's first
    recording, not when it starts: a worker whose runs the policy does not record (``pio``,
    ``failed``) never pays for it."""

    def __call__(
        self,
        outcome: Outcome,
        out: Path,
        policy: str,
        later: Callable[[Callable[[], Any]], None] | None = None,
    ) -> Path | None:
        return maybe_record(outcome, out, policy, later)


RECORDER = RunRecorder()
