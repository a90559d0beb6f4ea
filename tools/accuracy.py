"""What accuracy costs in time: the error of each numerical knob against its wall time.

    /usr/bin/python3 tools/accuracy.py [--jobs 2] [--no-run]      (`make accuracy`)

Runs its cases through the case runner (cases/run_case.py) into cases/accuracy/, at most
--jobs at once, then compares every case with the reference of its knob (the finest setting)
and writes
  postprocess/figures/accuracy.md    the tables, the wall times and the recommended preset
  postprocess/figures/accuracy.csv   one row per (I, knob, setting, output)
  postprocess/figures/accuracy.png   error against wall time, one curve per knob
A case already finished is reused by the runner itself ("already finished"), so a second run
only redraws; an interrupted run resumes from the cases' last checkpoints.

Knobs, each around the defaults (2000 grains, 50 steps per contact, heat every 10 steps, skin
0.1 d, tau = 1 and 100, kappa = 1e-3, rolling and twisting torques):
  stride   --heat-every 1 (reference), 5, 10, 25, 50: one mechanical trajectory (heat does
           not act on the motion), so the differences are the stride's systematic error alone;
           the heat averages of every stride are taken on the reference's window;
  dt       --steps-per-contact 25, 50, 100 (reference);
  N        --N 1000, 2000, 5000 (reference at I = 1e-2; at I = 0.1 10000 is the reference);
  window   the first 1, 2.5, 5 strain of the production run of the N reference, each averaged
           as the runner averages a whole run (MSER-5 window, block errors), against its full
           window: no extra run;
  skin     --skin 0.05, 0.1 (reference), 0.2: exact neighbour lists at any skin (delay 0), so
           only the roundoff of the summation order differs; a cost knob.
Every point carries its systematic error (value - reference) and the statistical error of the
difference (the point's and the reference's standard errors in quadrature). Five chaos replicas
of the default case (the three skins and seeds 2 and 3) calibrate those block-averaging errors,
and the paper's protocol (5000 grains, 10 strain) sets the bar of the recommended preset.
"""

import argparse
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
sys.path.insert(0, os.path.join(ROOT, "cases"))

import numpy as np  # noqa: E402

from heat_summary import PER_FIELD, read_fluxes  # noqa: E402
from paths import FIGURES  # noqa: E402
from run_case import loop_times  # noqa: E402
from mechanics_summary import read_timeseries, steady_window  # noqa: E402
from stats import block_standard_error, mser_truncation  # noqa: E402

PYTHON = "/usr/bin/python3"
RUNNER = os.path.join(ROOT, "cases", "run_case.py")
CASES_DIR = os.path.join(ROOT, "cases", "accuracy")
TAUS = (1.0, 100.0)
# The outputs compared: (key, tau or None).
OUTPUTS = [("mu", None), ("nu", None)] + [(k, t) for k in ("q_cond", "q_conv", "Nu") for t in TAUS]
# The paper's protocol: 5000 grains, 100 flux snapshots 0.1 strain apart.
PAPER_N, PAPER_STRAIN = 5000, 10.0
DEFAULTS = dict(N=2000, spc=50, every=10, skin=0.1, seed=1)
# Chaos replicas of the default case: the skins (same statistics, other roundoff) and two more
# seeds of the initial packing; their scatter calibrates the block-averaging error bars.
REPLICAS = (("skin 0.1, seed 1", {}), ("skin 0.05", dict(skin=0.05)), ("skin 0.2", dict(skin=0.2)),
            ("seed 2", dict(seed=2)), ("seed 3", dict(seed=3)))
# Per inertial number: the production strain of the knob cases, the grain counts of the N knob
# (the last one is the reference, and runs PAPER_STRAIN if it is PAPER_N), the sub-windows.
STUDY = {
    0.01: dict(strain=5.0, grains=(1000, 2000, 5000), windows=(1.0, 2.5, 5.0)),
    0.1: dict(strain=10.0, grains=(1000, 2000, 5000, 10000), windows=(1.0, 2.5, 5.0)),
}
KNOBS = {   # knob: (case key, settings, reference)
    "stride": ("every", (1, 5, 10, 25, 50), 1),
    "dt": ("spc", (25, 50, 100), 100),
    "skin": ("skin", (0.05, 0.1, 0.2), 0.1),
}
KNOB_LABEL = {"stride": "heat stride (--heat-every)", "dt": "time step (--steps-per-contact)",
              "N": "grains (--N)", "window": "averaging window (strain)",
              "skin": "neighbour skin (--skin, d)"}


# --- the cases ------------------------------------------------------------------------------

def case_spec(inertial, **kw):
    spec = dict(DEFAULTS, I=inertial, strain=STUDY[inertial]["strain"])
    spec.update(kw)
    return spec


def spec_key(spec):
    return tuple(sorted(spec.items()))


def paper_strain(inertial, grains):
    return max(STUDY[inertial]["strain"], PAPER_STRAIN) if grains == PAPER_N else \
        STUDY[inertial]["strain"]


