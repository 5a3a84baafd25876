"""The ``granmix`` command line: a thin layer over the package.

Each subcommand lives in a small function; errors in the user's input print
one line ``granmix: error: ...`` and exit with status 2.
"""

from __future__ import annotations

import argparse
import errno
import json
import logging
import os
import sys

import numpy as np

from granmix._errors import GranmixError
from granmix._table import print_table

__all__ = ["main"]


class UserError(GranmixError):
    """An error in the user's input; printed as one line, exit status 2."""


def _emit(rows, columns, args):
    if getattr(args, "json", False):
        json.dump(rows, sys.stdout, indent=1, default=_json_default)
        print()
    elif getattr(args, "csv", False):
        import csv

        w = csv.DictWriter(sys.stdout, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    else:
        print_table(rows, columns)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


# -- presets / eval ---------------------------------------------------------------
def cmd_presets(args: argparse.Namespace) -> None:
    """``granmix presets``: the parameter sets, with what the paper gives and what was assumed."""
    from granmix.model import presets
    from granmix.model.friction import appendix_tan_phi_ss

    rows = []
    for name in presets.names():
        p = presets.describe(name)
        m = p.material
        rows.append(
            {
                "name": name,
                "units": p.units,
                "e_n": m.e_n,
                "mu": m.mu,
                "nu_c": m.nu_c,
                "tan_phi_ss": m.tan_phi_ss,
                "tan_phi_appendix": appendix_tan_phi_ss(m),
                "a0": m.a0,
                "C_eta": m.C_eta,
                "eta0_star": m.eta0_star,
                "assumed": ",".join(p.assumed) or "-",
                "citation": p.citation,
            }
        )
    cols = [
        "name",
        "units",
        "e_n",
        "mu",
        "nu_c",
        "tan_phi_ss",
        "tan_phi_appendix",
        "a0",
        "C_eta",
        "eta0_star",
        "assumed",
    ]
    _emit(rows, cols + (["citation"] if (args.json or args.csv) else []), args)
    if not (args.json or args.csv):
        print()
        for r in rows:
            print(f"{r['name']}: {r['citation']}")
        print(
            "\ntan_phi_ss: Table 1 values (used); tan_phi_appendix: the appendix formula of Berzi & Jenkins "
            "(dry, above nu_c), for comparison only"
        )


EVAL_COLUMNS = [
    "nu",
    "shear_rate_star",
    "shear_rate",
    "tau_star",
    "tau_qs_star",
    "tau_col_star",
    "tau_l_star",
    "sigma_g_star",
    "T_scaled",
    "regime",
]


PRESSURE_EVAL_COLUMNS = [
    "p_star",
    "p",
    "I",
    "J",
    "shear_rate_star",
    "nu",
    "mu",
    "tau_star",
    "regime",
    "status",
]


def cmd_eval(args: argparse.Namespace) -> None:
    """``granmix eval``: the model for a preset at the given ``nu`` (or particle pressure) and rates, as a table."""
    from granmix.model import steady_shear, steady_shear_star

    m = _material_of(args)
    if args.nu is None:
        _eval_at_pressure(m, args)
        return
    if args.inertial_number is not None or args.viscous_number is not None:
        raise UserError("--inertial-number and --viscous-number go with --pressure or --pressure-star, not --nu")
    nu = np.asarray(args.nu, dtype=float)[:, None]
    if args.shear_rate is not None:
        res = steady_shear(m, nu, np.asarray(args.shear_rate, dtype=float)[None, :])
    else:
        res = steady_shear_star(m, nu, np.asarray(args.shear_rate_star, dtype=float)[None, :])
    df = res.to_frame()
    rows = [{c: (r[c] if c == "regime" else float(r[c])) for c in EVAL_COLUMNS} for _, r in df.iterrows()]
    _emit(rows, EVAL_COLUMNS, args)


def _eval_at_pressure(m, args: argparse.Namespace) -> None:
    """``granmix eval --pressure[-star] P ... --inertial-number I ...``: the pressure-imposed model, grid P x rate."""
    from granmix.model.pressure import steady_shear_at_pressure

    p = np.asarray(args.pressure if args.pressure is not None else args.pressure_star, dtype=float)
    if args.pressure is None:
        p = p * m.stress_scale
    kw = {}
    if args.inertial_number is not None:
        kw["inertial_number"] = np.asarray(args.inertial_number, dtype=float)[None, :]
    elif args.viscous_number is not None:
        kw["viscous_number"] = np.asarray(args.viscous_number, dtype=float)[None, :]
    elif args.shear_rate is not None:
        kw["shear_rate"] = np.asarray(args.shear_rate, dtype=float)[None, :]
    else:
        kw["shear_rate"] = np.asarray(args.shear_rate_star, dtype=float)[None, :] * m.rate_scale
    res = steady_shear_at_pressure(m, p[:, None], **kw)
    df = res.to_frame()
    df["tau_star"] = df["tau"] / m.stress_scale
    rows = [
        {c: (r[c] if c in ("regime", "status") else float(r[c])) for c in PRESSURE_EVAL_COLUMNS}
        for _, r in df.iterrows()
    ]
    _emit(rows, PRESSURE_EVAL_COLUMNS, args)
    bad = int((~res.steady).sum())
    if bad and not (args.json or args.csv):
        print(
            f"\n{bad} point(s) without a steady state on the model's branch (nu, mu NaN): 'below the dense branch' "
            "means the pressure is less than the branch's least at that rate (a dilute gas the model does not "
            "describe); 'above the densest packing' that no packing of spheres carries it",
            file=sys.stderr,
        )


#: ``granmix curves`` kinds: (the swept number, the plotted quantity)
CURVES = {"mu-I": ("I", "mu"), "phi-I": ("I", "nu"), "mu-J": ("J", "mu"), "phi-J": ("J", "nu")}
#: default sweeps of I and J (log-spaced), the range dense granular rheology is quoted over
CURVE_RANGES = {"I": (1e-4, 1.0), "J": (1e-6, 1.0)}
CURVE_COLUMNS = ["p_star", "p", "I", "J", "shear_rate_star", "nu", "mu", "regime", "status"]


def _material_of(args: argparse.Namespace):
    from granmix.model import presets

    m = presets.get(args.preset)
    if args.param:
        changes = {}
        for item in args.param:
            key, sep, val = item.partition("=")
            if not sep:
                raise UserError(f"--param {item!r}: expected NAME=VALUE, e.g. --param a0=0.3")
            try:
                changes[key.strip()] = float(val)
            except ValueError:
                raise UserError(f"--param {item!r}: {val!r} is not a number") from None
        m = m.with_params(**changes)
    return m


def cmd_curves(args: argparse.Namespace) -> None:
    """``granmix curves KIND``: the model's mu(I), phi(I), mu(J) or phi(J) at imposed pressures (table, plot)."""
    from pathlib import Path

    from granmix.model.pressure import steady_shear_at_pressure

    number, quantity = CURVES[args.kind]
    m = _material_of(args)
    if number == "J" and not m.eta0 > 0:
        raise UserError(
            f"{args.kind}: preset {args.preset!r} is dry (eta0 = 0), so J = eta0 gammadot / p is 0; "
            "use mu-I / phi-I, or --param eta0=VALUE"
        )
    lo, hi = args.range if args.range is not None else CURVE_RANGES[number]
    if not (0 < lo < hi) or not all(np.isfinite([lo, hi])):
        raise UserError(f"--range {lo:g} {hi:g}: expected 0 < LOW < HIGH")
    if not 2 <= args.points <= 10000:
        raise UserError(f"--points {args.points}: expected 2 to 10000")
    p = np.asarray(args.pressure if args.pressure is not None else args.pressure_star, dtype=float)
    if not np.all(np.isfinite(p) & (p > 0)):
        raise UserError(f"pressures must be finite and > 0, got {p.tolist()}")
    if args.pressure is None:
        p = p * m.stress_scale
    plot = Path(args.plot) if args.plot else None
    if plot is not None and plot.exists():
        raise UserError(f"--plot {plot}: the file exists; granmix writes a new file and replaces none it did not write")
    grid = np.geomspace(lo, hi, args.points)
    key = {"I": "inertial_number", "J": "viscous_number"}[number]
    res = steady_shear_at_pressure(m, p[:, None], **{key: grid[None, :]})
    df = res.to_frame()
    rows = [{c: (r[c] if c in ("regime", "status") else float(r[c])) for c in CURVE_COLUMNS} for _, r in df.iterrows()]
    _emit(rows, CURVE_COLUMNS, args)
    if plot is not None:
        import shutil

        from granmix._atomic import temporary_sibling
        from granmix.reports.figures import fig_model_curves

        fmt = plot.suffix.lstrip(".").lower() or "png"
        if fmt not in ("png", "svg", "pdf"):
            raise UserError(f"--plot {plot}: expected a .png, .svg or .pdf file")
        fig = fig_model_curves(df, number, quantity, title=f"{args.preset}: {args.kind} at imposed pressure")
        tmp = temporary_sibling(plot)  # a private folder beside the plot: the file appears whole or not at all
        try:
            fig.savefig(tmp / plot.name, dpi=200, bbox_inches="tight", format=fmt)
            (tmp / plot.name).replace(plot)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        if not (args.json or args.csv):
            print(f"\nwrote {plot}", file=sys.stderr)


def _add_output_flags(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--json", action="store_true", help="print JSON records")
    g.add_argument("--csv", action="store_true", help="print CSV")


def build_parser() -> argparse.ArgumentParser:
    """The ``granmix`` argument parser, with every part's subcommands (each ``granmix.cli`` module's ``register``)."""
    ap = argparse.ArgumentParser(
        prog="granmix",
        description="Calibrate and validate the two-phase model of dry and saturated granular flows in steady "
        "simple shear (Vescovi, Marveggio & di Prisco).",
        epilog="Start with: granmix run   (calibrate on the shipped data, validate, write the HTML report)",
    )
    from granmix import __version__

    ap.add_argument("--version", action="version", version=f"granmix {__version__}")
    ap.add_argument("--debug", action="store_true", help="show the full traceback of an error (for bug reports)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines on stderr; warnings and errors only")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("presets", help="list the named parameter sets with their citations")
    _add_output_flags(p)
    p.set_defaults(func=cmd_presets)

    p = sub.add_parser(
        "eval",
        help="evaluate the model on a grid of nu (or particle pressure) x shear rate (or I, J)",
        description="At imposed concentration: --nu with --shear-rate or --shear-rate-star. At imposed particle "
        "pressure: --pressure (Pa) or --pressure-star (p d / k_n) with a rate, --inertial-number or "
        "--viscous-number; nu is then solved on the model's branch (granmix.model.pressure).",
    )
    p.add_argument("--preset", required=True, help="preset name (granmix presets)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--nu", type=float, nargs="+", help="concentrations in (0, 1)")
    g.add_argument("--pressure", type=float, nargs="+", help="particle pressures in Pa (pressure-imposed)")
    g.add_argument("--pressure-star", type=float, nargs="+", help="dimensionless particle pressures p d / k_n")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--shear-rate-star", type=float, nargs="+", help="dimensionless shear rates")
    g.add_argument("--shear-rate", type=float, nargs="+", help="shear rates in 1/s")
    g.add_argument("--inertial-number", type=float, nargs="+", help="I = gammadot d sqrt(rho_p / p) (with a pressure)")
    g.add_argument("--viscous-number", type=float, nargs="+", help="J = eta0 gammadot / p (with a pressure)")
    p.add_argument(
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="change a material parameter of the preset, e.g. --param a0=0.3 --param eta0=1e-2",
    )
    _add_output_flags(p)
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser(
        "curves",
        help="the model's mu(I), phi(I), mu(J) or phi(J) at imposed pressures, as a table and a plot",
        description="The pressure-imposed model (granmix.model.pressure) along I (or J) at each pressure: nu "
        "(phi) and mu = tau / p, the regime and whether the point has a steady state on the model's branch.",
    )
    p.add_argument("kind", choices=sorted(CURVES), help="which curve: mu or phi against I or J")
    p.add_argument("--preset", required=True, help="preset name (granmix presets)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--pressure", type=float, nargs="+", help="particle pressures in Pa")
    g.add_argument("--pressure-star", type=float, nargs="+", help="dimensionless particle pressures p d / k_n")
    p.add_argument(
        "--range",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        help="the sweep of I or J (default 1e-4 to 1 for I, 1e-6 to 1 for J)",
    )
    p.add_argument("--points", type=int, default=41, help="points per curve, log-spaced (default 41)")
    p.add_argument("--param", action="append", metavar="NAME=VALUE", help="change a material parameter of the preset")
    p.add_argument("--plot", metavar="FILE", help="also draw the curves into FILE (.png, .svg or .pdf; a new file)")
    _add_output_flags(p)
    p.set_defaults(func=cmd_curves)

    for register in _extra_commands():
        register(sub)
    for p in sub.choices.values():
        _global_options_after(p)
    return ap


def _global_options_after(parser: argparse.ArgumentParser) -> None:
    """``--quiet`` and ``--debug`` after a subcommand too (``granmix run --quiet``), and after its own
    subcommands (``granmix dem run --quiet``); absent there, the value given before it stands.
    """
    names = {o for a in parser._actions for o in a.option_strings}
    if "--quiet" not in names:
        parser.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    if "--debug" not in names:
        parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for child in a.choices.values():
                _global_options_after(child)


def _extra_commands():
    """Each part's ``register``: its module imports only argparse (the work is imported when a
    command runs), so ``--help`` stays fast.
    """
    from granmix.cli import data, dem, fitting, pipeline, reports, validation

    return [data.register, dem.register, fitting.register, validation.register, reports.register, pipeline.register]


#: a path the user named that cannot be read or written: their error, not a bug
_USER_OS_ERRORS = (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError, FileExistsError)
#: what the machine refuses for a path or a write: a name too long, a full disk or quota, a busy or
#: read-only place, a loop of links, too many open files. Said in one line, never a traceback; the
#: writes are atomic, so nothing half-written is left behind
_ENVIRONMENT_ERRNOS = frozenset(
    getattr(errno, n)
    for n in ("ENAMETOOLONG", "ENOSPC", "EDQUOT", "EBUSY", "EROFS", "ELOOP", "EMFILE", "ENFILE", "ETXTBSY", "EXDEV")
    if hasattr(errno, n)
)


def _is_user_error(exc: BaseException) -> bool:
    """Whether ``exc`` is the user's input or the machine's refusal (one line, exit 2), not a bug."""
    if isinstance(exc, (GranmixError, *_USER_OS_ERRORS)):
        return True
    return isinstance(exc, OSError) and exc.errno in _ENVIRONMENT_ERRNOS


def _user_message(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return str(exc)


def _log_handler(args) -> logging.Handler:
    """Progress and warnings of the library, one line each on stderr (``--quiet``: warnings only)."""
    h = logging.StreamHandler(sys.stderr)
    h.setFormatter(logging.Formatter("%(message)s"))
    logger = logging.getLogger("granmix")
    logger.addHandler(h)
    logger.setLevel(logging.DEBUG if args.debug else logging.WARNING if args.quiet else logging.INFO)
    logger.propagate = False
    return h


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning on the command line: one line ``granmix: warning: ...`` (``--debug``: where it was raised)."""
    print(f"granmix: warning: {' '.join(str(message).split())}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for a user error, one line on stderr)."""
    import warnings

    ap = build_parser()
    args = ap.parse_args(argv)
    logger = logging.getLogger("granmix")
    before = (logger.level, logger.propagate, warnings.showwarning)
    handler = _log_handler(args)
    if not args.debug:  # a warning is one line, as an error is; --debug keeps Python's (file, line, source)
        warnings.showwarning = _show_warning
    try:
        return _run(args)
    finally:  # a library user's logging and warnings are left as they were
        logger.removeHandler(handler)
        logger.setLevel(before[0])
        logger.propagate = before[1]
        warnings.showwarning = before[2]


def _run(args):
    try:
        return args.func(args) or 0
    except BrokenPipeError:  # the reader went away (``granmix ... | head``): what it read was all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        return 0
    except (GranmixError, OSError) as exc:  # the user's input, or the machine's refusal: one line, exit 2
        if args.debug or not _is_user_error(exc):
            raise
        print(f"granmix: error: {' '.join(_user_message(exc).split())}", file=sys.stderr)  # one line
        return 2
    except KeyboardInterrupt:
        print("granmix: interrupted; outputs are written atomically, nothing half-written was left", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
