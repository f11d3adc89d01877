#include "crush/single_grain_crush.hpp"
#include "core/random.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>

#include "analysis/fragments.hpp"
#include "io/case_error.hpp"
#include "setup/bond_variation.hpp"
#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "contact/pair_properties.hpp"
#include "contact/hertz_normal.hpp"
#include "setup/run_length.hpp"
#include "crush/crush_checkpoint.hpp"
#include "io/checkpoint_file.hpp"

namespace crushlab {

CrushPlatens crush_platens(const Simulation& sim) {
  return {sim.find_wall("base"), sim.find_wall("top"), sim.find_wall("x_minus"), sim.find_wall("x_plus"),
          sim.find_wall("y_minus"), sim.find_wall("y_plus")};
}

namespace {


Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d to_matrix(const Quaternion& q) {
  Eigen::Matrix3d m;
  const Vec3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < 3; ++k) {
    const Vec3 c = q.rotate(e[k]);
    m.col(k) << c.x, c.y, c.z;
  }
  return m;
}

// Proper Euler angles z-x-z: R = Rz(alpha) Rx(beta) Rz(gamma), beta in [0, pi].
void euler_zxz(const Eigen::Matrix3d& R, double& alpha, double& beta, double& gamma) {
  beta = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  if (std::sin(beta) > 1e-9) {
    alpha = std::atan2(R(0, 2), -R(1, 2));
    gamma = std::atan2(R(2, 0), R(2, 1));
  } else {  // beta = 0 or pi: only alpha +- gamma is defined; put it all in alpha
    alpha = std::atan2(R(1, 0), R(0, 0));
    gamma = 0.0;
  }
}

double compressive_force(const Wall& w) { return -dot(w.force, w.normal); }

Eigen::Matrix3d initial_rotation(const CrushTestResult& r) {
  const Eigen::Matrix3d R = rot_z(r.alpha0) * rot_x(r.beta0);
  return r.gamma0 == 0.0 ? R : Eigen::Matrix3d(R * rot_z(r.gamma0));
}

}  // namespace

std::uint64_t crush_test_seed(std::uint64_t series_seed, long index) {
  return splitmix64(splitmix64(series_seed) ^ static_cast<std::uint64_t>(index));
}

void draw_initial_rotation(InitialRotation kind, Rng& rng, CrushTestResult& r) {
  r.alpha0 = uniform(rng, -M_PI, M_PI);
  if (kind == InitialRotation::kZThenRotatedX) {
    r.beta0 = uniform(rng, -M_PI, M_PI);
  } else {  // the Haar measure in z-x-z Euler angles: density sin(beta0) / (8 pi^2)
    r.beta0 = std::acos(uniform(rng, -1.0, 1.0));
    r.gamma0 = uniform(rng, -M_PI, M_PI);
  }
}

Vec3 initial_load_axis(const CrushTestResult& r) {
  const Eigen::Vector3d a = initial_rotation(r).transpose() * Eigen::Vector3d::UnitZ();
  return {a.x(), a.y(), a.z()};
}

namespace {

// --- 1. random rotation R0 (draw_initial_rotation) about the grain's volume-weighted centroid; the
// lowest micrograin drop_gap above the base. Returns the micrograin centres.
std::vector<Vec3> rotate_grain(const CrushTestSpec& spec, Rng& rng, CrushTestResult& r) {
  const GrainGeometry& g = spec.grain;
  const std::size_t n = g.radii.size();
  draw_initial_rotation(spec.initial_rotation, rng, r);
  const Eigen::Matrix3d R0 = initial_rotation(r);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double vol = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = g.radii[i] * g.radii[i] * g.radii[i];
    centroid += v * Eigen::Vector3d(g.centres[i].x, g.centres[i].y, g.centres[i].z);
    vol += v;
  }
  centroid /= vol;
  std::vector<Vec3> x(n);
  double zmin = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d y = R0 * (Eigen::Vector3d(g.centres[i].x, g.centres[i].y, g.centres[i].z) - centroid);
    x[i] = {y.x(), y.y(), y.z()};
    zmin = std::min(zmin, y.z() - g.radii[i]);
  }
  for (Vec3& p : x) p.z += spec.drop_gap - zmin;
  return x;
}

