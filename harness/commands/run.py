"""``harness run FILE.yaml [--out DIR]``: fly a campaign into a results store."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from harness.commands._resume import Answer, CampaignFile

EXIT_ALL_FAILED = 1  # every run of the campaign failed (an error, not a result)

FLIGHTGEAR_HELP = (
    "stream the one JSBSim run to FlightGear, paced at real time "
    "(fgfs --fdm=null --native-fdm=socket,in,60,,PORT,udp)"
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="fly every run of a campaign file")
    p.add_argument("campaign", type=Path, help="campaign YAML file")
    p.add_argument("--out", type=Path, help="results directory (default: out/<campaign name>)")
    p.add_argument("--workers", type=int, default=0, help="local processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="Dask scheduler address, or local:N")
    p.add_argument("--fresh", action="store_true", help="discard stored results and start over")
    p.add_argument("--yes", action="store_true", help="run even if above the file's max_runs")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--flightgear", metavar="HOST:PORT", help=FLIGHTGEAR_HELP)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from harness.commands import _resume
    from harness.commands._typed import tell_activate

    file = _resume.CampaignFile(args.campaign)  # what the answer is remembered under
    answer = _resume.replay(args, file)  # the same command after it finished: nothing to fly
    if answer is None:
        answer = fly(args, file)
    else:
        replayed(answer, args.quiet)
    if answer.error:
        print(answer.error, file=sys.stderr)
        return EXIT_ALL_FAILED
    tell_activate()
    return 0


def fly(args: argparse.Namespace, file: CampaignFile) -> Answer:
    """Load and validate the campaign (``file``, as read before), fly what its store
    lacks and print the summary; the answer is remembered for the next run of the same
    command."""
    from harness.commands import _resume
    from harness.commands._warm import early_workers

    guess = _resume.out_dir(args, file) if file.text is not None else None
    with early_workers(args, file, guess) as started:  # warming up from now on
        from harness import api
        from harness.commands._compile import NOTE, kernels_compiled
        from harness.commands._disk import recordings_warning
        from harness.commands._flightgear import live_view, stream_stored_run
        from harness.commands._progress import Bar
        from harness.outputs.summary import summary_lines

        campaign = api.load_campaign(args.campaign, yes=args.yes)
        # Checked and resolved before anything is written; a viewing option, never a result.
        view = live_view(campaign, args.flightgear) if args.flightgear else None
        out = args.out or Path("out") / campaign.name
        warning = recordings_warning(campaign, out)
        if warning:
            print(warning, file=sys.stderr)
        bar = None if args.quiet else Bar()
        if not kernels_compiled():
            print(NOTE, file=sys.stderr, flush=True)
        from harness.execution.execute import Options, run_campaign
        from harness.outputs.recording_policy import RECORDER

        if out != guess or campaign.keys.plugins:
            started = None  # another folder, or code the early workers do not know
        options = Options(
            out,
            workers=args.workers,
            dask=args.dask,
            fresh=args.fresh,
            yes=args.yes,
            progress=bar,
            recorder=RECORDER,
            started=started,
        )
        table = run_campaign(campaign, options)  # what ``api.run`` does, on these workers
    error = None
    if not table.empty and (table["status"] == "failed").all():
        first = str(table["reason"].iloc[0]) if "reason" in table else ""
        error = f"error: every run failed ({len(table)} of {len(table)}); the first: {first}"
    answer = _resume.Answer(campaign.name, len(table), warning, summary_lines(table, out), error)
    print("\n".join(answer.lines))
    if view is not None and not table.empty:
        print(f"streaming the run to FlightGear at {view.host}:{view.port}, at real time")
        stream_stored_run(view, out, str(table["run_id"].iloc[0]))
    _resume.remember(args, file.text, out, campaign.keys.plugins, answer)
    return answer


def replayed(answer: Answer, quiet: bool) -> None:
    """Print what the full path prints when it finds nothing to fly: the disk warning,
    the resume line and an empty bar (without ``--quiet``), the summary."""
    if answer.warning:
        print(answer.warning, file=sys.stderr)
    if not quiet:
        from harness.commands._bar import open_bar, tell_resumed

        if answer.stored:
            tell_resumed(answer.stored, 0)
        open_bar(answer.name, 0).close()
    print("\n".join(answer.lines))
