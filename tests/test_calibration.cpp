// The virtual material tests and their stress averaging (issue 15 step 1):
//  - Love–Weber: a simple cubic block whose every particle carries the tractions of one uniform
//    stress tensor on its six faces has that stress in every particle and over the block (to
//    round-off); for any set of internal pair forces plus the external forces that put every
//    particle in equilibrium, the block stress equals (1/V) sum_ext x (x) f (the internal forces
//    cancel; round-off);
//  - the uniaxial virtual test of a bonded simple cubic lattice of equal spheres (gap 1e-3: only
//    the bonds carry load) gives E = k_n pi (alpha R)^2 / s by hand within 1 % and nu = 0 (the
//    lateral bonds take no load under a uniaxial stress), and the Love–Weber stress of the whole
//    block equals the platen stress within 3 % at the end (they differ by the dynamic
//    difference between the platens);
//  - the direct tension test of the same lattice (one layer in each grip) gives the same E within
//    1 %, nu = 0, and the tensile strength by hand: every column of bonds along z breaks at
//    sigma_c pi (alpha R)^2 (pure tension, no bending), so sigma_t = sigma_c pi (alpha R)^2 / s^2,
//    within 1 % (the peak is sampled every 10 steps);
//  - generation with grain.shape = "cylinder": every micrograin inside the cylinder, the file
//    carries the shape and the height and reads back; crushing cases refuse it; a Brazilian test
//    on it reports 2P/(pi D t) of the largest platen force in its records (1e-6) and its judgement;
//  - the Brazilian test of a bonded lattice disc (triangular layers: isotropic in its plane) in
//    its elastic range: the coarse-grained sigma_x, sigma_z along the loaded diameter against the
//    sphere-averaged Hondros field of the continuum disc the lattice stands for, within 6 % of
//    |sigma_z| at the centre (the reasons: at the test);
//  - bad calibration cases exit 1 naming the key, nothing written; results never replaced.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "cli_test_helpers.hpp"
#include "physics_test_util.hpp"

#include "analysis/stress_average.hpp"
#include "generation/macrograin_generation.hpp"
#include "io/grain_file.hpp"

namespace fs = std::filesystem;

namespace crushlab {
namespace {

using namespace crushlab_test;

fs::path temp_dir(const std::string& what) { return scratch_dir("calibration_" + what); }

Vec3 times(const double s[3][3], const Vec3& v) {
  return {s[0][0] * v.x + s[0][1] * v.y + s[0][2] * v.z, s[1][0] * v.x + s[1][1] * v.y + s[1][2] * v.z,
          s[2][0] * v.x + s[2][1] * v.y + s[2][2] * v.z};
}

void expect_stress(const Sym3& a, const double s[3][3], double tol) {
  EXPECT_NEAR(a.xx, s[0][0], tol);
  EXPECT_NEAR(a.yy, s[1][1], tol);
  EXPECT_NEAR(a.zz, s[2][2], tol);
  EXPECT_NEAR(a.xy, s[0][1], tol);
  EXPECT_NEAR(a.xz, s[0][2], tol);
  EXPECT_NEAR(a.yz, s[1][2], tol);
}

}  // namespace

TEST(LoveWeber, UniformTractionsGiveTheirStressInEveryParticleAndTheBlock) {
  const double sigma[3][3] = {{-3e6, 0.4e6, -0.2e6}, {0.4e6, 1.5e6, 0.7e6}, {-0.2e6, 0.7e6, -0.9e6}};  // Pa
  const double s = 0.5e-3;  // cell size [m]
  const int n = 4;
  std::vector<Vec3> x;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) x.push_back({i * s, j * s, k * s});
  // on each face of each cell (shared faces: the neighbours' contact, boundary faces: external)
  // the traction sigma e of the face's outward normal e, times the face area
  std::vector<PointForce> f;
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (std::uint32_t p = 0; p < x.size(); ++p)
    for (int a = 0; a < 3; ++a)
      for (double sign : {1.0, -1.0}) f.push_back({p, x[p] + (0.5 * s * sign) * e[a], (sign * s * s) * times(sigma, e[a])});
  const std::vector<Sym3> m = love_weber_moments(x, f);
  for (std::size_t p = 0; p < x.size(); ++p) expect_stress(m[p] * (1 / (s * s * s)), sigma, 1e-9 * 3e6);
  std::vector<std::uint32_t> all(x.size());
  for (std::size_t p = 0; p < x.size(); ++p) all[p] = static_cast<std::uint32_t>(p);
  expect_stress(region_stress(m, all, n * n * n * s * s * s), sigma, 1e-9 * 3e6);
}

