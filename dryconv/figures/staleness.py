"""When a figure is stale, and the command line of a figure drawn from every case."""

import argparse
import glob
import os

from dryconv.core.paths import CASES, FIGURES


def newer_than(outputs, inputs):
    """True when every output exists and is newer than every input that exists: `make figures`
    then skips it (the scripts pass their own source among the inputs)."""
    if not all(os.path.exists(p) for p in outputs):
        return False
    times = [os.path.getmtime(f) for f in inputs if os.path.exists(f)]
    return not times or min(os.path.getmtime(p) for p in outputs) > max(times)


def figure_arguments(argv, name, outputs_of, script):
    """The command line of a figure drawn from every case (`[CASES_DIR [OUT_DIR]] [--force]`):
    (cases_dir, out_dir), or None when its outputs are fresh (said so)."""
    ap = argparse.ArgumentParser(prog=f"python3 -m dryconv {name}")
    ap.add_argument("cases_dir", nargs="?", default=CASES, help="folder of the case folders")
    ap.add_argument("out_dir", nargs="?", default=FIGURES, help="where the outputs go")
    ap.add_argument("--force", action="store_true", help="redraw up-to-date outputs too")
    a = ap.parse_args(argv)
    force, cases_dir, out_dir = a.force, a.cases_dir, a.out_dir
    outputs = outputs_of(out_dir)
    if not force and up_to_date_with_cases(outputs, cases_dir, script):
        print(f"{name}: {outputs[0]} is up to date")
        return None
    return cases_dir, out_dir


def up_to_date_with_cases(outputs, cases_dir, script):
    """Outputs drawn from every case's summary.json: fresh when newer than each summary, the
    cases folder itself (a case added or removed) and the drawing script."""
    inputs = glob.glob(os.path.join(cases_dir, "*", "summary.json")) + [cases_dir, script]
    return newer_than(outputs, inputs)
