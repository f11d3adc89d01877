#include "calibration/calibration_run.hpp"
#include "setup/provenance.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "analysis/fits.hpp"
#include "analysis/fragments.hpp"
#include "analysis/measurement_sphere.hpp"
#include "analysis/stress_average.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/svg_plot.hpp"
#include "io/vtk_writer.hpp"
#include "setup/love_weber.hpp"
#include "setup/run_length.hpp"

namespace crushlab {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The platens "base" and "top" (set_up adds them), found by name.
struct Platens {
  WallHandle base, top;
};
Platens platens(const Simulation& sim) { return {sim.find_wall("base"), sim.find_wall("top")}; }

// What the analysis needs of the specimen as the platens found it.
struct Geometry {
  double h0 = 0;          // platen gap at the start [m]
  double area = 0;        // loaded cross-section (uniaxial) [m^2]
  double diameter = 0;    // D (cylinder) [m]
  double thickness = 0;   // t of the Brazilian disc [m]
  double z_top0 = 0;
  Vec3 centre;            // centroid of the micrograin centres
  Vec3 centre_start;      // the specimen's centre at the start of loading: centroid in x, y; mid-gap in z
  double core_void_ratio = 0;  // Brazilian: void ratio in the sphere of diameter t at the centre
  std::vector<Vec3> x0;   // micrograin centres at the start of loading
  double lattice_spacing = 0;
  // tension: the micrograins held by the base and the top grip; strains are fitted to the others
  std::vector<std::uint32_t> base_grip, top_grip;
  std::vector<char> in_grip;
  double t0 = 0;          // time at the start of loading [s]
};

// The records, by column, in a fixed order.
struct Records {
  std::vector<std::string> names, units;
  std::map<std::string, std::vector<double>> col;
  void add(const std::string& name, const std::string& unit, double v) {
    if (!col.count(name)) names.push_back(name), units.push_back(unit);
    col[name].push_back(v);
  }
  std::size_t size() const { return names.empty() ? 0 : col.at(names[0]).size(); }
  const std::vector<double>& operator[](const std::string& n) const { return col.at(n); }
};

struct Profile {  // Brazilian: Love–Weber stress in spheres along the loaded diameter
  std::vector<double> z, sxx, szz;
};

struct Analysis {
  std::size_t peak = 0;
  double peak_stress = 0, peak_force = 0, peak_strain = 0;
  LinearFit modulus, poisson, modulus_platen;  // slopes: E (specimen strain), nu, E (platen strain)
  std::size_t window_records = 0;
  double tensile_strength = NAN;               // Brazilian sigma_t = 2P / (pi D t); tension: the peak stress
  long profile_record = -1;
  Profile profile;
  double max_kinetic_over_strain = 0;          // before the peak
  double lattice_modulus = NAN;                // by hand: k_n pi (alpha R)^2 / s
  double lattice_tensile_strength = NAN;       // by hand (tension): sigma_c pi (alpha R)^2 / s^2
  double largest_fragment = 1;                 // at the end, share of the micrograins
  long fragments_over_5pc = 1;                 // fragments holding at least 5 % of the micrograins
  bool split = false;                          // Brazilian: a splitting failure (below)
  double central_break_share = 0;              // Brazilian: share of the broken bonds in the central zone
  double effective_thickness = NAN;            // Brazilian: V_micro (1 + e_core) / (pi D^2/4)
  // isotropic elasticity needs -1 < nu < 0.5: outside, the lateral strain of the window holds cracking
  bool poisson_elastic() const { return window_records >= 3 && poisson.slope > -1 && poisson.slope < 0.5; }
};

// The time-step policy of test.time_step; a fixed step above the critical estimate is a case error
// (exit 1), at set-up or when re-checked during the loading.
void apply_test_time_step(const CalibrationCase& c, Simulation& sim) {
  try {
    apply_time_step_policy(sim, c.time_step, "test.time_step");
  } catch (const TimeStepError& e) {
    throw CaseError(c.file + ": " + e.what());
  }
}

// --- step 1 ---------------------------------------------------------------------------------------
void build_specimen(const CalibrationCase& c, Simulation& sim, Geometry& G) {
  sim.materials = {c.material};
  sim.settings.gravity = {};
  sim.settings.local_damping = c.local_damping;
  sim.settings.model.wall_law = c.platen_contact;
  const double rho = c.material.density;
  if (c.lattice) {
    const double R = c.lattice_radius, s = 2 * R * (1 + c.lattice_gap);
    G.lattice_spacing = s;
    for (long k = 0; k < c.lattice_count[2]; ++k)
      for (long j = 0; j < c.lattice_count[1]; ++j)
        for (long i = 0; i < c.lattice_count[0]; ++i) sim.particles.add_sphere({i * s, j * s, k * s}, R, rho, 0);
    sim.bonds.install_at_contacts(sim.particles, 1.01 * (s - 2 * R) + 1e-12 * R, c.bond);
    G.area = c.lattice_count[0] * s * c.lattice_count[1] * s;
  } else {
    const GrainGeometry& g = c.specimen;
    for (std::size_t i = 0; i < g.radii.size(); ++i) {
      Vec3 x = g.centres[i];
      if (c.test == CalibrationTest::kBrazilian) x = {x.x, -x.z, x.y};  // axis z -> y: the disc stands on its rim
      sim.particles.add_sphere(x, g.radii[i], rho, 0);
    }
    for (const auto& [i, j] : g.bonds) sim.bonds.add(sim.particles, i, j, c.bond);
    G.diameter = g.diameter;
    G.thickness = g.height;
    G.area = M_PI * 0.25 * g.diameter * g.diameter;
  }
  auto wall = [&](const char* name, Vec3 n) {
    Wall w;
    w.name = name;
    w.normal = n;
    w.friction = c.platen_friction;
    return sim.add_wall(w);
  };
  const WallHandle base = wall("base", {0, 0, 1}), top = wall("top", {0, 0, -1});
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    lo = std::min(lo, sim.particles.position[i].z), hi = std::max(hi, sim.particles.position[i].z);
  sim.wall(base).point = {0, 0, lo - 10 * (hi - lo)};  // away until the platens are placed
  sim.wall(top).point = {0, 0, hi + 10 * (hi - lo)};
  sim.set_time_step(c.time_step.automatic ? 1e-12 : c.time_step.fixed, "provisional: the policy sets it");
  sim.initialize();
  apply_test_time_step(c, sim);
}

// --- step 2 ---------------------------------------------------------------------------------------
void settle_free(const CalibrationCase& c, Simulation& sim) {
  const long check = 200;
  while (true) {
    const EquilibriumMeasures q = sim.equilibrium();
    if (q.max_unbalanced == 0 || (q.contacts > 0 && q.mean_ratio() < c.settle_ratio)) break;
    if (sim.time() > c.settle_max_time)
      throw RunFailed(c.file + ": the released specimen did not settle within test.settle_max_time = " +
                      std::to_string(c.settle_max_time) + " s (mean unbalanced / contact force ratio " +
                      std::to_string(q.mean_ratio()) + ")");
    sim.run(check);
    if (const std::string bad = sim.first_non_finite(); !bad.empty()) throw RunFailed(c.file + ": settling: non-finite " + bad);
  }
  for (std::size_t i = 0; i < sim.particles.size(); ++i) sim.particles.velocity[i] = sim.particles.angular_velocity[i] = {};
  std::printf("settled free after %.4g s (%ld steps)\n", sim.time(), sim.step_count());
}

// --- step 3 ---------------------------------------------------------------------------------------
void place_platens(const CalibrationCase& c, Simulation& sim, Geometry& G) {
  const Particles& p = sim.particles;
  double lo = 1e300, hi = -1e300;
  Vec3 m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, p.position[i].z - p.radius[i]);
    hi = std::max(hi, p.position[i].z + p.radius[i]);
    m += p.position[i] / double(p.size());
  }
  const Platens P = platens(sim);
  sim.wall(P.base).point = {0, 0, lo};
  sim.wall(P.top).point = {0, 0, hi};
  sim.wall(P.top).velocity = {0, 0, -c.platen_velocity};
  sim.refresh_contacts();
  G.h0 = hi - lo;
  G.z_top0 = hi;
  G.centre = m;
  G.centre_start = {m.x, m.y, 0.5 * (lo + hi)};
  G.x0 = p.position;
  if (c.test == CalibrationTest::kBrazilian)
    G.core_void_ratio = MeasurementSphere{G.centre_start, 0.5 * G.thickness}.void_ratio(p.position, p.radius);
}

