"""Hard cases, run long, checked for numerical health: `make soak` runs this.

    /usr/bin/python3 tools/soak.py [--N 1000] [--strain 5] [--cases-dir cases/soak] [--only NAME]

The cases (issue "hard cases stay numerically stable"): nearly collisional flow (I = 0.1),
stiff heat (tau = 1e-3, 1e-2), very slow heat (tau = 1e5), soft grains (kappa = 1e-2, large
overlaps), stiff grains (kappa = 1e-5, small steps) and strongly polydisperse grains (+/- 40 %).
Each runs through cases/run_case.py with its energy budget booked (--energy-budget) and is
judged by check() against stated tolerances; the
table goes to postprocess/figures/soak.md. tests/python/test_hard_cases.py runs the same cases,
short and small, with the same check.
"""

import argparse
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "cases"))
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
import energy_budget  # noqa: E402
import run_case  # noqa: E402
from heat_summary import read_fluxes  # noqa: E402
from mechanics_summary import read_timeseries  # noqa: E402
from stats import block_standard_error  # noqa: E402

# name: (what it stresses, run_case arguments)
CASES = {
    "collisional": ("I = 0.1, nearly collisional", ["--I=0.1", "--tau=1 100"]),
    "stiff_heat": ("tau = 1e-3 and 1e-2: thermal time below the step",
                   ["--I=1e-2", "--tau=1e-3 1e-2"]),
    "slow_heat": ("tau = 1e5: heat barely conducts", ["--I=1e-2", "--tau=1e5"]),
    "soft": ("kappa = 1e-2: soft grains, large overlaps", ["--I=1e-2", "--kappa=1e-2",
                                                           "--tau=1 100"]),
    "stiff": ("kappa = 1e-5: stiff grains, small steps", ["--I=0.1", "--kappa=1e-5",
                                                          "--tau=1 100"]),
    "polydisperse": ("d +/- 40 %", ["--I=1e-2", "--polydispersity=0.4", "--tau=1 100"]),
}

# Tolerances, all stated here and in the README.
SIGMA_MEAN_TOL = 0.01      # |<sigma_yy> - 1| beyond 3 errors and this: the servo drifts
SIGMA_STD_MAX = 0.05       # relative std of sigma_yy above this at 1000 grains: the servo
SIGMA_STD_GRAINS = 1000    # rings (the stress is a mean over the grains: scaled as N^-1/2)
HEIGHT_DRIFT_MAX = 0.02    # change of H across the run from a linear fit, relative to <H>
BUDGET_MAX = 1e-9          # drift of the heat budget within a part, over c N G H
# Fields that conduct (tau <= 1) stay close to the imposed profile: STD(T~) is the contact
# network's own scatter, 0.15-0.35 G d in the paper campaign; above 1 G d something is wrong.
# (Any |theta| > 100 G H stops the run in the heat fix itself; slow fields are only advected.)
THETA_STD_MAX = 1.0


