// Macrograin generation (report §2): geometric invariants of a generated 2 mm grain, the
// procedure's own targets (1 kPa within 1%, no floater left), reproducibility from the seed, the
// grain file round trip, and the measurement-sphere volumes against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "analysis/measurement_sphere.hpp"
#include "generation/macrograin_generation.hpp"
#include "io/grain_file.hpp"
#include "physics_test_util.hpp"

namespace crushlab {
namespace {

using test::small_grain;

TEST(MacrograinGeneration, SmallGrainSatisfiesTheProcedure) {
  GrainGeometry a;
  GenerationSpec spec = small_grain(5);
  spec.isotropic_method = GenerationSpec::IsotropicMethod::kWalls;  // each wall servo-controlled
  const GenerationReport r = generate_macrograin(spec, a);
  EXPECT_LT(r.servo_deviation, 0.01);   // step 2: isotropic 1 kPa on all six walls
  EXPECT_GE(r.min_contacts, 3);         // step 3: no floater left
  ASSERT_GT(r.micrograins, 10);
  EXPECT_EQ(r.micrograins, long(a.radii.size()));
  EXPECT_EQ(r.bonds, long(a.bonds.size()));
  double volume = 0;
  for (std::size_t i = 0; i < a.radii.size(); ++i) {
    EXPECT_LE(norm(a.centres[i]) + a.radii[i], 1e-3 * (1 + 1e-12));  // step 5: entirely inside
    EXPECT_GE(a.radii[i], 0.2e-3 * (1 - 1e-12));
    volume += 4.0 / 3.0 * M_PI * std::pow(a.radii[i], 3);
  }
  EXPECT_NEAR(volume, r.micrograin_volume, 1e-12 * volume);
  for (const auto& [i, j] : a.bonds) {  // step 4: bonds only where balls touch
    ASSERT_LT(i, a.radii.size());
    ASSERT_LT(j, a.radii.size());
    EXPECT_LE(norm(a.centres[i] - a.centres[j]), a.radii[i] + a.radii[j]);
  }
  // the generator's own measurement-sphere void ratio, recomputed by Monte Carlo sampling
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double rc = 0.5 * r.core_diameter;
  long inside = 0, solid = 0;
  while (inside < 200000) {
    const Vec3 x{rc * u(rng), rc * u(rng), rc * u(rng)};
    if (norm(x) > rc) continue;
    ++inside;
    for (std::size_t i = 0; i < a.radii.size(); ++i)
      if (norm(x - a.centres[i]) < a.radii[i]) {
        ++solid;
        break;
      }
  }
  const double phi = double(solid) / inside;  // overlaps counted once here, twice in the lens sum
  const double e_mc = (1 - phi) / phi;
  EXPECT_NEAR(r.core_void_ratio, e_mc, 0.03) << "lens sum vs Monte Carlo (s.e. ~0.003; overlaps ~1%)";
}

TEST(MacrograinGeneration, ReproducibleFromTheSeedAndFileRoundTrip) {
  GrainGeometry a, b, c;
  generate_macrograin(small_grain(7), a);
  generate_macrograin(small_grain(7), b);
  generate_macrograin(small_grain(8), c);
  EXPECT_EQ(a.centres, b.centres);
  EXPECT_EQ(a.bonds, b.bonds);
  EXPECT_NE(a.centres, c.centres);
  const std::string f = (std::filesystem::temp_directory_path() / "crushlab_grain_roundtrip.txt").string();
  write_grain_file(f, a);
  const GrainGeometry d = read_grain_file(f);
  EXPECT_EQ(d.centres, a.centres);  // 17 significant digits: exact
  EXPECT_EQ(d.radii, a.radii);
  EXPECT_EQ(d.bonds, a.bonds);
  EXPECT_EQ(d.metadata.at("seed"), "7");
  std::filesystem::remove(f);
}

TEST(MeasurementSphere, LensVolumesAgainstClosedForms) {
  const double R = 2.0, r = 0.5;
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(R, r, 3.0), 0.0);                            // apart
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(R, r, 1.0), 4.0 / 3.0 * M_PI * r * r * r);  // inside
  // equal spheres at distance d: V = pi (4R + d)(2R - d)^2 / 12
  const double d = 1.3;
  EXPECT_NEAR(sphere_intersection_volume(1.0, 1.0, d), M_PI * (4 + d) * std::pow(2 - d, 2) / 12, 1e-14);
  // continuity at the two limits
  EXPECT_NEAR(sphere_intersection_volume(R, r, R + r - 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(sphere_intersection_volume(R, r, R - r + 1e-9), 4.0 / 3.0 * M_PI * r * r * r, 1e-8);
  // a ball centred on the surface of a large sphere is nearly cut in half
  EXPECT_NEAR(sphere_intersection_volume(1e3, 1.0, 1e3) / (4.0 / 3.0 * M_PI), 0.5, 1e-3);
}

}  // namespace
}  // namespace crushlab

