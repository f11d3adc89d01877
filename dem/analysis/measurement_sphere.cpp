#include "analysis/measurement_sphere.hpp"

#include <algorithm>
#include <cmath>

namespace crushlab {

double sphere_intersection_volume(double R, double r, double d) {
  if (d >= R + r) return 0.0;
  if (d <= std::abs(R - r)) {
    const double m = std::min(R, r);
    return 4.0 / 3.0 * M_PI * m * m * m;
  }
  // lens of two spheres (e.g. Weisstein, "Sphere-Sphere Intersection", MathWorld)
  const double h = R + r - d;
  return M_PI * h * h * (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d);
}

double MeasurementSphere::solid_volume(const std::vector<Vec3>& x, const std::vector<double>& r) const {
  double v = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) v += sphere_intersection_volume(radius, r[i], norm(x[i] - centre));
  return v;
}

double MeasurementSphere::void_ratio(const std::vector<Vec3>& x, const std::vector<double>& r) const {
  const double vs = solid_volume(x, r);
  const double vm = 4.0 / 3.0 * M_PI * radius * radius * radius;
  return vs > 0 ? (vm - vs) / vs : 0.0;
}

}  // namespace crushlab