// Micrograins at x, the grain's bonds with this test's property variation (report §3.4.1-3.4.3),
// the base platen at z = 0, the top platen (and lateral walls) far away, and the grain as one clump.
void set_up_grain_and_platens(const CrushTestSpec& spec, const std::vector<Vec3>& x, std::uint64_t seed, Simulation& sim,
                              CrushTestResult& r) {
  const GrainGeometry& g = spec.grain;
  const std::size_t n = g.radii.size();
  const double D = spec.grain_diameter;
  sim.materials = {spec.material};
  sim.settings.gravity = {0, 0, -spec.gravity};
  sim.settings.local_damping = spec.drop_damping;
  sim.settings.model.wall_law = spec.platen_contact;
  for (std::size_t i = 0; i < n; ++i) sim.particles.add_sphere(x[i], g.radii[i], spec.material.density, 0);
  for (const auto& [i, j] : g.bonds) sim.bonds.add(sim.particles, i, j, spec.bond);
  r.depleted = apply_bond_variation(sim.bonds, spec.variation, seed);
  r.bonds = static_cast<long>(sim.bonds.size());

  auto make_wall = [&](const char* name, Vec3 point, Vec3 normal) {
    Wall w;
    w.name = name;
    w.point = point;
    w.normal = normal;
    w.friction = spec.platen_friction;
    sim.add_wall(w);
  };
  const double far = 10 * D;  // walls not yet in use wait far away
  make_wall("base", {0, 0, 0}, {0, 0, 1});
  make_wall("top", {0, 0, far}, {0, 0, -1});
  if (spec.lateral_walls) {
    make_wall("x_minus", {-far, 0, 0}, {1, 0, 0});
    make_wall("x_plus", {far, 0, 0}, {-1, 0, 0});
    make_wall("y_minus", {0, -far, 0}, {0, 1, 0});
    make_wall("y_plus", {0, far, 0}, {0, -1, 0});
  }
  std::vector<std::uint32_t> members(n);
  for (std::size_t i = 0; i < n; ++i) members[i] = static_cast<std::uint32_t>(i);
  sim.clumps.make_clump(sim.particles, members);
}

// Time step of the rigid clump on Hertzian contacts (engine/time_step_policy.hpp).
double clump_time_step(const CrushTestSpec& spec, double M) {
  const double rmax = *std::max_element(spec.grain.radii.begin(), spec.grain.radii.end());
  // an estimate, not a bound (time_step_policy.hpp): at most the 0.5 it was validated with
  return clump_time_step(spec.material, M, rmax, spec.gravity, std::min(0.5, spec.time_step.safety));
}

// --- 2. drop as a rigid clump under gravity with local damping until at rest; the orientation
// at rest as proper Euler angles and the loading axis in the grain frame.
void drop_as_clump(const CrushTestSpec& spec, Simulation& sim, CrushTestResult& r) {
  const double D = spec.grain_diameter;
  const Quaternion q_init = sim.clumps.orientation[0];
  const WallHandle base = crush_platens(sim).base;
  const double M = sim.clumps.mass[0];
  r.drop_time_step = clump_time_step(spec, M);
  sim.set_time_step(r.drop_time_step, "drop: the clump's Hertz estimate");
  sim.initialize();
  const long chunk = 100;
  const double Mg = M * std::max(spec.gravity, 1e-12);
  while (sim.time() < spec.drop_max_time) {
    sim.run(chunk);
    r.drop_steps += chunk;
    const double speed = norm(sim.clumps.velocity[0]) + norm(sim.clumps.angular_velocity[0]) * 0.5 * D;
    const bool resting = sim.wall(base).contacts > 0 && speed < spec.settle_speed &&
                         norm(sim.clumps.force[0]) < spec.settle_force_ratio * Mg &&
                         norm(sim.clumps.torque[0]) < spec.settle_force_ratio * Mg * 0.5 * D;
    if (resting) {
      r.drop_settled = true;
      break;
    }
  }
  r.drop_time = sim.time();
  const Eigen::Matrix3d R_total = to_matrix(sim.clumps.orientation[0]) * to_matrix(q_init).transpose() * initial_rotation(r);
  euler_zxz(R_total, r.alpha, r.beta, r.gamma);
  const Eigen::Vector3d axis = R_total.transpose() * Eigen::Vector3d::UnitZ();
  r.load_axis_in_grain = {axis.x(), axis.y(), axis.z()};
}

