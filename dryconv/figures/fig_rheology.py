"""Rheology of the sheared cell: mu(I), nu(I) and z(I), with and without contact torques.

Reads every finished case under cases/ (cases/*/summary.json) and writes
  postprocess/figures/rheology.png   mu and nu against I (error bars: standard errors)
  postprocess/figures/rheology.md    the table of every point (Markdown)
  postprocess/figures/rheology.csv   the same, for numpy/pandas
The reference curve is the mu(I) law of Jop, Forterre & Pouliquen, Nature 441, 727 (2006) for
glass beads: mu = mu_s + (mu_2 - mu_s) / (I_0 / I + 1), mu_s = 0.38, mu_2 = 0.64, I_0 = 0.279.

Usage: python3 -m dryconv rheology [CASES_DIR [OUT_DIR]] [--force]
"""

import os
import sys

import matplotlib

matplotlib.use("agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dryconv.figures.staleness import figure_arguments  # noqa: E402
from dryconv.read.cases import finished_summaries  # noqa: E402

JOP = dict(mu_s=0.38, mu_2=0.64, i_0=0.279)
COLUMNS = (
    "torques",
    "kappa",
    "N",
    "servo_mass",
    "I",
    "strain_avg",
    "mu",
    "mu_err",
    "nu",
    "nu_err",
    "z",
    "z_err",
    "sigma_yy_rel_std",
    "profile_slope_rel",
    "profile_slope_rel_err",
)


def load(cases_dir):
    rows = []
    for s in finished_summaries(cases_dir):
        if s.get("tau") or not s.get("steady", False):
            continue
        s.setdefault("torques", "none")  # summaries written before torques existed
        s.setdefault("servo_mass", None)
        rows.append(s)
    rows.sort(key=lambda s: (s["torques"], s["kappa"], s["N"], str(s["servo_mass"]), s["I"]))
    return rows


def jop_mu(i):
    return JOP["mu_s"] + (JOP["mu_2"] - JOP["mu_s"]) / (JOP["i_0"] / i + 1.0)


def write_tables(rows, out_dir):
    md = [
        "| torques | kappa | N | M | I | strain window | mu | nu | z | sigma_yy std | "
        "slope / imposed |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    csv = [",".join(COLUMNS)]
    for s in rows:
        md.append(
            f"| {s['torques']} | {s['kappa']:g} | {s['N']} | {s['servo_mass']} | "
            f"{s['I']:g} | "
            f"{s['strain_avg'][0]:.1f}-{s['strain_avg'][1]:.1f} | "
            f"{s['mu']:.4f} +/- {s['mu_err']:.4f} | {s['nu']:.4f} +/- {s['nu_err']:.4f} | "
            f"{s['z']:.3f} +/- {s['z_err']:.3f} | {100 * s['sigma_yy_rel_std']:.2f} % | "
            f"{s['profile_slope_rel']:.3f} +/- {s['profile_slope_rel_err']:.3f} |"
        )
        values = [s[c] if c != "strain_avg" else f"{s[c][0]:.3f}-{s[c][1]:.3f}" for c in COLUMNS]
        csv.append(",".join(str(v) for v in values))
    with open(os.path.join(out_dir, "rheology.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(out_dir, "rheology.csv"), "w") as f:
        f.write("\n".join(csv) + "\n")
    return "\n".join(md)


def plot(rows, path):
    fig, (ax_mu, ax_nu) = plt.subplots(1, 2, figsize=(9, 3.6))
    styles = {
        "none": ("o", "C0", "no torques"),
        "rolling": ("s", "C2", "rolling"),
        "rolling_twisting": ("D", "C1", "rolling + twisting"),
    }
    groups = {}
    for s in rows:
        groups.setdefault((s["torques"], s["kappa"], s["N"], s["servo_mass"]), []).append(s)
    for (torques, kappa, n, mass), group in groups.items():
        marker, color, label = styles[torques]
        filled = kappa == 1e-3
        label = f"{label}, kappa = {kappa:g}, N = {n}" + (f", M = {mass:g}" if mass else "")
        i = np.array([s["I"] for s in group])
        for ax, key in ((ax_mu, "mu"), (ax_nu, "nu")):
            ax.errorbar(
                i,
                [s[key] for s in group],
                yerr=[s[key + "_err"] for s in group],
                marker=marker,
                color=color,
                mfc=color if filled else "white",
                ls="-" if filled else "none",
                capsize=2,
                label=label,
            )
    grid = np.logspace(-3, -0.8, 50)
    ax_mu.plot(grid, jop_mu(grid), "k--", lw=1, label="Jop et al. 2006 (glass beads)")
    for ax, name in ((ax_mu, "mu = sigma_xy / sigma_yy"), (ax_nu, "solid fraction nu")):
        ax.set_xscale("log")
        ax.set_xlabel("inertial number I")
        ax.set_ylabel(name)
    ax_mu.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv):
    dirs = figure_arguments(
        argv, "rheology", lambda out: [os.path.join(out, "rheology.png")], os.path.abspath(__file__)
    )
    if dirs is None:
        return 0
    cases_dir, out_dir = dirs
    rows = load(cases_dir)
    if not rows:
        print(
            f"fig_rheology: no finished mechanical case under {cases_dir}; run `make case` "
            "or `make rheology` first",
            file=sys.stderr,
        )
        return 1
    os.makedirs(out_dir, exist_ok=True)
    print(write_tables(rows, out_dir))
    plot(rows, os.path.join(out_dir, "rheology.png"))
    print(f"fig_rheology: wrote {os.path.join(out_dir, 'rheology.png')}")
    return 0
