// Validation tests of the FEM grain stress verifier (ctest prefix "fem.").
//
// Every FEM test compares against an analytical reference with a stated tolerance and checks
// that the error decreases under mesh refinement (not one lucky number):
//   - Brazilian disc, 2D plane stress: centre sigma_x, sigma_y and the stresses along the loaded
//     diameter against the point-load solution and Hondros (1959) for arcs 2 alpha;
//   - sphere under two opposite uniform caps: centre and loading-axis stresses against the
//     series solution (analytic.hpp) for nu = 0.08 and 0.25 and two cap sizes;
//   - sphere under two opposite Hertzian caps against the series of the Hertz pressure;
//   - arbitrary contact sets: a diametral pair along a rotated axis against the rotated series,
//     an unbalanced set rejected with its imbalance, six caps = sum of three diametral pairs
//     and hydrostatic at the centre (2 s_t + s_a from the series);
//   - the gmsh mesh path (meshes/*.geo): disc centre vs Hondros, sphere centre vs the series,
//     clear errors for a missing gmsh or a failing .geo;
//   - a patch test (linear displacement -> exactly uniform stress) and rigid-body motions
//     (no stress);
//   - the series solution itself, independently of the FEM: its traction at r = R reproduces
//     the prescribed cap pressure and has no shear, it satisfies the equilibrium equations in
//     the interior, it carries F across the equatorial plane, its Legendre traction series converges to the cap load, and its point-load limit is the closed form
//     21/(pi (7 + 5 nu)) F/d^2.
// The meshes are the small CI meshes (all FEM tests: 45 s in one process, 105-205 s under
// ctest with one process per test, on a shared 2-core machine); the converged studies are
// made with `crushlab-fem` and the [study] cases in fem_check/studies (docs/fem_check.md).
#include "analytic.hpp"
#include "grain_problem.hpp"
#include "fem_command.hpp"
#include "io/case_error.hpp"
#include "io/json_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace crushlab::fem;
using crushlab::KeyDoc;
using crushlab::KeySchema;
using crushlab::key_docs_block;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double E = 90e9, D = 4e-3, R = 0.5 * D, F = 100.0, T = 1e-3;

// The test grain (diameter D, thickness T in 2D, modulus E) on a Q_degree hyper_ball mesh.
GrainProblemParameters grain_parameters(unsigned dim, double nu, unsigned degree, unsigned global, unsigned local) {
  GrainProblemParameters p;
  p.dim = dim;
  p.diameter = D;
  p.thickness = T;
  p.young_modulus = E;
  p.poisson_ratio = nu;
  p.fe_degree = p.mapping_degree = degree;
  p.global_refinements = global;
  p.local_refinements = local;
  p.profile_points = 101;  // s_k = (k - 50)/50 R (1 - 1e-4): includes 0, +-R/4, +-R/2, ...
  return p;
}

// Two opposite loads F along y (2D) or z (3D): point loads, or uniform caps of half-angle alpha.
void add_diametral_pair(GrainProblemParameters& p, double alpha_deg) {
  ContactLoad l;
  l.force = F;
  l.profile = alpha_deg > 0 ? PressureProfile::uniform : PressureProfile::point;
  l.contact_radius = alpha_deg > 0 ? R * std::sin(alpha_deg * pi / 180) : 0.0;
  l.direction = p.dim == 3 ? std::array<double, 3>{0, 0, 1} : std::array<double, 3>{0, 1, 0};
  p.loads.push_back(l);
  for (auto& x : l.direction) x = -x;
  p.loads.push_back(l);
}

// Two opposite loads along y (2D) or z (3D), solved once per parameter set (tests share them).
const GrainResults& diametral(unsigned dim, double nu, double alpha_deg, unsigned degree, unsigned global,
                              unsigned local) {
  static std::map<std::string, GrainResults> cache;
  std::ostringstream key;
  key << dim << "/" << nu << "/" << alpha_deg << "/" << degree << "/" << global << "/" << local;
  auto it = cache.find(key.str());
  if (it != cache.end()) return it->second;
  GrainProblemParameters p = grain_parameters(dim, nu, degree, global, local);
  add_diametral_pair(p, alpha_deg);
  return cache.emplace(key.str(), solve_grain_problem(p)).first->second;
}

// Profile point nearest to s.
const ProfilePoint& at(const GrainResults& r, double s) {
  const ProfilePoint* best = &r.axis_profile.at(0);
  for (const auto& p : r.axis_profile)
    if (std::abs(p.s - s) < std::abs(best->s - s)) best = &p;
  return *best;
}

std::array<double, 2> disc_reference(double alpha_deg, double s) {
  return alpha_deg > 0 ? analytic::hondros_loaded_diameter(F, R, T, alpha_deg * pi / 180, s)
                       : analytic::brazilian_point_load_loaded_diameter(F, R, T, s);
}

// ---- Brazilian disc (2D plane stress) ------------------------------------------------------
// Q2 elements, global refinements 2, 3, 4 (2.5k, 8k, 27k DOFs) with as many graded cycles
// toward the loads. Measured: the centre error falls by ~4x per level (2%, 0.56%, 0.15%).
class BrazilianDisc : public ::testing::TestWithParam<double> {};

