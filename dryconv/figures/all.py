"""`python3 -m dryconv figures [--cases-dir DIR]`: every figure and table of postprocess/figures
that is stale, drawn from the finished cases (each script says so and goes on when it finds
nothing to draw, e.g. no heat case yet)."""

import argparse

from dryconv.core.paths import CASES
from dryconv.figures import (
    case_page,
    fig2_fluxes,
    fig3_transients,
    fig_rheology,
    fig_vtk_views,
    summary_table,
)


def main(argv):
    ap = argparse.ArgumentParser(prog="python3 -m dryconv figures", description=__doc__)
    ap.add_argument("--cases-dir", default=CASES, help="folder of the case folders")
    a = ap.parse_args(argv)
    d = a.cases_dir
    steps = [
        (fig_rheology.main, [d]),
        (fig2_fluxes.main, [d]),
        (fig3_transients.main, ["--cases-dir", d]),
        (summary_table.main, ["--cases-dir", d]),
        (case_page.main, ["--cases-dir", d]),
        (fig_vtk_views.main, ["--cases-dir", d]),
    ]
    failed = sum(1 for draw, args in steps if draw(args) != 0)
    if failed:
        print(f"figures: {failed} script(s) had nothing to draw or failed (see above)")
    return 0
