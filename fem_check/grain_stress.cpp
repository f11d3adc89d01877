// The FEM grain problem, second half: stress recovery (L2 projection onto FE_Q(p)), point values,
// the metrics of GrainResults and the VTU output (the method: the top of grain_problem.cpp).
#include "elastic_grain_problem.hpp"

namespace crushlab::fem {

template <int dim>
SymmetricTensor<2, 3> ElasticGrainProblem<dim>::raw_stress(const SymmetricTensor<2, dim>& eps) const {
  const SymmetricTensor<2, dim> s = lambda * trace(eps) * unit_symmetric_tensor<dim>() + 2 * mu * eps;
  SymmetricTensor<2, 3> out;
  for (unsigned int i = 0; i < dim; ++i)
    for (unsigned int j = i; j < dim; ++j) out[i][j] = s[i][j];
  return out;
}

template <int dim>
double ElasticGrainProblem<dim>::max_principal(const SymmetricTensor<2, 3>& s) {
  if (dim == 2) {
    SymmetricTensor<2, 2> s2;
    s2[0][0] = s[0][0];
    s2[1][1] = s[1][1];
    s2[0][1] = s[0][1];
    return eigenvalues(s2)[0];
  }
  return eigenvalues(s)[0];
}

// L2 projection of C eps(u_h) onto FE_Q(p): M s_c = int phi_i sigma_c(u_h), per component.
template <int dim>
void ElasticGrainProblem<dim>::recover_stress() {
  const QGauss<dim> quadrature(fe.degree + 1);
  FEValues<dim> fv_u(*mapping, fe, quadrature, update_gradients);
  FEValues<dim> fv_s(*mapping, fe_stress, quadrature, update_values | update_JxW_values);
  const unsigned int n_s = fe_stress.n_dofs_per_cell(), n_q = quadrature.size();
  const FEValuesExtractors::Vector displacement(0);

  DynamicSparsityPattern dsp(stress_relevant);
  DoFTools::make_sparsity_pattern(stress_dof_handler, dsp, stress_constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, stress_owned, mpi_communicator, stress_relevant);
  PETScWrappers::MPI::SparseMatrix mass;
  mass.reinit(stress_owned, stress_owned, dsp, mpi_communicator);
  std::vector<PETScWrappers::MPI::Vector> rhs(n_stress, PETScWrappers::MPI::Vector(stress_owned, mpi_communicator));

  FullMatrix<double> cell_mass(n_s, n_s);
  std::vector<Vector<double>> cell_rhs(n_stress, Vector<double>(n_s));
  std::vector<types::global_dof_index> indices(n_s);
  std::vector<SymmetricTensor<2, dim>> eps(n_q);
  const unsigned int comps3d[6] = {0, 1, 2, 3, 4, 5}, comps2d[3] = {0, 1, 5};
  const unsigned int* comps = dim == 2 ? comps2d : comps3d;
  double max_dev = 0;

  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const typename DoFHandler<dim>::active_cell_iterator scell(&triangulation, cell->level(), cell->index(), &stress_dof_handler);
    fv_u.reinit(cell);
    fv_s.reinit(scell);
    fv_u[displacement].get_function_symmetric_gradients(locally_relevant_solution, eps);
    cell_mass = 0;
    for (auto& r : cell_rhs) r = 0;
    for (unsigned int q = 0; q < n_q; ++q) {
      const SymmetricTensor<2, 3> s = raw_stress(eps[q]);
      if (prm.check_uniform_stress)
        for (unsigned int c = 0; c < 6; ++c)
          max_dev = std::max(max_dev, std::abs(s[voigt_i[c]][voigt_j[c]] - prm.expected_stress[c]));
      const double w = fv_s.JxW(q);
      for (unsigned int i = 0; i < n_s; ++i) {
        const double phi_i = fv_s.shape_value(i, q);
        for (unsigned int j = 0; j < n_s; ++j) cell_mass(i, j) += phi_i * fv_s.shape_value(j, q) * w;
        for (unsigned int c = 0; c < n_stress; ++c) cell_rhs[c](i) += phi_i * s[voigt_i[comps[c]]][voigt_j[comps[c]]] * w;
      }
    }
    scell->get_dof_indices(indices);
    stress_constraints.distribute_local_to_global(cell_mass, indices, mass);
    for (unsigned int c = 0; c < n_stress; ++c) stress_constraints.distribute_local_to_global(cell_rhs[c], indices, rhs[c]);
  }
  mass.compress(VectorOperation::add);
  for (auto& r : rhs) r.compress(VectorOperation::add);
  results.max_uniform_stress_deviation = Utilities::MPI::max(max_dev, mpi_communicator);

