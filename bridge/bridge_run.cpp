#include "bridge_run.hpp"
#include "setup/provenance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "analysis/stress_average.hpp"
#include "analysis/weibull.hpp"
#include "crush/crush_case.hpp"
#include "crush/crush_results.hpp"
#include "crush/single_grain_crush.hpp"
#include "engine/simulation.hpp"
#include "fem_check/fem_command.hpp"
#include "fem_check/grain_problem.hpp"
#include "io/case_error.hpp"
#include "io/json_reader.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/svg_plot.hpp"
#include "setup/love_weber.hpp"

namespace crushlab {

namespace fs = std::filesystem;

std::vector<Vec3> balance_forces(const std::vector<Vec3>& x, const std::vector<Vec3>& f) {
  // unknowns (lambda, mu): sum_i (f_i + lambda + mu x x_i) = 0, sum_i x_i x (f_i + lambda + mu x x_i) = 0
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  auto skew = [](const Vec3& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z, v.y, v.z, 0, -v.x, -v.y, v.x, 0;
    return S;
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Matrix3d X = skew(x[i]);  // X v = x_i x v; mu x x_i = -X mu
    A.block<3, 3>(0, 0) += Eigen::Matrix3d::Identity();
    A.block<3, 3>(0, 3) += -X;
    A.block<3, 3>(3, 0) += X;
    A.block<3, 3>(3, 3) += -X * X;
    const Eigen::Vector3d fi(f[i].x, f[i].y, f[i].z);
    b.head<3>() -= fi;
    b.tail<3>() -= X * fi;
  }
  const Eigen::Matrix<double, 6, 1> s = A.completeOrthogonalDecomposition().solve(b);
  std::vector<Vec3> out(f.size());
  const Vec3 lambda{s[0], s[1], s[2]}, mu{s[3], s[4], s[5]};
  for (std::size_t i = 0; i < f.size(); ++i) out[i] = f[i] + lambda + cross(mu, x[i]);
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

// "test_0007": a test's name in the crushing series' results.h5 and in fem/.
std::string test_name(long index) { return crush_test_name(index); }

struct DemContact {
  int wall;
  Vec3 point, force;
  double radius;
};

struct DemTest {
  long index;
  double peak_force, force_top, strain;
  std::vector<DemContact> contacts;
};

struct DemSeries {
  std::string name;
  double diameter = 0;
  std::vector<DemTest> tests;
  std::vector<std::pair<long, double>> valid_tests;  // index and peak force of every valid test
  long valid = 0, total = 0;
};

struct FemContact {
  Vec3 direction, force;  // force on the grain [N]
  double radius;
};

struct TestResult {
  DemTest dem;
  std::vector<FemContact> loads;
  long dropped = 0;             // contacts left out (pulling or negligible)
  double correction = 0;        // largest |delta F_i| / largest |F_i|
  fem::GrainResults fem;        // the FEM of the loads
  double c_centre = NAN, c_axis = NAN, c_away = NAN, dofs = 0, seconds = 0;
  double jaeger = NAN, fem_strength = NAN, f_pred = NAN;
};

// --- step 1 -----------------------------------------------------------------------------------------
// The platen contacts of one test at `at` ("peak" or "half_peak"), through crush's reader.
DemTest read_dem_test(const CrushResultsReader& crush, long index, double peak_force, const std::string& at) {
  const PlatenContacts pc = crush.platen_contacts(index, at);
  DemTest t;
  t.index = index;
  t.peak_force = peak_force;
  t.force_top = pc.force_top;
  t.strain = pc.strain;
  for (std::size_t i = 0; i < pc.wall.size(); ++i) t.contacts.push_back({int(pc.wall[i]), pc.point[i], pc.force[i], pc.radius[i]});
  return t;
}

DemSeries read_dem_series(const BridgeCase& c, const CrushResultsReader& crush) {
  DemSeries S;
  S.name = crush.name();
  S.diameter = crush.grain_diameter();
  const std::vector<CrushTableRow> rows = crush.table();
  S.total = static_cast<long>(rows.size());
  for (const CrushTableRow& row : rows) {
    if (!row.valid) continue;
    ++S.valid;
    S.valid_tests.emplace_back(row.index, row.peak_force);
    if (c.tests > 0 && static_cast<long>(S.tests.size()) >= c.tests) continue;
    S.tests.push_back(read_dem_test(crush, row.index, row.peak_force, c.at));
  }
  if (S.tests.empty()) throw CaseError(c.dem_results + ": no valid test to compare");
  return S;
}

// --- step 2 -----------------------------------------------------------------------------------------
struct MaterialData { double E = 0, nu = 0, sigma_t = NAN; std::string source, note, sigma_t_source; };

MaterialData read_material(const BridgeCase& c) {
  MaterialData m;
  if (!c.calibration.empty()) {
    const JsonValue j = read_json_file(c.calibration + "/summary.json");
    if (j["test"].str() != "uniaxial") throw CaseError(c.calibration + "/summary.json: not a uniaxial test (material.calibration)");
    m.E = j["young_modulus_Pa"].num(), m.nu = j["poisson_ratio"].num();
    if (!(m.E > 0) || !(m.nu > -1 && m.nu < 0.5))
      throw CaseError(c.calibration + "/summary.json: E = " + std::to_string(m.E) + " Pa, nu = " + std::to_string(m.nu) +
                      " are not a usable continuum (allowed: E > 0, -1 < nu < 0.5)");
    m.source = c.calibration;
  } else {
    m.E = c.young_modulus, m.nu = c.poisson_ratio, m.source = c.file;
  }
  if (!c.brazilian.empty()) {
    const JsonValue j = read_json_file(c.brazilian + "/summary.json");
    if (j["test"].str() != "brazilian") throw CaseError(c.brazilian + "/summary.json: not a Brazilian test (material.brazilian)");
    if (j.has("split") && j["split"].kind == JsonValue::Kind::kBool && !j["split"].boolean) {
      m.note = c.brazilian + ": the disc did not split (crushed at its loading points); no sigma_t, no F_pred";
      std::fprintf(stderr, "warning: %s\n", m.note.c_str());
    } else {
      m.sigma_t = j["tensile_strength_Pa"].num();
      m.sigma_t_source = "Brazilian test, " + c.brazilian;
    }
  }
  if (!c.tension.empty()) {
    const JsonValue j = read_json_file(c.tension + "/summary.json");
    if (j["test"].str() != "tension") throw CaseError(c.tension + "/summary.json: not a direct tension test (material.tension)");
    m.sigma_t = j["tensile_strength_Pa"].num();
    if (!(m.sigma_t > 0)) throw CaseError(c.tension + "/summary.json: tensile_strength_Pa is not positive");
    m.sigma_t_source = "direct tension test, " + c.tension;
  }
  return m;
}

// --- step 3 -----------------------------------------------------------------------------------------
void contact_set(const BridgeCase& c, double D, TestResult& r) {
  const double R = 0.5 * D;
  double fmax = 0;
  for (const DemContact& k : r.dem.contacts) fmax = std::max(fmax, norm(k.force));
  std::vector<const DemContact*> keep;
  for (const DemContact& k : r.dem.contacts) {
    const Vec3 n = k.point / norm(k.point);
    if (norm(k.force) > 1e-6 * fmax && dot(k.force, n) < 0) keep.push_back(&k);
  }
  for (int pass = 0; pass < 5; ++pass) {
    std::vector<Vec3> x, f;
    for (const DemContact* k : keep) x.push_back((R / norm(k->point)) * k->point), f.push_back(k->force);
    const std::vector<Vec3> g = balance_forces(x, f);
    std::vector<const DemContact*> next;
    r.loads.clear();
    r.correction = 0;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      const Vec3 n = x[i] / R;
      r.correction = std::max(r.correction, norm(g[i] - f[i]) / fmax);
      if (dot(g[i], n) < 0) next.push_back(keep[i]), r.loads.push_back({n, g[i], std::min(c.radius_factor * keep[i]->radius, 0.8 * R)});
    }
    if (next.size() == keep.size()) break;
    keep = next;  // a corrected force pulled: leave that contact out and balance again
  }
  r.dropped = static_cast<long>(r.dem.contacts.size() - r.loads.size());
  if (r.loads.size() < 2)
    throw RunFailed("test " + std::to_string(r.dem.index) + ": fewer than two platen contacts push on the grain");
  // the axis of the profile: the largest top-platen load first
  std::stable_sort(r.loads.begin(), r.loads.end(), [](const FemContact& a, const FemContact& b) {
    return (a.direction.z > 0) != (b.direction.z > 0) ? a.direction.z > 0 : norm(a.force) > norm(b.force);
  });
}

// The FEM problem of a test's loads (the typed contract of fem_check/fem_command.hpp).
fem::ContactsCase fem_case(const BridgeCase& c, const MaterialData& m, double D, const TestResult& r, bool vtu) {
  fem::ContactsCase f;
  f.name = test_name(r.dem.index);
  f.comment = "written by crushlab bridge: test " + std::to_string(r.dem.index) + " of " + c.dem_results;
  f.diameter = D, f.young_modulus = m.E, f.poisson_ratio = m.nu;
  f.fe_degree = unsigned(c.fe_degree), f.global_refinements = unsigned(c.global_refinements), f.local_refinements = unsigned(c.local_refinements);
  for (const FemContact& l : r.loads) {
    fem::ContactLoad cl;
    cl.direction = {l.direction.x, l.direction.y, l.direction.z};
    cl.force = norm(l.force);
    cl.contact_radius = l.radius;
    cl.profile = c.profile == "hertz" ? fem::PressureProfile::hertz : fem::PressureProfile::uniform;
    const Vec3 u = l.force / norm(l.force);
    if (norm(u + l.direction) > 1e-9) cl.force_direction = {u.x, u.y, u.z};  // not a normal load: the force direction as the DEM has it
    f.loads.push_back(cl);
  }
  f.exclusion_distance = c.exclusion_distance * D;
  f.vtu = vtu;
  return f;
}

// --- step 4 -----------------------------------------------------------------------------------------
// One FEM problem per test, solved in this process one after the other (the verifier is linked in;
// PETSc is not thread-safe). Each solved test is kept in <dir>.checkpoint/<sub>/test_NNNN/: its
// result (result.bin, exact, written last: a killed run continues with --resume), the case file
// that `crushlab fem` or `mpirun -np N crushlab-fem` solves again, the FEM's summary.json (+ VTU).
void solve_fem(const BridgeCase& c, const BridgeOptions& o, const std::string& ck, const MaterialData& m, double D,
               std::vector<TestResult>& T, const std::string& sub = "fem") {
  fs::create_directories(ck + "/" + sub);
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < T.size(); ++k) {
    TestResult& r = T[k];
    const std::string dir = ck + "/" + sub + "/" + test_name(r.dem.index), out = dir + "/fem", kept = dir + "/result.bin";
    const std::string test = "test " + std::to_string(r.dem.index) + ": ", kept_note = "; the solved tests are kept, continue with --resume";
    if (fs::exists(kept)) {
      r.fem = fem::read_grain_results_file(kept);
    } else {
      const fem::ContactsCase f = fem_case(c, m, D, r, k == 0);
      fem::GrainProblemParameters p = fem::grain_problem(f);
      p.output_directory = out;
      try {
        fs::create_directories(dir);
        write_text_file(dir + "/case.toml", fem::case_text(f));
        fs::remove_all(out);
        fs::create_directories(out);
        fem::start_fem_runtime();
        try {
          r.fem = fem::solve_grain_problem(p);
        } catch (const OutputError&) {
          throw;  // its VTU files (a full disk): below
        } catch (const std::exception& e) {
          throw RunFailed(test + "the FEM solve failed: " + e.what() + kept_note);
        }
        fem::write_fem_summary(out + "/summary.json", dir + "/case.toml", f.name, p, r.fem);
        fem::write_grain_results_file(kept, r.fem);
      } catch (const OutputError& e) {
        throw OutputError(test + e.what() + kept_note);
      } catch (const fs::filesystem_error& e) {
        throw OutputError(test + e.what() + kept_note);
      }
    }
    if (o.progress) {
      const long n = static_cast<long>(k) + 1;
      const double el = std::chrono::duration<double>(Clock::now() - t0).count();
      std::fprintf(stderr, "  FEM %ld / %zu (test %ld, %zu contacts), elapsed %s, ETA %s\n", n, T.size(), r.dem.index, r.loads.size(),
                   format_duration(el).c_str(), format_duration(el * (T.size() - n) / n).c_str());
    }
  }
}