namespace crushlab {
namespace {

// Radius scaling (Potyondy & Cundall 2004 §3.1): the box of a 3 mm grain (~700 balls) reaches the
// isotropic 1 kPa on all three axes within 5% (only the mean is controlled; the axes differ by
// the packing's own anisotropy, measured 1-4% on 3 and 4 mm boxes), and scaling every radius by
// one factor keeps the max/min ratio and the coefficient of variation of the radii (to round-off).
TEST(MacrograinGeneration, RadiusScalingReachesTheIsotropicStressAndKeepsTheRadiusShape) {
  GenerationSpec g = small_grain(2, 3e-3);
  g.name = "radius_scaling_test";
  g.isotropic_method = GenerationSpec::IsotropicMethod::kRadiusScaling;
  g.material.name = "generation";
  GrainGeometry out;
  const GenerationReport r = generate_macrograin(g, out);
  for (double s : {r.axis_stress.x, r.axis_stress.y, r.axis_stress.z}) {
    std::printf("  axis stress %.1f Pa (target 1000)\n", s);
    EXPECT_NEAR(s, 1000.0, 50.0);
  }
  EXPECT_LT(r.radius_factor, 1.0);  // the box of step 1 is over-full at full size
  EXPECT_NEAR(r.ratio_after, r.ratio_before, 1e-12 * r.ratio_before);
  EXPECT_NEAR(r.cv_after, r.cv_before, 1e-12 * r.cv_before);
  // and the walls method controls every wall (the other test) but leaves the radii alone
  g.isotropic_method = GenerationSpec::IsotropicMethod::kWalls;
  GrainGeometry w;
  const GenerationReport rw = generate_macrograin(g, w);
  EXPECT_EQ(rw.radius_factor, 1.0);
  EXPECT_EQ(rw.ratio_after, rw.ratio_before);
}

// The trim rules on a constructed set: after steps 1-4, "inside" keeps exactly the balls
// entirely inside the sphere and "centre" those whose centres are, from the same box.
TEST(MacrograinGeneration, TrimRulesKeepInsideOrCentreBallsOfTheSameBox) {
  GenerationSpec g = small_grain(4);
  g.name = "trim_test";
  g.material.name = "generation";
  const TrimmedGrains t = generate_macrograin_both_trims(g);
  const double R = 1e-3;
  for (std::size_t i = 0; i < t.grain[0].radii.size(); ++i)
    EXPECT_LE(norm(t.grain[0].centres[i]) + t.grain[0].radii[i], R * (1 + 1e-12));
  for (std::size_t i = 0; i < t.grain[1].radii.size(); ++i) EXPECT_LE(norm(t.grain[1].centres[i]), R * (1 + 1e-12));
  // every inside ball is a centre ball, and the centre set has the balls that stick out too
  EXPECT_GT(t.grain[1].radii.size(), t.grain[0].radii.size());
  long sticking_out = 0;
  for (std::size_t i = 0; i < t.grain[1].radii.size(); ++i)
    sticking_out += norm(t.grain[1].centres[i]) + t.grain[1].radii[i] > R;
  EXPECT_EQ(static_cast<long>(t.grain[1].radii.size() - t.grain[0].radii.size()), sticking_out);
  // both are what generate_macrograin gives with that trim
  GrainGeometry centre;
  g.trim_by_centre = true;
  generate_macrograin(g, centre);
  EXPECT_EQ(centre.centres, t.grain[1].centres);
  EXPECT_EQ(centre.bonds, t.grain[1].bonds);
}

}  // namespace
}  // namespace crushlab
