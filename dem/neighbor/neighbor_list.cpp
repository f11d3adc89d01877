#include "neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crushlab {

bool NeighborList::needs_rebuild(const Particles& p) const {
  if (builds == 0 || reference_position_.size() != p.size()) return true;
  return max_displacement2(p) > 0.25 * skin * skin;
}

double NeighborList::max_displacement2(const Particles& p) const {
  double m = 0.0;
  const std::size_t n = p.size();
#pragma omp parallel for reduction(max : m) schedule(static) if (n >= 8192)
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, norm2(p.position[i] - reference_position_[i]));
  return m;
}

long NeighborList::find(std::uint32_t i, std::uint32_t j) const {
  if (i > j) std::swap(i, j);
  if (i + 1 >= row_begin.size()) return -1;
  auto b = second.begin() + row_begin[i], e = second.begin() + row_begin[i + 1];
  auto it = std::lower_bound(b, e, j);
  return (it != e && *it == j) ? static_cast<long>(it - second.begin()) : -1;
}

void NeighborList::build(const Particles& p, double skin_, const std::int32_t* group) {
  skin = skin_;
  const std::size_t n = p.size();
  std::vector<std::uint32_t> new_first, new_second;
  new_first.reserve(first.size() + 16);
  new_second.reserve(second.size() + 16);

  if (n > 0) {
    // Bounding box and cell grid.
    Vec3 lo = p.position[0], hi = p.position[0];
    double rmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& x = p.position[i];
      lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
      hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
      rmax = std::max(rmax, p.radius[i]);
    }
    double cell = 2.0 * rmax + skin;
    if (!(cell > 0.0)) cell = 1.0;
    auto dims = [&](double c, int d) {  // clamped before the cast: a box of 1e100 m must not overflow a long
      return std::max(1L, static_cast<long>(std::min(std::floor((hi[d] - lo[d]) / c) + 1, 1e9)));
    };
    long nx = dims(cell, 0), ny = dims(cell, 1), nz = dims(cell, 2);
    // Keep the grid O(N) even when a few particles fly far away.
    const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
    while (static_cast<double>(nx) * ny * nz > max_cells) {
      cell *= 1.5;
      nx = dims(cell, 0), ny = dims(cell, 1), nz = dims(cell, 2);
    }
    const long ncell = nx * ny * nz;
    cell_of_.resize(n);
    cell_start_.assign(ncell + 1, 0);
    auto coord = [&](double v, double l, long nd) {
      return std::min(nd - 1, std::max(0L, static_cast<long>((v - l) / cell)));
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& x = p.position[i];
      const long c = (coord(x.z, lo.z, nz) * ny + coord(x.y, lo.y, ny)) * nx + coord(x.x, lo.x, nx);
      cell_of_[i] = static_cast<std::uint32_t>(c);
      ++cell_start_[c + 1];
    }
    for (long c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_items_.resize(n);
    {
      std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
      for (std::size_t i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }
    // Candidate pairs, row by row in index order; each row sorted by j. Blocks of rows on the
    // OpenMP team, then joined in block order: the same list for any thread count.
    constexpr std::size_t kRows = 4096;
    const std::size_t nblocks = (n + kRows - 1) / kRows;
    std::vector<std::vector<std::uint32_t>> block_first(nblocks), block_second(nblocks);
#pragma omp parallel for schedule(dynamic) if (n >= 8192)
    for (std::size_t b = 0; b < nblocks; ++b) {
      std::vector<std::uint32_t> row, &bf = block_first[b], &bs = block_second[b];
      for (std::size_t i = b * kRows; i < std::min(n, (b + 1) * kRows); ++i) {
        const Vec3& xi = p.position[i];
        const double ri = p.radius[i];
        const std::int32_t gi = group ? group[i] : -1;
        const long c = cell_of_[i];
        const long cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
        row.clear();
        for (long z = std::max(0L, cz - 1); z <= std::min(nz - 1, cz + 1); ++z)
          for (long y = std::max(0L, cy - 1); y <= std::min(ny - 1, cy + 1); ++y)
            for (long x = std::max(0L, cx - 1); x <= std::min(nx - 1, cx + 1); ++x) {
              const long cc = (z * ny + y) * nx + x;
              for (std::uint32_t k = cell_start_[cc]; k < cell_start_[cc + 1]; ++k) {
                const std::uint32_t j = cell_items_[k];
                if (j <= i || (gi >= 0 && group[j] == gi)) continue;
                const double cut = ri + p.radius[j] + skin;
                if (norm2(p.position[j] - xi) < cut * cut) row.push_back(j);
              }
            }
        std::sort(row.begin(), row.end());
        for (std::uint32_t j : row) {
          bf.push_back(static_cast<std::uint32_t>(i));
          bs.push_back(j);
        }
      }
    }
    for (std::size_t b = 0; b < nblocks; ++b) {
      new_first.insert(new_first.end(), block_first[b].begin(), block_first[b].end());
      new_second.insert(new_second.end(), block_second[b].begin(), block_second[b].end());
    }
  }

  // Carry the history of surviving pairs over (merge of two sorted lists).
  std::vector<ContactHistory> new_history(new_first.size());
  {
    std::size_t a = 0;
    for (std::size_t k = 0; k < new_first.size() && a < first.size(); ++k) {
      const auto key = [](std::uint32_t i, std::uint32_t j) { return (std::uint64_t(i) << 32) | j; };
      const std::uint64_t want = key(new_first[k], new_second[k]);
      while (a < first.size() && key(first[a], second[a]) < want) ++a;
      if (a < first.size() && key(first[a], second[a]) == want) new_history[k] = history[a];
    }
  }
  first.swap(new_first);
  second.swap(new_second);
  history.swap(new_history);

  // Row and column indices.
  row_begin.assign(n + 1, 0);
  col_begin.assign(n + 1, 0);
  for (std::size_t k = 0; k < first.size(); ++k) {
    ++row_begin[first[k] + 1];
    ++col_begin[second[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    row_begin[i + 1] += row_begin[i];
    col_begin[i + 1] += col_begin[i];
  }
  col_pair.resize(first.size());
  {
    std::vector<std::uint32_t> fill(col_begin.begin(), col_begin.end() - 1);
    for (std::size_t k = 0; k < first.size(); ++k) col_pair[fill[second[k]]++] = static_cast<std::uint32_t>(k);
  }
  reference_position_ = p.position;
  ++builds;
}

}  // namespace crushlab