// --- step 5 -----------------------------------------------------------------------------------------
double largest_principal(const std::array<double, 6>& v) {  // Voigt xx yy zz yz xz xy
  Eigen::Matrix3d s;
  s << v[0], v[5], v[4], v[5], v[1], v[3], v[4], v[3], v[2];
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s).eigenvalues().maxCoeff();
}

void coefficients(double D, const MaterialData& m, std::vector<TestResult>& T) {
  for (TestResult& r : T) {
    const fem::GrainResults& f = r.fem;
    const double J = r.dem.force_top / (D * D);
    r.jaeger = J;
    r.c_centre = largest_principal(f.centre_stress) / J;
    r.c_axis = f.axis_max_transverse / J;
    r.c_away = f.max_principal_away / J;
    r.dofs = f.n_dofs;
    r.seconds = f.total_seconds;
    r.fem_strength = r.c_away * J;
    if (std::isfinite(m.sigma_t)) r.f_pred = m.sigma_t * D * D / r.c_away;
  }
}

// --- step 6 -----------------------------------------------------------------------------------------
struct Fits { bool available = false; WeibullFit jaeger, fem; std::string note; };

Fits weibull(const BridgeCase& c, const std::vector<TestResult>& T) {
  Fits F;
  if (c.at != "peak") return F.note = "Weibull fits only of the peak contacts (load.at = \"peak\")", F;
  std::vector<double> j, f;
  for (const TestResult& r : T) j.push_back(r.jaeger), f.push_back(r.fem_strength);
  try {
    F.jaeger = fit_weibull_strengths(j);
    F.fem = fit_weibull_strengths(f);
    F.available = true;
  } catch (const std::invalid_argument& e) {
    F.note = std::string("no Weibull fit: ") + e.what();
  }
  return F;
}