TEST_P(BrazilianDisc, CentreStressConvergesToHondros) {
  const double alpha = GetParam();
  const auto ref = disc_reference(alpha, 0.0);
  double previous = 1e300;
  for (unsigned g = 2; g <= 4; ++g) {
    const GrainResults& r = diametral(2, 0.25, alpha, 2, g, g);
    const double ex = std::abs(r.centre_stress[0] / ref[0] - 1), ey = std::abs(r.centre_stress[1] / ref[1] - 1);
    std::printf("disc alpha %g deg, g %u: %u dofs, centre sigma_x %.6g (ref %.6g, err %.3e), sigma_y %.6g (ref %.6g, err %.3e)\n",
                alpha, g, r.n_dofs, r.centre_stress[0], ref[0], ex, r.centre_stress[1], ref[1], ey);
    EXPECT_LT(ex, 0.6 * previous) << "centre sigma_x error must decrease with refinement (g = " << g << ")";
    EXPECT_LT(ey, 0.05) << "centre sigma_y";
    previous = ex;
    if (g == 4) {
      EXPECT_LT(ex, 5e-3) << "centre sigma_x at the finest CI mesh";
      EXPECT_LT(ey, 5e-3) << "centre sigma_y at the finest CI mesh";
    }
    EXPECT_GT(r.centre_stress[0], 0.0);  // tension across the loaded diameter
    EXPECT_LT(r.relative_imbalance, 1e-10);
  }
}

