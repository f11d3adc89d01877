// Hdf5File: a minimal writer over the HDF5 C API: groups are created on demand from '/'-paths,
// datasets are double or integer arrays of shape (rows) or (rows, cols); attributes are strings or
// numbers (a scalar double).
// Layout kExact stores doubles as doubles and integers as int64; kCompact (large snapshots, e.g.
// the oedometer's every load step) stores doubles as float32 (7 digits), integers in the
// smallest type that holds them, chunked, shuffled and deflated. Hdf5Reader reads both (HDF5
// converts to double / int64).
// Every HDF5 call is checked; failures are one OutputError naming the file (HDF5's own error
// printing is switched off).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

enum class Hdf5Layout { kExact, kCompact };

class Hdf5File {
 public:
  explicit Hdf5File(const std::string& path, Hdf5Layout layout = Hdf5Layout::kExact);  // creates (truncates) the file
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  void write(const std::string& path, const std::vector<double>& v, std::size_t cols = 1,
             const std::string& unit = "");
  void write(const std::string& path, const std::vector<Vec3>& v, const std::string& unit = "");
  void write(const std::string& path, const std::vector<std::int64_t>& v);
  void attribute(const std::string& object, const std::string& name, const std::string& value);
  void number_attribute(const std::string& object, const std::string& name, double value);  // a scalar double
  // Completes the file (every error of a write shows here at the latest): OutputError. Call it
  // before the file counts as written; the destructor closes silently.
  void close();

 private:
  long long file_ = -1;
  std::string path_;
  bool compact_ = false;
};

// Reads what Hdf5File writes: datasets of doubles, int64 and (rows, 3) doubles, string and number
// attributes. Errors (missing file, dataset of another type or shape) are CaseError naming the
// file and the dataset.
class Hdf5Reader {
 public:
  explicit Hdf5Reader(const std::string& path);
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;
  bool has(const std::string& dataset) const;
  std::vector<double> doubles(const std::string& dataset) const;
  std::vector<std::int64_t> integers(const std::string& dataset) const;
  std::vector<Vec3> vectors(const std::string& dataset) const;
  std::string attribute(const std::string& object, const std::string& name) const;
  // A number attribute; a string attribute holding a number (how files before 2026-12-25 stored
  // numbers, e.g. "101.753735": std::to_string's 6 decimals) is read too.
  double number_attribute(const std::string& object, const std::string& name) const;

 private:
  long long file_ = -1;
  std::string path_;
};

}  // namespace crushlab