def check(case_dir):
    """The health of a finished case: (list of failures, dict of the measured numbers)."""
    with open(os.path.join(case_dir, "summary.json")) as f:
        summary = json.load(f)
    series = read_timeseries(os.path.join(case_dir, "timeseries.dat"))
    failures, seen = [], {}
    seen["lost_atoms"] = summary["lost_atoms"]
    if summary["lost_atoms"]:
        failures.append(f"{summary['lost_atoms']} grains lost")
    finite = all(np.isfinite(series[k]).all() for k in series)
    if summary.get("heat"):
        finite &= bool(np.isfinite(read_fluxes(case_dir, summary["tau"])[1]).all())
    seen["finite"] = finite
    if not finite:
        failures.append("a NaN or infinity in the outputs")
    sigma = series["sigma_yy"]
    seen["sigma_mean"] = float(sigma.mean())
    seen["sigma_rel_std"] = float(sigma.std())
    err = block_standard_error(sigma)[0]
    if abs(sigma.mean() - 1.0) > 3 * err + SIGMA_MEAN_TOL:
        failures.append(f"mean sigma_yy {sigma.mean():.4f}: the servo drifts")
    if sigma.std() > SIGMA_STD_MAX * (SIGMA_STD_GRAINS / summary["N"]) ** 0.5:
        failures.append(f"sigma_yy fluctuates by {100 * sigma.std():.1f} %: the servo rings")
    height, strain = series["height"], series["strain"]
    slope = np.polyfit(strain, height, 1)[0]
    seen["height_drift"] = float(abs(slope) * (strain[-1] - strain[0]) / height.mean())
    if seen["height_drift"] > HEIGHT_DRIFT_MAX:
        failures.append(f"H drifts by {100 * seen['height_drift']:.1f} % over the run")
    if summary.get("heat"):
        seen["heat_budget_error"] = summary["heat_budget_error"]
        if not summary["heat_budget_error"] < BUDGET_MAX:
            failures.append(f"heat budget off by {summary['heat_budget_error']:.2e}")
        conducting = [h["std_theta"] for h in summary["heat"] if h["tau"] <= 1.0]
        if conducting:
            worst = max(conducting)   # in G d (G = 1)
            seen["std_theta_tau_le_1"] = worst
            if not worst < THETA_STD_MAX:
                failures.append(f"STD(T~) of a conducting field reached {worst:.2f} G d")
    if "energy_budget_closure" in summary:
        # work of the boundaries = stored + dissipated energy (fix energy/budget), per part
        seen["energy_closure"] = summary["energy_budget_closure"]
        if not summary["energy_budget_healthy"]:
            failures.append(f"energy budget closes only to {seen['energy_closure']:.2e} of "
                            f"the boundary work (tolerance {energy_budget.TOLERANCE:g})")
    return failures, seen


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--N", default="1000")
    ap.add_argument("--strain", default="5")
    ap.add_argument("--cases-dir", default=os.path.join(ROOT, "cases", "soak"))
    ap.add_argument("--only", default="", help="run only this case: " + ", ".join(CASES))
    ap.add_argument("--out", default=os.path.join(ROOT, "postprocess", "figures", "soak.md"))
    a = ap.parse_args(argv)
    names = [a.only] if a.only else list(CASES)
    rows, bad = [], 0
    for name in names:
        what, args = CASES[name]
        case = args + [f"--N={a.N}", f"--strain={a.strain}", "--energy-budget",
                       "--cases-dir", a.cases_dir, "--name", name]
        code = run_case.main(case)
        if code != 0:
            rows.append(f"| {name} | {what} | run stopped (exit {code}, message above) | | |")
            bad += 1
            continue
        failures, seen = check(os.path.join(a.cases_dir, name))
        bad += bool(failures)
        with open(os.path.join(a.cases_dir, name, "summary.json")) as f:
            wall = json.load(f)["total_wall_s"]
        numbers = ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                            for k, v in seen.items())
        rows.append(f"| {name} | {what} | {'; '.join(failures) or 'healthy'} | {numbers} | "
                    f"{wall:.0f} |")
    lines = ["# Soak runs of the hard cases", "",
             f"Written by `make soak` (tools/soak.py): {a.N} grains, {a.strain} strain after "
             "the warm-up, 1 rank each. Tolerances: mean sigma_yy within 3 errors + "
             f"{SIGMA_MEAN_TOL} of the target, its relative std below {SIGMA_STD_MAX} (for "
             f"{SIGMA_STD_GRAINS} grains, scaled as N^-1/2), H drift "
             f"below {HEIGHT_DRIFT_MAX} of <H>, heat budget within {BUDGET_MAX:g} of c N G H, "
             f"STD(T~) of the fields with tau <= 1 below {THETA_STD_MAX} G d (the heat fix "
             "stops any |theta| > 100 G H), the energy budget (work of the boundaries = "
             "stored + dissipated, fix energy/budget) closed within "
             f"{energy_budget.TOLERANCE:g} of the work in every part.", "",
             "| case | what it stresses | verdict | measured | wall s |", "|---|---|---|---|---|"]
    with open(a.out, "w") as f:
        f.write("\n".join(lines + rows) + "\n")
    print("\n".join(lines + rows))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