// --- 3. the top platen touching the uppermost micrograin (lateral walls on the extreme ones),
// moving down at the platen velocity. Returns the top platen's height.
double place_platens(const CrushTestSpec& spec, Simulation& sim) {
  const Particles& p = sim.particles;
  double zt = -1e300, xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    zt = std::max(zt, p.position[i].z + p.radius[i]);
    xlo = std::min(xlo, p.position[i].x - p.radius[i]);
    xhi = std::max(xhi, p.position[i].x + p.radius[i]);
    ylo = std::min(ylo, p.position[i].y - p.radius[i]);
    yhi = std::max(yhi, p.position[i].y + p.radius[i]);
  }
  const CrushPlatens P = crush_platens(sim);
  Wall& top = sim.wall(P.top);
  top.point = {0, 0, zt};
  top.velocity = {0, 0, -spec.platen_velocity};
  if (spec.lateral_walls) {
    sim.wall(P.x_minus).point = {xlo, 0, 0};
    sim.wall(P.x_plus).point = {xhi, 0, 0};
    sim.wall(P.y_minus).point = {0, ylo, 0};
    sim.wall(P.y_plus).point = {0, yhi, 0};
  }
  return zt;
}

// --- 4. release at rest into the bonded micrograins. The micrograins of a generated grain overlap
// slightly (generation contact modulus 10 MPa, report §2); with the test's E these overlaps push
// apart and load the bonds at once (locked-in forces, as in PFC); the engine books that strain
// energy at release. Then the compression time step.
void release_grain(const CrushTestSpec& spec, Simulation& sim, CrushTestResult& r) {
  sim.settings.local_damping = spec.local_damping;
  sim.release_clump(0, true);
  apply_time_step_policy(sim, spec.time_step, "compression.time_step");
  r.time_step_min = r.time_step_max = sim.time_step();
}

// One sample of the record at `strain`.
void record_sample(const Simulation& sim, double strain, double D, CrushRecord& s) {
  const double nbonds = std::max(1.0, static_cast<double>(sim.bonds.size()));
  const EnergyLedger e = sim.energy();
  const CrushPlatens P = crush_platens(sim);
  const double ft = compressive_force(sim.wall(P.top)), fb = compressive_force(sim.wall(P.base));
  s.strain.push_back(strain);
  s.displacement.push_back(strain * D);
  s.time.push_back(sim.time());
  s.force_top.push_back(ft);
  s.force_bottom.push_back(fb);
  s.force_difference.push_back(ft > 0 ? (ft - fb) / ft : 0.0);
  const double bt = static_cast<double>(sim.bonds.broken(BondFailure::kTension)) / nbonds;
  const double bs = static_cast<double>(sim.bonds.broken(BondFailure::kShear)) / nbonds;
  s.broken_tension.push_back(bt);
  s.broken_shear.push_back(bs);
  s.broken.push_back(bt + bs);
  s.strain_bonds.push_back(e.strain_bonds);
  s.released_bonds.push_back(e.released_bonds);
  s.strain_contacts.push_back(e.strain_contacts);
  s.kinetic.push_back(e.kinetic());
  s.dissipated_local.push_back(e.dissipated_local);
  s.dissipated_slip.push_back(e.dissipated_slip);
  s.work_top.push_back(sim.wall(P.top).work);
  s.energy_residual.push_back(e.residual());
}

