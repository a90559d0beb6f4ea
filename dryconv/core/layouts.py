"""The column layouts of our fixes' global vectors, by name: readers and input writers look
outputs up here, never by position."""

# f_ID[1..28] of fix energy/budget, in order (fixes/fix_energy_budget.h).
ENERGY_BUDGET = ("W_shear", "W_dil_sigma", "W_remap", "W_image", "K", "U_n", "U_t", "U_r",
                 "D_n", "D_t", "D_slide", "D_proj", "S_kt", "D_r", "residual", "W_in", "dE",
                 "D", "force_err", "spring_err", "torques", "W_dil", "spring_grains",
                 "spring_pair", "normal_grains", "U_n0", "W_lag", "atom_power")
# compute heat/fluxes: these per field, then std_vy (fixes/compute_heat_fluxes.h).
HEAT_FLUXES_PER_FIELD = ("q_cond", "q_conv", "q_conv_eq3", "std_theta")
HEAT_FLUXES_AFTER = ("std_vy",)
# fix heat/contact_conduction: the total heat of each field, then these
# (fixes/fix_heat_contact_conduction.h).
HEAT_PER_FIELD = ("heat",)
HEAT_AFTER = ("max_stages", "advected_per_capacity")
# f_ID[1..6] of fix displacement/y, in order (fixes/fix_displacement_y.h, names[]).
DISPLACEMENT_Y = ("dy_mean", "dy2_mean", "dy_variance", "dy2_mean_number", "dy_vy_covariance",
                  "q_eq3_per_tau")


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
        names += [per_tau_name(name, tau) for name in HEAT_FLUXES_PER_FIELD]
    return names + list(HEAT_FLUXES_AFTER)


def transient_table_names(taus):
    """transients.dat: the flux table's columns, then fix displacement/y's outputs."""
    return flux_table_names(taus) + list(DISPLACEMENT_Y)


def budget_table_names(taus):
    """budget.dat: part, step, the total heat of each field, the heat per unit capacity that
    advection added in this part."""
    return (["part", "step"] + [per_tau_name("heat", tau) for tau in taus]
            + ["advected_per_capacity"])


def per_field_index(per_field, after, fields, name, field=None):
    """The 1-based index of output `name` (of field `field`, 0-based, for per-field outputs)
    in a vector laid out as `per_field` repeated for each of `fields` fields, then `after`."""
    if field is not None:
        return field * len(per_field) + per_field.index(name) + 1
    return fields * len(per_field) + after.index(name) + 1


def heat_fluxes_index(fields, name, field=None):
    return per_field_index(HEAT_FLUXES_PER_FIELD, HEAT_FLUXES_AFTER, fields, name, field)


def heat_index(fields, name, field=None):
    return per_field_index(HEAT_PER_FIELD, HEAT_AFTER, fields, name, field)


def displacement_index(name):
    return DISPLACEMENT_Y.index(name) + 1


def energy_budget_index(name):
    return ENERGY_BUDGET.index(name) + 1
