"""cachegrind's counts per particle-step against the cell size (`bench --sizes
--instructions`): instructions, L1 and L2 data misses of every size and sort of
dryconv/studies/bench_sizes.py, and the functions that miss most; they do not depend on the
machine's load. Writes its section of BENCHMARKS.md."""

import datetime
import os
import re
import subprocess
import sys

from dryconv.core.paths import driver
from dryconv.run.liggghts import mpi_environment
from dryconv.studies.bench_common import COUNTS_TITLE, WORK, machine, replace_section
from dryconv.studies.bench_sizes import VARIANTS, prepare_sizes, size_input

COUNT_STEPS = (50, 150)  # two run lengths: their difference is per-step work


def cache_geometry():
    """cachegrind's --D1 and --LL (the L2 here) from getconf, if it knows them."""

    def conf(name):
        out = subprocess.run(["getconf", name], capture_output=True, text=True)
        return int(out.stdout.strip()) if out.stdout.strip().isdigit() else 0

    args = []
    for level, flag in (("LEVEL1_DCACHE", "--D1"), ("LEVEL2_CACHE", "--LL")):
        size, assoc, line = (conf(f"{level}_{k}") for k in ("SIZE", "ASSOC", "LINESIZE"))
        if size and assoc and line:
            args.append(f"{flag}={size},{assoc},{line}")
    return args


def short_name(function):
    """A function's name without namespaces, template arguments and parameters."""
    name, depth = "", 0
    for c in function:
        if c == "<":
            depth += 1
        elif c == ">":
            depth -= 1
        elif c == "(" and depth == 0:
            break
        elif depth == 0:
            name += c
    return "::".join(name.split("::")[-2:])


def misses_by_function(path):
    """L2 data misses (read and write) per function of a cachegrind output file."""
    sums, function, columns = {}, None, []
    with open(path) as f:
        for line in f:
            if line.startswith("events:"):
                events = line.split()[1:]
                columns = [events.index("DLmr"), events.index("DLmw")]
            elif line.startswith("fn="):
                function = short_name(line[3:].strip())
            elif function and line[:1].isdigit():
                values = line.split()[1:]
                n = sum(int(values[c]) for c in columns if c < len(values))
                sums[function] = sums.get(function, 0) + n
    return sums


def cachegrind(script, steps, tag):
    """Totals of instructions, L1 data misses and last-level (here L2) data misses of one run,
    and the L2 data misses per function ("functions")."""
    path = os.path.join(WORK, f"in.{tag}")
    with open(path, "w") as f:
        f.write(re.sub(r"^run \d+$", f"run {steps}", script, flags=re.M))
    out_file = f"{path}.cg"
    out = subprocess.run(
        ["valgrind", "--tool=cachegrind", "--cache-sim=yes", *cache_geometry()]
        + [f"--cachegrind-out-file={out_file}", driver(), "-in", path, "-log", "none"],
        cwd=WORK,
        capture_output=True,
        text=True,
        env=mpi_environment(),
    )
    found = {}
    for key, pattern in (
        ("Ir", r"I\s+refs:\s+([\d,]+)"),
        ("D1", r"D1\s+misses:\s+([\d,]+)"),
        ("LLd", r"LLd misses:\s+([\d,]+)"),
    ):
        m = re.search(pattern, out.stderr)
        if not m:
            sys.exit(f"bench: cachegrind of {tag} failed:\n{out.stderr[-2000:]}")
        found[key] = int(m.group(1).replace(",", ""))
    found["functions"] = misses_by_function(out_file)
    os.remove(out_file)
    return found


def counts(sizes, config):
    """cachegrind's counts per particle-step (one rank) of every size and variant, from two run
    lengths; writes COUNTS_TITLE."""
    os.makedirs(WORK, exist_ok=True)
    states = prepare_sizes(sizes)
    short, long = COUNT_STEPS
    rows, functions = [], {}
    for grains, (copies, box) in states.items():
        for variant in VARIANTS:
            script = size_input(config, grains, copies, variant, short)
            tag = f"count_{grains}_{variant.replace('/', '_')}"
            a, b = (cachegrind(script, n, f"{tag}_{n}") for n in COUNT_STEPS)
            per = {k: (b[k] - a[k]) / (grains * (long - short)) for k in ("Ir", "D1", "LLd")}
            functions[(grains, variant)] = {
                f: (b["functions"].get(f, 0) - a["functions"].get(f, 0)) / (grains * (long - short))
                for f in b["functions"]
            }
            rows.append(
                f"| {grains} | {' x '.join(f'{v:.0f}' for v in box)} | {variant} | "
                f"{per['Ir']:.0f} | {per['D1']:.1f} | {per['LLd']:.1f} |"
            )
            print(f"bench: {rows[-1]}", flush=True)
    lines = [
        COUNTS_TITLE,
        "",
        f"Written by `python3 -m dryconv bench --sizes {','.join(sizes)} --config {config} "
        f"--instructions` (`make bench-sizes INSTRUCTIONS=yes`) on "
        f"{machine()}, {datetime.date.today()}, configuration `{config}`, one rank: "
        "cachegrind's counts per particle-step (runs of "
        f"{short} and {long} steps, their difference), with its caches set to this machine's "
        f"L1 data cache and L2 ({' '.join(cache_geometry()) or 'cachegrind defaults'}): an L2 "
        "miss here is a trip to the L3 or memory. Counts do not depend on the machine's load.",
        "",
        "| grains | box (d) | sort | instructions | L1 data misses | L2 data misses |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        *function_table(functions),
    ]
    replace_section(COUNTS_TITLE, lines)
    print("\n".join(lines))


def function_table(functions, shown=10):
    """The L2 data misses per particle-step of the functions with the most at the largest size
    (sorted by fix triclinic/sort), at the smallest and the largest size, both sorts."""
    sizes = sorted({grains for grains, _ in functions})
    columns = [(g, v) for g in (sizes[0], sizes[-1]) for v in VARIANTS]
    last = functions[(sizes[-1], VARIANTS[-1])]
    top = sorted(last, key=lambda f: -last[f])[:shown]
    header = " | ".join(f"{g} grains, {v}" for g, v in columns)
    lines = [
        "Where the L2 data misses are (per particle-step, the functions with the most at "
        f"{sizes[-1]} grains):",
        "",
        f"| function | {header} |",
        "|---|" + "---|" * len(columns),
    ]
    for f in top:
        lines.append(
            f"| `{f}` | " + " | ".join(f"{functions[c].get(f, 0):.2f}" for c in columns) + " |"
        )
    rest = [sum(v for f, v in functions[c].items() if f not in top) for c in columns]
    lines.append("| everything else | " + " | ".join(f"{r:.2f}" for r in rest) + " |")
    return lines + [""]
