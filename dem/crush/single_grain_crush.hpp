// One single-grain crushing test (report §3.1), from a grain file and a seed:
//  1. random rotation of the grain: alpha0 about z, then beta0 about the rotated x axis
//     (R0 = Rz(alpha0) Rx(beta0), intrinsic z-x'), both uniform in [-pi, pi] (the report's; or a
//     uniform rotation, drop.initial_rotation = "uniform": crush_case.hpp InitialRotation);
//  2. drop onto the frictional/frictionless base platen (z = 0) as one rigid clump under
//     gravity with local damping, until at rest; the final orientation is reported as the
//     proper Euler angles of R = Rz(alpha) Rx(beta) Rz(gamma) (beta in [0, pi]; with gamma = 0
//     this is the report's two-angle form), and the loading axis in the grain's own frame;
//  3. the top platen is placed touching the uppermost micrograin (lateral walls too, if asked);
//  4. the clump is released into its bonded micrograins (velocities zeroed) and compressed at a
//     constant platen velocity to the maximum strain (strain = platen displacement / D_macro),
//     with the time step from the stability estimate (or a fixed one);
//  5. recorded against strain: top and bottom platen forces, (F_top - F_bottom)/F_top, broken-
//     bond ratios (tension, shear), energies; the peak force is tracked every step;
//  6. validity judged automatically (analysis/crush_validity.hpp); fragments over intact bonds;
//     the platen contacts at the peak and at half of it (PlatenContacts) for the bridge.
// Each test is independent and deterministic: the same spec and seed give the same numbers,
// whichever worker runs it.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "crush/crush_validity.hpp"
#include "core/random.hpp"
#include "core/vec3.hpp"
#include "crush/crush_case.hpp"