double mean_of(const std::vector<TestResult>& T, double TestResult::*f) {
  double s = 0;
  for (const TestResult& r : T) s += r.*f / T.size();
  return s;
}

// --- step 7 -----------------------------------------------------------------------------------------
// The DEM stress along the loading axis of one grain at half its peak against the FEM stress of the
// same loads (issue 15). The test is replayed from the series' case and seed to the record of its
// half-peak platen contacts (the run is deterministic: the replay must give the recorded platen
// force, else the case or the build is not the series'). The DEM stress is the Love–Weber average
// in measurement spheres centred on the axis through the grain's centroid, of the increment since
// the start of the compression (the released grain holds self-equilibrated locked-in forces; the
// elastic solution describes what the loads add, as in the Brazilian test of calibrate).
struct StressProfile {
  bool available = false;
  std::string note;
  long test = -1;
  double force = 0, strain = 0, replay_force = 0, sphere_radius = 0;
  Vec3 axis;
  std::vector<double> s, dem_transverse, dem_axial, fem_transverse, fem_axial;  // [m], [Pa] (tension positive)
  std::vector<double> fem_s_all, fem_transverse_all, fem_axial_all;            // the FEM's own axis samples
};

// Normal stress along n and the largest normal stress across n (as crushlab-fem defines them).
std::pair<double, double> transverse_and_axial(const Sym3& t, const Vec3& n) {
  const Vec3 e1 = [&] {
    const Vec3 a = std::abs(n.z) < 0.9 ? cross(n, Vec3{0, 0, 1}) : cross(n, Vec3{1, 0, 0});
    return a / norm(a);
  }();
  const Vec3 e2 = cross(n, e1);
  auto apply = [&](const Vec3& v) {
    return Vec3{t.xx * v.x + t.xy * v.y + t.xz * v.z, t.xy * v.x + t.yy * v.y + t.yz * v.z, t.xz * v.x + t.yz * v.y + t.zz * v.z};
  };
  const double a = dot(e1, apply(e1)), b = dot(e1, apply(e2)), d = dot(e2, apply(e2));
  return {0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b), dot(n, apply(n))};
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty()) return NAN;
  if (at <= x.front()) return y.front();
  for (std::size_t k = 1; k < x.size(); ++k)
    if (at <= x[k]) return y[k - 1] + (y[k] - y[k - 1]) * (at - x[k - 1]) / (x[k] - x[k - 1]);
  return y.back();
}

