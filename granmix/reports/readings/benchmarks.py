"""Write the README's benchmark sentences from the benchmarks' recorded measurements.

``python granmix.reports.readings.benchmarks --docs README.md`` replaces the blocks ``bench-blocks``,
``bench-temperature`` and ``bench-main-job`` with sentences whose every number comes from
``benchmarks/results/bench_blocks.json``, ``bench_temperature.json`` and ``bench_main_job.json`` (written by
``python benchmarks/bench_X.py --record``). Without ``--docs`` it prints them. A benchmark run
again with ``--record`` and this script run again keep the README to the last measurement;
``tests/test_docs_readings.py`` fails when the README says something the files do not.
"""

from __future__ import annotations

import json

from granmix._repository import ROOT

#: where ``benchmarks/bench_X.py --record`` writes its measurements
RESULTS = ROOT / "benchmarks" / "results"


def _record(name: str) -> dict:
    path = RESULTS / f"{name}.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise SystemExit(f"{path}: no recorded measurement; run python benchmarks/{name}.py --record") from None


def _int(n: int) -> str:
    """``20000`` as ``20 000``, the README's way of writing large counts."""
    return f"{n:,}".replace(",", " ")


def _where(rec: dict) -> str:
    m = rec["machine"]
    return f"measured {m['date']} on {m['cores']} cores, load average {m['load_average_1min']:.1f} when it began"


def blocks_text() -> str:
    """The block-sampling sentence: the longest autocorrelation time each way, cost and gain per config."""
    rec = _record("bench_blocks")
    r = rec["results"]
    parts, costs, gains = [], [], []
    for name, c in r["configs"].items():
        j, b = c["joint"], c["independent"]
        label = "the default config" if name == "default" else f"the `{name}` config"
        parts.append(f"{b['max_tau_steps']:.0f} steps in blocks against {j['max_tau_steps']:.0f} joint on {label}")
        costs.append(b["seconds"] / j["seconds"])
        gains.append(c["gain"])
    met = all(g >= r["target_gain"] for g in gains)
    return (
        "The stretch move slows with the dimension it moves in. The longest autocorrelation time is "
        + ", and ".join(parts)
        + f". The run in blocks took {' and '.join(f'{x:.1f}' for x in costs)} times the joint run's wall time "
        + "(the two share one machine and its load), so blocks give "
        + " and ".join(f"{g:.1f}" for g in gains)
        + f" times the effective samples per second of the worst-mixing parameter (target {r['target_gain']:g}: "
        + ("met" if met else "NOT met")
        + f"; `{rec['command']}`, {_int(r['steps'])} steps each way, {_where(rec)})."
    )


def temperature_text() -> str:
    """The eq (27) solver sentence: agreement with the brentq reference and the speed-up over it."""
    rec = _record("bench_temperature")
    r = rec["results"]
    return (
        "A monotone Newton iteration on all points at once agrees with a per-point `brentq` on the "
        f"unreduced equation to {r['max_relative_difference_T']:.0e} in `T` (largest relative difference over "
        f"{_int(r['baseline_points'])} points), and evaluates {_int(r['points'])} points with the full stress "
        "decomposition "
        f"{r['speed_up']:.0f} times faster than that loop: {r['vectorised_points_per_s'] / 1e6:.1f} million against "
        f"{_int(int(round(r['brentq_points_per_s'], -2)))} points per second (target {r['target_speed_up']} times; "
        f"`{rec['command']}`, {_where(rec)})."
    )


def main_text() -> str:
    """The main job's sentence: each command's wall time now and at the baseline commit, the effective
    samples per second, the posterior's agreement, and each target met or not.
    """
    rec = _record("bench_main_job")
    r = rec["results"]
    old, new = r["baseline_result"], r["new_result"]
    t_old, t_new, targets = old["seconds"], new["seconds"], r["targets_s"]

    def met(ok: bool) -> str:
        return "met" if ok else "NOT met"

    parts = [
        f"`granmix {k}` {t_new[k]:.1f} s against {t_old[k]:.1f} s ({t_old[k] / t_new[k]:.1f} times faster; "
        f"target under {targets[k]:g} s: {met(t_new[k] < targets[k])})"
        for k in ("run", "calibrate", "compare", "report")
    ]
    gain, worst = r["effective_samples_gain"], r["worst_agreement_sd"]
    return (
        "Run time, this tree against commit "
        + f"`{r['baseline']}` (the sampler and report before the sampling core of `granmix.stats.ensemble`), "
        + "one after the other on the shipped data: "
        + "; ".join(parts)
        + f". With `--svg` the report took {t_new['report_with_svg']:.1f} s. The default posterior's effective "
        f"samples per second were {new['effective_samples_per_s']:.0f} against {old['effective_samples_per_s']:.0f} "
        f"({gain:.0f} times; target {r['target_ess_gain']:g}: {met(gain >= r['target_ess_gain'])}), and its "
        f"medians and 94 % HDI ends moved by at most {worst:.2f} posterior sd (target {r['agreement_target_sd']:g}: "
        f"{met(worst <= r['agreement_target_sd'])}). The targets are for idle cores (`{rec['command']}`, "
        f"{_where(rec)})."
    )


#: the blocks of ``README.md`` this module writes: marker name -> the function making its Markdown
README_BLOCKS = {"bench-blocks": blocks_text, "bench-temperature": temperature_text, "bench-main-job": main_text}
