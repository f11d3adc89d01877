// FEM grain stress verifier: linear elasticity of a loaded grain with deal.II + PETSc.
//
// What it computes. A ball of radius R = d/2 (3D) or a disc (2D, plane stress) of isotropic
// linear elastic material (E, nu) is loaded by normal contact pressures on its surface. We seek
// u in H^1 with
//     -div sigma(u) = 0 in Omega,   sigma = lambda tr(eps) I + 2 mu eps,   eps = sym grad u,
//     sigma n = t on dOmega,
// i.e. the weak form  int_Omega eps(v) : C : eps(u) dx = int_dOmega v . t ds  for all v.
// (Plane stress: lambda -> 2 lambda mu / (lambda + 2 mu).) For a self-equilibrated load the
// solution is unique up to a rigid-body motion; we remove it by 3-2-1 point constraints (the
// centre vertex fixed, one vertex on the x axis fixed in y and z, one on the y axis fixed in z),
// which carry no reaction when the discrete load is balanced: the discrete resultant force and
// moment (= the reactions these pins would carry) are reported.
//
// Tractions. Each contact load pushes along -n_i over the cap {x.n_i > 0, rho < a_i} with
// rho = |x - (x.n_i) n_i| the distance from the load axis: uniform p = F/(pi a^2) (2D:
// F/(2 a t)) or Hertzian p0 sqrt(1 - rho^2/a^2), p0 = 3F/(2 pi a^2) (2D: 2F/(pi a t)); the
// resultant along the axis is exactly F (projected area). Faces cut by the cap edge are
// integrated with an iterated Gauss rule; the remaining quadrature error of the resultant is
// removed by rescaling each load to its exact F (the correction is reported). A point load
// (a = 0) is a nodal force at the surface vertex R n_i.
//
// Discretisation, after deal.II step-8/17/18: hexahedral GridGenerator::hyper_ball_balanced
// with SphericalManifold on the boundary and TransfiniteInterpolationManifold inside, MappingQ,
// FE_Q^dim of degree p, parallel::distributed::Triangulation with graded local refinement
// toward the load points, CG + BoomerAMG (PETSc). The stress is recovered by L2 projection onto
// FE_Q(p) (sigma_h = argmin ||sigma_h - C eps(u_h)||) before point values and maxima.
//
// References: deal.II tutorials step-8, step-17, step-18; Zienkiewicz & Zhu 1992 (recovery).
#include "elastic_grain_problem.hpp"
#include "gmsh_mesh.hpp"

