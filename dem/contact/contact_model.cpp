#include "contact/contact_model.hpp"

namespace crushlab {

const char* to_string(NormalLaw l) { return l == NormalLaw::kHertz ? "hertz" : "linear"; }
const char* to_string(TangentialLaw l) { return l == TangentialLaw::kMindlin ? "mindlin" : "linear"; }
const char* to_string(DampingLaw l) { return l == DampingLaw::kNone ? "none" : "viscous"; }

}  // namespace crushlab
