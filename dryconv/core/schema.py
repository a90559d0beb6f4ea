"""What every record and table of a case says about itself: the schema version, the units,
and what a record of an older schema ran where it lacks a key.

SCHEMA_VERSION counts changes of what a case writes or of what an option means:
  1  params.json without heat_method: its stiff heat fields ran Euler sub-steps;
  2  heat_method recorded (damped Chebyshev stages by default), schema_version and units in
     params.json and summary.json.
"""

SCHEMA_VERSION = 2

# One unit system everywhere (dryconv/core/params.py): d, m, sigma_target, t_i; k_s = 1, G = 1.
UNITS = {
    "length": "d (mean grain diameter)",
    "mass": "m (mass of a grain of diameter d)",
    "stress": "sigma_target (imposed normal stress)",
    "time": "t_i = sqrt(m / (d sigma_yy)) (inertial time)",
    "strain": "shear strain since the start of shear",
    "heat_flux": "q_s = k_s gradT (positive from hot to cold)",
    "temperature": "gradT d",
    "velocity": "d / t_i",
}

# Values of keys a record of an older schema lacks, for what those cases ran: a key missing
# from a newer record takes the option's default instead (dryconv/core/naming.py).
OLDER_DEFAULTS = {1: {"heat_method": "euler"}}


def schema_of(record):
    """The schema version of a params.json or summary.json (1: written before versions)."""
    return int(record.get("schema_version", 1))


def older_defaults(record):
    """What the cases of this record's schema ran where the record is silent."""
    out = {}
    for version, values in sorted(OLDER_DEFAULTS.items()):
        if schema_of(record) <= version:
            for key, value in values.items():
                out.setdefault(key, value)
    return out


def heat_start_strain(params):
    """Strain since the start of shear at which heat started (params.json's start_strain)."""
    return float(params["start_strain"]) if "start_strain" in params else None