  PETScWrappers::PreconditionJacobi jacobi(mass);
  stress_ghosted.assign(n_stress, PETScWrappers::MPI::Vector(stress_owned, stress_relevant, mpi_communicator));
  std::vector<PETScWrappers::MPI::Vector> owned(n_stress, PETScWrappers::MPI::Vector(stress_owned, mpi_communicator));
  for (unsigned int c = 0; c < n_stress; ++c) {
    const double norm = rhs[c].l2_norm();
    if (norm > 0) {
      PetscOptionsSetValue(nullptr, "-ksp_norm_type", "unpreconditioned");
      SolverControl control(2000, 1e-13 * norm);
      PETScWrappers::SolverCG cg(control, mpi_communicator);
      cg.solve(mass, owned[c], rhs[c], jacobi);
    }
    stress_constraints.distribute(owned[c]);
    stress_ghosted[c] = owned[c];
  }

  // Principal stresses at the nodes of the recovered field (pointwise in the nodal values).
  const unsigned int n_principal = dim;
  std::vector<PETScWrappers::MPI::Vector> principal(n_principal, PETScWrappers::MPI::Vector(stress_owned, mpi_communicator));
  for (const auto idx : stress_owned) {
    SymmetricTensor<2, dim> s;
    for (unsigned int c = 0; c < n_stress; ++c) {
      const unsigned int vc = comps[c];
      s[voigt_i[vc] % dim][voigt_j[vc] % dim] = owned[c](idx);
    }
    const auto ev = eigenvalues(s);
    for (unsigned int k = 0; k < n_principal; ++k) principal[k](idx) = ev[k];
  }
  principal_ghosted.assign(n_principal, PETScWrappers::MPI::Vector(stress_owned, stress_relevant, mpi_communicator));
  for (unsigned int k = 0; k < n_principal; ++k) {
    principal[k].compress(VectorOperation::insert);
    principal_ghosted[k] = principal[k];
  }
}

template <int dim>
bool ElasticGrainProblem<dim>::local_stress_at(const Point<dim>& p, SymmetricTensor<2, 3>& s) const {
  std::pair<typename Triangulation<dim>::active_cell_iterator, Point<dim>> found;
  try {
    found = GridTools::find_active_cell_around_point(*cache, p);
  } catch (...) {
    return false;
  }
  if (found.first == triangulation.end() || found.first.state() != IteratorState::valid || !found.first->is_locally_owned())
    return false;
  const typename DoFHandler<dim>::active_cell_iterator scell(&triangulation, found.first->level(), found.first->index(),
                                                             &stress_dof_handler);
  const Point<dim> unit = GeometryInfo<dim>::project_to_unit_cell(found.second);
  std::vector<types::global_dof_index> indices(fe_stress.n_dofs_per_cell());
  scell->get_dof_indices(indices);
  const unsigned int comps3d[6] = {0, 1, 2, 3, 4, 5}, comps2d[3] = {0, 1, 5};
  const unsigned int* comps = dim == 2 ? comps2d : comps3d;
  s = 0;
  for (unsigned int c = 0; c < n_stress; ++c) {
    double v = 0;
    for (unsigned int k = 0; k < indices.size(); ++k) v += stress_ghosted[c](indices[k]) * fe_stress.shape_value(k, unit);
    s[voigt_i[comps[c]]][voigt_j[comps[c]]] = v;
  }
  return true;
}

