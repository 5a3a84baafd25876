"""``granmix pipeline list|run|check``: the build steps from the campaigns to every shipped number.

They work in a source checkout (a clone installed with ``pip install -e .``): they read the
campaigns and write the shipped datasets, ``docs/`` and the README.
"""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``pipeline`` subcommand and its ``list``, ``run`` and ``check`` to ``sub``."""
    p = sub.add_parser(
        "pipeline",
        help="rebuild the shipped data, docs and README from the campaigns (in a source checkout)",
        description="The declared build steps (granmix.pipeline.steps), each with its inputs, outputs and check.",
    )
    steps = p.add_subparsers(dest="pipeline_command", required=True)
    q = steps.add_parser("list", help="the steps in order, with whether each is up to date")
    q.set_defaults(func=cmd_list)
    q = steps.add_parser("run", help="run the steps whose inputs changed")
    q.add_argument("--step", help="run this step only (whether or not its inputs changed)")
    q.add_argument("--force", action="store_true", help="run every step, changed or not")
    q.set_defaults(func=cmd_run)
    q = steps.add_parser("check", help="rebuild into a temporary place and compare; exit 1 on a difference")
    q.add_argument("--step", help="check this step only (default: every step)")
    q.set_defaults(func=cmd_check)


def cmd_list(args: argparse.Namespace) -> int:
    """Print each step, whether it is up to date, and what it builds."""
    from granmix._repository import require_checkout
    from granmix.pipeline import status

    root = require_checkout()
    for step, fresh in status(root):
        print(f"{step.name:11s} {'up to date' if fresh else 'to run':10s}  {step.doc}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """Run the steps whose inputs changed, or the one named."""
    from granmix.pipeline import run

    ran = run(step=args.step, force=args.force)
    print(f"[pipeline] ran {len(ran)} step(s){': ' + ', '.join(ran) if ran else ''}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """Rebuild and compare: exit 1, naming each difference, when the committed files are not what the
    inputs give.
    """
    from granmix.pipeline import check

    diffs = check(step=args.step)
    for d in diffs:
        print(d)
    print(f"[pipeline] {len(diffs)} difference(s) between the rebuild and the committed files")
    return 1 if diffs else 0