def study_cases():
    """{(I, knob): [(setting, spec)]}; the window knob has no cases of its own."""
    knobs = {}
    for inertial, study in STUDY.items():
        for knob, (key, settings, _) in KNOBS.items():
            knobs[(inertial, knob)] = [(s, case_spec(inertial, **{key: s})) for s in settings]
        knobs[(inertial, "N")] = [(n, case_spec(inertial, N=n, strain=paper_strain(inertial, n)))
                                  for n in study["grains"]]
        knobs[(inertial, "replica")] = [(label, case_spec(inertial, **kw)) for label, kw in REPLICAS]
    return knobs


def reference_setting(inertial, knob):
    if knob == "N":
        return STUDY[inertial]["grains"][-1]
    if knob == "window":
        return "full"
    return KNOBS[knob][2]


def arguments(spec):
    return ["--I", f"{spec['I']:g}", "--N", str(spec["N"]), "--strain", f"{spec['strain']:g}",
            "--tau", " ".join(f"{t:g}" for t in TAUS), "--cases-dir", CASES_DIR,
            "--steps-per-contact", f"{spec['spc']:g}", "--heat-every", str(spec["every"]),
            "--skin", f"{spec['skin']:g}", "--seed", str(spec["seed"]), "--np", "1"]


def cost(spec):
    """Relative cost (grain-steps) of a case, to start the longest first."""
    return spec["N"] * spec["strain"] * spec["spc"] / spec["I"]


def case_dir(spec):
    import run_case  # the runner's own naming
    case, opts, _, _ = run_case.parse(arguments(spec))
    return os.path.join(CASES_DIR, run_case.case_name(case, opts))


