"""What a finished case's files say about themselves (schema 3, dryconv/core/schema.py): the
units of every table below its names line, profile.tsv (profile.dat as one flat table), and
in params.json the units, the schema version, what produced the case and its real output
intervals in strain.

A `fix print` table's first line is '# ' and its column names (its LIGGGHTS title, one line);
numpy.genfromtxt(names=True) takes the first line of a file for the names, so the units go on
'#' lines below it, added here once the case has ended (the runner has joined its parts by
then, keeping the first part's '#' lines only)."""

import json
import os

from dryconv.core.options import Schedule
from dryconv.core.provenance import provenance
from dryconv.core.schema import SCHEMA_VERSION, UNITS, table_units_lines
from dryconv.read.tables import header_names, read_profiles

# The tables of a case (the per-part energy budgets are found by name) and what each is.
TABLES = {
    "timeseries.dat": "timeseries.dat: the mechanics every series interval (fix print)",
    "timeseries.prepare.dat": "timeseries.prepare.dat: the mechanics of the warm-up",
    "fluxes.dat": "fluxes.dat: the heat fluxes every flux interval (the snapshots averaged)",
    "transients.dat": "transients.dat: the heat fluxes and fix displacement/y every transient "
    "interval",
    "budget.dat": "budget.dat: the heat budget every flux interval",
    "diffusion.dat": "diffusion.dat: fix displacement/y every transient interval (mechanics-only "
    "cases; heat cases have it in transients.dat)",
}
UNITS_MARK = "# units: "


def add_units(path, what):
    """Put the units of a table's columns below its names line (once; a table written without
    names, by an older warm-up, is left as it is)."""
    names = header_names(path)
    if names is None:
        return False
    with open(path) as f:
        lines = f.readlines()
    if any(line.startswith(UNITS_MARK) for line in lines[1:60] if line.startswith("#")):
        return True
    units = [line + "\n" for line in table_units_lines(names, what)]
    with open(path + ".tmp", "w") as f:
        f.writelines(lines[:1] + units + lines[1:])
    os.replace(path + ".tmp", path)
    return True


def describe_tables(work):
    """Units below the names of every table in `work`; returns the tables described."""
    done = []
    names = dict(TABLES)
    for name in sorted(os.listdir(work)):
        if name.startswith("energy_budget.") and name.endswith(".dat"):
            names[name] = f"{name}: fix energy/budget's terms (totals over the cell)"
    for name, what in names.items():
        path = os.path.join(work, name)
        if os.path.exists(path) and add_units(path, what):
            done.append(name)
    return done


def write_profile_table(work):
    """profile.tsv: every row of profile.dat's blocks as step, y_reduced, vx."""
    names = ["step", "y_reduced", "vx"]
    lines = [
        "# " + "\t".join(names),
        "# profile.tsv: the mean v_x profiles of profile.dat (fix ave/spatial), one row "
        "per bin and output",
        "# units: step [time steps], y_reduced [H, the bin centre "
        "over the cell height], vx [d / t_i]",
    ]
    for step, centres, vx in read_profiles(os.path.join(work, "profile.dat")):
        lines += [f"{step}\t{y:.10g}\t{v:.10g}" for y, v in zip(centres, vx)]
    with open(os.path.join(work, "profile.tsv"), "w") as f:
        f.write("\n".join(lines) + "\n")


def intervals_strain(case, opts):
    """The output intervals the case really ran, in strain: each is a whole number of series
    intervals, itself a multiple of the servo interval, so they differ from the asked ones
    (at I = 0.1 with 300 grains: 0.0073 for 0.01)."""
    sched = Schedule(case, opts)
    per = 1.0 / sched.per_strain
    return {
        "series": sched.base * per,
        "profile": sched.window * per,
        "thermo": sched.thermo * per,
        "flux": sched.flux * per,
        "transient": sched.transient * per,
        "vtk": sched.vtk * per,
        "checkpoint": sched.part * per,
    }


def describe_params(work, case, opts):
    """params.json with the units, schema version, provenance and real intervals; returns
    what was added (the summary carries the same)."""
    path = os.path.join(work, "params.json")
    with open(path) as f:
        record = json.load(f)
    added = dict(
        schema_version=SCHEMA_VERSION,
        units=UNITS,
        **provenance(),
        intervals_strain=intervals_strain(case, opts),
    )
    record.update(added)
    with open(path + ".tmp", "w") as f:
        json.dump(record, f, indent=2)
    os.replace(path + ".tmp", path)
    return added
