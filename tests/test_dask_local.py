"""How a ``--dask local:N`` cluster runs its workers (``dask_pool.LOCAL_CONFIG``): forked
from the client like the local workers, on glibc's default heap, deaf to the Ctrl-C the
client handles. Speed itself is measured in ``benchmarks/bench_runners.py``."""

from __future__ import annotations

import os
import signal
import sys
import types

from harness.execution.dask_pool import DaskPool

MARKER = "harness_test_dask_client_marker"  # a module only this process has


def _worker_facts() -> dict[str, object]:
    return {
        "pid": os.getpid(),
        "forked": MARKER in sys.modules,  # inherited from the client: not a fresh interpreter
        "sigint_ignored": signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
        "sigterm_default": signal.getsignal(signal.SIGTERM) == signal.SIG_DFL,
        "malloc_trim": os.environ.get("MALLOC_TRIM_THRESHOLD_"),
    }


def test_local_workers_are_forked_ignore_sigint_and_keep_the_default_heap(monkeypatch):
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    monkeypatch.setitem(sys.modules, MARKER, types.ModuleType(MARKER))
    with DaskPool("local:1") as pool:
        facts = pool.map(_worker_facts, [()])[0]
    assert facts["pid"] != os.getpid()  # it ran in a worker process
    assert facts["forked"]
    assert facts["sigint_ignored"] and facts["sigterm_default"]
    assert facts["malloc_trim"] is None
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ  # nor set in the client for later


# In a fresh process: a local cluster's workers, asked before any task, and the client.
WARM = """\
import json
from harness.execution.dask_pool import DaskPool

def loaded():
    import sys
    from harness.core import kernels
    return len(kernels.first_violation.signatures) > 0 and "scipy.linalg" in sys.modules

if __name__ == "__main__":
    with DaskPool("local:2") as pool:
        workers = pool._connect().run(loaded)
    print(json.dumps({"workers": sorted(workers.values()), "client": loaded()}))
"""


def test_local_workers_are_warm_before_their_first_task(tmp_path):
    import json
    import subprocess

    script = tmp_path / "warm.py"
    script.write_text(WARM)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    facts = json.loads(done.stdout.splitlines()[-1])
    assert facts == {"workers": [True, True], "client": False}  # each warmed itself
