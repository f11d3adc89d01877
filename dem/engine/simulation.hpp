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
//
// The class is one object with its implementation split by concern:
//   simulation.cpp             set-up, the step loop (step() reads as its table of contents), integration
//   simulation_forces.cpp      contact lists and the force evaluation (kernels: pair_kernels*.cpp)
//   simulation_stability.cpp   the time step (its one owner) and what bounds it; inertia scaling
//   simulation_queries.cpp     what protocols ask: energies, equilibrium, contacts, bonds, walls
//   simulation_checkpoint.hpp  the checkpoint state (visit_state) and restored()
//
// Use: fill particles, materials, bonds, clumps and settings, add walls (add_wall), set the time
// step (set_time_step, or apply_time_step_policy of engine/time_step_policy.hpp once contacts
// exist), initialize(), then step() / run(). The state is structure-of-arrays; the accessors below
// hand out views of the arrays (Span, engine/span.hpp) without copying.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "bonds/bond_store.hpp"
#include "clumps/clump_store.hpp"
#include "contact/contact_model.hpp"
#include "contact/pair_properties.hpp"
#include "core/material.hpp"
#include "core/particles.hpp"
#include "engine/energy_ledger.hpp"
#include "engine/pair_kernels.hpp"
#include "engine/simulation_queries.hpp"
#include "engine/span.hpp"
#include "engine/wall_handle.hpp"
#include "neighbor/neighbor_list.hpp"
#include "walls/wall.hpp"

namespace crushlab {

// The physics of a run; set before initialize(). (The time step is not here: it has one owner,
// Simulation::set_time_step.)
struct SimulationSettings {
  ContactModel model;
  Vec3 gravity;                // [m/s^2]
  double local_damping = 0.0;  // alpha in [0, 1)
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

// The SIMD target the pair and bond kernels run on in this process (provenance of results).
const char* kernel_simd_target();

class Simulation {
 public:
  Particles particles;
  std::vector<Material> materials;
  BondStore bonds;  // parallel bonds (may be empty)
  ClumpStore clumps;  // rigid bodies of member balls (may be empty)
  SimulationSettings settings;

  // The result types of the queries (engine/simulation_queries.hpp), by their former names.
  using PairState = crushlab::PairState;
  using ContactList = crushlab::ContactList;
  using WallContactList = crushlab::WallContactList;
  using BondForceList = crushlab::BondForceList;

  // ---- set-up and the step loop (simulation.cpp) -------------------------------------------------
  // Reorders the particles along a space-filling order of cells (before initialize()), so that
  // neighbours are close in memory. Particles::id keeps the original index.
  void sort_spatially();
  // Validates the set-up, builds pair tables and the neighbour list and the initial forces.
  void initialize();
  void step();
  void run(long steps) { for (long s = 0; s < steps; ++s) step(); }
  // Rebuilds the contact lists now: call after changing radii or positions by hand.
  void refresh_contacts() { rebuild_contact_lists(); }
  // Releases clump c into free (bonded) balls and re-evaluates all contacts at once. Pairs of
  // former members that overlap start to push with their full elastic force (a clump ignores
  // them; PFC does the same); the strain energy that appears, and with stop_motion = true the
  // kinetic energy removed by setting the clump at rest, are booked in the ledger's "initial".
  void release_clump(std::size_t c, bool stop_motion);
  // Rebuilds the pair tables after materials (e.g. their damping ratio) or wall frictions changed.
  void materials_changed() { restored(); }
  // Starts a new energy ledger (and wall work) from the current state: E_initial = what is
  // stored now. For a protocol phase whose balance is reported on its own.
  void restart_ledger();
  double time() const { return time_; }
  long step_count() const { return steps_; }

  // ---- walls -------------------------------------------------------------------------------------
  // Adds a wall (before initialize()) and returns its handle.
  WallHandle add_wall(const Wall& w);
  // The wall of a handle (std::out_of_range for an invalid one, e.g. a name find_wall did not find).
  Wall& wall(WallHandle h) { return walls_.at(h.index_); }
  const Wall& wall(WallHandle h) const { return walls_.at(h.index_); }
  // The wall of that name (the first if several), or an invalid handle.
  WallHandle find_wall(std::string_view name) const;
  // The handle of every wall, in the order they were added (for a set-up made elsewhere: a case
  // file's walls handed to a script, python/simulation.cpp).
  std::vector<WallHandle> wall_handles() const {
    std::vector<WallHandle> h;
    for (std::uint32_t k = 0; k < walls_.size(); ++k) h.push_back(WallHandle(k));
    return h;
  }
  // Every wall, in the order they were added (for loops over all walls).
  Span<Wall> walls() { return walls_; }
  Span<const Wall> walls() const { return walls_; }

  // ---- the time step (simulation_stability.cpp; engine/time_step_policy.hpp chooses it) -------------
  double time_step() const { return time_step_; }
  // The one way to change the time step (before initialize() or between steps); `reason` says who
  // set it and why (e.g. "fixed: compression.time_step", "automatic: 0.8 x stability bound"),
  // kept for messages and provenance: time_step_reason(). dt must be > 0.
  void set_time_step(double dt, std::string_view reason);
  const std::string& time_step_reason() const { return time_step_reason_; }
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

