"""The health of a finished hard case against the soak's tolerances (dryconv/studies/soak.py)."""

import json
import os

import numpy as np

from dryconv.read import energy_budget
from dryconv.read.stats import block_standard_error
from dryconv.read.tables import read_fluxes, read_timeseries
from dryconv.studies.soak import (
    BUDGET_MAX,
    HEIGHT_DRIFT_MAX,
    SIGMA_MEAN_TOL,
    SIGMA_STD_GRAINS,
    SIGMA_STD_MAX,
    THETA_STD_MAX,
)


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
            worst = max(conducting)  # in G d (G = 1)
            seen["std_theta_tau_le_1"] = worst
            if not worst < THETA_STD_MAX:
                failures.append(f"STD(T~) of a conducting field reached {worst:.2f} G d")
    if "energy_budget_closure" in summary:
        # work of the boundaries = stored + dissipated energy (fix energy/budget), per part
        seen["energy_closure"] = summary["energy_budget_closure"]
        if not summary["energy_budget_healthy"]:
            failures.append(
                f"energy budget closes only to {seen['energy_closure']:.2e} of "
                f"the boundary work (tolerance {energy_budget.TOLERANCE:g})"
            )
    return failures, seen