TEST_P(BrazilianDisc, StressAlongLoadedDiameter) {
  const double alpha = GetParam();
  // sigma_x (across the diameter) and sigma_y (along it) at s = 0, +-R/4, +-R/2 and at
  // +-3R/4, against the reference at the same s, relative to the centre sigma_x (resp. sigma_y).
  // Inner points (|s| <= R/2): 0.5% at the finest CI mesh. Outer points (0.24 R from the load,
  // where the graded mesh is still coarse for the steep field): 5%. Both decrease with refinement.
  const double scale_x = disc_reference(alpha, 0)[0], scale_y = std::abs(disc_reference(alpha, 0)[1]);
  double inner_prev = 1e300, outer_prev = 1e300;
  for (unsigned g = 3; g <= 4; ++g) {
    const GrainResults& r = diametral(2, 0.25, alpha, 2, g, g);
    double inner = 0, outer = 0;
    for (double f : {-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75}) {
      const ProfilePoint& p = at(r, f * R);
      const auto ref = disc_reference(alpha, p.s);
      const double ex = std::abs(p.sigma_transverse - ref[0]) / scale_x, ey = std::abs(p.sigma_axial - ref[1]) / scale_y;
      if (g == 4)
        std::printf("disc alpha %g deg, s/R %+.3f: sigma_x %.6g (ref %.6g, err %.2e), sigma_y %.6g (ref %.6g, err %.2e)\n",
                    alpha, p.s / R, p.sigma_transverse, ref[0], ex, p.sigma_axial, ref[1], ey);
      double& worst = std::abs(f) <= 0.5 ? inner : outer;
      worst = std::max({worst, ex, ey});
    }
    std::printf("disc alpha %g deg, g %u: largest diameter error |s| <= R/2: %.3e, |s| = 0.76 R: %.3e\n", alpha, g, inner, outer);
    EXPECT_LT(inner, inner_prev);
    EXPECT_LT(outer, outer_prev);
    inner_prev = inner;
    outer_prev = outer;
    if (g == 4) {
      EXPECT_LT(inner, 5e-3);
      EXPECT_LT(outer, 5e-2);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(PointLoadAndArcs, BrazilianDisc, ::testing::Values(0.0, 5.0, 15.0),
                         [](const auto& info) {
                           return info.param == 0.0 ? std::string("point") : "arc_" + std::to_string(int(info.param)) + "deg";
                         });

// ---- Sphere between two opposite caps -----------------------------------------------------
// Q3 elements on hyper_ball_balanced, global refinements 0 and 1 (3k and 22k DOFs). Measured
// (nu = 0.08, 10 deg): centre error 4.3% and 0.34%.
struct SphereCase { double nu, alpha_deg; };
void PrintTo(const SphereCase& c, std::ostream* os) { *os << "nu " << c.nu << ", cap " << c.alpha_deg << " deg"; }

class SphereCaps : public ::testing::TestWithParam<SphereCase> {};

TEST_P(SphereCaps, CentreStressConvergesToSeries) {
  const auto [nu, alpha] = GetParam();
  const auto series = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha * pi / 180, 2);
  const auto ref = series.axis_stress(0.0);  // {transverse, axial}
  double previous = 1e300;
  for (unsigned g = 0; g <= 1; ++g) {
    const GrainResults& r = diametral(3, nu, alpha, 3, g, 0);
    const double et = std::abs(r.centre_transverse / ref[0] - 1), ea = std::abs(r.centre_axial / ref[1] - 1);
    std::printf("sphere nu %g, cap %g deg, g %u: %u dofs, centre sigma_t %.6g = %.4f F/d^2 (series %.4f, err %.3e), "
                "sigma_z %.6g (series %.6g, err %.3e), %.1f s\n",
                nu, alpha, g, r.n_dofs, r.centre_transverse, r.centre_transverse * D * D / F, ref[0] * D * D / F, et,
                r.centre_axial, ref[1], ea, r.total_seconds);
    EXPECT_LT(et, 0.5 * previous) << "centre error must decrease with refinement (g = " << g << ")";
    previous = et;
    if (g == 1) {
      EXPECT_LT(et, 1e-2) << "centre transverse stress at the finest CI mesh";
      EXPECT_LT(ea, 1e-2) << "centre axial stress at the finest CI mesh";
      // The x and y components are equal by symmetry (the mesh has the cube's symmetry).
      EXPECT_NEAR(r.centre_stress[0], r.centre_stress[1], 1e-6 * std::abs(ref[0]));
    }
    EXPECT_LT(r.relative_imbalance, 1e-10);
  }
}

TEST_P(SphereCaps, AxisProfile) {
  // Transverse (tensile) and axial stress on the loading axis at s = +-0.26 R and +-0.5 R
  // against the series at the same s, relative to the centre values. The CI meshes resolve the
  // centre much better than the axis towards the caps: measured at Q3, global 1 (22k DOFs) up
  // to 3.0% at 0.26 R and 6% at 0.5 R; at global 2 (171k DOFs, nu 0.25, 10 deg: 0.12% and
  // 0.78%, too slow for CI). Tested: the error decreases from global 0 to 1 and stays below
  // 4% (0.26 R) and 8% (0.5 R) at global 1 (measured at global 0: 5% to 117% at 0.5 R).
  const auto [nu, alpha] = GetParam();
  const auto series = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha * pi / 180, 200);
  const double scale = std::abs(series.axis_stress(0.0)[0]), scale_axial = std::abs(series.axis_stress(0.0)[1]);
  double prev[2] = {1e300, 1e300}, overall_prev = 1e300;
  for (unsigned g = 0; g <= 1; ++g) {
    const GrainResults& r = diametral(3, nu, alpha, 3, g, 0);
    double worst[2] = {0, 0};  // 0.26 R, 0.5 R
    for (double f : {-0.5, -0.25, 0.25, 0.5}) {
      const ProfilePoint& p = at(r, f * R);
      const auto ref = series.axis_stress(p.s);
      const double et = std::abs(p.sigma_transverse - ref[0]) / scale, ea = std::abs(p.sigma_axial - ref[1]) / scale_axial;
      std::printf("sphere nu %g, cap %g deg, g %u, s/R %+.3f: sigma_t %.6g (series %.6g, err %.2e), sigma_z %.6g (series %.6g, err %.2e)\n",
                  nu, alpha, g, p.s / R, p.sigma_transverse, ref[0], et, p.sigma_axial, ref[1], ea);
      double& w = worst[std::abs(f) < 0.4 ? 0 : 1];
      w = std::max({w, et, ea});
    }
    // Convergence in the largest error over the four points (the 32-cell mesh of global 0 is
    // pre-asymptotic: single points can be right by chance, e.g. 2.5% at 0.26 R for nu 0.25).
    const double all = std::max(worst[0], worst[1]);
    EXPECT_LT(all, 0.5 * overall_prev) << "largest axis-profile error must decrease, g " << g;
    overall_prev = all;
    prev[0] = worst[0];
    prev[1] = worst[1];
  }
  EXPECT_LT(prev[0], 0.04);
  EXPECT_LT(prev[1], 0.08);
}

INSTANTIATE_TEST_SUITE_P(TwoPoissonRatiosTwoCaps, SphereCaps,
                         ::testing::Values(SphereCase{0.08, 10}, SphereCase{0.08, 15}, SphereCase{0.25, 10},
                                           SphereCase{0.25, 15}),
                         [](const auto& info) {
                           return "nu_" + std::to_string(int(std::round(100 * info.param.nu))) + "_cap_" +
                                  std::to_string(int(info.param.alpha_deg)) + "deg";
                         });

// ---- gmsh mesh path (meshes/disc.geo, meshes/sphere.geo) ------------------------------------
// Two opposite loads on a gmsh mesh graded toward them: requested size h_far away from the
// loads, h_far/4 at the loads, grading over 1 mm (the subdivided cells are about half of it).
GrainResults gmsh_diametral(unsigned dim, double nu, double alpha_deg, unsigned degree, double h_far, double h_load,
                            unsigned global = 0) {
  GrainProblemParameters p = grain_parameters(dim, nu, degree, global, 0);
  p.mesh_generator = MeshGenerator::gmsh;
  p.gmsh_size_far = h_far;
  p.gmsh_size_load = h_load;
  p.gmsh_grading_distance = 1e-3;
  if (dim == 2) p.solver_type = SolverType::direct;  // 2D sparse Cholesky is fast up to 1e5 DOFs
  add_diametral_pair(p, alpha_deg);
  return solve_grain_problem(p);
}

class GmshDisc : public ::testing::TestWithParam<double> {};

TEST_P(GmshDisc, CentreStressConvergesToHondros) {
  // Q2 on all-quadrilateral gmsh meshes, h_far = 0.5, 0.25, 0.125 mm. Measured (nu = 0.25):
  // point load 1.55%, 0.43%, 0.12%; 15 deg arcs 1.50%, 0.38%, 0.13% (factor ~3.5 per halving).
  const double alpha = GetParam();
  const auto ref = disc_reference(alpha, 0.0);
  double previous = 1e300;
  for (double h : {0.5e-3, 0.25e-3, 0.125e-3}) {
    const GrainResults r = gmsh_diametral(2, 0.25, alpha, 2, h, h / 4);
    const double ex = std::abs(r.centre_stress[0] / ref[0] - 1), ey = std::abs(r.centre_stress[1] / ref[1] - 1);
    std::printf("gmsh disc alpha %g deg, h_far %g mm: %u cells, %u dofs, centre sigma_x err %.3e, sigma_y err %.3e\n", alpha,
                h * 1e3, r.n_cells, r.n_dofs, ex, ey);
    EXPECT_LT(ex, 0.6 * previous) << "centre sigma_x error must decrease with refinement (h_far " << h << ")";
    previous = ex;
    EXPECT_LT(r.relative_imbalance, 1e-10);
  }
  EXPECT_LT(previous, 5e-3) << "centre sigma_x at the finest CI gmsh mesh";
}

INSTANTIATE_TEST_SUITE_P(PointLoadAndArc, GmshDisc, ::testing::Values(0.0, 15.0), [](const auto& info) {
  return info.param == 0.0 ? std::string("point") : "arc_" + std::to_string(int(info.param)) + "deg";
});

TEST(GmshSphere, CentreStressConvergesToSeries) {
  // Two opposite 10 deg caps (nu = 0.08) on the coarsest gmsh ball (h_far = h_load = d: 184
  // hexahedra from the subdivided tetrahedra), Q2, refined globally by deal.II (0, 1: the
  // boundary follows the SphericalManifold). Measured: 5.4k DOFs +9.8%, 39k DOFs +4.6%
  // (hyper_ball, Q3: 22k DOFs +0.34%). The graded gmsh meshes need many more DOFs for < 1%
  // (Q3, h_far 1.4 mm, h_load 0.42 mm: 221k DOFs, +0.41%; docs/fem_check.md), too slow for CI.
  const double nu = 0.08, alpha = 10;
  const auto ref = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha * pi / 180, 2).axis_stress(0.0);
  double previous = 1e300;
  for (unsigned g = 0; g <= 1; ++g) {
    const GrainResults r = gmsh_diametral(3, nu, alpha, 2, D, D, g);
    const double et = std::abs(r.centre_transverse / ref[0] - 1), ea = std::abs(r.centre_axial / ref[1] - 1);
    std::printf("gmsh sphere g %u: %u cells, %u dofs, centre sigma_t %.4f F/d^2 (series %.4f, err %.3e), sigma_z err %.3e\n", g,
                r.n_cells, r.n_dofs, r.centre_transverse * D * D / F, ref[0] * D * D / F, et, ea);
    EXPECT_LT(et, 0.6 * previous) << "centre error must decrease with refinement (g = " << g << ")";
    previous = et;
    EXPECT_LT(r.relative_imbalance, 1e-10);
  }
  EXPECT_LT(previous, 6e-2) << "centre transverse stress at the finest CI gmsh mesh";
}

