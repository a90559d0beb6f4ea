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
