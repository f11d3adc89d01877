#include "analysis/stress_average.hpp"

#include <cmath>

#include "analysis/measurement_sphere.hpp"

namespace crushlab {

std::vector<Sym3> love_weber_moments(const std::vector<Vec3>& centres, const std::vector<PointForce>& forces) {
  std::vector<Sym3> m(centres.size());
  for (const PointForce& f : forces) {
    const Vec3 b = f.point - centres[f.particle];
    Sym3& s = m[f.particle];
    s.xx += b.x * f.force.x, s.yy += b.y * f.force.y, s.zz += b.z * f.force.z;
    s.xy += 0.5 * (b.x * f.force.y + b.y * f.force.x);
    s.xz += 0.5 * (b.x * f.force.z + b.z * f.force.x);
    s.yz += 0.5 * (b.y * f.force.z + b.z * f.force.y);
  }
  return m;
}

Sym3 region_stress(const std::vector<Sym3>& moments, const std::vector<std::uint32_t>& particles, double volume) {
  Sym3 s;
  for (std::uint32_t i : particles) s += moments[i];
  return s * (1.0 / volume);
}

Sym3 sphere_stress(const std::vector<Vec3>& centres, const std::vector<double>& radii, const std::vector<Sym3>& moments,
                   const Vec3& centre, double radius) {
  Sym3 s;
  double vp = 0;
  for (std::size_t i = 0; i < centres.size(); ++i)
    if (norm(centres[i] - centre) <= radius) {
      s += moments[i];
      vp += 4.0 / 3.0 * M_PI * radii[i] * radii[i] * radii[i];
    }
  if (!(vp > 0)) return {};
  const MeasurementSphere ms{centre, radius};
  const double vm = 4.0 / 3.0 * M_PI * radius * radius * radius;
  const double solid_fraction = ms.solid_volume(centres, radii) / vm;  // 1 - n
  return s * (solid_fraction / vp);
}

}  // namespace crushlab
