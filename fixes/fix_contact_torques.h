// fix ID all contact/torques [rolling yes|no] [twisting yes|no] [rolling_coefficient MU_R]
//                            [twisting_coefficient MU_T] [damping ETA]
//                            [simd auto|base|avx2|avx512]
//
// Rolling and twisting resistance at grain contacts, "contact torques for twist and rolling
// with their respective sliding and rolling criteria" (Rognon & Einav, PRL 105, 218301 (2010),
// after Rognon, Einav, Bonivin & Miller, EPL 89, 58006 (2010)). Each is an elastic-plastic
// spring-dashpot on the relative rotation of the two grains (contact_torque_law.h):
//   rolling:  stiffness 4/3 Y* a^3, cap MU_R a F_n            (default MU_R = friction mu)
//   twisting: stiffness 16/3 G* a^3, cap MU_T a F_n          (default MU_T = 3 pi/16 mu, the
//             torque of Coulomb friction over a Hertzian pressure distribution in full slip)
//   dashpots at a fraction ETA of critical damping (default 0.3),
// with a = sqrt(R* delta) the Hertz contact radius and F_n its elastic Hertz force. Y*, G* and
// mu come from the same property/global fixes as the pair style's. The accumulated angles are
// kept per contact in the pair's contact history (extra slots), so LIGGGHTS carries them across
// neighbour rebuilds, processor boundaries, periodic images and restarts.
//
// Global vector (thermo f_ID[k]; sums over the ranks, a contact with a ghost counted once; its
// names in output_layouts.h):
//   [1] contacts with both grains overlapping
//   [2], [3] fractions of them whose rolling, twisting spring is at its cap
//   [4] energy stored in the springs of this step's contacts: sum over contacts and over the
//       two springs of |M_spring|^2 / (2 k) = k |theta|^2 / 2, with M_spring and k = 4/3 Y* a^3
//       or 16/3 G* a^3 of this step (a = sqrt(R* delta) at this step's positions), theta the
//       elastic angle after the step (|M_spring| <= the cap)
//   [5] energy dissipated since the fix was created (kept across restarts): the sum over steps
//       and contacts of gamma |rate|^2 dt (dashpot, elastic steps) and of cap * slip (at the
//       cap; slip = |theta + rate dt| - cap / k, the plastic part of the step's rotation).
//   [6] energy the springs gained other than by the relative rotation, since the fix was
//       created (kept across restarts; < 0: lost): the sum over steps (and runs' setups) of
//       (the last step's angles, normal part removed, at this step's k in this step's
//       contacts) less ([4] of the last step). It is k changing with the overlap while theta is
//       held, theta's normal part removed as the contact turns, and the springs of contacts that
//       open. The torque applies no force, so this energy comes from nowhere: per step, the work of
//       the relative rotations on the torques = d[4] + d[5] - d[6] to the integration order, and
//       kinetic + [4] + [5] - [6] (+ the pair's energies) is conserved.
//   [4], [5] >= 0.
#ifndef DRYCONV_FIX_CONTACT_TORQUES_H
#define DRYCONV_FIX_CONTACT_TORQUES_H

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fix.h"
#include "lmptype.h"

namespace LAMMPS_NS {

class FixContactTorques : public Fix {
 public:
  FixContactTorques(class LAMMPS *lmp, int narg, char **arg);
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;
  int n_history_extra() override;
  bool history_args(char **args) override;
  double compute_vector(int index) override;
  void write_restart(FILE *fp) override;
  void restart(char *buf) override;

  // Read by the contact kernel (a free function, compiled for more than one instruction set).

  // Per type pair (0-based, ntypes x ntypes): what the contact loop needs, precomputed.
  struct ContactConstants {
    double ystar = 0.0;                  // effective Young's modulus Y*
    double rolling_stiffness = 0.0;      // k_roll / a^3 = 4/3 Y*
    double twisting_stiffness = 0.0;     // k_twist / a^3 = 16/3 G*
    double rolling_sqrt_stiffness = 0.0; // their square roots, for the dashpots
    double twisting_sqrt_stiffness = 0.0;
    double rolling_cap = 0.0; // cap / (a F_n)
    double twisting_cap = 0.0;
  };

  // A block of this step's flagged pairs, one column per quantity (apply_torques' loops). Fixed
  // columns of one object: the compiler sees that they do not overlap and runs the kernel in
  // SIMD lanes. 128 contacts: their columns (29 kB) stay in the L1 cache.
  static constexpr int BLOCK = 128;
  struct alignas(64) ContactBlock {
    int i[BLOCK], j[BLOCK], pair_type[BLOCK]; // pair_type: index in constants_
    double *slots[BLOCK];                     // the contact's first history slot of ours
    // read from the grains: x_i - x_j, omega_i - omega_j, |x_i - x_j|^2, R_i + R_j, R_i R_j,
    // I_i I_j, I_i + I_j
    double del[3][BLOCK], wrel[3][BLOCK], rsq[BLOCK], radsum[BLOCK], radius_product[BLOCK];
    double inertia_product[BLOCK], inertia_sum[BLOCK];
    double angle[4][BLOCK];  // the springs' angles (rolling x, y, z, twist): read, advanced
    double moment[3][BLOCK]; // the couple on grain i (-moment on j)
    // per spring (ROLL, TWIST): TorqueEnergy's terms and 1 when at the cap
    double held[2][BLOCK], stored[2][BLOCK], dissipated[2][BLOCK], sliding[2][BLOCK];
  };

 private:
  void apply_torques(bool advance);

  bool rolling_, twisting_;
  double rolling_coefficient_, twisting_coefficient_; // < 0: take the default from mu
  double damping_ratio_;

  int ntypes_;
  std::vector<ContactConstants> constants_;

  struct alignas(64) Grain { // what a contact reads of a grain: one cache line
    double x[3], radius, inertia, omega[3];
  };
  std::vector<Grain> grains_; // owned grains, then ghosts
  struct ListedPair {
    int i, j;
    double *slots;      // the pair's first history slot of ours
    const int *touched; // the pair style's flag: seen in contact since the list was built
  };
  std::vector<ListedPair> pairs_; // the neighbour list's pairs (list_pairs())
  void list_pairs();

  std::unique_ptr<ContactBlock> block_;
  struct TorqueSums {
    double contacts = 0.0, rolling_sliding = 0.0, twisting_sliding = 0.0;
    double held = 0.0, stored = 0.0, dissipated = 0.0;
  };
  template <bool ONE_TYPE, bool ROLLING, bool TWISTING>
  void collect_contacts(double dt, TorqueSums &sums);
  template <bool ONE_TYPE, bool ROLLING, bool TWISTING>
  void torque_block(int n, double dt, TorqueSums &sums);

  enum class Simd { BASE, AVX2, AVX512 };
  Simd simd_; // the kernel's SIMD lanes (init()): the CPU's widest, or `simd`'s
  std::string simd_request_ = "auto";

  class PairGran *pair_;
  int history_offset_;         // first of our slots in each contact's history
  double sliding_contacts_[2]; // this rank's contacts at the rolling, twisting cap
  double contacts_;
  double stored_energy_;     // this rank's share of [4], this step
  double dissipated_energy_; // this rank's share of [5], summed over its steps
  double exchanged_energy_;  // of [6]; only the sum over the ranks has a meaning
  bool seen_a_step_;         // stored_energy_ holds [4] of an earlier call
  bigint pairs_listed_at_;   // neighbor->ncalls when pairs_ was listed
};

} // namespace LAMMPS_NS

#endif