TEST(LoveWeber, InternalForcesCancelForParticlesInEquilibrium) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::size_t n = 30;
  std::vector<Vec3> x(n);
  for (auto& p : x) p = {u(rng) * 1e-3, u(rng) * 1e-3, u(rng) * 1e-3};
  std::vector<PointForce> f;
  std::vector<Vec3> net(n);
  for (int k = 0; k < 200; ++k) {  // random internal pair forces at random points
    const std::uint32_t i = rng() % n, j = (i + 1 + rng() % (n - 1)) % n;
    const Vec3 pt = 0.5 * (x[i] + x[j]) + Vec3{u(rng), u(rng), u(rng)} * 1e-4, F{u(rng), u(rng), u(rng)};
    f.push_back({i, pt, F}), f.push_back({j, pt, -1.0 * F});
    net[i] += F, net[j] -= F;
  }
  double ext[3][3] = {};
  for (std::uint32_t i = 0; i < n; ++i) {  // the external force that balances each particle
    const Vec3 pt = x[i] + Vec3{u(rng), u(rng), u(rng)} * 2e-4, F = -1.0 * net[i];
    f.push_back({i, pt, F});
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) ext[a][b] += 0.5 * (pt[a] * F[b] + pt[b] * F[a]);
  }
  const double V = 8e-9;
  for (auto& r : ext)
    for (double& v : r) v /= V;
  std::vector<std::uint32_t> all(n);
  for (std::size_t p = 0; p < n; ++p) all[p] = static_cast<std::uint32_t>(p);
  expect_stress(region_stress(love_weber_moments(x, f), all, V), ext, 1e-9 * std::abs(ext[0][0]) + 1e-6);
}

namespace {

// A lattice calibrated in its scratch folder `dir` (the case dir/<name>.toml, results in dir/out,
// the command's output in dir/log) and its summary.json (empty when calibrate failed, reported).
struct CalibratedLattice {
  fs::path dir;
  std::string summary;
};

// Writes the case of a bonded simple cubic lattice of `lattice` ("nx, ny, nz") balls R = 0.25 mm
// with the report's material and bond (k_n 4.75e14 Pa/m, sigma_c 465 MPa), tested as the [test]
// lines `test` say, and calibrates it on one thread.
CalibratedLattice calibrate_lattice(const std::string& name, const std::string& lattice, const std::string& test) {
  const fs::path d = temp_dir(name);
  const std::string c = (d / (name + ".toml")).string();
  std::ofstream(c) << "name = \"" << name << "\"\n[specimen]\nlattice = [" << lattice << "]\nlattice_radius = 0.25e-3\n"
                   << "[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\nfriction = 0.55\n"
                      "[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 465e6\n[test]\n"
                   << test;
  if (run("calibrate " + c + " --output " + (d / "out").string() + " --threads 1", d / "log") != 0) {
    ADD_FAILURE() << "calibrate " << c << " failed: " << slurp(d / "log");
    return {d, ""};
  }
  return {d, slurp(d / "out" / "summary.json")};
}
// By hand: each column of bonds along z of that lattice is a spring k_n A per spacing s, A = pi (alpha R)^2.
const double kSpacing = 2 * 0.25e-3 * (1 + 1e-3), kBondArea = M_PI * std::pow(0.5 * 0.25e-3, 2),
             kLatticeModulus = 4.75e14 * kBondArea / kSpacing;

}  // namespace

