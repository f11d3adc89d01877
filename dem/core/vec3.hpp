// Vec3: the 3-vector used throughout the engine (SI units, double precision).
// Plain aggregate with inline arithmetic so that the hot loops compile to straight-line code.
#pragma once
#include <cmath>

namespace crushlab {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  // x/s, y/s, z/s as one packed division: the same IEEE quotients as three scalar ones, a third
  // of the divider's time (divisions were among the hottest instructions of the pair and bond
  // kernels; the results stay bit-identical)
  Vec3 operator/(double s) const {
    typedef double v4 __attribute__((vector_size(32)));
    const v4 q = v4{x, y, z, 1.0} / s;
    return {q[0], q[1], q[2]};
  }
  Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
};

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

constexpr Vec3 operator*(double s, const Vec3& v) { return v * s; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm2(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) { return a / norm(a); }
// The unit vector of a direction given at any scale (input normals, axes): divided by its largest
// component first, so that components of 1e200 or 1e-200 neither overflow nor underflow the norm.
// The zero vector (or one with a non-finite component) gives the zero vector: callers refuse it.
inline Vec3 direction(const Vec3& a) {
  const double big = std::fmax(std::fabs(a.x), std::fmax(std::fabs(a.y), std::fabs(a.z)));
  if (!(big > 0.0) || !std::isfinite(big)) return {};
  return normalized(a / big);
}

}  // namespace crushlab
