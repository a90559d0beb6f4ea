"""`python3 -m dryconv energy-budget CASE_DIR`: the energy budget of a case, per part."""

import argparse

from dryconv.read import energy_budget


def main(argv):
    ap = argparse.ArgumentParser(
        prog="python3 -m dryconv energy-budget",
        description="The energy budget of a case run with "
        "--energy-budget, one row per part; exit 2 when a part is off.",
    )
    ap.add_argument("case_dir")
    return energy_budget.report(ap.parse_args(argv).case_dir)