// --- step 3, tension: the grips. The micrograins whose centre lies within grip_length of the
// lowest / highest centre become kinematic (no mass in the integrator): the base grip stays, the
// top grip moves up at platen_velocity; the load is what the specimen pulls back on them. The
// platens are not used (they stay far away).
void place_grips(const CalibrationCase& c, Simulation& sim, Geometry& G) {
  Particles& p = sim.particles;
  double lo = 1e300, hi = -1e300;
  Vec3 m;
  for (std::size_t i = 0; i < p.size(); ++i) lo = std::min(lo, p.position[i].z), hi = std::max(hi, p.position[i].z), m += p.position[i] / double(p.size());
  G.in_grip.assign(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool base = p.position[i].z <= lo + c.grip_length, top = p.position[i].z >= hi - c.grip_length;
    if (!base && !top) continue;
    (base ? G.base_grip : G.top_grip).push_back(static_cast<std::uint32_t>(i));
    G.in_grip[i] = 1;
    p.inv_mass[i] = p.inv_inertia[i] = 0.0;
    p.velocity[i] = base ? Vec3{} : Vec3{0, 0, c.platen_velocity};
    p.angular_velocity[i] = {};
  }
  if (G.base_grip.empty() || G.top_grip.empty() || G.base_grip.size() + G.top_grip.size() == p.size())
    throw CaseError(c.file + ": test.grip_length = " + std::to_string(c.grip_length) + " m leaves " + std::to_string(G.base_grip.size()) +
                    " / " + std::to_string(G.top_grip.size()) + " micrograins in the base / top grip of " + std::to_string(p.size()) +
                    ": both grips need micrograins and some must be free");
  G.h0 = (hi - c.grip_length) - (lo + c.grip_length);  // the free length between the grips
  G.z_top0 = hi;
  G.centre = m;
  G.centre_start = {m.x, m.y, 0.5 * (lo + hi)};
  G.x0 = p.position;
  G.t0 = sim.time();
  std::printf("grips: %zu (base) + %zu (top) of %zu micrograins within %.4g mm of the ends; free length %.4g mm\n", G.base_grip.size(),
              G.top_grip.size(), p.size(), c.grip_length * 1e3, G.h0 * 1e3);
}

