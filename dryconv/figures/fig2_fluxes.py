"""Figure 2 of Rognon & Einav, PRL 105, 218301 (2010), from our cases.

Reads every finished case with thermal numbers under cases/ (summary.json, key "heat") and
writes postprocess/figures/fig2.png:
  top:    q_cond (open symbols) and q_conv of Eq. (1) (filled) against tau, one colour per I,
          with q_conv of Eq. (3) as lines; the paper's trends q_cond = 0.1 q_s and
          q_conv = 1e-2 q_s tau as dashed reference lines;
  bottom: q_conv / (q_conv + q_cond) against tau.
Error bars are the block-averaged standard errors of summary.json; where several seeds of the
same (I, N) exist (`make campaign CAMPAIGN_SEEDS="1 2 3"`), each point is their mean with the
larger of their scatter and their combined block errors (stats.replica_mean).

It also writes postprocess/figures/fig2_trends.md, the paper's statements measured per I
(trends(): q_cond's range, q_conv / tau and Nu / tau at tau >= 100, the tau where convection
overtakes conduction and where q_conv passes q_s, Eq. (1) against Eq. (3)).

Usage: /usr/bin/python3 postprocess/fig2_fluxes.py [CASES_DIR [OUT_DIR]] [--force]
"""

import os
import sys

import matplotlib

matplotlib.use("agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dryconv.figures.staleness import figure_arguments  # noqa: E402
from dryconv.read.cases import finished_summaries  # noqa: E402
from dryconv.read.stats import replica_mean  # noqa: E402

MARKERS = {3e-3: "D", 1e-2: "^", 3e-2: "o", 1e-1: "s"}


FLUXES = ("q_cond", "q_conv", "q_conv_eq3")


def load(cases_dir):
    """{(I, N): [heat entries sorted by tau]} over all finished cases with thermal numbers;
    the seeds of one (I, N, tau) merged into one entry (merge_replicas)."""
    by_point = {}
    for s in finished_summaries(cases_dir):
        for h in s.get("heat", []):
            by_point.setdefault((s["I"], s["N"], h["tau"]), []).append(h)
    by_i = {}
    for (i, n, _), replicas in by_point.items():
        by_i.setdefault((i, n), []).append(merge_replicas(replicas))
    for entries in by_i.values():
        entries.sort(key=lambda h: h["tau"])
    return by_i


def merge_replicas(replicas):
    """One heat entry from the entries of several seeds (one seed: itself)."""
    merged = {"tau": replicas[0]["tau"], "replicas": len(replicas)}
    for key in FLUXES:
        merged[key], merged[key + "_err"], _ = replica_mean(
            [h[key] for h in replicas], [h[key + "_err"] for h in replicas])
    return merged


def plot(by_i, path):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(5.5, 7), sharex=True)
    taus_all = []
    for n, ((i, grains), entries) in enumerate(sorted(by_i.items())):
        color = f"C{n}"
        marker = MARKERS.get(i, "o")
        tau = np.array([h["tau"] for h in entries])
        taus_all += list(tau)
        get = lambda key: np.array([h[key] for h in entries])  # noqa: E731
        top.errorbar(tau, get("q_cond"), yerr=get("q_cond_err"), ls="none", marker=marker,
                     mfc="white", color=color, capsize=2)
        seeds = max(h["replicas"] for h in entries)
        top.errorbar(tau, get("q_conv"), yerr=get("q_conv_err"), ls="none", marker=marker,
                     color=color, capsize=2,
                     label=f"I = {i:g}, N = {grains}" + (f", {seeds} seeds" if seeds > 1 else ""))
        positive = get("q_conv_eq3") > 0
        top.plot(tau[positive], get("q_conv_eq3")[positive], "-", color=color, lw=1)
        total = get("q_conv") + get("q_cond")
        ratio = get("q_conv") / total
        ratio_err = np.hypot(get("q_conv_err") * get("q_cond"),
                             get("q_cond_err") * get("q_conv")) / total**2
        bottom.errorbar(tau, ratio, yerr=ratio_err, marker=marker, color=color, capsize=2)
    grid = np.logspace(np.log10(min(taus_all)), np.log10(max(taus_all)), 20)
    top.plot(grid, 0.1 * np.ones_like(grid), "k--", lw=0.8, label="paper: q_cond = 0.1 q_s")
    top.plot(grid, 1e-2 * grid, "k:", lw=0.8, label="paper: q_conv = 1e-2 q_s tau")
    top.set_xscale("log")
    top.set_yscale("log")
    top.set_ylabel("flux / q_s  (open: conduction, filled: convection)")
    top.legend(fontsize=7)
    bottom.set_xscale("log")
    bottom.set_xlabel("thermal number tau")
    bottom.set_ylabel("q_conv / q_tot")
    bottom.set_ylim(-0.05, 1.05)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def crossing(tau, y, level):
    """The tau where y first rises through `level`, interpolated in log tau - log y between
    the two points around it (None if it never does)."""
    for k in range(1, len(tau)):
        if y[k - 1] < level <= y[k] and y[k - 1] > 0:
            f = (np.log(level) - np.log(y[k - 1])) / (np.log(y[k]) - np.log(y[k - 1]))
            return float(np.exp(np.log(tau[k - 1]) + f * (np.log(tau[k]) - np.log(tau[k - 1]))))
    return None


