// Simulation: what is rebuilt after a checkpoint was read (the state itself: engine/simulation_checkpoint.hpp).
#include "engine/simulation.hpp"

namespace crushlab {

void Simulation::restored() {
  build_property_tables();
  pair_live_.assign(neighbors_.size(), 1);
  update_pair_types();
  if (time_step_reason_ == kTimeStepNotSet) time_step_reason_ = "read from a checkpoint";
  initialized_ = true;
}

}  // namespace crushlab
