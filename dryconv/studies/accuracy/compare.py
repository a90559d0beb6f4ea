"""Each knob's points against its reference, the replicas' calibration of the error bars,
and the cheapest setting of each knob that stays inside the paper protocol's error."""

import math
import os

import numpy as np

from dryconv.studies.accuracy.cases import Case
from dryconv.studies.accuracy.design import (
    KNOBS,
    OUTPUTS,
    PAPER_N,
    PAPER_STRAIN,
    STUDY,
    TAUS,
    paper_strain,
    case_spec,
    reference_setting,
    spec_key,
    study_cases,
)


def output_label(out):
    key, tau = out
    return key if tau is None else f"{key}(tau={tau:g})"


def knob_points(inertial, knob, knobs, cases):
    """[{setting, wall, prep, values, ref}] of one knob at one I, the reference included."""
    if knob == "window":
        ref_n = STUDY[inertial]["grains"][-1]
        case = cases[spec_key(case_spec(inertial, N=ref_n, strain=paper_strain(inertial, ref_n)))]
        points = [
            dict(
                setting=w,
                wall=case.wall_at(w),
                best=case.best_wall(w),
                prep=case.prepared_wall,
                values=case.averages(strain_max=w),
            )
            for w in STUDY[inertial]["windows"]
        ]
        points.append(
            dict(
                setting="full",
                wall=case.wall,
                best=case.best_wall(),
                prep=case.prepared_wall,
                values=case.averages(),
                strain=case.strain,
            )
        )
        for p in points[:-1]:
            p["strain"] = p["setting"]
    else:
        ref_setting = reference_setting(inertial, knob)
        members = [(s, cases[spec_key(spec)]) for s, spec in knobs[(inertial, knob)]]
        ref_case = dict(members)[ref_setting]
        # the strides share one trajectory: average their heat on the reference's window
        starts = ref_case.heat_starts() if knob == "stride" else None
        points = [
            dict(
                setting=s,
                wall=c.wall,
                best=c.best_wall(),
                prep=c.prepared_wall,
                steps_per_build=c.params["production_steps"] / max(c.builds, 1),
                values=c.averages(heat_starts=starts),
                strain=c.strain,
            )
            for s, c in members
        ]
    ref = [p for p in points if p["setting"] == reference_setting(inertial, knob)][0]
    for p in points:
        p["ref"] = p is ref
        p["cmp"] = {}
        for out in OUTPUTS:
            (v, e), (r, er) = p["values"][out], ref["values"][out]
            p["cmp"][out] = dict(
                value=v,
                err=e,
                ref=r,
                ref_err=er,
                sys=v - r,
                stat=e if p is ref else math.hypot(e, er),
            )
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
        out[o] = dict(
            values=vals,
            mean=float(vals.mean()),
            std=std,
            err=float(errs.mean()),
            factor=max(1.0, std / float(errs.mean())),
        )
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
        entry = {
            "paper": paper_vals,
            "paper_case": paper,
            "knobs": {},
            "calib": calib,
            "replicas": reps,
        }
        for knob in ("stride", "dt", "N", "window", "skin"):
            points = knob_points(inertial, knob, knobs, cases)
            for p in points:
                p["verdict"] = {
                    out: (
                        "ref"
                        if p["ref"]
                        else verdict(knob, p["cmp"][out], paper_vals[out][1], calib[out]["factor"])
                    )
                    for out in OUTPUTS
                }
            entry["knobs"][knob] = points
        # the strides: one trajectory, bit for bit
        stride_cases = [cases[spec_key(spec)] for _, spec in knobs[(inertial, "stride")]]
        texts = [open(os.path.join(c.dir, "timeseries.dat")).read() for c in stride_cases]
        entry["stride_identical"] = all(t == texts[0] for t in texts)
        entry["stride_mu"] = [c.summary["mu"] for c in stride_cases]
        # the runner's summary against our recomputation (same procedure, same window)
        entry["check"] = max(
            abs(c.averages()[("q_conv", TAUS[-1])][0] - c.summary["heat"][-1]["q_conv"])
            + abs(c.averages()[("mu", None)][0] - c.summary["mu"])
            for c in cases.values()
            if c.spec["I"] == inertial
        )
        entry["lost"] = sum(
            c.summary.get("lost_atoms", 0) for c in cases.values() if c.spec["I"] == inertial
        )
        entry["unsteady"] = [
            os.path.basename(c.dir)
            for c in cases.values()
            if c.spec["I"] == inertial and not c.summary.get("steady", True)
        ]
        result[inertial] = entry
    return result, cases


def recommend(result):
    """Per knob, the cheapest setting whose outputs are all 'ok' at every I (or, failing
    that, none '!'), with the worst |sys| / paper error."""
    rec = {}
    for knob, choices in (
        ("stride", KNOBS["stride"][1]),
        ("dt", KNOBS["dt"][1]),
        ("skin", KNOBS["skin"][1]),
        ("N", (1000, 2000, 5000)),
    ):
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
                                ratio = max(
                                    ratio, abs(p["cmp"][out]["sys"]) / entry["paper"][out][1]
                                )
            rows.append(
                dict(
                    setting=s,
                    wall=wall,
                    all_ok=all(v in ("ok", "ref") for v in verdicts),
                    none_bad="!" not in verdicts,
                    ratio=ratio,
                    unresolved=verdicts.count("?"),
                    bad=verdicts.count("!"),
                )
            )
        ok = [r for r in rows if r["all_ok"]] or [r for r in rows if r["none_bad"]]
        rec[knob] = dict(rows=rows, best=min(ok, key=lambda r: r["wall"]) if ok else None)
    return rec
