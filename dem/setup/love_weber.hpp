// The Love–Weber stress of a running simulation (analysis/stress_average.hpp gives the formulas):
// every force on every particle at its point of action — ball-ball contacts at their contact
// point, parallel bonds at the centre of the bond disc, walls at their contact point — gathered
// from the engine's contact, bond and wall lists. Shared by the virtual material tests
// (calibration/) and the replayed crushing test of the bridge (crush/, bridge/).
#pragma once
#include <vector>

#include "analysis/stress_average.hpp"

namespace crushlab {

class Simulation;

// Every force acting on a particle, with its point of action (each pair force twice: once on each).
std::vector<PointForce> point_forces(const Simulation& sim);

// M_i = sum_c sym((x_c - x_i) (x) f_c) of every particle [N m]; sigma_i = M_i / V_i.
std::vector<Sym3> love_weber_moments(const Simulation& sim);

}  // namespace crushlab
