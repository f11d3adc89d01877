// NeighborList: Verlet list of candidate ball-ball pairs built with linked cells.
//
// A pair (i, j), i < j, is listed when |x_i - x_j| < r_i + r_j + skin. The list is rebuilt only
// when some particle has moved more than skin/2 since the last build (then no contact can be
// missed). Building is O(N): particles are binned into cubic cells of edge >= 2 r_max + skin and
// only the 27 surrounding cells are searched. Pairs are stored sorted by (i, j): the order, and
// with it every floating-point sum in the engine, is independent of the cell layout and of the
// number of threads. Per-pair history (the shear force and stiffness) is carried over across rebuilds by a
// merge of the old and new sorted lists, and is zeroed by the engine when a pair separates.
// Pairs of one rigid group (two members of the same clump: group[i] == group[j] >= 0) are not
// listed: they can never touch, and in a sedimenting specimen they are most of the candidates.
#pragma once
#include <cstdint>
#include <vector>

#include "contact/contact_history.hpp"
#include "core/particles.hpp"

namespace crushlab {

class NeighborList {
 public:
  // Rebuilds the list around the current positions, keeping the history of surviving pairs.
  // `group` (optional, one entry per particle, -1 = none): pairs of one group are left out.
  void build(const Particles& p, double skin, const std::int32_t* group = nullptr);
  // True when some particle has moved more than skin/2 since the last build (or never built).
  bool needs_rebuild(const Particles& p) const;
  double max_displacement2(const Particles& p) const;

  std::size_t size() const { return first.size(); }
  // Index of pair (i, j) with i < j, or -1 when it is not listed. O(log n).
  long find(std::uint32_t i, std::uint32_t j) const;

  // --- pair data, one entry per listed pair, sorted by (first, second) ---
  std::vector<std::uint32_t> first, second;
  std::vector<ContactHistory> history;  // per-pair contact history (shear force on `first`)
  // Pairs whose first index is i occupy [row_begin[i], row_begin[i+1]).
  std::vector<std::uint32_t> row_begin;
  // Pairs whose second index is j: col_pair[col_begin[j] .. col_begin[j+1]).
  std::vector<std::uint32_t> col_begin, col_pair;

  double skin = 0.0;
  long builds = 0;

  template <class IO>
  void visit_state(IO& io) {
    io(first), io(second), io(history), io(row_begin), io(col_begin), io(col_pair), io(skin), io(builds);
    io(reference_position_);
  }

 private:
  std::vector<Vec3> reference_position_;
  // cell scratch, kept to avoid reallocation
  std::vector<std::uint32_t> cell_of_, cell_start_, cell_items_;
};

}  // namespace crushlab