TEST(Calibration, UniaxialLatticeGivesTheModulusByHand) {
  const CalibratedLattice lattice = calibrate_lattice(
      "lattice", "4, 4, 6", "kind = \"uniaxial\"\nplaten_velocity = 0.01\nmax_strain = 5e-4\nrecord_interval = 50\nmodulus_window = [0.2, 1.0]\n");
  ASSERT_FALSE(lattice.summary.empty());
  const fs::path& d = lattice.dir;
  const std::string& js = lattice.summary;
  const double E = kLatticeModulus;
  const double Edem = json_number(js, "young_modulus_Pa");
  std::printf("  E: DEM %.6g Pa, by hand %.6g Pa (%+.3f%%); nu %.3g\n", Edem, E, 100 * (Edem / E - 1), json_number(js, "poisson_ratio"));
  EXPECT_NEAR(Edem / E, 1.0, 0.01);
  EXPECT_NEAR(json_number(js, "lattice_young_modulus_by_hand_Pa") / E, 1.0, 1e-9);  // JSON: 10 digits
  EXPECT_LT(std::abs(json_number(js, "poisson_ratio")), 1e-6);
  // the last record: Love–Weber over the block against the platen stress
  std::ifstream in(d / "out" / "records.csv");
  std::string line, last, header;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  std::vector<std::string> h, v;
  for (std::istringstream hs(header); std::getline(hs, line, ',');) h.push_back(line);
  for (std::istringstream vs(last); std::getline(vs, line, ',');) v.push_back(line);
  ASSERT_EQ(h.size(), v.size());
  double platen = NAN, lw = NAN;
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (h[k] == "stress_axial [Pa]") platen = std::stod(v[k]);
    if (h[k] == "love_weber_zz [Pa]") lw = std::stod(v[k]);
  }
  std::printf("  last record: platen %.6g Pa, Love-Weber zz %.6g Pa\n", platen, lw);
  EXPECT_NEAR(-lw / platen, 1.0, 0.03);
  // never replaced
  const std::string c = (d / "lattice.toml").string();
  EXPECT_EQ(run("calibrate " + c + " --output " + (d / "out").string(), d / "log2"), 1);
  EXPECT_NE(slurp(d / "log2").find("--overwrite"), std::string::npos) << slurp(d / "log2");
  fs::remove_all(d);
}

