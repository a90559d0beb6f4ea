"""The heat fluxes of one case: fluxes.dat and transients.dat (written by fix print) as named
tables, fluxes.tsv and transients.tsv, and the averages per thermal number for summary.json.

Columns of both: step, strain, then for each tau: q_cond, q_conv (Eq. 1), q_conv_eq3
(Eq. 3), std_theta; then std_vy. Fluxes in units of q_s = k_s gradT, positive from hot to
cold; std_theta in units of gradT d; std_vy in d / t_i. fluxes.* has a row every 0.1 strain
(the snapshots that are averaged), transients.* one every 0.01 strain (Fig. 3); cases run
before transients.dat existed have fluxes.* only.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stats import block_standard_error, mser_truncation  # noqa: E402

PER_FIELD = ("q_cond", "q_conv", "q_conv_eq3", "std_theta")


def column_names(taus):
    names = ["step", "strain"]
    for tau in taus:
        names += [f"{name}[tau={tau:g}]" for name in PER_FIELD]
    return names + ["std_vy"]


def read_table(case_dir, taus, filename):
    """A fix print output of the flux compute (fluxes.dat, transients.dat): names and rows."""
    data = np.loadtxt(os.path.join(case_dir, filename), comments="#", ndmin=2)
    names = column_names(taus)
    if data.shape[1] != len(names):
        raise ValueError(f"{filename}: expected {len(names)} columns, got {data.shape[1]}")
    return names, data


def read_fluxes(case_dir, taus):
    return read_table(case_dir, taus, "fluxes.dat")


def read_transients(case_dir, taus):
    """transients.dat (a row every 0.01 strain, for Fig. 3); FileNotFoundError in older cases."""
    return read_table(case_dir, taus, "transients.dat")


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
