#include "grain_problem.hpp"
#include "analytic.hpp"
#include <cstdio>
#include <cmath>
#include <cstdlib>
using namespace crushlab::fem;
int main(int argc, char** argv) {
  if (argc < 6) return 0;
  MpiSession mpi(argc, argv);
  int dim = atoi(argv[1]); int g = atoi(argv[2]); int l = atoi(argv[3]); double alpha_deg = atof(argv[4]); double nu = atof(argv[5]);
  GrainProblemParameters p; p.dim = dim; p.global_refinements = g; p.local_refinements = l; p.poisson_ratio = nu; p.verbose = true;
  const double R = p.diameter/2, a = R*std::sin(alpha_deg*M_PI/180);
  ContactLoad L; L.force = 100; L.contact_radius = a; L.profile = alpha_deg > 0 ? PressureProfile::uniform : PressureProfile::point;
  if (dim==3) { L.direction={0,0,1}; p.loads.push_back(L); L.direction={0,0,-1}; p.loads.push_back(L);}
  else { L.direction={0,1,0}; p.loads.push_back(L); L.direction={0,-1,0}; p.loads.push_back(L);}
  if (argc > 6) { p.fe_degree = p.mapping_degree = atoi(argv[6]); }
  if (argc > 7) p.mapping_degree = atoi(argv[7]);
  auto r = solve_grain_problem(p);
  double ref;
  if (dim == 3) {
    if (alpha_deg > 0) { auto s = analytic::SphereSeriesSolution::uniform_caps(R, p.youngs_modulus, nu, 100, alpha_deg*M_PI/180, 200); ref = s.axis_stress(0)[0]; }
    else ref = analytic::sphere_point_load_centre_coefficient(nu) * 100 / (p.diameter*p.diameter);
  } else {
    ref = alpha_deg > 0 ? analytic::hondros_loaded_diameter(100, R, 1.0, alpha_deg*M_PI/180, 0)[0] : analytic::brazilian_point_load_loaded_diameter(100, R, 1.0, 0)[0];
  }
  if (MpiSession::rank()==0)
  printf("dim %d g %d l %d alpha %g nu %g: cells %u dofs %u it %u  centre xx %.6g ref %.6g err %.4e | axial %.5g  axmax %.5g at %.3g  away %.5g  imb %.2e  asm %.2f t %.2f s solve %.2f mem %.0f MB\n",
    dim, g, l, alpha_deg, nu, r.n_cells, r.n_dofs, r.cg_iterations, r.centre_stress[0], ref, r.centre_stress[0]/ref-1, r.centre_axial, r.axis_max_transverse, r.axis_max_transverse_s, r.max_principal_away, r.relative_imbalance, r.assemble_seconds, r.total_seconds, r.solve_seconds, r.peak_rss_mb);
}