TEST(Calibration, CylinderSpecimensAreGeneratedInsideTheirShapeAndRefusedAsGrains) {
  GenerationSpec g = test::small_grain(2, 3e-3);
  g.name = "cyl";
  g.cylinder = true;
  g.height = 2e-3;
  GrainGeometry out;
  const GenerationReport r = generate_macrograin(g, out);
  ASSERT_GT(r.micrograins, 10);
  double reach_r = 0, reach_z = 0;
  for (std::size_t i = 0; i < out.radii.size(); ++i) {
    const Vec3& c = out.centres[i];
    EXPECT_LE(std::hypot(c.x, c.y) + out.radii[i], 1.5e-3 * (1 + 1e-12));
    EXPECT_LE(std::abs(c.z) + out.radii[i], 1e-3 * (1 + 1e-12));
    reach_r = std::max(reach_r, std::hypot(c.x, c.y) + out.radii[i]), reach_z = std::max(reach_z, std::abs(c.z) + out.radii[i]);
  }
  EXPECT_GT(reach_r, 1.5e-3 - 0.6e-3);  // filled to its rim and its faces
  EXPECT_GT(reach_z, 1e-3 - 0.6e-3);
  const fs::path d = temp_dir("cylinder");
  write_grain_file((d / "cyl.txt").string(), out);
  const GrainGeometry back = read_grain_file((d / "cyl.txt").string());
  EXPECT_TRUE(back.cylinder);
  EXPECT_EQ(back.height, 2e-3);
  EXPECT_EQ(back.radii.size(), out.radii.size());
  // a crushing case on it is refused, naming the key
  std::ofstream(d / "crush.toml") << "[grain]\npath = \"cyl.txt\"\n[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\n"
                                     "density = 2650.0\nfriction = 0.55\n[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 465e6\n"
                                     "[compression]\nplaten_velocity = 0.01\nmax_strain = 0.05\n[series]\ntests = 1\nseed = 1\n";
  EXPECT_EQ(run("crush " + (d / "crush.toml").string() + " --output " + (d / "crush_out").string(), d / "log"), 1);
  EXPECT_FALSE(fs::exists(d / "crush_out"));
  EXPECT_NE(slurp(d / "log").find("grain.path"), std::string::npos) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("cylinder specimen"), std::string::npos) << slurp(d / "log");
  // ... and a Brazilian test runs on it: 2P/(pi D t) from the largest platen force of the records,
  // the failure judged (split true or false, a share in [0, 1])
  std::ofstream(d / "braz.toml") << "[specimen]\npath = \"cyl.txt\"\n[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\n"
                                    "density = 2650.0\nfriction = 0.55\n[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 465e6\n"
                                    "[test]\nkind = \"brazilian\"\nplaten_velocity = 0.02\nmax_strain = 0.01\nplaten_friction = 0.55\n";
  ASSERT_EQ(run("calibrate " + (d / "braz.toml").string() + " --output " + (d / "braz").string() + " --threads 1", d / "blog"), 0)
      << slurp(d / "blog");
  const std::string bj = slurp(d / "braz" / "summary.json");
  std::ifstream rc(d / "braz" / "records.csv");
  std::string line;
  std::getline(rc, line);
  std::vector<std::string> cols;
  for (std::istringstream hs(line); std::getline(hs, line, ',');) cols.push_back(line);
  const std::size_t fcol = std::find(cols.begin(), cols.end(), "force_top [N]") - cols.begin();
  ASSERT_LT(fcol, cols.size());
  double pmax = 0;
  while (std::getline(rc, line)) {
    std::istringstream ls(line);
    std::string v;
    for (std::size_t k = 0; k <= fcol; ++k) std::getline(ls, v, ',');
    pmax = std::max(pmax, std::stod(v));
  }
  EXPECT_NEAR(json_number(bj, "tensile_strength_Pa"), 2 * pmax / (M_PI * 3e-3 * 2e-3), 1e-6 * 2 * pmax / (M_PI * 3e-3 * 2e-3));
  EXPECT_TRUE(bj.find("\"split\": true") != std::string::npos || bj.find("\"split\": false") != std::string::npos);
  const double share = json_number(bj, "central_break_share");
  EXPECT_GE(share, 0.0);
  EXPECT_LE(share, 1.0);
  EXPECT_TRUE(fs::exists(d / "braz" / "specimen_final.vtp"));
  fs::remove_all(d);
}

TEST(Calibration, TensionLatticeGivesTheModulusAndTheStrengthByHand) {
  const CalibratedLattice tension = calibrate_lattice(
      "tension", "3, 3, 6", "kind = \"tension\"\nplaten_velocity = 0.01\nmax_strain = 0.01\nrecord_interval = 10\nmodulus_window = [0.2, 0.9]\n");
  ASSERT_FALSE(tension.summary.empty());
  const std::string& js = tension.summary;
  const double E = kLatticeModulus, st = 465e6 * kBondArea / (kSpacing * kSpacing);
  const double Edem = json_number(js, "young_modulus_Pa"), sdem = json_number(js, "tensile_strength_Pa");
  std::printf("  E: DEM %.6g Pa, by hand %.6g Pa (%+.3f%%); sigma_t: DEM %.6g Pa, by hand %.6g Pa (%+.3f%%); nu %.3g\n", Edem, E,
              100 * (Edem / E - 1), sdem, st, 100 * (sdem / st - 1), json_number(js, "poisson_ratio"));
  EXPECT_NEAR(Edem / E, 1.0, 0.01);
  EXPECT_NEAR(sdem / st, 1.0, 0.01);
  EXPECT_NEAR(json_number(js, "lattice_tensile_strength_by_hand_Pa") / st, 1.0, 1e-9);
  EXPECT_LT(std::abs(json_number(js, "poisson_ratio")), 1e-6);
  EXPECT_GT(json_number(js, "peak_strain_platen"), 0.0);
  fs::remove_all(tension.dir);
}

