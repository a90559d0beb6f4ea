"""Energy budget closure of a case run with fix energy/budget (fixes/fix_energy_budget.h).

A case writes the fix's vector with `fix print` (dryconv/inputs/energy_budget_input.py), one
file per part (energy_budget.<part>.dat); every part is one LIGGGHTS process whose budget
starts at its setup. `closure` reads them and reports, per part, the largest |residual| / W_in
and the terms at its end; `python3 -m dryconv energy-budget CASE_DIR` prints that as a table.

Closure within TOLERANCE (1e-3, tests/python/test_energy_budget.py: measured 1e-4 at 50 steps
per contact) is healthy; the force and spring reconstruction errors must stay at round-off
(FORCE_TOL), else the fix no longer books the pair's forces (another contact model?).
"""

import glob
import os
import re

import numpy as np

from dryconv.read.tables import columns

TOLERANCE = 1e-3
FORCE_TOL = 1e-10


# The outputs the closure and the table read (fix energy/budget names them, output_layouts.h).
NEEDED = (
    "step",
    "residual",
    "W_in",
    "dE",
    "D",
    "force_err",
    "spring_err",
    "torques",
    "D_n",
    "D_t",
    "D_slide",
    "S_kt",
    "W_dil",
    "W_dil_exact",
)


def read_budget(path):
    """One file of `fix print` rows: dict column -> array, by the names on its first line."""
    out = columns(path)
    missing = [name for name in NEEDED if name not in out]
    if missing:
        raise ValueError(f"{path}: no column(s) {', '.join(missing)}")
    return out


def part_closure(budget):
    """The largest |residual| over the part, relative to the work W_in done over the whole part
    (early rows, with little work done, would otherwise weigh the part's start: a restarted
    part's first steps leave ~1e-3 of residual, 1e-5 of a part's work), and the last row's
    terms. Without work, any residual is infinitely off."""
    w_in = abs(float(budget["W_in"][-1]))
    residual = float(np.max(np.abs(budget["residual"])))
    # no work at all: the budget closes only if nothing was booked either
    worst = residual / w_in if w_in > 0.0 else (0.0 if residual == 0.0 else float("inf"))
    last = {name: float(values[-1]) for name, values in budget.items() if name != "step"}
    return {
        "closure": worst,
        "force_err": float(np.max(budget["force_err"])),
        "spring_err": float(np.max(budget["spring_err"])),
        "last": last,
        "healthy": worst < TOLERANCE
        and float(np.max(budget["force_err"])) < FORCE_TOL
        and float(np.max(budget["spring_err"])) < FORCE_TOL
        and float(budget["torques"][-1]) >= 0,
    }


def closure(case_dir):
    """{part: part_closure} for every energy_budget.<part>.dat of a case folder."""
    parts = {}
    for path in sorted(glob.glob(os.path.join(case_dir, "energy_budget.*.dat"))):
        part = re.match(r"energy_budget\.(.+)\.dat$", os.path.basename(path)).group(1)
        parts[part] = part_closure(read_budget(path))
    return parts


def table(parts):
    lines = [
        "| part | closure | W_in | dE | D_n | D_t | D_slide | S_kt | W_dil (sigma dV) | "
        "W_dil_exact | health |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for part, c in parts.items():
        t = c["last"]
        lines.append(
            f"| {part} | {c['closure']:.2e} | {t['W_in']:.5g} | {t['dE']:.4g} | "
            f"{t['D_n']:.4g} | {t['D_t']:.4g} | {t['D_slide']:.5g} | {t['S_kt']:.3g} | "
            f"{t['W_dil']:.4g} | {t['W_dil_exact']:.4g} | "
            f"{'healthy' if c['healthy'] else 'OFF'} |"
        )
    return "\n".join(lines)


def report(case_dir):
    """Print a case's budget table; exit status 0 when every part is healthy."""
    parts = closure(case_dir)
    if not parts:
        print(f"{case_dir}: no energy_budget.*.dat (the case ran without fix energy/budget)")
        return 1
    print(table(parts))
    return 0 if all(c["healthy"] for c in parts.values()) else 2
