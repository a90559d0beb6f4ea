"""Run one case: derive its parameters, write its inputs, run LIGGGHTS through our driver, and
summarise it. Called by `make case`; all values arrive as text and are checked here.

    /usr/bin/python3 cases/run_case.py --I 1e-2 [--tau "1 100"] [--N 2000] [--strain 5] [--np 1]
                                       [--kappa 1e-3] [--seed 1] [--vtk-strain 1] ...

A case runs in stages, each one LIGGGHTS process that starts from the restart file of the one
before (so a run killed at any moment resumes from its last checkpoint, and gives the same bits
as an uninterrupted run on the same rank count, which goes through the very same files):
  prepare   compression and WARMUP_STRAIN of shear, kept in <cases>/prepared/<mechanics>/ and
            reused by every case of the same mechanics (any tau, any STRAIN);
  part k    CHECKPOINT_STRAIN of the measured STRAIN each (with heat, if tau are given), in
            <cases>/<name>.partial/; the parts' outputs are joined when the last one ends.
The case folder is renamed to cases/<name>/ only when it has finished, so a failed or
interrupted run never touches an earlier finished case.
"""

import argparse
import dataclasses
import fcntl
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
sys.path.insert(0, os.path.join(ROOT, "tools"))

import energy_budget  # noqa: E402
import granular_input  # noqa: E402
import packing  # noqa: E402
import params as P  # noqa: E402
from heat_summary import summarize_heat  # noqa: E402
from mechanics_summary import summarize  # noqa: E402

DRIVER = os.environ.get("DRYCONV_DRIVER", os.path.join(ROOT, "build", "dryconv"))
TEMPLATES = os.path.join(HERE, "templates")
FLUX_PER_FIELD = 4      # compute heat/fluxes: q_cond, q_conv, q_conv_eq3, STD(T~) per field

# Output schedule, in strain (converted to steps below). Every interval is a multiple of the
# series interval, and a part of the run a multiple of the profile window, so that no average
# straddles two parts.
SERIES_STRAIN = 0.01
PROFILE_SAMPLES = 10    # one mean v_x(y) profile per 10 series intervals (0.1 strain)
PROFILE_BIN = 0.05
THERMO_SERIES = 5       # a thermo line every 5 series intervals
FLUX_STRAIN = 0.1       # the paper: a snapshot every 0.1 strain, for the averages
# Transients (Fig. 3): the spikes of STD(v~) last a few tenths of strain (README, "Transients"),
# so a row every 0.01 strain resolves each by tens of points.
TRANSIENT_STRAIN = 0.01
CHECKPOINT_STRAIN = 1.0
# Stages of the stiff heat fields (fix heat/contact_conduction `method`): damped Chebyshev
# stages, or the Euler sub-steps that cases written before 2026-12-12 (no heat_method in their
# params.json) ran.
HEAT_METHODS = ("chebyshev", "euler")
HEAT_METHOD = "chebyshev"
LEGACY_DEFAULTS = {"heat_method": "euler"}
# Compression: the damped servo closes the cell at about 1 d per t_i; then it settles.
COMPRESS_DAMP = 1.0
COMPRESS_SETTLE_TIME = 20.0
PREPARED = "prepared"


class CaseError(Exception):
    """Something the user must fix; the message says what and how."""


