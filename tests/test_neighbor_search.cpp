// Neighbour search (neighbor_list.hpp) against brute force, and contact history across rebuilds.
//
//  * NeighborList::build on random polydisperse packings (radius ratio 3, also with far-away
//    outliers that force the cell grid to coarsen) lists exactly the pairs with
//    |x_i - x_j| < r_i + r_j + skin, sorted by (first, second), with consistent row/column
//    indices and find();
//  * under many random moves, rebuilding only when needs_rebuild(), no pair closer than
//    r_i + r_j + skin - 2 max|displacement| (in particular no touching pair) is ever missing; a
//    negative control without rebuilds shows the check does catch missing contacts;
//  * with a group per sphere (the members of rigid clumps), exactly the brute-force pairs of
//    different groups are listed (ungrouped spheres, -1, pair with everything);
//  * shear history carried over by a rebuild for persisting pairs, zero for new pairs;
//  * in the engine: a sheared ball-ball and ball-wall contact carried along at high speed (many
//    rebuilds) evolves exactly like the same contact at rest (Galilean invariance), which fails if
//    a rebuild drops or misassigns the history.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "engine/simulation.hpp"
#include "neighbor/neighbor_list.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using namespace test;  // physics_test_util.hpp

using PairList = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// n spheres, radii uniform in [r0, 3 r0], centres uniform in a cube sized for a solid fraction
// phi (overlaps allowed: the neighbour list does not care).
Particles random_packing(std::size_t n, double r0, double phi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Particles p;
  std::vector<double> radii(n);
  double vol = 0;
  for (double& r : radii) {
    r = r0 * (1.0 + 2.0 * u01(rng));
    vol += 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double L = std::cbrt(vol / phi);
  for (double r : radii) p.add_sphere({L * u01(rng), L * u01(rng), L * u01(rng)}, r, 1000.0, 0);
  return p;
}

// A list built on p with the given skin.
NeighborList built_list(const Particles& p, double skin) {
  NeighborList nl;
  nl.build(p, skin);
  return nl;
}

// Pairs i < j with |x_i - x_j| < r_i + r_j + margin, in (i, j) order; the same arithmetic as the
// list's criterion, so that borderline pairs are decided identically.
PairList brute_force(const Particles& p, double margin) {
  PairList out;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + margin;
      if (norm2(p.position[j] - p.position[i]) < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

void expect_consistent(const NeighborList& nl, const Particles& p, const PairList& expected) {
  const std::size_t n = p.size(), np = nl.size();
  ASSERT_EQ(nl.first.size(), np);
  ASSERT_EQ(nl.second.size(), np);
  ASSERT_EQ(nl.history.size(), np);
  ASSERT_EQ(np, expected.size());
  for (std::size_t k = 0; k < np; ++k) {
    ASSERT_EQ(nl.first[k], expected[k].first) << "pair " << k;
    ASSERT_EQ(nl.second[k], expected[k].second) << "pair " << k;
  }
  // rows: pairs with first == i occupy [row_begin[i], row_begin[i+1])
  ASSERT_EQ(nl.row_begin.size(), n + 1);
  ASSERT_EQ(nl.row_begin[0], 0u);
  ASSERT_EQ(nl.row_begin[n], np);
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t k = nl.row_begin[i]; k < nl.row_begin[i + 1]; ++k) ASSERT_EQ(nl.first[k], i);
  // columns: col_pair[col_begin[j] .. col_begin[j+1]) are the pairs with second == j, ascending;
  // together they are a permutation of all pairs
  ASSERT_EQ(nl.col_begin.size(), n + 1);
  ASSERT_EQ(nl.col_begin[n], np);
  ASSERT_EQ(nl.col_pair.size(), np);
  std::vector<int> seen(np, 0);
  for (std::uint32_t j = 0; j < n; ++j)
    for (std::uint32_t c = nl.col_begin[j]; c < nl.col_begin[j + 1]; ++c) {
      const std::uint32_t k = nl.col_pair[c];
      ASSERT_LT(k, np);
      ASSERT_EQ(nl.second[k], j);
      if (c > nl.col_begin[j]) {
        ASSERT_LT(nl.col_pair[c - 1], k);
      }
      ++seen[k];
    }
  for (std::size_t k = 0; k < np; ++k) ASSERT_EQ(seen[k], 1) << "pair " << k;
  // find(): every listed pair, in either order; nothing else
  for (std::size_t k = 0; k < np; ++k) {
    ASSERT_EQ(nl.find(nl.first[k], nl.second[k]), static_cast<long>(k));
    ASSERT_EQ(nl.find(nl.second[k], nl.first[k]), static_cast<long>(k));
  }
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
  for (int s = 0; s < 20000; ++s) {
    const std::uint32_t i = pick(rng), j = pick(rng);
    const auto key = std::make_pair(std::min(i, j), std::max(i, j));
    const bool listed = std::binary_search(expected.begin(), expected.end(), key);
    ASSERT_EQ(nl.find(i, j) >= 0, listed && i != j) << i << ", " << j;
  }
}

TEST(NeighborList, MatchesBruteForceOnPolydispersePackings) {
  for (double phi : {0.05, 0.3, 0.55}) {
    Particles p = random_packing(2000, 1e-4, phi, 11);
    const double skin = 0.2e-4;
    NeighborList nl;
    ASSERT_TRUE(nl.needs_rebuild(p));  // never built
    nl.build(p, skin);
    const PairList expected = brute_force(p, skin);
    std::printf("  solid fraction %.2f: %zu pairs listed (%.2f per sphere)\n", phi, nl.size(),
                2.0 * nl.size() / p.size());
    expect_consistent(nl, p, expected);
    EXPECT_FALSE(nl.needs_rebuild(p));
  }
}

TEST(NeighborList, PairsOfOneGroupAreLeftOut) {
  Particles p = random_packing(2000, 1e-4, 0.4, 21);
  std::vector<std::int32_t> group(p.size());
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> g(-1, 30);  // 31 groups and ungrouped spheres
  for (auto& x : group) x = g(rng);
  const double skin = 0.2e-4;
  PairList expected;
  for (const auto& [i, j] : brute_force(p, skin))
    if (group[i] < 0 || group[i] != group[j]) expected.emplace_back(i, j);
  NeighborList nl;
  nl.build(p, skin, group.data());
  std::printf("  %zu of %zu pairs listed across groups\n", nl.size(), brute_force(p, skin).size());
  ASSERT_LT(expected.size(), brute_force(p, skin).size());  // some pairs are inside a group
  expect_consistent(nl, p, expected);
}

TEST(NeighborList, MatchesBruteForceWithFarOutliers) {
  // a few spheres very far away blow up the bounding box: the grid must coarsen (cell *= 1.5
  // until it has <= 8 N + 64 cells) and still find every pair
  Particles p = random_packing(1500, 1e-4, 0.4, 12);
  p.position[7] = {1.0, -2.0, 0.5};
  p.position[8] = {1.0 + 2.5e-4, -2.0, 0.5};  // a listed pair far out
  p.position[900] = {-3.0, 4.0, -1.0};
  NeighborList nl;
  nl.build(p, 0.3e-4);
  expect_consistent(nl, p, brute_force(p, 0.3e-4));
  EXPECT_GE(nl.find(7, 8), 0);
}

TEST(NeighborList, EdgeCases) {
  NeighborList nl;
  Particles p;
  nl.build(p, 0.1);
  EXPECT_EQ(nl.size(), 0u);
  EXPECT_EQ(nl.find(0, 1), -1);
  p.add_sphere({0, 0, 0}, 1.0, 1.0, 0);
  nl.build(p, 0.1);
  EXPECT_EQ(nl.size(), 0u);
  EXPECT_EQ(nl.find(0, 0), -1);
  // two coincident spheres and one just inside / just outside the cut-off
  p.add_sphere({0, 0, 0}, 1.0, 1.0, 0);
  p.add_sphere({2.0999, 0, 0}, 1.0, 1.0, 0);
  p.add_sphere({-2.1001, 0, 0}, 1.0, 1.0, 0);
  nl.build(p, 0.1);
  expect_consistent(nl, p, brute_force(p, 0.1));
  EXPECT_GE(nl.find(0, 1), 0);
  EXPECT_GE(nl.find(0, 2), 0);
  EXPECT_EQ(nl.find(0, 3), -1);
}

// Random motion: every particle takes random steps, a third of them also drift with a fixed
// velocity (so that pairs close in at up to twice the drift speed, the worst case for the skin).
TEST(NeighborList, NoContactIsMissedUnderRandomMotion) {
  Particles p = random_packing(1000, 1e-4, 0.35, 21);
  const double skin = 0.2e-4;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> drift(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    if (i % 3 == 0) drift[i] = Vec3{u(rng), u(rng), u(rng)} * (0.04 * skin);
  auto move = [&](Particles& q) {
    for (std::size_t i = 0; i < q.size(); ++i) q.position[i] += drift[i] + Vec3{u(rng), u(rng), u(rng)} * (0.03 * skin);
  };

  NeighborList nl;
  nl.build(p, skin);
  long rebuilds = 0, checked_touching = 0, missing_guaranteed = 0, missing_touching = 0;
  const int moves = 300;
  for (int m = 0; m < moves; ++m) {
    move(p);
    if (nl.needs_rebuild(p)) {
      nl.build(p, skin);
      ++rebuilds;
    }
    // max displacement since the last build: pairs closer than r_i + r_j + skin - 2 D must be listed
    const double D = std::sqrt(nl.max_displacement2(p));
    ASSERT_LE(D, 0.5 * skin);
    for (const auto& [i, j] : brute_force(p, skin - 2.0 * D)) {
      if (nl.find(i, j) < 0) ++missing_guaranteed;
      const double rs = p.radius[i] + p.radius[j];
      if (norm2(p.position[j] - p.position[i]) < rs * rs) {
        ++checked_touching;
        if (nl.find(i, j) < 0) ++missing_touching;
      }
    }
  }
  std::printf("  %d moves, %ld rebuilds, %ld touching-pair checks\n", moves, rebuilds, checked_touching);
  EXPECT_EQ(missing_guaranteed, 0);
  EXPECT_EQ(missing_touching, 0);
  EXPECT_GT(rebuilds, 10);
  EXPECT_GT(checked_touching, 10000);
}

TEST(NeighborList, NegativeControlWithoutRebuildMissesContacts) {
  // motion as above, never rebuilding: the check above must be able to see missing contacts
  Particles p = random_packing(1000, 1e-4, 0.35, 21);
  const double skin = 0.2e-4;
  NeighborList nl = built_list(p, skin);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> drift(p.size());
  for (auto& d : drift) d = Vec3{u(rng), u(rng), u(rng)} * (0.04 * skin);
  for (int m = 0; m < 100; ++m)
    for (std::size_t i = 0; i < p.size(); ++i) p.position[i] += drift[i];
  long missing = 0;
  for (const auto& [i, j] : brute_force(p, 0.0))
    if (nl.find(i, j) < 0) ++missing;
  std::printf("  without rebuilds: %ld touching pairs missing from the stale list\n", missing);
  EXPECT_TRUE(nl.needs_rebuild(p));
  EXPECT_GT(missing, 0);
}

TEST(NeighborList, HistorySurvivesRebuild) {
  Particles p = random_packing(2000, 1e-4, 0.35, 31);
  const double skin = 0.2e-4;
  NeighborList nl = built_list(p, skin);
  // tag every pair's history with its indices
  auto tag = [](std::uint32_t i, std::uint32_t j) { return Vec3{double(i), double(j), 0.5 * (i + j)}; };
  for (std::size_t k = 0; k < nl.size(); ++k) nl.history[k].shear = tag(nl.first[k], nl.second[k]);
  const PairList before = brute_force(p, skin);
  // move everything by up to two skins per axis: pairs leave, pairs arrive
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& x : p.position) x += Vec3{u(rng), u(rng), u(rng)} * (2.0 * skin);
  nl.build(p, skin);
  const PairList after = brute_force(p, skin);
  expect_consistent(nl, p, after);
  long kept = 0, fresh = 0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const auto key = std::make_pair(nl.first[k], nl.second[k]);
    if (std::binary_search(before.begin(), before.end(), key)) {
      ASSERT_EQ(nl.history[k].shear, tag(key.first, key.second)) << "history of a persisting pair lost";
      ++kept;
    } else {
      ASSERT_EQ(nl.history[k].shear, Vec3{}) << "a new pair inherited history";
      ++fresh;
    }
  }
  std::printf("  %ld persisting pairs kept their history, %ld new pairs start from zero, %zu dropped\n", kept,
              fresh, before.size() - kept);
  EXPECT_GT(kept, 1000);
  EXPECT_GT(fresh, 100);
  EXPECT_GT(static_cast<long>(before.size()) - kept, 100);
}

// ---------------------------------------------------------------------------------------------
// Engine level. A sphere B rests on a sphere A (ball-ball case) or on a wall (ball-wall case)
// under gravity g = (0.1 g, 0, -g): static friction (mu = 0.5) holds it, and the undamped shear
// spring, starting unstretched, oscillates between 0 and 2 m g_x. Both bodies are then given the
// same horizontal velocity U (A and the wall are prescribed; B's rotation is fixed so that it
// cannot roll). For U = 0 nothing is ever rebuilt; for U = 2 m/s the lists are rebuilt every few
// steps. By Galilean invariance the contact force history must be the same in both runs.
std::vector<Vec3> carried_contact(bool wall_case, double U, long* rebuilds) {
  const double r = 1e-3, rho = 2500, g = 9.81, E = 1e8, nu = 0.25;
  const Material mat = make_material(E, nu, rho, 0.5);
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  // static overlap for F_n = m g
  const double e_star = wall_case ? E / (1 - nu * nu) : E / (2 * (1 - nu * nu));
  const double r_star = wall_case ? r : 0.5 * r;
  const double u0 = std::pow(3 * m * g / (4 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
  Simulation sim;
  sim.materials = {mat};
  const Vec3 v{U, 0, 0};
  if (wall_case) {
    Wall w = make_wall("conveyor", {0, 0, 0}, {0, 0, 1}, 0.5);
    w.velocity = v;
    sim.add_wall(w);
    sim.particles.add_sphere({0, 0, r - u0}, r, rho, 0, v, {}, kFixedRotation);
  } else {
    sim.particles.add_sphere({0, 0, 0}, r, rho, 0, v, {}, kFixedTranslation | kFixedRotation);
    sim.particles.add_sphere({0, 0, 2 * r - u0}, r, rho, 0, v, {}, kFixedRotation);
  }
  sim.settings.model = {NormalLaw::kHertz, TangentialLaw::kMindlin, DampingLaw::kNone};
  sim.settings.gravity = {0.1 * g, 0, -g};
  sim.set_time_step(2e-7, "test");
  sim.settings.skin = 1e-5;  // rebuild after 5 um of travel: every ~13 steps at 2 m/s
  sim.initialize();
  std::vector<Vec3> forces;
  const long builds0 = sim.neighbors().builds;
  for (int s = 0; s < 4000; ++s) {
    sim.step();
    forces.push_back(wall_case ? -sim.wall(sim.find_wall("conveyor")).force : sim.pair_state(1, 0).force_on_first);
  }
  *rebuilds = sim.neighbors().builds - builds0;
  return forces;
}

void expect_galilean(bool wall_case) {
  long builds_rest = 0, builds_moving = 0;
  const std::vector<Vec3> rest = carried_contact(wall_case, 0.0, &builds_rest);
  const std::vector<Vec3> moving = carried_contact(wall_case, 2.0, &builds_moving);
  // Tolerance: rounding only. Positions ~1.6e-3 m carry ~4e-19 m of absolute error, relative to
  // a shear-spring stretch ~1e-8 m: ~1e-10; over 4000 steps 1e-7 of the weight is ample.
  double worst = 0, fx_max = 0, fz = 0;
  for (std::size_t s = 0; s < rest.size(); ++s) {
    worst = std::max(worst, norm(rest[s] - moving[s]));
    fx_max = std::max(fx_max, std::abs(rest[s].x));
    fz = std::max(fz, std::abs(rest[s].z));
  }
  std::printf("  %s: rebuilds %ld (at rest %ld); peak shear force %.4g N = %.3f m g_x; max force difference %.2e N\n",
              wall_case ? "ball-wall" : "ball-ball", builds_moving, builds_rest, fx_max, fx_max / (0.1 * fz),
              worst);
  EXPECT_EQ(builds_rest, 0);
  EXPECT_GT(builds_moving, 100);
  EXPECT_GT(fx_max, 1.5 * 0.1 * fz);  // the shear spring really oscillates (peak ~2 m g_x)
  EXPECT_LT(worst, 1e-7 * fz);
}

TEST(EngineHistory, BallBallShearSurvivesRebuilds) { expect_galilean(false); }
TEST(EngineHistory, BallWallShearSurvivesRebuilds) { expect_galilean(true); }

}  // namespace
}  // namespace crushlab