// Early stop only after a fracture, as the validity judge sees it on the record so far: an
// asperity breaking off also drops the force, but the grain is still whole and its main peak is
// to come; bonds that break on release under the locked-in overlap forces (depleted bonds) are
// not a fracture; and the first touch is not a peak (>= 2 samples). (f below stop_below_peak x
// peak is past the drop: the case requires stop_below_peak <= 1 - min_drop.)
bool fractured_and_unloaded(const CrushTestSpec& spec, const CrushTestResult& r, double f) {
  if (!(spec.stop_below_peak > 0 && f < spec.stop_below_peak * r.peak_force && r.peak_strain >= 2 * spec.sample_strain))
    return false;
  const CrushRecord& s = r.record;
  const CrushCurveJudgement so_far =
      judge_crush_curve(s.strain, s.force_top, s.broken, spec.min_drop, spec.min_broken, spec.min_break_jump);
  return so_far.drop_end >= 0 && so_far.broken_at_drop >= spec.min_broken;
}

// The volume-weighted centre of the micrograins.
Vec3 grain_centroid(const Simulation& sim) {
  const Particles& p = sim.particles;
  Vec3 m;
  double v = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double vi = p.radius[i] * p.radius[i] * p.radius[i];
    m += vi * p.position[i];
    v += vi;
  }
  return m / v;
}

// The base (wall 0) and top (wall 1) contacts now, relative to the centroid m (the caller's: at
// the peak, the one of the last sample, at most sample_strain x D of platen travel old, so that
// a step that raises the peak costs only the platens' contact lists, not a pass over the grain).
void capture_platen_contacts(const Simulation& sim, double strain, const Vec3& m, PlatenContacts& c) {
  c.clear();
  const Particles& p = sim.particles;
  const CrushPlatens P = crush_platens(sim);
  const Simulation::WallContactList w = sim.wall_contact_list();
  for (std::size_t k = 0; k < w.wall.size(); ++k) {
    if (w.wall[k] != P.base && w.wall[k] != P.top) continue;
    c.wall.push_back(w.wall[k] == P.top ? 1 : 0);
    c.centre.push_back(p.position[w.particle[k]] - m);
    c.point.push_back(w.point[k] - m);
    c.force.push_back(w.force_on_particle[k]);
    c.radius.push_back(p.radius[w.particle[k]]);
  }
  c.force_top = compressive_force(sim.wall(P.top));
  c.strain = strain;
}

// The per-bond break record of a test (results.h5 /tests/test_NNNN/bonds/): each bond's midpoint
// distance from the nearer platen at the start of the compression over D, and its break strain:
// -1 for a bond already broken by the release, NaN while intact.
void start_bond_record(const Simulation& sim, const Wall& top, const Wall& base, double D, CrushTestResult& r) {
  const BondStore& bonds = sim.bonds;
  r.bond_break_strain.assign(bonds.size(), std::numeric_limits<double>::quiet_NaN());
  r.bond_platen_distance.resize(bonds.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const double z = 0.5 * (sim.particles.position[bonds.first[b]].z + sim.particles.position[bonds.second[b]].z);
    r.bond_platen_distance[b] = std::min(z - base.point.z, top.point.z - z) / D;
    if (bonds.failure[b] != BondFailure::kIntact) r.bond_break_strain[b] = -1.0;
  }
}

// At a sample: the bonds broken since the last sample get this sample's strain.
void note_new_breaks(const BondStore& bonds, double strain, CrushTestResult& r) {
  for (std::size_t b = 0; b < bonds.size(); ++b)
    if (bonds.failure[b] != BondFailure::kIntact && std::isnan(r.bond_break_strain[b])) r.bond_break_strain[b] = strain;
}