namespace {

// Hondros' field for two opposite point loads P on a disc of diameter D and thickness t (in-plane
// x, z; loads at z = +-D/2 along -+z; tension positive): the Flamant radial field of each load,
// sigma = -(2P/(pi t)) (cos(theta)/r) e_r (x) e_r, plus the uniform tension 2P/(pi D t) that
// frees the rim (Timoshenko & Goodier, Theory of Elasticity, 3rd ed., §41). On the loaded
// diameter it is the closed form of calibration_run.cpp; here the whole field, so that it can be
// averaged over the measurement sphere like the DEM stress.
void hondros_field(double P, double D, double t, double x, double z, double& sxx, double& szz) {
  sxx = szz = 2 * P / (M_PI * D * t);
  for (double side : {1.0, -1.0}) {  // the load at z = side D/2, pushing along -side z
    const double dx = x, dz = z - side * 0.5 * D, r = std::hypot(dx, dz), c = -side * dz / r;
    const double s = -(2 * P / (M_PI * t)) * c / r;
    sxx += s * dx * dx / (r * r), szz += s * dz * dz / (r * r);
  }
}

// The average of the plane field over a sphere of radius a centred on the loaded diameter at
// height z0: each (x, z) weighted by the chord 2 sqrt(a^2 - rho^2) of the sphere across the disc.
void hondros_sphere_average(double P, double D, double t, double z0, double a, double& sxx, double& szz) {
  const int n = 400;
  double w = 0;
  sxx = szz = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      const double x = a * (-1 + (2 * i + 1.0) / n), dz = a * (-1 + (2 * k + 1.0) / n), rho2 = x * x + dz * dz;
      if (rho2 >= a * a) continue;
      const double wk = std::sqrt(a * a - rho2);
      double fx, fz;
      hondros_field(P, D, t, x, z0 + dz, fx, fz);
      sxx += wk * fx, szz += wk * fz, w += wk;
    }
  sxx /= w, szz /= w;
}

}  // namespace

