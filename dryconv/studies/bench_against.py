"""This build's driver against another build of it on the bench's configurations: times
interleaved (`bench --compare NAMES --baseline DRIVER`) or instruction counts
(`... --instructions`, written to BENCHMARKS.md)."""

import datetime
import os
import re
import subprocess
import sys

from dryconv.core.paths import driver
from dryconv.run.liggghts import mpi_environment
from dryconv.studies.bench_common import (
    GRAINS,
    REPEATS,
    STEPS,
    WORK,
    inputs,
    machine,
    prepare,
    time_one,
    write_table,
)


def against(names, baseline, ranks):
    """Our driver against another build of it (e.g. the last release's), the same inputs run
    interleaved REPEATS times: the ratio of their best times says whether a change slowed a
    configuration down, with the machine's noise shared by both."""
    if not os.access(baseline, os.X_OK):
        sys.exit(f"bench: the baseline driver {baseline} is not an executable")
    os.makedirs(WORK, exist_ok=True)
    prepare()
    runs = inputs()
    best = {}
    for _ in range(REPEATS):
        for name in names:
            _, script = runs[name]
            for label, binary in (("new", driver()), ("baseline", baseline)):
                t = time_one(f"{name}_{label}", binary, script, ranks)
                best[(name, label)] = min(best.get((name, label), t), t)
    for name in names:
        ratio = best[(name, "new")] / best[(name, "baseline")]
        print(
            f"bench: {name:12s} {ranks} rank(s): new {STEPS / best[(name, 'new')]:6.0f} "
            f"steps/s, baseline {STEPS / best[(name, 'baseline')]:6.0f} steps/s, "
            f"time new / baseline {ratio:.3f}"
        )


INSTRUCTION_STEPS = (100, 300)  # two run lengths: their difference is per-step work alone
AGAINST_TITLE = "## This build against an earlier one (instruction counts)"


def instructions(binary, script, steps, tag):
    """Instructions callgrind counts for the driver on `script` run for `steps` steps (one
    rank): a count, not a time, so that the machine's load does not enter it."""
    path = os.path.join(WORK, f"in.{tag}")
    with open(path, "w") as f:
        f.write(re.sub(r"^run \d+$", f"run {steps}", script, flags=re.M))
    out = subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            f"--callgrind-out-file={path}.cg",
            binary,
            "-in",
            path,
            "-log",
            "none",
        ],
        cwd=WORK,
        capture_output=True,
        text=True,
        env=mpi_environment(),
    )
    found = re.search(r"Collected : (\d+)", out.stderr)
    if out.returncode != 0 or not found:
        sys.exit(f"bench: callgrind of {tag} failed:\n{out.stderr[-2000:]}")
    os.remove(f"{path}.cg")
    return int(found.group(1))


def against_instructions(names, baseline):
    """Per-step instructions of each named configuration, our driver and the baseline, from
    two run lengths; writes the section AGAINST_TITLE of BENCHMARKS.md."""
    if not os.access(baseline, os.X_OK):
        sys.exit(f"bench: the baseline driver {baseline} is not an executable")
    os.makedirs(WORK, exist_ok=True)
    prepare()
    runs = inputs()
    rows = []
    short, long = INSTRUCTION_STEPS
    for name in names:
        per_step = {}
        for label, binary in (("new", driver()), ("baseline", baseline)):
            counts = [
                instructions(binary, runs[name][1], n, f"{name}_{label}_{n}")
                for n in INSTRUCTION_STEPS
            ]
            per_step[label] = (counts[1] - counts[0]) / (long - short)
        ratio = per_step["new"] / per_step["baseline"]
        rows.append(
            f"| {name} | {per_step['new']:.4g} | {per_step['baseline']:.4g} | " f"{ratio:.6f} |"
        )
        print(
            f"bench: {name}: {per_step['new']:.6g} instructions per step, baseline "
            f"{per_step['baseline']:.6g}: new / baseline {ratio:.6f}",
            flush=True,
        )
    intro = (
        f"Written by `python3 -m dryconv bench --compare {','.join(names)} --baseline "
        f"DRIVER --instructions` on {machine()}, {datetime.date.today()}: the "
        "instructions per step (callgrind, runs of "
        f"{short} and {long} steps, their difference) of this build's driver and of "
        f"`{baseline}`, on the bench state ({GRAINS} grains, one rank). Counts do not "
        "depend on the machine's load."
    )
    write_table(AGAINST_TITLE, intro, "| configuration | this build | baseline | ratio |", rows)