// Of the sampled platen contacts up to the peak, those whose top force is nearest half the peak.
PlatenContacts contacts_nearest_half_peak(const std::vector<PlatenContacts>& sampled, const CrushTestResult& r) {
  PlatenContacts out;
  double best = 1e300;
  for (const PlatenContacts& c : sampled)
    if (c.strain <= r.peak_strain && std::abs(c.force_top - 0.5 * r.peak_force) < best) {
      best = std::abs(c.force_top - 0.5 * r.peak_force);
      out = c;
    }
  return out;
}

// The compression's own variables (besides the simulation and the result so far): what a test in
// progress keeps with its state (CrushTestCheckpoint).
struct Compression {
  double z_top0 = 0;       // the top platen's height at the start (strain 0)
  double next_sample = 0;  // strain of the next record sample
  long steps = 0;
  Vec3 centroid;           // the grain's centroid at the last sample (the frame of the platen contacts)
  // the sampled contacts before the current peak whose force is nearest half of it so far
  // candidates: one per sample below the running peak (a later, higher peak re-chooses among them)
  std::vector<PlatenContacts> before_peak;
  double seconds_before = 0;  // wall-clock time of the test before this run (a resumed test)
  bool unsaved = false;       // a write of the state in progress failed: no more tries
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now(), saved = started;  // this run

  // `samples`: the record's length, one candidate per sample (read before the file's hash is
  // checked: a damaged count must not allocate)
  template <class IO>
  void visit(IO& io, std::size_t samples) {
    io(z_top0), io(next_sample), io(steps), io(centroid), io(seconds_before);
    std::uint64_t n = before_peak.size();
    io(n);
    if (n != samples) throw std::runtime_error("a test in progress with " + std::to_string(n) + " platen contacts for " +
                                               std::to_string(samples) + " samples");
    before_peak.resize(n);
    for (PlatenContacts& c : before_peak) c.visit(io);
  }
  double seconds() const { return seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); }
};

const char kInProgressMagic[8] = {'C', 'R', 'U', 'S', 'H', 'I', 'P', '1'};

void write_test_in_progress(const std::string& path, Simulation& sim, CrushTestResult& r, Compression& c) {
  Compression kept = c;  // with the time so far
  kept.seconds_before = c.seconds();
  write_checkpoint_file(path, kInProgressMagic, [&](BinaryOut& o) {
    sim.visit_state(o);
    visit_test_result(o, r);
    kept.visit(o, r.record.strain.size());
  });
  c.saved = std::chrono::steady_clock::now();
}

// Test `index` (seed `seed`) of `spec` in progress from `path`, if a sound file of that test is there.
bool resume_test_in_progress(const std::string& path, const CrushTestSpec& spec, long index, std::uint64_t seed, Simulation& sim,
                             CrushTestResult& r, Compression& c) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return false;
  try {
    read_checkpoint_file(path, kInProgressMagic, "crushlab crushing test in progress", [&](BinaryIn& i) {
      sim.visit_state(i);
      visit_test_result(i, r);
      c.visit(i, r.record.strain.size());
    }, "");
    if (r.index != index || r.seed != seed)
      throw std::runtime_error(path + ": holds test " + std::to_string(r.index) + " (seed " + std::to_string(r.seed) +
                               "), not test " + std::to_string(index));
    if (r.micrograins != static_cast<long>(spec.grain.radii.size()) || r.bonds != static_cast<long>(spec.grain.bonds.size()))
      throw std::runtime_error(path + ": holds a grain of " + std::to_string(r.micrograins) + " micrograins and " +
                               std::to_string(r.bonds) + " bonds, not the case's grain");
    sim.restored();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "note: %s; running that test from its start\n", e.what());
    sim = Simulation();
    r = CrushTestResult();
    c = Compression();
    return false;
  }
  c.started = c.saved = std::chrono::steady_clock::now();
  return true;
}

