"""Sub-commands of ``harness``: each module here registers one (see ``harness.cli``)."""