template <int dim>
std::vector<SymmetricTensor<2, 3>> ElasticGrainProblem<dim>::stress_at_points(const std::vector<Point<dim>>& points,
                                                                              std::vector<bool>& found) const {
  const unsigned int n = points.size();
  std::vector<double> buf(7 * n, 0.0);
  for (unsigned int k = 0; k < n; ++k) {
    SymmetricTensor<2, 3> s;
    if (local_stress_at(points[k], s)) {
      buf[7 * k] = 1;
      for (unsigned int c = 0; c < 6; ++c) buf[7 * k + 1 + c] = s[voigt_i[c]][voigt_j[c]];
    }
  }
  Utilities::MPI::sum(buf, mpi_communicator, buf);
  std::vector<SymmetricTensor<2, 3>> out(n);
  found.assign(n, false);
  for (unsigned int k = 0; k < n; ++k)
    if (buf[7 * k] > 0) {
      found[k] = true;
      for (unsigned int c = 0; c < 6; ++c) out[k][voigt_i[c]][voigt_j[c]] = buf[7 * k + 1 + c] / buf[7 * k];
    }
  return out;
}

template <int dim>
void ElasticGrainProblem<dim>::evaluate_metrics() {
  const double d = prm.diameter;
  results.jaeger_stress = results.reference_force > 0 ? (dim == 3 ? results.reference_force / (d * d)
                                                                   : results.reference_force / (d * prm.thickness))
                                                      : 0.0;
  // Loading axis: the first load's direction (x axis in the prescribed mode).
  Tensor<1, 3> n;
  if (!prm.loads.empty()) {
    const Tensor<1, dim> nd = load_direction(0);
    for (unsigned int k = 0; k < dim; ++k) n[k] = nd[k];
  } else {
    n[0] = 1;
  }
  Tensor<1, 3> e1 = std::abs(n[2]) < 0.9 ? cross_product_3d(n, vec3(0, 0, 1)) : cross_product_3d(n, vec3(1, 0, 0));
  e1 /= e1.norm();
  const Tensor<1, 3> e2 = cross_product_3d(n, e1);
  auto transverse = [&](const SymmetricTensor<2, 3>& s) {
    const double a = e1 * (s * e1), b = e1 * (s * e2), c = e2 * (s * e2);
    if (dim == 2) return a;  // e1 is the in-plane normal to the axis
    return 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  };

  // Centre and axis profile.
  const unsigned int np = std::max(3u, prm.profile_points);
  std::vector<Point<dim>> points(np + 1);
  points[0] = Point<dim>();
  std::vector<double> s_of(np + 1, 0.0);
  for (unsigned int k = 0; k < np; ++k) {
    const double s = -radius * (1 - 1e-4) + 2 * radius * (1 - 1e-4) * k / (np - 1);
    s_of[k + 1] = s;
    for (unsigned int j = 0; j < dim; ++j) points[k + 1][j] = s * n[j];
  }
  std::vector<bool> found;
  const auto stress = stress_at_points(points, found);
  if (!found[0]) throw std::runtime_error("internal: centre point not found in the mesh");
  for (unsigned int c = 0; c < 6; ++c) results.centre_stress[c] = stress[0][voigt_i[c]][voigt_j[c]];
  results.centre_transverse = transverse(stress[0]);
  results.centre_axial = n * (stress[0] * n);
  results.axis_max_transverse = -std::numeric_limits<double>::max();
  for (unsigned int k = 1; k <= np; ++k) {
    if (!found[k]) continue;
    ProfilePoint pp{s_of[k], transverse(stress[k]), n * (stress[k] * n), max_principal(stress[k])};
    results.axis_profile.push_back(pp);
    if (pp.sigma_transverse > results.axis_max_transverse) {
      results.axis_max_transverse = pp.sigma_transverse;
      results.axis_max_transverse_s = pp.s;
    }
  }

  {
    const double depth = radius - std::abs(results.axis_max_transverse_s);
    Point<dim> peak;
    for (unsigned int j = 0; j < dim; ++j) peak[j] = results.axis_max_transverse_s * n[j];
    double h = 0;
    try {
      const auto c = GridTools::find_active_cell_around_point(*cache, peak);
      if (c.first != triangulation.end() && c.first.state() == IteratorState::valid && c.first->is_locally_owned())
        h = c.first->diameter();
    } catch (...) {
    }
    h = Utilities::MPI::max(h, mpi_communicator);
    const bool interior = !results.axis_profile.empty() &&
                          results.axis_max_transverse_s != results.axis_profile.front().s &&
                          results.axis_max_transverse_s != results.axis_profile.back().s;
    results.axis_max_cells_below_surface = h > 0 ? depth / h : 0.0;
    results.axis_max_resolved = interior && results.axis_max_cells_below_surface >= 1.0;
  }

  // Max principal stress over the grain (quadrature points of the recovered field), overall and
  // outside the exclusion zones |x - R n_i| < a_i + exclusion_distance.
  const QGauss<dim> quadrature(fe.degree + 2);
  FEValues<dim> fv(*mapping, fe_stress, quadrature, update_values | update_quadrature_points);
  std::vector<std::vector<double>> vals(n_stress, std::vector<double>(quadrature.size()));
  const unsigned int comps3d[6] = {0, 1, 2, 3, 4, 5}, comps2d[3] = {0, 1, 5};
  const unsigned int* comps = dim == 2 ? comps2d : comps3d;
  std::array<double, 4> best_away = {-std::numeric_limits<double>::max(), 0, 0, 0}, best_all = best_away;
  double max_dev_rec = 0;
  for (const auto& cell : stress_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fv.reinit(cell);
    for (unsigned int c = 0; c < n_stress; ++c) fv.get_function_values(stress_ghosted[c], vals[c]);
    for (const unsigned int q : fv.quadrature_point_indices()) {
      SymmetricTensor<2, 3> s;
      for (unsigned int c = 0; c < n_stress; ++c) s[voigt_i[comps[c]]][voigt_j[comps[c]]] = vals[c][q];
      if (prm.check_uniform_stress)
        for (unsigned int c = 0; c < 6; ++c)
          max_dev_rec = std::max(max_dev_rec, std::abs(s[voigt_i[c]][voigt_j[c]] - prm.expected_stress[c]));
      const double s1 = max_principal(s);
      const Point<dim>& x = fv.quadrature_point(q);
      std::array<double, 4> cand = {s1, x[0], x[1], dim == 3 ? x[dim - 1] : 0.0};
      if (s1 > best_all[0]) best_all = cand;
      bool excluded = false;
      for (unsigned int i = 0; i < prm.loads.size(); ++i)
        if (x.distance(Point<dim>(radius * load_direction(i))) < prm.loads[i].contact_radius + prm.exclusion_distance)
          excluded = true;
      if (!excluded && s1 > best_away[0]) best_away = cand;
    }
  }
  results.max_uniform_stress_deviation_recovered = Utilities::MPI::max(max_dev_rec, mpi_communicator);
  best_all = global_max_with_location(best_all, mpi_communicator);
  best_away = global_max_with_location(best_away, mpi_communicator);
  results.max_principal_overall = best_all[0];
  results.max_principal_overall_location = {best_all[1], best_all[2], best_all[3]};
  results.max_principal_away = best_away[0];
  results.max_principal_away_location = {best_away[1], best_away[2], best_away[3]};
}