// --- 5. compression at constant platen velocity to max_strain (strain = platen displacement /
// D_macro), the peak tracked every step, the record every sample_strain, the time step
// re-checked every 1000 steps; stops early after a fracture when asked. start_compression sets
// up what compress continues (also from a test in progress).
void start_compression(const CrushTestSpec& spec, Simulation& sim, double z_top0, CrushTestResult& r, Compression& c) {
  c.z_top0 = z_top0;
  c.centroid = grain_centroid(sim);
  start_bond_record(sim, sim.wall(crush_platens(sim).top), sim.wall(crush_platens(sim).base), spec.grain_diameter, r);
}

void compress(const CrushTestSpec& spec, Simulation& sim, Compression& c, CrushTestResult& r, const CrushSampleObserver& observe,
              const CrushTestCheckpoint* checkpoint) {
  const double D = spec.grain_diameter;
  PlatenContacts now;
  const Wall& top = sim.wall(crush_platens(sim).top);
  while (true) {
    const double strain = (c.z_top0 - top.point.z) / D;
    const double f = compressive_force(top);
    if (f > r.peak_force) {
      r.peak_force = f;
      r.peak_strain = strain;
      capture_platen_contacts(sim, strain, c.centroid, r.contacts_at_peak);
    }
    bool sampled = false;
    if (strain >= c.next_sample - 1e-12 * spec.sample_strain) {
      if (const std::string bad = sim.first_non_finite(); !bad.empty())
        throw std::runtime_error("non-finite " + bad + " during the compression");
      record_sample(sim, strain, D, r.record);
      note_new_breaks(sim.bonds, strain, r);
      c.centroid = grain_centroid(sim);
      capture_platen_contacts(sim, strain, c.centroid, now);
      c.before_peak.push_back(now);
      c.next_sample += spec.sample_strain;
      sampled = true;
      if (observe && observe(sim, strain, c.centroid)) break;
    }
    if (strain >= spec.max_strain) break;
    if (sampled && fractured_and_unloaded(spec, r, f)) break;
    sim.step();
    ++c.steps;
    if (c.steps % 1000 == 0) {
      apply_time_step_policy(sim, spec.time_step, "compression.time_step");
      r.time_step_min = std::min(r.time_step_min, sim.time_step());
      r.time_step_max = std::max(r.time_step_max, sim.time_step());
    }
    // a test in progress is kept between two steps, where the loop starts again on resume; a write
    // that fails (a full disk) is told once and the test goes on (its finished checkpoint then fails)
    if (checkpoint && sampled && !c.unsaved &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - c.saved).count() >= checkpoint->seconds) {
      try {
        write_test_in_progress(checkpoint->path, sim, r, c);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "note: test %ld: its state in progress cannot be kept (%s); it goes on without\n", r.index, e.what());
        c.unsaved = true;
      }
    }
  }
  r.steps = c.steps;
  r.contacts_at_half_peak = contacts_nearest_half_peak(c.before_peak, r);
}

// --- 6. validity judged from the curves (crush_validity.hpp); fragments over the intact bonds;
// the final state in grain-file order.
void judge_and_find_fragments(const CrushTestSpec& spec, const Simulation& sim, CrushTestResult& r) {
  const CrushRecord& s = r.record;
  r.strength = r.peak_force / (spec.grain_diameter * spec.grain_diameter);
  r.broken_tension = sim.bonds.broken(BondFailure::kTension);
  r.broken_shear = sim.bonds.broken(BondFailure::kShear);
  r.energy_relative_error = sim.energy().relative_error();
  r.judgement = judge_crush_curve(s.strain, s.force_top, s.broken, spec.min_drop, spec.min_broken, spec.min_break_jump);
  const Fragments fr = find_fragments(sim.particles.size(), sim.bonds);
  r.final_position = sim.particles.position;  // never sorted here: grain-file order
  r.bond_state = sim.bonds.failure_codes();
  r.fragment_sizes = fr.size;
  std::sort(r.fragment_sizes.begin(), r.fragment_sizes.end(), std::greater<>());
}

}  // namespace

