"""Cost per particle-step against the cell size (`bench --sizes`): the bench state (5000 grains)
copied side by side in x and z, as the cases' cells grow at a fixed height, each size run with
LIGGGHTS's own atom sort (which in a triclinic box only splits the grains into a few groups,
fixes/fix_triclinic_sort.h) and with fix triclinic/sort, interleaved (the counts of cachegrind:
dryconv/studies/bench_cache.py). Writes its section of BENCHMARKS.md."""

import datetime
import io
import os
import re
import resource
import statistics
import sys

import numpy as np

from dryconv.core.paths import driver
from dryconv.studies.bench_common import (
    CASE,
    GRAINS,
    STEPS,
    TIMES_TITLE,
    WORK,
    inputs,
    machine,
    prepare,
    run_input,
    time_one,
    write_table,
)

SIZES = (5000, 20000, 50000)
PARTICLE_STEPS = GRAINS * STEPS  # per timed run, whatever the size
VARIANTS = ("liggghts", "triclinic/sort")
ROUNDS = 5  # each runs every size and variant once; more than the bench's REPEATS: the
# machine this runs on is often shared
SORT_FIX = "fix             tsort all triclinic/sort\n"
INTEGRATE = "fix             integrate all nve/sphere\n"


def layout(size):
    """Copies (nx, ny, nz) of the bench state for `size` grains: "N" copies in x and z only,
    nz the largest divisor of N / 5000 up to its square root (50000: 5 x 1 x 2); "N:AxBxC"
    gives them."""
    if ":" in size:
        grains, copies = size.split(":", 1)
        nx, ny, nz = (int(c) for c in copies.split("x"))
        if int(grains) != GRAINS * nx * ny * nz:
            sys.exit(f"bench: {size}: {nx}x{ny}x{nz} copies hold {GRAINS * nx * ny * nz} grains")
        return int(grains), (nx, ny, nz)
    grains = int(size)
    if grains % GRAINS:
        sys.exit(f"bench: --sizes takes multiples of {GRAINS} grains (copies), got {grains}")
    k = grains // GRAINS
    nz = max(d for d in range(1, int(k**0.5) + 1) if k % d == 0)
    return grains, (k // nz, 1, nz)


def copied_state(text, copies, shear_rate):
    """A LIGGGHTS data file (write_data of the bench state, atom_style granular) copied
    nx x ny x nz times. A copy stacked in y sits one tilt further in x and moves faster by the
    shear rate times the height, as the Lees-Edwards image it replaces."""
    nx, ny, nz = copies
    head, rest = text.split("\nAtoms", 1)
    atoms_text, vel_text = rest.split("\nVelocities", 1)
    atoms, vels = np.loadtxt(io.StringIO(atoms_text)), np.loadtxt(io.StringIO(vel_text))
    lo, hi = {}, {}
    for axis in "xyz":
        found = re.search(rf"^(\S+) (\S+) {axis}lo {axis}hi", head, re.M)
        lo[axis], hi[axis] = float(found.group(1)), float(found.group(2))
    tilt = re.search(r"^(\S+) (\S+) (\S+) xy xz yz", head, re.M)
    xy = float(tilt.group(1))
    lx, ly, lz = (hi[a] - lo[a] for a in "xyz")
    n = len(atoms)
    out_atoms, out_vels = [], []
    k = 0
    for iz in range(nz):
        for iy in range(ny):
            for ix in range(nx):
                a, v = atoms.copy(), vels.copy()
                a[:, 0] += k * n
                v[:, 0] += k * n
                a[:, 4] += ix * lx + iy * xy
                a[:, 5] += iy * ly
                a[:, 6] += iz * lz
                v[:, 1] += iy * ly * shear_rate
                out_atoms.append(a)
                out_vels.append(v)
                k += 1
    atoms, vels = np.concatenate(out_atoms), np.concatenate(out_vels)
    lines = [
        f"dryconv bench: {nx} x {ny} x {nz} copies of the bench state",
        "",
        f"{len(atoms)} atoms",
        "1 atom types",
        "",
        f"{lo['x']!r} {lo['x'] + nx * lx!r} xlo xhi",
        f"{lo['y']!r} {lo['y'] + ny * ly!r} ylo yhi",
        f"{lo['z']!r} {lo['z'] + nz * lz!r} zlo zhi",
        f"{ny * xy!r} 0.0 0.0 xy xz yz",
        "",
        "Atoms",
        "",
    ]
    for a in atoms:
        lines.append(
            f"{int(a[0])} {int(a[1])} {a[2]!r} {a[3]!r} {a[4]!r} {a[5]!r} {a[6]!r} "
            f"{int(a[7])} {int(a[8])} {int(a[9])}"
        )
    lines += ["", "Velocities", ""]
    for v in vels:
        lines.append(f"{int(v[0])} " + " ".join(repr(float(u)) for u in v[1:]))
    return "\n".join(lines) + "\n", (nx * lx, ny * ly, nz * lz)


def size_tag(grains, copies):
    """'N_AxBxC': a size's part of file names and run tags (two shapes of N apart)."""
    return f"{grains}_" + "x".join(str(c) for c in copies)


def data_name(grains, copies, variant):
    return (
        f"size_{size_tag(grains, copies)}" + ("_sorted" if variant != "liggghts" else "") + ".data"
    )


def prepare_sizes(sizes):
    """The copied states, as LIGGGHTS leaves them (its sort) and as fix triclinic/sort leaves
    them (one step with a sort; the cases' parts start from such an order, read back from the
    restart of the part before). Returns {(grains, copies): box lengths}, in the order given:
    sizes of the same grains in other copies (other shapes) are sizes of their own."""
    prepare()
    with open(os.path.join(WORK, "sheared_tri.data")) as f:
        text = f.read()
    states = {}
    for size in sizes:
        grains, copies = layout(size)
        copied, box = copied_state(text, copies, CASE.shear_rate)
        plain = data_name(grains, copies, "liggghts")
        with open(os.path.join(WORK, plain), "w") as f:
            f.write(copied)
        script = inputs()["case"][1].replace("sheared_tri.data", plain)
        script = script.split("thermo 1000\n")[0] + (
            "atom_modify     sort 1 0.0\nneigh_modify    every 1 delay 0 check no\n"
            + SORT_FIX
            + f"run 1\nwrite_data {data_name(grains, copies, 'sorted')}\n"
        )
        run_input(f"sort_{grains}", driver(), script, what=f"sorting {grains} grains")
        states[(grains, copies)] = box
    return states


def size_label(key, keys):
    """'N grains', with the copies when another size of the same N is among `keys`."""
    grains, copies = key
    if sum(1 for g, _ in keys if g == grains) > 1:
        return f"{grains} grains ({'x'.join(str(c) for c in copies)})"
    return f"{grains} grains"


def size_input(config, grains, copies, variant, steps):
    """The configuration's input on the copied state, for `steps` steps."""
    script = inputs()[config][1].replace("sheared_tri.data", data_name(grains, copies, variant))
    script = re.sub(r"^run \d+$", f"run {steps}", script, flags=re.M)
    if variant != "liggghts":
        script = script.replace(INTEGRATE, INTEGRATE + SORT_FIX)
    return script


def loop_seconds(tag, script, ranks):
    """The loop's time of one run: on one rank its CPU time (the run's less that of the same
    input with `run 0`, its set-up), which leaves out the time other work holds the core; on
    several, LIGGGHTS's loop (wall) time, as ranks wait for each other."""
    if ranks > 1:
        return time_one(tag, driver(), script, ranks)
    spent = []
    for label, text in (
        (f"{tag}_setup", re.sub(r"^run \d+$", "run 0", script, flags=re.M)),
        (tag, script),
    ):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        run_input(label, driver(), text)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        spent.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    return spent[1] - spent[0]


def spread(values):
    return f"{statistics.median(values):.3f} [{min(values):.3f}, {max(values):.3f}]"


def times(sizes, ranks_list, config):
    """Time per particle-step of every size and variant on each rank count, REPEATS rounds of
    all of them (A B A B ...); ratios to the first size in the same round. Writes
    TIMES_TITLE."""
    os.makedirs(WORK, exist_ok=True)
    states = prepare_sizes(sizes)
    order = list(states)
    per = {}  # (grains, variant, ranks) -> [seconds per particle-step, one per round]
    loads = []
    for ranks in ranks_list:
        for rep in range(ROUNDS):
            for key in order:
                grains, copies = key
                steps = max(1, PARTICLE_STEPS // grains)
                for variant in VARIANTS:
                    tag = f"size_{size_tag(grains, copies)}_{variant.replace('/', '_')}"
                    t = loop_seconds(tag, size_input(config, grains, copies, variant, steps), ranks)
                    per.setdefault((key, variant, ranks), []).append(t / (grains * steps))
                    loads.append(os.getloadavg()[0])
                    print(
                        f"bench: {grains:6d} grains, {variant:14s} {ranks} rank(s) try "
                        f"{rep + 1}: {1e9 * t / (grains * steps):6.1f} ns per particle-step",
                        flush=True,
                    )
    ref = order[0]
    rows = []
    for ranks in ranks_list:
        for key in order:
            grains = key[0]
            box = " x ".join(f"{v:.0f}" for v in states[key])
            for variant in VARIANTS:
                mine = per[(key, variant, ranks)]
                to_ref = [a / b for a, b in zip(mine, per[(ref, variant, ranks)])]
                to_liggghts = [a / b for a, b in zip(mine, per[(key, "liggghts", ranks)])]
                rows.append(
                    f"| {grains} | {box} | {ranks} | {variant} | {1e9 * min(mine):.0f} | "
                    f"{spread(to_ref)} | "
                    + ("" if variant == "liggghts" else spread(to_liggghts))
                    + " |"
                )
    intro = (
        f"Written by `python3 -m dryconv bench --sizes {','.join(sizes)} --ranks "
        f"{','.join(str(r) for r in ranks_list)} --config {config}` (`make bench-sizes`) on "
        f"{machine()}, {datetime.date.today()}, configuration `{config}`; the 1-minute load "
        f"average was {min(loads):.1f} to {max(loads):.1f} during the runs (on "
        f"{os.cpu_count()} cores; ratios within a round share the load, absolute times do "
        "not)"
        + (
            ": the machine was loaded, other work ran beside the bench's own ranks"
            if max(loads) > max(ranks_list) + 0.5
            else ""
        )
        + f". Each size is copies of the bench state ({GRAINS} "
        "grains) in x and z; each run is "
        f"{PARTICLE_STEPS:.0e} particle-steps; {ROUNDS} rounds, each running every size and "
        "variant once, one after the other. Time: on 1 rank the loop's CPU time (that of the "
        "run less that of the same input with `run 0`), which leaves out the time other work "
        "held the core; on 2 ranks LIGGGHTS's loop (wall) time. Ratios: median [min, max] "
        "over the rounds of the "
        f"time per particle-step over that of {size_label(ref, order)} of the same variant in "
        "the same "
        "round, and over LIGGGHTS's sort at the same size."
    )
    header = (
        "| grains | box (d) | ranks | sort | ns per particle-step (best) | "
        f"/ {size_label(ref, order)} | / LIGGGHTS's sort |"
    )
    sorts = (
        "- liggghts: `atom_modify sort` as LIGGGHTS 3.8 does it (every 1000 steps; in a "
        "triclinic box it splits the grains into at most 8 groups and keeps their order); "
        "triclinic/sort: plus `fix triclinic/sort`, from the order it leaves "
        "(fixes/fix_triclinic_sort.h).",
        "",
    )
    write_table(TIMES_TITLE, intro, header, rows, tail=sorts)
