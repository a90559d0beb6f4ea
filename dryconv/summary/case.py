"""The summary.json of a finished case: mechanics, heat per thermal number, the heat and
energy budgets, lost grains."""

import os

import numpy as np

from dryconv.read import energy_budget
from dryconv.run.liggghts import lost_atoms
from dryconv.summary.heat import summarize_heat
from dryconv.summary.mechanics import summarize


def heat_budget_error(work, case, height):
    """Largest drift of total_k - c_k advected within a part (budget.dat), over the heat of
    the whole profile's span, c_k N G H (m ~ 1, G = 1): round-off says ~1e-12."""
    rows = np.loadtxt(os.path.join(work, "budget.dat"), comments="#", ndmin=2)
    worst = 0.0
    for part in np.unique(rows[:, 0]):
        block = rows[rows[:, 0] == part]
        for k, tau in enumerate(case.tau):
            balance = block[:, 2 + k] - tau * block[:, -1]
            worst = max(worst, float(np.abs(balance - balance[0]).max() /
                                     (tau * case.grains * height)))
    return worst


def summarize_case(work, case, opts, record):
    """The summary of the joined outputs in `work` (a dict for summary.json)."""
    summary = summarize(work, record)
    if case.tau:
        summary["heat"] = summarize_heat(work, case.tau)
        summary["heat_budget_error"] = heat_budget_error(work, case, summary["height"])
    if opts.energy_budget:
        # each part books its own budget from its setup (dryconv/read/energy_budget.py)
        parts_closure = energy_budget.closure(work)
        summary["energy_budget_closure"] = max(c["closure"] for c in parts_closure.values())
        summary["energy_budget_healthy"] = all(c["healthy"] for c in parts_closure.values())
    summary["lost_atoms"] = lost_atoms(os.path.join(work, "stdout.txt"), case.grains)
    return summary