CrushTestResult run_crushing_test(const CrushTestSpec& spec, long index, std::uint64_t seed, const CrushSampleObserver& observe,
                                  const CrushTestCheckpoint* checkpoint) {
  CrushTestResult r;
  Simulation sim;
  Compression c;
  if (!checkpoint || !resume_test_in_progress(checkpoint->path, spec, index, seed, sim, r, c)) {
    r.index = index;
    r.seed = seed;
    r.micrograins = static_cast<long>(spec.grain.radii.size());
    Rng rng(seed);
    set_up_grain_and_platens(spec, rotate_grain(spec, rng, r), seed, sim, r);
    drop_as_clump(spec, sim, r);
    const double z_top0 = place_platens(spec, sim);
    release_grain(spec, sim, r);
    start_compression(spec, sim, z_top0, r, c);
  }
  compress(spec, sim, c, r, observe, checkpoint);
  judge_and_find_fragments(spec, sim, r);
  const double n = static_cast<double>(spec.grain.radii.size());
  r.particle_steps = n * r.drop_steps + n * r.steps;
  r.wall_seconds = c.seconds();
  return r;
}

namespace {
// Test 0 of a series set up as at its drop (grain rotated, clump, platens placed); returns the
// drop's step.
double set_up_test0(const CrushTestSpec& spec, std::uint64_t series_seed, Simulation& sim, CrushTestResult& r) {
  const std::uint64_t seed = crush_test_seed(series_seed, 0);
  Rng rng(seed);
  set_up_grain_and_platens(spec, rotate_grain(spec, rng, r), seed, sim, r);
  const double dt_drop = clump_time_step(spec, sim.clumps.mass[0]);
  sim.set_time_step(dt_drop, "drop: the clump's Hertz estimate");
  sim.initialize();
  place_platens(spec, sim);
  return dt_drop;
}

// Releases the set-up test 0 between its platens; returns the compression step.
double release_test0(const CrushTestSpec& spec, Simulation& sim, CrushTestResult& r, const std::string& file) {
  try {
    release_grain(spec, sim, r);
  } catch (const TimeStepError& e) {
    throw CaseError(file + ": [compression] " + e.what());
  }
  return sim.time_step();
}
}  // namespace

double release_time_step(const CrushTestSpec& spec, std::uint64_t series_seed, const std::string& file) {
  Simulation sim;
  CrushTestResult r;
  set_up_test0(spec, series_seed, sim, r);
  return release_test0(spec, sim, r, file);
}

// Before a series starts (crushlab check and crush): the test of the case on test 0's set-up must
// be able to end. The drop lasts at most drop.max_time at the clump's step, the compression
// max_strain x D / platen_velocity at the compression step of the released grain between its
// platens (the automatic step is re-estimated during the run; this is its value at release, the
// platens moving). Either above kMaxSteps (1e9: ~3 h of a 365-micrograin grain at 1e8
// particle-steps/s) is refused naming the keys; a fixed step above the critical estimate is
// refused as the test itself would refuse it.
void check_crushing_test_length(const CrushTestSpec& spec, std::uint64_t series_seed, const std::string& file) {
  const auto g = short_number;
  Simulation sim;
  CrushTestResult r;
  const double drop_dt = set_up_test0(spec, series_seed, sim, r);
  check_run_steps(file, "[drop] max_time = " + g(spec.drop_max_time) + " s", spec.drop_max_time / drop_dt, drop_dt,
                  "of the clump", "max_time <= " + g(kMaxRunSteps * drop_dt) + " s");
  const double dt = release_test0(spec, sim, r, file);
  const double travel = spec.max_strain * spec.grain_diameter;
  check_run_steps(file, "[compression] platen_velocity = " + g(spec.platen_velocity) + " m/s",
                  travel / (spec.platen_velocity * dt), dt, "(compression.time_step) to max_strain x D = " + g(travel) + " m",
                  "platen_velocity >= " + g(travel / (kMaxRunSteps * dt)) +
                      " m/s at this time step, or a larger time_step / smaller max_strain");
}

}  // namespace crushlab
