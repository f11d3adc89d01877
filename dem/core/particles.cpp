#include "core/particles.hpp"

#include <cmath>

namespace crushlab {

void Particles::reserve(std::size_t n) {
  for (auto* v : {&position, &velocity, &angular_velocity, &force, &torque, &applied_force}) v->reserve(n);
  for (auto* v : {&radius, &mass, &inertia, &inv_mass, &inv_inertia}) v->reserve(n);
  material.reserve(n);
  flags.reserve(n);
  id.reserve(n);
}

std::size_t Particles::add_sphere(const Vec3& x, double r, double rho, std::uint16_t mat,
                                  const Vec3& v, const Vec3& w, std::uint8_t flag) {
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const double I = 0.4 * m * r * r;  // solid sphere
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.push_back({});
  torque.push_back({});
  applied_force.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(I);
  inv_mass.push_back((flag & kFixedTranslation) ? 0.0 : 1.0 / m);
  inv_inertia.push_back((flag & kFixedRotation) ? 0.0 : 1.0 / I);
  material.push_back(mat);
  flags.push_back(flag);
  id.push_back(static_cast<std::uint32_t>(radius.size() - 1));
  return radius.size() - 1;
}

namespace {
template <class T>
void apply(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  for (auto* v : {&position, &velocity, &angular_velocity, &force, &torque, &applied_force}) apply(*v, order);
  for (auto* v : {&radius, &mass, &inertia, &inv_mass, &inv_inertia}) apply(*v, order);
  apply(material, order);
  apply(flags, order);
  apply(id, order);
}

void Particles::set_radius(std::size_t i, double r) {
  const double scale = r / radius[i];
  const double s3 = scale * scale * scale;
  radius[i] = r;
  mass[i] *= s3;
  inertia[i] *= s3 * scale * scale;
  if (inv_mass[i] > 0) inv_mass[i] = 1.0 / mass[i];
  if (inv_inertia[i] > 0) inv_inertia[i] = 1.0 / inertia[i];
}

std::vector<long> Particles::remove_if_not(const std::vector<std::uint8_t>& keep) {
  std::vector<std::uint32_t> order;
  std::vector<long> map(size(), -1);
  for (std::size_t i = 0; i < size(); ++i)
    if (keep[i]) {
      map[i] = static_cast<long>(order.size());
      order.push_back(static_cast<std::uint32_t>(i));
    }
  permute(order);  // permute() with a shorter order keeps only those
  return map;
}

std::vector<std::uint32_t> Particles::index_of_id() const {
  std::vector<std::uint32_t> inv(id.size());
  for (std::size_t i = 0; i < id.size(); ++i) inv[id[i]] = static_cast<std::uint32_t>(i);
  return inv;
}

}  // namespace crushlab