// The pull of the specimen on a grip along +z (positive: tension) [N].
double grip_pull(const Simulation& sim, const std::vector<std::uint32_t>& grip, double sign) {
  double f = 0;
  for (std::uint32_t i : grip) f += sim.particles.force[i].z;
  return sign * f;
}

// Strains from the micrograins: the slope of each displacement component on its own coordinate
// over all micrograins (least squares; compression negative).
Vec3 affine_strain(const Simulation& sim, const Geometry& G) {
  const auto& x = sim.particles.position;
  auto fitted = [&](std::size_t i) { return G.in_grip.empty() || !G.in_grip[i]; };  // tension: the free micrograins
  double n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) n += fitted(i);
  double mx[3] = {}, mu[3] = {};
  for (std::size_t i = 0; i < x.size(); ++i)
    if (fitted(i))
      for (int a = 0; a < 3; ++a) mx[a] += G.x0[i][a] / n, mu[a] += (x[i][a] - G.x0[i][a]) / n;
  double sxu[3] = {}, sxx[3] = {};
  for (std::size_t i = 0; i < x.size(); ++i)
    if (fitted(i))
      for (int a = 0; a < 3; ++a) {
        const double dx = G.x0[i][a] - mx[a], du = x[i][a] - G.x0[i][a] - mu[a];
        sxu[a] += dx * du, sxx[a] += dx * dx;
      }
  return {sxu[0] / sxx[0], sxu[1] / sxx[1], sxu[2] / sxx[2]};
}

// Brazilian: measurement spheres of radius min(t/2, D/6) at c.profile_points heights evenly in
// [-D/4, D/4] on the loaded diameter (away from the load points, where the spheres would leave the
// disc). analyse() subtracts the profile at the start of loading: a generated specimen holds
// self-equilibrated locked-in forces (overlaps pushing, bonds pulling) whose local averages are
// not small; the elastic solution describes the increment.
Profile brazilian_profile(const CalibrationCase& c, const Simulation& sim, const Geometry& G) {
  Profile P;
  const std::vector<Sym3> m = love_weber_moments(sim);
  const double r = std::min(0.5 * G.thickness, G.diameter / 6);
  const Platens W = platens(sim);
  const double mid = 0.5 * (sim.wall(W.top).point.z + sim.wall(W.base).point.z);
  for (long k = 0; k < c.profile_points; ++k) {
    const double z = c.profile_points == 1 ? 0.0 : -0.25 * G.diameter + 0.5 * G.diameter * k / (c.profile_points - 1);
    const Sym3 s = sphere_stress(sim.particles.position, sim.particles.radius, m, {G.centre.x, G.centre.y, mid + z}, r);
    P.z.push_back(z), P.sxx.push_back(s.xx), P.szz.push_back(s.zz);
  }
  return P;
}

