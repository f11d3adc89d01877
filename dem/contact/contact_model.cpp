#include "contact/contact_model.hpp"

#include "contact/law_keywords.hpp"

namespace crushlab {

namespace {
// The words of each law (tables at namespace scope: nothing reads them before main() starts).
const Keywords<NormalLaw> kNormalLaws = {{"hertz", NormalLaw::kHertz}, {"linear", NormalLaw::kLinear}};
const Keywords<TangentialLaw> kTangentialLaws = {
    {"mindlin", TangentialLaw::kMindlin}, {"mindlin_rescale", TangentialLaw::kMindlinRescale}, {"linear", TangentialLaw::kLinear}};
const Keywords<DampingLaw> kDampingLaws = {{"none", DampingLaw::kNone}, {"viscous", DampingLaw::kViscous}};
const Keywords<FrictionLimit> kFrictionLimits = {{"elastic", FrictionLimit::kElastic}, {"total", FrictionLimit::kTotal}};
const Keywords<TorqueArm> kTorqueArms = {{"contact_point", TorqueArm::kContactPoint}, {"radius", TorqueArm::kRadius}};
const Keywords<WallLaw> kWallLaws = {{"rigid_hertz", WallLaw::kRigidHertz}, {"pfc3d_3_1", WallLaw::kPfc31}};
}  // namespace

const Keywords<NormalLaw>& normal_law_keywords() { return kNormalLaws; }
const Keywords<TangentialLaw>& tangential_law_keywords() { return kTangentialLaws; }
const Keywords<DampingLaw>& damping_law_keywords() { return kDampingLaws; }
const Keywords<FrictionLimit>& friction_limit_keywords() { return kFrictionLimits; }
const Keywords<TorqueArm>& torque_arm_keywords() { return kTorqueArms; }
const Keywords<WallLaw>& wall_law_keywords() { return kWallLaws; }

const char* to_string(NormalLaw l) { return word_of(normal_law_keywords(), l); }
const char* to_string(TangentialLaw l) { return word_of(tangential_law_keywords(), l); }
const char* to_string(DampingLaw l) { return word_of(damping_law_keywords(), l); }
const char* to_string(FrictionLimit f) { return word_of(friction_limit_keywords(), f); }
const char* to_string(TorqueArm a) { return word_of(torque_arm_keywords(), a); }
const char* to_string(WallLaw l) { return word_of(wall_law_keywords(), l); }

}  // namespace crushlab