LARGE_TAU = 100.0   # where q_conv is linear in tau (the paper's "q_conv = 1e-2 q_s tau")


def trends(by_i):
    """Markdown table of the paper's statements, one row per (I, N)."""
    rows = ["| I | seeds | q_cond / q_s | q_conv / (q_s tau), tau >= 100 | Nu / tau, tau >= 100 | "
            "q_conv = q_cond at tau = | q_conv > q_s above tau = | Eq. (1) = Eq. (3) within "
            "2 errors |", "|---|---|---|---|---|---|---|---|"]
    for (i, grains), entries in sorted(by_i.items()):
        get = lambda key: np.array([h[key] for h in entries])  # noqa: E731
        tau, cond, conv = get("tau"), get("q_cond"), get("q_conv")
        large = tau >= LARGE_TAU
        slope = conv[large] / tau[large]
        slope_err = get("q_conv_err")[large] / tau[large]
        nu = slope / cond[large]
        agree = np.abs(conv - get("q_conv_eq3")) <= 2 * np.hypot(get("q_conv_err"),
                                                                  get("q_conv_eq3_err"))
        over = crossing(tau, conv / cond, 1.0)
        above = crossing(tau, conv, 1.0)
        fmt = lambda v: "-" if v is None else f"{v:.0f}"  # noqa: E731
        rows.append(f"| {i:g} | {max(h['replicas'] for h in entries)} | "
                    f"{cond.min():.3f}-{cond.max():.3f} | "
                    f"{slope.mean():.2e} +/- {slope_err.mean():.1e} | {nu.mean():.3f} | "
                    f"{fmt(over)} | {fmt(above)} | {agree.sum()} of {len(tau)} |")
    return "\n".join(rows) + "\n"


def main(argv):
    dirs = figure_arguments(argv, "fig2",
                            lambda out: [os.path.join(out, "fig2.png"),
                                         os.path.join(out, "fig2_trends.md")],
                            os.path.abspath(__file__))
    if dirs is None:
        return 0
    cases_dir, out_dir = dirs
    path = os.path.join(out_dir, "fig2.png")
    by_i = load(cases_dir)
    if not by_i:
        print(f"fig2_fluxes: no finished case with thermal numbers under {cases_dir}; run "
              "`make case tau=...` first", file=sys.stderr)
        return 1
    os.makedirs(out_dir, exist_ok=True)
    plot(by_i, path)
    with open(os.path.join(out_dir, "fig2_trends.md"), "w") as f:
        f.write("Measured from the cases of Fig. 2 (postprocess/fig2_fluxes.py trends(); several "
                "seeds merged by stats.replica_mean). q_conv / (q_s tau): the mean over tau >= "
                "100 with the mean error.\n\n" + trends(by_i))
    print(f"fig2_fluxes: wrote {path} and fig2_trends.md ({sum(len(v) for v in by_i.values())} points, "
          f"I = {', '.join(f'{i:g}' for i, _ in sorted(by_i))})")
    return 0
