"""What the progress bar draws, without the engine (a resume that flies nothing draws
it too, without importing the engine)."""

from __future__ import annotations

import sys
from typing import Any


def tell_resumed(stored: int, to_fly: int) -> None:
    """The resume line, on stderr."""
    print(f"resuming: {stored} stored, {to_fly} to fly", file=sys.stderr)


def open_bar(name: str, total: int) -> Any:
    """A tqdm bar on stderr for ``total`` runs of campaign ``name``."""
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc=name, dynamic_ncols=True)
