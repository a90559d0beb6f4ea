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
from dryconv.studies.bench_common import (
    COUNTS_TITLE,
    L2_CAPACITY_TITLE,
    L3_COUNTS_TITLE,
    WORK,
    machine,
    write_table,
)
from dryconv.studies.bench_sizes import (
    VARIANTS,
    prepare_sizes,
    size_input,
    size_label,
    size_tag,
)

COUNT_STEPS = (50, 150)  # two run lengths: their difference is per-step work


# The L3 one core reaches on AMD's Zen 5 (CPU family 26): its CCX's, 32 MB, 16-way, 64 B lines
# (AMD's Zen 5 documentation). getconf reads it from CPUID, which a virtual machine may fill with
# something else: here 532676608 B (508 MiB, about the socket's total) with associativity 0.
ZEN5_L3 = (33554432, 16, 64)
LAST_LEVELS = ("l2", "l3")


def getconf(name):
    out = subprocess.run(["getconf", name], capture_output=True, text=True)
    return int(out.stdout.strip()) if out.stdout.strip().isdigit() else 0


def last_level_cache(last_level="l2", conf=getconf):
    """(size, associativity, line) of the cache cachegrind's --LL stands for, and where it comes
    from: getconf if it knows all three, else for the L3 ZEN5_L3 (for the L2, None: cachegrind's
    default)."""
    level = {"l2": "LEVEL2_CACHE", "l3": "LEVEL3_CACHE"}[last_level]
    geometry = tuple(conf(f"{level}_{k}") for k in ("SIZE", "ASSOC", "LINESIZE"))
    if all(geometry):
        return geometry, "getconf"
    if last_level == "l3":
        return ZEN5_L3, "AMD Zen 5's L3 per CCX (getconf does not know it)"
    return None, "cachegrind's default"


def cache_geometry(last_level="l2", conf=getconf):
    """cachegrind's --D1 (getconf's L1 data cache, if it knows it) and --LL: the L2 or the L3
    (last_level_cache)."""
    args = []
    d1 = tuple(conf(f"LEVEL1_DCACHE_{k}") for k in ("SIZE", "ASSOC", "LINESIZE"))
    if all(d1):
        args.append("--D1={},{},{}".format(*d1))
    ll, _ = last_level_cache(last_level, conf)
    if ll:
        args.append("--LL={},{},{}".format(*ll))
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


def summary(stderr, stdout=""):
    """Totals of instructions, L1 data misses and last-level data misses of cachegrind's summary
    (its stderr), and LIGGGHTS's memory per rank in MB from its stdout (None if not said); None
    if the summary is not there."""
    found = {}
    for key, pattern in (
        ("Ir", r"I\s+refs:\s+([\d,]+)"),
        ("D1", r"D1\s+misses:\s+([\d,]+)"),
        ("LLd", r"LLd misses:\s+([\d,]+)"),
    ):
        m = re.search(pattern, stderr)
        if not m:
            return None
        found[key] = int(m.group(1).replace(",", ""))
    memory = re.findall(r"Memory usage per processor = ([\d.]+) Mbytes", stdout)
    found["memory"] = float(memory[-1]) if memory else None
    return found


def cachegrind(script, steps, tag, last_level="l2", geometry=None):
    """Totals of instructions, L1 data misses and last-level (the L2 or the L3) data misses of
    one run, and the last-level data misses per function ("functions"). `geometry`, cachegrind's
    cache options, replaces cache_geometry(last_level)'s."""
    path = os.path.join(WORK, f"in.{tag}")
    with open(path, "w") as f:
        f.write(re.sub(r"^run \d+$", f"run {steps}", script, flags=re.M))
    out_file = f"{path}.cg"
    out = subprocess.run(
        ["valgrind", "--tool=cachegrind", "--cache-sim=yes"]
        + (geometry or cache_geometry(last_level))
        + [f"--cachegrind-out-file={out_file}", driver(), "-in", path, "-log", "none"],
        cwd=WORK,
        capture_output=True,
        text=True,
        env=mpi_environment(),
    )
    found = summary(out.stderr, out.stdout)
    if found is None:
        sys.exit(f"bench: cachegrind of {tag} failed:\n{out.stderr[-2000:]}")
    found["functions"] = misses_by_function(out_file)
    os.remove(out_file)
    return found


