#include "contact/contact_model.hpp"

#include "contact/law_keywords.hpp"

namespace crushlab {

const Keywords<NormalLaw>& normal_law_keywords() {
  static const Keywords<NormalLaw> k = {{"hertz", NormalLaw::kHertz}, {"linear", NormalLaw::kLinear}};
  return k;
}
const Keywords<TangentialLaw>& tangential_law_keywords() {
  static const Keywords<TangentialLaw> k = {
      {"mindlin", TangentialLaw::kMindlin}, {"mindlin_rescale", TangentialLaw::kMindlinRescale}, {"linear", TangentialLaw::kLinear}};
  return k;
}
const Keywords<DampingLaw>& damping_law_keywords() {
  static const Keywords<DampingLaw> k = {{"none", DampingLaw::kNone}, {"viscous", DampingLaw::kViscous}};
  return k;
}
const Keywords<FrictionLimit>& friction_limit_keywords() {
  static const Keywords<FrictionLimit> k = {{"elastic", FrictionLimit::kElastic}, {"total", FrictionLimit::kTotal}};
  return k;
}
const Keywords<TorqueArm>& torque_arm_keywords() {
  static const Keywords<TorqueArm> k = {{"contact_point", TorqueArm::kContactPoint}, {"radius", TorqueArm::kRadius}};
  return k;
}
const Keywords<WallLaw>& wall_law_keywords() {
  static const Keywords<WallLaw> k = {{"rigid_hertz", WallLaw::kRigidHertz}, {"pfc3d_3_1", WallLaw::kPfc31}};
  return k;
}

const char* to_string(NormalLaw l) { return word_of(normal_law_keywords(), l); }
const char* to_string(TangentialLaw l) { return word_of(tangential_law_keywords(), l); }
const char* to_string(DampingLaw l) { return word_of(damping_law_keywords(), l); }
const char* to_string(FrictionLimit f) { return word_of(friction_limit_keywords(), f); }
const char* to_string(TorqueArm a) { return word_of(torque_arm_keywords(), a); }
const char* to_string(WallLaw l) { return word_of(wall_law_keywords(), l); }

}  // namespace crushlab