namespace crushlab::fem {


template <int dim>
ElasticGrainProblem<dim>::ElasticGrainProblem(const GrainProblemParameters& prm_)
    : prm(prm_),
      mpi_communicator(MPI_COMM_WORLD),
      pcout(std::cout, prm_.verbose && Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0),
      radius(0.5 * prm_.diameter),
      triangulation(MPI_COMM_WORLD, typename Triangulation<dim>::MeshSmoothing(Triangulation<dim>::smoothing_on_refinement |
                                                                               Triangulation<dim>::smoothing_on_coarsening)),
      fe(FE_Q<dim>(prm_.fe_degree), dim),
      dof_handler(triangulation),
      fe_stress(prm_.fe_degree),
      stress_dof_handler(triangulation) {
  const double E = prm.young_modulus, nu = prm.poisson_ratio;
  mu = E / (2 * (1 + nu));
  lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
  if (dim == 2) lambda = 2 * lambda * mu / (lambda + 2 * mu);
  if (!(prm.diameter > 0) || !(E > 0) || !(nu > -1 && nu < 0.5))
    throw std::runtime_error("invalid geometry or material parameters");
  if (prm.boundary_mode == BoundaryMode::contact_loads && prm.loads.empty())
    throw std::runtime_error("no contact loads given");
  for (const auto& l : prm.loads) {
    const double n = std::sqrt(l.direction[0] * l.direction[0] + l.direction[1] * l.direction[1] +
                               (dim == 3 ? l.direction[2] * l.direction[2] : 0.0));
    if (!(n > 0)) throw std::runtime_error("contact load direction is zero (in 2D: its x, y part)");
    if (l.profile != PressureProfile::point && !(l.contact_radius > 0 && l.contact_radius < radius))
      throw std::runtime_error("contact radius must be in (0, R)");
  }
  mapping = std::make_unique<MappingQ<dim>>(prm.mapping_degree);
  results.n_mpi_ranks = Utilities::MPI::n_mpi_processes(mpi_communicator);
}

template <int dim>
Tensor<1, dim> ElasticGrainProblem<dim>::load_direction(unsigned int i) const {
  Tensor<1, dim> n;
  for (unsigned int d = 0; d < dim; ++d) n[d] = prm.loads[i].direction[d];
  return n / n.norm();
}

template <int dim>
Tensor<1, dim> ElasticGrainProblem<dim>::force_direction(unsigned int i) const {
  const auto& f = prm.loads[i].force_direction;
  Tensor<1, dim> u;
  for (unsigned int d = 0; d < dim; ++d) u[d] = f[d];
  if (u.norm() == 0) return -load_direction(i);
  return u / u.norm();
}

template <int dim>
double ElasticGrainProblem<dim>::pressure(unsigned int i, const Point<dim>& x) const {
  const ContactLoad& l = prm.loads[i];
  const Tensor<1, dim> n = load_direction(i);
  const double along = x * n;
  if (along <= 0) return 0.0;
  const double rho = (x - along * n).norm();
  const double a = l.contact_radius;
  if (rho >= a) return 0.0;
  constexpr double pi = numbers::PI;
  const double t = prm.thickness;
  if (l.profile == PressureProfile::uniform) return dim == 3 ? l.force / (pi * a * a) : l.force / (2 * a * t);
  const double p0 = dim == 3 ? 3 * l.force / (2 * pi * a * a) : 2 * l.force / (pi * a * t);
  return p0 * std::sqrt(1 - (rho / a) * (rho / a));
}

template <int dim>
typename ElasticGrainProblem<dim>::FaceCut ElasticGrainProblem<dim>::classify_face(
    unsigned int i, const typename DoFHandler<dim>::face_iterator& face) const {
  const Tensor<1, dim> n = load_direction(i);
  const Point<dim> load_point(radius * n);
  const double a = prm.loads[i].contact_radius;
  const double hf = face->diameter();
  if (load_point.distance(face->center()) > a + hf) return FaceCut::outside;
  bool all_inside = true;
  for (unsigned int v = 0; v < face->n_vertices(); ++v) {
    const Point<dim> x = face->vertex(v);
    const double along = x * n;
    if (along <= 0 || (x - along * n).norm() >= a) all_inside = false;
  }
  return all_inside ? FaceCut::inside : FaceCut::cut;
}

template <int dim>
void ElasticGrainProblem<dim>::read_gmsh_grid() {
  // Rank 0 runs gmsh (meshes/sphere.geo or disc.geo, graded toward every load point), all
  // ranks read the same MSH 2.2 file (the coarse mesh of a distributed triangulation is
  // replicated).
  GmshRequest request;
  request.dim = dim;
  request.diameter = prm.diameter;
  request.size_far = prm.gmsh_size_far;
  request.size_load = prm.gmsh_size_load;
  request.grading_distance = prm.gmsh_grading_distance;
  request.geo_file = prm.gmsh_geo_file;
  request.executable = prm.gmsh_executable;
  for (unsigned int i = 0; i < prm.loads.size(); ++i) {
    const Tensor<1, dim> n = load_direction(i);
    const double a = prm.loads[i].profile == PressureProfile::point ? 0.0 : prm.loads[i].contact_radius;
    request.load_points.push_back({n[0], n[1], dim == 3 ? n[dim - 1] : 0.0, a});
  }
  const bool temporary = prm.output_directory.empty();
  std::pair<std::string, std::string> msh_or_error;  // {msh file, error}
  if (Utilities::MPI::this_mpi_process(mpi_communicator) == 0) {
    try {
      request.directory = temporary ? (std::filesystem::temp_directory_path() /
                                       ("crushlab-gmsh-" + std::to_string(::getpid()) + "-" + std::to_string(std::rand())))
                                          .string()
                                    : prm.output_directory;
      msh_or_error.first = run_gmsh(request);
    } catch (const std::exception& e) {
      msh_or_error.second = e.what();
    }
  }
  msh_or_error.first = broadcast_string(msh_or_error.first, mpi_communicator);
  msh_or_error.second = broadcast_string(msh_or_error.second, mpi_communicator);
  if (!msh_or_error.second.empty()) {
    if (temporary && Utilities::MPI::this_mpi_process(mpi_communicator) == 0 && !request.directory.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(request.directory, ec);
    }
    throw std::runtime_error(msh_or_error.second);
  }
  try {
    GridIn<dim> grid_in;
    grid_in.attach_triangulation(triangulation);
    std::ifstream in(msh_or_error.first);
    grid_in.read_msh(in);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read the gmsh mesh " + msh_or_error.first + ": " + e.what());
  }
  MPI_Barrier(mpi_communicator);
  if (temporary && Utilities::MPI::this_mpi_process(mpi_communicator) == 0) {
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(msh_or_error.first).parent_path(), ec);
  } else if (!temporary) {
    results.mesh_file = msh_or_error.first;
  }
  // The gmsh nodes on the surface lie on the sphere / circle |x| = R; the faces and edges of the
  // boundary get the SphericalManifold (id 0), so that refinement and MappingQ follow the true
  // surface; the cells stay flat (MappingQ places their interior points by transfinite
  // interpolation of the curved boundary).
  double rmax = 0;
  for (const auto& cell : triangulation.active_cell_iterators()) {
    for (const unsigned int v : cell->vertex_indices()) rmax = std::max(rmax, cell->vertex(v).norm());
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary()) {
        cell->face(f)->set_boundary_id(0);
        cell->face(f)->set_all_manifold_ids(0);
      }
  }
  if (triangulation.n_active_cells() == 0 || std::abs(rmax / radius - 1) > 1e-6)
    throw std::runtime_error("the gmsh mesh " + msh_or_error.first + " is not a ball/disc of radius " + std::to_string(radius) +
                             " m (largest |x| = " + std::to_string(rmax) + " m): check mesh.gmsh_geo");
  triangulation.set_manifold(0, SphericalManifold<dim>(Point<dim>()));
}