def number(name, text, integer=False):
    """Parse a command-line value, naming the parameter when it is not a number."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise CaseError(f"{name}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise CaseError(f"{name}={text!r} must be finite")
    if integer:
        if value != int(value):
            raise CaseError(f"{name}={text!r} must be an integer")
        return int(value)
    return value


def positive(name, text, integer=False):
    value = number(name, text, integer)
    if value <= 0:
        raise CaseError(f"{name}={text!r} must be > 0")
    return value


def yes_no(name, text):
    if text not in ("yes", "no"):
        raise CaseError(f"{name}={text!r} must be 'yes' or 'no'")
    return text == "yes"


class Options:
    """What a case runs besides its physics: ranks, output and checkpoint intervals."""

    def __init__(self, ranks=1, vtk_strain=1.0, heat_every=P.HEAT_EVERY,
                 checkpoint_strain=CHECKPOINT_STRAIN, transient_strain=TRANSIENT_STRAIN,
                 flux_strain=FLUX_STRAIN, skin=granular_input.SKIN,
                 warmup_strain=P.WARMUP_STRAIN, energy_budget=False, heat_method=HEAT_METHOD):
        self.ranks, self.vtk_strain, self.heat_every = ranks, vtk_strain, heat_every
        self.heat_method = heat_method
        self.warmup_strain = warmup_strain
        self.energy_budget = energy_budget
        self.checkpoint_strain, self.transient_strain = checkpoint_strain, transient_strain
        self.flux_strain, self.skin = flux_strain, skin

    def as_dict(self):
        return {"np": self.ranks, "vtk_strain": self.vtk_strain, "heat_every": self.heat_every,
                "checkpoint_strain": self.checkpoint_strain,
                "transient_strain": self.transient_strain, "flux_strain": self.flux_strain,
                "skin": self.skin, "warmup_strain": self.warmup_strain,
                "energy_budget": self.energy_budget, "heat_method": self.heat_method}


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--I", required=True, help="inertial number, (0, 1]")
    ap.add_argument("--tau", default="", help="thermal number(s), space separated")
    ap.add_argument("--preset", default="quick", help="defaults of N and STRAIN: "
                    + ", ".join(f"{k} (N={v['grains']}, STRAIN={v['strain']:g})"
                                for k, v in P.PRESETS.items()))
    ap.add_argument("--N", default="", help="number of grains (default: the preset's)")
    ap.add_argument("--strain", default="", help="measured shear strain, after the warm-up "
                    "(default: the preset's)")
    ap.add_argument("--np", default="1", help="MPI ranks")
    ap.add_argument("--kappa", default="1e-3", help="sigma_yy / E, (0, 0.1)")
    ap.add_argument("--seed", default="1", help="seed of the initial packing")
    ap.add_argument("--servo-mass", default=str(P.SERVO_MASS),
                    help="servo mass M per unit area, in m/d^2")
    ap.add_argument("--torques", default="rolling_twisting",
                    help="contact torques: " + ", ".join(P.TORQUES))
    ap.add_argument("--polydispersity", default=str(P.POLYDISPERSITY),
                    help="diameters uniform in d (1 +/- p)")
    ap.add_argument("--steps-per-contact", default="50", help="Hertz contact time / time step")
    ap.add_argument("--heat-every", default=str(P.HEAT_EVERY), help="steps between conductions")
    ap.add_argument("--heat-method", default=HEAT_METHOD,
                    help="stages of the stiff heat fields: " + " or ".join(HEAT_METHODS) +
                    " (fixes/heat_conduction_law.h)")
    ap.add_argument("--skin", default=str(granular_input.SKIN), help="neighbour skin, in d")
    ap.add_argument("--warmup-strain", default=str(P.WARMUP_STRAIN),
                    help="strain sheared before the measured STRAIN (shared by the cases)")
    ap.add_argument("--vtk-strain", default="1", help="strain between VTK dumps")
    ap.add_argument("--flux-strain", default=str(FLUX_STRAIN),
                    help="strain between the flux snapshots that are averaged")
    ap.add_argument("--transient-strain", default=str(TRANSIENT_STRAIN),
                    help="strain between the rows of the transients table")
    ap.add_argument("--checkpoint-strain", default=str(CHECKPOINT_STRAIN),
                    help="strain between restart checkpoints")
    ap.add_argument("--energy-budget", nargs="?", const="yes", default="no",
                    help="yes: book the energy budget (fix energy/budget, +76 %% time): "
                    "energy_budget.<part>.dat, closure in summary.json")
    ap.add_argument("--cases-dir", default=HERE, help="where case folders go")
    ap.add_argument("--name", default="", help="folder name (default: from the parameters)")
    a = ap.parse_args(argv)
    if a.preset not in P.PRESETS:
        raise CaseError(f"PRESET={a.preset!r} is not known: use one of {', '.join(P.PRESETS)}")
    preset = P.PRESETS[a.preset]
    a.N = a.N or str(preset["grains"])
    a.strain = a.strain or f"{preset['strain']:g}"
    taus = [number("tau", t) for t in a.tau.split()]
    case = P.CaseParameters(
        inertial_number=number("I", a.I), kappa=number("KAPPA", a.kappa),
        grains=number("N", a.N, integer=True), seed=number("SEED", a.seed, integer=True),
        strain=number("STRAIN", a.strain), servo_mass=number("M", a.servo_mass), torques=a.torques,
        polydispersity=number("POLYDISPERSITY", a.polydispersity),
        steps_per_contact=number("STEPS_PER_CONTACT", a.steps_per_contact), tau=taus)
    ranks = number("NP", a.np, integer=True)
    if ranks < 1:
        raise CaseError(f"NP={a.np!r} must be >= 1")
    opts = Options(ranks=ranks, vtk_strain=positive("VTK_STRAIN", a.vtk_strain),
                   heat_every=positive("HEAT_EVERY", a.heat_every, integer=True),
                   checkpoint_strain=positive("CHECKPOINT_STRAIN", a.checkpoint_strain),
                   transient_strain=positive("TRANSIENT_STRAIN", a.transient_strain),
                   flux_strain=positive("FLUX_STRAIN", a.flux_strain),
                   skin=positive("SKIN", a.skin),
                   warmup_strain=number("WARMUP_STRAIN", a.warmup_strain),
                   energy_budget=yes_no("ENERGY_BUDGET", a.energy_budget),
                   heat_method=a.heat_method)
    if opts.heat_method not in HEAT_METHODS:
        raise CaseError(f"HEAT_METHOD={a.heat_method!r} is not known: use "
                        + " or ".join(HEAT_METHODS))
    if opts.warmup_strain < 0:
        raise CaseError(f"WARMUP_STRAIN={a.warmup_strain!r} must be >= 0")
    return case, opts, a.cases_dir, a.name


def mechanics_name(case, opts):
    """Name of the mechanics alone: the prepared state is shared by the cases with this name."""
    extra = ""
    if case.polydispersity != P.POLYDISPERSITY:
        extra += f"_poly{case.polydispersity:g}"
    if case.steps_per_contact != 50.0:
        extra += f"_spc{case.steps_per_contact:g}"
    if opts.skin != granular_input.SKIN:
        extra += f"_skin{opts.skin:g}"
    if opts.warmup_strain != P.WARMUP_STRAIN:
        extra += f"_warmup{opts.warmup_strain:g}"
    if opts.energy_budget:
        extra += "_budget"   # fix energy/budget adds contact-history slots from the warm-up on
    return (f"I{case.inertial_number:g}_kappa{case.kappa:g}_N{case.grains}"
            f"_M{case.servo_mass:g}_{case.torques}{extra}_seed{case.seed}")


def case_name(case, opts=None):
    opts = opts or Options()
    mech = mechanics_name(case, opts)
    if not case.tau:
        return mech
    tau = "_tau" + "-".join(f"{t:g}" for t in case.tau)
    heat = f"_every{opts.heat_every}" if opts.heat_every != P.HEAT_EVERY else ""
    if opts.heat_method != HEAT_METHOD:
        heat += f"_{opts.heat_method}"
    head, tail = mech.split("_kappa", 1)
    return f"{head}{tau}{heat}_kappa{tail}"


class Schedule:
    """Every interval of a case in steps, all multiples of the series interval `base` (itself a
    multiple of the servo interval, so that outputs see a freshly measured stress)."""

    def __init__(self, case, opts, box=None):
        per_strain = 1.0 / (case.shear_rate * case.timestep)
        self.base = P.SERVO_EVERY * max(1, round(SERIES_STRAIN * per_strain / P.SERVO_EVERY))
        base_strain = self.base / per_strain

        def every(strain):
            return self.base * max(1, round(strain / base_strain))

        self.window = self.base * PROFILE_SAMPLES           # profiles; parts are multiples
        self.thermo = self.base * THERMO_SERIES
        self.flux = every(opts.flux_strain)
        self.transient = every(opts.transient_strain)
        self.vtk = every(opts.vtk_strain)
        self.part = self.window * max(1, round(opts.checkpoint_strain / (10 * base_strain)))
        self.production = self.window * max(1, round(case.strain / (10 * base_strain)))
        self.parts = -(-self.production // self.part)
        if box is not None:
            width, height0, _ = box
            compress_time = 2.0 * max(height0 - width, 0.0) / COMPRESS_DAMP + COMPRESS_SETTLE_TIME
            self.compress = int(math.ceil(compress_time / case.timestep))
            # production starts on a multiple of the profile window
            end = self.compress + every(opts.warmup_strain)
            self.warmup = -(-end // self.window) * self.window - self.compress

    def part_steps(self, k):
        return min(self.part, self.production - (k - 1) * self.part)


def variables(case, opts, sched, part, grain_volume):
    """The LIGGGHTS variables the templates read, all derived from the case."""
    out = {
        "skin": opts.skin,
        "youngs": case.youngs_modulus,
        "poisson": P.POISSON,
        "restitution": P.RESTITUTION,
        "friction": P.FRICTION,
        "dt": case.timestep,
        "grain_volume": grain_volume,
        "servo_mass": case.servo_mass,
        "servo_every": P.SERVO_EVERY,
        "max_overlap": P.MAX_OVERLAP,
        "torques_on": int(case.torques != "none"),
        "energy_budget_on": int(opts.energy_budget),
        "rolling": "yes" if case.torques != "none" else "no",
        "twisting": "yes" if case.torques == "rolling_twisting" else "no",
        "shear_rate": case.shear_rate,
        "thermo_every": sched.thermo,
        "series_every": sched.base,
        "profile_sample": sched.base,
        "profile_repeat": PROFILE_SAMPLES,
        "profile_every": sched.window,
        "profile_bin": PROFILE_BIN,
        "vtk_every": sched.vtk,
        "part": part,
    }
    if case.tau:
        # k_s = 1, c = tau, gradient 1: fluxes come out in units of q_s = k_s G directly
        out.update(gradient=1.0, capacities=" ".join(f"{t:.12g}" for t in case.tau),
                   flux_every=sched.flux, transient_every=sched.transient,
                   heat_every=opts.heat_every, heat_method=opts.heat_method)
    return out


def variable_lines(values):
    lines = ["# Written by cases/run_case.py: every value below is derived in cases/params.py."]
    for key, value in values.items():
        if isinstance(value, str):
            lines.append(f'variable        {key} string "{value}"')
        else:
            text = f"{value:.12g}" if isinstance(value, float) else str(value)
            lines.append(f"variable        {key} equal {text}")
    return "\n".join(lines) + "\n\n"


def template(name):
    with open(os.path.join(TEMPLATES, name)) as f:
        return f.read()


def theta_columns(case):
    if not case.tau:
        return ""
    if len(case.tau) == 1:
        return "f_heat_theta"
    return " ".join(f"f_heat_theta[{k + 1}]" for k in range(len(case.tau)))


def heat_block(case):
    """heat.in with its rows filled in: they depend on the number of thermal numbers."""
    count = FLUX_PER_FIELD * len(case.tau) + 1
    flux_vars = "".join(f"variable        flux_{k} equal c_fluxes[{k}]\n"
                        for k in range(1, count + 1))
    row = "${step} ${strain} " + " ".join(f"${{flux_{k}}}" for k in range(1, count + 1))
    n = len(case.tau)
    budget_vars = "".join(f"variable        heat_{k} equal f_heat[{k}]\n" for k in range(1, n + 1))
    budget_vars += f"variable        advected equal f_heat[{n + 2}]\n"
    budget_row = " ".join(f"${{heat_{k}}}" for k in range(1, n + 1)) + " ${advected}"
    return (template("heat.in").replace("@FLUX_VARIABLES@\n", flux_vars)
            .replace("@FLUX_ROW@", row).replace("@BUDGET_VARIABLES@\n", budget_vars)
            .replace("@BUDGET_ROW@", budget_row))


def prepare_input(case, opts, sched, grain_volume):
    """Compression of the packing and the shear warm-up, ending in prepared.restart."""
    values = dict(variables(case, opts, sched, "prepare", grain_volume), compress_damp=COMPRESS_DAMP,
                  compress_steps=sched.compress, warmup_steps=sched.warmup)
    start_flow = ("# start from the mean flow, centred on the cell, that the images impose\n"
                  "variable        u_half equal 0.5*${shear_rate}*ly\n"
                  "variable        y_bottom equal ylo\n"
                  "variable        y_top equal yhi\n"
                  "velocity        all ramp vx -${u_half} ${u_half} y ${y_bottom} ${y_top} "
                  "sum yes units box\n")
    text = (template("setup.in").replace("@READ@", "read_data       packing.data")
            + template("compress.in")
            + template("shear.in").replace("@START_FLOW@\n", start_flow)
            + "run             ${warmup_steps}\nwrite_restart   prepared.restart\n")
    return variable_lines(values) + text


def part_input(case, opts, sched, k, grain_volume):
    """Part k of the measured strain, from the restart of part k-1 (part 0: the prepared state)."""
    values = variables(case, opts, sched, k, grain_volume)
    values["part_steps"] = sched.part_steps(k)
    text = template("setup.in").replace("@READ@", f"read_restart    part{k - 1}.restart")
    if case.tau:
        text += heat_block(case)
    text += (template("shear.in").replace("@START_FLOW@\n", "")
             + template("dumps.in").replace("@THETA_COLUMNS@", theta_columns(case))
             + (energy_budget.template_lines("energy", "${series_every}", k)[1]
                if opts.energy_budget else "")
             + "run             ${part_steps}\n"
             + f"write_restart   part{k}.restart   # for our driver only (it holds our fixes' "
               "state)\n")
    if k == sched.parts:
        text += "write_data      sheared.data   # plain LIGGGHTS data: positions, velocities, box\n"
    return variable_lines(values) + text


def command(ranks, input_file, log="log.liggghts"):
    if not os.access(DRIVER, os.X_OK):
        raise CaseError(f"the driver {DRIVER} is not built: run `make build` (or `make case`, "
                        "which builds it)")
    cmd = [DRIVER, "-in", input_file, "-log", log]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + cmd
    return cmd


def mpi_environment():
    env = dict(os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    # Open MPI's shared-memory transport sends messages above its eager limit (4 kB) through
    # a rendezvous and a process_vm_readv system call; a ghost exchange of one heat field
    # across two ranks is ~8 kB, one per sub-step. At 64 kB, measured here with 2 ranks:
    # the sheared cell +2 % steps/s, 8 heat fields from tau = 0.01 +7 % (14 % over the cell
    # instead of 20 %). Only the shared-memory (vader) transport reads it; set it to override.
    env.setdefault("OMPI_MCA_btl_vader_eager_limit", "65536")
    return env


LOOP_TIME = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps")


def loop_times(text):
    """(seconds, steps) of every run in a LIGGGHTS output."""
    return [(float(t), int(n)) for t, n in LOOP_TIME.findall(text)]


THERMO_ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+([-+0-9.eE]+)")


class Progress:
    """Prints `[label] what: strain done / target, elapsed, time left` every 10 s at most,
    the time left from the speed of the current stage."""

    def __init__(self, label):
        self.label, self.start, self.last = label, time.time(), 0.0

    def stage(self, what, strain_from, done_before, target):
        self.what, self.strain_from, self.done_before, self.target = (what, strain_from,
                                                                      done_before, target)
        self.t0, self.s0 = None, None

    def thermo(self, strain):
        now = time.time()
        done = self.done_before + strain - self.strain_from
        if self.t0 is None:
            self.t0, self.s0 = now, done
        elif now - self.last > 10.0 and done > self.s0:
            left = (now - self.t0) * (self.target - done) / (done - self.s0)
            print(f"[{self.label}] {self.what}: strain {done:.2f} / {self.target:g}, "
                  f"{now - self.start:.0f} s elapsed, ~{left:.0f} s left", flush=True)
            self.last = now


def run_liggghts(work, cmd, progress=None, stdout="stdout.txt"):
    """Run the driver in `work`, saving its output; feed the progress line as it goes."""
    start = time.time()
    shearing = False
    last_lines = []
    with open(os.path.join(work, stdout), "w", buffering=1) as log:   # tail -f shows it live
        proc = subprocess.Popen(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", env=mpi_environment(), bufsize=1)
        for line in proc.stdout:
            log.write(line)
            last_lines = (last_lines + [line.rstrip()])[-30:]
            if line.split()[:3] == ["Step", "Atoms", "strain"]:
                shearing = True
            m = THERMO_ROW.match(line)
            if m and shearing and progress:
                progress.thermo(float(m.group(3)))
        proc.wait()
    if proc.returncode != 0:
        errors = [l for l in last_lines if l.startswith("ERROR")]
        reason = errors[0] if errors else "\n".join(last_lines[-5:])
        if "Lost atoms" in reason:
            reason += ("\n  Grains left the cell: the run diverged. Use a smaller time step "
                       "(--steps-per-contact 100), or check KAPPA and I.")
        raise CaseError(f"LIGGGHTS stopped (exit {proc.returncode}) in {work}:\n  {reason}\n"
                        f"The full output is in {os.path.join(work, stdout)}.")
    return time.time() - start


def last_thermo_strain(path):
    strain = None
    with open(path) as f:
        for line in f:
            m = THERMO_ROW.match(line)
            if m:
                strain = float(m.group(3))
    return strain


def write_prepare(work, case, opts):
    """The initial packing and in.prepare in `work`; returns the schedule and grain volume."""
    positions, diameters, box = packing.dilute_packing(case.grains, case.cell_width,
                                                       case.polydispersity, case.seed)
    packing.write_data_file(os.path.join(work, "packing.data"), positions, diameters, box,
                            P.DENSITY)
    grain_volume = float((math.pi / 6.0 * diameters**3).sum())
    sched = Schedule(case, opts, box)
    with open(os.path.join(work, "in.prepare"), "w") as f:
        f.write(prepare_input(case, opts, sched, grain_volume))
    return sched, grain_volume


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
        full, grain_volume = write_prepare(work, case, opts)
        progress.stage("warm-up", 0.0, 0.0, opts.warmup_strain)
        wall = run_liggghts(work, command(opts.ranks, "in.prepare", "log.prepare"), progress,
                            "stdout.prepare.txt")
        record = {"mechanics": case.as_dict(), "np": opts.ranks, "skin": opts.skin,
                  "grain_volume": grain_volume, "compress_steps": full.compress,
                  "warmup_steps": full.warmup, "start_step": full.compress + full.warmup,
                  "start_strain": last_thermo_strain(os.path.join(work, "stdout.prepare.txt")),
                  "wall_s": wall}
        with open(os.path.join(work, "prepared.json"), "w") as f:
            json.dump(record, f, indent=2)
        os.rename(work, base)
        return base, record


def differing_parameters(a, b):
    """The inputs in which two parameter records differ, as {key: (a's, b's)}: every field of
    CaseParameters and of Options (not the derived values). A key that a case written by an
    older version lacks counts as its default (a new option, such as energy_budget, does not
    make every finished case "other"), unless the option changed what such a case ran:
    LEGACY_DEFAULTS holds what they ran."""
    defaults = {f.name: f.default for f in dataclasses.fields(P.CaseParameters)
                if f.default is not dataclasses.MISSING}
    defaults.update(Options().as_dict())
    defaults.update(LEGACY_DEFAULTS)
    keys = defaults.keys() | {f.name for f in dataclasses.fields(P.CaseParameters)}
    values = {k: (a.get(k, defaults.get(k)), b.get(k, defaults.get(k))) for k in sorted(keys)}
    return {k: v for k, v in values.items() if v[0] != v[1]}


def same_parameters(a, b):
    return not differing_parameters(a, b)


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


def lost_atoms(work, grains):
    """Grains missing from the last thermo row (thermo_modify lost error stops on a loss)."""
    count = grains
    with open(os.path.join(work, "stdout.txt")) as f:
        for line in f:
            m = THERMO_ROW.match(line)
            if m:
                count = int(m.group(2))
    return grains - count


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


def heat_budget_error(work, case, height):
    """Largest drift of total_k - c_k advected within a part (budget.dat), over the heat of
    the whole profile's span, c_k N G H (m ~ 1, G = 1): round-off says ~1e-12."""
    rows = np.loadtxt(os.path.join(work, "budget.dat"), comments="#", ndmin=2)
    worst = 0.0
    for part in np.unique(rows[:, 0]):
        block = rows[rows[:, 0] == part]
        for k, tau in enumerate(case.tau):
            balance = block[:, 2 + k] - tau * block[:, -1]
            worst = max(worst, float(np.abs(balance - balance[0]).max() /
                                     (tau * case.grains * height)))
    return worst


