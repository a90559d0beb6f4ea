"""The report's comparison of the two conduction forms (forms.py: the Hertz estimate with z,
the default, against the former power of kappa) on the same fitted points, and the residuals
of the coordination closure z(kappa, I) per case group. numpy is imported by the caller's first
use of this module (report.main)."""

import math

import numpy as np

from dryconv.studies.conductivity_law.tables import rms

FORMS = (
    ("conduction", "Hertz: C_0 (1 - c_k kappa'^(1/3)) 2 pi^(-2/3) (nu z)^(2/3) kappa^(1/3)"),
    ("conduction_power", "power: k_0 kappa'^b (nu / 0.62)^n (1 - c_I I)"),
)
# the subsets: where the power form failed (the extreme stiffnesses) and the rest
SUBSETS = (
    ("all", lambda kappa: True),
    ("kappa = 1e-6", lambda kappa: math.isclose(kappa, 1e-6)),
    ("kappa = 1e-2", lambda kappa: math.isclose(kappa, 1e-2)),
    ("1e-5 <= kappa <= 1e-3", lambda kappa: 0.99e-5 < kappa < 1.01e-3),
)


def summary(rows, in_fit):
    """{subset: (points, rms q_cond, rms q_tot, rms q_tot at tau <= 1 (in %), the mean of
    ((measured - law) / measured error)^2 of q_cond)} over the fitted rows. The last leaves the
    law's own error out: it is scaled by sqrt(chi2/dof) of the form's fit, which would favour the
    worse fit."""
    out = {}
    for name, within in SUBSETS:
        mine = [r for r in rows if in_fit(r["case"]) and within(r["case"]["kappa"])]
        pulls = np.array([(r["k_cond"] - r["k_cond_law"]) / r["k_cond_err"] for r in mine])
        out[name] = (
            len(mine),
            rms([r["k_cond_rel"] for r in mine]),
            rms([r["k_eff_rel"] for r in mine]),
            rms([r["k_eff_rel"] for r in mine if r["tau"] <= 1.0]),
            float(np.mean(pulls**2)) if len(mine) else math.nan,
        )
    return out


def form_summaries(rows_by_form, in_fit):
    """summary() of each form's rows, computed once for the table and the verdict."""
    return {part: summary(rows_by_form[part], in_fit) for part, _ in FORMS}


def parameter_count(fits, part):
    """Free parameters of a conduction form and of the closures only it needs (z: the Hertz
    form's)."""
    count = int(fits[part].free.sum())
    return count + (int(fits["coordination"].free.sum()) if part == "conduction" else 0)


def table(summaries, fits):
    """Both forms (summaries: form_summaries()), each in the law with every other part alike
    (its own tau_* through k_cond): rms of measured / law - 1 per subset, the fit's chi2/dof,
    the parameters."""
    lines = [
        "| form | free parameters | chi2 / dof of its fit | subset | points | rms q_cond | "
        "rms q_tot | rms q_tot, tau <= 1 | q_cond: mean ((measured - law) / error)^2 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for part, text in FORMS:
        f = fits[part]
        head = [
            text,
            f"{int(f.free.sum())}"
            + (f" + {int(fits['coordination'].free.sum())} of z" if part == "conduction" else ""),
            f"{f.chi2_per_dof:.1f}",
        ]
        for k, (name, values) in enumerate(summaries[part].items()):
            cells = (head if k == 0 else ["", "", ""]) + [name, str(values[0])]
            cells += [f"{v:.2f} %" for v in values[1:4]] + [f"{values[4]:.1f}"]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def verdict(summaries, fits):
    """Which form the law takes (summaries: form_summaries()), by the rule: better where the
    former failed (kappa = 1e-6, 1e-2) and not worse elsewhere beyond the errors (the mean
    squared residual of q_cond over its measured errors no larger)."""
    new, old = summaries["conduction"], summaries["conduction_power"]
    rest = "1e-5 <= kappa <= 1e-3"
    extremes = all(new[s][1] < old[s][1] for s in ("kappa = 1e-6", "kappa = 1e-2"))
    adopted = extremes and new[rest][4] <= old[rest][4]
    text = (
        f"The Hertz form with z: q_cond {new['all'][1]:.2f} % rms against {old['all'][1]:.2f} % "
        f"(kappa = 1e-6: {new['kappa = 1e-6'][1]:.2f} against {old['kappa = 1e-6'][1]:.2f} %; "
        f"1e-2: {new['kappa = 1e-2'][1]:.2f} against {old['kappa = 1e-2'][1]:.2f} %; between: "
        f"{new[rest][1]:.2f} against {old[rest][1]:.2f} %, mean squared residual over the "
        f"errors {new[rest][4]:.1f} against {old[rest][4]:.1f}), with "
        f"{parameter_count(fits, 'conduction')} free parameters against "
        f"{parameter_count(fits, 'conduction_power')}. "
    )
    text += (
        "It is better at both extremes and not worse between: the law takes it."
        if adopted
        else "It is not better at both extremes, or worse between: by the rule the power form "
        "would stay (forms.law takes the Hertz form; see the table)."
    )
    worse = [s for s in new if new[s][3] > old[s][3]]
    return text + (
        f" q_tot (convection in it too, through tau_*): {new['all'][2]:.2f} against "
        f"{old['all'][2]:.2f} % over all points; at tau <= 1 the Hertz form is worse at "
        + ", ".join(f"{s} ({new[s][3]:.2f} against {old[s][3]:.2f} %)" for s in worse)
        + "."
        if worse
        else f" q_tot: {new['all'][2]:.2f} against {old['all'][2]:.2f} % over all points, "
        "and no worse at tau <= 1 in any subset."
    )


def coordination_table(cases, fits, forms, fit_module):
    """z measured against z(kappa, I) per (I, kappa) of the fitted cases: mean and range of
    measured / law - 1, and what that does to the Hertz estimate, (2/3) of it."""
    groups = {}
    for c in cases:
        if fit_module.in_fit(c):
            groups.setdefault((c["I"], c["kappa"]), []).append(c)
    lines = [
        "| I | kappa | cases | z measured | z(kappa, I) | measured / law - 1 | pull |",
        "|---|---|---|---|---|---|---|",
    ]
    for (inertial, kappa), mine in sorted(groups.items()):
        one = (np.array([kappa]), np.array([inertial]))
        law, err = fit_module.propagate(lambda p: forms.coordination(*one, p["coordination"]), fits)
        z = np.array([c["z"] for c in mine])
        z_err = np.array([c["z_err"] for c in mine])
        rel = 100 * (z / law[0] - 1)
        pulls = fit_module.pull(z, z_err, law[0], err[0])
        lines.append(
            f"| {inertial:g} | {kappa:g} | {len(mine)} | {z.mean():.3f} | {law[0]:.3f} ± "
            f"{err[0]:.3f} | {rel.mean():+.2f} % ({rel.min():+.2f} to {rel.max():+.2f}) | "
            f"{pulls.mean():+.1f} |"
        )
    return "\n".join(lines)
