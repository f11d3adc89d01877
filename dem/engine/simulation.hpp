// Simulation: the DEM engine — particles, walls, contacts and the time loop.
//
// One step (velocity Verlet = explicit central differences with synchronised velocities):
//   1. half kick   v += dt/2 (F + F_d)/m,  w += dt/2 (T + T_d)/I   (F_d: local damping)
//   2. drift       x += dt v; walls move with their velocity
//   3. neighbour list rebuilt if some ball or wall moved more than skin/2
//   4. forces      gravity + ball-ball contacts + ball-wall contacts at the new positions,
//                  with relative velocities at mid-step (the displacement increment is v dt)
//   5. half kick   as 1.
// Local (Cundall) damping per degree of freedom (PFC3D; docs/physics.md §3): F_d = -alpha |F| sign(v).
//
// Determinism: ball-ball forces are computed per pair into pair arrays (parallel, no races) and
// then gathered per particle in the canonical pair order; all reductions use fixed-size blocks.
// The numbers are bit-identical for any number of threads.
#pragma once
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bonds/bond_store.hpp"
#include "clumps/clump_store.hpp"
#include "contact/contact_model.hpp"
#include "contact/pair_properties.hpp"
#include "core/material.hpp"
#include "core/particles.hpp"
#include "engine/energy_ledger.hpp"
#include "engine/pair_kernels.hpp"
#include "neighbor/neighbor_list.hpp"
#include "walls/wall.hpp"

namespace crushlab {

struct SimulationSettings {
  ContactModel model;
  Vec3 gravity;                // [m/s^2]
  double local_damping = 0.0;  // alpha in [0, 1)
  double time_step = 0.0;      // [s]
  double skin = 0.0;           // Verlet skin [m]; 0 picks 0.1 * largest radius
};

struct TimeStepEstimate {
  // min(stability, rayleigh) [s]: a fixed time step above it is refused
  double critical = 0.0;
  // 2/omega_max from the block-Gershgorin bound on the current contact and bond stiffnesses
  // (Simulation::critical_time_step; a lower bound of the true stability limit) [s]
  double stability = std::numeric_limits<double>::infinity();
  // Hertz materials: the smallest Rayleigh step pi R sqrt(rho/G)/(0.1631 nu + 0.8766) [s]
  double rayleigh = std::numeric_limits<double>::infinity();
  long limiting_particle = -1; // internal index of the ball that sets it
  bool from_contacts = false;  // true: set by contact stiffnesses, false: by the Rayleigh bound (linear law: the springs' bound)
  bool hertz = true;           // the normal law is Hertz (names the bound in describe())
  // Shortest estimated collision duration at the current speeds (Simulation::impact_duration),
  // infinite when nothing moves [s].
  double impact_duration = 0.0;
  std::string describe(const Particles& p) const;
};

struct EquilibriumMeasures {
  double max_unbalanced = 0, mean_unbalanced = 0;  // |sum of forces| per free ball [N]
  double max_contact = 0, mean_contact = 0;        // normal contact force over contacts [N]
  long contacts = 0;
  double max_ratio() const { return max_contact > 0 ? max_unbalanced / max_contact : 0.0; }
  double mean_ratio() const { return mean_contact > 0 ? mean_unbalanced / mean_contact : 0.0; }
};

// The SIMD target the pair and bond kernels run on in this process (provenance of results).
const char* kernel_simd_target();

class Simulation {
 public:
  Particles particles;
  std::vector<Material> materials;
  std::vector<Wall> walls;
  BondStore bonds;  // parallel bonds (may be empty)
  ClumpStore clumps;  // rigid bodies of member balls (may be empty)
  SimulationSettings settings;