  // ---- the state as arrays (views, no copies; valid until particles, bonds or contacts change) ----
  // Per particle (internal index; Particles::id holds the user's). A Vec3 array of n entries is
  // n x 3 doubles. Writable views may be changed between steps (then refresh_contacts() if
  // positions or radii jumped by more than the skin).
  Span<Vec3> positions() { return particles.position; }
  Span<const Vec3> positions() const { return particles.position; }
  Span<Vec3> velocities() { return particles.velocity; }
  Span<const Vec3> velocities() const { return particles.velocity; }
  Span<Vec3> angular_velocities() { return particles.angular_velocity; }
  Span<const Vec3> angular_velocities() const { return particles.angular_velocity; }
  Span<const Vec3> forces() const { return particles.force; }    // at the last force evaluation [N]
  Span<const Vec3> torques() const { return particles.torque; }  // [N m]
  Span<const double> radii() const { return particles.radius; }
  Span<const double> masses() const { return particles.mass; }
  // Per bond (BondStore order): particles, state (forces and moments on the first ball), failure.
  Span<const std::uint32_t> bond_first() const { return bonds.first; }
  Span<const std::uint32_t> bond_second() const { return bonds.second; }
  Span<const BondState> bond_states() const { return bonds.state; }
  Span<const BondFailure> bond_failures() const { return bonds.failure; }
  // Per listed pair of the neighbour list (first < second, internal indices), aligned: results of
  // the last force evaluation. A pair touches when normal_stiffness > 0; load[k].force is the
  // force on the first ball (PairLoad: a 64-byte record, force at offset 0). Changes length when
  // the neighbour list is rebuilt (any step).
  struct PairArrays {
    Span<const std::uint32_t> first, second;
    Span<const double> normal_force, normal_stiffness, shear_stiffness;
    Span<const PairLoad> load;
  };
  PairArrays pair_arrays() const;

  // ---- queries (simulation_queries.cpp) ----------------------------------------------------------
  // Energy ledger; kinetic energy is evaluated from the current velocities.
  EnergyLedger energy() const;
  const NeighborList& neighbors() const { return neighbors_; }
  EquilibriumMeasures equilibrium() const;
  // "" if every particle and wall quantity is finite, else the first bad one: quantity,
  // particle (user id), step and time. Checked by the protocols at their sample times.
  std::string first_non_finite() const;
  // Number of ball-ball contacts of each particle at the last force evaluation.
  std::vector<int> contact_counts() const;
  // Normal force, overlap and force on i of the ball-ball pair (i, j), zeros if apart.
  PairState pair_state(std::uint32_t i, std::uint32_t j) const;
  long ball_ball_contacts() const;
  ContactList ball_ball_contact_list() const;
  WallContactList wall_contact_list() const;
  BondForceList bond_force_list() const;

  // ---- checkpoints (simulation_checkpoint.hpp) ---------------------------------------------------
  // Every field of the state, so that a run continued from a checkpoint is bit-identical to one
  // that never stopped. The visitor (io/checkpoint_file.hpp's BinaryOut / BinaryIn, or any with the
  // same call operator) writes or reads; after reading, call restored() (rebuilds the tables derived
  // from the materials and walls).
  template <class IO>
  void visit_state(IO& io);
  void restored();

  // Timing of the phases since initialize() [s].
  struct PhaseTimes { double neighbor = 0, forces = 0, bonds = 0, integration = 0; };  // bonds: part of forces
  const PhaseTimes& phase_times() const { return phase_times_; }

 private:
  // set-up and integration (simulation.cpp)
  void build_property_tables();  // pair_table_ and wall_props_ from the materials, walls and wall law
  void update_servo_walls();
  void half_kick(bool only_clump_members);  // balls (unless all are clump members) and clumps
  void drift(bool only_clump_members);      // balls, walls and clumps
  void kick_balls();
  void drift_balls();  // and the walls
  void move_walls();  // walls by their velocity over one step
  void kick_clumps();
  void drift_clumps();
  bool walls_need_rebuild() const;
  void book_wall_work();  // the boundary work of each wall over the step

  // forces (simulation_forces.cpp); dt is the increment of the shear springs and dampers (0: none)
  void rebuild_contact_lists();
  void update_pair_types();  // pair_type_ from the pair list, materials and clumps
  void reevaluate_contacts();  // contact lists and forces at the current state, zero increment
  void build_wall_candidates(Wall& w);
  void compute_forces(double dt);
  bool compute_bond_forces(double dt);  // the bond loop; true when some bond carries a load to gather
  void sum_clump_loads();

  // stability (simulation_stability.cpp)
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

  // stored energies (simulation_queries.cpp)
  double contact_strain_energy() const;
  double bond_strain_energy() const;
  double kinetic_translation() const;
  double kinetic_rotation() const;

  std::vector<Wall> walls_;
  double time_step_ = 0.0;  // [s]; written by set_time_step (and initialize / a checkpoint) only
  static constexpr const char* kTimeStepNotSet = "not set";
  std::string time_step_reason_ = kTimeStepNotSet;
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