def counts(sizes, config, last_level="l2"):
    """cachegrind's counts per particle-step (one rank) from two run lengths, its last level the
    L2 (every size and variant; writes COUNTS_TITLE) or the L3 (the cases' sort only, with
    LIGGGHTS's memory per rank; writes L3_COUNTS_TITLE after it)."""
    os.makedirs(WORK, exist_ok=True)
    states = prepare_sizes(sizes)
    variants = VARIANTS if last_level == "l2" else VARIANTS[-1:]
    digits = 1 if last_level == "l2" else 2  # the L3's misses: few, down to none
    short, long = COUNT_STEPS
    rows, functions = [], {}
    for (grains, copies), box in states.items():
        for variant in variants:
            script = size_input(config, grains, copies, variant, short)
            tag = f"count_{size_tag(grains, copies)}_{variant.replace('/', '_')}"
            a, b = (cachegrind(script, n, f"{tag}_{n}", last_level) for n in COUNT_STEPS)
            per = {k: (b[k] - a[k]) / (grains * (long - short)) for k in ("Ir", "D1", "LLd")}
            functions[((grains, copies), variant)] = {
                f: (b["functions"].get(f, 0) - a["functions"].get(f, 0)) / (grains * (long - short))
                for f in b["functions"]
            }
            rows.append(
                f"| {grains} | {' x '.join(f'{v:.0f}' for v in box)} | {variant} | "
                + ("" if last_level == "l2" else f"{b['memory'] or 0:.1f} | ")
                + f"{per['Ir']:.0f} | {per['D1']:.1f} | {per['LLd']:.{digits}f} |"
            )
            print(f"bench: {rows[-1]}", flush=True)
    if last_level == "l2":
        title, after = COUNTS_TITLE, None
        caches = (
            f"L1 data cache and L2 ({' '.join(cache_geometry()) or 'cachegrind defaults'}): "
            "an L2 miss here is a trip to the L3 or memory."
        )
        header = "| grains | box (d) | sort | instructions | L1 data misses | L2 data misses |"
    else:
        title, after = L3_COUNTS_TITLE, COUNTS_TITLE
        _, source = last_level_cache("l3")
        caches = (
            f"L1 data cache and, as its last level, the L3 ({' '.join(cache_geometry('l3'))}; "
            f"{source}): an L3 miss here is a trip to memory. cachegrind simulates two levels: "
            "the L2 is left out of this run."
        )
        header = (
            "| grains | box (d) | sort | LIGGGHTS's memory per rank (MB) | instructions | "
            "L1 data misses | L3 data misses |"
        )
    intro = (
        f"Written by `python3 -m dryconv bench --sizes {','.join(sizes)} --config {config} "
        "--instructions"
        + ("" if last_level == "l2" else f" --last-level {last_level}")
        + "` (`make bench-sizes INSTRUCTIONS=yes"
        + ("" if last_level == "l2" else f" LAST_LEVEL={last_level}")
        + f"`) on {machine()}, {datetime.date.today()}, configuration `{config}`, one rank: "
        "cachegrind's counts per particle-step (runs of "
        f"{short} and {long} steps, their difference), with its caches set to this machine's "
        f"{caches} Counts do not depend on the machine's load."
    )
    write_table(
        title, intro, header, rows, after, function_table(functions, level=last_level.upper())
    )


# Passes over every grain whose arrays stay in a 1 MB L2 between steps at 5000 grains only: the
# columns of the capacity table (names as short_name gives them).
STREAMING_PASSES = ("FixNVESphere::initial_integrate", "Neighbor::check_distance")


