// Public, deal.II-free interface of the FEM grain stress verifier (implementation in
// grain_problem.cpp). A grain (a ball of diameter d, or in 2D a disc of thickness t in plane
// stress) is loaded by normal contact pressures on its surface and solved as a linear elastic
// body; the stresses are recovered by L2 projection and evaluated at the centre, along the
// loading axis and over the whole grain away from the loaded areas.
// All quantities SI (m, N, Pa); tension positive.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace crushlab::fem {

enum class PressureProfile { uniform, hertz, point };

// One contact load: a pressure pushing on the cap around the surface point
// R * direction. `force` is the resultant along -direction [N] (in 2D: the force on the full
// thickness t). `contact_radius` a = R sin(alpha) is the radius of the cap; ignored for point.
struct ContactLoad {
  std::array<double, 3> direction{0, 0, 1};
  double force = 1.0;
  double contact_radius = 0.0;
  PressureProfile profile = PressureProfile::uniform;
  // Direction of the force on the grain; zero (default): -direction, a normal load. Otherwise
  // the traction on the cap is p(x) times this unit vector (a contact with friction, as a DEM
  // record gives it) and `force` is the resultant along it.
  std::array<double, 3> force_direction{0, 0, 0};
};

enum class BoundaryMode {
  contact_loads,      // the loads above; rigid-body modes removed by 3-2-1 point constraints
  prescribed_linear,  // u = b + A x on the whole boundary (patch and rigid-body tests)
};

enum class SolverType {
  automatic,  // direct below direct_solver_max_dofs, CG + BoomerAMG above
  cg_amg,     // PETSc CG preconditioned by hypre BoomerAMG
  direct,     // MUMPS sparse Cholesky
};

enum class MeshGenerator {
  hyper_ball,  // deal.II's hexahedral GridGenerator::hyper_ball_balanced (graded by local refinement)
  gmsh,        // meshes/sphere.geo or meshes/disc.geo through the gmsh executable (graded by gmsh)
};

struct GrainProblemParameters {
  unsigned int dim = 3;
  double diameter = 4e-3;
  double young_modulus = 90e9;
  double poisson_ratio = 0.08;
  double thickness = 1.0;  // 2D only (plane stress)
  unsigned int fe_degree = 2;
  unsigned int mapping_degree = 2;
  unsigned int global_refinements = 2;
  MeshGenerator mesh_generator = MeshGenerator::hyper_ball;
  // gmsh path (fem_check/gmsh_mesh.hpp): requested element sizes far from / at the loads and the
  // grading distance between them [m]; the .geo file (empty: meshes/sphere.geo or disc.geo) and
  // the executable. The .msh is written into output_directory (or a temporary folder).
  double gmsh_size_far = 1e-3, gmsh_size_load = 0.3e-3, gmsh_grading_distance = 1e-3;
  std::string gmsh_geo_file;
  std::string gmsh_executable = "gmsh";
  // Graded refinement toward each load: `local_refinements` cycles, each refining every cell
  // whose centre lies within `local_refinement_factor` x its own diameter of the load's
  // singular set (the load point of a point load, the edge circle of a cap), and every cell
  // overlapping a cap that is larger than the cap radius.
  unsigned int local_refinements = 2;
  double local_refinement_factor = 1.0;
  std::vector<ContactLoad> loads;
  BoundaryMode boundary_mode = BoundaryMode::contact_loads;
  std::array<double, 9> linear_A{};  // row major, prescribed_linear only
  std::array<double, 3> linear_b{};
  // Optional check: largest deviation of the stress from a uniform expected stress (Voigt order
  // xx, yy, zz, yz, xz, xy).
  bool check_uniform_stress = false;
  std::array<double, 6> expected_stress{};
  SolverType solver_type = SolverType::automatic;
  unsigned int direct_solver_max_dofs = 60000;
  double solver_tolerance = 1e-10;  // relative residual of CG
  unsigned int solver_max_iterations = 10000;  // as the case key solver.max_iterations
  double amg_strong_threshold = 0.6;
  unsigned int profile_points = 101;
  // Points within contact_radius + exclusion_distance of a load point are excluded from the
  // "away from the loads" maximum principal stress.
  double exclusion_distance = 0.4e-3;
  double max_relative_imbalance = 1e-3;
  std::string output_directory;  // empty: write nothing
  bool write_vtu = true;
  bool verbose = false;
};

