#include "io/packing_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <vector>
#include <sstream>

#include "io/record_reader.hpp"

namespace crushlab {

PackingFile read_packing_file(const std::string& path) {
  RecordReader in(path, "packing file");
  PackingFile f;
  std::vector<long> line;  // of each particle
  while (in.next(true)) {
    if (in.is_comment()) {
      // "# ... box Lx Ly Lz": three positive, finite extents
      std::istringstream s(in.line().substr(in.line().find('#') + 1));
      std::string w;
      while (s >> w && w != "box") {
      }
      if (w != "box") continue;
      std::string t[3];
      // "box" followed by something that is not a number is an ordinary comment
      auto numeric = [](const std::string& x) {
        if (x.empty()) return false;
        std::string l;
        for (char ch : x) l += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        return std::string("+-.0123456789").find(l[0]) != std::string::npos || l.rfind("nan", 0) == 0 || l.rfind("inf", 0) == 0;
      };
      if (!(s >> t[0]) || !numeric(t[0])) continue;
      if (!(s >> t[1] >> t[2])) in.fail("box header: expected '# box Lx Ly Lz' with three extents [m]");
      for (int d = 0; d < 3; ++d) {
        double v = 0;
        if (!RecordReader::parse_number(t[d], v) || !(v > 0))
          in.fail("box header: extent '" + t[d] + "' is not a positive finite number (allowed: (0, inf) m)");
        f.box[d] = v;
      }
      if (f.has_box) in.fail("box header given twice");
      f.has_box = true;
      continue;
    }
    in.expect_fields(4, "x y z r");
    const double lim = 1e300;
    f.centres.push_back({in.number(0, "x", -lim, lim), in.number(1, "y", -lim, lim), in.number(2, "z", -lim, lim)});
    f.radii.push_back(in.number(3, "radius r", 0, lim, true));
    line.push_back(in.line_number());
    if (f.radii.size() % 1000000 == 0) check_memory_estimate(path, f.radii.size(), kBytesPerParticle, "particles (so far)");
  }
  if (f.radii.empty()) throw CaseError(path + ": no particles in packing file");
  check_distinct_centres(path, f.centres, f.radii, line, "particle");
  if (f.has_box)  // the box holds every particle: centres in [0, L], radii below half the smallest extent
    for (std::size_t i = 0; i < f.radii.size(); ++i) {
      const Vec3& c = f.centres[i];
      const double lmin = std::min({f.box[0], f.box[1], f.box[2]});
      char b[240];
      if (c.x < 0 || c.y < 0 || c.z < 0 || c.x > f.box[0] || c.y > f.box[1] || c.z > f.box[2]) {
        std::snprintf(b, sizeof b, ":%ld: particle %zu at (%g, %g, %g) m lies outside the box (allowed: [0, %g] x [0, %g] x [0, %g] m)",
                      line[i], i, c.x, c.y, c.z, f.box[0], f.box[1], f.box[2]);
        throw CaseError(path + b);
      }
      if (f.radii[i] >= 0.5 * lmin) {
        std::snprintf(b, sizeof b, ":%ld: particle %zu has radius %g m (allowed: less than half the box's smallest extent, %g m)",
                      line[i], i, f.radii[i], 0.5 * lmin);
        throw CaseError(path + b);
      }
    }
  return f;
}

}  // namespace crushlab