template <int dim>
void ElasticGrainProblem<dim>::make_grid() {
  if (prm.mesh_generator == MeshGenerator::gmsh) {
    read_gmsh_grid();
  } else {
    GridGenerator::hyper_ball_balanced(triangulation, Point<dim>(), radius);
    // Spherical boundary, transfinite interpolation in the cells touching it (ids as set by
    // hyper_ball_balanced: 0 on boundary faces, 1 on boundary cells).
    triangulation.set_manifold(0, SphericalManifold<dim>(Point<dim>()));
    TransfiniteInterpolationManifold<dim> transfinite;
    transfinite.initialize(triangulation);
    triangulation.set_manifold(1, transfinite);
  }
  triangulation.refine_global(prm.global_refinements);

  // Graded refinement: each cycle refines the cells close to the singular set of a load (the
  // load point of a point load, the edge circle of a cap), measured in units of the cell's
  // own diameter, so every cycle halves the cells near it and the mesh stays graded; cells
  // overlapping a cap are also refined until they are no larger than its radius.
  if (prm.boundary_mode == BoundaryMode::contact_loads)
    for (unsigned int cycle = 0; cycle < prm.local_refinements; ++cycle) {
      // Flags on the ghost cells too (not only the locally owned ones): the mesh smoothing of
      // prepare_coarsening_and_refinement looks at the neighbours of a cell, and with unflagged
      // ghosts it decided differently at partition boundaries, so 2 ranks built another mesh
      // than 1 (81 vs 88 cells for a point-load case). The criterion depends on the cell alone.
      for (const auto& cell : triangulation.active_cell_iterators())
        if (!cell->is_artificial())
          for (unsigned int i = 0; i < prm.loads.size(); ++i) {
            const Tensor<1, dim> n = load_direction(i);
            const double a = prm.loads[i].profile == PressureProfile::point ? 0.0 : prm.loads[i].contact_radius;
            const Point<dim> x = cell->center();
            const double along = x * n, rho = (x - along * n).norm();
            const double h = cell->diameter();
            const double height = std::sqrt(std::max(0.0, radius * radius - a * a));
            const double to_edge = std::sqrt((along - height) * (along - height) + (rho - a) * (rho - a));
            const double to_cap = along > 0 ? std::max(0.0, rho - a) + std::max(0.0, height - along) : 1e300;
            if (to_edge < prm.local_refinement_factor * h || (a > 0 && h > a && to_cap < 0.5 * h))
              cell->set_refine_flag();
          }
      triangulation.execute_coarsening_and_refinement();
    }
  results.n_cells = triangulation.n_global_active_cells();
  double hmin = std::numeric_limits<double>::max(), hmax = 0;
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned()) {
      hmin = std::min(hmin, cell->diameter());
      hmax = std::max(hmax, cell->diameter());
    }
  results.h_min = Utilities::MPI::min(hmin, mpi_communicator);
  results.h_max = Utilities::MPI::max(hmax, mpi_communicator);
  cache = std::make_unique<GridTools::Cache<dim>>(triangulation, *mapping);
}

