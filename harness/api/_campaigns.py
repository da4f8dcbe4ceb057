"""The API's campaign functions: read one, run it into a store, open a store, fly one run."""

from __future__ import annotations

import copy
import functools
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, ParamSpec, TypeVar

from harness.api._results import Flight, Results, flight_of
from harness.core.errors import UserError

if TYPE_CHECKING:
    from harness.campaign.keys import Campaign
    from harness.campaign.spec import RunSpec
    from harness.execution.execute import Progress

TEXT_LABEL = "<text>"  # how messages name a campaign given as YAML text
DICT_LABEL = "<dict>"  # ... and one given as a Python dict
FLY_NAME = "fly"  # campaign name ``fly`` gives a dict of run keys that has none

_P = ParamSpec("_P")
_R = TypeVar("_R")


def on_one_blas_thread(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """``fn`` with BLAS on one thread: a notebook has numpy loaded with a thread per
    core, which only slows the harness's tiny matrices (``blas_on_one_thread``)."""

    @functools.wraps(fn)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        from harness.execution.workers import blas_on_one_thread

        with blas_on_one_thread():
            return fn(*args, **kwargs)

    return wrapper


def load_campaign(
    source: Campaign | str | Path | Mapping[str, Any], *, yes: bool = False
) -> Campaign:
    """Read, validate and expand a campaign: a file, YAML text or a dict.

    The same reader as ``harness run``: unknown keys, wrong types, bounds and
    ``max_runs`` are refused with the same one-line messages (a file's messages name
    its line; text is named ``<text>``, a dict ``<dict>``, without lines).

    Parameters
    ----------
    source : Campaign, str, Path or dict
        A loaded campaign (returned as is); a campaign file's path; YAML text (a
        ``str`` holding a newline or a ``:``); or the file's content as a dict
        (``{"name": ..., "plant": {"kind": "linear"}, ...}``).
        Quantities in it carry their unit in their key (``duration_s`` in s,
        ``dt_s`` in s, derivatives dimensionless).
    yes : bool
        Build a campaign above its ``max_runs`` (``harness run --yes``).

    Returns
    -------
    Campaign
        ``.name``, ``.runs`` (one validated ``RunSpec`` per run, in campaign order) and
        ``.keys`` (the campaign's own keys).

    Raises
    ------
    UserError
        Bad input, with file, line, key and what is allowed.
    """
    from harness.campaign import campaign_file
    from harness.campaign.keys import Campaign
    from harness.campaign.yamlfile import parse

    if isinstance(source, Campaign):
        return source
    if isinstance(source, Mapping):
        data = copy.deepcopy(dict(source))
        return campaign_file.load_campaign(DICT_LABEL, yes=yes, parsed=(data, {}))
    if isinstance(source, str) and ("\n" in source or ":" in source):
        return campaign_file.load_campaign(TEXT_LABEL, yes=yes, parsed=parse(source, TEXT_LABEL))
    if isinstance(source, str | Path):
        return campaign_file.load_campaign(source, yes=yes)
    raise UserError(f"load_campaign: a path, YAML text or a dict, got {type(source).__name__}")


def run(
    campaign: Campaign | str | Path | Mapping[str, Any],
    out: str | Path | None = None,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool | Progress = True,
    *,
    fresh: bool = False,
    yes: bool = False,
) -> Results:
    """Fly every run of a campaign not yet in its results store (``harness run``).

    Parameters
    ----------
    campaign : Campaign, str, Path or dict
        A loaded campaign, or anything ``load_campaign`` reads.
    out : str or Path, optional
        Results directory; default ``out/<campaign name>``. A store there of the same
        campaign is resumed: runs already stored are not flown again.
    workers : int, optional
        Local processes; None or 0: all cores.
    dask : str, optional
        Dask scheduler address, or ``local:N`` for a local cluster of N workers.
    progress : bool or Progress
        True: a progress bar (a notebook widget in Jupyter, text elsewhere); False:
        silent; or a ``harness.execution.execute.Progress`` told of every finished task.
    fresh : bool
        Discard what the store held and start over.
    yes : bool
        Fly a campaign above its ``max_runs``.

    Returns
    -------
    Results
        The campaign's table (one row per run; columns named with their unit, e.g.
        ``pio_level_pct`` in % of run time, ``k_crit`` dimensionless gain) and store.
    """
    from harness.execution.execute import Options, run_campaign
    from harness.outputs.recording_policy import RECORDER

    loaded = load_campaign(campaign, yes=yes)
    where = Path(out) if out is not None else Path("out") / loaded.name
    bar = (_progress_bar() if progress else None) if isinstance(progress, bool) else progress
    options = Options(out=where, workers=workers or 0, dask=dask, fresh=fresh, yes=yes,
                      progress=bar, recorder=RECORDER)  # fmt: skip
    table = run_campaign(loaded, options)
    return Results(where, loaded.name, table)


def open_results(out: str | Path) -> Results:
    """The results of a campaign already run (``harness summary OUT``).

    Parameters
    ----------
    out : str or Path
        The results directory of ``harness run`` or ``run``.

    Returns
    -------
    Results
        Its table (the runs of the campaign file as last run, in campaign order).

    Raises
    ------
    UserError
        No results store there, or one holding no runs.
    """
    from harness.outputs.report.context import open_results as open_store

    where = Path(out)
    store = open_store(where)
    try:
        return Results(where, store.campaign or where.name, store.frame(current=True))
    finally:
        store.close()


@on_one_blas_thread
def fly(
    source: RunSpec | Campaign | str | Path | Mapping[str, Any], run: int | str | None = None
) -> Flight:
    """Fly one run in this process and score it, without a results store.

    Parameters
    ----------
    source : RunSpec, Campaign, str, Path or dict
        A run (``campaign.runs[i]``), a campaign, or anything ``load_campaign`` reads; a
        dict of run keys without ``name`` is named ``fly``. Durations in s, gains
        dimensionless, angles in the units their keys name.
    run : int or str, optional
        Which of the campaign's runs: its index or name; needed when it has several.

    Returns
    -------
    Flight
        ``.history`` (``time_s`` in s, signals in SI units) and ``.scores`` (the run's
        results row: ``pio_level_pct`` in % of run time, ...), equal to what ``run``
        stores for the same run.
    """
    from harness.campaign.spec import RunSpec
    from harness.execution.onset import resolve_onsets
    from harness.execution.runner import fly as fly_one

    if isinstance(source, RunSpec):
        spec, base, config = source, source, None
    else:
        if isinstance(source, Mapping) and "name" not in source:
            source = {"name": FLY_NAME, **source}
        campaign = load_campaign(source)
        index = _run_index(campaign, run)
        spec, base, config = campaign.runs[index], campaign.bases[index], campaign.keys.onset
    from harness.campaign.onset_config import OnsetConfig

    (resolved,), _ = resolve_onsets([spec], [base], config or OnsetConfig())
    return flight_of(fly_one(resolved))


def _run_index(campaign: Campaign, run: int | str | None) -> int:
    n = len(campaign.runs)
    if run is None:
        if n != 1:
            raise UserError(
                f"{campaign.path}: {n} runs; say which to fly: fly(..., run=INDEX or NAME)"
            )
        return 0
    if isinstance(run, int) and not isinstance(run, bool):
        if not 0 <= run < n:
            raise UserError(f"{campaign.path}: run index {run} is out of range 0..{n - 1}")
        return run
    names = [s.name for s in campaign.runs]
    if run not in names:
        raise UserError(f"{campaign.path}: no run named {run!r}; runs: {', '.join(names[:10])}")
    return names.index(run)


def _progress_bar() -> Progress:
    """A ``Progress`` drawn with ``tqdm.auto`` (a widget in Jupyter, text elsewhere)."""
    from tqdm.auto import tqdm

    from harness.execution.execute import Progress

    class Bar(Progress):
        def __init__(self) -> None:
            self._bar: Any = None
            self._stored = 0

        def resumed(self, stored: int, to_fly: int) -> None:
            self._stored = stored

        def start(self, name: str, total: int) -> None:
            self._bar = tqdm(total=total, unit="run", desc=name)
            if self._stored:
                self._bar.set_postfix(stored=self._stored)

        def advance(self, done: int, failed: int) -> None:
            self._bar.update(done)
            self._bar.set_postfix(done=self._bar.n, failed=failed)

        def close(self) -> None:
            if self._bar is not None:
                self._bar.close()

    return Bar()