def run_one(spec, log_dir):
    name = os.path.basename(case_dir(spec))
    log = os.path.join(log_dir, name + ".log")
    start = time.time()
    with open(log, "a") as f:
        proc = subprocess.run([PYTHON, RUNNER] + arguments(spec), stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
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
            print(f"  [{time.time() - start:6.0f} s] {'reused' if reused else 'ran   '} "
                  f"{name} ({wall:.0f} s){'' if rc == 0 else ' FAILED: ' + last}", flush=True)
            if rc != 0:
                failed.append(name)
    wall = time.time() - start
    history = os.path.join(CASES_DIR, "study_runs.json")
    runs = json.load(open(history)) if os.path.exists(history) else []
    runs.append({"date": time.strftime("%Y-%m-%d %H:%M:%S"), "jobs": jobs, "cases": len(todo),
                 "ran": ran, "failed": failed, "wall_s": wall})
    with open(history, "w") as f:
        json.dump(runs, f, indent=2)
    print(f"accuracy: {ran} case(s) run, {len(todo) - ran - len(failed)} reused, "
          f"{len(failed)} failed, in {wall:.0f} s", flush=True)
    return failed


# --- reading a case -------------------------------------------------------------------------

class Case:
    """A finished case: its summary, and its averages recomputed from fluxes.tsv and
    timeseries.dat over the whole production run or its first `strain_max` strain."""

    def __init__(self, spec):
        self.spec, self.dir = spec, case_dir(spec)
        with open(os.path.join(self.dir, "summary.json")) as f:
            self.summary = json.load(f)
        with open(os.path.join(self.dir, "params.json")) as f:
            self.params = json.load(f)
        with open(os.path.join(CASES_DIR, self.params["prepared"], "prepared.json")) as f:
            self.prepared_wall = json.load(f)["wall_s"]
        self.wall = self.summary["wall_s"]
        self.series = read_timeseries(os.path.join(self.dir, "timeseries.dat"))
        self.fluxes = read_fluxes(self.dir, TAUS)[1]
        self.start_strain = self.params["start_strain"]
        self.strain = self.params["production_steps"] * self.params["timestep"] * \
            self.params["shear_rate"]
        with open(os.path.join(self.dir, "stdout.txt")) as f:
            text = f.read()
        self.loops = loop_times(text)
        self.builds = sum(int(line.split()[-1]) for line in text.splitlines()
                          if line.startswith("Neighbor list builds"))

    def wall_at(self, strain):
        """Production wall time of the first `strain` (the parts' loop times, pro rata)."""
        steps = strain / (self.params["timestep"] * self.params["shear_rate"])
        times = np.cumsum([0.0] + [t for t, _ in self.loops])
        counts = np.cumsum([0] + [n for _, n in self.loops])
        return self.wall * float(np.interp(steps, counts, times)) / times[-1]

    def best_wall(self, strain=None):
        """The production (or its first `strain`) at the speed of its fastest part: the cost
        with less of the slowdown from whatever ran beside it."""
        rate = min(t / n for t, n in self.loops)
        steps = self.params["production_steps"] if strain is None else \
            strain / (self.params["timestep"] * self.params["shear_rate"])
        return rate * steps

    def mechanics_start(self):
        return steady_window(self.series)

    def heat_starts(self):
        """Per tau, the strain where the runner's MSER-5 window on q_conv starts."""
        out = []
        for k in range(len(TAUS)):
            q_conv = self.fluxes[:, 2 + len(PER_FIELD) * k + 1]
            out.append(self.fluxes[mser_truncation(q_conv), 1])
        return out

    def averages(self, strain_max=None, heat_starts=None):
        """{(output, tau): (value, error)} as the runner averages them (MSER-5 window, block
        errors), on the first strain_max of production, or from the given heat window starts."""
        series = self.series
        if strain_max is not None:
            keep = series["strain"] - self.start_strain <= strain_max + 1e-9
            series = {k: v[keep] for k, v in series.items()}
        start = steady_window(series)
        out = {}
        for key in ("mu", "nu"):
            values = series[key][start:]
            out[(key, None)] = (float(values.mean()), block_standard_error(values)[0])
        data = self.fluxes
        if strain_max is not None:
            data = data[data[:, 1] - self.start_strain <= strain_max + 1e-9]
        for k, tau in enumerate(TAUS):
            block = data[:, 2 + len(PER_FIELD) * k: 2 + len(PER_FIELD) * (k + 1)]
            if heat_starts is None:
                first = mser_truncation(block[:, 1])
            else:
                first = int(np.searchsorted(data[:, 1], heat_starts[k] - 1e-9))
            for n, name in enumerate(("q_cond", "q_conv")):
                values = block[first:, n]
                out[(name, tau)] = (float(values.mean()), block_standard_error(values)[0])
            (qc, ec), (qv, ev) = out[("q_cond", tau)], out[("q_conv", tau)]
            nu = qv / qc
            out[("Nu", tau)] = (nu, abs(nu) * float(np.hypot(ec / qc, ev / qv)))
        return out


# --- comparing ------------------------------------------------------------------------------

def output_label(out):
    key, tau = out
    return key if tau is None else f"{key}(tau={tau:g})"


def knob_points(inertial, knob, knobs, cases):
    """[{setting, wall, prep, values, ref}] of one knob at one I, the reference included."""
    if knob == "window":
        ref_n = STUDY[inertial]["grains"][-1]
        case = cases[spec_key(case_spec(inertial, N=ref_n, strain=paper_strain(inertial, ref_n)))]
        points = [dict(setting=w, wall=case.wall_at(w), best=case.best_wall(w),
                       prep=case.prepared_wall,
                       values=case.averages(strain_max=w)) for w in STUDY[inertial]["windows"]]
        points.append(dict(setting="full", wall=case.wall, best=case.best_wall(),
                           prep=case.prepared_wall,
                           values=case.averages(), strain=case.strain))
        for p in points[:-1]:
            p["strain"] = p["setting"]
    else:
        ref_setting = reference_setting(inertial, knob)
        members = [(s, cases[spec_key(spec)]) for s, spec in knobs[(inertial, knob)]]
        ref_case = dict(members)[ref_setting]
        # the strides share one trajectory: average their heat on the reference's window
        starts = ref_case.heat_starts() if knob == "stride" else None
        points = [dict(setting=s, wall=c.wall, best=c.best_wall(), prep=c.prepared_wall,
                       steps_per_build=c.params["production_steps"] / max(c.builds, 1),
                       values=c.averages(heat_starts=starts), strain=c.strain)
                  for s, c in members]
    ref = [p for p in points if p["setting"] == reference_setting(inertial, knob)][0]
    for p in points:
        p["ref"] = p is ref
        p["cmp"] = {}
        for out in OUTPUTS:
            (v, e), (r, er) = p["values"][out], ref["values"][out]
            p["cmp"][out] = dict(value=v, err=e, ref=r, ref_err=er, sys=v - r,
                                 stat=e if p is ref else math.hypot(e, er))
    return points


def verdict(knob, c, paper_err, factor):
    """'ok': |sys| inside the paper protocol's error; '?': outside it but inside twice the
    noise of the difference (the block errors in quadrature, times the replicas' calibration
    factor): not resolved; '!': larger than both, a resolved systematic error. The strides
    share one trajectory: their differences carry no noise."""
    noise = 0.0 if knob == "stride" else 2.0 * factor * c["stat"]
    if abs(c["sys"]) <= paper_err:
        return "ok"
    return "?" if abs(c["sys"]) <= noise else "!"


def calibration(reps):
    """Scatter of the chaos replicas against their block errors, per output."""
    out = {}
    for o in OUTPUTS:
        vals = np.array([c.averages()[o][0] for c in reps])
        errs = np.array([c.averages()[o][1] for c in reps])
        std = float(vals.std(ddof=1))
        out[o] = dict(values=vals, mean=float(vals.mean()), std=std, err=float(errs.mean()),
                      factor=max(1.0, std / float(errs.mean())))
    return out


def analyse():
    knobs = study_cases()
    cases = {}
    for members in knobs.values():
        for _, spec in members:
            if spec_key(spec) not in cases:
                cases[spec_key(spec)] = Case(spec)
    result = {}
    for inertial in STUDY:
        paper = cases[spec_key(case_spec(inertial, N=PAPER_N, strain=PAPER_STRAIN))]
        paper_vals = paper.averages()
        reps = [cases[spec_key(spec)] for _, spec in knobs[(inertial, "replica")]]
        calib = calibration(reps)
        entry = {"paper": paper_vals, "paper_case": paper, "knobs": {}, "calib": calib,
                 "replicas": reps}
        for knob in ("stride", "dt", "N", "window", "skin"):
            points = knob_points(inertial, knob, knobs, cases)
            for p in points:
                p["verdict"] = {out: ("ref" if p["ref"] else
                                      verdict(knob, p["cmp"][out], paper_vals[out][1],
                                              calib[out]["factor"]))
                                for out in OUTPUTS}
            entry["knobs"][knob] = points
        # the strides: one trajectory, bit for bit
        stride_cases = [cases[spec_key(spec)] for _, spec in knobs[(inertial, "stride")]]
        texts = [open(os.path.join(c.dir, "timeseries.dat")).read() for c in stride_cases]
        entry["stride_identical"] = all(t == texts[0] for t in texts)
        entry["stride_mu"] = [c.summary["mu"] for c in stride_cases]
        # the runner's summary against our recomputation (same procedure, same window)
        entry["check"] = max(abs(c.averages()[("q_conv", TAUS[-1])][0] -
                                 c.summary["heat"][-1]["q_conv"]) +
                             abs(c.averages()[("mu", None)][0] - c.summary["mu"])
                             for c in cases.values() if c.spec["I"] == inertial)
        entry["lost"] = sum(c.summary.get("lost_atoms", 0) for c in cases.values()
                            if c.spec["I"] == inertial)
        entry["unsteady"] = [os.path.basename(c.dir) for c in cases.values()
                             if c.spec["I"] == inertial and not c.summary.get("steady", True)]
        result[inertial] = entry
    return result, cases


# --- writing --------------------------------------------------------------------------------

def setting_text(knob, s):
    if knob == "window":
        return "full" if s == "full" else f"first {s:g}"
    return f"{s:g}"


def write_csv(result, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["I", "knob", "setting", "reference", "strain", "wall_s", "best_part_wall_s",
                    "prepared_wall_s",
                    "output", "value", "err", "ref_value", "ref_err", "sys", "stat",
                    "paper_err", "verdict"])
        for inertial, entry in result.items():
            for knob, points in entry["knobs"].items():
                for p in points:
                    for out in OUTPUTS:
                        c = p["cmp"][out]
                        w.writerow([f"{inertial:g}", knob, p["setting"], int(p["ref"]),
                                    f"{p['strain']:.4g}", f"{p['wall']:.2f}", f"{p['best']:.2f}",
                                    f"{p['prep']:.2f}",
                                    output_label(out), f"{c['value']:.8g}", f"{c['err']:.4g}",
                                    f"{c['ref']:.8g}", f"{c['ref_err']:.4g}", f"{c['sys']:.4g}",
                                    f"{c['stat']:.4g}", f"{entry['paper'][out][1]:.4g}",
                                    p["verdict"][out]])


def pct(x, ref):
    return 100.0 * x / abs(ref) if ref else float("nan")


def cell(p, out):
    c = p["cmp"][out]
    if p["ref"]:
        return f"{c['value']:.4g} ± {c['err']:.2g}"
    mark = {"ok": "", "?": " ?", "!": " **!**"}[p["verdict"][out]]
    return f"{pct(c['sys'], c['ref']):+.2f} ± {pct(c['stat'], c['ref']):.2f} %{mark}"


def recommend(result):
    """Per knob, the cheapest setting whose outputs are all 'ok' at every I (or, failing
    that, none '!'), with the worst |sys| / paper error."""
    rec = {}
    for knob, choices in (("stride", KNOBS["stride"][1]), ("dt", KNOBS["dt"][1]),
                          ("skin", KNOBS["skin"][1]), ("N", (1000, 2000, 5000))):
        rows = []
        for s in choices:
            verdicts, ratio, wall = [], 0.0, 0.0
            for inertial, entry in result.items():
                for p in entry["knobs"][knob]:
                    if p["setting"] == s:
                        wall += p["wall"]
                        for out in OUTPUTS:
                            v = p["verdict"][out]
                            verdicts.append(v)
                            if not p["ref"]:
                                ratio = max(ratio, abs(p["cmp"][out]["sys"]) /
                                            entry["paper"][out][1])
            rows.append(dict(setting=s, wall=wall, all_ok=all(v in ("ok", "ref") for v in verdicts),
                             none_bad="!" not in verdicts, ratio=ratio,
                             unresolved=verdicts.count("?"), bad=verdicts.count("!")))
        ok = [r for r in rows if r["all_ok"]] or [r for r in rows if r["none_bad"]]
        rec[knob] = dict(rows=rows, best=min(ok, key=lambda r: r["wall"]) if ok else None)
    return rec


def write_md(result, cases, rec, path):
    lines = ["# What accuracy costs in time", "",
             "Written by `make accuracy` (tools/accuracy.py) from the cases in cases/accuracy/ "
             "(run through cases/run_case.py, 1 rank each, 2 at a time on 2 cores). Every case: "
             "kappa = 1e-3, rolling and twisting torques, tau = 1 and 100, 2 strain of warm-up "
             "(the prepared state) before the measured production strain; defaults 2000 grains, "
             "50 steps per contact, heat every 10 steps, skin 0.1 d.", "",
             "Each cell: systematic error (value - reference) ± the statistical error of the "
             "point and of the reference in quadrature, both in % of the reference value; the "
             "reference row gives the value ± its standard error (block averaging, "
             "Flyvbjerg-Petersen; MSER-5 window, as the runner averages). Marks: none = |sys| "
             "inside the paper protocol's statistical error (5000 grains, 10 strain, last table "
             "row of each I); `?` = outside it but inside twice the noise of the difference "
             "(the ± times the replica calibration factor below): not resolved by these runs; "
             "**!** = larger than both (a resolved systematic error). The strides share one "
             "trajectory, so for them any |sys| beyond the paper's error counts as **!**. Wall "
             "s: the production run's wall time (1 core, another case running on the other "
             "core; the window rows pro rata of the parts' loop times); best-part s: the same "
             "steps at the speed of the case's fastest part, less sensitive to what ran beside "
             "it (the plot's abscissa); prep s: the shared warm-up's.", ""]
    for inertial, entry in result.items():
        paper = entry["paper_case"]
        lines += [f"## I = {inertial:g}", "",
                  f"Production strain {STUDY[inertial]['strain']:g} per case (5000 grains: "
                  f"{paper_strain(inertial, PAPER_N):g}). Strides: mechanics bit for bit "
                  f"identical = {'yes' if entry['stride_identical'] else 'NO'} (mu = " +
                  ", ".join(f"{m:.6f}" for m in entry["stride_mu"]) +
                  "); their heat averages are taken on the reference's window, so their "
                  "differences carry no noise: the ± beside them is the noise each would have "
                  "alone, not the noise of the difference.", ""]
        head = "| knob | setting | wall s | best-part s | prep s | " + " | ".join(
            output_label(o) for o in OUTPUTS) + " |"
        lines += [head, "|" + "---|" * (5 + len(OUTPUTS))]
        for knob, points in entry["knobs"].items():
            for p in points:   # in the order of the settings
                tag = " (ref)" if p["ref"] else ""
                lines.append(f"| {knob} | {setting_text(knob, p['setting'])}{tag} | "
                             f"{p['wall']:.0f} | {p['best']:.0f} | {p['prep']:.0f} | " +
                             " | ".join(cell(p, o) for o in OUTPUTS) + " |")
        pv = entry["paper"]
        lines.append(f"| paper protocol | {PAPER_N} grains, {paper.strain:.1f} strain | "
                     f"{paper.wall:.0f} | {paper.best_wall():.0f} | {paper.prepared_wall:.0f} | " +
                     " | ".join(f"± {pct(pv[o][1], pv[o][0]):.2f} %" for o in OUTPUTS) + " |")
        lines += ["", "Calibration of the error bars by chaos replicas of the default case "
                  "(2000 grains; the skins give the same statistics with another roundoff, the "
                  "seeds another packing): their scatter against the mean block error of one "
                  "run. The calibration factor max(1, scatter / block error) multiplies the "
                  "noise of the differences in the marks above.", "",
                  "| output | " + " | ".join(l for l, _ in REPLICAS) +
                  " | replica mean | replica scatter (std) | mean block error | factor |",
                  "|" + "---|" * (5 + len(REPLICAS))]
        for o in OUTPUTS:
            cal = entry["calib"][o]
            lines.append(f"| {output_label(o)} | " + " | ".join(f"{v:.4g}" for v in cal["values"])
                         + f" | {cal['mean']:.4g} | {cal['std']:.2g} | {cal['err']:.2g} | "
                         f"{cal['std'] / cal['err']:.2f} |")
        lines += ["", f"Window rows: wall time of the first strain pro rata of the parts' loop "
                  f"times. Lost grains: {entry['lost']}; unsteady cases: "
                  f"{', '.join(entry['unsteady']) or 'none'}; summary.json against the "
                  f"recomputation: {entry['check']:.1e}.", ""]
    core = sum(c.wall for c in cases.values())
    prep = {}
    for c in cases.values():
        prep[c.params["prepared"]] = c.prepared_wall
    lines += ["## Cost of the study", "",
              f"{len(cases)} cases, {len(prep)} prepared states: {core:.0f} s of production and "
              f"{sum(prep.values()):.0f} s of warm-up, {core + sum(prep.values()):.0f} core-s "
              "in all."]
    history = os.path.join(CASES_DIR, "study_runs.json")
    if os.path.exists(history):
        runs = [r for r in json.load(open(history)) if r["ran"]]
        lines.append("Invocations that ran cases: " + "; ".join(
            f"{r['date']}: {r['ran']} case(s), {r['wall_s']:.0f} s wall" for r in runs) + ".")
    lines += ["", "## Each setting, over both I and all outputs", "",
              "Largest |sys| in units of the paper protocol's statistical error, and the count "
              "of `?` (unresolved) and **!** (resolved) marks; a setting is inside everywhere "
              "when it has neither. The reference of each knob is inside by definition.", ""]
    for knob, r in rec.items():
        rows = "; ".join(f"{x['setting']:g}: {x['ratio']:.2f}, {x['unresolved']} ?, "
                         f"{x['bad']} !{' (inside everywhere)' if x['all_ok'] else ''}"
                         for x in r["rows"])
        lines.append(f"- {KNOB_LABEL[knob]}: {rows}.")
    lines += [""] + reasoning(result) + [""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def reasoning(result):
    """The recommended preset and why, from the numbers above."""
    def pt(entry, knob, setting):
        return [p for p in entry["knobs"][knob] if p["setting"] == setting][0]

    def rel(entry, knob, setting, out):
        c = pt(entry, knob, setting)["cmp"][out]
        return pct(c["sys"], c["ref"])

    def paper_rel(entry, out):
        v, e = entry["paper"][out]
        return pct(e, v)

    Is = list(result)
    lo, hi = Is[0], Is[-1]
    out = []
    # stride
    worst = {}
    for st in KNOBS["stride"][1][1:]:
        best = (0.0, None, None)
        for inertial, entry in result.items():
            for o in OUTPUTS:
                r = abs(pt(entry, "stride", st)["cmp"][o]["sys"]) / entry["paper"][o][1]
                if r > best[0]:
                    best = (r, inertial, o)
        worst[st] = best
    cost = {i: {st: pt(e, "stride", st)["best"] for st in KNOBS["stride"][1]}
            for i, e in result.items()}
    identical = all(e["stride_identical"] for e in result.values())
    r10, i10, o10 = worst[10]
    r50, i50, o50 = worst[50]
    out.append(
        "**Heat stride: keep `--heat-every 10`.** The five strides run one mechanical trajectory "
        f"bit for bit ({'mu identical' if identical else 'NOT identical'} at every I), so value "
        "- reference is the stride's own error, with no noise in it. Its worst case, in units "
        "of the paper protocol's statistical error: " + ", ".join(
            f"stride {st}: {worst[st][0]:.2f} ({output_label(worst[st][2])} at I = "
            f"{worst[st][1]:g})" for st in worst) +
        f"; at I = {hi:g} q_cond(tau=1) is {rel(result[hi], 'stride', 10, ('q_cond', 1.0)):+.2f} "
        f"% at stride 10 and {rel(result[hi], 'stride', 50, ('q_cond', 1.0)):+.2f} % at 50 "
        f"against a paper error of ± {paper_rel(result[hi], ('q_cond', 1.0)):.2f} %, while "
        "q_conv and Nu move by at most a few % against their ± 25-28 %. Conduction slightly "
        "underestimates q_cond as the stride grows, and more at the larger I (presumably "
        "because more contacts there are brief collisions, sampled by fewer conduction steps). Every stride up to "
        "50 stays inside the paper's error, so the cheapest admissible is 50; but the cost "
        "barely moves above 10 (best-part production seconds: " + "; ".join(
            f"I = {i:g}: " + ", ".join(f"{st}: {c:.0f}" for st, c in cost[i].items())
            for i in Is) +
        f") — stride 1 costs {100 * (cost[lo][1] / cost[lo][10] - 1):.0f} % (I = {lo:g}) and "
        f"{100 * (cost[hi][1] / cost[hi][10] - 1):.0f} % (I = {hi:g}) more than 10, stride 50 "
        f"saves {100 * (1 - cost[lo][50] / cost[lo][10]):.0f} % and "
        f"{100 * (1 - cost[hi][50] / cost[hi][10]):.0f} % — whereas its error grows from "
        f"{r10:.2f} to {r50:.2f} of the paper's error bar. Stride 10 keeps the margin at the "
        "price of a few % at most.")
    # dt
    parts = []
    for inertial, entry in result.items():
        noise = math.sqrt(2.0) * entry["calib"][("mu", None)]["std"]
        for spc in (25, 50):
            c = pt(entry, "dt", spc)["cmp"][("mu", None)]
            parts.append(f"I = {inertial:g}, {spc} steps: mu {pct(c['sys'], c['ref']):+.2f} % "
                         f"= {abs(c['sys']) / entry['paper'][('mu', None)][1]:.1f} paper errors, "
                         f"{abs(c['sys']) / noise:.1f} times the replica noise of a "
                         "difference")
    dt_cost = {i: (pt(e, "dt", 50)["best"], pt(e, "dt", 100)["best"], pt(e, "dt", 25)["best"])
               for i, e in result.items()}
    out.append(
        "**Time step: keep 50 steps per contact; not 25.** Against the block errors (times the "
        "calibration factor, never below 1) no output moves by more than twice the noise of "
        "the difference; the largest moves are in mu (" + "; ".join(parts) + "; the replica "
        "noise is sqrt(2) times the scatter of the five 2000-grain replicas). At I = "
        f"{lo:g} 25 steps lands closer to 100 than 50 does, so those moves are noise. At I = "
        f"{hi:g} mu falls monotonically with the coarser step, and the replicas (whose scatter "
        "there is smaller than the block errors) put 25 steps about three noise units below "
        "100: a dt error of about 1 % in mu, three times the paper's error bar. 100 steps (best-part s, "
        "25/50/100: " + "; ".join(f"I = {i:g}: {c[2]:.0f}/{c[0]:.0f}/{c[1]:.0f}"
                                   for i, c in dt_cost.items()) + ") costs 1.5 to 2 times as much as 50 for "
        "no resolved gain.")
    # N: the replicas' mean (five 2000-grain runs) against the reference
    parts = []
    for inertial, entry in result.items():
        ref = pt(entry, "N", reference_setting(inertial, "N"))
        bits = []
        for o in (("mu", None), ("nu", None), ("q_cond", 1.0), ("q_conv", 100.0)):
            cal, (r, er) = entry["calib"][o], ref["values"][o]
            noise = math.hypot(cal["std"] / math.sqrt(len(REPLICAS)), er)
            bits.append(f"{output_label(o)} {pct(cal['mean'] - r, r):+.2f} ± "
                        f"{pct(noise, r):.2f} %")
        parts.append(f"I = {inertial:g} (against {ref['setting']} grains): " + ", ".join(bits))
    out.append(
        "**Grains: 2000 for exploration, 5000 (the paper's) for mu at the paper's precision.** "
        "Single runs cannot resolve the size effect (every N point is inside twice its "
        "calibrated noise). The mean of the five 2000-grain replicas does better: " +
        "; ".join(parts) + ". At I = " f"{lo:g} 2000 grains agree with 5000 within errors; at "
        f"I = {hi:g} mu of 2000 grains lies below 10000 grains by about three of these errors "
        "(twice the paper's error bar) while 1000 grains does not follow the trend, so a size "
        "effect on mu of about 1 % at high I is suggested, not established. The cost is about "
        "linear in N (best-part s per strain: " + "; ".join(
            f"I = {i:g}: " + ", ".join(f"{p['setting']}: {p['best'] / p['strain']:.1f}"
                                       for p in sorted(e['knobs']['N'], key=lambda p: p['best']))
            for i, e in result.items()) + ").")
    # window
    e_lo = result[lo]
    out.append(
        "**Averaging window: keep 10 strain of production (the paper's 100 snapshots) after "
        "the 2-strain warm-up; never less than 5.** The first 5 strain of the reference runs "
        "agree with their full 10 strain inside the paper's error for every output but one "
        f"(nu at I = {lo:g}, {rel(e_lo, 'window', 5.0, ('nu', None)):+.2f} %, unresolved). The "
        "first 1 strain is biased, not only noisy: the heat starts from T = G y, and "
        f"q_cond(tau=100) relaxes over about a strain ({rel(e_lo, 'window', 1.0, ('q_cond', 100.0)):+.2f} "
        f"% at I = {lo:g}, a resolved error), too short a window for MSER-5 to cut; nu of the "
        "first strain is also high by " f"{rel(e_lo, 'window', 1.0, ('nu', None)):+.2f} % (I = {lo:g}) "
        f"and {rel(result[hi], 'window', 1.0, ('nu', None)):+.2f} % (I = {hi:g}). Block errors of short windows are "
        "lower bounds (they never reach their plateau): e.g. mu over 1 strain at I = "
        f"{lo:g} claims ± {pct(pt(e_lo, 'window', 1.0)['values'][('mu', None)][1], e_lo['paper'][('mu', None)][0]):.2f} %, "
        f"less than the full window's ± {paper_rel(e_lo, ('mu', None)):.2f} %.")
    # skin
    skin_cost = {i: {sk: pt(e, "skin", sk)["best"] for sk in KNOBS["skin"][1]}
                 for i, e in result.items()}
    out.append(
        "**Neighbour skin: keep 0.1 d.** It changes only the roundoff (the lists are exact "
        "at any skin), so its points are chaos replicas: their differences are noise, as large "
        "as the seeds' (calibration table). Its cost (best-part s: " + "; ".join(
            f"I = {i:g}: " + ", ".join(f"{sk:g}: {c:.0f}" for sk, c in v.items())
            for i, v in skin_cost.items()) +
        ") is flat at I = " f"{lo:g}; at I = {hi:g}, where the grains move further per step, "
        f"0.05 d costs {100 * (skin_cost[hi][0.05] / skin_cost[hi][0.1] - 1):+.0f} % and 0.2 d "
        f"{100 * (skin_cost[hi][0.2] / skin_cost[hi][0.1] - 1):+.0f} %: the lists are rebuilt "
        "every " + "/".join(f"{pt(result[hi], 'skin', sk)['steps_per_build']:.1f}"
                            for sk in KNOBS['skin'][1]) +
        f" steps at I = {hi:g} (skin 0.05/0.1/0.2 d), every " + "/".join(
            f"{pt(result[lo], 'skin', sk)['steps_per_build']:.0f}" for sk in KNOBS['skin'][1]) +
        f" at I = {lo:g}. 0.2 d would save a little at high I only, at the edge of the timing noise of "
        "a case run beside another.")
    cal_lo = max(e["calib"][o]["std"] / e["calib"][o]["err"] for o in OUTPUTS
                 for e in [result[lo]])
    cal_hi = max(e["calib"][o]["std"] / e["calib"][o]["err"] for o in OUTPUTS
                 for e in [result[hi]])
    out.append(
        "**The preset: 5000 grains, 50 steps per contact, heat every 10 steps, skin 0.1 d, "
        "2 strain of warm-up, 10 strain of production** — the present defaults, with the "
        "paper's N and strain. Its systematic errors are all below the statistical error of "
        "the paper's protocol (the stride's, measured without noise, at most "
        f"{r10:.2f} of it; the others not resolved). The error bars themselves are the weaker "
        "link: at I = " f"{lo:g} the scatter of the five replicas is up to {cal_lo:.1f} times "
        "the block error of one run (2-2.6 for mu, q_cond(tau=1), q_conv and Nu; q_conv comes "
        "in bursts of a few snapshots), at I = "
        f"{hi:g} at most {cal_hi:.1f} times (block errors there are conservative, the replicas' "
        "scatter is 0.2-0.6 of them for everything but nu). Quote "
        "errors from independent seeds where they matter, rather than from one run's blocks.")
    return ["## Recommended preset: the reasoning", ""] + [x + "\n" for x in out]


COLORS = {"stride": "C0", "dt": "C1", "N": "C2", "window": "C3", "skin": "C4"}


def plot(result, path):
    import matplotlib
    matplotlib.use("agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ncol = 4
    nrow = len(result) * (-(-len(OUTPUTS) // ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.3 * nrow))
    row = 0
    for inertial, entry in result.items():
        for k, out in enumerate(OUTPUTS):
            ax = axes[row + k // ncol, k % ncol]
            pv, pe = entry["paper"][out]
            ax.axhline(pct(pe, pv), color="0.4", lw=1.0, ls=":")
            for knob, points in entry["knobs"].items():
                pts = points   # in the order of the settings
                color = COLORS[knob]
                x = [p["best"] for p in pts]
                stat = [pct(p["cmp"][out]["stat"], p["cmp"][out]["ref"]) for p in pts]
                ax.plot(x, stat, color=color, ls="--", lw=0.8, marker="o", mfc="none", ms=3.5)
                sys_pts = [(p["best"], abs(pct(p["cmp"][out]["sys"], p["cmp"][out]["ref"])), p)
                           for p in pts if not p["ref"]]
                sys_pts = [(xi, max(yi, 1e-4), p) for xi, yi, p in sys_pts]
                ax.plot([xi for xi, _, _ in sys_pts], [yi for _, yi, _ in sys_pts], color=color,
                        lw=1.4, marker="o", ms=4)
                for xi, yi, p in sys_pts:
                    ax.annotate(setting_text(knob, p["setting"]).replace("first ", ""),
                                (xi, yi), fontsize=6, color=color, xytext=(2, 2),
                                textcoords="offset points")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"I = {inertial:g}: {output_label(out)}", fontsize=9)
            ax.set_xlabel("production wall time, best-part (s, 1 core)", fontsize=8)
            ax.set_ylabel("error / |reference|  (%)", fontsize=8)
            ax.tick_params(labelsize=7)
        row += -(-len(OUTPUTS) // ncol)
    handles = [Line2D([], [], color=COLORS[k], lw=1.4, marker="o", ms=4, label=KNOB_LABEL[k])
               for k in COLORS]
    handles += [Line2D([], [], color="k", lw=1.4, marker="o", ms=4,
                       label="|systematic error| (value - ref; strides: no noise in it)"),
                Line2D([], [], color="k", lw=0.8, ls="--", marker="o", mfc="none", ms=3.5,
                       label="statistical error of the difference (ref: its own)"),
                Line2D([], [], color="0.4", lw=1.0, ls=":",
                       label="paper protocol's statistical error (5000 grains, 10 strain)")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("What accuracy costs in time: error against production wall time (at the speed of "
                 "each case's fastest part), one curve per knob (labels: settings; an error of exactly 0 is drawn at 1e-4 %)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.98))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report():
    result, cases = analyse()
    rec = recommend(result)
    os.makedirs(FIGURES, exist_ok=True)
    write_csv(result, os.path.join(FIGURES, "accuracy.csv"))
    write_md(result, cases, rec, os.path.join(FIGURES, "accuracy.md"))
    plot(result, os.path.join(FIGURES, "accuracy.png"))
    print(f"accuracy: wrote {FIGURES}/accuracy.md, .csv, .png")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once (at most 2 cores)")
    ap.add_argument("--no-run", action="store_true", help="only redraw from the finished cases")
    a = ap.parse_args(argv)
    os.makedirs(CASES_DIR, exist_ok=True)
    failed = [] if a.no_run else run_all(a.jobs)
    if failed:
        print("accuracy: some cases failed (see cases/accuracy/logs/); run again to resume them",
              file=sys.stderr)
        return 1
    report()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
