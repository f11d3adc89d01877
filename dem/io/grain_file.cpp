#include "io/grain_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

#include "io/packing_file.hpp"
#include "io/record_reader.hpp"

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
  o.flush();
  if (!o) throw std::runtime_error(path + ": error while writing grain file (disk full?)");
}

GrainGeometry read_grain_file(const std::string& path) {
  RecordReader in(path, "grain file");
  GrainGeometry g;
  bool header = false;
  std::vector<long> bond_line, ball_line;
  std::map<std::pair<std::uint32_t, std::uint32_t>, long> seen;
  const double lim = 1e300;
  while (in.next(true)) {
    if (!header) {
      if (in.line().rfind("# crushlab macrograin v1", 0) != 0)
        in.fail("not a crushlab macrograin file (the first line must be '# crushlab macrograin v1')");
      header = true;
      continue;
    }
    if (in.is_comment()) {
      const auto eq = in.line().find(" = ");
      if (eq == std::string::npos || eq < 2) continue;  // a plain comment
      const std::string key = in.line().substr(2, eq - 2), value = in.line().substr(eq + 3);
      if (g.metadata.count(key)) in.fail("metadata '" + key + "' given twice");
      g.metadata[key] = value;
      if (key == "diameter_m") {
        double d = 0;
        if (!RecordReader::parse_number(value, d) || !(d > 0))
          in.fail("metadata diameter_m = '" + value + "' is not a positive finite number (allowed: (0, inf) m)");
        g.diameter = d;
      } else if (key == "height_m") {
        double h = 0;
        if (!RecordReader::parse_number(value, h) || !(h > 0))
          in.fail("metadata height_m = '" + value + "' is not a positive finite number (allowed: (0, inf) m)");
        g.height = h;
      } else if (key == "shape") {
        if (value != "sphere" && value != "cylinder") in.fail("metadata shape = '" + value + "' (allowed: sphere, cylinder)");
        g.cylinder = value == "cylinder";
      }
      continue;
    }
    const std::string& kind = in.field(0);
    if (kind == "ball") {
      in.expect_fields(5, "ball x y z r");
      g.centres.push_back({in.number(1, "ball x", -lim, lim), in.number(2, "ball y", -lim, lim), in.number(3, "ball z", -lim, lim)});
      g.radii.push_back(in.number(4, "ball radius r", 0, lim, true));
      ball_line.push_back(in.line_number());
      if (g.radii.size() % 1000000 == 0) check_memory_estimate(path, g.radii.size(), kBytesPerParticle, "micrograins (so far)");
    } else if (kind == "bond") {
      in.expect_fields(3, "bond i j");
      const std::uint64_t max_index = 1ull << 32;
      std::uint32_t i = in.index(1, "bond ball index i", max_index), j = in.index(2, "bond ball index j", max_index);
      if (i == j) in.fail("bond joins ball " + std::to_string(i) + " to itself");
      const auto key = std::make_pair(std::min(i, j), std::max(i, j));
      if (auto it = seen.find(key); it != seen.end())
        in.fail("bond " + std::to_string(i) + " " + std::to_string(j) + " given twice (first on line " +
                std::to_string(it->second) + ")");
      seen[key] = in.line_number();
      g.bonds.push_back({i, j});
      bond_line.push_back(in.line_number());
    } else {
      in.fail("unknown record '" + kind + "' (allowed: ball, bond, '#' comments)");
    }
  }
  if (!header) throw CaseError(path + ": empty file, not a crushlab macrograin file (first line '# crushlab macrograin v1')");
  if (g.radii.empty()) throw CaseError(path + ": no 'ball' records");
  for (std::size_t b = 0; b < g.bonds.size(); ++b) {
    const auto [i, j] = g.bonds[b];
    if (i >= g.radii.size() || j >= g.radii.size())
      throw CaseError(path + ":" + std::to_string(bond_line[b]) + ": bond " + std::to_string(i) + " " + std::to_string(j) +
                      " refers to a missing ball (allowed: indices in [0, " + std::to_string(g.radii.size() - 1) + "])");
  }
  if (g.cylinder) {
    if (!(g.diameter > 0) || !(g.height > 0))
      throw CaseError(path + ": a cylinder specimen (metadata shape = cylinder) needs diameter_m and height_m");
    const double R = 0.5 * g.diameter, H = 0.5 * g.height;
    for (std::size_t i = 0; i < g.radii.size(); ++i) {
      const Vec3& c = g.centres[i];
      if (std::hypot(c.x, c.y) > R * (1 + 1e-9) || std::abs(c.z) > H * (1 + 1e-9)) {
        char b[256];
        std::snprintf(b, sizeof b, ": ball %zu at (%g, %g, %g) m lies outside the cylinder of diameter_m %g and height_m %g", i,
                      c.x, c.y, c.z, g.diameter, g.height);
        throw CaseError(path + b);
      }
    }
  } else if (g.diameter > 0) {
    // The grain is centred on its sphere: every ball centre lies inside it (both trim rules).
    const double R = 0.5 * g.diameter;
    for (std::size_t i = 0; i < g.radii.size(); ++i)
      if (norm(g.centres[i]) > R * (1 + 1e-9)) {
        char b[256];
        std::snprintf(b, sizeof b, ": metadata diameter_m = %g is smaller than the grain (ball %zu lies %g m from the centre)",
                      g.diameter, i, norm(g.centres[i]));
        throw CaseError(path + b);
      }
  }
  check_distinct_centres(path, g.centres, g.radii, ball_line, "ball");
  if (g.diameter > 0) {
    // a ball larger than its grain, or a grain far larger than its balls reach (both would make
    // the platens, the box or the time step of a test nonsense)
    double reach = 0;
    for (std::size_t i = 0; i < g.radii.size(); ++i) {
      if (g.radii[i] > 0.5 * g.diameter) {
        char b[200];
        std::snprintf(b, sizeof b, ":%ld: ball radius %g m is larger than the grain (allowed: at most diameter_m / 2 = %g m)",
                      ball_line[i], g.radii[i], 0.5 * g.diameter);
        throw CaseError(path + b);
      }
      reach = std::max(reach, (g.cylinder ? std::hypot(g.centres[i].x, g.centres[i].y) : norm(g.centres[i])) + g.radii[i]);
    }
    if (reach < 0.25 * g.diameter) {
      char b[240];
      std::snprintf(b, sizeof b, ": metadata diameter_m = %g m, but the balls reach only %g m from the centre (allowed: a "
                    "diameter_m at most 4 x the balls' reach, i.e. <= %g m)", g.diameter, reach, 4 * reach);
      throw CaseError(path + b);
    }
  }
  return g;
}

}  // namespace crushlab
