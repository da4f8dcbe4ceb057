"""PIO co-simulation harness."""

import os

os.environ.setdefault("JSBSIM_DEBUG", "0")
