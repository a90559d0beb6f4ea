"""Running the accuracy study's cases through the case runner, a few at a time."""

import concurrent.futures
import json
import os
import subprocess
import sys
import time

from dryconv.core.paths import ROOT
from dryconv.studies.accuracy.design import (
    CASES_DIR,
    arguments,
    case_dir,
    cost,
    spec_key,
    study_cases,
)


def run_one(spec, log_dir):
    name = os.path.basename(case_dir(spec))
    log = os.path.join(log_dir, name + ".log")
    start = time.time()
    with open(log, "a") as f:
        proc = subprocess.run(
            [sys.executable, "-m", "dryconv", "case"] + arguments(spec),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            cwd=ROOT,
        )
        f.write(proc.stdout)
    lines = proc.stdout.strip().splitlines()
    return name, proc.returncode, time.time() - start, lines[-1] if lines else ""


def run_all(jobs):
    specs = {}
    for cases in study_cases().values():
        for _, spec in cases:
            specs[spec_key(spec)] = spec
    todo = sorted(specs.values(), key=cost, reverse=True)
    log_dir = os.path.join(CASES_DIR, "logs")
    os.makedirs(log_dir, exist_ok=True)
    print(f"accuracy: {len(todo)} cases in {CASES_DIR}, {jobs} at a time", flush=True)
    start = time.time()
    failed, ran = [], 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, spec, log_dir) for spec in todo]
        for fut in concurrent.futures.as_completed(futures):
            name, rc, wall, last = fut.result()
            reused = "already finished" in last
            ran += not reused
            print(
                f"  [{time.time() - start:6.0f} s] {'reused' if reused else 'ran   '} "
                f"{name} ({wall:.0f} s){'' if rc == 0 else ' FAILED: ' + last}",
                flush=True,
            )
            if rc != 0:
                failed.append(name)
    wall = time.time() - start
    history = os.path.join(CASES_DIR, "study_runs.json")
    runs = json.load(open(history)) if os.path.exists(history) else []
    runs.append(
        {
            "date": time.strftime("%Y-%m-%d %H:%M:%S"),
            "jobs": jobs,
            "cases": len(todo),
            "ran": ran,
            "failed": failed,
            "wall_s": wall,
        }
    )
    with open(history, "w") as f:
        json.dump(runs, f, indent=2)
    print(
        f"accuracy: {ran} case(s) run, {len(todo) - ran - len(failed)} reused, "
        f"{len(failed)} failed, in {wall:.0f} s",
        flush=True,
    )
    return failed