namespace crushlab {

// The record of one test against strain (sampled every sample_strain).
struct CrushRecord {
  std::vector<double> strain, displacement, time, force_top, force_bottom, force_difference;
  std::vector<double> broken_tension, broken_shear, broken;  // ratios of all bonds [-]
  std::vector<double> strain_bonds, released_bonds, strain_contacts, kinetic, dissipated_local,
      dissipated_slip, work_top, energy_residual;  // [J]
};

// The platen contacts of a test at one moment (for the DEM <-> FEM bridge: each becomes a contact
// load on a sphere of D_macro). Positions relative to the grain's centroid (the volume-weighted
// centre of its micrograins at that moment), world frame.
struct PlatenContacts {
  double force_top = 0, strain = 0;   // F_top [N], strain at that moment
  std::vector<std::int64_t> wall;     // 0 base, 1 top
  std::vector<Vec3> centre, point;    // micrograin centre, contact point [m]
  std::vector<Vec3> force;            // force of the platen on the micrograin [N]
  std::vector<double> radius;         // micrograin radius [m]
  void clear() { wall.clear(), centre.clear(), point.clear(), force.clear(), radius.clear(); }
  template <class IO>
  void visit(IO& io) {  // every field, for the checkpoints (crush_checkpoint.cpp, a test in progress)
    io(force_top), io(strain), io(wall), io(centre), io(point), io(force), io(radius);
  }
};

struct CrushTestResult {
  long index = 0;
  std::uint64_t seed = 0;
  double alpha0 = 0, beta0 = 0, gamma0 = 0; // initial rotation Rz(alpha0) Rx(beta0) Rz(gamma0) [rad] (gamma0 = 0 but for "uniform")
  double alpha = 0, beta = 0, gamma = 0;    // at rest on the platen [rad]
  Vec3 load_axis_in_grain;                  // world z in the grain file's frame (unit)
  bool drop_settled = false;
  double drop_time = 0;                     // simulated [s]
  long drop_steps = 0;
  double drop_time_step = 0;
  double peak_force = 0, peak_strain = 0;   // exact per-step maximum of F_top [N], [-]
  double strength = 0;                      // Jaeger sigma = F / D^2 [Pa] (report Eq. 1)
  CrushCurveJudgement judgement;
  long bonds = 0, broken_tension = 0, broken_shear = 0, depleted = 0;
  std::vector<std::uint32_t> fragment_sizes;  // descending
  long micrograins = 0;
  long steps = 0;                           // compression steps
  double time_step_min = 0, time_step_max = 0;
  double energy_relative_error = 0;
  double wall_seconds = 0;
  double particle_steps = 0;                // drop + compression
  std::vector<Vec3> final_position;         // micrograins at the end (grain-file order)
  std::vector<std::uint8_t> bond_state;     // per bond at the end: 0 intact, 1 tension, 2 shear
  // Where the breakage starts (issue 29 item 1), per bond in grain-file order: the strain of the
  // sample at which it was first seen broken (-1: broken before the platen moved, by the release;
  // NaN: intact at the end), and the distance of its midpoint from the nearer platen at the start
  // of the compression, over D_macro (0 at a platen, 0.5 at mid-height).
  std::vector<double> bond_break_strain, bond_platen_distance;
  std::string error;                        // non-empty: the test could not be run
  CrushRecord record;
  // platen contacts at the exact peak, and at the sample before it nearest half of the peak force
  PlatenContacts contacts_at_peak, contacts_at_half_peak;
};

// Step 1: the initial rotation's angles of test r (alpha0, beta0, gamma0), drawn from rng as `kind`
// says (crush_case.hpp InitialRotation), and the loading axis (world z) they put in the grain
// file's frame, R0^T e_z (before the drop rolls the grain).
void draw_initial_rotation(InitialRotation kind, Rng& rng, CrushTestResult& r);
Vec3 initial_load_axis(const CrushTestResult& r);

// Seed of test `index` in a series with seed `series_seed` (SplitMix64 of both).
std::uint64_t crush_test_seed(std::uint64_t series_seed, long index);

class Simulation;

// Called at every record sample of the compression, after the sample is taken, with the strain and
// the grain's centroid of that sample (the frame of PlatenContacts). Returning true ends the test
// there (its result then holds the record so far). The bridge replays a test this way to read the
// micrograin stresses at the sample of its half-peak contacts.
using CrushSampleObserver = std::function<bool(const Simulation& sim, double strain, const Vec3& centroid)>;
// The platens of a crushing test's simulation, found by name: "base", "top" and, with lateral
// walls, "x_minus", "x_plus", "y_minus", "y_plus" (invalid handles without them).
struct CrushPlatens {
  WallHandle base, top, x_minus, x_plus, y_minus, y_plus;
};
CrushPlatens crush_platens(const Simulation& sim);

// A test in progress kept on disk, so that a long test that is killed resumes where it was and not
// from its start: every `seconds` of wall-clock time (checked at the record samples) its whole
// state — the simulation, the result so far, the compression's own variables — is written to
// `path` (temporary file + rename); a test started while a sound file for it is at `path` continues
// from it, bit-identically to a run that never stopped. A file that is damaged or of another test
// is noted and the test starts afresh. The caller removes the file once the test is finished.
// seconds = infinity: a state in progress is resumed from but none is written.
struct CrushTestCheckpoint {
  std::string path;
  double seconds = 600;
};

CrushTestResult run_crushing_test(const CrushTestSpec& spec, long index, std::uint64_t seed,
                                  const CrushSampleObserver& observe = nullptr, const CrushTestCheckpoint* checkpoint = nullptr);

// The compression time step of the series' test 0 at its release between the platens (the
// automatic step, re-estimated during the run, or the fixed one). A fixed step above the critical
// estimate is a CaseError naming `file`.
double release_time_step(const CrushTestSpec& spec, std::uint64_t series_seed, const std::string& file);

// Refuses (CaseError naming the file and key) a case whose drop or compression would take more
// than 1e9 steps, or whose fixed compression step exceeds the critical estimate, on the set-up of
// test 0 of a series with seed series_seed.
void check_crushing_test_length(const CrushTestSpec& spec, std::uint64_t series_seed, const std::string& file);

}  // namespace crushlab