template <int dim>
void ElasticGrainProblem<dim>::setup_system() {
  dof_handler.distribute_dofs(fe);
  locally_owned_dofs = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
  results.n_dofs = dof_handler.n_dofs();

  constraints.clear();
  constraints.reinit(locally_relevant_dofs);
  DoFTools::make_hanging_node_constraints(dof_handler, constraints);
  if (prm.boundary_mode == BoundaryMode::prescribed_linear) {
    VectorTools::interpolate_boundary_values(*mapping, dof_handler, 0, LinearDisplacement<dim>(prm.linear_A, prm.linear_b),
                                             constraints);
  } else {
    // 3-2-1 pins at mesh vertices that are never hanging: the centre, and the vertices on the
    // +x and +y axes closest to R/2. The choice is made globally (same on all ranks).
    const double tol = 1e-9 * radius;
    auto on_axis = [&](const Point<dim>& x, unsigned int axis) {
      for (unsigned int d = 0; d < dim; ++d)
        if (d != axis && std::abs(x[d]) > tol) return false;
      return x[axis] > tol;
    };
    double best[2] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (unsigned int v = 0; v < cell->n_vertices(); ++v)
          for (unsigned int axis = 0; axis < 2; ++axis)
            if (on_axis(cell->vertex(v), axis) && !constraints.is_constrained(cell->vertex_dof_index(v, 0)))
              best[axis] = std::min(best[axis], std::abs(cell->vertex(v)[axis] - 0.5 * radius));
    for (auto& b : best) b = Utilities::MPI::min(b, mpi_communicator);
    std::set<types::global_dof_index> done;
    auto pin = [&](types::global_dof_index dof) {
      if (locally_relevant_dofs.is_element(dof) && !constraints.is_constrained(dof) && done.insert(dof).second)
        constraints.add_line(dof);
    };
    unsigned int found_centre = 0;
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (unsigned int v = 0; v < cell->n_vertices(); ++v) {
          const Point<dim> x = cell->vertex(v);
          if (x.norm() < tol) {
            found_centre = 1;
            for (unsigned int d = 0; d < dim; ++d) pin(cell->vertex_dof_index(v, d));
          }
          if (on_axis(x, 0) && std::abs(std::abs(x[0] - 0.5 * radius) - best[0]) < tol)
            for (unsigned int d = 1; d < dim; ++d) pin(cell->vertex_dof_index(v, d));
          if (dim == 3 && on_axis(x, 1) && std::abs(std::abs(x[1] - 0.5 * radius) - best[1]) < tol)
            pin(cell->vertex_dof_index(v, dim - 1));
        }
    if (Utilities::MPI::max(found_centre, mpi_communicator) == 0)
      throw std::runtime_error("internal: no mesh vertex at the centre for the rigid-body constraints");
  }
  constraints.close();

  DynamicSparsityPattern dsp(locally_relevant_dofs);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
  system_matrix.reinit(locally_owned_dofs, locally_owned_dofs, dsp, mpi_communicator);
  locally_relevant_solution.reinit(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
  system_rhs.reinit(locally_owned_dofs, mpi_communicator);

  stress_dof_handler.distribute_dofs(fe_stress);
  stress_owned = stress_dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(stress_dof_handler, stress_relevant);
  stress_constraints.clear();
  stress_constraints.reinit(stress_relevant);
  DoFTools::make_hanging_node_constraints(stress_dof_handler, stress_constraints);
  stress_constraints.close();
  pcout << "  cells " << results.n_cells << ", dofs " << results.n_dofs << ", h in [" << results.h_min << ", "
        << results.h_max << "]" << std::endl;
}

// Boundary tractions of the contact loads. measure_only: accumulate per load the resultant
// along -n_i of the unit-scaled pressure (no assembly); otherwise assemble scale_i * traction.
template <int dim>
void ElasticGrainProblem<dim>::integrate_boundary_loads(bool measure_only, std::vector<double>& resultants,
                                                        const std::vector<double>& scale) {
  const unsigned int n_loads = prm.loads.size();
  resultants.assign(n_loads, 0.0);
  const QGauss<dim - 1> regular(fe.degree + 2);
  const UpdateFlags flags = update_values | update_quadrature_points | update_normal_vectors | update_JxW_values;
  FEFaceValues<dim> regular_values(*mapping, fe, regular, flags);
  std::map<unsigned int, std::unique_ptr<FEFaceValues<dim>>> iterated;  // by subdivisions
  const FEValuesExtractors::Vector displacement(0);
  const unsigned int dofs_per_cell = fe.n_dofs_per_cell();
  Vector<double> cell_rhs(dofs_per_cell);
  std::vector<types::global_dof_index> indices(dofs_per_cell);
  Tensor<1, dim> force;
  Tensor<1, 3> moment;

  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned() || !cell->at_boundary()) continue;
    cell_rhs = 0;
    bool any = false;
    for (const unsigned int f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      for (unsigned int i = 0; i < n_loads; ++i) {
        if (prm.loads[i].profile == PressureProfile::point) continue;
        const FaceCut cut = classify_face(i, cell->face(f));
        if (cut == FaceCut::outside) continue;
        FEFaceValues<dim>* fv = &regular_values;
        if (cut == FaceCut::cut) {
          const double ratio = cell->face(f)->diameter() / prm.loads[i].contact_radius;
          unsigned int m = 4;
          while (m < 32 && m < 4 * ratio) m *= 2;
          auto& slot = iterated[m];
          if (!slot) slot = std::make_unique<FEFaceValues<dim>>(*mapping, fe, QIterated<dim - 1>(QGauss<1>(2), m), flags);
          fv = slot.get();
        }
        fv->reinit(cell, f);
        const Tensor<1, dim> n_load = load_direction(i), u_load = force_direction(i);
        const bool normal_load = norm_of(prm.loads[i].force_direction) == 0;
        for (const unsigned int q : fv->quadrature_point_indices()) {
          const Point<dim>& x = fv->quadrature_point(q);
          const double p = pressure(i, x);
          if (p == 0.0) continue;
          // a normal load pushes along the local inward normal; a given force direction is
          // applied as it is over the cap
          const Tensor<1, dim> traction = normal_load ? Tensor<1, dim>(-p * fv->normal_vector(q)) : Tensor<1, dim>(p * u_load);
          if (measure_only) {
            resultants[i] += (normal_load ? -(traction * n_load) : traction * u_load) * fv->JxW(q);
            continue;
          }
          const Tensor<1, dim> t = scale[i] * traction;
          force += t * fv->JxW(q);
          if (dim == 3) {
            moment[0] += (x[1] * t[2] - x[dim - 1] * t[1]) * fv->JxW(q);
            moment[1] += (x[dim - 1] * t[0] - x[0] * t[dim - 1]) * fv->JxW(q);
          }
          moment[2] += (x[0] * t[1] - x[1] * t[0]) * fv->JxW(q);
          for (unsigned int k = 0; k < dofs_per_cell; ++k) cell_rhs(k) += fv->operator[](displacement).value(k, q) * t * fv->JxW(q);
          any = true;
        }
      }
    }
    if (any) {
      cell->get_dof_indices(indices);
      constraints.distribute_local_to_global(cell_rhs, indices, system_rhs);
    }
  }
  if (measure_only) {
    for (auto& r : resultants) r = Utilities::MPI::sum(r, mpi_communicator);
    if (dim == 2)
      for (auto& r : resultants) r *= prm.thickness;
    return;
  }

  // Point loads: nodal forces at the surface vertex R n_i, added once by the owner of the DOF.
  for (unsigned int i = 0; i < n_loads; ++i) {
    if (prm.loads[i].profile != PressureProfile::point) continue;
    const Tensor<1, dim> n_load = load_direction(i);
    const Point<dim> load_point(radius * n_load);
    const Tensor<1, dim> t = (prm.loads[i].force / (dim == 2 ? prm.thickness : 1.0)) * force_direction(i);
    unsigned int found = 0;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned() || found) continue;
      for (unsigned int v = 0; v < cell->n_vertices() && !found; ++v)
        if (cell->vertex(v).distance(load_point) < 1e-9 * radius) {
          if (!locally_owned_dofs.is_element(cell->vertex_dof_index(v, 0))) {
            found = 2;  // another rank owns it
            break;
          }
          cell->get_dof_indices(indices);
          cell_rhs = 0;
          for (unsigned int d = 0; d < dim; ++d) {
            const auto dof = cell->vertex_dof_index(v, d);
            for (unsigned int k = 0; k < dofs_per_cell; ++k)
              if (indices[k] == dof) cell_rhs(k) = t[d];
          }
          constraints.distribute_local_to_global(cell_rhs, indices, system_rhs);
          force += t;
          if (dim == 3) {
            moment[0] += load_point[1] * t[dim - 1] - load_point[dim - 1] * t[1];
            moment[1] += load_point[dim - 1] * t[0] - load_point[0] * t[dim - 1];
          }
          moment[2] += load_point[0] * t[1] - load_point[1] * t[0];
          found = 1;
        }
    }
    if (Utilities::MPI::max(found, mpi_communicator) == 0)
      throw std::runtime_error("point load needs a mesh vertex at R*direction (use a coordinate axis direction)");
  }
  const double thickness = dim == 2 ? prm.thickness : 1.0;
  for (unsigned int d = 0; d < dim; ++d) results.applied_force[d] = Utilities::MPI::sum(force[d], mpi_communicator) * thickness;
  for (unsigned int d = 0; d < 3; ++d) results.applied_moment[d] = Utilities::MPI::sum(moment[d], mpi_communicator) * thickness;
}

