"""A conductivity law a continuum model can take away (issue 15): k_eff / k_s = q_tot / q_s in
closed form in (kappa, I, tau), fitted to every finished case.

    python3 -m dryconv conductivity-law [--cases-dir DIR ...] [--out DIR]   (make
    conductivity-law)

Reads every finished case folder anywhere under each --cases-dir (default: the project's
cases/, where the campaign sits at the top and the studies in sizes/, stiffness/,
sensitivity/), fits the law's four parts (fit.py) and writes
  <out>/conductivity_law.md   the law, the parameters with errors and chi2/dof, how well it
                              holds, where it fails, and the residuals per case and tau;
  <out>/conductivity_law.png  the collapse and the residuals (plot.py).
The law, its derivation and its limits are in forms.py; what is read, in data.py.
"""

import argparse
import math
import os
import sys

from dryconv.core.paths import CASES, FIGURES

FAIL_PULL = 2.0  # a residual beyond this many combined errors is a failure of the law
QUANTITIES = (
    ("k_cond", "q_cond"),
    ("k_conv", "q_conv"),
    ("r", "r"),
)


def options(argv):
    ap = argparse.ArgumentParser(
        prog="python3 -m dryconv conductivity-law", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument(
        "--cases-dir",
        nargs="+",
        default=[CASES],
        help="folder(s) searched recursively for finished cases (default: %(default)s)",
    )
    ap.add_argument("--out", default=FIGURES, help="where the report goes (default: %(default)s)")
    return ap.parse_args(argv)


def label(case):
    text = f"{case['study']}: I = {case['I']:g}, kappa = {case['kappa']:g}, N = {case['N']}"
    text += f", seed {case['seed']}" if case["seed"] is not None else ""
    return text + (f" ({case['variant']})" if case["variant"] else "")


def percent(values):
    """'a to b %' of the relative residuals (in %), or 'a %' when they round alike."""
    texts = [f"{v:+.1f}" if abs(v) < 10 else f"{v:+.0f}" for v in (min(values), max(values))]
    return (texts[0] if texts[0] == texts[1] else f"{texts[0]} to {texts[1]}") + " %"


def pm(value, error, fmt="{:.3g}"):
    if not math.isfinite(value):
        return "-"
    return fmt.format(value) + ("" if not math.isfinite(error) else " ± " + fmt.format(error))


def law_text(forms):
    return "\n".join(
        [
            "```",
            "k_eff / k_s = q_tot / q_s = k_cond + k_conv",
            f"k_cond = k_0 (kappa / {forms.KAPPA_REF:g})^b (nu / {forms.NU_REF:g})^n (1 - c_I I)"
            " [1 + delta / (1 + tau_c / tau)],   tau_c = tau_c0 (I / "
            f"{forms.I_REF:g})^(-s_c)",
            "k_conv = (6 nu / pi) D* I tau (1 + tau_* / tau)^(-q),   tau_* = tau_0 (k_cond / "
            f"{forms.K_REF:g})^gamma (I / {forms.I_REF:g})^(-s)",
            f"D*     = D_yy / (d^2 gammadot) = D_0 (I / {forms.I_REF:g})^(-alpha)",
            f"nu     = nu_0 (1 - a_I I) (1 + c_kappa (kappa / {forms.KAPPA_REF:g})^e)",
            "```",
        ]
    )


def parameter_table(fits, forms, fit_module):
    lines = [
        "| part | fitted on | points | chi2 / dof | parameter | value | error |",
        "|---|---|---|---|---|---|---|",
    ]
    for part, f in fits.items():
        for k, name in enumerate(forms.names(part)):
            head = (
                [part, fit_module.WHAT[part], str(f.dof + int(f.free.sum()))]
                + [f"{f.chi2:.1f} / {f.dof} = {f.chi2_per_dof:.2f}" if f.dof else "-"]
                if k == 0
                else ["", "", "", ""]
            )
            error = f"{f.scaled_errors[k]:.2g}" if f.free[k] else "fixed (not varied)"
            lines.append("| " + " | ".join(head + [name, f"{f.params[k]:.4g}", error]) + " |")
    return "\n".join(lines)


def crossings(fits, forms, fit_module, inertials):
    """Per I at kappa = KAPPA_REF, from the law: tau_* at tau = 1, the tau where k_conv passes
    k_cond and where it passes 1 (q_conv > q_s)."""
    import numpy as np

    params = fit_module.parameters(fits)
    tau = np.logspace(-3, 6, 2000)
    lines = [
        "| I | nu | D* | tau_* | q_conv = q_cond at tau = | q_conv = q_s at tau = | "
        "k_eff at tau = 1, 100, 1e4 |",
        "|---|---|---|---|---|---|---|",
    ]
    for inertial in inertials:
        law = forms.law(forms.KAPPA_REF, inertial, tau, params)

        def where(y, level):
            above = np.flatnonzero(y >= level)
            return f"{np.interp(level, y, tau):.3g}" if len(above) and above[0] > 0 else "-"

        at = forms.law(forms.KAPPA_REF, inertial, np.array([1.0, 100.0, 1e4]), params)
        lines.append(
            f"| {inertial:g} | {float(law['nu']):.4f} | {float(law['D_star']):.3g} | "
            f"{np.interp(1.0, tau, law['tau_star']):.3g} | "
            f"{where(law['k_conv'] / law['k_cond'], 1.0)} | {where(law['k_conv'], 1.0)} | "
            + ", ".join(f"{v:.3g}" for v in at["k_eff"])
            + " |"
        )
    return "\n".join(lines)


def quality(rows, in_fit):
    import numpy as np

    lines = [
        "| quantity | points | rms of measured / law - 1 | mean squared pull | beyond "
        f"{FAIL_PULL:g} errors |",
        "|---|---|---|---|---|",
    ]
    for key, name in QUANTITIES + (("k_eff", "q_tot"),):
        pulls = np.array([r[f"{key}_pull"] for r in rows if in_fit(r["case"])])
        rel = np.array([r[f"{key}_rel"] for r in rows if in_fit(r["case"])])
        ok = np.isfinite(pulls)
        lines.append(
            f"| {name} | {ok.sum()} | {100 * math.sqrt(np.mean(rel[ok] ** 2)):.1f} % | "
            f"{np.mean(pulls[ok] ** 2):.2f} | {(abs(pulls[ok]) > FAIL_PULL).sum()} |"
        )
    return "\n".join(lines)


def failures(cases, rows):
    """One line per case with residuals beyond FAIL_PULL combined errors."""
    lines = []
    for case in cases:
        parts = []
        mine = [r for r in rows if r["case"] is case]
        for key, name in QUANTITIES:
            bad = [r for r in mine if math.isfinite(r[f"{key}_pull"])]
            bad = [r for r in bad if abs(r[f"{key}_pull"]) > FAIL_PULL]
            if not bad:
                continue
            rel = [100 * r[f"{key}_rel"] for r in bad]
            worst = max(abs(r[f"{key}_pull"]) for r in bad)
            taus = (
                "every tau"
                if len(bad) == len([r for r in mine if math.isfinite(r[f"{key}_pull"])])
                else "tau = " + ", ".join(f"{r['tau']:g}" for r in bad)
            )
            parts.append(f"{name} {percent(rel)} at {taus} (up to {worst:.1f} errors)")
        if parts:
            fitted = "fitted" if case["variant"] is None else "not fitted"
            lines.append(f"- {label(case)}, {fitted}: " + "; ".join(parts))
    return lines


def residual_table(rows):
    lines = [
        "| case | tau | q_cond | law, rel., pull | q_conv | law | rel., pull | r | R | pull | "
        "q_tot rel., pull |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {label(r['case'])} | {r['tau']:g} | {pm(r['k_cond'], r['k_cond_err'], '{:.4f}')}"
            f" | {r['k_cond_law']:.4f}, {100 * r['k_cond_rel']:+.1f} %, {r['k_cond_pull']:+.1f} | "
            f"{pm(r['k_conv'], r['k_conv_err'])} | {pm(r['k_conv_law'], r['k_conv_law_err'])} | "
            f"{100 * r['k_conv_rel']:+.0f} %, {r['k_conv_pull']:+.1f} | "
            f"{pm(r['r'], r['r_err'])} | {r['R']:.3f} | "
            + (f"{r['r_pull']:+.1f}" if math.isfinite(r["r_pull"]) else "-")
            + f" | {100 * r['k_eff_rel']:+.0f} %, {r['k_eff_pull']:+.1f} |"
        )
    return "\n".join(lines)


def markdown(command, dirs, cases, repeats, skipped, fits, rows, modules):
    forms, fit_module, data = modules
    fitted = [c for c in cases if data.in_fit(c)]
    inertials = sorted({c["I"] for c in fitted})
    lines = [
        "# A conductivity law: k_eff(kappa, I, tau)",
        "",
        f"Written by `{command}` (dryconv/studies/conductivity_law/) from the finished cases "
        f"under {', '.join(f'`{d}`' for d in dirs)}: {len(cases)} distinct trajectories, "
        f"{len(fitted)} fitted (the default model, rolling and twisting torques, mu_r = 0.4, "
        f"e = 0.8, in cubic cells), {len(cases) - len(fitted)} shown apart (other models or "
        f"cell aspects); {len(repeats)} repeat(s) of a kept trajectory and {len(skipped)} "
        "unusable case(s) left out (listed at the end). Fluxes in q_s = k_s gradT, the best "
        "estimates of summary.json (Eq. (3) and q_cond on the 0.01-strain transients).",
        "",
        "## The law",
        "",
        law_text(forms),
        "",
        "The derivation (dryconv/studies/conductivity_law/forms.py): a grain's temperature "
        "anomaly grows as it moves along the gradient and relaxes through its contacts over "
        "t_r ~ tau t_i / k_cond; with the velocity autocorrelation C(s), q_conv = rho c nu "
        "gradT int C(s) exp(-s/t_r) ds, which is the large-tau identity (6 nu/pi) D* I tau "
        "times R, the Laplace transform of the normalised C at 1/t_r. An exponential C gives "
        "R = 1/(1 + tau_*/tau); a C that falls fast at first and is cut off at t_v ~ "
        "1/gammadot, C ~ s^(q-1) exp(-s/t_v), gives R = (1 + tau_*/tau)^(-q). Limits: "
        "R -> 1 - q tau_*/tau as tau -> inf (the identity), R -> (tau/tau_*)^q as tau -> 0.",
        "",
        "## Parameters",
        "",
        "Weighted least squares (dryconv/read/least_squares.py); errors scaled by "
        "sqrt(chi2/dof) where that exceeds 1. r is q_conv(tau)/tau over its value at the "
        "case's largest tau, with the error of that ratio from the transients' series "
        "(data.py).",
        "",
        parameter_table(fits, forms, fit_module),
        "",
        "What the law gives at kappa = 1e-3 (tau_* at tau = 1; the crossings on a grid of " "tau):",
        "",
        crossings(fits, forms, fit_module, inertials),
        "",
        "## How well it holds",
        "",
        "Over the fitted (case, tau) points; a pull is (measured - law) over the measured and "
        "the law's errors combined. The tau points of one case share its trajectory, so they "
        "are not independent and these sums overstate the evidence; block errors are also "
        "about 2.5 times too small at small I (docs/accuracy.md).",
        "",
        quality(rows, data.in_fit),
        "",
        f"## Where it fails (residuals beyond {FAIL_PULL:g} combined errors)",
        "",
    ]
    lines += failures(cases, rows) or ["- nowhere"]
    lines += ["", "## Residuals per case and tau", "", residual_table(rows), ""]
    if repeats or skipped:
        lines += ["## Left out", ""]
        lines += [f"- `{a}`: the same trajectory as `{b}`, which ran longer" for a, b in repeats]
        lines += [f"- `{a}`: {why}" for a, why in skipped]
        lines.append("")
    return "\n".join(lines)


def main(argv=None):
    args = options(sys.argv[1:] if argv is None else argv)
    from dryconv.studies.conductivity_law import data, fit, forms, plot  # numpy from here on

    dirs = [d for d in args.cases_dir if os.path.isdir(d)]
    cases, repeats, skipped = data.load(dirs)
    if not any(data.in_fit(c) for c in cases):
        print(
            f"conductivity-law: no usable case (the default model with heat transients and "
            f"D_yy) under {', '.join(args.cases_dir)}; run `make campaign` or a study first",
            file=sys.stderr,
        )
        return 1
    try:
        fits = fit.fit_all(cases)
    except ValueError as err:
        print(f"conductivity-law: cannot fit the law: {err}", file=sys.stderr)
        return 1
    rows = fit.predictions(cases, fits)
    os.makedirs(args.out, exist_ok=True)
    command = "python3 -m dryconv conductivity-law --cases-dir " + " ".join(args.cases_dir)
    command += f" --out {args.out}"
    md = os.path.join(args.out, "conductivity_law.md")
    with open(md, "w") as f:
        f.write(markdown(command, dirs, cases, repeats, skipped, fits, rows, (forms, fit, data)))
    png = os.path.join(args.out, "conductivity_law.png")
    plot.plot(cases, rows, fits, png)
    fitted = sum(data.in_fit(c) for c in cases)
    print(f"conductivity-law: wrote {md} and {png} ({fitted} of {len(cases)} cases fitted)")
    return 0
