"""PIO co-simulation harness."""

import os

os.environ.setdefault("JSBSIM_DEBUG", "0")
# Every matrix here is tiny (at most 10 x 10): a multi-threaded BLAS only fights the
# worker processes for the cores (an expm of a 5 x 5 matrix took 8 ms instead of 16 us
# on a loaded 2-core machine). Parallelism comes from processes, not BLAS threads.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from threadpoolctl import threadpool_limits  # noqa: E402 - after the variables above

threadpool_limits(1)