TEST(GmshMesh, MissingExecutableAndBadGeometryAreClearErrors) {
  GrainProblemParameters p;
  p.dim = 2;
  p.diameter = D;
  p.thickness = T;
  p.mesh_generator = MeshGenerator::gmsh;
  p.gmsh_size_far = 1e-3;
  p.gmsh_size_load = 0.5e-3;
  p.loads = {ContactLoad{{0, 1, 0}, F, 0.0, PressureProfile::point}, ContactLoad{{0, -1, 0}, F, 0.0, PressureProfile::point}};
  p.gmsh_executable = "/nonexistent/gmsh";
  try {
    solve_grain_problem(p);
    ADD_FAILURE() << "a missing gmsh must be an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
  p.gmsh_executable = "gmsh";
  p.gmsh_geo_file = (std::filesystem::temp_directory_path() / ("crushlab-bad-" + std::to_string(::getpid()) + ".geo")).string();
  std::FILE* f = std::fopen(p.gmsh_geo_file.c_str(), "w");
  std::fputs("Point(1) = {0, 0, 0};\nThis is not gmsh syntax;\n", f);
  std::fclose(f);
  try {
    solve_grain_problem(p);
    ADD_FAILURE() << "a failing gmsh run must be an error";
  } catch (const std::runtime_error& e) {
    std::printf("bad geo: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("gmsh failed"), std::string::npos) << e.what();
  }
  std::remove(p.gmsh_geo_file.c_str());
}

// ---- Hertzian caps and arbitrary contact sets (hyper_ball, Q3) -------------------------------
GrainProblemParameters sphere_parameters(double nu, unsigned global) { return grain_parameters(3, nu, 3, global, 0); }

// A normal load (force_direction zero: along -direction).
ContactLoad cap(std::array<double, 3> direction, double force, double a, PressureProfile profile = PressureProfile::uniform) {
  return {direction, force, a, profile, {0, 0, 0}};
}

TEST(SphereHertz, CentreStressConvergesToSeries) {
  // Two opposite Hertzian caps p0 sqrt(1 - rho^2/a^2), a = R sin 10 deg, against the series
  // (SphereSeriesSolution::hertz_caps: Legendre coefficients of the Hertz pressure by
  // Gauss-Legendre quadrature, independent of the FEM load assembly). Global 0 -> 1; measured
  // 5.2% -> 0.45% (sigma_t), 10% -> 0.40% (sigma_z) at nu = 0.08 (nu = 0.25: 11.9% -> 0.03%,
  // 16% -> 0.58%; not in CI for time).
  const double a = R * std::sin(10 * pi / 180);
  for (double nu : {0.08}) {
    const auto ref = analytic::SphereSeriesSolution::hertz_caps(R, E, nu, F, a, 2).axis_stress(0.0);
    double previous = 1e300;
    for (unsigned g = 0; g <= 1; ++g) {
      GrainProblemParameters p = sphere_parameters(nu, g);
      p.loads = {cap({0, 0, 1}, F, a, PressureProfile::hertz), cap({0, 0, -1}, F, a, PressureProfile::hertz)};
      const GrainResults r = solve_grain_problem(p);
      const double et = std::abs(r.centre_transverse / ref[0] - 1), ea = std::abs(r.centre_axial / ref[1] - 1);
      std::printf("hertz nu %g, g %u: %u dofs, centre sigma_t %.4f F/d^2 (series %.4f, err %.3e), sigma_z err %.3e\n", nu, g,
                  r.n_dofs, r.centre_transverse * D * D / F, ref[0] * D * D / F, et, ea);
      EXPECT_LT(et, 0.5 * previous);
      previous = et;
      if (g == 1) {
        EXPECT_LT(et, 1e-2);
        EXPECT_LT(ea, 1e-2);
      }
    }
  }
}

TEST(SphereContacts, RotatedDiametralPairMatchesRotatedSeries) {
  // A diametral pair of 10 deg caps given as a contact list along n = (1, 2, 2)/3 (not a mesh
  // symmetry axis, so the mesh is not aligned with the load): the centre stress tensor must be
  // the axisymmetric series solution rotated onto n, sigma = s_t (I - n n) + s_a n n, and the
  // reported transverse/axial values must be the series' (invariance of the load assembly and
  // metrics under rotation). Q3, global 1, no local refinement.
  const double nu = 0.08, a = R * std::sin(10 * pi / 180);
  const auto ref = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, std::asin(a / R), 2).axis_stress(0.0);
  const std::array<double, 3> n = {1.0 / 3, 2.0 / 3, 2.0 / 3};
  GrainProblemParameters p = sphere_parameters(nu, 1);
  p.loads = {cap(n, F, a), cap({-n[0], -n[1], -n[2]}, F, a)};
  const GrainResults r = solve_grain_problem(p);
  const int vi[6] = {0, 1, 2, 1, 0, 0}, vj[6] = {0, 1, 2, 2, 2, 1};
  double worst = 0;
  for (int c = 0; c < 6; ++c) {
    const double expected = ref[0] * ((vi[c] == vj[c]) - n[vi[c]] * n[vj[c]]) + ref[1] * n[vi[c]] * n[vj[c]];
    worst = std::max(worst, std::abs(r.centre_stress[c] - expected) / std::abs(ref[1]));
  }
  std::printf("rotated pair: %u dofs, centre sigma_t %.4f (series %.4f), sigma_a %.4f (series %.4f) F/d^2, largest tensor "
              "error / |s_a| %.2e, imbalance %.1e\n",
              r.n_dofs, r.centre_transverse * D * D / F, ref[0] * D * D / F, r.centre_axial * D * D / F, ref[1] * D * D / F, worst,
              r.relative_imbalance);
  EXPECT_LT(std::abs(r.centre_transverse / ref[0] - 1), 1e-2);
  EXPECT_LT(std::abs(r.centre_axial / ref[1] - 1), 1e-2);
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(r.relative_imbalance, 1e-3);
}

TEST(SphereContacts, UnbalancedSetIsRejectedWithItsImbalance) {
  // Three equal caps 120 deg apart in the x-y plane are balanced; moving one of them up by 20
  // deg leaves a net force: the solver must refuse the case and report the imbalance.
  GrainProblemParameters p = sphere_parameters(0.08, 0);
  p.fe_degree = p.mapping_degree = 2;
  const double a = R * std::sin(10 * pi / 180), c = std::cos(20 * pi / 180), s = std::sin(20 * pi / 180);
  p.loads = {cap({1, 0, 0}, F, a), cap({-0.5, std::sqrt(0.75), 0}, F, a), cap({-0.5 * c, -std::sqrt(0.75) * c, s}, F, a)};
  try {
    solve_grain_problem(p);
    ADD_FAILURE() << "an unbalanced contact set must be rejected";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::printf("unbalanced: %s\n", msg.c_str());
    EXPECT_NE(msg.find("not in equilibrium"), std::string::npos) << msg;
    // The caps push along -n_i with resultant F each and no moment about the centre (radial
    // pressure), so the relative imbalance of the set is |sum_i n_i| (computed here by hand).
    const double sx = 1 - 0.5 - 0.5 * c, sy = std::sqrt(0.75) * (1 - c), sz = s;
    const double expected = std::sqrt(sx * sx + sy * sy + sz * sz);
    const double reported = std::stod(msg.substr(msg.find("= ") + 2));
    EXPECT_NEAR(reported, expected, 1e-5 * expected);  // the message prints 6 digits
  }
  // The balanced set solves with the default limit. Its discrete resultant is not zero: each
  // cap's resultant is exact along its axis, but the discrete surface and quadrature leave a
  // small transverse part on caps not aligned with the mesh (2.3e-3 x F on this 32-cell Q2
  // mesh; it falls with refinement). It is reported, not checked.
  p.loads[2] = cap({-0.5, -std::sqrt(0.75), 0}, F, a);
  GrainResults r;
  EXPECT_NO_THROW(r = solve_grain_problem(p));
  std::printf("balanced three caps, g 0: nominal imbalance %.2e, discrete %.2e\n", r.nominal_relative_imbalance,
              r.relative_imbalance);
  EXPECT_LT(r.nominal_relative_imbalance, 1e-12);
  EXPECT_LT(r.relative_imbalance, 5e-3);
}

TEST(SphereContacts, SixCapsAreHydrostaticAndSuperposeThreeDiametralPairs) {
  // Six equal 10 deg caps on +-x, +-y, +-z. (1) By linearity the solution equals the sum of the
  // three diametral solutions on the same mesh (no local refinement, so the mesh is the same):
  // checked on the centre stress tensor to 1e-7 of sigma_xx.
  // (2) By superposition of the series, the centre stress is hydrostatic, sigma_xx = sigma_yy =
  // sigma_zz = 2 s_t + s_a (s_t, s_a: the diametral centre values): within 1% at global 1.
  const double nu = 0.25, a = R * std::sin(10 * pi / 180);
  const std::array<std::array<double, 3>, 3> axes = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  auto six = [&](unsigned g) {
    GrainProblemParameters p = sphere_parameters(nu, g);
    for (const auto& e : axes) {
      p.loads.push_back(cap(e, F, a));
      p.loads.push_back(cap({-e[0], -e[1], -e[2]}, F, a));
    }
    return solve_grain_problem(p);
  };
  {
    const GrainResults all = six(0);
    std::array<double, 6> sum{};
    for (const auto& e : axes) {
      GrainProblemParameters p = sphere_parameters(nu, 0);
      p.loads = {cap(e, F, a), cap({-e[0], -e[1], -e[2]}, F, a)};
      const GrainResults r = solve_grain_problem(p);
      for (int c = 0; c < 6; ++c) sum[c] += r.centre_stress[c];
    }
    double worst = 0;
    for (int c = 0; c < 6; ++c) worst = std::max(worst, std::abs(all.centre_stress[c] - sum[c]));
    std::printf("six caps g 0: centre %.6g %.6g %.6g, sum of pairs %.6g %.6g %.6g, largest difference %.2e Pa\n",
                all.centre_stress[0], all.centre_stress[1], all.centre_stress[2], sum[0], sum[1], sum[2], worst);
    EXPECT_LT(worst, 1e-7 * std::abs(sum[0]));
  }
  const auto ref = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, std::asin(a / R), 2).axis_stress(0.0);
  const double expected = 2 * ref[0] + ref[1];
  const GrainResults r = six(1);
  std::printf("six caps g 1: %u dofs, centre %.5f %.5f %.5f F/d^2 (series 2 s_t + s_a = %.5f), shear %.1e %.1e %.1e\n", r.n_dofs,
              r.centre_stress[0] * D * D / F, r.centre_stress[1] * D * D / F, r.centre_stress[2] * D * D / F, expected * D * D / F,
              r.centre_stress[3] * D * D / F, r.centre_stress[4] * D * D / F, r.centre_stress[5] * D * D / F);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.centre_stress[c], expected, 1e-2 * std::abs(expected)) << "component " << c;
  for (int c = 3; c < 6; ++c) EXPECT_NEAR(r.centre_stress[c], 0.0, 1e-3 * std::abs(expected)) << "component " << c;
  EXPECT_LT(r.relative_imbalance, 1e-10);
}

