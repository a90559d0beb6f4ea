"""The accuracy study's report: accuracy.md (tables, costs, the recommended settings as the
numbers give them) and accuracy.csv; `python3 -m dryconv accuracy` runs it all."""

import argparse
import csv
import json
import os
import sys

from dryconv.core.paths import FIGURES
from dryconv.studies.accuracy.compare import analyse, output_label, recommend
from dryconv.studies.accuracy.design import (
    CASES_DIR,
    KNOB_LABEL,
    OUTPUTS,
    PAPER_N,
    REPLICAS,
    STUDY,
    paper_strain,
)
from dryconv.studies.accuracy.plot import plot, pct, setting_text
from dryconv.studies.accuracy.runs import run_all


def write_csv(result, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            [
                "I",
                "knob",
                "setting",
                "reference",
                "strain",
                "wall_s",
                "best_part_wall_s",
                "prepared_wall_s",
                "output",
                "value",
                "err",
                "ref_value",
                "ref_err",
                "sys",
                "stat",
                "paper_err",
                "verdict",
            ]
        )
        for inertial, entry in result.items():
            for knob, points in entry["knobs"].items():
                for p in points:
                    for out in OUTPUTS:
                        c = p["cmp"][out]
                        w.writerow(
                            [
                                f"{inertial:g}",
                                knob,
                                p["setting"],
                                int(p["ref"]),
                                f"{p['strain']:.4g}",
                                f"{p['wall']:.2f}",
                                f"{p['best']:.2f}",
                                f"{p['prep']:.2f}",
                                output_label(out),
                                f"{c['value']:.8g}",
                                f"{c['err']:.4g}",
                                f"{c['ref']:.8g}",
                                f"{c['ref_err']:.4g}",
                                f"{c['sys']:.4g}",
                                f"{c['stat']:.4g}",
                                f"{entry['paper'][out][1]:.4g}",
                                p["verdict"][out],
                            ]
                        )


def cell(p, out):
    c = p["cmp"][out]
    if p["ref"]:
        return f"{c['value']:.4g} ± {c['err']:.2g}"
    mark = {"ok": "", "?": " ?", "!": " **!**"}[p["verdict"][out]]
    return f"{pct(c['sys'], c['ref']):+.2f} ± {pct(c['stat'], c['ref']):.2f} %{mark}"