template <int dim>
void ElasticGrainProblem<dim>::assemble_system() {
  const auto t0 = std::chrono::steady_clock::now();
  const QGauss<dim> quadrature(fe.degree + 1);
  FEValues<dim> fe_values(*mapping, fe, quadrature, update_gradients | update_JxW_values);
  const unsigned int dofs_per_cell = fe.n_dofs_per_cell(), n_q = quadrature.size();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double> cell_rhs(dofs_per_cell);
  std::vector<types::global_dof_index> indices(dofs_per_cell);
  const FEValuesExtractors::Vector displacement(0);
  std::vector<SymmetricTensor<2, dim>> eps(dofs_per_cell), C_eps(dofs_per_cell);
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0;
    cell_rhs = 0;
    for (unsigned int q = 0; q < n_q; ++q) {
      for (unsigned int k = 0; k < dofs_per_cell; ++k) {
        eps[k] = fe_values[displacement].symmetric_gradient(k, q);
        C_eps[k] = lambda * trace(eps[k]) * unit_symmetric_tensor<dim>() + 2 * mu * eps[k];
      }
      const double w = fe_values.JxW(q);
      for (unsigned int i = 0; i < dofs_per_cell; ++i)
        for (unsigned int j = 0; j <= i; ++j) cell_matrix(i, j) += (eps[i] * C_eps[j]) * w;
    }
    for (unsigned int i = 0; i < dofs_per_cell; ++i)
      for (unsigned int j = i + 1; j < dofs_per_cell; ++j) cell_matrix(i, j) = cell_matrix(j, i);
    cell->get_dof_indices(indices);
    constraints.distribute_local_to_global(cell_matrix, cell_rhs, indices, system_matrix, system_rhs);
  }

  if (prm.boundary_mode == BoundaryMode::contact_loads) {
    // Pass 1 measures the discrete resultant of each load, pass 2 assembles it scaled to F.
    std::vector<double> measured, scale(prm.loads.size(), 1.0);
    integrate_boundary_loads(true, measured, scale);
    double worst = 0;
    for (unsigned int i = 0; i < prm.loads.size(); ++i)
      if (prm.loads[i].profile != PressureProfile::point) {
        scale[i] = prm.loads[i].force / measured[i];
        // A cap far smaller than the boundary cells is missed by their quadrature (a contact
        // radius of 1e-9 m measured 0 N of 100 N): rescaling would multiply by inf or by a noisy
        // factor. Refused with the load and the cure instead of a NaN solution.
        if (!(std::isfinite(scale[i]) && scale[i] > 0.5 && scale[i] < 2.0)) {
          std::ostringstream m;
          m << "load " << i + 1 << ": the mesh's boundary quadrature sees " << measured[i] << " N of its " << prm.loads[i].force
            << " N (a cap of contact radius " << prm.loads[i].contact_radius
            << " m): the cap is too small for the boundary cells; refine the mesh at the loads (mesh.local_refinements), "
               "use a larger contact_radius / cap_half_angle_deg, or profile = \"point\"";
          throw std::runtime_error(m.str());
        }
        worst = std::max(worst, std::abs(scale[i] - 1));
      }
    pcout << "  load quadrature: largest resultant correction " << worst << std::endl;
    std::vector<double> unused;
    integrate_boundary_loads(false, unused, scale);
  }
  system_matrix.compress(VectorOperation::add);
  system_rhs.compress(VectorOperation::add);

  double fmax = 0, fsum = 0;
  for (const auto& l : prm.loads) {
    fmax = std::max(fmax, std::abs(l.force));
    fsum += std::abs(l.force);
  }
  results.reference_force = prm.loads.empty() ? 0.0 : fsum / prm.loads.size();
  const Tensor<1, 3> F = vec3(results.applied_force[0], results.applied_force[1], results.applied_force[2]);
  const Tensor<1, 3> M = vec3(results.applied_moment[0], results.applied_moment[1], results.applied_moment[2]);
  results.relative_imbalance = fmax > 0 ? std::max(F.norm(), M.norm() / radius) / fmax : 0.0;
  // The set as given: forces F_i u_i at the surface points R n_i (normal loads: u_i = -n_i, through
  // the centre, no moment), so its imbalance is max(|sum_i F_i u_i|, |sum_i R n_i x F_i u_i| / R)
  // / max F. This is what is checked; the discrete resultants above differ from it by the
  // quadrature / surface error only (reported, carried by the 3-2-1 pins).
  Tensor<1, 3> nominal, nominal_moment;
  for (unsigned int i = 0; i < prm.loads.size(); ++i) {
    const Tensor<1, dim> u = force_direction(i), n = load_direction(i);
    const Tensor<1, 3> f = prm.loads[i].force * vec3(u[0], u[1], dim == 3 ? u[dim - 1] : 0.0);
    const Tensor<1, 3> r = vec3(n[0], n[1], dim == 3 ? n[dim - 1] : 0.0);
    nominal += f;
    nominal_moment += cross_product_3d(r, f);  // in units of R
  }
  results.nominal_relative_imbalance = fmax > 0 ? std::max(nominal.norm(), nominal_moment.norm()) / fmax : 0.0;
  results.assemble_seconds = seconds_since(t0);
  if (prm.boundary_mode == BoundaryMode::contact_loads && results.nominal_relative_imbalance > prm.max_relative_imbalance) {
    std::ostringstream msg;
    msg << "contact loads are not in equilibrium: max(|sum F_i|, |sum x_i x F_i| / R) = " << results.nominal_relative_imbalance
        << " x largest force (allowed up to " << prm.max_relative_imbalance << ")";
    throw std::runtime_error(msg.str());
  }
}

