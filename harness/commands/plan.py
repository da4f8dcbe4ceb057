"""``harness plan FILE [--json]``: how many runs a campaign expands to, without running."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from harness.campaign import load_campaign
from harness.runner import batches


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="expand a campaign file and show its runs")
    p.add_argument("campaign", type=Path)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--show", type=int, default=5, help="how many runs to list")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    campaign = load_campaign(args.campaign)
    runs = campaign.runs
    n_batches = sum(1 for _ in batches(runs))
    first = [{"run_id": r.run_id(), "name": r.name, "seed": r.seed} for r in runs[: args.show]]
    if args.json:
        print(json.dumps({"campaign": campaign.name, "runs": len(runs), "batches": n_batches,
                          "first": first}))  # fmt: skip
        return 0
    print(f"{campaign.name}: {len(runs)} runs in {n_batches} batches")
    for r in first:
        print(f"  {r['run_id']}  {r['name']}  (seed {r['seed']})")
    if len(runs) > len(first):
        print(f"  ... {len(runs) - len(first)} more")
    return 0
