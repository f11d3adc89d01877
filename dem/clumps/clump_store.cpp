#include "clumps/clump_store.hpp"

#include <Eigen/Dense>
#include <stdexcept>

namespace crushlab {

std::size_t ClumpStore::make_clump(Particles& p, const std::vector<std::uint32_t>& list) {
  if (list.empty()) throw std::invalid_argument("clump: no members");
  if (clump_of.size() != p.size()) {
    clump_of.resize(p.size(), -1);
    saved_inv_mass_.resize(p.size(), 0.0);
    saved_inv_inertia_.resize(p.size(), 0.0);
  }
  if (member_begin.empty()) member_begin.push_back(0);
  const std::size_t c = mass.size();
  // mass, centre of mass, linear and angular momentum
  double M = 0;
  Vec3 X, P;
  for (std::uint32_t i : list) {
    if (clump_of[i] >= 0) throw std::invalid_argument("clump: particle already in a clump");
    M += p.mass[i];
    X += p.mass[i] * p.position[i];
    P += p.mass[i] * p.velocity[i];
  }
  X = X / M;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  Vec3 L;
  for (std::uint32_t i : list) {
    const Vec3 r = p.position[i] - X;
    const Eigen::Vector3d e(r.x, r.y, r.z);
    I += p.inertia[i] * Eigen::Matrix3d::Identity() + p.mass[i] * (e.dot(e) * Eigen::Matrix3d::Identity() - e * e.transpose());
    L += p.mass[i] * cross(r, p.velocity[i] - P / M) + p.inertia[i] * p.angular_velocity[i];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) *= -1.0;  // proper rotation
  const Vec3 a0{axes(0, 0), axes(1, 0), axes(2, 0)}, a1{axes(0, 1), axes(1, 1), axes(2, 1)},
      a2{axes(0, 2), axes(1, 2), axes(2, 2)};
  const Quaternion q = Quaternion::from_axes(a0, a1, a2);
  mass.push_back(M);
  principal_inertia.push_back({eig.eigenvalues()(0), eig.eigenvalues()(1), eig.eigenvalues()(2)});
  position.push_back(X);
  velocity.push_back(P / M);
  angular_momentum.push_back(L);
  orientation.push_back(q);
  force.push_back({});
  torque.push_back({});
  angular_velocity.push_back({});
  for (std::uint32_t i : list) {
    members.push_back(i);
    body_offset.push_back(q.inverse_rotate(p.position[i] - X));
    clump_of[i] = static_cast<std::int32_t>(c);
    saved_inv_mass_[i] = p.inv_mass[i];
    saved_inv_inertia_[i] = p.inv_inertia[i];
    p.inv_mass[i] = 0.0;  // kinematic: moved by the clump
    p.inv_inertia[i] = 0.0;
  }
  member_begin.push_back(static_cast<std::uint32_t>(members.size()));
  angular_velocity[c] = world_angular_velocity(c);
  update_members(p);
  return c;
}

Vec3 ClumpStore::world_angular_velocity(std::size_t c) const {
  const Vec3 Lb = orientation[c].inverse_rotate(angular_momentum[c]);
  const Vec3& I = principal_inertia[c];
  return orientation[c].rotate({Lb.x / I.x, Lb.y / I.y, Lb.z / I.z});
}

double ClumpStore::kinetic_energy(std::size_t c) const {
  return 0.5 * mass[c] * norm2(velocity[c]) + 0.5 * dot(world_angular_velocity(c), angular_momentum[c]);
}

void ClumpStore::update_members(Particles& p) const {
  for (std::size_t c = 0; c < size(); ++c) {
    const Vec3 w = angular_velocity[c];
    for (std::uint32_t k = member_begin[c]; k < member_begin[c + 1]; ++k) {
      const std::uint32_t i = members[k];
      const Vec3 r = orientation[c].rotate(body_offset[k]);
      p.position[i] = position[c] + r;
      p.velocity[i] = velocity[c] + cross(w, r);
      p.angular_velocity[i] = w;
    }
  }
}

void ClumpStore::release(Particles& p, std::size_t c) {
  update_members(p);
  for (std::uint32_t k = member_begin[c]; k < member_begin[c + 1]; ++k) {
    const std::uint32_t i = members[k];
    clump_of[i] = -1;
    p.inv_mass[i] = saved_inv_mass_[i];
    p.inv_inertia[i] = saved_inv_inertia_[i];
  }
  // keep the clump's slot, emptied (indices of the other clumps stay valid)
  const std::uint32_t b = member_begin[c], e = member_begin[c + 1];
  members.erase(members.begin() + b, members.begin() + e);
  body_offset.erase(body_offset.begin() + b, body_offset.begin() + e);
  for (std::size_t d = c + 1; d < member_begin.size(); ++d) member_begin[d] -= e - b;
  for (std::size_t d = 0; d < size(); ++d)
    for (std::uint32_t k = member_begin[d]; k < member_begin[d + 1]; ++k) clump_of[members[k]] = static_cast<std::int32_t>(d);
  mass[c] = 0.0;
}

}  // namespace crushlab