  // Reorders the particles along a space-filling order of cells (before initialize()), so that
  // neighbours are close in memory. Particles::id keeps the original index.
  void sort_spatially();
  // Validates the set-up, builds pair tables and the neighbour list and the initial forces.
  void initialize();
  void step();
  // Rebuilds the contact lists now: call after changing radii or positions by hand.
  void refresh_contacts() { rebuild_contact_lists(); }
  // Number of ball-ball contacts of each particle at the last force evaluation.
  std::vector<int> contact_counts() const;
  // Releases clump c into free (bonded) balls and re-evaluates all contacts at once. Pairs of
  // former members that overlap start to push with their full elastic force (a clump ignores
  // them; PFC does the same); the strain energy that appears, and with stop_motion = true the
  // kinetic energy removed by setting the clump at rest, are booked in the ledger's "initial".
  void release_clump(std::size_t c, bool stop_motion);
  // Changes the time step between steps (automatic mode re-estimates it as stiffnesses grow).
  void set_time_step(double dt);
  void run(long steps) { for (long s = 0; s < steps; ++s) step(); }

  double time() const { return time_; }
  long step_count() const { return steps_; }
  // Energy ledger; kinetic energy is evaluated from the current velocities.
  EnergyLedger energy() const;
  const NeighborList& neighbors() const { return neighbors_; }

  // Critical time step from the current tangent stiffnesses (docs/physics.md §3).
  TimeStepEstimate critical_time_step() const;
  // Shortest collision duration the current motion can produce (docs/physics.md §5): for each
  // ball against an equal ball (approach speed 2 v_max) and against a wall (v_max + |v_wall|),
  // Hertz t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), linear t_c = pi sqrt(m*/k_n); v_max the
  // largest particle speed. Infinite when nothing moves.
  double impact_duration() const;
  // Inertia (density) scaling, for quasi-static runs at a time step above the critical one:
  // particle i's inertial mass and moment of inertia are factor[i] (>= 1) times the true ones;
  // gravity keeps the true mass (the weight is unchanged), the kinetic energy uses the inertial
  // masses (the ledger still closes). Empty: no scaling. Call between steps; free balls only.
  void set_inertia_scaling(const std::vector<double>& factor);
  const std::vector<double>& inertia_scaling() const { return inertia_factor_; }
  // The smallest factors that make every ball stable at dt with the given safety, from its
  // current contact and bond stiffnesses: f_i = max(1, k_i (dt / safety)^2 / m_i) (translation
  // and rotation alike), and for Hertz contacts at least (dt / (safety dt_R))^2 with dt_R the
  // Rayleigh step of the ball, so that a ball without contacts survives its next impact.
  std::vector<double> inertia_factors_for(double dt, double safety) const;
  EquilibriumMeasures equilibrium() const;
  // "" if every particle and wall quantity is finite, else the first bad one: quantity,
  // particle (user id), step and time. Checked by the protocols at their sample times.
  std::string first_non_finite() const;

  // Normal force (after damping and clamp) and overlap of the ball-ball pair (i, j), 0 if apart.
  struct PairState { double normal_force = 0, overlap = 0; Vec3 force_on_first; };
  PairState pair_state(std::uint32_t i, std::uint32_t j) const;
  long ball_ball_contacts() const;
  // The ball-ball contacts at the last force evaluation (internal indices, first < second):
  // total force on the first ball, contact point (mid-overlap on the line of centres), overlap.
  struct ContactList {
    std::vector<std::uint32_t> first, second;
    std::vector<Vec3> force_on_first, point;
    std::vector<double> overlap;
  };
  ContactList ball_ball_contact_list() const;
  // The ball-wall contacts: wall index, particle (internal index), force of the wall on the
  // ball, contact point on the wall plane, overlap.
  struct WallContactList {
    std::vector<std::uint32_t> wall, particle;
    std::vector<Vec3> force_on_particle, point;
    std::vector<double> overlap;
  };
  WallContactList wall_contact_list() const;
  // The intact parallel bonds at the last force evaluation: particles (internal indices), the
  // bond force on the first ball (the couple left out) and the bond centre x_i + (R_i - U/2) n.
  struct BondForceList {
    std::vector<std::uint32_t> first, second;
    std::vector<Vec3> force_on_first, point;
  };
  BondForceList bond_force_list() const;

  // Checkpoints: every field of the state, so that a run continued from a checkpoint is
  // bit-identical to one that never stopped. The visitor (io/checkpoint_file.hpp's BinaryOut /
  // BinaryIn, or any with the same call operator) writes or reads; after reading, call
  // restored() (rebuilds the tables derived from the materials and walls).
  // (defined in engine/simulation_checkpoint.hpp)
  template <class IO>
  void visit_state(IO& io);
  void restored();
  // Rebuilds the pair tables after materials (e.g. their damping ratio) or wall frictions changed.
  void materials_changed() { restored(); }
  // Starts a new energy ledger (and wall work) from the current state: E_initial = what is
  // stored now. For a protocol phase whose balance is reported on its own.
  void restart_ledger();

