"""What every report section gets (``ReportContext``) and where a report's files go.

Section modules import from here, not from the package, so the package's
``write_report`` can import the sections without an import circle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from harness.core.errors import UserError
from harness.core.paths import DB_NAME
from harness.core.shown import command, terminal
from harness.execution.store import ResultsStore
from harness.outputs.report.markdown import text

REPORT_NAME = "report.md"
FIGURES_DIR = "figures"


@dataclass
class ReportContext:
    """What a section writer gets: the store, its results table and where to write.

    Attributes
    ----------
    highlights : dict
        Label → run id of runs whose time histories the generic section plots; a
        section may fill it (e.g. stage 1: the worst onset run, the best severe run).
    covered : set
        Parameter columns a section already plotted (the generic section skips them).
    linked : set
        The figures the report links (paths relative to ``out``): the only images the
        HTML page embeds.
    """

    out: Path
    store: ResultsStore
    frame: pd.DataFrame
    margin_pp: float
    fly: bool = True
    highlights: dict[str, str] = field(default_factory=dict)
    covered: set[str] = field(default_factory=set)
    linked: set[str] = field(default_factory=set)

    @property
    def figures(self) -> Path:
        return self.out / FIGURES_DIR

    def link(self, png: Path, alt: str) -> str:
        """Markdown image link to ``png``, relative to the report (the one way a section
        shows a figure; ``alt`` is escaped like all user text)."""
        rel = png.relative_to(self.out).as_posix()
        self.linked.add(rel)
        return f"![{text(alt)}](<{rel}>)"


def open_results(out: Path) -> ResultsStore:
    """The store in ``out``; a ``UserError`` if there is none or it holds no runs."""
    out = Path(out)
    if not (out / DB_NAME).is_file():
        first = command("harness", "run", "CAMPAIGN.yaml", "--out", out)
        raise UserError(f"{terminal(out)} holds no results (no results.sqlite); run a "
                        f"campaign first: {first}")  # fmt: skip
    store = ResultsStore(out)
    if not store.done():
        store.close()
        raise UserError(f"{terminal(out)}: the results store holds no runs yet")
    return store
