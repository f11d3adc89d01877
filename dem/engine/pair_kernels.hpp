// The engine's two hot loops as kernels over ranges of pairs and bonds: the ball-ball contact law
// (contact/contact_model.hpp's evaluate_contact) and the parallel-bond law
// (bonds/parallel_bond.hpp's evaluate_parallel_bond) applied to every listed pair / bond.
//
// Two implementations of each, which must agree (tests/test_simd_kernels.cpp):
//   *_reference  one pair / bond at a time, calling the law functions themselves — the reference;
//   *_simd       4 pairs / bonds at a time with Google Highway (pair_kernels_simd.cpp), on the
//                widest SIMD target the CPU has, chosen at run time (AVX-512, AVX2, SSE4, ...).
// The SIMD kernels perform, lane by lane, the same IEEE operations in the same order as the
// reference (the engine is compiled with -ffp-contract=off: no fused multiply-adds anywhere, so
// reading the two sources side by side is enough to compare them). Their forces, histories and
// failure decisions are therefore the reference's, bit for bit, on every SIMD target; only the
// energy sums of a block are added in another order (eight lane sums, then the lanes in order).
//
// Options the SIMD pair kernel does not cover run through the reference (the caller asks
// simd_covers()): friction_limit = "total".
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bonds/parallel_bond.hpp"
#include "contact/contact_history.hpp"
#include "contact/contact_model.hpp"
#include "core/vec3.hpp"

namespace crushlab {

// What the per-particle gather reads of a pair, in one cache line: force on the first ball,
// n x force, the lever arms of the two balls.
struct alignas(64) PairLoad {
  Vec3 force, torque_dir;
  double arm_first = 0, arm_second = 0;
};

// A ball as the SIMD kernels read it: three 32-byte rows (x y z r | vx vy vz 1/m | wx wy wz m), so
// that four balls' data are twelve vector loads and three 4x4 transposes (no gathers).
struct alignas(32) ParticleRecord {
  double x, y, z, r, vx, vy, vz, inv_m, wx, wy, wz, m;
};
// records[i] for i in [begin, end) from the particle arrays (call after the particles moved).
void pack_records(const Vec3* position, const Vec3* velocity, const Vec3* angular_velocity, const double* radius,
                  const double* inv_mass, const double* mass, std::size_t begin, std::size_t end, ParticleRecord* records);

// Everything the pair kernel reads and writes; arrays indexed by particle or by pair.
struct PairKernelData {
  ContactModel model;
  double dt = 0;
  // particles
  const Vec3* position = nullptr;
  const Vec3* velocity = nullptr;
  const Vec3* angular_velocity = nullptr;
  const double* radius = nullptr;
  const double* mass = nullptr;
  const double* inv_mass = nullptr;
  const ParticleRecord* records = nullptr;  // the same, packed (SIMD kernel)
  // pairs
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const std::int32_t* type = nullptr;  // index into props (material pair), -1: never in contact (one clump)
  const PairProperties* props = nullptr;
  ContactHistory* history = nullptr;
  PairLoad* load = nullptr;
  double* fn = nullptr;  // normal force after damping and clamp [N]
  double* kn = nullptr;  // tangent stiffnesses [N/m]; 0 marks a pair apart
  double* ks = nullptr;
  std::uint8_t* live = nullptr;  // 0: results and history known to be zero (apart and cleared)
};

// Energy sums of a range of pairs.
struct PairSums {
  double slip = 0, viscous = 0, stiffness = 0;
};
// The same in four lanes: pair k of a range starting at `begin` adds to lane (k - begin) % 4, and
// the lanes are added in order at the end — the SIMD kernel's order, so that the reference, the
// SIMD kernel and every SIMD target give the same sums.
constexpr std::size_t kSumLanes = 4;
struct PairLaneSums {
  double slip[kSumLanes] = {}, viscous[kSumLanes] = {}, stiffness[kSumLanes] = {};
  PairSums total() const;
};
// The reference's loop over [begin, end), adding to lane (k - lane0) % 4 (for the SIMD kernel's remainder).
void accumulate_pairs_reference(const PairKernelData& a, std::size_t lane0, std::size_t begin, std::size_t end,
                                PairLaneSums& sums);

// Pairs [begin, end) one at a time with evaluate_contact.
PairSums evaluate_pairs_reference(const PairKernelData& a, std::size_t begin, std::size_t end);
// Pairs [begin, end) four at a time (a remainder of fewer than four through the reference).
PairSums evaluate_pairs_simd(const PairKernelData& a, std::size_t begin, std::size_t end);
// Whether evaluate_pairs_simd handles this model (else it runs the reference).
bool simd_covers(const ContactModel& m);

// Everything the bond kernel reads and writes; arrays indexed by particle or by bond.
struct BondKernelData {
  double dt = 0;
  const Vec3* position = nullptr;
  const Vec3* velocity = nullptr;
  const Vec3* angular_velocity = nullptr;
  const double* radius = nullptr;
  const ParticleRecord* records = nullptr;  // the same, packed (SIMD kernel)
  const std::int32_t* clump_of = nullptr;  // per particle, -1: free; a bond inside one clump carries nothing
  const std::uint32_t* first = nullptr;
  const std::uint32_t* second = nullptr;
  const double* bond_radius = nullptr;
  const double* kn = nullptr;
  const double* ks = nullptr;
  const double* sigma_c = nullptr;
  const double* tau_c = nullptr;
  BondState* state = nullptr;
  BondFailure* failure = nullptr;
  Vec3* force = nullptr;          // on the first ball
  Vec3* torque_first = nullptr;
  Vec3* torque_second = nullptr;
  double* break_energy = nullptr;  // >= 0: broke in this step (energy released), else -1
};

// What a range of bonds did: some bond carried a load, some broke.
struct BondRangeFlags {
  bool loaded = false, broke = false;
};

BondRangeFlags evaluate_bonds_reference(const BondKernelData& a, std::size_t begin, std::size_t end);
BondRangeFlags evaluate_bonds_simd(const BondKernelData& a, std::size_t begin, std::size_t end);

// The half kick with local damping (Simulation::half_kick; docs/physics.md §3) over particles
// [begin, end), begin a multiple of 4: v += h (F + F_d) / m, w += h (T + T_d) / I with
// F_d = -alpha |F| sign(v) per degree of freedom. Returns the energy the damping dissipated. Both
// versions add the dissipation in the same twelve lanes (the degrees of freedom of four balls)
// and then the lanes in order, so that they agree to the bit.
struct KickData {
  double h = 0, alpha = 0;  // dt / 2, local damping
  double* velocity = nullptr;          // 3 per particle
  double* angular_velocity = nullptr;  // 3 per particle
  const double* force = nullptr;
  const double* torque = nullptr;
  const double* inv_mass = nullptr;
  const double* inv_inertia = nullptr;
};
double kick_reference(const KickData& k, std::size_t begin, std::size_t end);
double kick_simd(const KickData& k, std::size_t begin, std::size_t end);

// The SIMD target the *_simd kernels dispatch to in this process, e.g. "AVX3" (AVX-512), "AVX2".
const char* simd_target_name();
// For tests: the targets the kernels were compiled for that this CPU can run (Highway target bits,
// best first), and a way to make the kernels use one of them (0: back to the best).
std::vector<std::int64_t> simd_targets();
void use_simd_target(std::int64_t target);

}  // namespace crushlab