template <int dim>
void ElasticGrainProblem<dim>::output_results() {
  if (prm.output_directory.empty() || !prm.write_vtu) return;
  DataOut<dim> data_out;
  std::vector<std::string> names(dim, "displacement");
  std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(dof_handler, locally_relevant_solution, names, interp);
  const char* names3d[6] = {"stress_xx", "stress_yy", "stress_zz", "stress_yz", "stress_xz", "stress_xy"};
  const char* names2d[3] = {"stress_xx", "stress_yy", "stress_xy"};
  for (unsigned int c = 0; c < n_stress; ++c)
    data_out.add_data_vector(stress_dof_handler, stress_ghosted[c], std::string(dim == 2 ? names2d[c] : names3d[c]));
  const char* pnames[3] = {"principal_stress_1", "principal_stress_2", "principal_stress_3"};
  for (unsigned int k = 0; k < principal_ghosted.size(); ++k)
    data_out.add_data_vector(stress_dof_handler, principal_ghosted[k], std::string(pnames[k]));
  data_out.build_patches(*mapping, fe.degree, DataOut<dim>::curved_inner_cells);
  try {
    const std::string master = data_out.write_vtu_with_pvtu_record(prm.output_directory + "/", "grain", 0, mpi_communicator, 1);
    results.files_written.push_back(master);
  } catch (const std::exception&) {  // deal.II's ExcIO: a full disk or a file-size limit
    throw OutputError(prm.output_directory + ": cannot write the VTU files grain_0.* (disk full?)");
  }
}


template class ElasticGrainProblem<2>;
template class ElasticGrainProblem<3>;

}  // namespace crushlab::fem