def l2_capacity_counts(sizes, config, capacities):
    """cachegrind's L2 data misses per particle-step (one rank, the cases' sort) with the L2 set
    to each capacity in bytes (8 ways up to 1 MB, 16 above, 64 B lines; the L1 data cache as
    cache_geometry's), beside the grains per MB of L2: if the misses large cells add are the
    L2's capacity, rows with the same grains per MB agree whatever the size. Writes
    L2_CAPACITY_TITLE after the L3 section (or the L2 one)."""
    os.makedirs(WORK, exist_ok=True)
    states = prepare_sizes(sizes)
    short, long = COUNT_STEPS
    l1 = [a for a in cache_geometry() if a.startswith("--D1=")]
    rows = []
    for (grains, copies), box in states.items():
        script = size_input(config, grains, copies, VARIANTS[-1], short)
        for capacity in capacities:
            geometry = l1 + [f"--LL={capacity},{8 if capacity <= 1 << 20 else 16},64"]
            tag = f"capacity_{size_tag(grains, copies)}_{capacity}"
            a, b = (cachegrind(script, n, f"{tag}_{n}", geometry=geometry) for n in COUNT_STEPS)
            n = grains * (long - short)
            per = {k: (b[k] - a[k]) / n for k in ("Ir", "LLd")}
            passes = [
                (b["functions"].get(f, 0) - a["functions"].get(f, 0)) / n for f in STREAMING_PASSES
            ]
            rows.append(
                f"| {grains} | {' x '.join(f'{v:.0f}' for v in box)} | {capacity / 2**20:g} | "
                f"{grains * 2**20 / capacity:.0f} | {per['Ir']:.0f} | {per['LLd']:.1f} | "
                + " | ".join(f"{p:.2f}" for p in passes)
                + " |"
            )
            print(f"bench: {rows[-1]}", flush=True)
    header = (
        "| grains | box (d) | L2 (MB) | grains per MB of L2 | instructions | L2 data misses | "
        + " | ".join(f"`{f}`" for f in STREAMING_PASSES)
        + " |"
    )
    listed = ",".join(str(c) for c in capacities)
    intro = (
        f"Written by `python3 -m dryconv bench --sizes {','.join(sizes)} --config {config} "
        f"--instructions --l2-capacities {listed}` on {machine()}, {datetime.date.today()}, "
        f"configuration `{config}`, one rank, `{VARIANTS[-1]}`: cachegrind's L2 data misses per "
        f"particle-step (runs of {short} and {long} steps, their difference) with its last level "
        "set to an L2 of each capacity (8 ways up to 1 MB, 16 above, 64 B lines; "
        f"{' '.join(l1) or 'the default L1'}). This machine's L2 is 1 MB per core. The last two "
        "columns are the misses of two passes over every grain. Counts do not depend on the "
        "machine's load."
    )
    write_table(L2_CAPACITY_TITLE, intro, header, rows, L3_COUNTS_TITLE)


def function_table(functions, shown=10, level="L2"):
    """The `level` data misses per particle-step of the functions with the most at the largest
    size (sorted by its last variant), at the smallest and the largest size, every variant;
    `functions` maps ((grains, copies), variant) to the misses per function."""
    sizes = sorted({size for size, _ in functions})
    variants = [v for v in VARIANTS if any(key[1] == v for key in functions)]
    columns = [(g, v) for g in (sizes[0], sizes[-1]) for v in variants]
    last = functions[(sizes[-1], variants[-1])]
    top = sorted(last, key=lambda f: -last[f])[:shown]
    header = " | ".join(f"{size_label(g, sizes)}, {v}" for g, v in columns)
    lines = [
        f"Where the {level} data misses are (per particle-step, the functions with the most at "
        f"{size_label(sizes[-1], sizes)}):",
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
