"""The layouts of our fixes' global vectors, from their one source: the driver's own tables
(fixes/output_layouts.h), printed by `dryconv -layouts`. Input writers look an output's index
up here by name; the tables a case writes carry their column names (built here from the same
names), so readers never need positions."""

import json
import subprocess

from dryconv.core.errors import CaseError
from dryconv.core.paths import driver

_STYLES = {}


def styles():
    """{style: layout} of the driver that runs the cases (its -layouts JSON, read once)."""
    binary = driver()
    if binary not in _STYLES:
        try:
            out = subprocess.run([binary, "-layouts"], capture_output=True, text=True, timeout=60)
        except OSError:
            raise CaseError(
                f"the driver {binary} is not built: run `make build` (or `make "
                "case`, which builds it)"
            ) from None
        if out.returncode != 0:
            raise CaseError(f"{binary} -layouts failed: {out.stderr.strip()[:200]}")
        _STYLES[binary] = json.loads(out.stdout)["styles"]
    return _STYLES[binary]


def vector_names(style, fields=0):
    """The names of a style's global vector in order (f_ID[k] is entry k - 1); a per-field
    style with `fields` fields repeats its per-field names for each (then its other names)."""
    layout = styles()[style]
    if "columns" in layout:
        return list(layout["columns"])
    return layout["per_field"] * fields + layout["fields_then"]


def per_field(style):
    return list(styles()[style]["per_field"])


def index(style, name, field=None, fields=0):
    """The 1-based index of output `name` in a style's vector; of field `field` (0-based) for a
    per-field output, with `fields` fields in all."""
    layout = styles()[style]
    if "columns" in layout:
        return layout["columns"].index(name) + 1
    if field is not None:
        return field * len(layout["per_field"]) + layout["per_field"].index(name) + 1
    return fields * len(layout["per_field"]) + layout["fields_then"].index(name) + 1


def tau_tag(tau):
    """A thermal number as a part of a column name that numpy.genfromtxt(names=True) keeps
    as it is (letters, digits, '_'): 0.01 -> 0p01, 1e+05 -> 1e05, 1e-05 -> 1em05."""
    return f"{tau:g}".replace(".", "p").replace("e+", "e").replace("-", "m")


def per_tau_name(name, tau):
    """The column of output `name` of the field of thermal number tau: q_conv_tau100."""
    return f"{name}_tau{tau_tag(tau)}"


def flux_table_names(taus):
    """fluxes.dat (and the first columns of transients.dat): step, strain, then for each tau
    the heat/fluxes outputs of that field, then the rest."""
    names = ["step", "strain"]
    for tau in taus:
        names += [per_tau_name(name, tau) for name in per_field("heat/fluxes")]
    return names + styles()["heat/fluxes"]["fields_then"]


def transient_table_names(taus):
    """transients.dat: the flux table's columns, then fix displacement/y's outputs."""
    return flux_table_names(taus) + vector_names("displacement/y")


def diffusion_table_names():
    """diffusion.dat of a mechanics-only case: step, strain, then fix displacement/y's outputs."""
    return ["step", "strain"] + vector_names("displacement/y")


def budget_table_names(taus):
    """budget.dat: part, step, the total heat of each field, the heat per unit capacity that
    advection added in this part."""
    return (
        ["part", "step"] + [per_tau_name("heat", tau) for tau in taus] + ["advected_per_capacity"]
    )
