// The layouts of the global vectors of our fixes and computes (thermo f_ID[k], c_ID[k]): per
// style, the enum its compute_vector() is indexed by and, beside it, the names of its outputs,
// held to the same count by a static_assert. One source: `dryconv -layouts` prints every table
// as one JSON object (the build writes it to build/layouts.json), so that the scripts that
// write inputs and read outputs look a column up by name instead of knowing its position.
//
// The JSON object:
//   {"schema_version": 1,
//    "styles": {
//      "stress/servo": {"kind": "fix", "columns": ["H", "H_rate", "sigma_yy", ...]},
//      "heat/contact_conduction": {"kind": "fix", "per_field": ["heat"],
//                                  "fields_then": ["substeps", "advected"]},
//      "heat/fluxes": {"kind": "compute", "per_field": ["q_cond", ...], "fields_then": [...]},
//      "coordination": {"kind": "compute", "scalar": "coordination"},
//      ...}}
// "kind": "fix" (referenced as f_ID) or "compute" (c_ID).
// "columns": the vector is [columns]: columns[p] (p from 0) is f_ID[p + 1].
// "per_field" and "fields_then": the vector is P = len(per_field) values for each of the n
//   fields (the heat capacities of the heat fix, in the order given), then the fields_then
//   values: per_field[p] of field k (k from 1) is [(k - 1) P + p + 1], fields_then[q] is
//   [n P + q + 1].
// "scalar": a global scalar (c_ID), no vector.
#ifndef DRYCONV_OUTPUT_LAYOUTS_H
#define DRYCONV_OUTPUT_LAYOUTS_H

#include <cstddef>
#include <iterator>
#include <string>