// ---- Patch test and rigid-body motion ------------------------------------------------------
GrainResults prescribed(unsigned dim, const std::array<double, 9>& A, const std::array<double, 3>& b,
                        const std::array<double, 6>& expected) {
  GrainProblemParameters p = grain_parameters(dim, 0.25, 2, dim == 3 ? 0 : 1, 0);
  p.boundary_mode = BoundaryMode::prescribed_linear;
  p.linear_A = A;
  p.linear_b = b;
  p.check_uniform_stress = true;
  p.expected_stress = expected;
  return solve_grain_problem(p);
}

// sigma = lambda tr(eps) I + 2 mu eps (plane stress: lambda -> 2 lambda mu/(lambda + 2 mu)).
std::array<double, 6> hooke(unsigned dim, const std::array<double, 9>& A, double nu) {
  const double mu = E / (2 * (1 + nu));
  double lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  if (dim == 2) lambda = 2 * lambda * mu / (lambda + 2 * mu);
  auto eps = [&](int i, int j) { return i < int(dim) && j < int(dim) ? 0.5 * (A[3 * i + j] + A[3 * j + i]) : 0.0; };
  const double tr = eps(0, 0) + eps(1, 1) + eps(2, 2);
  const int vi[6] = {0, 1, 2, 1, 0, 0}, vj[6] = {0, 1, 2, 2, 2, 1};
  std::array<double, 6> s{};
  for (int c = 0; c < 6; ++c) s[c] = 2 * mu * eps(vi[c], vj[c]) + (vi[c] == vj[c] && vi[c] < int(dim) ? lambda * tr : 0.0);
  return s;
}

