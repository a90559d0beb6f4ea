"""The finish of a case, idempotent: a kill at any moment leaves a state that the same command
completes. The parts' files are checked against their markers, joined into temporary files
that are renamed into place, summarised (summary.json written last, atomically); only then are
the part files removed and the folder renamed from <name>.partial to <name>.

  no summary.json in the .partial   join (again) from the part files, which are all still there
  summary.json in the .partial      remove what part files are left, rename the folder
"""

import glob
import json
import os
import shutil
import sys
import time

from dryconv.core import files
from dryconv.core.errors import CaseError
from dryconv.core.faultpoints import reach
from dryconv.figures import paraview_export
from dryconv.summary.case import summarize_case

# What each part writes that the finish joins, by the joined name.
JOINED = {
    "timeseries.dat": "timeseries.{}.dat",
    "profile.dat": "profile.{}.dat",
    "stdout.txt": "stdout.part{}.txt",
    "log.liggghts": "log.part{}",
}
JOINED_HEAT = {
    "fluxes.dat": "fluxes.{}.dat",
    "transients.dat": "transients.{}.dat",
    "budget.dat": "budget.{}.dat",
}
JOINED_MECHANICS = {"diffusion.dat": "diffusion.{}.dat"}


def joined_files(case):
    return dict(JOINED, **(JOINED_HEAT if case.tau else JOINED_MECHANICS))


def marker(work, k):
    """The record of part k's files (None for a marker of an older version: an empty file)."""
    path = os.path.join(work, f"part{k}.done")
    text = open(path).read()
    if not text.strip():
        return None
    try:
        return json.loads(text)["files"]
    except (ValueError, KeyError):
        raise CaseError(f"{path} is damaged; remove it to run part {k} again") from None


def join_parts(work, pattern, out, parts):
    """Concatenate the per-part files (fix print / ave/spatial output) into `out`, whole or not
    at all; the part files stay (the finish removes them once summary.json is in place)."""
    lines = []
    for k in range(1, parts + 1):
        with open(os.path.join(work, pattern.format(k))) as f:
            part = f.readlines()
        lines += part if k == 1 else [ln for ln in part if not ln.startswith("#")]
    files.write_text(os.path.join(work, out), "".join(lines))


def verify_parts(work, case, parts):
    for k in range(1, parts + 1):
        record = marker(work, k)
        names = [p.format(k) for p in joined_files(case).values()] + [f"part{parts}.restart"] * (
            k == parts
        )
        for name in names:
            files.verify(
                os.path.join(work, name),
                record and record.get(name),
                f"remove {work}/part{k}.done to run part {k} again, or the folder to "
                "run the case again from its warm-up",
            )


def remove_part_files(work, case, parts):
    for k in range(1, parts + 1):
        for pattern in joined_files(case).values():
            path = os.path.join(work, pattern.format(k))
            if os.path.exists(path):
                os.remove(path)
    for path in glob.glob(os.path.join(work, "part*.restart")) + glob.glob(
        os.path.join(work, "part*.done")
    ):
        os.remove(path)


def draw_page(case_dir):
    """The case's one-page picture (dryconv/figures/case_page.py); a plotting failure is
    reported but never costs the finished case."""
    try:
        from dryconv.figures.case_page import draw_case_page

        draw_case_page(case_dir)
    except Exception as err:  # noqa: BLE001 - the case itself is done and kept
        print(f"warning: {case_dir}/case.png was not drawn: {err}", file=sys.stderr)


def finish_case(work, final, case, opts, record, parts, wall, started):
    """Join, summarise, clean and rename (each step safe to redo); returns the summary."""
    summary_path = os.path.join(work, "summary.json")
    if not os.path.exists(summary_path):
        verify_parts(work, case, parts)
        for out, pattern in joined_files(case).items():
            join_parts(work, pattern, out, parts)
        tmp = os.path.join(work, "sheared.restart.tmp")
        shutil.copyfile(os.path.join(work, f"part{parts}.restart"), tmp)
        os.replace(tmp, os.path.join(work, "sheared.restart"))
        reach("finish:joined")
        summary = summarize_case(work, case, opts, record)
        summary["wall_s"] = wall
        summary["total_wall_s"] = time.time() - started
        files.write_json(summary_path, summary)
        reach("finish:summary")
    else:
        summary = files.read_json(summary_path, f"remove it to summarise {work} again")
    remove_part_files(work, case, parts)
    reach("finish:cleaned")
    os.rename(work, final)
    reach("finish:renamed")
    draw_page(final)
    paraview_export.export_or_warn(final)
    return summary