struct ProfilePoint {
  double s;                  // signed position along the loading axis from the centre [m]
  double sigma_transverse;   // largest normal stress across the axis (max eigenvalue in the plane perpendicular to it)
  double sigma_axial;        // normal stress along the axis
  double sigma_1;            // max principal stress
};

struct GrainResults {
  unsigned int n_cells = 0, n_dofs = 0, n_mpi_ranks = 1, cg_iterations = 0;
  bool direct_solver = false;  // MUMPS was used (cg_iterations = 0)
  double h_min = 0, h_max = 0;
  double assemble_seconds = 0, solve_seconds = 0, total_seconds = 0, peak_rss_mb = 0;
  std::array<double, 3> applied_force{}, applied_moment{};  // discrete resultants (reaction the pins would carry)
  double relative_imbalance = 0;          // discrete: max(|sum F|, |sum M|/R) / max F
  double nominal_relative_imbalance = 0;  // of the given set: |sum F_i n_i| / max F (checked)
  double reference_force = 0;        // F: mean magnitude of the loads [N]
  double jaeger_stress = 0;          // F/d^2 (3D) or F/(d t) (2D) [Pa]
  std::array<double, 6> centre_stress{};  // Voigt xx, yy, zz, yz, xz, xy
  double centre_transverse = 0, centre_axial = 0;
  std::vector<ProfilePoint> axis_profile;
  double axis_max_transverse = 0, axis_max_transverse_s = 0;
  // Is the axis maximum resolved? Its depth below the surface in units of the size of the cell
  // that holds it; resolved when >= 1 (not inside the layer of boundary cells) and the maximum is
  // inside the profile (not at its ends).
  // A peak within the first cells under a load sits on the recovered field of a boundary cell
  // and changes with the mesh (e.g. +26% for 5 deg caps at nu 0.25): then it is not converged.
  double axis_max_cells_below_surface = 0;
  bool axis_max_resolved = false;
  double max_principal_away = 0;     // outside the exclusion zones
  std::array<double, 3> max_principal_away_location{};
  double max_principal_overall = 0;
  std::array<double, 3> max_principal_overall_location{};
  double max_uniform_stress_deviation = 0;  // if check_uniform_stress: raw (quadrature point) stress
  double max_uniform_stress_deviation_recovered = 0;
  std::vector<std::string> files_written;
  std::string mesh_file;  // gmsh path: the .msh read (empty if it was in a temporary folder)
};

// Solve one grain problem. MPI (and PETSc) must be initialised (MpiSession, the command, or
// start_fem_runtime); collective over MPI_COMM_WORLD. Throws std::runtime_error on invalid input or
// solver failure.
GrainResults solve_grain_problem(const GrainProblemParameters& prm);

// For a caller that links the verifier into a program of its own (the DEM <-> FEM bridge in
// `crushlab`): MPI and PETSc once per process, as crushlab-fem starts them (one rank, one thread;
// Open MPI's singleton without its support daemon, so no process is started), finished at exit.
// Nothing when MPI is already running (an MpiSession holds it). Call from the main thread.
void start_fem_runtime();

// A result as a binary file (io/checkpoint_file.hpp: complete or absent, exact), for a caller
// that keeps solved problems to continue later (the bridge's --resume). files_written is not kept.
void write_grain_results_file(const std::string& path, const GrainResults& r);
GrainResults read_grain_results_file(const std::string& path);  // std::runtime_error naming the file

// RAII wrapper of deal.II's MPI_InitFinalize (one thread per rank); construct once per process.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  static unsigned int rank();
  static unsigned int size();

 private:
  void* impl_;
};

}  // namespace crushlab::fem