TEST(Patch, LinearDisplacementGivesExactUniformStress) {
  const std::array<double, 9> A = {1e-4, 2e-5, -3e-5, 4e-5, -2e-4, 1e-5, 5e-6, -6e-5, 3e-4};
  const std::array<double, 3> b = {1e-6, -2e-6, 3e-6};
  for (unsigned dim : {2u, 3u}) {
    const auto expected = hooke(dim, A, 0.25);
    double smax = 0;
    for (double s : expected) smax = std::max(smax, std::abs(s));
    const GrainResults r = prescribed(dim, A, b, expected);
    std::printf("patch dim %u: %u dofs, max |sigma - sigma_exact| / max|sigma|: quadrature %.2e, recovered %.2e\n", dim,
                r.n_dofs, r.max_uniform_stress_deviation / smax, r.max_uniform_stress_deviation_recovered / smax);
    EXPECT_LT(r.max_uniform_stress_deviation, 1e-8 * smax);
    EXPECT_LT(r.max_uniform_stress_deviation_recovered, 1e-8 * smax);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(r.centre_stress[c], expected[c], 1e-8 * smax) << "component " << c;
  }
}

TEST(Patch, RigidBodyMotionGivesNoStress) {
  // u = b + omega x x (an infinitesimal rotation is linear and skew), E |omega| = 9 MPa scale.
  const double w1 = 1e-4, w2 = -2e-4, w3 = 3e-4;
  const std::array<double, 9> A = {0, -w3, w2, w3, 0, -w1, -w2, w1, 0};
  const std::array<double, 3> b = {1e-5, -2e-5, 3e-5};
  for (unsigned dim : {2u, 3u}) {
    const GrainResults r = prescribed(dim, A, b, {});
    const double scale = E * w3;
    std::printf("rigid dim %u: max |sigma| / (E |omega|): quadrature %.2e, recovered %.2e\n", dim,
                r.max_uniform_stress_deviation / scale, r.max_uniform_stress_deviation_recovered / scale);
    EXPECT_LT(r.max_uniform_stress_deviation, 1e-9 * scale);
    EXPECT_LT(r.max_uniform_stress_deviation_recovered, 1e-9 * scale);
  }
}

