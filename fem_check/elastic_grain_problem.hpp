// The FEM grain problem as a deal.II class (internal to fem_check: grain_problem.cpp sets it up and
// solves it, grain_stress.cpp recovers the stress and evaluates it; the method is described at the
// top of grain_problem.cpp). The interface the rest of crushlab sees is grain_problem.hpp.
#pragma once

#include "grain_problem.hpp"

#include "io/case_error.hpp"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/function.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace crushlab::fem {

using namespace dealii;

namespace grain_detail {


inline double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

inline double norm_of(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

inline Tensor<1, 3> vec3(double x, double y, double z) {
  Tensor<1, 3> t;
  t[0] = x;
  t[1] = y;
  t[2] = z;
  return t;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Voigt order xx, yy, zz, yz, xz, xy as (i, j) pairs.
constexpr unsigned int voigt_i[6] = {0, 1, 2, 1, 0, 0};
constexpr unsigned int voigt_j[6] = {0, 1, 2, 2, 2, 1};

// Prescribed u = b + A x (patch and rigid-body tests).
template <int dim>
class LinearDisplacement : public Function<dim> {
 public:
  LinearDisplacement(const std::array<double, 9>& A, const std::array<double, 3>& b) : Function<dim>(dim), A_(A), b_(b) {}
  double value(const Point<dim>& p, const unsigned int c) const override {
    double v = b_[c];
    for (unsigned int j = 0; j < dim; ++j) v += A_[3 * c + j] * p[j];
    return v;
  }

 private:
  std::array<double, 9> A_;
  std::array<double, 3> b_;
};

// Global maximum with its location: {value, x, y, z} from the rank holding the largest value.
inline std::array<double, 4> global_max_with_location(const std::array<double, 4>& local, MPI_Comm comm) {
  const int n = Utilities::MPI::n_mpi_processes(comm);
  std::vector<double> all(4 * n);
  MPI_Allgather(local.data(), 4, MPI_DOUBLE, all.data(), 4, MPI_DOUBLE, comm);
  std::array<double, 4> best = {-std::numeric_limits<double>::max(), 0, 0, 0};
  for (int r = 0; r < n; ++r)
    if (all[4 * r] > best[0]) best = {all[4 * r], all[4 * r + 1], all[4 * r + 2], all[4 * r + 3]};
  return best;
}

// Rank 0's string on every rank.
inline std::string broadcast_string(const std::string& s, MPI_Comm comm) {
  int n = s.size();
  MPI_Bcast(&n, 1, MPI_INT, 0, comm);
  std::vector<char> buf(s.begin(), s.end());
  buf.resize(n);
  MPI_Bcast(buf.data(), n, MPI_CHAR, 0, comm);
  return std::string(buf.begin(), buf.end());
}

}  // namespace grain_detail

using namespace grain_detail;

template <int dim>
class ElasticGrainProblem {
 public:
  explicit ElasticGrainProblem(const GrainProblemParameters& prm);
  GrainResults run();

 private:
  void make_grid();
  void read_gmsh_grid();
  void setup_system();
  void assemble_system();
  void solve();
  void recover_stress();
  void evaluate_metrics();
  void output_results();

  // Helpers.
  Tensor<1, dim> load_direction(unsigned int i) const;
  Tensor<1, dim> force_direction(unsigned int i) const;  // unit; -load_direction for a normal load
  double pressure(unsigned int i, const Point<dim>& x) const;
  enum class FaceCut { outside, inside, cut };
  FaceCut classify_face(unsigned int i, const typename DoFHandler<dim>::face_iterator& face) const;
  void integrate_boundary_loads(bool measure_only, std::vector<double>& resultants,
                                const std::vector<double>& scale);
  bool local_stress_at(const Point<dim>& p, SymmetricTensor<2, 3>& s) const;
  std::vector<SymmetricTensor<2, 3>> stress_at_points(const std::vector<Point<dim>>& points,
                                                      std::vector<bool>& found) const;
  SymmetricTensor<2, 3> raw_stress(const SymmetricTensor<2, dim>& eps) const;
  static double max_principal(const SymmetricTensor<2, 3>& s);

  const GrainProblemParameters& prm;
  MPI_Comm mpi_communicator;
  ConditionalOStream pcout;
  const double radius;
  double lambda, mu;  // effective (plane stress in 2D)

  parallel::distributed::Triangulation<dim> triangulation;
  std::unique_ptr<MappingQ<dim>> mapping;
  FESystem<dim> fe;
  DoFHandler<dim> dof_handler;
  IndexSet locally_owned_dofs, locally_relevant_dofs;
  AffineConstraints<double> constraints;
  PETScWrappers::MPI::SparseMatrix system_matrix;
  PETScWrappers::MPI::Vector locally_relevant_solution;
  PETScWrappers::MPI::Vector system_rhs;

  FE_Q<dim> fe_stress;
  DoFHandler<dim> stress_dof_handler;
  IndexSet stress_owned, stress_relevant;
  AffineConstraints<double> stress_constraints;
  static constexpr unsigned int n_stress = (dim == 2 ? 3 : 6);
  std::vector<PETScWrappers::MPI::Vector> stress_ghosted;     // Voigt components (3D order; 2D: xx, yy, xy)
  std::vector<PETScWrappers::MPI::Vector> principal_ghosted;  // sigma_1 >= sigma_2 (>= sigma_3)
  std::unique_ptr<GridTools::Cache<dim>> cache;

  GrainResults results;
};

}  // namespace crushlab::fem
