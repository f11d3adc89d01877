#include "io/packing_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace crushlab {

PackingFile read_packing_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open packing file");
  PackingFile f;
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) {
      const std::string comment = line.substr(hash + 1);
      const auto b = comment.find("box");
      if (b != std::string::npos) {
        std::istringstream bs(comment.substr(b + 3));
        if (bs >> f.box.x >> f.box.y >> f.box.z) f.has_box = true;
      }
      line = line.substr(0, hash);
    }
    std::istringstream ls(line);
    double x, y, z, r;
    if (!(ls >> x)) continue;  // blank line
    if (!(ls >> y >> z >> r))
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected 'x y z r' (4 numbers)");
    std::string extra;
    if (ls >> extra) throw std::runtime_error(path + ":" + std::to_string(lineno) + ": unexpected '" + extra + "' after 'x y z r'");
    if (!(r > 0.0))
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": radius must be > 0 m, got " + std::to_string(r));
    f.centres.push_back({x, y, z});
    f.radii.push_back(r);
  }
  if (f.radii.empty()) throw std::runtime_error(path + ": no particles in packing file");
  return f;
}

}  // namespace crushlab
