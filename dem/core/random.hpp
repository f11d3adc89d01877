#pragma once
// Random draws written in the project (issue 28, provenance). The engine std::mt19937_64 is fully
// specified by the C++ standard, but its distributions (std::uniform_real_distribution,
// std::normal_distribution, std::uniform_int_distribution, std::shuffle) are not: another standard
// library (libc++, MSVC) draws other numbers from the same seed, so a seed would give another
// grain, another specimen and another crushing series. These functions are the definition now.
// They are the algorithms of libstdc++ (GCC 12, the Debian 12 compiler that made every committed
// run) written out, so that the committed runs keep their numbers; tests/test_random.cpp checks
// them against libstdc++ draw for draw and against their distributions' moments.
//
//   uniform01     generate_canonical<double, 53>: x / 2^64 for one 64-bit draw x (rounded to
//                 double), the value 1 replaced by the largest double below 1.
//   uniform(a, b) uniform01 x (b - a) + a.
//   NormalDraws   Marsaglia's polar method; the second value of each accepted pair is kept for the
//                 next call, as std::normal_distribution does.
//   uniform_index [0, n) by Lemire's multiply-and-reject (ACM TOMACS 29(1), 2019) on 128 bits.
//   shuffle       Fisher-Yates, two positions from one draw while i (i + 1) fits in 64 bits.
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace crushlab {

using Rng = std::mt19937_64;

inline double uniform01(Rng& g) {
  const double u = static_cast<double>(g()) * 0x1p-64;
  return u < 1.0 ? u : std::nextafter(1.0, 0.0);
}

inline double uniform(Rng& g, double a, double b) { return uniform01(g) * (b - a) + a; }

// Standard normal draws, mean + sd z; one object per stream (it keeps the pair's second value).
class NormalDraws {
 public:
  double operator()(Rng& g, double mean = 0.0, double sd = 1.0) {
    double z;
    if (saved_) {
      saved_ = false;
      z = value_;
    } else {
      double x, y, r2;
      do {
        x = 2.0 * uniform01(g) - 1.0;
        y = 2.0 * uniform01(g) - 1.0;
        r2 = x * x + y * y;
      } while (r2 > 1.0 || r2 == 0.0);
      const double mult = std::sqrt(-2 * std::log(r2) / r2);
      value_ = x * mult;
      saved_ = true;
      z = y * mult;
    }
    return z * sd + mean;
  }

 private:
  bool saved_ = false;
  double value_ = 0.0;
};

// Uniform integer in [0, n), n >= 1.
inline std::uint64_t uniform_index(Rng& g, std::uint64_t n) {
  unsigned __int128 product = static_cast<unsigned __int128>(g()) * n;
  std::uint64_t low = static_cast<std::uint64_t>(product);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      product = static_cast<unsigned __int128>(g()) * n;
      low = static_cast<std::uint64_t>(product);
    }
  }
  return static_cast<std::uint64_t>(product >> 64);
}

template <class T>
void shuffle(std::vector<T>& v, Rng& g) {
  const std::uint64_t n = v.size();
  if (n < 2) return;
  if (UINT64_MAX / n >= n) {  // n^2 fits: two swap positions from one draw
    std::size_t i = 1;
    if (n % 2 == 0) std::swap(v[i++], v[uniform_index(g, 2)]);
    while (i != n) {
      const std::uint64_t range = i + 1;  // positions [0, i] for element i, [0, i + 1] for i + 1
      const std::uint64_t x = uniform_index(g, range * (range + 1));
      std::swap(v[i], v[x / (range + 1)]);
      ++i;
      std::swap(v[i], v[x % (range + 1)]);
      ++i;
    }
    return;
  }
  for (std::size_t i = 1; i != n; ++i) std::swap(v[i], v[uniform_index(g, i + 1)]);
}

}  // namespace crushlab