// The profile's inputs, read and checked before anything is computed or written (issue 30: an
// error of [profile] used to leave a checkpoint folder behind): the test, its half-peak contacts
// and the series' crushing case.
struct ProfilePlan {
  StressProfile P;
  TestResult half;
  std::optional<CrushCase> cc;
};

ProfilePlan plan_profile(const BridgeCase& c, const CrushResultsReader& crush, const DemSeries& S) {
  ProfilePlan plan;
  StressProfile& P = plan.P;
  if (c.crush_case.empty()) return P.note = "no DEM stress profile (profile.crush_case not given)", plan;
  // the test: given, or the median peak force of the valid ones
  std::vector<std::pair<long, double>> v = S.valid_tests;
  std::pair<long, double> pick{-1, 0};
  if (c.profile_test >= 0) {
    for (const auto& t : v)
      if (t.first == c.profile_test) pick = t;
    if (pick.first < 0)
      throw CaseError(c.file + ": profile.test = " + std::to_string(c.profile_test) + " is not a valid test of " + c.dem_results);
  } else {
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    pick = v[(v.size() - 1) / 2];
  }
  TestResult& half = plan.half;
  half.dem = read_dem_test(crush, pick.first, pick.second, "half_peak");
  contact_set(c, S.diameter, half);
  P.test = pick.first, P.force = half.dem.force_top, P.strain = half.dem.strain;
  P.axis = half.loads.front().direction;  // crushlab-fem's loading axis: its first load's direction
  plan.cc = read_crush_case(c.crush_case);
  const CrushCase& cc = *plan.cc;
  if (std::abs(cc.test.grain_diameter - S.diameter) > 1e-9 * S.diameter)
    throw CaseError(c.file + ": profile.crush_case: " + c.crush_case + " crushes grains of " + std::to_string(cc.test.grain_diameter * 1e3) +
                    " mm, the series " + std::to_string(S.diameter * 1e3) + " mm: not the case of dem.results");
  return plan;
}

