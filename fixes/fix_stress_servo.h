// fix ID all stress/servo target S mass M [shear_rate G] [damp R] [every N]
//                         [dilation_damping contacts|none]
//
// Holds the normal stress sigma_yy of a fully periodic cell at S by moving its height H
// (M Hddot = sigma_yy - S, note [13] of Rognon & Einav, PRL 105, 218301 (2010)), remaps the
// grains affinely in y, and integrates the Lees-Edwards tilt so that a `fix deform ... xy
// variable` defined after it keeps the shear rate at G while H changes. With `every N` the
// stress is measured (the virial requested) and H moved only every N steps; `damp R` adds
// -M R Hdot to the law (used only to compress a dilute packing). `dilation_damping contacts`
// adds -eta Hdot/H, the contacts' dashpots resisting the affine dilation (servo_law.h; needs
// `pair_style gran model hertz`): the servo's own damping of its breathing. Images across y
// get no velocity from the servo: like every grain, they move with the rescale, not through v.
//
// Global vector (f_ID[1..]; its names in output_layouts.h):
//   1 H   2 dH/dt   3 sigma_yy (contact virial + fluctuating kinetic)
//   4 kinetic part of sigma_yy   5 shear stress sigma_xy (positive when it resists the shear)
//   6 kinetic energy of the velocity fluctuations   7 tilt increment since the start of the run
//   8 tilt rate G*H   9 shear strain accumulated by this fix (G * time)
//   10 dilation viscosity eta (0 without dilation_damping)   11 eta Hdot/H, the stress the
//   damping takes off sigma_yy in the law (both from the last servo step)
#ifndef DRYCONV_FIX_STRESS_SERVO_H
#define DRYCONV_FIX_STRESS_SERVO_H

#include <vector>

#include "fix.h"

#include "servo_law.h"

namespace LAMMPS_NS {

class FixStressServo : public Fix {
 public:
  FixStressServo(class LAMMPS *lmp, int narg, char **arg);
  ~FixStressServo() override;
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void end_of_step() override;
  void post_integrate() override;
  double compute_vector(int index) override;
  void write_restart(FILE *fp) override;
  void restart(char *buf) override;

 private:
  void measure_stress();
  void rescale_height(double new_height);
  void read_contact_constants();
  double dilation_viscosity();

  double sigma_target_;
  double areal_mass_; // M, mass per unit area of the x-z cross-section
  double shear_rate_;
  double damp_rate_;
  int servo_every_;

  dryconv::CellHeight cell_;
  double sigma_yy_, sigma_yy_kinetic_, shear_stress_, kinetic_energy_;
  double tilt_increment_, strain_;
  double setup_height_; // H when the run started (the runaway check)
  int move_pending_;    // 1: the height moves at the start of the next step

  // dilation_damping contacts: the pair's damping constants per pair of atom types
  struct PairDamping {
    double ystar, mindlin_gstar, beta;
  };
  bool contact_damping_;
  class PairGran *pair_;
  std::vector<PairDamping> damping_;
  double viscosity_, damping_stress_;

  char *virial_id_;
  class Compute *virial_;
};

} // namespace LAMMPS_NS

#endif