// The Brazilian test in its elastic range against Hondros. The disc is a bonded lattice whose
// elasticity is isotropic in the plane of the disc: in every layer a triangular lattice (six
// neighbours at 60°: a plane elastic tensor with a six-fold axis is isotropic), the layers stacked
// straight along the axis, so that every layer's topmost micrograin lies on one line across the
// thickness and the flat platens put a line load on the disc. The micrograins are 1e-3 of a
// diameter apart (bonds only: linear) and too strong to break. The plane stress of a disc under
// boundary loads does not depend on the elastic constants (Michell), so Hondros' field applies
// whatever E and nu the lattice has; it is compared, sphere-averaged like the DEM stress (its
// curvature alone moves the average by up to 8 % near z = D/4 from the value at the centre of the
// sphere), for the continuum disc the lattice stands for: each site of a layer stands for its cell
// of area (sqrt(3)/2) s^2, so the disc has D_eff = 2 sqrt(N_layer (sqrt(3)/2) s^2 / pi) (5.6 % less
// than the outer diameter 2 (rim + R): the sites fill a circle of radius rim, not rim + R) and
// t = layers x s. With the outer D instead, sigma_x and sigma_z are 6-12 % larger than Hondros.
// Tolerance, 6 % of |sigma_z| at the centre (= 3 x 2P/(pi D_eff t)) at each of the 7 points
// (measured: 4.2 % at most; 2.6 % on a disc 29 across: the error goes as s/D; docs/calibration.md),
// for what a lattice disc 18 micrograins across is not: the measurement sphere (radius D/6 = 3 spacings, ~135 micrograins) counts micrograins by
// their centre (< 1 % on this lattice); the load enters through the top micrograin and its two
// neighbours below (a point load only at distances >> s; the sphere at z = D/4 reaches to 1.5
// spacings from it); the bonds add a bending stiffness
// (a couple-stress length of order s). The loading is slow enough that the two platen forces
// agree to 1e-3 at the profile's record (a faster one makes the disc bounce between the platens).
TEST(Calibration, BrazilianLatticeDiscFollowsHondrosInTheElasticRange) {
  const fs::path d = temp_dir("hondros");
  const double R = 0.25e-3, s = 2 * R * (1 + 1e-3), row = 0.5 * std::sqrt(3.0) * s;
  const int rows = 10, layers = 7;  // rows of the lattice from the centre to the top micrograin
  const double rim = rows * row;    // the top and bottom micrograins' centres lie on it
  GrainGeometry g;
  for (int k = 0; k < layers; ++k)
    for (int j = -rows; j <= rows; ++j)
      for (int i = -2 * rows; i <= 2 * rows; ++i) {
        const double x = (i + 0.5 * j) * s, y = j * row;  // file axes: the disc in x-y, its axis z
        if (std::hypot(x, y) <= rim * (1 + 1e-12)) g.centres.push_back({x, y, (k - 0.5 * (layers - 1)) * s}), g.radii.push_back(R);
      }
  for (std::uint32_t a = 0; a < g.centres.size(); ++a)
    for (std::uint32_t b = a + 1; b < g.centres.size(); ++b)
      if (norm(g.centres[a] - g.centres[b]) < 1.01 * s) g.bonds.push_back({a, b});
  g.cylinder = true;
  g.diameter = 2 * (rim + R);
  g.height = layers * s;
  char num[32];
  std::snprintf(num, sizeof num, "%.17g", g.diameter), g.metadata["diameter_m"] = num;
  std::snprintf(num, sizeof num, "%.17g", g.height), g.metadata["height_m"] = num;
  g.metadata["shape"] = "cylinder";
  write_grain_file((d / "disc.txt").string(), g);
  const double D = g.diameter, t = g.height;
  std::printf("  lattice disc: %zu micrograins (%d layers), %zu bonds, D = %.4g mm, t = %.4g mm\n", g.radii.size(), layers,
              g.bonds.size(), 1e3 * D, 1e3 * t);
  std::ofstream(d / "braz.toml") << "name = \"hondros\"\n[specimen]\npath = \"disc.txt\"\n"
                                    "[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\nfriction = 0.55\n"
                                    "[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 1e12\nshear_strength = 1e12\n"
                                    "[test]\nkind = \"brazilian\"\nplaten_velocity = 0.002\nmax_strain = 1e-4\nrecord_interval = 20\n";
  ASSERT_EQ(run("calibrate " + (d / "braz.toml").string() + " --output " + (d / "out").string() + " --threads 1", d / "log"), 0)
      << slurp(d / "log");
  const std::string js = slurp(d / "out" / "summary.json");
  EXPECT_EQ(json_number(js, "largest_fragment_fraction"), 1.0);  // not a bond broke
  const double P = json_number(js, "force_N");  // the profile's record (nearest half the peak)
  ASSERT_GT(P, 0.0);
  {  // quasi-static at that record: the base carries what the top platen pushes
    std::ifstream in(d / "out" / "records.csv");
    std::string line, cell;
    std::getline(in, line);
    std::vector<std::string> h;
    for (std::istringstream hs(line); std::getline(hs, cell, ',');) h.push_back(cell);
    const std::size_t top = std::find(h.begin(), h.end(), "force_top [N]") - h.begin(), base = std::find(h.begin(), h.end(), "force_base [N]") - h.begin();
    ASSERT_LT(std::max(top, base), h.size());
    for (long r = 0; r <= long(json_number(js, "record")); ++r) std::getline(in, line);
    std::vector<double> v;
    for (std::istringstream vs(line); std::getline(vs, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), h.size());
    EXPECT_NEAR(v[top], P, 1e-9 * P);  // JSON: 10 digits
    EXPECT_NEAR(v[base], P, 1e-3 * P);
  }
  const std::vector<double> z = crushlab_test::json_array(js, "z_m"), sx = crushlab_test::json_array(js, "sigma_xx_Pa"),
                            sz = crushlab_test::json_array(js, "sigma_zz_Pa");
  ASSERT_EQ(z.size(), 7u);
  ASSERT_EQ(sx.size(), z.size());
  ASSERT_EQ(sz.size(), z.size());
  const double cell = 0.5 * std::sqrt(3.0) * s * s, D_eff = 2 * std::sqrt(double(g.radii.size()) / layers * cell / M_PI);
  const double a = std::min(0.5 * t, D / 6), scale = 3 * 2 * P / (M_PI * D_eff * t);  // the product's measurement spheres
  std::printf("  D_eff = %.4g mm (outer D %.4g mm); the profile's record: P = %.4g N\n", 1e3 * D_eff, 1e3 * D, P);
  for (std::size_t k = 0; k < z.size(); ++k) {
    double hx, hz;
    hondros_sphere_average(P, D_eff, t, z[k], a, hx, hz);
    std::printf("  z/D = %+.3f: sigma_x DEM %8.4g Hondros %8.4g MPa, sigma_z DEM %8.4g Hondros %8.4g MPa (errors %+.1f%%, %+.1f%% of |sigma_z(0)|)\n",
                z[k] / D, 1e-6 * sx[k], 1e-6 * hx, 1e-6 * sz[k], 1e-6 * hz, 100 * (sx[k] - hx) / scale, 100 * (sz[k] - hz) / scale);
    EXPECT_NEAR(sx[k], hx, 0.06 * scale) << "z = " << z[k];
    EXPECT_NEAR(sz[k], hz, 0.06 * scale) << "z = " << z[k];
  }
  if (!HasFailure()) fs::remove_all(d);
}

