"""Readers of the tables a case writes, as named columns: timeseries.dat (fix print of the
shear template), profile.dat (fix ave/spatial), fluxes.dat and transients.dat (fix print of
compute heat/fluxes)."""

import os

import numpy as np

from dryconv.core import layouts

SERIES_COLUMNS = ("step", "strain", "height", "nu", "sigma_yy", "sigma_xy", "mu", "z",
                  "ke_fluct")


def read_timeseries(path):
    """timeseries.dat written by fix print, as a dict of columns."""
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[1] != len(SERIES_COLUMNS):
        raise ValueError(f"{path}: expected {len(SERIES_COLUMNS)} columns, got {data.shape[1]}")
    return {name: data[:, k] for k, name in enumerate(SERIES_COLUMNS)}


def read_profiles(path):
    """profile.dat written by fix ave/spatial: list of (step, bin centres, vx)."""
    profiles = []
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    pos = 0
    while pos < len(lines):
        step, nbins = (int(w) for w in lines[pos].split()[:2])
        rows = np.array([lines[pos + 1 + k].split() for k in range(nbins)], dtype=float)
        profiles.append((step, rows[:, 1], rows[:, 3]))
        pos += 1 + nbins
    return profiles


PER_FIELD = layouts.HEAT_FLUXES_PER_FIELD


def flux_column_names(taus):
    """step, strain, then for each tau the heat/fluxes outputs of that field, then the rest."""
    names = ["step", "strain"]
    for tau in taus:
        names += [f"{name}[tau={tau:g}]" for name in PER_FIELD]
    return names + list(layouts.HEAT_FLUXES_AFTER)


def read_flux_table(case_dir, taus, filename):
    """A fix print output of the flux compute (fluxes.dat, transients.dat): names and rows."""
    data = np.loadtxt(os.path.join(case_dir, filename), comments="#", ndmin=2)
    names = flux_column_names(taus)
    if data.shape[1] != len(names):
        raise ValueError(f"{filename}: expected {len(names)} columns, got {data.shape[1]}")
    return names, data


def read_fluxes(case_dir, taus):
    """fluxes.dat: a row every 0.1 strain, the snapshots that are averaged."""
    return read_flux_table(case_dir, taus, "fluxes.dat")


def read_transients(case_dir, taus):
    """transients.dat: a row every transient interval, for Fig. 3."""
    return read_flux_table(case_dir, taus, "transients.dat")