void record(const CalibrationCase& c, const Simulation& sim, const Geometry& G, Records& R, std::vector<Profile>& profiles) {
  const bool tension = c.test == CalibrationTest::kTension;  // forces: the grips' pull; else the platens' push
  const Platens P = platens(sim);
  const double ft = tension ? grip_pull(sim, G.top_grip, -1.0) : -dot(sim.wall(P.top).force, sim.wall(P.top).normal);
  const double fb = tension ? grip_pull(sim, G.base_grip, 1.0) : -dot(sim.wall(P.base).force, sim.wall(P.base).normal);
  const double disp = tension ? c.platen_velocity * (sim.time() - G.t0) : G.z_top0 - sim.wall(P.top).point.z;
  const Vec3 e = affine_strain(sim, G);
  const double nb = std::max<double>(1, sim.bonds.size());
  const EnergyLedger en = sim.energy();
  R.add("time", "s", sim.time());
  R.add("displacement", "m", disp);
  R.add("force_top", "N", ft);
  R.add("force_base", "N", fb);
  R.add("strain_platen", "-", disp / G.h0);
  R.add("strain_x", "-", e.x);
  R.add("strain_y", "-", e.y);
  R.add("strain_z", "-", e.z);
  R.add("broken_ratio_tension", "-", sim.bonds.broken(BondFailure::kTension) / nb);
  R.add("broken_ratio_shear", "-", sim.bonds.broken(BondFailure::kShear) / nb);
  const double strain_energy = en.strain_bonds + en.strain_contacts;
  R.add("kinetic_over_strain", "-", strain_energy > 0 ? en.kinetic() / strain_energy : 0.0);
  if (c.test == CalibrationTest::kUniaxial) {
    R.add("stress_axial", "Pa", ft / G.area);
    // Love–Weber over the whole specimen, V = A h (the cylinder or the lattice block)
    const std::vector<Sym3> m = love_weber_moments(sim);
    std::vector<std::uint32_t> all(sim.particles.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
    const double h = sim.wall(P.top).point.z - sim.wall(P.base).point.z;
    R.add("love_weber_zz", "Pa", region_stress(m, all, G.area * h).zz);
  } else if (tension) {
    R.add("stress_axial", "Pa", ft / G.area);  // tension positive
  } else {
    R.add("tensile_stress_nominal", "Pa", 2 * ft / (M_PI * G.diameter * G.thickness));
    profiles.push_back(brazilian_profile(c, sim, G));
  }
}

// --- step 4 ---------------------------------------------------------------------------------------
void load(const CalibrationCase& c, Simulation& sim, const Geometry& G, Records& R, std::vector<Profile>& profiles,
          const CalibrationOptions& o) {
  const double length = c.test == CalibrationTest::kBrazilian ? G.diameter : G.h0;
  const double t_end = c.max_strain * length / c.platen_velocity;
  const double t0 = sim.time();
  double peak = 0;
  long steps = 0;
  auto last_print = Clock::now();
  const auto start = Clock::now();
  record(c, sim, G, R, profiles);
  while (true) {
    sim.run(c.record_interval);
    steps += c.record_interval;
    if (const std::string bad = sim.first_non_finite(); !bad.empty()) throw RunFailed(c.file + ": loading: non-finite " + bad);
    record(c, sim, G, R, profiles);
    const double f = R["force_top"].back();
    peak = std::max(peak, f);
    const double strain = R["displacement"].back() / length;
    if (strain >= c.max_strain) break;
    if (c.stop_below_peak > 0 && peak > 0 && f < c.stop_below_peak * peak &&
        R["broken_ratio_tension"].back() + R["broken_ratio_shear"].back() >= std::max(1e-300, c.stop_min_broken)) break;
    if (steps % 1000 < c.record_interval) apply_test_time_step(c, sim);
    if (o.progress && seconds_since(last_print) > 10) {
      last_print = Clock::now();
      const double frac = (sim.time() - t0) / t_end, el = seconds_since(start);
      std::fprintf(stderr, "  loading: strain %.4f of %.4f, force %.4g N (peak %.4g N), broken %.2f%%, elapsed %.0f s, ETA <= %.0f s\n",
                   strain, c.max_strain, f, peak, 100 * (R["broken_ratio_tension"].back() + R["broken_ratio_shear"].back()),
                   el, frac > 0 ? el * (1 - frac) / frac : 0.0);
    }
  }
}

// --- step 5 ---------------------------------------------------------------------------------------
Analysis analyse(const CalibrationCase& c, const Simulation& sim, const Geometry& G, const Records& R,
                 const std::vector<Profile>& profiles) {
  Analysis A;
  // what is left of the specimen: fragments over the intact bonds
  const Fragments fr = find_fragments(sim.particles.size(), sim.bonds);
  const double n = double(sim.particles.size());
  A.largest_fragment = fr.largest() / n;
  A.fragments_over_5pc = 0;
  for (std::uint32_t s : fr.size) A.fragments_over_5pc += s >= 0.05 * n;
  // Brazilian: a splitting failure is a crack along the loaded diameter. The share of the broken
  // bonds whose centres lie in the central zone |x| < D/6, |z| < D/4 (21 % of the disc's face)
  // is at least 40 %, or the disc fell apart (no fragment above 75 %, two of 5 % or more). A disc
  // crushed at its loading points breaks its bonds near the platens and keeps one big piece.
  if (c.test == CalibrationTest::kBrazilian) {
    long central = 0;
    for (const BondBreak& b : sim.bonds.breaks) {
      const Vec3 d = b.position - G.centre_start;
      central += std::abs(d.x) < G.diameter / 6 && std::abs(d.z) < G.diameter / 4;
    }
    A.central_break_share = sim.bonds.breaks.empty() ? 0.0 : double(central) / sim.bonds.breaks.size();
    A.split = A.central_break_share >= 0.4 || (A.largest_fragment < 0.75 && A.fragments_over_5pc >= 2);
    double v = 0;
    for (double r : sim.particles.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
    A.effective_thickness = v * (1 + G.core_void_ratio) / (M_PI * 0.25 * G.diameter * G.diameter);
  }
  const auto& f = R["force_top"];
  for (std::size_t k = 0; k < f.size(); ++k)
    if (f[k] > f[A.peak]) A.peak = k;
  A.peak_force = f[A.peak];
  A.peak_strain = R["strain_platen"][A.peak];
  for (std::size_t k = 0; k <= A.peak; ++k) A.max_kinetic_over_strain = std::max(A.max_kinetic_over_strain, R["kinetic_over_strain"][k]);
  if (c.test != CalibrationTest::kBrazilian) {
    // the axial strain in the loading sense (compression: -e_z, tension: +e_z); nu = -e_lateral / e_axial
    const double sense = c.test == CalibrationTest::kTension ? 1.0 : -1.0;
    const auto& s = R["stress_axial"];
    A.peak_stress = s[A.peak];
    if (c.test == CalibrationTest::kTension) A.tensile_strength = A.peak_stress;
    std::vector<double> ea, el, ep, sw;
    for (std::size_t k = 0; k <= A.peak; ++k)
      if (s[k] >= c.modulus_window[0] * A.peak_stress && s[k] <= c.modulus_window[1] * A.peak_stress) {
        ea.push_back(sense * R["strain_z"][k]);
        el.push_back(-sense * 0.5 * (R["strain_x"][k] + R["strain_y"][k]));
        ep.push_back(R["strain_platen"][k]);
        sw.push_back(s[k]);
      }
    A.window_records = sw.size();
    if (sw.size() >= 3) {
      A.modulus = fit_line(ea, sw);
      A.poisson = fit_line(ea, el);
      A.modulus_platen = fit_line(ep, sw);
    }
    if (c.lattice) {
      // a column of bonds along z per s x s: springs k_n A in series, each breaking at sigma_c A (pure tension: no bending)
      const double Ab = M_PI * std::pow(c.bond.radius_multiplier * c.lattice_radius, 2);
      A.lattice_modulus = c.bond.normal_stiffness * Ab / G.lattice_spacing;
      A.lattice_tensile_strength = c.bond.tensile_strength * Ab / (G.lattice_spacing * G.lattice_spacing);
    }
  } else {
    A.tensile_strength = 2 * A.peak_force / (M_PI * G.diameter * G.thickness);
    A.peak_stress = A.tensile_strength;
    double best = 1e300;
    for (std::size_t k = 0; k <= A.peak; ++k)
      if (std::abs(f[k] - 0.5 * A.peak_force) < best) best = std::abs(f[k] - 0.5 * A.peak_force), A.profile_record = long(k);
    A.profile = profiles[A.profile_record];
    for (std::size_t k = 0; k < A.profile.z.size(); ++k)
      A.profile.sxx[k] -= profiles[0].sxx[k], A.profile.szz[k] -= profiles[0].szz[k];
  }
  return A;
}

// Hondros (1959) for two opposite point loads P on a disc of diameter D and thickness t, along the
// loaded diameter (z from the centre; tension positive): sigma_x = 2P/(pi D t),
// sigma_z = -(2P/(pi t)) (2/(D - 2z) + 2/(D + 2z) - 1/D).
double hondros_sxx(double P, double D, double t) { return 2 * P / (M_PI * D * t); }
double hondros_szz(double P, double D, double t, double z) {
  return -(2 * P / (M_PI * t)) * (2 / (D - 2 * z) + 2 / (D + 2 * z) - 1 / D);
}

// --- step 6 ---------------------------------------------------------------------------------------
std::string summary_json(const CalibrationCase& c, const Geometry& G, const Records& R, const Analysis& A,
                         const Simulation& sim, double secs, int threads) {
  JsonWriter j;
  j.begin_object().value("crushlab_version", build_info().version).value("case", c.name).value("case_file", c.file);
  write_build(j);
  j.value("test", calibration_test_name(c.test));
  j.value("specimen", c.lattice ? std::string("simple cubic lattice") : c.specimen_file);
  j.value("micrograins", static_cast<long>(sim.particles.size())).value("bonds", static_cast<long>(sim.bonds.size()));
  j.value("height_m", G.h0).value("records", static_cast<long>(R.size()));
  j.value("peak_force_N", A.peak_force).value("peak_strain_platen", A.peak_strain);
  j.value("largest_fragment_fraction", A.largest_fragment).value("fragments_over_5_percent", A.fragments_over_5pc);
  j.value("max_kinetic_over_strain_before_peak", A.max_kinetic_over_strain);
  if (c.test != CalibrationTest::kBrazilian) {
    j.value("area_m2", G.area).value("strength_Pa", A.peak_stress);
    if (c.test == CalibrationTest::kTension) {
      j.value("tensile_strength_Pa", A.tensile_strength).value("grip_length_m", c.grip_length);
      j.value("grip_micrograins", std::vector<double>{double(G.base_grip.size()), double(G.top_grip.size())});
      j.value("tensile_strength_note", "direct tension: the peak pull / the cross-section pi D^2 / 4");
      if (c.lattice) j.value("lattice_tensile_strength_by_hand_Pa", A.lattice_tensile_strength);
    }
    j.value("modulus_window", std::vector<double>{c.modulus_window[0], c.modulus_window[1]});
    j.value("window_records", static_cast<long>(A.window_records));
    j.value("young_modulus_Pa", A.window_records >= 3 ? A.modulus.slope : NAN).value("young_modulus_r2", A.modulus.r2);
    j.value("poisson_ratio", A.window_records >= 3 ? A.poisson.slope : NAN).value("poisson_ratio_r2", A.poisson.r2);
    j.value("poisson_ratio_elastic", A.poisson_elastic());
    j.value("young_modulus_platen_strain_Pa", A.window_records >= 3 ? A.modulus_platen.slope : NAN);
    if (c.lattice) j.value("lattice_young_modulus_by_hand_Pa", A.lattice_modulus).value("lattice_spacing_m", G.lattice_spacing);
  } else {
    j.value("diameter_m", G.diameter).value("thickness_m", G.thickness).value("tensile_strength_Pa", A.tensile_strength);
    j.value("split", A.split).value("central_break_share", A.central_break_share);
    j.value("split_note", A.split ? "a splitting failure (a crack along the loaded diameter): sigma_t = 2P/(pi D t) is a tensile strength"
                                  : "no splitting failure (crushed at its loading points): 2P/(pi D t) is not a tensile strength");
    j.value("effective_thickness_m", A.effective_thickness);
    j.value("tensile_strength_effective_thickness_Pa", 2 * A.peak_force / (M_PI * G.diameter * A.effective_thickness));
    j.begin_object("profile").value("record", A.profile_record).value("force_N", R["force_top"][A.profile_record]);
    const double P = R["force_top"][A.profile_record];
    std::vector<double> hx, hz;
    for (double z : A.profile.z) hx.push_back(hondros_sxx(P, G.diameter, G.thickness)), hz.push_back(hondros_szz(P, G.diameter, G.thickness, z));
    j.value("z_m", A.profile.z).value("sigma_xx_Pa", A.profile.sxx).value("sigma_zz_Pa", A.profile.szz);
    j.value("hondros_sigma_xx_Pa", hx).value("hondros_sigma_zz_Pa", hz).end_object();
  }
  j.value("time_step_s", sim.time_step()).value("steps", sim.step_count()).value("wall_time_s", secs);
  j.value("threads", threads).end_object();
  return j.str();
}

void write_records(const Records& R, const std::string& dir) {
  Hdf5File h5(dir + "/records.h5");
  write_build(h5);
  for (std::size_t k = 0; k < R.names.size(); ++k) h5.write("/records/" + R.names[k], R[R.names[k]], 1, R.units[k]);
  h5.close();
  std::string csv;
  for (std::size_t k = 0; k < R.names.size(); ++k) csv += (k ? "," : "") + R.names[k] + " [" + R.units[k] + "]";
  csv += "\n";
  char b[32];
  for (std::size_t r = 0; r < R.size(); ++r) {
    for (std::size_t k = 0; k < R.names.size(); ++k) {
      std::snprintf(b, sizeof b, "%s%.17g", k ? "," : "", R[R.names[k]][r]);
      csv += b;
    }
    csv += "\n";
  }
  write_text_file(dir + "/records.csv", csv);
}

void write_plots(const CalibrationCase& c, const Geometry& G, const Records& R, const Analysis& A, const std::string& dir) {
  if (c.test != CalibrationTest::kBrazilian) {
    const bool tension = c.test == CalibrationTest::kTension;
    std::vector<double> ea, s, ep, br;
    for (std::size_t k = 0; k < R.size(); ++k) {
      ea.push_back((tension ? 100 : -100) * R["strain_z"][k]), ep.push_back(100 * R["strain_platen"][k]), s.push_back(1e-6 * R["stress_axial"][k]);
      br.push_back(100 * (R["broken_ratio_tension"][k] + R["broken_ratio_shear"][k]));
    }
    SvgPlot p(c.name + (tension ? ": direct tension" : ": uniaxial compression"), PlotAxis{"axial strain [%]"},
              PlotAxis{tension ? "axial stress, tension [MPa]" : "axial stress [MPa]"});
    p.second_y_axis(PlotAxis{"broken bonds [%]"});
    p.line(ea, s, "from the micrograins' displacements", "black");
    p.line(ep, s, tension ? "from the grip displacement" : "from the platen displacement", "#1f77b4", true);
    p.line(ea, br, "broken bonds", "#d62728", false, true);
    if (A.window_records >= 3) {
      std::vector<double> fx, fy;
      for (double e : {0.0, A.peak_stress / A.modulus.slope}) fx.push_back(100 * e), fy.push_back(1e-6 * (A.modulus.intercept + A.modulus.slope * e));
      p.line(fx, fy, "E fit", "#2ca02c", true);
    }
    p.write(dir + "/stress_strain.svg");
  } else {
    std::vector<double> d, P;
    for (std::size_t k = 0; k < R.size(); ++k) d.push_back(1e3 * R["displacement"][k]), P.push_back(R["force_top"][k]);
    SvgPlot p(c.name + ": Brazilian test", PlotAxis{"platen displacement [mm]"}, PlotAxis{"load P [N]"});
    p.line(d, P, "load", "black");
    p.write(dir + "/load_displacement.svg");
    const double Pp = R["force_top"][A.profile_record];
    std::vector<double> z, hx, hz, zz, sx, sz;
    for (int k = 0; k <= 100; ++k) {
      const double zk = -0.45 * G.diameter + 0.9 * G.diameter * k / 100;
      z.push_back(1e3 * zk), hx.push_back(1e-6 * hondros_sxx(Pp, G.diameter, G.thickness));
      hz.push_back(1e-6 * hondros_szz(Pp, G.diameter, G.thickness, zk));
    }
    for (std::size_t k = 0; k < A.profile.z.size(); ++k)
      zz.push_back(1e3 * A.profile.z[k]), sx.push_back(1e-6 * A.profile.sxx[k]), sz.push_back(1e-6 * A.profile.szz[k]);
    SvgPlot q(c.name + ": stress increment on the loaded diameter at 50% of the peak", PlotAxis{"z from the centre [mm]"},
              PlotAxis{"stress, tension positive [MPa]"});
    q.line(z, hx, "Hondros σ_x (point loads)", "#1f77b4", true).line(z, hz, "Hondros σ_z", "#d62728", true);
    q.scatter(zz, sx, "DEM σ_x (measurement spheres)", "#1f77b4").scatter(zz, sz, "DEM σ_z", "#d62728");
    q.write(dir + "/stress_profile.svg");
  }
}

}  // namespace

void check_calibration_run_length(const CalibrationCase& c) {
  Simulation sim;
  Geometry G;
  build_specimen(c, sim, G);
  const double dt = sim.time_step();
  const auto g = short_number;
  check_run_steps(c.file, "test.settle_max_time = " + g(c.settle_max_time) + " s", c.settle_max_time / dt, dt,
                  "(test.time_step)", "settle_max_time <= " + g(kMaxRunSteps * dt) + " s");
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    lo = std::min(lo, sim.particles.position[i].z - sim.particles.radius[i]),
    hi = std::max(hi, sim.particles.position[i].z + sim.particles.radius[i]);
  const bool brazilian = c.test == CalibrationTest::kBrazilian;
  const double travel = c.max_strain * (brazilian ? G.diameter : hi - lo);
  check_run_steps(c.file, "test.platen_velocity = " + g(c.platen_velocity) + " m/s", travel / (c.platen_velocity * dt), dt,
                  std::string("(test.time_step) to max_strain x ") + (brazilian ? "D" : "h0") + " = " + g(travel) + " m",
                  "platen_velocity >= " + g(travel / (kMaxRunSteps * dt)) + " m/s at this time step, or a smaller max_strain");
}

std::string run_calibration(const CalibrationCase& c, const CalibrationOptions& o) {
  const std::string dir = o.output.empty() ? c.output_directory : o.output;
  check_results_folder(dir, o.overwrite);
  check_output_location(dir, "results folder");
  remove_stale_partials(dir);
  const int threads = o.threads > 0 ? o.threads : omp_get_num_procs();
  omp_set_num_threads(threads);
  const auto t0 = Clock::now();
  Simulation sim;
  Geometry G;
  Records R;
  std::vector<Profile> profiles;
  std::printf("calibration %s: %s test, %d thread(s)\n", c.name.c_str(), calibration_test_name(c.test), threads);
  build_specimen(c, sim, G);
  std::printf("specimen: %zu micrograins, %zu bonds%s; time step %.3g s\n", sim.particles.size(), sim.bonds.size(),
              c.lattice ? " (simple cubic lattice)" : "", sim.time_step());
  settle_free(c, sim);
  if (c.test == CalibrationTest::kTension) place_grips(c, sim, G);
  else place_platens(c, sim, G);
  load(c, sim, G, R, profiles, o);
  if (c.test != CalibrationTest::kTension && R["force_top"].back() == 0 && R["force_base"].back() == 0 &&
      R["broken_ratio_tension"].back() + R["broken_ratio_shear"].back() == 0)
    throw RunFailed(c.file + ": the specimen lost contact with the platens without breaking (it slid or turned out "
                    "between them; nothing written): give the platens friction (test.platen_friction)");
  const Analysis A = analyse(c, sim, G, R, profiles);
  const double secs = seconds_since(t0);
  write_results_folder(dir, o.overwrite, [&](const std::string& tmp) {
    write_records(R, tmp);
    if (c.plots) write_plots(c, G, R, A, tmp);
    write_text_file(tmp + "/summary.json", summary_json(c, G, R, A, sim, secs, threads));
    // the specimen at the end for ParaView: balls (radius) and bonds (bond_state: 0 intact, 1 tension, 2 shear)
    write_bonded_vtp(tmp + "/specimen_final.vtp", sim.particles.position, sim.particles.radius, sim.bonds.pairs(),
                     sim.bonds.failure_codes());
  });
  if (c.test == CalibrationTest::kTension)
    std::printf("tension: tensile strength %.4g MPa at grip strain %.4f; E = %.4g GPa, nu = %.4f (%zu records in [%.2f, %.2f] x peak)%s\n",
                A.peak_stress * 1e-6, A.peak_strain, A.window_records >= 3 ? A.modulus.slope * 1e-9 : NAN,
                A.window_records >= 3 ? A.poisson.slope : NAN, A.window_records, c.modulus_window[0], c.modulus_window[1],
                c.lattice ? (", lattice by hand E = " + std::to_string(A.lattice_modulus * 1e-9) + " GPa, sigma_t = " +
                             std::to_string(A.lattice_tensile_strength * 1e-6) + " MPa").c_str() : "");
  if (c.test == CalibrationTest::kUniaxial)
    std::printf("uniaxial: strength %.4g MPa at platen strain %.4f; E = %.4g GPa, nu = %.4f (%zu records in [%.2f, %.2f] x peak)%s\n",
                A.peak_stress * 1e-6, A.peak_strain, A.window_records >= 3 ? A.modulus.slope * 1e-9 : NAN,
                A.window_records >= 3 ? A.poisson.slope : NAN, A.window_records, c.modulus_window[0], c.modulus_window[1],
                c.lattice ? (", lattice by hand E = " + std::to_string(A.lattice_modulus * 1e-9) + " GPa").c_str() : "");
  if (c.test != CalibrationTest::kBrazilian && A.window_records >= 3 && !A.poisson_elastic())
    std::printf("warning: nu = %.3f is outside the elastic range (-1, 0.5): the lateral strain in [%.2f, %.2f] x peak includes "
                "cracking (poisson_ratio_elastic = false in summary.json); a narrower test.modulus_window gives the elastic value\n",
                A.poisson.slope, c.modulus_window[0], c.modulus_window[1]);
  if (c.test == CalibrationTest::kBrazilian)
    std::printf("Brazilian: peak load %.4g N, 2P/(pi D t) = %.4g MPa; %s (%.0f%% of the broken bonds on the central part of the loaded diameter)\n", A.peak_force,
                A.tensile_strength * 1e-6, A.split ? "a splitting failure" : "NO splitting failure: crushed at its loading points, not a tensile strength",
                100 * A.central_break_share);
  std::printf("results: %s/{records.h5, records.csv, summary.json, *.svg, specimen_final.vtp}\n", dir.c_str());
  return dir;
}

}  // namespace crushlab
