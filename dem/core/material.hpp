// Material: the elastic and frictional properties of one kind of micrograin.
#pragma once
#include <string>

namespace crushlab {

struct Material {
  std::string name;
  double young_modulus = 0.0;  // E [Pa]
  double poisson_ratio = 0.0;  // nu [-], in (-1, 0.5)
  double density = 0.0;        // rho [kg/m^3]
  double friction = 0.0;       // mu [-], ball-ball Coulomb coefficient
  // Viscous contact damping: either a fraction of critical (damping_ratio) or a coefficient of
  // restitution (restitution, in (0, 1]); the case reader converts e to the ratio.
  double damping_ratio = 0.0;  // beta [-]
  // Only for the linear contact law: stiffnesses of this ball's springs [N/m].
  double normal_stiffness = 0.0;
  double shear_stiffness = 0.0;

  double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

}  // namespace crushlab
