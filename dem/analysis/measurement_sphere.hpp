// Measurement sphere (PFC's "measurement sphere"; report §2 Table 2 and §4.2 "core"): the
// solid volume of the balls inside a sphere, from the exact ball-sphere intersection (lens)
// volumes, and the void ratio e = (V_sphere - V_solid) / V_solid. Overlaps between balls are
// counted twice (they are ~1% of a radius deep at the report's stresses).
#pragma once
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

// Volume of the intersection of spheres of radii R and r whose centres are d apart.
double sphere_intersection_volume(double R, double r, double d);

struct MeasurementSphere {
  Vec3 centre;
  double radius = 0;
  double solid_volume(const std::vector<Vec3>& x, const std::vector<double>& r) const;
  double void_ratio(const std::vector<Vec3>& x, const std::vector<double>& r) const;
};

}  // namespace crushlab