// The replay of the planned test to its half-peak record (DEM only, nothing written: a replay that
// does not match the series is refused before any FEM solve).
void replay_profile(const BridgeCase& c, const BridgeOptions& o, const DemSeries& S, ProfilePlan& plan) {
  if (!plan.cc) return;
  StressProfile& P = plan.P;
  const CrushCase& cc = *plan.cc;
  if (o.progress) std::fprintf(stderr, "  stress profile: replaying test %ld of %s to its half-peak record (strain %.5f)\n", P.test, c.crush_case.c_str(), P.strain);
  // the replay
  std::vector<Sym3> m0, m1;
  std::vector<Vec3> x0, x1;
  Vec3 c0, c1;
  bool reached = false;
  const CrushSampleObserver observe = [&](const Simulation& sim, double strain, const Vec3& centroid) {
    if (m0.empty()) m0 = love_weber_moments(sim), x0 = sim.particles.position, c0 = centroid;
    // the recorded strain (older series: with 6 decimals, std::to_string); samples lie sample_strain apart
    if (strain < P.strain - 0.5 * cc.test.sample_strain) return false;
    m1 = love_weber_moments(sim), x1 = sim.particles.position, c1 = centroid;
    const Wall& top = sim.wall(crush_platens(sim).top);
    P.replay_force = -dot(top.force, top.normal);
    return reached = true;
  };
  const CrushTestResult rr = run_crushing_test(cc.test, P.test, crush_test_seed(cc.seed, P.test), observe);
  if (!rr.error.empty()) throw RunFailed("stress profile: the replay of test " + std::to_string(P.test) + " failed: " + rr.error);
  // the force is recorded as a number (older series: with 6 decimals, std::to_string): 1e-9 relative + 1e-6 N
  if (!reached || std::abs(P.replay_force - P.force) > 1e-9 * P.force + 1e-6)
    throw CaseError(c.file + ": profile.crush_case: the replay of test " + std::to_string(P.test) + " gives F_top = " +
                    std::to_string(P.replay_force) + " N at its half-peak record, the series recorded " + std::to_string(P.force) +
                    " N: " + c.crush_case + " is not the case of " + c.dem_results + ", or this build's physics differs from the series'");
  const std::vector<double>& radii = cc.test.grain.radii;
  const double R = 0.5 * S.diameter;
  P.sphere_radius = c.profile_sphere_radius * S.diameter;
  for (long k = 0; k < c.profile_points; ++k) {
    const double s = -(R - P.sphere_radius) + 2 * (R - P.sphere_radius) * k / (c.profile_points - 1);
    Sym3 t = sphere_stress(x1, radii, m1, c1 + s * P.axis, P.sphere_radius);
    t += sphere_stress(x0, radii, m0, c0 + s * P.axis, P.sphere_radius) * -1.0;
    const auto [tr, ax] = transverse_and_axial(t, P.axis);
    P.s.push_back(s), P.dem_transverse.push_back(tr), P.dem_axial.push_back(ax);
  }
}

// The FEM of the replayed loads.
void profile_fem(const BridgeCase& c, const BridgeOptions& o, const std::string& ck, const MaterialData& m, const DemSeries& S,
                 ProfilePlan& plan) {
  if (!plan.cc) return;
  StressProfile& P = plan.P;
  std::vector<TestResult> one{plan.half};
  solve_fem(c, o, ck, m, S.diameter, one, "profile");
  for (const fem::ProfilePoint& q : one[0].fem.axis_profile)
    P.fem_s_all.push_back(q.s), P.fem_transverse_all.push_back(q.sigma_transverse), P.fem_axial_all.push_back(q.sigma_axial);
  for (double s : P.s)
    P.fem_transverse.push_back(interpolate(P.fem_s_all, P.fem_transverse_all, s)), P.fem_axial.push_back(interpolate(P.fem_s_all, P.fem_axial_all, s));
  P.available = true;
}

