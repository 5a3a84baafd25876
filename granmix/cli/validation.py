"""``granmix validate RESULTS``: score a results folder by regime.

Like every part's ``cli`` module, this is the command-line layer (above ``reports``), so it may
read the results folder through ``granmix.fitting``; the validation library itself does not.
"""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``validate`` subcommand to ``sub``."""
    p = sub.add_parser("validate", help="score a results folder by regime")
    p.add_argument("results", help="a results folder written by granmix calibrate or run")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--json", action="store_true", help="print the scores as JSON records")
    g.add_argument("--csv", action="store_true", help="print the scores as CSV")
    p.set_defaults(func=cmd_validate)


def cmd_validate(args: argparse.Namespace) -> int:
    """``granmix validate RESULTS``: score the model regime by regime and write the scores into RESULTS."""
    from granmix.fitting import load_results
    from granmix.validation.scoring import validate_results

    scores = validate_results(load_results(args.results), args.results).scores
    if args.json:
        print(scores.to_json(orient="records", indent=1))
    elif args.csv:
        print(scores.to_csv(index=False), end="")
    else:
        print(scores.to_string(index=False))
    return 0
