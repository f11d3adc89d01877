#include "io/hdf5_file.hpp"

#include "io/results_folder.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "io/case_error.hpp"

namespace crushlab {
namespace {

// HDF5 prints its own error stack (hundreds of lines on a full disk) unless told not to; every
// call here is checked and turned into one OutputError instead.
void silence_hdf5() {
  static const bool done = [] {
    // A file whose writes failed (full disk) cannot be closed cleanly; HDF5's own exit handler
    // would try again on a file already removed and crash the process after our clear error.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

hid_t link_props() {
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  return lcpl;
}

// One dataset of `rows` x `cols` values of memory type `mem`, stored as `stored` (HDF5 converts);
// chunked, shuffled and deflated when `compress` (and the zlib filter is there).
void write_raw(hid_t file, const std::string& file_path, const std::string& path, hid_t mem, hid_t stored, const void* data,
               std::size_t rows, std::size_t cols, bool compress) {
  const hsize_t dims[2] = {rows, cols};
  hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  hid_t lcpl = link_props();
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (compress && rows * cols >= 1024 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    const hsize_t chunk[2] = {std::min<hsize_t>(rows, 1 << 16), cols};
    H5Pset_chunk(dcpl, cols == 1 ? 1 : 2, chunk);
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 4);
  }
  hid_t ds = H5Dcreate2(file, path.c_str(), stored, space, lcpl, dcpl, H5P_DEFAULT);
  H5Pclose(dcpl);
  H5Pclose(lcpl);
  if (ds < 0) {
    H5Sclose(space);
    throw OutputError(file_path + ": cannot create dataset " + path + " (disk full?)");
  }
  herr_t st = rows > 0 ? H5Dwrite(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  H5Dclose(ds);
  H5Sclose(space);
  if (st < 0) throw OutputError(file_path + ": cannot write dataset " + path + " (disk full?)");
}

// The smallest little-endian integer type that holds every value of v.
hid_t smallest_integer_type(const std::vector<std::int64_t>& v) {
  std::int64_t lo = 0, hi = 0;
  for (std::int64_t x : v) lo = std::min(lo, x), hi = std::max(hi, x);
  if (lo >= INT8_MIN && hi <= INT8_MAX) return H5T_STD_I8LE;
  if (lo >= INT16_MIN && hi <= INT16_MAX) return H5T_STD_I16LE;
  if (lo >= INT32_MIN && hi <= INT32_MAX) return H5T_STD_I32LE;
  return H5T_STD_I64LE;
}

}  // namespace

Hdf5File::Hdf5File(const std::string& path, Hdf5Layout layout) : path_(path), compact_(layout == Hdf5Layout::kCompact) {
  silence_hdf5();
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw OutputError(path + ": cannot create HDF5 file");
}

void Hdf5File::close() {
  if (file_ < 0) return;
  const herr_t st = H5Fclose(static_cast<hid_t>(file_));
  file_ = -1;
  if (st < 0) throw OutputError(path_ + ": cannot complete the HDF5 file (disk full?)");
}

Hdf5File::~Hdf5File() {
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));  // after an error: the file is discarded anyway
}

void Hdf5File::write(const std::string& path, const std::vector<double>& v, std::size_t cols,
                     const std::string& unit) {
  write_raw(static_cast<hid_t>(file_), path_, path, H5T_NATIVE_DOUBLE, compact_ ? H5T_IEEE_F32LE : H5T_NATIVE_DOUBLE, v.data(),
            v.size() / cols, cols, compact_);
  if (!unit.empty()) attribute(path, "unit", unit);
}

void Hdf5File::write(const std::string& path, const std::vector<Vec3>& v, const std::string& unit) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  write_raw(static_cast<hid_t>(file_), path_, path, H5T_NATIVE_DOUBLE, compact_ ? H5T_IEEE_F32LE : H5T_NATIVE_DOUBLE, v.data(),
            v.size(), 3, compact_);
  if (!unit.empty()) attribute(path, "unit", unit);
}

void Hdf5File::write(const std::string& path, const std::vector<std::int64_t>& v) {
  write_raw(static_cast<hid_t>(file_), path_, path, H5T_NATIVE_INT64, compact_ ? smallest_integer_type(v) : H5T_NATIVE_INT64,
            v.data(), v.size(), 1, compact_);
}

void Hdf5File::attribute(const std::string& object, const std::string& name, const std::string& value) {
  hid_t f = static_cast<hid_t>(file_);
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate_by_name(f, object.c_str(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) {
    H5Sclose(space);
    H5Tclose(type);
    throw OutputError(path_ + ": cannot write attribute " + object + "@" + name + " (disk full?)");
  }
  const herr_t st = H5Awrite(attr, type, value.c_str());
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
  if (st < 0) throw OutputError(path_ + ": cannot write attribute " + object + "@" + name + " (disk full?)");
}

void Hdf5File::number_attribute(const std::string& object, const std::string& name, double value) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate_by_name(static_cast<hid_t>(file_), object.c_str(), name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT);
  H5Sclose(space);
  const herr_t st = attr < 0 ? -1 : H5Awrite(attr, H5T_NATIVE_DOUBLE, &value);
  if (attr >= 0) H5Aclose(attr);
  if (st < 0) throw OutputError(path_ + ": cannot write attribute " + object + "@" + name + " (disk full?)");
}

