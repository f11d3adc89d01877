// Grain files: the geometry of a generated macrograin (report §2 step 6), loaded by experiments.
//
//   # crushlab macrograin v1
//   # <key> = <value>            metadata (diameter, seed, counts, ...)
//   ball <x> <y> <z> <r>         one per micrograin [m], centred on the grain centre
//   bond <i> <j>                 one per parallel bond (ball indices, 0-based)
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

struct GrainGeometry {
  std::vector<Vec3> centres;
  std::vector<double> radii;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bonds;
  std::map<std::string, std::string> metadata;
};

void write_grain_file(const std::string& path, const GrainGeometry& g);
// Throws std::runtime_error naming the file and line on malformed input.
GrainGeometry read_grain_file(const std::string& path);

}  // namespace crushlab
