// ContactHistory: what a contact remembers from one step to the next.
#pragma once
#include "core/vec3.hpp"

namespace crushlab {

struct ContactHistory {
  Vec3 shear;                   // elastic shear force on body 1, a global vector [N]
  double shear_stiffness = 0;   // tangent shear stiffness of the previous step [N/m]
  Vec3 damping_force;           // viscous damping force on body 1 of the previous step [N]
};

}  // namespace crushlab
