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
  double diameter = 0;  // metadata diameter_m, validated (0 when the file does not give it) [m]
  // metadata shape: "sphere" (a macrograin; the default when absent) or "cylinder" (a material
  // specimen for crushlab calibrate: axis z, diameter_m across, height_m along z, centred)
  bool cylinder = false;
  double height = 0;    // metadata height_m of a cylinder [m]
};

void write_grain_file(const std::string& path, const GrainGeometry& g);
// Strict reader (io/record_reader.hpp): header first, every record complete and finite, radii
// > 0, bond indices checked before narrowing and against the balls, no self or duplicate bonds,
// diameter_m (when given) positive, finite and enclosing every ball centre (a cylinder: radially
// and within height_m / 2 along z). Throws CaseError naming the file and line.
GrainGeometry read_grain_file(const std::string& path);

}  // namespace crushlab
