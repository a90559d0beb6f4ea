"""A finished case of the accuracy study, its averages recomputed over any window."""

import json
import os

import numpy as np

from dryconv.read.stats import block_standard_error, mser_truncation
from dryconv.core.layouts import per_tau_name
from dryconv.read.tables import read_fluxes, read_timeseries
from dryconv.run.liggghts import loop_times
from dryconv.studies.accuracy.design import CASES_DIR, TAUS, case_dir
from dryconv.summary.mechanics import steady_window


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
        names, data = read_fluxes(self.dir, TAUS)
        self.fluxes = {name: data[:, k] for k, name in enumerate(names)}
        self.start_strain = self.params["start_strain"]
        self.strain = (
            self.params["production_steps"] * self.params["timestep"] * self.params["shear_rate"]
        )
        with open(os.path.join(self.dir, "stdout.txt")) as f:
            text = f.read()
        self.loops = loop_times(text)
        self.builds = sum(
            int(line.split()[-1])
            for line in text.splitlines()
            if line.startswith("Neighbor list builds")
        )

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
        steps = (
            self.params["production_steps"]
            if strain is None
            else strain / (self.params["timestep"] * self.params["shear_rate"])
        )
        return rate * steps

    def mechanics_start(self):
        return steady_window(self.series)

    def heat_starts(self):
        """Per tau, the strain where the runner's MSER-5 window on q_conv starts."""
        return [
            self.fluxes["strain"][mser_truncation(self.fluxes[per_tau_name("q_conv", tau)])]
            for tau in TAUS
        ]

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
            keep = data["strain"] - self.start_strain <= strain_max + 1e-9
            data = {k: v[keep] for k, v in data.items()}
        for k, tau in enumerate(TAUS):
            if heat_starts is None:
                first = mser_truncation(data[per_tau_name("q_conv", tau)])
            else:
                first = int(np.searchsorted(data["strain"], heat_starts[k] - 1e-9))
            for name in ("q_cond", "q_conv"):
                values = data[per_tau_name(name, tau)][first:]
                out[(name, tau)] = (float(values.mean()), block_standard_error(values)[0])
            (qc, ec), (qv, ev) = out[("q_cond", tau)], out[("q_conv", tau)]
            nu = qv / qc
            out[("Nu", tau)] = (nu, abs(nu) * float(np.hypot(ec / qc, ev / qv)))
        return out
