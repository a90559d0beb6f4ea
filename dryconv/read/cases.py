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


def case_core_seconds(case_dir):
    """(warm-up, measured parts) of a finished case in core-seconds: the wall time of its shared
    warm-up (<cases>/prepared/<name>/prepared.json) and the LIGGGHTS loop times of its parts,
    times its ranks. A warm-up shared by several cases counts with each."""
    from dryconv.run.liggghts import loop_times

    with open(os.path.join(case_dir, "params.json")) as f:
        params = json.load(f)
    ranks = params.get("np", 1)
    cases_dir = os.path.dirname(case_dir)
    with open(os.path.join(cases_dir, params["prepared"], "prepared.json")) as f:
        warm = json.load(f)["wall_s"]
    with open(os.path.join(case_dir, "stdout.txt")) as f:
        parts = sum(t for t, _ in loop_times(f.read()))
    return ranks * warm, ranks * parts