def write_md(result, cases, rec, path):
    lines = [
        "# What accuracy costs in time",
        "",
        "Written by `make accuracy` (dryconv/studies/accuracy) from the cases in cases/accuracy/ "
        "(run through the case runner, 1 rank each, 2 at a time on 2 cores). Every case: "
        "kappa = 1e-3, rolling and twisting torques, tau = 1 and 100, 2 strain of warm-up "
        "(the prepared state) before the measured production strain; defaults 2000 grains, "
        "50 steps per contact, heat every 10 steps, skin 0.1 d.",
        "",
        "Each cell: systematic error (value - reference) ± the statistical error of the "
        "point and of the reference in quadrature, both in % of the reference value; the "
        "reference row gives the value ± its standard error (block averaging, "
        "Flyvbjerg-Petersen; MSER-5 window, as the runner averages). Marks: none = |sys| "
        "inside the paper protocol's statistical error (5000 grains, 10 strain, last table "
        "row of each I); `?` = outside it but inside twice the noise of the difference "
        "(the ± times the replica calibration factor below): not resolved by these runs; "
        "**!** = larger than both (a resolved systematic error). The strides share one "
        "trajectory, so for them any |sys| beyond the paper's error counts as **!**. Wall "
        "s: the production run's wall time (1 core, another case running on the other "
        "core; the window rows pro rata of the parts' loop times); best-part s: the same "
        "steps at the speed of the case's fastest part, less sensitive to what ran beside "
        "it (the plot's abscissa); prep s: the shared warm-up's.",
        "",
    ]
    for inertial, entry in result.items():
        paper = entry["paper_case"]
        lines += [
            f"## I = {inertial:g}",
            "",
            f"Production strain {STUDY[inertial]['strain']:g} per case (5000 grains: "
            f"{paper_strain(inertial, PAPER_N):g}). Strides: mechanics bit for bit "
            f"identical = {'yes' if entry['stride_identical'] else 'NO'} (mu = "
            + ", ".join(f"{m:.6f}" for m in entry["stride_mu"])
            + "); their heat averages are taken on the reference's window, so their "
            "differences carry no noise: the ± beside them is the noise each would have "
            "alone, not the noise of the difference.",
            "",
        ]
        head = (
            "| knob | setting | wall s | best-part s | prep s | "
            + " | ".join(output_label(o) for o in OUTPUTS)
            + " |"
        )
        lines += [head, "|" + "---|" * (5 + len(OUTPUTS))]
        for knob, points in entry["knobs"].items():
            for p in points:  # in the order of the settings
                tag = " (ref)" if p["ref"] else ""
                lines.append(
                    f"| {knob} | {setting_text(knob, p['setting'])}{tag} | "
                    f"{p['wall']:.0f} | {p['best']:.0f} | {p['prep']:.0f} | "
                    + " | ".join(cell(p, o) for o in OUTPUTS)
                    + " |"
                )
        pv = entry["paper"]
        lines.append(
            f"| paper protocol | {PAPER_N} grains, {paper.strain:.1f} strain | "
            f"{paper.wall:.0f} | {paper.best_wall():.0f} | {paper.prepared_wall:.0f} | "
            + " | ".join(f"± {pct(pv[o][1], pv[o][0]):.2f} %" for o in OUTPUTS)
            + " |"
        )
        lines += [
            "",
            "Calibration of the error bars by chaos replicas of the default case "
            "(2000 grains; the skins give the same statistics with another roundoff, the "
            "seeds another packing): their scatter against the mean block error of one "
            "run. The calibration factor max(1, scatter / block error) multiplies the "
            "noise of the differences in the marks above.",
            "",
            "| output | "
            + " | ".join(ln for ln, _ in REPLICAS)
            + " | replica mean | replica scatter (std) | mean block error | factor |",
            "|" + "---|" * (5 + len(REPLICAS)),
        ]
        for o in OUTPUTS:
            cal = entry["calib"][o]
            lines.append(
                f"| {output_label(o)} | "
                + " | ".join(f"{v:.4g}" for v in cal["values"])
                + f" | {cal['mean']:.4g} | {cal['std']:.2g} | {cal['err']:.2g} | "
                f"{cal['std'] / cal['err']:.2f} |"
            )
        lines += [
            "",
            f"Window rows: wall time of the first strain pro rata of the parts' loop "
            f"times. Lost grains: {entry['lost']}; unsteady cases: "
            f"{', '.join(entry['unsteady']) or 'none'}; summary.json against the "
            f"recomputation: {entry['check']:.1e}.",
            "",
        ]
    core = sum(c.wall for c in cases.values())
    prep = {}
    for c in cases.values():
        prep[c.params["prepared"]] = c.prepared_wall
    lines += [
        "## Cost of the study",
        "",
        f"{len(cases)} cases, {len(prep)} prepared states: {core:.0f} s of production and "
        f"{sum(prep.values()):.0f} s of warm-up, {core + sum(prep.values()):.0f} core-s "
        "in all.",
    ]
    history = os.path.join(CASES_DIR, "study_runs.json")
    if os.path.exists(history):
        runs = [r for r in json.load(open(history)) if r["ran"]]
        lines.append(
            "Invocations that ran cases: "
            + "; ".join(f"{r['date']}: {r['ran']} case(s), {r['wall_s']:.0f} s wall" for r in runs)
            + "."
        )
    lines += [
        "",
        "## Each setting, over both I and all outputs",
        "",
        "Largest |sys| in units of the paper protocol's statistical error, and the count "
        "of `?` (unresolved) and **!** (resolved) marks; a setting is inside everywhere "
        "when it has neither. The reference of each knob is inside by definition.",
        "",
    ]
    for knob, r in rec.items():
        rows = "; ".join(
            f"{x['setting']:g}: {x['ratio']:.2f}, {x['unresolved']} ?, "
            f"{x['bad']} !{' (inside everywhere)' if x['all_ok'] else ''}"
            for x in r["rows"]
        )
        lines.append(f"- {KNOB_LABEL[knob]}: {rows}.")
    lines += ["", recommended_text(rec), ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def recommended_text(rec):
    """The recommended setting of each knob, as recommend() found it: the words follow the
    numbers (interpretation is left to the reader and to docs/accuracy.md)."""
    lines = [
        "## Recommended settings (computed)",
        "",
        "The cheapest setting of each knob whose outputs are all inside the paper "
        "protocol's error at every I (failing that, with no resolved error), and its "
        "worst |sys| in units of that error.",
        "",
    ]
    for knob, r in rec.items():
        best = r["best"]
        if best is None:
            lines.append(f"- {KNOB_LABEL[knob]}: no setting without a resolved error.")
            continue
        how = (
            "inside everywhere"
            if best["all_ok"]
            else f"{best['unresolved']} unresolved, none resolved"
        )
        lines.append(
            f"- {KNOB_LABEL[knob]}: {best['setting']:g} ({how}; worst |sys| = "
            f"{best['ratio']:.2f} paper errors; {best['wall']:.0f} s of production)."
        )
    return "\n".join(lines)


def report():
    result, cases = analyse()
    rec = recommend(result)
    os.makedirs(FIGURES, exist_ok=True)
    write_csv(result, os.path.join(FIGURES, "accuracy.csv"))
    write_md(result, cases, rec, os.path.join(FIGURES, "accuracy.md"))
    plot(os.path.join(FIGURES, "accuracy.csv"), os.path.join(FIGURES, "accuracy.png"))
    print(f"accuracy: wrote {FIGURES}/accuracy.md, .csv, .png")


def main(argv):
    ap = argparse.ArgumentParser(
        prog="python3 -m dryconv accuracy", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once (at most 2 cores)")
    ap.add_argument("--no-run", action="store_true", help="only redraw from the finished cases")
    ap.add_argument(
        "--plot-only",
        action="store_true",
        help="only redraw accuracy.png from the committed accuracy.csv",
    )
    a = ap.parse_args(argv)
    if a.plot_only:
        plot(os.path.join(FIGURES, "accuracy.csv"), os.path.join(FIGURES, "accuracy.png"))
        print(f"accuracy: wrote {FIGURES}/accuracy.png from accuracy.csv")
        return 0
    os.makedirs(CASES_DIR, exist_ok=True)
    failed = [] if a.no_run else run_all(a.jobs)
    if failed:
        print(
            f"accuracy: some cases failed (see {CASES_DIR}/logs/); run again to resume them",
            file=sys.stderr,
        )
        return 1
    report()
    return 0