def finish(work, case, opts, sched, record):
    """Join the parts' outputs into the case's files and write summary.json."""
    parts = sched.parts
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
    summary = summarize(work, record)
    if case.tau:
        summary["heat"] = summarize_heat(work, case.tau)
        summary["heat_budget_error"] = heat_budget_error(work, case, summary["height"])
    if opts.energy_budget:
        # each part books its own budget from its setup (tools/energy_budget.py)
        parts_closure = energy_budget.closure(work)
        summary["energy_budget_closure"] = max(c["closure"] for c in parts_closure.values())
        summary["energy_budget_healthy"] = all(c["healthy"] for c in parts_closure.values())
    summary["lost_atoms"] = lost_atoms(work, case.grains)
    return summary


def draw_page(case_dir):
    """The case's one-page picture (postprocess/case_page.py); a plotting failure is reported
    but never costs the finished case."""
    try:
        from case_page import draw_case_page
        draw_case_page(case_dir)
    except Exception as err:  # noqa: BLE001 - the case itself is done and kept
        print(f"warning: {case_dir}/case.png was not drawn: {err}", file=sys.stderr)


def main(argv):
    try:
        case, opts, cases_dir, name = parse(argv)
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
                return 0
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
                      production_steps=sched.production)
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
        summary = finish(work, case, opts, sched, record)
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
        return 0
    except (CaseError, P.ParameterError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
