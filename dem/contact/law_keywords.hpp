// The case-file words that select the contact laws of contact_model.hpp and pair_properties.hpp,
// declared once beside the laws: every case reader (scene [contact], crush and calibration
// platen_contact, oedometer wall_contact), to_string() and the key documentation use these.
#pragma once
#include "contact/contact_model.hpp"
#include "core/keyword.hpp"

namespace crushlab {

const Keywords<NormalLaw>& normal_law_keywords();          // "hertz", "linear"
const Keywords<TangentialLaw>& tangential_law_keywords();  // "mindlin", "mindlin_rescale", "linear"
const Keywords<DampingLaw>& damping_law_keywords();        // "none", "viscous"
const Keywords<FrictionLimit>& friction_limit_keywords();  // "elastic", "total"
const Keywords<TorqueArm>& torque_arm_keywords();          // "contact_point", "radius"
const Keywords<WallLaw>& wall_law_keywords();              // "rigid_hertz", "pfc3d_3_1"

// What the two ball-wall laws are, for the key documentation of every key that selects one.
inline const char* kWallLawMeaning =
    "the rigid plane F = 4/3 E/(1−ν²) √R U^(3/2) (textbook Hertz), or PFC3D 3.1's ball-ball law with the ball's "
    "properties and R̃ = R, F = 2G√(2R)/(3(1−ν)) U^(3/2) (report Eq. 8; 2.83x softer)";

}  // namespace crushlab