template <int dim>
void ElasticGrainProblem<dim>::solve() {
  const auto t0 = std::chrono::steady_clock::now();
  PETScWrappers::MPI::Vector solution(locally_owned_dofs, mpi_communicator);
  const double rhs_norm = system_rhs.l2_norm();
  const bool direct = prm.solver_type == SolverType::direct ||
                      (prm.solver_type == SolverType::automatic && results.n_dofs <= prm.direct_solver_max_dofs);
  if (rhs_norm > 0 && direct) {
    // Sparse direct (MUMPS, Cholesky): for the small meshes of the tests it is several times
    // faster than CG+AMG on the dense Q3 stencils.
    SolverControl control(1, 0);
    PETScWrappers::SparseDirectMUMPS mumps(control, mpi_communicator);
    mumps.set_symmetric_mode(true);
    mumps.solve(system_matrix, solution, system_rhs);
    results.cg_iterations = 0;
    results.direct_solver = true;
  } else if (rhs_norm > 0) {
    // PETSc's CG monitors the preconditioned residual by default, which for elasticity (entries
    // ~E h) is many orders of magnitude below |b - A x| and stops CG far too early: ask for the
    // true residual (deal.II's PETSc solvers call KSPSetFromOptions).
    PetscOptionsSetValue(nullptr, "-ksp_norm_type", "unpreconditioned");
    SolverControl control(prm.solver_max_iterations, prm.solver_tolerance * rhs_norm);
    PETScWrappers::SolverCG cg(control, mpi_communicator);
    PETScWrappers::PreconditionBoomerAMG::AdditionalData data;
    data.symmetric_operator = true;
    data.strong_threshold = prm.amg_strong_threshold;
    // Standard settings for 3D elasticity with hypre: HMIS coarsening, extended+i
    // interpolation truncated to 4 entries per row, one level of aggressive coarsening; keeps
    // the operator complexity low for the dense Q2 stencils.
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_coarsen_type", "HMIS");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_interp_type", "ext+i");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_P_max", "4");
    data.aggressive_coarsening_num_levels = 1;
    PETScWrappers::PreconditionBoomerAMG amg(system_matrix, data);
    pcout << "  AMG setup " << seconds_since(t0) << " s" << std::endl;
    cg.solve(system_matrix, solution, system_rhs, amg);
    results.cg_iterations = control.last_step();
  }
  constraints.distribute(solution);
  locally_relevant_solution = solution;
  results.solve_seconds = seconds_since(t0);
  pcout << (results.direct_solver ? "  MUMPS: " : "  CG+AMG: ") << results.cg_iterations << " iterations, " << results.solve_seconds << " s" << std::endl;
}