// ---- The series solution itself (no FEM) ---------------------------------------------------
TEST(SphereSeries, SatisfiesTractionBoundaryConditions) {
  for (double nu : {0.08, 0.25}) {
    const double alpha = 10 * pi / 180;
    const auto s = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha, 60);
    const double q = F / (pi * R * R * std::sin(alpha) * std::sin(alpha));
    for (double theta : {0.1, 0.5, 1.0, 1.4, 2.0, 2.9}) {
      // The displacement fields' traction at r = R equals the Legendre series of the load, and
      // the shear traction vanishes (these come from the fields, not from the coefficients A_n).
      const analytic::SphericalStress st = s.stress(R, theta);
      EXPECT_NEAR(st.rr, s.surface_traction(theta), 1e-9 * q) << "theta " << theta;
      EXPECT_NEAR(st.rt, 0.0, 1e-9 * q) << "theta " << theta;
    }
    // Far from the cap edge the truncated series approaches the cap pressure (-q inside, 0 outside).
    const auto fine = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha, 400);
    EXPECT_NEAR(fine.surface_traction(0.02), -q, 0.02 * q);
    EXPECT_NEAR(fine.surface_traction(pi / 2), 0.0, 0.01 * q);
    EXPECT_NEAR(fine.surface_traction(pi - 0.02), -q, 0.02 * q);
  }
}

TEST(SphereSeries, CarriesTheCapForceAcrossTheEquator) {
  // Free body of the upper half: the axial force through the equatorial plane,
  // int_0^R sigma_zz(r, pi/2) 2 pi r dr with sigma_zz = sigma_theta_theta there, equals -F.
  // This uses the interior field (displacement solutions), not the load coefficients.
  for (double nu : {0.08, 0.25})
    for (double alpha_deg : {5.0, 15.0}) {
      const auto s = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, alpha_deg * pi / 180, 200);
      const int n = 4000;  // Simpson
      double sum = 0;
      for (int k = 0; k <= n; ++k) {
        const double r = R * k / n, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
        sum += w * s.stress(r, pi / 2).tt * 2 * pi * r;
      }
      sum *= R / n / 3;
      EXPECT_NEAR(sum, -F, 1e-4 * F) << "nu " << nu << " cap " << alpha_deg;
    }
}

TEST(SphereSeries, SurfaceTractionConvergesToTheCapPressure) {
  // The axial resultant of the truncated Legendre series over the upper hemisphere tends to
  // -F as the degree grows (Gibbs oscillations at the cap edge aside).
  const double alpha = 15 * pi / 180;
  double previous = 1e300;
  for (int nmax : {40, 160, 640}) {
    const auto s = analytic::SphereSeriesSolution::uniform_caps(R, E, 0.08, F, alpha, nmax);
    const int n = 40000;
    double sum = 0;
    for (int k = 0; k < n; ++k) {
      const double theta = (k + 0.5) * (pi / 2) / n;
      sum += s.surface_traction(theta) * std::cos(theta) * 2 * pi * R * R * std::sin(theta) * (pi / 2) / n;
    }
    const double err = std::abs(sum + F) / F;
    std::printf("series traction resultant, nmax %d: %.8f N (error %.2e)\n", nmax, -sum, err);
    EXPECT_LT(err, previous);
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

TEST(SphereSeries, SatisfiesEquilibriumInside) {
  // Axisymmetric equilibrium in spherical coordinates, by central differences:
  //   d(rr)/dr + (1/r) d(rt)/dt + (2 rr - tt - pp + rt cot t)/r = 0
  //   d(rt)/dr + (1/r) d(tt)/dt + ((tt - pp) cot t + 3 rt)/r = 0
  const auto s = analytic::SphereSeriesSolution::uniform_caps(R, E, 0.25, F, 10 * pi / 180, 30);
  const double q = F / (pi * R * R);
  for (double r : {0.3 * R, 0.6 * R, 0.9 * R})
    for (double t : {0.3, 0.8, 1.3, 2.2}) {
      const double hr = 1e-5 * R, ht = 1e-5;
      const auto c = s.stress(r, t);
      const auto rp = s.stress(r + hr, t), rm = s.stress(r - hr, t), tp = s.stress(r, t + ht), tm = s.stress(r, t - ht);
      const double cot = 1 / std::tan(t);
      const double eq1 = (rp.rr - rm.rr) / (2 * hr) + (tp.rt - tm.rt) / (2 * ht * r) + (2 * c.rr - c.tt - c.pp + c.rt * cot) / r;
      const double eq2 = (rp.rt - rm.rt) / (2 * hr) + (tp.tt - tm.tt) / (2 * ht * r) + ((c.tt - c.pp) * cot + 3 * c.rt) / r;
      EXPECT_NEAR(eq1 * R, 0.0, 1e-5 * q) << "r/R " << r / R << " theta " << t;
      EXPECT_NEAR(eq2 * R, 0.0, 1e-5 * q) << "r/R " << r / R << " theta " << t;
    }
}

TEST(SphereSeries, PointLoadLimitIsTheClosedForm) {
  for (double nu : {0.0, 0.08, 0.1, 0.25, 0.4}) {
    const double closed = analytic::sphere_point_load_centre_coefficient(nu);
    EXPECT_NEAR(closed, 21.0 / (pi * (7 + 5 * nu)), 1e-15);
    const auto s = analytic::SphereSeriesSolution::uniform_caps(R, E, nu, F, 0.01 * pi / 180, 2);
    EXPECT_NEAR(s.axis_stress(0.0)[0] * D * D / F, closed, 1e-6 * closed) << "nu " << nu;
  }
  // Hiramatsu & Oka: about 0.9 F/d^2 at nu ~ 0.1.
  EXPECT_NEAR(analytic::sphere_point_load_centre_coefficient(0.1), 0.891, 0.001);
  // Larger caps lower the centre tension (the load spreads over the surface).
  const double c10 = analytic::SphereSeriesSolution::uniform_caps(R, E, 0.08, F, 10 * pi / 180, 2).axis_stress(0)[0];
  const double c20 = analytic::SphereSeriesSolution::uniform_caps(R, E, 0.08, F, 20 * pi / 180, 2).axis_stress(0)[0];
  EXPECT_LT(c20, c10);
  EXPECT_LT(c10 * D * D / F, analytic::sphere_point_load_centre_coefficient(0.08));
}

TEST(Hondros, PointLoadLimitAndCentreClosedForm) {
  for (double s : {0.0, 0.3 * R, -0.6 * R}) {
    const auto h = analytic::hondros_loaded_diameter(F, R, T, 1e-5, s);
    const auto p = analytic::brazilian_point_load_loaded_diameter(F, R, T, s);
    EXPECT_NEAR(h[0], p[0], 1e-6 * std::abs(p[0]));
    EXPECT_NEAR(h[1], p[1], 1e-6 * std::abs(p[1]));
  }
  EXPECT_NEAR(analytic::brazilian_point_load_loaded_diameter(F, R, T, 0)[0], 2 * F / (pi * D * T), 1e-9);
  EXPECT_NEAR(analytic::brazilian_point_load_loaded_diameter(F, R, T, 0)[1], -6 * F / (pi * D * T), 1e-9);
  // Centre under an arc: sigma_x = (2p/pi)(sin 2a - a), p = P/(2 R t sin a).
  const double a = 12 * pi / 180, p = F / (2 * R * T * std::sin(a));
  EXPECT_NEAR(analytic::hondros_loaded_diameter(F, R, T, a, 0)[0], 2 * p / pi * (std::sin(2 * a) - a), 1e-9 * p);
}

}  // namespace

// The FEM case reader reads exactly the keys of its table, and docs/fem_check.md shows that table.
TEST(FemCase, DocsListExactlyTheKeysTheReaderReads) {
  const std::string src = CRUSHLAB_SOURCE_DIR;
  for (const char* f : {"tests/cases_full/fem_full.toml", "tests/cases_full/fem_full_contacts.toml", "tests/cases_full/fem_full_radius.toml",
                        "cases/fem_sphere_diametral.toml", "cases/fem_sphere_gmsh.toml", "cases/fem_disc_gmsh.toml"})
    EXPECT_NO_THROW(check_fem_case(src + "/" + f)) << f;
  const KeySchema& schema = fem_case_keys();
  const std::set<std::string> read = schema.read_keys();
  for (const KeyDoc& k : schema.keys()) EXPECT_TRUE(read.count(k.key)) << "documented key " << k.key << " is never read";
  std::ifstream in(src + "/docs/fem_check.md");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const std::string& sec : schema.sections())
    EXPECT_NE(text.find(key_docs_block(schema, sec)), std::string::npos)
        << "docs/fem_check.md: table of section '" << sec << "' missing or stale (python3 scripts/update_key_docs.py)";
}

