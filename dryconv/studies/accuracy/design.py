"""The accuracy study's design: its cases (one knob moved at a time around the defaults),
their command lines and folders."""

import os

from dryconv.case.args import parse
from dryconv.core.naming import case_name
from dryconv.core.paths import CASES

CASES_DIR = os.path.join(CASES, "accuracy")
TAUS = (1.0, 100.0)
# The outputs compared: (key, tau or None).
OUTPUTS = [("mu", None), ("nu", None)] + [(k, t) for k in ("q_cond", "q_conv", "Nu") for t in TAUS]
# The paper's protocol: 5000 grains, 100 flux snapshots 0.1 strain apart.
PAPER_N, PAPER_STRAIN = 5000, 10.0
DEFAULTS = dict(N=2000, spc=50, every=10, skin=0.1, seed=1)
# Chaos replicas of the default case: the skins (same statistics, other roundoff) and two more
# seeds of the initial packing; their scatter calibrates the block-averaging error bars.
REPLICAS = (
    ("skin 0.1, seed 1", {}),
    ("skin 0.05", dict(skin=0.05)),
    ("skin 0.2", dict(skin=0.2)),
    ("seed 2", dict(seed=2)),
    ("seed 3", dict(seed=3)),
)
# Per inertial number: the production strain of the knob cases, the grain counts of the N knob
# (the last one is the reference, and runs PAPER_STRAIN if it is PAPER_N), the sub-windows.
STUDY = {
    0.01: dict(strain=5.0, grains=(1000, 2000, 5000), windows=(1.0, 2.5, 5.0)),
    0.1: dict(strain=10.0, grains=(1000, 2000, 5000, 10000), windows=(1.0, 2.5, 5.0)),
}
KNOBS = {  # knob: (case key, settings, reference)
    "stride": ("every", (1, 5, 10, 25, 50), 1),
    "dt": ("spc", (25, 50, 100), 100),
    "skin": ("skin", (0.05, 0.1, 0.2), 0.1),
}
KNOB_LABEL = {
    "stride": "heat stride (--heat-every)",
    "dt": "time step (--steps-per-contact)",
    "N": "grains (--N)",
    "window": "averaging window (strain)",
    "skin": "neighbour skin (--skin, d)",
}


def case_spec(inertial, **kw):
    spec = dict(DEFAULTS, I=inertial, strain=STUDY[inertial]["strain"])
    spec.update(kw)
    return spec


def spec_key(spec):
    return tuple(sorted(spec.items()))


def paper_strain(inertial, grains):
    return (
        max(STUDY[inertial]["strain"], PAPER_STRAIN)
        if grains == PAPER_N
        else STUDY[inertial]["strain"]
    )


def study_cases():
    """{(I, knob): [(setting, spec)]}; the window knob has no cases of its own."""
    knobs = {}
    for inertial, study in STUDY.items():
        for knob, (key, settings, _) in KNOBS.items():
            knobs[(inertial, knob)] = [(s, case_spec(inertial, **{key: s})) for s in settings]
        knobs[(inertial, "N")] = [
            (n, case_spec(inertial, N=n, strain=paper_strain(inertial, n))) for n in study["grains"]
        ]
        knobs[(inertial, "replica")] = [
            (label, case_spec(inertial, **kw)) for label, kw in REPLICAS
        ]
    return knobs


def reference_setting(inertial, knob):
    if knob == "N":
        return STUDY[inertial]["grains"][-1]
    if knob == "window":
        return "full"
    return KNOBS[knob][2]


def arguments(spec):
    return [
        "--I",
        f"{spec['I']:g}",
        "--N",
        str(spec["N"]),
        "--strain",
        f"{spec['strain']:g}",
        "--tau",
        " ".join(f"{t:g}" for t in TAUS),
        "--cases-dir",
        CASES_DIR,
        "--steps-per-contact",
        f"{spec['spc']:g}",
        "--heat-every",
        str(spec["every"]),
        "--skin",
        f"{spec['skin']:g}",
        "--seed",
        str(spec["seed"]),
        "--np",
        "1",
    ]


def cost(spec):
    """Relative cost (grain-steps) of a case, to start the longest first."""
    return spec["N"] * spec["strain"] * spec["spc"] / spec["I"]


def case_dir(spec):
    case, opts, _, _ = parse(arguments(spec))
    return os.path.join(CASES_DIR, case_name(case, opts))
