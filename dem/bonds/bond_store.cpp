#include "bonds/bond_store.hpp"

#include <algorithm>
#include <stdexcept>

#include "neighbor/neighbor_list.hpp"

namespace crushlab {

std::size_t BondStore::add(const Particles& p, std::uint32_t i, std::uint32_t j, const BondProperties& b) {
  if (i == j || i >= p.size() || j >= p.size()) throw std::invalid_argument("bond: invalid particle pair");
  if (i > j) std::swap(i, j);
  first.push_back(i);
  second.push_back(j);
  radius.push_back(b.radius_multiplier * std::min(p.radius[i], p.radius[j]));
  kn.push_back(b.normal_stiffness);
  ks.push_back(b.shear_stiffness);
  sigma_c.push_back(b.tensile_strength);
  tau_c.push_back(b.shear_strength);
  state.push_back({});
  failure.push_back(BondFailure::kIntact);
  return first.size() - 1;
}

std::size_t BondStore::install_at_contacts(const Particles& p, double gap, const BondProperties& props) {
  NeighborList nl;
  nl.build(p, gap);
  std::size_t added = 0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const std::uint32_t i = nl.first[k], j = nl.second[k];
    if (norm(p.position[j] - p.position[i]) < p.radius[i] + p.radius[j] + gap) {
      add(p, i, j, props);
      ++added;
    }
  }
  return added;
}

long BondStore::intact() const {
  return std::count(failure.begin(), failure.end(), BondFailure::kIntact);
}

void BondStore::append(const BondStore& o, std::uint32_t offset) {
  for (std::size_t b = 0; b < o.size(); ++b) {
    first.push_back(o.first[b] + offset);
    second.push_back(o.second[b] + offset);
  }
  radius.insert(radius.end(), o.radius.begin(), o.radius.end());
  kn.insert(kn.end(), o.kn.begin(), o.kn.end());
  ks.insert(ks.end(), o.ks.begin(), o.ks.end());
  sigma_c.insert(sigma_c.end(), o.sigma_c.begin(), o.sigma_c.end());
  tau_c.insert(tau_c.end(), o.tau_c.begin(), o.tau_c.end());
  state.insert(state.end(), o.state.begin(), o.state.end());
  failure.insert(failure.end(), o.failure.begin(), o.failure.end());
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> BondStore::pairs() const {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out(size());
  for (std::size_t b = 0; b < size(); ++b) out[b] = {first[b], second[b]};
  return out;
}

std::vector<std::uint8_t> BondStore::failure_codes() const {
  std::vector<std::uint8_t> out(size());
  for (std::size_t b = 0; b < size(); ++b) out[b] = static_cast<std::uint8_t>(failure[b]);
  return out;
}

long BondStore::broken(BondFailure mode) const { return std::count(failure.begin(), failure.end(), mode); }

void BondStore::index(std::size_t n) {
  begin.assign(n + 1, 0);
  for (std::size_t b = 0; b < size(); ++b) {
    ++begin[first[b] + 1];
    ++begin[second[b] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) begin[i + 1] += begin[i];
  pair_of.resize(2 * size());
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t b = 0; b < size(); ++b) {  // bonds in index order within each particle
    pair_of[fill[first[b]]++] = static_cast<std::uint32_t>(b);
    pair_of[fill[second[b]]++] = static_cast<std::uint32_t>(b);
  }
}

}  // namespace crushlab
