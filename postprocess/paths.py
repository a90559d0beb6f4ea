"""Shared paths of the postprocessing scripts, and the finished cases under them."""

import glob
import json
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = os.path.join(ROOT, "cases")
FIGURES = os.path.join(ROOT, "postprocess", "figures")


def case_folders(cases_dir):
    """Finished case folders under cases_dir, one level down, in name order: those with a
    summary.json, except runs still in .partial and the shared warm-ups under prepared/ (they
    hold prepared.json, never summary.json)."""
    for path in sorted(glob.glob(os.path.join(cases_dir, "*", "summary.json"))):
        folder = os.path.dirname(path)
        name = os.path.basename(folder)
        if name.endswith(".partial") or name == "prepared":
            continue
        yield folder


def finished_summaries(cases_dir):
    """The summary.json of every finished case folder under cases_dir (case_folders)."""
    for folder in case_folders(cases_dir):
        with open(os.path.join(folder, "summary.json")) as f:
            yield json.load(f)


def newer_than(outputs, inputs):
    """True when every output exists and is newer than every input that exists: `make figures`
    then skips it (the scripts pass their own source among the inputs)."""
    if not all(os.path.exists(p) for p in outputs):
        return False
    times = [os.path.getmtime(f) for f in inputs if os.path.exists(f)]
    return not times or min(os.path.getmtime(p) for p in outputs) > max(times)


def figure_arguments(argv, name, outputs_of, script):
    """The command line of a figure drawn from every case (`NAME [CASES_DIR [OUT_DIR]]
    [--force]`): (cases_dir, out_dir), or None when its outputs are fresh (said so)."""
    force = "--force" in argv
    argv = [a for a in argv if a != "--force"]
    cases_dir = argv[1] if len(argv) > 1 else CASES
    out_dir = argv[2] if len(argv) > 2 else FIGURES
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