TEST(FemCase, BadValuesAreRejectedWithFileKeyAndRange) {
  const std::string dir = testing::TempDir();
  auto expect_error = [&](const std::string& text, const std::string& expected) {
    const std::string f = dir + "/fem_bad_case.toml";
    std::ofstream(f) << text;
    try {
      check_fem_case(f);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const crushlab::CaseError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  expect_error("[load]\nforce = 1\nprofile = \"point\"\naxis = [inf, 0, 0]\n", "load.axis");
  expect_error("[load]\nforce = 1\nprofile = \"point\"\naxis = [0, 0, 0]\n", "must not be zero");
  expect_error("[load]\nforce = -1\nprofile = \"point\"\n", "load.force: value -1 is out of range (allowed: (0, inf))");
  expect_error("[grain]\nfoo = 1\n[load]\nforce = 1\nprofile = \"point\"\n", "grain.foo: unknown key");
  expect_error("[load]\nforce = 1\n", "cap_half_angle_deg missing");
  expect_error("[output]\ndirectory = \"\"\n[load]\nforce = 1\nprofile = \"point\"\n", "output.directory: must not be empty");
}

// A point-load case that says nothing about the mesh gets the default mesh, and that mesh meets
// 1% at the centre: 3D against 21/(pi (7 + 5 nu)) at nu = 0.25 (the harder Poisson ratio: +0.79%
// measured, against -2.0% without the two local cycles), 2D against Hondros' point load 2P/(pi D t).
TEST(FemCase, DefaultMeshMeetsOnePercentForPointLoads) {
  const std::string dir = testing::TempDir() + "/fem_default_point";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int dim : {3, 2}) {
    const std::string f = dir + "/point_" + std::to_string(dim) + "d.toml", out = dir + "/out_" + std::to_string(dim) + "d";
    std::ofstream(f) << "[grain]\ndimension = " << dim << "\ndiameter = 4e-3\npoisson_ratio = 0.25\n"
                     << "[load]\ntype = \"diametral\"\nforce = 100\nprofile = \"point\"\n[output]\nvtu = false\n";
    ASSERT_EQ(run_fem_command({f, "--output", out}), 0) << f;
    const crushlab::JsonValue run = crushlab::read_json_file(out + "/summary.json")["runs"].at(0);
    EXPECT_EQ(run["local_refinements"].num(), 2.0) << dim << "D";
    const double err = run["centre"]["relative_error"].num();
    EXPECT_LT(std::abs(err), 0.01) << dim << "D centre error " << err;
  }
}

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