  // Timing of the phases since initialize() [s].
  struct PhaseTimes { double neighbor = 0, forces = 0, bonds = 0, integration = 0; };  // bonds: part of forces
  const PhaseTimes& phase_times() const { return phase_times_; }

 private:
  void rebuild_contact_lists();
  void build_property_tables();  // pair_table_ and wall_props_ from the materials, walls and wall law
  void update_pair_types();  // pair_type_ from the pair list, materials and clumps
  void reevaluate_contacts();  // contact lists and forces at the current state, zero increment
  void build_wall_candidates(Wall& w);
  void compute_forces();
  void update_servo_walls();
  bool compute_bond_forces();  // the bond loop; true when some bond carries a load to gather
  double contact_strain_energy() const;
  void accumulate_stiffness(std::vector<double>& k_trans, std::vector<double>& k_rot, bool& any) const;
  // One spring acting now, as the stability and stiffness estimates see it: between balls i and j
  // (j = kWallSpring: a wall contact of ball i), normal and shear stiffness [N/m], the lever arms of
  // the shear spring, a bond's bending (k_n I) and twisting (k_s J) stiffness [N m], the pair's
  // properties (contacts and walls; null for bonds).
  static constexpr std::uint32_t kWallSpring = 0xffffffffu;
  struct Spring {
    std::uint32_t i, j;
    double kn, ks, arm_i, arm_j, bend, twist;
    const PairProperties* props;
  };
  // f(spring) for every intact bond between two bodies, every touching pair, every wall contact
  // (in that order: the sums stay bit-identical).
  template <class F>
  void for_each_spring(F&& f) const;
  double bond_strain_energy() const;
  void half_kick();
  void drift();
  void move_walls();  // walls by their velocity over one step
  void sum_clump_loads();
  void kick_clumps();
  void drift_clumps();
  double kinetic_translation() const;
  double kinetic_rotation() const;
  bool walls_need_rebuild() const;

  PairTable pair_table_;
  std::vector<PairProperties> wall_props_;  // [wall * nmat + material]
  NeighborList neighbors_;
  // per-pair results of the last force evaluation, aligned with neighbors_ (PairLoad: engine/pair_kernels.hpp)
  std::vector<PairLoad> pair_load_;
  std::vector<double> pair_fn_, pair_kn_, pair_ks_;  // normal force, tangent stiffnesses
  // 0: the pair's results and history are known to be zero (apart, and cleared since), so a pair
  // that stays apart costs no writes; 1 after a rebuild or a restart (not checkpointed).
  std::vector<std::uint8_t> pair_live_;
  // per pair: index of its material pair in pair_table_, -1 for two members of one clump (no contact)
  std::vector<std::int32_t> pair_type_;
  std::vector<ParticleRecord> records_;  // the balls as the SIMD kernels read them, packed each force evaluation
  std::vector<double> block_scratch_;               // per-block partial sums (deterministic)
  // per-bond results: force on first, torques on first and second
  std::vector<Vec3> bond_force_, bond_torque_first_, bond_torque_second_;
  std::vector<double> bond_break_energy_;  // >= 0: the bond broke in this step, energy released
  // per block of bonds, this step: kBlockLoaded some bond carried a force, kBlockBroke some broke
  static constexpr unsigned char kBlockLoaded = 1, kBlockBroke = 2;
  std::vector<unsigned char> bond_block_flags_;
  std::vector<Vec3> wall_force_prev_;
  std::vector<double> inertia_factor_;  // empty: no inertia scaling
  double time_ = 0.0;
  long steps_ = 0;
  double half_dt_ = 0.0;
  EnergyLedger energy_;
  PhaseTimes phase_times_;
  bool initialized_ = false;
};

}  // namespace crushlab

#include "engine/simulation_checkpoint.hpp"  // Simulation::visit_state
