// gmsh mesh generation for the FEM grain stress verifier (plain C++, no deal.II): runs the
// gmsh executable on meshes/sphere.geo (3D) or meshes/disc.geo (2D) with the grain diameter,
// the graded element sizes and the load points, and returns the MSH 2.2 ASCII file it wrote
// (all hexahedra / quadrilaterals, see the .geo files). grain_problem.cpp reads it with
// dealii::GridIn::read_msh.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace crushlab::fem {

struct GmshRequest {
  unsigned int dim = 3;
  double diameter = 4e-3;
  double size_far = 1e-3;       // element size away from the loads (requested; the hexahedra
                                // / quadrilaterals after subdivision are about half of it)
  double size_load = 0.3e-3;    // element size at the load points
  double grading_distance = 1e-3;  // distance over which the size grows from size_load to size_far
  // Per load: outward unit direction (x, y, z) and contact radius a (0: point load).
  std::vector<std::array<double, 4>> load_points;
  std::string geo_file;         // empty: default_geo_file(dim)
  std::string executable = "gmsh";
  std::string directory;        // where grain.msh, loads.geo and gmsh.log are written (created)
};

// The .geo file shipped in meshes/ (absolute path of the source tree, set at build time).
std::string default_geo_file(unsigned int dim);

// Runs gmsh; returns the path of the written .msh. Throws std::runtime_error naming the
// executable / geo file and the first error line of gmsh's log if gmsh is missing or fails.
std::string run_gmsh(const GmshRequest& request);

}  // namespace crushlab::fem
