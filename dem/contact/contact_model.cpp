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

}  // namespace crushlab