void write_profile(const BridgeCase& c, const DemSeries& S, const StressProfile& P, const std::string& ck, const std::string& tmp) {
  const double J = P.force / (S.diameter * S.diameter), R = 0.5 * S.diameter;
  std::string csv = "s_m,s_over_R,dem_sigma_transverse_Pa,dem_sigma_axial_Pa,fem_sigma_transverse_Pa,fem_sigma_axial_Pa\n";
  char b[256];
  std::vector<double> x, dt, da, fx, ft, fa;
  for (std::size_t k = 0; k < P.s.size(); ++k) {
    std::snprintf(b, sizeof b, "%.10g,%.6g,%.10g,%.10g,%.10g,%.10g\n", P.s[k], P.s[k] / R, P.dem_transverse[k], P.dem_axial[k],
                  P.fem_transverse[k], P.fem_axial[k]);
    csv += b;
    x.push_back(P.s[k] / R), dt.push_back(P.dem_transverse[k] / J), da.push_back(P.dem_axial[k] / J);
  }
  write_text_file(tmp + "/stress_profile.csv", csv);
  for (std::size_t k = 0; k < P.fem_s_all.size(); ++k)  // the FEM where the spheres are (its axial stress is singular at the loads)
    if (std::abs(P.fem_s_all[k]) <= R - P.sphere_radius * (1 - 1e-9))
      fx.push_back(P.fem_s_all[k] / R), ft.push_back(P.fem_transverse_all[k] / J), fa.push_back(P.fem_axial_all[k] / J);
  std::snprintf(b, sizeof b, "%s: test %ld at half its peak (F = %.4g N): stress on the loading axis", c.name.c_str(), P.test, P.force);
  SvgPlot p(b, PlotAxis{"s / R (position on the axis through the centroid)"}, PlotAxis{"σ / (F/D²) [-], tension positive", false, NAN, NAN, 0.0, 0.35});
  p.scatter(x, dt, "DEM largest across the axis (measurement spheres)", "#d62728").scatter(x, da, "DEM along the axis", "#1f77b4");
  p.line(fx, ft, "FEM largest across the axis", "#d62728", true).line(fx, fa, "FEM along the axis", "#1f77b4", true);
  p.write(tmp + "/stress_profile.svg");
  fs::copy(ck + "/profile", tmp + "/profile", fs::copy_options::recursive);
}

