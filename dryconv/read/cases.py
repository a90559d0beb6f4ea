"""The finished case folders under a cases folder, and their summaries."""

import glob
import json
import os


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


def case_folders_below(cases_dir):
    """Finished case folders anywhere under cases_dir (the campaign's at the top, the studies'
    in sizes/, stiffness/, ...), in path order: those with a summary.json, not in a .partial
    folder, a hidden one (.locks), prepared/ or templates/."""
    found = []
    for folder, dirs, files in os.walk(cases_dir):
        dirs[:] = sorted(
            d
            for d in dirs
            if not d.startswith(".")
            and not d.endswith(".partial")
            and d not in ("prepared", "templates")
        )
        if "summary.json" in files and folder != cases_dir:
            found.append(folder)
            dirs[:] = []  # a case holds no cases (its paraview/, post/)
    return found