namespace dryconv {
namespace layout {

// Bumped when the JSON's shape (not a style's columns) changes.
constexpr int SCHEMA_VERSION = 1;

// fix stress/servo (fix_stress_servo.h describes each value).
namespace stress_servo {
enum Out {
  OUT_HEIGHT,
  OUT_HEIGHT_RATE,
  OUT_SIGMA_YY,
  OUT_SIGMA_YY_KINETIC,
  OUT_SHEAR_STRESS,
  OUT_KINETIC_ENERGY,
  OUT_TILT_INCREMENT,
  OUT_TILT_RATE,
  OUT_STRAIN,
  OUT_DILATION_VISCOSITY,
  OUT_DAMPING_STRESS,
  OUT_COUNT
};
constexpr const char *COLUMNS[] = {"H",
                                   "H_rate",
                                   "sigma_yy",
                                   "sigma_yy_kinetic",
                                   "sigma_xy",
                                   "kinetic_energy",
                                   "tilt_increment",
                                   "tilt_rate",
                                   "strain",
                                   "dilation_viscosity",
                                   "damping_stress"};
static_assert(std::size(COLUMNS) == OUT_COUNT, "a name per output of fix stress/servo");
} // namespace stress_servo

// fix contact/torques (fix_contact_torques.h describes each value).
namespace contact_torques {
enum Out {
  OUT_CONTACTS,
  OUT_ROLLING_SLIDING,
  OUT_TWISTING_SLIDING,
  OUT_STORED,
  OUT_DISSIPATED,
  OUT_EXCHANGED,
  OUT_COUNT
};
constexpr const char *COLUMNS[] = {
    "contacts", "rolling_sliding_fraction", "twisting_sliding_fraction", "stored", "dissipated",
    "exchanged"};
static_assert(std::size(COLUMNS) == OUT_COUNT, "a name per output of fix contact/torques");
} // namespace contact_torques

// fix energy/budget: totals over the cell (not normalized), cumulative terms since the first
// setup of the fix (fix_energy_budget.h gives the balance they close).
namespace energy_budget {
enum Out {
  O_SHEAR,
  O_DIL,
  O_REMAP,
  O_IMAGE,
  O_K,
  O_UN,
  O_UT,
  O_UR,
  O_DN,
  O_DT,
  O_SLIDE,
  O_PROJ,
  O_SOURCE,
  O_DR,
  O_RESIDUAL,
  O_WIN,
  O_STORED,
  O_DISSIPATED,
  O_FORCE_ERR,
  O_SPRING_ERR,
  O_TORQUES,
  O_DIL_EXACT,
  O_SPRING_GRAINS,
  O_SPRING_PAIR,
  O_NORMAL_GRAINS,
  O_UN0,
  O_LAG,
  O_ATOM_POWER,
  O_COUNT
};
constexpr const char *COLUMNS[] = {
    // 1 int G V sigma_xy dt, V sigma_xy = -sum_c F_x r_y - sum_i m c_x c_y (the contact virial
    //   with the x-force and the y-branch, plus the kinetic part)
    "W_shear",
    // 2 W_dil,sigma: -sum sigma_yy dV over the servo's height changes, sigma_yy (contact
    //   virial + kinetic) the mean of the full steps before and after the move (a check of
    //   [22], not in W_in: measured 1-2 % from it)
    "W_dil",
    // 3 kinetic energy of the fluctuations changed by the cell's remapping between two steps
    //   (servo rescale of y; a grain wrapping through y gets v_y += dH/dt): the kinetic energy
    //   at the half step, against its prediction from the full step (fix nve/sphere's half
    //   kick; without that fix, no kick)
    "W_remap",
    // 4 work of the contact forces across y on the part of the image velocity shift that the
    //   grains' motion does not have: dH/dt in y (the servo moves grains by rescaling y, not
    //   through v; the elastic normal force is left out, its part is in U_n), tilt rate - G H
    //   in x
    "W_image",
    "K",       // 5 kinetic energy of the fluctuations, translational + rotational (now)
    "U_n",     // 6 Hertz elastic energy, sum 2/5 F_n delta (now)
    "U_t",     // 7 tangential springs, sum 1/2 k_t |xi|^2 (now)
    "U_r",     // 8 springs of fix contact/torques, f_torques[4] (now; 0 without)
    "D_n",     // 9 normal viscous damping
    "D_t",     // 10 tangential viscous damping
    "D_slide", // 11 Coulomb sliding
    "D_proj",  // 12 spring energy lost by projecting xi onto the new tangent plane
    // 13 energy the tangential springs gain when k_t changes with the overlap at fixed xi (and
    //    lose when a contact opens: its spring goes with k_t -> 0), plus the same for the
    //    springs of fix contact/torques, f_torques[6] since setup (0 without)
    "S_kt",
    "D_r",      // 14 dashpots and caps of fix contact/torques, f_torques[5] since setup
    "residual", // 15 [16]+[13] - ([5]+[6]+[7]+[8] - E_0) - ([9]+[10]+[11]+[12]+[14])
    "W_in",     // 16 [1]+[22]+[3]+[4]+[27]
    "dE",       // 17 Delta E_stored = [5]+[6]+[7]+[8] - E_0
    "D",        // 18 [9]+[10]+[11]+[12]+[14]
    // 19 largest |F_pair - F_recomputed| / largest |F| of a grain, this step (the check that
    //    the fix books the pair's forces)
    "force_err",
    // 20 largest mismatch of the replayed tangential spring, relative to mu |F_n| / k_t
    "spring_err",
    // 21 1 when the torque terms 8 and 14 come from a fix contact/torques, 0 when there is
    //    none, -1 when there is one whose vector lacks them (then the budget misses its terms)
    "torques",
    // 22 W_dil,exact: the energy the servo's rescales put into the normal springs, per contact
    //    U_n(delta after) - U_n(delta before)
    "W_dil_exact",
    // 23 work of the grains on the tangential springs, trapezoid of k_t xi . v_t (full steps)
    "spring_grains",
    // 24 the same from the pair's spring steps, sum of (f_old + f)/2 . v_t dt
    "spring_pair",
    // 25 work of the grains on the elastic normal springs, trapezoid of -k_n delta v_n
    "normal_grains",
    // 26 U_n at the first setup (so that, at constant height, 25 compares with
    //    [6] - [26] - [27])
    "U_n0",
    // 27 energy the Lees-Edwards images put into the normal springs by moving more (or less)
    //    than their image velocity says: fix deform tilts the box at the end of a step, so the
    //    first step of a run does not move the images (and a later run's setup moves them by
    //    one step at once)
    "W_lag",
    // 28 trapezoid of sum_i F_i . c_i + T_i . omega_i - G m c_x v_y (what velocity Verlet
    //    gives the fluctuations' kinetic energy, from the grains' total forces and torques)
    "atom_power"};
static_assert(std::size(COLUMNS) == O_COUNT, "a name per output of fix energy/budget");
} // namespace energy_budget

// fix heat/contact_conduction: per field k, the total heat sum_i m_i C_k theta_i; then the
// largest number of sub-steps (stages) used this step and the heat per unit capacity that
// advection has added (fix_heat_contact_conduction.h).
namespace heat_contact_conduction {
enum PerField { HEAT, PER_FIELD_COUNT };
constexpr const char *PER_FIELD[] = {"heat"};
static_assert(std::size(PER_FIELD) == PER_FIELD_COUNT, "a name per field's output");
enum FieldsThen { SUBSTEPS, ADVECTED, FIELDS_THEN_COUNT };
constexpr const char *FIELDS_THEN[] = {"substeps", "advected"};
static_assert(std::size(FIELDS_THEN) == FIELDS_THEN_COUNT, "a name per output after the fields");
} // namespace heat_contact_conduction

// compute heat/fluxes: per field, the flux densities in units of q_s and STD(T~); then STD(v_y)
// (compute_heat_fluxes.h).
namespace heat_fluxes {
enum PerField { Q_COND, Q_CONV, Q_CONV_EQ3, STD_THETA, PER_FIELD_COUNT };
constexpr const char *PER_FIELD[] = {"q_cond", "q_conv", "q_conv_eq3", "std_theta"};
static_assert(std::size(PER_FIELD) == PER_FIELD_COUNT, "a name per field's output");
enum FieldsThen { STD_VY, FIELDS_THEN_COUNT };
constexpr const char *FIELDS_THEN[] = {"std_vy"};
static_assert(std::size(FIELDS_THEN) == FIELDS_THEN_COUNT, "a name per output after the fields");
} // namespace heat_fluxes

// fix displacement/y: mass-weighted moments of the grains' y displacement since the fix was
// defined, and Eq. (3) of a field that does not conduct (fix_displacement_y.h).
namespace displacement_y {
enum Out {
  OUT_MEAN,
  OUT_MEAN_SQUARE,
  OUT_VARIANCE,
  OUT_MEAN_SQUARE_NUMBER,
  OUT_COVARIANCE_VY,
  OUT_EQ3_PER_TAU,
  OUT_COUNT
};
constexpr const char *COLUMNS[] = {"dy_mean",         "dy2_mean",         "dy_variance",
                                   "dy2_mean_number", "dy_vy_covariance", "q_eq3_per_tau"};
static_assert(std::size(COLUMNS) == OUT_COUNT, "a name per output of fix displacement/y");
} // namespace displacement_y

// compute coordination: a scalar, the mean number of contacts per grain.
namespace coordination {
constexpr const char *SCALAR = "coordination";
} // namespace coordination

// The JSON object described above, for `dryconv -layouts`.
std::string layouts_json();

} // namespace layout
} // namespace dryconv

#endif
