"""Hard cases, run long, checked for numerical health: `make soak` runs this.

    python3 -m dryconv soak [--N 1000] [--strain 5] [--cases-dir cases/soak] [--only NAME]

The cases (issue "hard cases stay numerically stable"): nearly collisional flow (I = 0.1),
stiff heat (tau = 1e-3, 1e-2), very slow heat (tau = 1e5), soft grains (kappa = 1e-2, large
overlaps), stiff grains (kappa = 1e-5, small steps) and strongly polydisperse grains (+/- 40 %).
Each runs through the case runner with its energy budget booked (--energy-budget) and is
judged by check() against stated tolerances; the
table goes to postprocess/figures/soak.md. tests/python/test_hard_cases.py runs the same cases,
short and small, with the same check.
"""

import argparse
import json
import os

from dryconv.case import command
from dryconv.core import paths

# name: (what it stresses, the case arguments)
CASES = {
    "collisional": ("I = 0.1, nearly collisional", ["--I=0.1", "--tau=1 100"]),
    "stiff_heat": (
        "tau = 1e-3 and 1e-2: thermal time below the step",
        ["--I=1e-2", "--tau=1e-3 1e-2"],
    ),
    "slow_heat": ("tau = 1e5: heat barely conducts", ["--I=1e-2", "--tau=1e5"]),
    "soft": (
        "kappa = 1e-2: soft grains, large overlaps",
        ["--I=1e-2", "--kappa=1e-2", "--tau=1 100"],
    ),
    "stiff": (
        "kappa = 1e-5: stiff grains, small steps",
        ["--I=0.1", "--kappa=1e-5", "--tau=1 100"],
    ),
    "polydisperse": ("d +/- 40 %", ["--I=1e-2", "--polydispersity=0.4", "--tau=1 100"]),
}

# Tolerances, all stated here and in the README.
SIGMA_MEAN_TOL = 0.01  # |<sigma_yy> - 1| beyond 3 errors and this: the servo drifts
SIGMA_STD_MAX = 0.05  # relative std of sigma_yy above this at 1000 grains: the servo
SIGMA_STD_GRAINS = 1000  # rings (the stress is a mean over the grains: scaled as N^-1/2)
HEIGHT_DRIFT_MAX = 0.02  # change of H across the run from a linear fit, relative to <H>
BUDGET_MAX = 1e-9  # drift of the heat budget within a part, over c N G H
# Fields that conduct (tau <= 1) stay close to the imposed profile: STD(T~) is the contact
# network's own scatter, 0.15-0.35 G d in the paper campaign; above 1 G d something is wrong.
# (Any |theta| > 100 G H stops the run in the heat fix itself; slow fields are only advected.)
THETA_STD_MAX = 1.0


def main(argv):
    ap = argparse.ArgumentParser(
        prog="python3 -m dryconv soak", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--N", default="1000")
    ap.add_argument("--strain", default="5")
    ap.add_argument("--cases-dir", default=os.path.join(paths.CASES, "soak"))
    ap.add_argument("--only", default="", help="run only this case: " + ", ".join(CASES))
    ap.add_argument("--out", default=os.path.join(paths.FIGURES, "soak.md"))
    a = ap.parse_args(argv)
    from dryconv.read import energy_budget  # numpy from here on (--help needs none)
    from dryconv.studies.soak_health import check

    names = [a.only] if a.only else list(CASES)
    rows, bad = [], 0
    for name in names:
        what, args = CASES[name]
        case = args + [
            f"--N={a.N}",
            f"--strain={a.strain}",
            "--energy-budget",
            "--cases-dir",
            a.cases_dir,
            "--name",
            name,
        ]
        code = command.main(case)
        if code != 0:
            rows.append(f"| {name} | {what} | run stopped (exit {code}, message above) | | |")
            bad += 1
            continue
        failures, seen = check(os.path.join(a.cases_dir, name))
        bad += bool(failures)
        with open(os.path.join(a.cases_dir, name, "summary.json")) as f:
            wall = json.load(f)["total_wall_s"]
        numbers = ", ".join(
            f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in seen.items()
        )
        rows.append(
            f"| {name} | {what} | {'; '.join(failures) or 'healthy'} | {numbers} | " f"{wall:.0f} |"
        )
    lines = [
        "# Soak runs of the hard cases",
        "",
        f"Written by `make soak` (dryconv/studies/soak.py): {a.N} grains, {a.strain} strain after "
        "the warm-up, 1 rank each. Tolerances: mean sigma_yy within 3 errors + "
        f"{SIGMA_MEAN_TOL} of the target, its relative std below {SIGMA_STD_MAX} (for "
        f"{SIGMA_STD_GRAINS} grains, scaled as N^-1/2), H drift "
        f"below {HEIGHT_DRIFT_MAX} of <H>, heat budget within {BUDGET_MAX:g} of c N G H, "
        f"STD(T~) of the fields with tau <= 1 below {THETA_STD_MAX} G d (the heat fix "
        "stops any |theta| > 100 G H), the energy budget (work of the boundaries = "
        "stored + dissipated, fix energy/budget) closed within "
        f"{energy_budget.TOLERANCE:g} of the work in every part.",
        "",
        "| case | what it stresses | verdict | measured | wall s |",
        "|---|---|---|---|---|",
    ]
    with open(a.out, "w") as f:
        f.write("\n".join(lines + rows) + "\n")
    print("\n".join(lines + rows))
    return 1 if bad else 0