TEST(Calibration, BadCasesNameTheKeyAndWriteNothing) {
  const fs::path d = temp_dir("bad");
  const std::string head = "[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\nfriction = 0.55\n"
                           "[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 465e6\n";
  const std::string grain = std::string(CRUSHLAB_SOURCE_DIR) + "/cases/grains/grain_2mm_normal.txt";
  struct Bad { const char* name; std::string text, expect; };
  const std::vector<Bad> cases = {
      {"both", "[specimen]\npath = \"x.txt\"\nlattice = [2, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\n", "exactly one of path"},
      {"sphere", "[specimen]\npath = \"" + grain + "\"\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\n", "not a cylinder specimen"},
      {"lattice_small", "[specimen]\nlattice = [1, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\n", "specimen.lattice"},
      {"brazil_lattice", "[specimen]\nlattice = [2, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"brazilian\"\nplaten_velocity = 0.01\n", "test.kind"},
      {"window", "[specimen]\nlattice = [2, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\nmodulus_window = [0.5, 0.2]\n", "test.modulus_window"},
      {"velocity", "[specimen]\nlattice = [2, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = -1\n", "test.platen_velocity"},
      {"grip_uniaxial", "[specimen]\nlattice = [2, 2, 4]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\ngrip_length = 1e-4\n", "test.grip_length"},
      {"grip_long", "[specimen]\nlattice = [2, 2, 4]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"tension\"\nplaten_velocity = 0.01\ngrip_length = 3e-4\n", "test.grip_length"},
      {"unknown", "[specimen]\nlattice = [2, 2, 2]\nlattice_radius = 1e-4\n" + head + "[test]\nkind = \"uniaxial\"\nplaten_velocity = 0.01\nspeed = 3\n", "test.speed"},
  };
  for (const Bad& b : cases) {
    const fs::path c = d / (std::string(b.name) + ".toml");
    std::ofstream(c) << b.text;
    const fs::path out = d / (std::string(b.name) + "_out");
    EXPECT_EQ(run("calibrate " + c.string() + " --output " + out.string(), d / "log"), 1) << b.name;
    EXPECT_NE(slurp(d / "log").find(b.expect), std::string::npos) << b.name << ": " << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find(c.string()), std::string::npos) << b.name << ": the message names the file";
    EXPECT_FALSE(fs::exists(out)) << b.name;
  }
  fs::remove_all(d);
}

}  // namespace crushlab