// --- reading -------------------------------------------------------------------------------------
namespace {

std::vector<hsize_t> dataset_dims(hid_t ds) {
  hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  return dims;
}

}  // namespace

Hdf5Reader::Hdf5Reader(const std::string& path) : path_(path) {
  refuse_non_regular_input(path, "an HDF5 file");
  silence_hdf5();
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw CaseError(path + ": cannot open as an HDF5 file");
  note_input_file(path);
}

Hdf5Reader::~Hdf5Reader() {
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));
}

bool Hdf5Reader::has(const std::string& dataset) const {
  // every group on the way must exist before H5Lexists is asked about the next one
  std::string partial;
  std::size_t at = 1;
  while (at <= dataset.size()) {
    const std::size_t slash = dataset.find('/', at);
    partial = dataset.substr(0, slash == std::string::npos ? dataset.size() : slash);
    if (H5Lexists(static_cast<hid_t>(file_), partial.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) break;
    at = slash + 1;
  }
  return true;
}

namespace {
template <class T>
std::vector<T> read_dataset(hid_t file, const std::string& path, const std::string& ds_name, hid_t type, std::size_t cols) {
  hid_t ds = H5Dopen2(file, ds_name.c_str(), H5P_DEFAULT);
  if (ds < 0) throw CaseError(path + ": no dataset " + ds_name);
  const std::vector<hsize_t> dims = dataset_dims(ds);
  const std::size_t rows = dims.empty() ? 0 : dims[0];
  const std::size_t have_cols = dims.size() > 1 ? dims[1] : 1;
  if (have_cols != cols || dims.size() > 2) {
    H5Dclose(ds);
    throw CaseError(path + ": dataset " + ds_name + " has another shape than expected (" + std::to_string(cols) + " columns)");
  }
  std::vector<T> out(rows * cols);
  herr_t st = rows > 0 ? H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) : 0;
  H5Dclose(ds);
  if (st < 0) throw CaseError(path + ": cannot read dataset " + ds_name);
  return out;
}
}  // namespace

std::vector<double> Hdf5Reader::doubles(const std::string& dataset) const {
  return read_dataset<double>(static_cast<hid_t>(file_), path_, dataset, H5T_NATIVE_DOUBLE, 1);
}

std::vector<std::int64_t> Hdf5Reader::integers(const std::string& dataset) const {
  return read_dataset<std::int64_t>(static_cast<hid_t>(file_), path_, dataset, H5T_NATIVE_INT64, 1);
}

std::vector<Vec3> Hdf5Reader::vectors(const std::string& dataset) const {
  const std::vector<double> flat = read_dataset<double>(static_cast<hid_t>(file_), path_, dataset, H5T_NATIVE_DOUBLE, 3);
  std::vector<Vec3> v(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return v;
}

std::string Hdf5Reader::attribute(const std::string& object, const std::string& name) const {
  hid_t attr = H5Aopen_by_name(static_cast<hid_t>(file_), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) throw CaseError(path_ + ": no attribute " + object + "@" + name);
  hid_t type = H5Aget_type(attr);
  const std::size_t n = H5Tget_size(type);
  std::string v(n, '\0');
  hid_t mem = H5Tcopy(H5T_C_S1);
  H5Tset_size(mem, n);
  const herr_t st = H5Aread(attr, mem, v.data());
  H5Tclose(mem);
  H5Tclose(type);
  H5Aclose(attr);
  if (st < 0) throw CaseError(path_ + ": cannot read attribute " + object + "@" + name);
  while (!v.empty() && v.back() == '\0') v.pop_back();
  return v;
}

double Hdf5Reader::number_attribute(const std::string& object, const std::string& name) const {
  hid_t attr = H5Aopen_by_name(static_cast<hid_t>(file_), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) throw CaseError(path_ + ": no attribute " + object + "@" + name);
  hid_t type = H5Aget_type(attr);
  const H5T_class_t kind = H5Tget_class(type);
  H5Tclose(type);
  if (kind == H5T_STRING) {  // the older files' spelling
    H5Aclose(attr);
    const std::string text = attribute(object, name);
    std::size_t used = 0;
    double v = NAN;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || text.find_first_not_of(" ", used) != std::string::npos)
      throw CaseError(path_ + ": attribute " + object + "@" + name + " = \"" + text + "\" is not a number");
    return v;
  }
  double v = NAN;
  const herr_t st = kind == H5T_FLOAT || kind == H5T_INTEGER ? H5Aread(attr, H5T_NATIVE_DOUBLE, &v) : -1;
  H5Aclose(attr);
  if (st < 0) throw CaseError(path_ + ": attribute " + object + "@" + name + " is not a number");
  return v;
}

}  // namespace crushlab
