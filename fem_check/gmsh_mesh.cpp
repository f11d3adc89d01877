// gmsh mesh generation for the FEM grain stress verifier: see gmsh_mesh.hpp and the comments
// at the head of meshes/sphere.geo and meshes/disc.geo (geometry, grading, subdivision).
#include "gmsh_mesh.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

#ifndef CRUSHLAB_MESHES_DIR
#define CRUSHLAB_MESHES_DIR "meshes"
#endif

namespace crushlab::fem {

namespace fs = std::filesystem;

std::string default_geo_file(unsigned int dim) {
  return std::string(CRUSHLAB_MESHES_DIR) + (dim == 2 ? "/disc.geo" : "/sphere.geo");
}

namespace {

// Single-quoted shell word.
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

}  // namespace

std::string run_gmsh(const GmshRequest& q) {
  const std::string geo = q.geo_file.empty() ? default_geo_file(q.dim) : q.geo_file;
  if (!fs::exists(geo)) throw std::runtime_error("gmsh geometry file " + geo + " not found (mesh.gmsh_geo)");
  if (!(q.diameter > 0 && q.size_far > 0 && q.size_load > 0 && q.grading_distance >= 0))
    throw std::runtime_error("gmsh mesh sizes must be positive");
  std::error_code ec;
  fs::create_directories(q.directory, ec);
  if (ec) throw std::runtime_error("cannot create the mesh directory " + q.directory + ": " + ec.message());
  const std::string msh = (fs::path(q.directory) / "grain.msh").string();
  const std::string log = (fs::path(q.directory) / "gmsh.log").string();
  const std::string loads = (fs::path(q.directory) / "loads.geo").string();
  fs::remove(msh, ec);
  {
    std::ofstream f(loads);
    f << "// load points for " << geo << ": unit direction (x, y, z), contact radius [m]\nload_points[] = {";
    for (size_t i = 0; i < q.load_points.size(); ++i)
      for (int k = 0; k < 4; ++k) f << (i + k ? ", " : "") << number(q.load_points[i][k]);
    f << "};\n";
    if (!f) throw std::runtime_error("cannot write " + loads);
  }
  std::ostringstream cmd;
  cmd << quote(q.executable) << " " << quote(geo) << " -" << q.dim << " -format msh22 -nopopup"
      << " -setnumber d " << number(q.diameter) << " -setnumber h_far " << number(q.size_far) << " -setnumber h_load "
      << number(q.size_load) << " -setnumber grading " << number(q.grading_distance);
  if (!q.load_points.empty()) cmd << " -setstring load_file " << quote(fs::absolute(loads).string());
  cmd << " -o " << quote(msh) << " > " << quote(log) << " 2>&1";
  const int status = std::system(cmd.str().c_str());
  const int code = status == -1 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (code == 127)
    throw std::runtime_error("gmsh executable '" + q.executable +
                             "' not found (install the Debian package gmsh, or set mesh.gmsh_executable)");
  // gmsh reports geometry/meshing errors as "Error   : ..." lines (exit code not always != 0).
  std::string first_error;
  {
    std::ifstream f(log);
    std::string line;
    while (std::getline(f, line))
      if (line.rfind("Error", 0) == 0) {
        first_error = line;
        break;
      }
  }
  if (code != 0 || !first_error.empty() || !fs::exists(msh) || fs::file_size(msh) == 0) {
    std::ostringstream msg;
    msg << "gmsh failed on " << geo << " (exit code " << code << ")";
    if (!first_error.empty()) msg << ": " << first_error;
    msg << "; command: " << cmd.str();
    throw std::runtime_error(msg.str());
  }
  return msh;
}

}  // namespace crushlab::fem
