"""Run one case: its shared warm-up, its measured parts (each a LIGGGHTS process that starts
from the restart of the one before, so that a run killed at any moment resumes from its last
checkpoint and gives the same bits as an uninterrupted run on the same rank count), then its
summary.

  prepare   compression and WARMUP_STRAIN of shear, kept in <cases>/prepared/<mechanics>/ and
            reused by every case of the same mechanics (any tau, any STRAIN);
  part k    CHECKPOINT_STRAIN of the measured STRAIN each (with heat, if tau are given), in
            <cases>/<name>.partial/; the parts' outputs are joined when the last one ends.
The case folder is renamed to <cases>/<name>/ only when it has finished, so a failed or
interrupted run never touches an earlier finished case.
"""

import fcntl
import glob
import json
import os
import re
import shutil
import sys
import time

from dryconv.core.errors import CaseError
from dryconv.core.naming import PREPARED, case_name, differing_parameters, mechanics_name, \
    same_parameters
from dryconv.core.options import Schedule
from dryconv.core.schema import SCHEMA_VERSION
from dryconv.inputs.liggghts_input import part_input, write_prepare
from dryconv.run.liggghts import Progress, command, last_thermo_strain, run_liggghts
from dryconv.summary.case import summarize_case


def prepared_state(case, opts, cases_dir, progress):
    """The compressed and warmed-up state of this mechanics: made once, then reused."""
    base = os.path.join(cases_dir, PREPARED, f"{mechanics_name(case, opts)}_np{opts.ranks}")
    os.makedirs(os.path.dirname(base), exist_ok=True)
    with open(base + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # two cases of the same mechanics prepare it once
        info = os.path.join(base, "prepared.json")
        if os.path.exists(info):
            with open(info) as f:
                return base, json.load(f)
        work = base + ".partial"
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        warmup, grain_volume = write_prepare(work, case, opts)
        progress.stage("warm-up", 0.0, 0.0, opts.warmup_strain)
        wall = run_liggghts(work, command(opts.ranks, "in.prepare", "log.prepare"), progress,
                            "stdout.prepare.txt")
        record = {"mechanics": case.as_dict(), "np": opts.ranks, "skin": opts.skin,
                  "grain_volume": grain_volume, "compress_steps": warmup.compress,
                  "warmup_steps": warmup.warmup, "start_step": warmup.compress + warmup.warmup,
                  "start_strain": last_thermo_strain(os.path.join(work, "stdout.prepare.txt")),
                  "wall_s": wall}
        with open(os.path.join(work, "prepared.json"), "w") as f:
            json.dump(record, f, indent=2)
        os.rename(work, base)
        return base, record


def join_parts(work, pattern, out, parts):
    """Concatenate the per-part files (fix print / ave/spatial output) into one."""
    with open(os.path.join(work, out), "w") as dest:
        for k in range(1, parts + 1):
            path = os.path.join(work, pattern.format(k))
            with open(path) as f:
                lines = f.readlines()
            if k > 1:
                lines = [l for l in lines if not l.startswith("#")]
            dest.writelines(lines)
            os.remove(path)


def clean_part(work, k, first_step):
    """Remove what a killed part k left behind: its files and VTK dumps after its start."""
    for path in glob.glob(os.path.join(work, f"*.{k}.dat")):
        os.remove(path)
    for path in glob.glob(os.path.join(work, "post", "*_*.vtk")):
        step = re.search(r"_(\d+)\.vtk$", path)
        if step and int(step.group(1)) > first_step:
            os.remove(path)


def run_production(work, case, opts, sched, start, progress):
    """Run the parts that are not done yet; return the wall time of those run now."""
    wall = 0.0
    for k in range(1, sched.parts + 1):
        if os.path.exists(os.path.join(work, f"part{k}.done")):
            continue
        first_step = start["start_step"] + (k - 1) * sched.part
        if not os.path.exists(os.path.join(work, f"part{k - 1}.restart")):
            raise CaseError(f"the checkpoint part{k - 1}.restart that part {k} starts from is "
                            f"missing in {work}; parts 1-{k - 1} are kept there. Remove that "
                            "folder to run the case again from its warm-up.")
        clean_part(work, k, first_step)
        with open(os.path.join(work, f"in.part{k}"), "w") as f:
            f.write(part_input(case, opts, sched, k, start["grain_volume"]))
        done = (k - 1) * sched.part / sched.production * case.strain
        progress.stage(f"part {k}/{sched.parts}", start["start_strain"] + done, done,
                       case.strain)
        try:
            wall += run_liggghts(work, command(opts.ranks, f"in.part{k}", f"log.part{k}"),
                                 progress, f"stdout.part{k}.txt")
        except CaseError as err:
            kept = f"parts 1-{k - 1} are kept there; " if k > 1 else ""
            raise CaseError(f"{err}\nPart {k} of {sched.parts} failed; {kept}the same command "
                            f"resumes from part {k} once the cause is fixed.") from None
        open(os.path.join(work, f"part{k}.done"), "w").close()
        if k >= 2 and os.path.exists(os.path.join(work, f"part{k - 2}.restart")):
            os.remove(os.path.join(work, f"part{k - 2}.restart"))   # keep the last two
    return wall


def join_outputs(work, case, parts):
    """Join the parts' outputs into the case's files; the last restart becomes sheared.restart."""
    join_parts(work, "timeseries.{}.dat", "timeseries.dat", parts)
    join_parts(work, "profile.{}.dat", "profile.dat", parts)
    join_parts(work, "stdout.part{}.txt", "stdout.txt", parts)
    join_parts(work, "log.part{}", "log.liggghts", parts)
    if case.tau:
        join_parts(work, "fluxes.{}.dat", "fluxes.dat", parts)
        join_parts(work, "transients.{}.dat", "transients.dat", parts)
        join_parts(work, "budget.{}.dat", "budget.dat", parts)
    os.replace(os.path.join(work, f"part{parts}.restart"), os.path.join(work, "sheared.restart"))
    for path in glob.glob(os.path.join(work, "part*.restart")) + \
            glob.glob(os.path.join(work, "part*.done")):
        os.remove(path)


def draw_page(case_dir):
    """The case's one-page picture (dryconv/figures/case_page.py); a plotting failure is
    reported but never costs the finished case."""
    try:
        from dryconv.figures.case_page import draw_case_page
        draw_case_page(case_dir)
    except Exception as err:  # noqa: BLE001 - the case itself is done and kept
        print(f"warning: {case_dir}/case.png was not drawn: {err}", file=sys.stderr)


def run_case(case, opts, cases_dir, name=""):
    """Run (or resume, or find finished) one case; returns its folder. Raises CaseError."""
    name = name or case_name(case, opts)
    final = os.path.join(cases_dir, name)
    work = final + ".partial"
    command(opts.ranks, "in.prepare")   # a missing build is reported before any writing
    record = dict(case.as_dict(), **opts.as_dict())
    if os.path.exists(os.path.join(final, "summary.json")):
        with open(os.path.join(final, "params.json")) as f:
            record_old = json.load(f)
        if same_parameters(record_old, record):
            print(f"[{name}] already finished: {final}/summary.json")
            return final
        other = ", ".join(f"{k} {old!r} there, {new!r} now" for k, (old, new) in
                          differing_parameters(record_old, record).items())
        raise CaseError(f"{final} holds a finished case with other parameters ({other}); "
                        "it is kept. Move it away, or give this run another SEED or NAME.")
    resume = False
    if os.path.exists(os.path.join(work, "params.json")):
        with open(os.path.join(work, "params.json")) as f:
            resume = same_parameters(json.load(f), record)
    if not resume:
        shutil.rmtree(work, ignore_errors=True)
    progress = Progress(name)
    started = time.time()
    prepared, start = prepared_state(case, opts, cases_dir, progress)
    sched = Schedule(case, opts)
    if not resume:
        os.makedirs(os.path.join(work, "post"))
        shutil.copy(os.path.join(prepared, "prepared.restart"),
                    os.path.join(work, "part0.restart"))
        for copied in ("in.prepare", "timeseries.prepare.dat", "stdout.prepare.txt",
                       "log.prepare"):
            shutil.copy(os.path.join(prepared, copied), os.path.join(work, copied))
    record.update(prepared=os.path.relpath(prepared, cases_dir), start_step=start["start_step"],
                  start_strain=start["start_strain"], parts=sched.parts,
                  production_steps=sched.production, schema_version=SCHEMA_VERSION)
    with open(os.path.join(work, "params.json"), "w") as f:
        json.dump(record, f, indent=2)
    done = sum(os.path.exists(os.path.join(work, f"part{k}.done"))
               for k in range(1, sched.parts + 1))
    print(f"[{name}] {case.grains} grains, I = {case.inertial_number:g}, "
          f"kappa = {case.kappa:g}, strain {case.strain:g} after {opts.warmup_strain:g} of "
          f"warm-up ({sched.production} steps of {case.timestep:.4g} t_i in {sched.parts} "
          f"part(s){f', {done} done' if done else ''}) on {opts.ranks} rank(s) in {work}",
          flush=True)
    wall = run_production(work, case, opts, sched, start, progress)
    join_outputs(work, case, sched.parts)
    summary = summarize_case(work, case, opts, record)
    summary["wall_s"] = wall
    summary["total_wall_s"] = time.time() - started
    with open(os.path.join(work, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    shutil.rmtree(final, ignore_errors=True)
    os.rename(work, final)
    draw_page(final)
    print(f"[{name}] done in {time.time() - started:.0f} s: mu = {summary['mu']:.4f} +/- "
          f"{summary['mu_err']:.4f}, nu = {summary['nu']:.4f} +/- {summary['nu_err']:.4f}, "
          f"profile R^2 = {summary['profile_r2']:.4f} -> {final}/summary.json")
    if not summary["steady"]:
        print(f"[{name}] warning: less than 1 strain of steady state was found; "
              "run a larger STRAIN for trustworthy averages.")
    return final
