#include "engine/energy_ledger.hpp"

#include <algorithm>
#include <cmath>

namespace crushlab {

double EnergyLedger::relative_error() const {
  const double scale = std::abs(initial) + std::abs(work_gravity) + std::abs(work_applied) + std::abs(work_walls) + std::abs(work_shear_stiffness);
  return scale > 0.0 ? std::abs(residual()) / scale : 0.0;
}

}  // namespace crushlab
