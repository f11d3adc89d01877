#include "contact/contact_model.hpp"

namespace crushlab {

const char* to_string(NormalLaw l) { return l == NormalLaw::kHertz ? "hertz" : "linear"; }
const char* to_string(TangentialLaw l) {
  switch (l) {
    case TangentialLaw::kMindlin: return "mindlin";
    case TangentialLaw::kMindlinRescale: return "mindlin_rescale";
    default: return "linear";
  }
}
const char* to_string(DampingLaw l) { return l == DampingLaw::kNone ? "none" : "viscous"; }

const char* to_string(FrictionLimit f) { return f == FrictionLimit::kElastic ? "elastic" : "total"; }
const char* to_string(TorqueArm a) { return a == TorqueArm::kContactPoint ? "contact_point" : "radius"; }

const char* to_string(WallLaw l) { return l == WallLaw::kRigidHertz ? "rigid_hertz" : "pfc3d_3_1"; }

}  // namespace crushlab
