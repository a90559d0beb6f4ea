"""The heat averages of one case per thermal number, for summary.json, and its flux tables
as named TSV files (fluxes.tsv, transients.tsv).

Columns (dryconv/read/tables.py): step, strain, then for each tau: q_cond, q_conv (Eq. 1),
q_conv_eq3 (Eq. 3), std_theta; then std_vy. Fluxes in units of q_s = k_s gradT, positive from
hot to cold; std_theta in units of gradT d; std_vy in d / t_i.
"""

import os

import numpy as np

from dryconv.read.stats import block_standard_error, mser_truncation
from dryconv.read.tables import PER_FIELD, read_fluxes, read_transients


def write_table(case_dir, names, data, filename="fluxes.tsv"):
    header = ("\t".join(names) + "\n# fluxes in units of q_s = k_s gradT (positive from hot to "
              "cold), std_theta in gradT d, std_vy in d/t_i, strain since the start of shear")
    np.savetxt(os.path.join(case_dir, filename), data, delimiter="\t", header=header,
               comments="", fmt="%.10g")


def summarize_heat(case_dir, taus):
    """Per tau: the averaging window (MSER-5 on q_conv) and block-averaged means. Writes
    fluxes.tsv, and transients.tsv when the case has transients.dat."""
    names, data = read_fluxes(case_dir, taus)
    write_table(case_dir, names, data)
    if os.path.exists(os.path.join(case_dir, "transients.dat")):
        write_table(case_dir, *read_transients(case_dir, taus), filename="transients.tsv")
    strain = data[:, 1]
    results = []
    for k, tau in enumerate(taus):
        block = data[:, 2 + len(PER_FIELD) * k: 2 + len(PER_FIELD) * (k + 1)]
        start = mser_truncation(block[:, 1])
        entry = {"tau": tau, "strain_avg": [float(strain[start]), float(strain[-1])],
                 "snapshots": int(len(strain) - start)}
        for n, name in enumerate(PER_FIELD):
            values = block[start:, n]
            entry[name] = float(values.mean())
            entry[name + "_err"] = block_standard_error(values)[0]
        q_cond, q_conv = entry["q_cond"], entry["q_conv"]
        entry["Nu"] = q_conv / q_cond if q_cond else float("nan")
        # relative errors added in quadrature (the two are treated as independent)
        entry["Nu_err"] = abs(entry["Nu"]) * float(np.hypot(
            entry["q_cond_err"] / q_cond if q_cond else np.nan,
            entry["q_conv_err"] / q_conv if q_conv else np.nan))
        results.append(entry)
    return results