void write_report(const BridgeCase& c, const DemSeries& S, const MaterialData& m, const std::vector<TestResult>& T,
                  const Fits& F, const StressProfile& P, const std::string& ck, const std::string& tmp) {
  // tests.csv
  std::string csv = "test,peak_force_N,force_top_N,strain,contacts,dropped,correction,c_centre,c_axis,c_away,jaeger_Pa,fem_strength_Pa,f_pred_N,dofs,fem_seconds\n";
  char b[512];
  for (const TestResult& r : T) {
    std::snprintf(b, sizeof b, "%ld,%.10g,%.10g,%.6g,%zu,%ld,%.4g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.0f,%.3g\n", r.dem.index, r.dem.peak_force,
                  r.dem.force_top, r.dem.strain, r.loads.size(), r.dropped, r.correction, r.c_centre, r.c_axis, r.c_away, r.jaeger,
                  r.fem_strength, r.f_pred, r.dofs, r.seconds);
    csv += b;
  }
  write_text_file(tmp + "/tests.csv", csv);
  // the FEM cases and summaries
  fs::create_directories(tmp + "/fem");
  for (const TestResult& r : T)
    fs::copy(ck + "/fem/" + test_name(r.dem.index), tmp + "/fem/" + test_name(r.dem.index), fs::copy_options::recursive);
  // plots
  std::vector<double> idx, cc, ca, cw, one_x, one_y;
  for (std::size_t k = 0; k < T.size(); ++k) idx.push_back(double(T[k].dem.index)), cc.push_back(T[k].c_centre), ca.push_back(T[k].c_axis), cw.push_back(T[k].c_away);
  one_x = {idx.front(), idx.back() + (idx.size() == 1 ? 1 : 0)}, one_y = {1, 1};
  SvgPlot p(c.name + ": stress coefficients c = σ / (F/D²)", PlotAxis{"test"}, PlotAxis{"c [-]", false, NAN, NAN, 0.0, 0.45});  // headroom for the legend
  p.scatter(idx, cc, "largest principal at the centre", "#1f77b4").scatter(idx, ca, "largest transverse on the axis", "#2ca02c");
  p.scatter(idx, cw, "largest principal tension away from the loads", "#d62728").line(one_x, one_y, "Jaeger (c = 1)", "black", true);
  p.write(tmp + "/coefficients.svg");
  if (F.available) {
    SvgPlot w(c.name + ": Weibull plots", PlotAxis{"ln(σ / 1 MPa)"}, PlotAxis{"ln ln(1/P_s)"});
    std::vector<double> xj, xf;
    for (double f : F.jaeger.force) xj.push_back(std::log(f / 1e6));
    for (double f : F.fem.force) xf.push_back(std::log(f / 1e6));
    w.scatter(xj, F.jaeger.ln_ln_inv_ps, "Jaeger F/D²", "black").scatter(xf, F.fem.ln_ln_inv_ps, "FEM c_away F/D²", "#d62728");
    // each fit as its Weibull line ln ln(1/P_s) = m (ln σ − ln σ0) over the range of its points
    auto fit_line = [&](const std::vector<double>& x, const WeibullFit& f, const char* colour) {
      if (x.empty() || !(f.m > 0) || !(f.sigma0 > 0)) return;
      const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
      const double l0 = std::log(f.sigma0 / 1e6);
      std::snprintf(b, sizeof b, "fit: m = %.3g, σ0 = %.4g MPa", f.m, f.sigma0 * 1e-6);
      w.line({*lo, *hi}, {f.m * (*lo - l0), f.m * (*hi - l0)}, b, colour, true);
    };
    fit_line(xj, F.jaeger, "black");
    fit_line(xf, F.fem, "#d62728");
    w.write(tmp + "/weibull.svg");
  }
  if (std::isfinite(m.sigma_t) && c.at == "peak") {
    std::vector<double> fp, fm;
    double hi = 0;
    for (const TestResult& r : T) fp.push_back(r.f_pred), fm.push_back(r.dem.peak_force), hi = std::max({hi, r.f_pred, r.dem.peak_force});
    SvgPlot q(c.name + ": predicted against measured crushing force", PlotAxis{"measured peak F [N]"}, PlotAxis{"F_pred = σ_t D² / c_away [N]"});
    q.scatter(fm, fp, "tests", "#1f77b4").line({0, hi}, {0, hi}, "F_pred = F", "black", true);
    q.write(tmp + "/f_pred.svg");
  }
  // summary.json
  JsonWriter j;
  j.begin_object().value("crushlab_version", build_info().version).value("case", c.name).value("case_file", c.file).value("dem_results", c.dem_results);
  write_build(j);
  j.value("series", S.name).value("grain_diameter_m", S.diameter).value("tests_in_series", S.total).value("valid_tests", S.valid);
  j.value("tests_compared", static_cast<long>(T.size())).value("at", c.at).value("profile", c.profile).value("radius_factor", c.radius_factor);
  j.value("young_modulus_Pa", m.E).value("poisson_ratio", m.nu).value("material_source", m.source);
  j.value("tensile_strength_Pa", m.sigma_t).value("tensile_strength_source", m.sigma_t_source).value("brazilian_note", m.note);
  j.value("mean_c_centre", mean_of(T, &TestResult::c_centre)).value("mean_c_axis", mean_of(T, &TestResult::c_axis));
  j.value("mean_c_away", mean_of(T, &TestResult::c_away)).value("mean_correction", mean_of(T, &TestResult::correction));
  if (F.available) {
    j.begin_object("weibull_jaeger").value("m", F.jaeger.m).value("sigma0_Pa", F.jaeger.sigma0).value("r2", F.jaeger.r2_weibull_plot).end_object();
    j.begin_object("weibull_fem").value("m", F.fem.m).value("sigma0_Pa", F.fem.sigma0).value("r2", F.fem.r2_weibull_plot).end_object();
  }
  j.value("note", F.note);
  j.begin_object("stress_profile").value("available", P.available).value("note", P.note);
  if (P.available) {
    const std::size_t mid = P.s.size() / 2;
    j.value("test", P.test).value("force_top_N", P.force).value("strain", P.strain).value("replay_force_top_N", P.replay_force);
    j.value("axis", std::vector<double>{P.axis.x, P.axis.y, P.axis.z}).value("sphere_radius_m", P.sphere_radius);
    j.value("s_m", P.s).value("dem_sigma_transverse_Pa", P.dem_transverse).value("dem_sigma_axial_Pa", P.dem_axial);
    j.value("fem_sigma_transverse_Pa", P.fem_transverse).value("fem_sigma_axial_Pa", P.fem_axial);
    j.value("centre_dem_over_fem_transverse", P.dem_transverse[mid] / P.fem_transverse[mid]);
    j.value("centre_dem_over_fem_axial", P.dem_axial[mid] / P.fem_axial[mid]);
  }
  j.end_object();
  j.begin_array("tests");
  for (const TestResult& r : T)
    j.begin_object().value("test", r.dem.index).value("force_top_N", r.dem.force_top).value("contacts", static_cast<long>(r.loads.size()))
        .value("c_centre", r.c_centre).value("c_axis", r.c_axis).value("c_away", r.c_away).value("f_pred_N", r.f_pred).end_object();
  j.end_array().end_object();
  write_text_file(tmp + "/summary.json", j.str());
  // bridge_report.md
  std::string md = "# DEM ↔ FEM: " + S.name + "\n\n";
  std::snprintf(b, sizeof b, "%zu of %ld valid tests (%ld in the series), D = %.4g mm; platen contacts at the %s; each a %s cap of %.3g × the micrograin radius on a sphere of E = %.4g GPa, ν = %.4f (%s).\n\n",
                T.size(), S.valid, S.total, S.diameter * 1e3, c.at == "peak" ? "peak" : "record nearest half the peak", c.profile.c_str(),
                c.radius_factor, m.E * 1e-9, m.nu, m.source.c_str());
  md += b;
  std::snprintf(b, sizeof b, "| | mean c | \n|---|---|\n| largest principal at the centre | %.3f |\n| largest transverse on the axis | %.3f |\n| largest principal tension away from the loads | %.3f |\n\n",
                mean_of(T, &TestResult::c_centre), mean_of(T, &TestResult::c_axis), mean_of(T, &TestResult::c_away));
  md += b + std::string("Jaeger's σ = F/D² is c = 1. ![](coefficients.svg)\n\n");
  if (F.available) {
    std::snprintf(b, sizeof b, "Weibull: Jaeger F/D² m = %.3f, σ0 = %.4g MPa (R² %.3f); FEM c_away F/D² m = %.3f, σ0 = %.4g MPa (R² %.3f). ![](weibull.svg)\n\n",
                  F.jaeger.m, F.jaeger.sigma0 * 1e-6, F.jaeger.r2_weibull_plot, F.fem.m, F.fem.sigma0 * 1e-6, F.fem.r2_weibull_plot);
    md += b;
  } else {
    md += F.note + "\n\n";
  }
  if (std::isfinite(m.sigma_t) && c.at == "peak") {
    std::snprintf(b, sizeof b, "σ_t = %.4g MPa (%s): F_pred = σ_t D² / c_away against the measured peaks: ![](f_pred.svg)\n\n", m.sigma_t * 1e-6,
                  m.sigma_t_source.c_str());
    md += b;
  }
  if (P.available) {
    const std::size_t mid = P.s.size() / 2;
    const double J = P.force / (S.diameter * S.diameter);
    std::snprintf(b, sizeof b, "Stress on the loading axis of test %ld at half its peak (F_top = %.4g N; replayed, F_top %.6g N): the DEM "
                  "increment since the start of the compression in measurement spheres of radius %.3g mm (Love–Weber) against the FEM of "
                  "the same loads. At the centre: across the axis DEM %.3f, FEM %.3f; along it DEM %.3f, FEM %.3f (× F/D²). "
                  "![](stress_profile.svg) (stress_profile.csv)\n\n",
                  P.test, P.force, P.replay_force, P.sphere_radius * 1e3, P.dem_transverse[mid] / J, P.fem_transverse[mid] / J,
                  P.dem_axial[mid] / J, P.fem_axial[mid] / J);
    md += b;
  } else {
    md += P.note + ".\n\n";
  }
  if (!m.note.empty()) md += m.note + ".\n\n";
  md += "Per test: tests.csv; the FEM cases and results: fem/test_NNNN/. Definitions: docs/bridge.md.\n";
  write_text_file(tmp + "/bridge_report.md", md);
}

}  // namespace

