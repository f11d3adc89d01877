// BondStore: all parallel bonds of a scene, structure of arrays, one entry per bond with its
// own properties (so strength and stiffness distributions are possible). Bonds are flagged
// broken, never erased during a run; a broken bond carries no force.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bonds/parallel_bond.hpp"
#include "core/particles.hpp"

namespace crushlab {

struct BondProperties {
  double radius_multiplier = 0.5;  // alpha_rad [-] (report: 0.5)
  double normal_stiffness = 0;     // k_n per unit area [Pa/m] (report: 475 GPa/mm = 4.75e14 Pa/m)
  double shear_stiffness = 0;      // k_s per unit area [Pa/m]
  double tensile_strength = 0;     // sigma_c [Pa] (report: 465 MPa)
  double shear_strength = 0;       // tau_c [Pa]
};

struct BondBreak {
  std::uint32_t bond;
  BondFailure mode;
  double time;       // [s]
  Vec3 position;     // bond centre [m]
  double energy;     // strain energy released [J]
};

class BondStore {
 public:
  std::size_t size() const { return first.size(); }
  // Adds a bond between particles i and j (stored with the smaller index first).
  std::size_t add(const Particles& p, std::uint32_t i, std::uint32_t j, const BondProperties& props);
  // Bonds every pair whose surfaces are closer than `gap` (overlapping pairs included). O(N).
  std::size_t install_at_contacts(const Particles& p, double gap, const BondProperties& props);
  long intact() const;
  long broken(BondFailure mode) const;
  // For output: (first, second) of every bond, and its failure as 0 intact, 1 tension, 2 shear.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs() const;
  std::vector<std::uint8_t> failure_codes() const;
  // Builds the per-particle index (bonds of particle i: pair_of[begin[i] .. begin[i+1])).
  void index(std::size_t particles);
  BondParameters parameters(std::size_t b) const { return {radius[b], kn[b], ks[b], sigma_c[b], tau_c[b]}; }

  // --- per bond ---
  std::vector<std::uint32_t> first, second;
  std::vector<double> radius;            // R [m]
  std::vector<double> kn, ks;            // stiffness per unit area [Pa/m]
  std::vector<double> sigma_c, tau_c;    // strengths [Pa]
  std::vector<BondState> state;
  std::vector<BondFailure> failure;
  // --- per particle index ---
  std::vector<std::uint32_t> begin, pair_of;
  // --- breakage record ---
  std::vector<BondBreak> breaks;

  // Appends the bonds of `other` with both ball indices shifted by `offset` (properties, state
  // and failure flags as they are). The per-particle index must be rebuilt (index()).
  void append(const BondStore& other, std::uint32_t offset);

  template <class IO>
  void visit_state(IO& io) {
    io(first), io(second), io(radius), io(kn), io(ks), io(sigma_c), io(tau_c), io(state), io(failure);
    io(begin), io(pair_of), io(breaks);
  }
};

}  // namespace crushlab
