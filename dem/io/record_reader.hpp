// RecordReader: the one discipline for line-oriented input files (packing files, grain files):
// every line is either blank, a '#' comment, or a record whose every field is parsed completely
// and checked; anything else is an error "<file>:<line>: <what> (allowed: ...)" (CaseError,
// exit 1). The file must be a regular file (not a folder, device or pipe), its lines at most
// kMaxLine characters. Numbers must be finite decimals (no nan, inf, 1e400, hex) and in range; indices are parsed as
// integers and checked against their bound before they are narrowed.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "io/case_error.hpp"

namespace crushlab {

class RecordReader {
 public:
  // `kind` names the file type in messages ("packing file", "grain file").
  RecordReader(std::string path, std::string kind);
  // Advances to the next record (skipping blank lines); comment lines are returned too when
  // `comments` is true (then is_comment() tells). Returns false at the end of the file.
  bool next(bool comments = false);
  bool is_comment() const { return comment_; }
  const std::string& line() const { return line_; }   // the whole line
  long line_number() const { return number_; }
  std::size_t fields() const { return fields_.size(); }
  const std::string& field(std::size_t i) const { return fields_.at(i); }
  // Requires exactly n fields; `format` is what the line should look like.
  void expect_fields(std::size_t n, const std::string& format) const;
  // Field i as a finite number in [lo, hi] (open bounds when the flags say so).
  double number(std::size_t i, const std::string& what, double lo, double hi, bool lo_open = false, bool hi_open = false) const;
  // Field i as an integer in [0, count): an index.
  std::uint32_t index(std::size_t i, const std::string& what, std::uint64_t count) const;
  [[noreturn]] void fail(const std::string& problem) const;
  static constexpr std::size_t kMaxLine = 4096;  // longer lines are refused (and quoted cut short)
  const std::string& path() const { return path_; }

  // Parses s completely as a finite number (no trailing characters); false otherwise.
  static bool parse_number(const std::string& s, double& v);

 private:
  std::string path_, kind_;
  std::ifstream in_;
  std::string line_;
  long number_ = 0;
  bool comment_ = false;
  std::vector<std::string> fields_;
};

// Refuses two balls whose centres are closer than 1e-3 of the sum of their radii (one ball given
// twice: the contact normal is undefined), naming both lines; `lines[i]` is ball i's line.
void check_distinct_centres(const std::string& path, const std::vector<Vec3>& centres, const std::vector<double>& radii,
                            const std::vector<long>& lines, const std::string& what);

// Refuses a set-up whose memory estimate exceeds what this machine has (physical memory):
// "<what>: <count> <items> need about X GB, more than the Y GB of this machine".
void check_memory_estimate(const std::string& what, double count, double bytes_per_item, const std::string& items);

}  // namespace crushlab
