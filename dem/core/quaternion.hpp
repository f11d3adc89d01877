// Quaternion (unit, w + xi + yj + zk) for rigid-body orientation: body -> world rotation.
#pragma once
#include <cmath>

#include "core/vec3.hpp"

namespace crushlab {

struct Quaternion {
  double w = 1, x = 0, y = 0, z = 0;

  Quaternion operator*(const Quaternion& b) const {
    return {w * b.w - x * b.x - y * b.y - z * b.z, w * b.x + x * b.w + y * b.z - z * b.y,
            w * b.y - x * b.z + y * b.w + z * b.x, w * b.z + x * b.y - y * b.x + z * b.w};
  }
  Quaternion conjugate() const { return {w, -x, -y, -z}; }
  Quaternion normalized() const {
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    return {w / n, x / n, y / n, z / n};
  }
  // v' = q v q*
  Vec3 rotate(const Vec3& v) const {
    const Vec3 u{x, y, z};
    const Vec3 t = 2.0 * cross(u, v);
    return v + w * t + cross(u, t);
  }
  Vec3 inverse_rotate(const Vec3& v) const { return conjugate().rotate(v); }

  // Rotation by the vector phi (axis phi/|phi|, angle |phi|).
  static Quaternion from_rotation_vector(const Vec3& phi) {
    const double a = norm(phi);
    if (a < 1e-300) return {};
    const double s = std::sin(0.5 * a) / a;
    return {std::cos(0.5 * a), s * phi.x, s * phi.y, s * phi.z};
  }
  // From a proper rotation matrix given by its columns (images of the body axes).
  static Quaternion from_axes(const Vec3& c0, const Vec3& c1, const Vec3& c2);
};

inline Quaternion Quaternion::from_axes(const Vec3& c0, const Vec3& c1, const Vec3& c2) {
  // Shepperd's method on R = [c0 c1 c2]
  const double m00 = c0.x, m11 = c1.y, m22 = c2.z, tr = m00 + m11 + m22;
  Quaternion q;
  if (tr > 0) {
    const double s = 2 * std::sqrt(1 + tr);
    q = {0.25 * s, (c1.z - c2.y) / s, (c2.x - c0.z) / s, (c0.y - c1.x) / s};
  } else if (m00 > m11 && m00 > m22) {
    const double s = 2 * std::sqrt(1 + m00 - m11 - m22);
    q = {(c1.z - c2.y) / s, 0.25 * s, (c1.x + c0.y) / s, (c2.x + c0.z) / s};
  } else if (m11 > m22) {
    const double s = 2 * std::sqrt(1 + m11 - m00 - m22);
    q = {(c2.x - c0.z) / s, (c1.x + c0.y) / s, 0.25 * s, (c2.y + c1.z) / s};
  } else {
    const double s = 2 * std::sqrt(1 + m22 - m00 - m11);
    q = {(c0.y - c1.x) / s, (c2.x + c0.z) / s, (c2.y + c1.z) / s, 0.25 * s};
  }
  return q.normalized();
}

}  // namespace crushlab
