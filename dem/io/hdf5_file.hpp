// Hdf5File: a minimal writer over the HDF5 C API: groups are created on demand from '/'-paths,
// datasets are double or integer arrays of shape (rows) or (rows, cols), strings are attributes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

class Hdf5File {
 public:
  explicit Hdf5File(const std::string& path);  // creates (truncates) the file
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  void write(const std::string& path, const std::vector<double>& v, std::size_t cols = 1,
             const std::string& unit = "");
  void write(const std::string& path, const std::vector<Vec3>& v, const std::string& unit = "");
  void write(const std::string& path, const std::vector<std::int64_t>& v);
  void attribute(const std::string& object, const std::string& name, const std::string& value);

 private:
  long long file_ = -1;
  std::string path_;
};

}  // namespace crushlab
