#include "io/record_reader.hpp"

#include "io/results_folder.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <numeric>
#include <sstream>

namespace crushlab {

RecordReader::RecordReader(std::string path, std::string kind) : path_(std::move(path)), kind_(std::move(kind)) {
  std::error_code ec;
  refuse_non_regular_input(path_, "a " + kind_);
  in_.open(path_);
  if (!in_) throw CaseError(path_ + ": cannot open " + kind_ + (std::filesystem::exists(path_, ec) ? "" : " (no such file)"));
  note_input_file(path_);
}

namespace {
// A line quoted in a message: at most 80 characters.
std::string shortened(const std::string& line) { return line.size() <= 80 ? line : line.substr(0, 77) + "..."; }
}  // namespace

bool RecordReader::next(bool comments) {
  while (std::getline(in_, line_)) {
    ++number_;
    if (line_.size() > kMaxLine)
      fail("line of " + std::to_string(line_.size()) + " characters (allowed: at most " + std::to_string(kMaxLine) + "): '" +
           shortened(line_) + "'");
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    std::size_t b = line_.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    comment_ = line_[b] == '#';
    if (comment_ && !comments) continue;
    fields_.clear();
    if (!comment_) {
      std::istringstream s(line_);
      std::string f;
      while (s >> f) {
        if (f[0] == '#') break;  // trailing comment
        fields_.push_back(f);
      }
    }
    return true;
  }
  if (in_.bad()) throw CaseError(path_ + ": read error in " + kind_);
  return false;
}

void RecordReader::fail(const std::string& problem) const {
  throw CaseError(path_ + ":" + std::to_string(number_) + ": " + problem);
}

void RecordReader::expect_fields(std::size_t n, const std::string& format) const {
  if (fields_.size() != n)
    fail("expected '" + format + "' (" + std::to_string(n) + " fields), got " + std::to_string(fields_.size()) +
         " field(s): '" + shortened(line_) + "'");
}

bool RecordReader::parse_number(const std::string& s, double& v) {
  if (s.empty() || s.find_first_of("xX") != std::string::npos) return false;  // decimal only (no 0x1p-20)
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

double RecordReader::number(std::size_t i, const std::string& what, double lo, double hi, bool lo_open, bool hi_open) const {
  double v = 0;
  auto range = [&] {
    std::ostringstream r;
    r << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    return r.str();
  };
  if (!parse_number(field(i), v))
    fail(what + ": '" + shortened(field(i)) + "' is not a finite number (a decimal in double precision; allowed: " + range() + ")");
  if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi)))
    fail(what + ": " + field(i) + " is out of range (allowed: " + range() + ")");
  return v;
}

std::uint32_t RecordReader::index(std::size_t i, const std::string& what, std::uint64_t count) const {
  const std::string& s = field(i);
  bool digits = !s.empty();
  for (char c : s) digits = digits && c >= '0' && c <= '9';
  const std::string allowed = " (allowed: integers in [0, " + std::to_string(count > 0 ? count - 1 : 0) + "])";
  if (!digits || s.size() > 18) fail(what + ": '" + shortened(s) + "' is not an index" + allowed);
  const std::uint64_t v = std::strtoull(s.c_str(), nullptr, 10);
  if (v >= count) fail(what + ": " + s + " is out of range" + allowed);
  return static_cast<std::uint32_t>(v);
}

void check_memory_estimate(const std::string& what, double count, double bytes_per_item, const std::string& items) {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return;
  const double have = static_cast<double>(pages) * static_cast<double>(page);
  const double need = count * bytes_per_item;
  if (!std::isfinite(need)) throw CaseError(what + ": the sizes overflow (the count of " + items + " is not a finite number)");
  if (!(need <= 0.8 * have)) {
    char b[256];
    std::snprintf(b, sizeof b, ": %.3g %s need about %.3g GB, more than the %.3g GB this machine can give (limit 80%% of %.3g GB)",
                  count, items.c_str(), need / 1e9, 0.8 * have / 1e9, have / 1e9);
    throw CaseError(what + b);
  }
}

void check_distinct_centres(const std::string& path, const std::vector<Vec3>& c, const std::vector<double>& r,
                            const std::vector<long>& lines, const std::string& what) {
  // sorted along a direction no lattice row follows, neighbours within the largest threshold
  const Vec3 u = Vec3{1.0, std::sqrt(2.0), M_PI} / std::sqrt(3.0 + M_PI * M_PI);
  std::vector<std::size_t> order(c.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<double> p(c.size());
  double r_max = 0;
  for (std::size_t i = 0; i < c.size(); ++i) p[i] = dot(c[i], u), r_max = std::max(r_max, r[i]);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size() && p[order[b]] - p[order[a]] <= 2e-3 * r_max; ++b) {
      const std::size_t i = std::min(order[a], order[b]), j = std::max(order[a], order[b]);
      if (norm(c[i] - c[j]) < 1e-3 * (r[i] + r[j]))
        throw CaseError(path + ":" + std::to_string(lines[j]) + ": " + what + " " + std::to_string(j) + " has the centre of " + what +
                        " " + std::to_string(i) + " (line " + std::to_string(lines[i]) + ") within 1e-3 of their radii: the same " +
                        what + " twice? (allowed: centres further apart)");
    }
}

}  // namespace crushlab
