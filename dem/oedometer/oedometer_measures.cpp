#include "oedometer/oedometer_measures.hpp"

#include <algorithm>

#include "analysis/measurement_sphere.hpp"

namespace crushlab {

SpecimenStresses specimen_stresses(double L, double h, const WallLoads& f) {
  const double A = L * L;
  SpecimenStresses s;
  s.top = f.top / A;
  s.bottom = f.base / A;
  s.z = (f.top + f.base) / (2 * A);
  s.delta_z = (f.base - f.top) / A;
  s.x = 0.5 * (f.x_min + f.x_max) / (h * L);
  s.y = 0.5 * (f.y_min + f.y_max) / (h * L);
  return s;
}

double specimen_void_ratio(double L, double h, double solid_volume) {
  const double A = L * L;
  return A * h / solid_volume - 1.0;
}

double core_void_ratio(double L, double h, const std::vector<Vec3>& x, const std::vector<double>& r) {
  const MeasurementSphere core{{0.5 * L, 0.5 * L, 0.5 * h}, 0.25 * h};  // diameter h/2 (report §4.2)
  return core.void_ratio(x, r);
}

double broken_ratio(long broken, std::size_t bonds) {
  return double(broken) / std::max<double>(1, bonds);
}

}  // namespace crushlab