template <int dim>
GrainResults ElasticGrainProblem<dim>::run() {
  const auto t0 = std::chrono::steady_clock::now();
  make_grid();
  setup_system();
  assemble_system();
  solve();
  recover_stress();
  evaluate_metrics();
  output_results();
  results.total_seconds = seconds_since(t0);
  results.peak_rss_mb = Utilities::MPI::max(peak_rss_mb(), mpi_communicator);
  return results;
}

template class ElasticGrainProblem<2>;
template class ElasticGrainProblem<3>;

GrainResults solve_grain_problem(const GrainProblemParameters& prm) {
  if (prm.dim == 2) return ElasticGrainProblem<2>(prm).run();
  if (prm.dim == 3) return ElasticGrainProblem<3>(prm).run();
  throw std::runtime_error("dim must be 2 or 3");
}

MpiSession::MpiSession(int& argc, char**& argv) : impl_(new Utilities::MPI::MPI_InitFinalize(argc, argv, 1)) {}
MpiSession::~MpiSession() { delete static_cast<Utilities::MPI::MPI_InitFinalize*>(impl_); }
unsigned int MpiSession::rank() { return Utilities::MPI::this_mpi_process(MPI_COMM_WORLD); }
unsigned int MpiSession::size() { return Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD); }

}  // namespace crushlab::fem
