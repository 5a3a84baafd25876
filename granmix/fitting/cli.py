"""``granmix calibrate CONFIG``."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``calibrate`` subcommand to ``sub``."""
    p = sub.add_parser("calibrate", help="calibrate a0 and C_eta (least squares + posterior) from a YAML config")
    p.add_argument(
        "config",
        nargs="?",
        default=None,
        help="YAML config, or a shipped one by name: default, friction, boyer-newtonian (default: default)",
    )
    p.add_argument("--out", default="results/default", help="results folder (with --resume: that folder)")
    p.add_argument("--no-sampling", action="store_true", help="least squares only")
    p.add_argument(
        "--until-converged",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="extend the chain until N > 50 tau and tau has settled (the config's choice by default); "
        "--no-until-converged runs exactly --steps",
    )
    p.add_argument("--steps", type=int, default=None, help="chain steps before any extension (config: sampling.steps)")
    p.add_argument("--seed", type=int, default=None, help="random seed of the sampler (config: sampling.seed)")
    p.add_argument(
        "--pool",
        choices=["none", "processes", "mpi"],
        default=None,
        help="parallel log-probability (default none: the vectorised sampler is faster at this problem size)",
    )
    p.add_argument(
        "--force", action="store_true", help="replace --out even if granmix did not write it (default: refuse)"
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="RESULTS",
        help="continue the chain of a results folder (its own config; pass a larger --steps to extend it)",
    )
    p.add_argument(
        "--prior-sensitivity",
        action="store_true",
        help="sample again with each physical parameter's prior widened tenfold and report how far it moves",
    )
    p.add_argument("--json", action="store_true", help="print the results path, summary and posterior as JSON")
    p.set_defaults(func=cmd_calibrate)


def overrides_from(args: argparse.Namespace) -> dict:
    """The sampling options given on the command line, as overrides of the config's ``sampling``."""
    o = {}
    if args.until_converged is not None:
        o["until_converged"] = bool(args.until_converged)
    if args.steps is not None:
        o["steps"] = args.steps
    if args.seed is not None:
        o["seed"] = args.seed
    if args.pool is not None:
        o["pool"] = None if args.pool == "none" else args.pool
    return o


def cmd_calibrate(args: argparse.Namespace) -> int:
    """``granmix calibrate``: run a config, write a results folder, print the headlines."""
    from granmix.fitting import calibrate, load_results
    from granmix.fitting.summary import summary_lines

    path = calibrate(
        args.config,
        out=args.out,
        sample=not args.no_sampling,
        overrides=overrides_from(args),
        force=args.force,
        prior_sensitivity=args.prior_sensitivity,
        resume=args.resume,
        progress=not getattr(args, "quiet", False),
    )
    res = load_results(path)
    import pandas as pd

    lines = summary_lines(res, pd.DataFrame())
    if args.json:
        import json

        ident = [] if res.identifiability is None else json.loads(res.identifiability.to_json(orient="records"))
        print(json.dumps({"results": str(path), "summary": lines, "best": res.best, "posterior": ident}, indent=1))
        return 0
    for ln in lines:
        print(ln)
    print(f"results: {path}")
    return 0