std::string run_bridge(const BridgeCase& c, const BridgeOptions& o) {
  const std::string dir = o.output.empty() ? c.output_directory : o.output;
  const std::string ck = checkpoint_folder_path(dir);
  const bool resume = settle_checkpoint_folder(ck, dir, c.text, c.file, o.overwrite, o.resume, {}, "this bridge");
  check_output_location(dir, "results folder");
  // every input read and checked first (the profile's too), so that an output holding one of them
  // is refused before anything is computed or written
  const CrushResultsReader crush(c.dem_results);
  const DemSeries S = read_dem_series(c, crush);
  const MaterialData m = read_material(c);
  std::vector<TestResult> T;
  for (const DemTest& t : S.tests) {
    TestResult r;
    r.dem = t;
    contact_set(c, S.diameter, r);
    T.push_back(r);
  }
  ProfilePlan plan = plan_profile(c, crush, S);
  check_results_folder(dir, o.overwrite);
  remove_stale_partials(dir);
  replay_profile(c, o, S, plan);  // first: a replay that does not match fails fast, before any write
  if (!resume) {
    create_checkpoint_folder(ck, c.text);
  }
  std::printf("bridge %s: %zu tests of %s (D = %.4g mm), E = %.4g GPa, nu = %.4f%s\n", c.name.c_str(), T.size(), S.name.c_str(),
              S.diameter * 1e3, m.E * 1e-9, m.nu, resume ? ", resuming" : "");
  std::fflush(stdout);
  profile_fem(c, o, ck, m, S, plan);
  const StressProfile& P = plan.P;
  solve_fem(c, o, ck, m, S.diameter, T);
  coefficients(S.diameter, m, T);
  const Fits F = weibull(c, T);
  write_results_folder(dir, o.overwrite, [&](const std::string& tmp) {
    write_report(c, S, m, T, F, P, ck, tmp);
    if (P.available) write_profile(c, S, P, ck, tmp);
  });
  fs::remove_all(ck);
  std::printf("mean c: centre %.3f, axis %.3f, away from the loads %.3f (Jaeger: 1)\n", mean_of(T, &TestResult::c_centre),
              mean_of(T, &TestResult::c_axis), mean_of(T, &TestResult::c_away));
  std::printf("results: %s/{bridge_report.md, summary.json, tests.csv, *.svg, fem/}\n", dir.c_str());
  return dir;
}

}  // namespace crushlab
