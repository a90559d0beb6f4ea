"""The heat averages of one case per thermal number, for summary.json, and its flux tables
as named TSV files (fluxes.tsv, transients.tsv).

Two estimates per tau, each over its own MSER-5 window with block-averaged errors
(dryconv/read/stats.py):
  transients  (the best estimate, first in each entry): q_cond and q_conv of Eq. (3) averaged
              over transients.dat, a row every transient interval (0.01 strain): keys
              q_cond_transients, q_conv_eq3_transients, Nu_transients (their ratio), and
              q_conv_transients (Eq. 1 on the same rows), std_theta_transients,
              strain_avg_transients, rows_transients; window by MSER-5 on q_conv_eq3;
  snapshots   the paper's protocol: fluxes.dat, a snapshot every flux interval (0.1 strain):
              keys q_cond, q_conv (Eq. 1), q_conv_eq3, std_theta, Nu = q_conv / q_cond,
              strain_avg, snapshots; window by MSER-5 on q_conv (their meaning of schema <= 2).
Columns (dryconv/core/layouts.py): step, strain, then for each tau q_cond_tauT, q_conv_tauT
(Eq. 1), q_conv_eq3_tauT (Eq. 3), std_theta_tauT; then std_vy (and in transients.dat fix
displacement/y's outputs). Fluxes in units of q_s = k_s gradT, positive from hot to cold;
std_theta in gradT d; std_vy in d / t_i (dryconv/core/schema.py COLUMN_UNITS).
"""

import os

import numpy as np

from dryconv.core.layouts import per_tau_name
from dryconv.core.schema import table_units_lines
from dryconv.read.stats import block_standard_error, mser_truncation
from dryconv.read.tables import read_fluxes, read_transients

# The per-field outputs of compute heat/fluxes (fixes/output_layouts.h) that are averaged.
AVERAGED = ("q_cond", "q_conv", "q_conv_eq3", "std_theta")

WHAT = {
    "fluxes.tsv": "fluxes.tsv: the rows of fluxes.dat (a snapshot every flux interval)",
    "transients.tsv": "transients.tsv: the rows of transients.dat (every transient " "interval)",
}


def write_table(case_dir, names, data, filename="fluxes.tsv"):
    """A table as TSV: '# ' and the names tab-separated, the units below, then the rows."""
    header = "\n".join(
        ["\t".join(names)] + [line[2:] for line in table_units_lines(names, WHAT.get(filename, ""))]
    )
    np.savetxt(
        os.path.join(case_dir, filename),
        data,
        delimiter="\t",
        header=header,
        comments="# ",
        fmt="%.10g",
    )


def ratio_with_error(q_conv, q_conv_err, q_cond, q_cond_err):
    """Nu = q_conv / q_cond, relative errors added in quadrature (treated as independent)."""
    nu = q_conv / q_cond if q_cond else float("nan")
    err = abs(nu) * float(
        np.hypot(
            q_cond_err / q_cond if q_cond else np.nan, q_conv_err / q_conv if q_conv else np.nan
        )
    )
    return nu, err


def window_averages(strain, block, window_column, suffix=""):
    """Means and block errors of the columns of `block` (named AVERAGED) from the MSER-5 start
    of column `window_column` on; keys NAME + suffix, NAME_err + suffix."""
    start = mser_truncation(block[:, AVERAGED.index(window_column)])
    out = {f"strain_avg{suffix}": [float(strain[start]), float(strain[-1])]}
    for n, name in enumerate(AVERAGED):
        values = block[start:, n]
        out[name + suffix] = float(values.mean())
        out[f"{name}_err{suffix}"] = block_standard_error(values)[0]
    return out, int(len(strain) - start)


def field_block(names, data, tau):
    return data[:, [names.index(per_tau_name(name, tau)) for name in AVERAGED]]


def transient_entry(names, data, tau):
    """The best estimate of one tau: Eq. (3) and q_cond over the transients."""
    avg, rows = window_averages(
        data[:, names.index("strain")], field_block(names, data, tau), "q_conv_eq3", "_transients"
    )
    nu, nu_err = ratio_with_error(
        avg["q_conv_eq3_transients"],
        avg["q_conv_eq3_err_transients"],
        avg["q_cond_transients"],
        avg["q_cond_err_transients"],
    )
    keys = ("q_cond", "q_conv_eq3")
    best = {}
    for key in keys:
        best[f"{key}_transients"] = avg[f"{key}_transients"]
        best[f"{key}_transients_err"] = avg[f"{key}_err_transients"]
    best.update(
        Nu_transients=nu,
        Nu_transients_err=nu_err,
        q_conv_transients=avg["q_conv_transients"],
        q_conv_transients_err=avg["q_conv_err_transients"],
        std_theta_transients=avg["std_theta_transients"],
        std_theta_transients_err=avg["std_theta_err_transients"],
        strain_avg_transients=avg["strain_avg_transients"],
        rows_transients=rows,
    )
    return best


def summarize_heat(case_dir, taus):
    """Per tau: the transients' averages (the best estimate), then the snapshots' (the paper's
    protocol). Writes fluxes.tsv, and transients.tsv when the case has transients.dat."""
    names, data = read_fluxes(case_dir, taus)
    write_table(case_dir, names, data)
    transients = None
    if os.path.exists(os.path.join(case_dir, "transients.dat")):
        transients = read_transients(case_dir, taus)
        write_table(case_dir, *transients, filename="transients.tsv")
    strain = data[:, names.index("strain")]
    results = []
    for tau in taus:
        entry = {"tau": tau}
        if transients is not None:
            entry.update(transient_entry(*transients, tau))
        snap, count = window_averages(strain, field_block(names, data, tau), "q_conv")
        entry.update(strain_avg=snap.pop("strain_avg"), snapshots=count, **snap)
        entry["Nu"], entry["Nu_err"] = ratio_with_error(
            entry["q_conv"], entry["q_conv_err"], entry["q_cond"], entry["q_cond_err"]
        )
        results.append(entry)
    return results
