// Internal to dem/engine's Simulation files (simulation*.cpp): the reduction blocks, the threading
// rule and the kernel choice they share. Not part of the engine's public API.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/particles.hpp"
#include "walls/wall.hpp"

namespace crushlab::sim_detail {

// The pair and bond kernels: SIMD (engine/pair_kernels_simd.cpp) unless built with CRUSHLAB_SIMD=OFF.
#if defined(CRUSHLAB_SIMD) && CRUSHLAB_SIMD == 0
constexpr bool kUseSimd = false;
#else
constexpr bool kUseSimd = true;
#endif

// Fixed block size of all reductions: partial sums per block, then a serial sum over blocks,
// so results do not depend on how OpenMP splits the loops.
constexpr std::size_t kBlock = 2048;

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// Adds the time since the previous lap (or construction) to a phase's total [s].
class PhaseClock {
 public:
  void lap(double& total) {
    const Clock::time_point t = Clock::now();
    total += std::chrono::duration<double>(t - t0_).count();
    t0_ = t;
  }

 private:
  Clock::time_point t0_ = Clock::now();
};

// Below this many particles (or pairs) a parallel region costs more than it saves, and on a
// loaded 2-core machine spinning threads can stall the run; such loops run serially.
constexpr std::size_t kParallelMin = 8192;
inline bool parallel_worthwhile(std::size_t items) { return items >= kParallelMin; }

// f(0) .. f(n-1), on the OpenMP team when `parallel` (static schedule), else in a plain loop:
// entering the OpenMP runtime with if(false) still costs ~5% of a small grain's step.
template <class F>
inline void for_each_index(std::size_t n, bool parallel, F&& f) {
  if (parallel) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) f(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// f(wall index, candidate index c, ball i, distance s, radius r) for every ball touching a wall at
// its current position (s < r, inside a finite wall's rectangle), walls in order, candidates in order.
template <class F>
void for_each_wall_contact(const std::vector<Wall>& walls, const Particles& p, F&& f) {
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    const Wall& w = walls[wi];
    for (std::size_t c = 0; c < w.candidates.size(); ++c) {
      const std::uint32_t i = w.candidates[c];
      const double s = w.distance(p.position[i]), r = p.radius[i];
      if (s >= r || !w.covers(p.position[i])) continue;
      f(wi, c, i, s, r);
    }
  }
}

}  // namespace crushlab::sim_detail
