// Coarse-grained stress from the forces on the particles (Love 1927, Weber 1966; the PFC3D
// measurement sphere, Itasca 2003; Potyondy & Cundall 2004 §2.4). Sign: tension positive.
//  - the Love–Weber moment of particle i: M_i = sum_c sym((x_c - x_i) (x) f_c) over every force
//    f_c acting on it at the point x_c (ball-ball contacts, parallel bonds, walls); its stress is
//    sigma_i = M_i / V_i. The couples of the bonds enter only the antisymmetric part and are left
//    out (the symmetric part is the stress);
//  - a region holding whole particles of total volume V: sigma = sum_i M_i / V. For a body in
//    equilibrium under boundary forces alone this equals (1/V) sum_ext x (x) f: the internal forces
//    cancel pairwise (the identity the tests check);
//  - a measurement sphere (PFC3D): sigma = (1 - n) / sum_p V_p * sum_p M_p over the particles whose
//    centres lie inside, n the porosity of the sphere (its solid volume from the exact lens
//    volumes of measurement_sphere.hpp).
#pragma once
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
  Sym3& operator+=(const Sym3& o) {
    xx += o.xx, yy += o.yy, zz += o.zz, xy += o.xy, xz += o.xz, yz += o.yz;
    return *this;
  }
  Sym3 operator*(double s) const { return {xx * s, yy * s, zz * s, xy * s, xz * s, yz * s}; }
};

// A force on `particle` acting at `point`.
struct PointForce {
  std::uint32_t particle;
  Vec3 point, force;
};

// M_i of every particle [N m] (particles without forces: zero).
std::vector<Sym3> love_weber_moments(const std::vector<Vec3>& centres, const std::vector<PointForce>& forces);

// sum of M_i over `particles` / volume [Pa].
Sym3 region_stress(const std::vector<Sym3>& moments, const std::vector<std::uint32_t>& particles, double volume);

// The measurement-sphere stress [Pa]; zero when no particle centre lies inside.
Sym3 sphere_stress(const std::vector<Vec3>& centres, const std::vector<double>& radii, const std::vector<Sym3>& moments,
                   const Vec3& centre, double radius);

}  // namespace crushlab
