#include "io/grain_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace crushlab {

void write_grain_file(const std::string& path, const GrainGeometry& g) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot write grain file");
  o.precision(17);
  o << "# crushlab macrograin v1\n";
  for (const auto& [k, v] : g.metadata) o << "# " << k << " = " << v << "\n";
  for (std::size_t i = 0; i < g.radii.size(); ++i)
    o << "ball " << g.centres[i].x << " " << g.centres[i].y << " " << g.centres[i].z << " " << g.radii[i] << "\n";
  for (const auto& [i, j] : g.bonds) o << "bond " << i << " " << j << "\n";
  if (!o) throw std::runtime_error(path + ": error while writing grain file");
}

GrainGeometry read_grain_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open grain file");
  GrainGeometry g;
  std::string line;
  long n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    auto fail = [&](const std::string& what) { throw std::runtime_error(path + ":" + std::to_string(n) + ": " + what); };
    if (line.rfind("# crushlab macrograin v1", 0) == 0) {
      header = true;
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto eq = line.find(" = ");
      if (eq != std::string::npos) g.metadata[line.substr(2, eq - 2)] = line.substr(eq + 3);
      continue;
    }
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "ball") {
      Vec3 x;
      double r;
      if (!(ls >> x.x >> x.y >> x.z >> r)) fail("expected 'ball x y z r'");
      if (!(r > 0)) fail("radius must be > 0");
      g.centres.push_back(x);
      g.radii.push_back(r);
    } else if (kind == "bond") {
      long i, j;
      if (!(ls >> i >> j)) fail("expected 'bond i j'");
      if (i < 0 || j < 0 || i == j) fail("bond must join two different balls");
      g.bonds.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    } else {
      fail("unknown record '" + kind + "' (expected ball or bond)");
    }
  }
  if (!header) throw std::runtime_error(path + ": not a crushlab macrograin file (first line '# crushlab macrograin v1')");
  for (const auto& [i, j] : g.bonds)
    if (i >= g.radii.size() || j >= g.radii.size()) throw std::runtime_error(path + ": bond refers to a missing ball");
  return g;
}

}  // namespace crushlab
