// Checkpoint files: a small binary container for restartable runs. A file is
//   <8-byte magic> <fields...> "FNV1A64" <8-byte FNV-1a hash of the fields> <8-byte magic>
// written to "<path>.tmp" and renamed into place (a file is complete or absent; the trailing
// magic tells a complete file from a cut one, the hash a damaged one from a sound one). Files of
// the format before 2026-12-23 (<magic> <fields> <magic>, no hash) are still read. Fields are written by one visitor for both
// directions, so the field list lives in one place:
//
//   template <class IO> void fields(IO& io, Record& r) { io(r.a), io(r.b), io(r.vector); }
//   write_checkpoint_file(path, magic, [&](BinaryOut& o) { fields(o, r); });
//   read_checkpoint_file(path, magic, what, [&](BinaryIn& i) { fields(i, r); });
//
// Trivially copyable values (numbers, enums, Vec3, plain structs), std::string and std::vector of
// trivially copyable values are supported; sizes are uint64, byte order that of the machine
// (little-endian here): a checkpoint is for continuing on the same kind of machine.
#pragma once
#include <cstdint>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace crushlab {

template <class T>
struct is_std_vector : std::false_type {};
template <class T, class A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};

// FNV-1a, 64 bit (Fowler, Noll, Vo): the hash of a checkpoint's fields.
struct Fnv1a64 {
  std::uint64_t h = 14695981039346656037ull;
  void add(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  }
};

class BinaryOut {
 public:
  explicit BinaryOut(std::ofstream& f) : f_(f) {}
  std::uint64_t hash() const { return hash_.h; }
  template <class T>
  void operator()(const T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      size(v.size());
      write(v.data(), v.size());
    } else if constexpr (!is_std_vector<T>::value) {  // numbers, enums, plain structs (Vec3, ...)
      static_assert(std::is_trivially_copyable_v<T>);
      write(reinterpret_cast<const char*>(&v), sizeof v);
    } else {  // std::vector of trivially copyable values
      static_assert(std::is_trivially_copyable_v<typename T::value_type>);
      size(v.size());
      write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
    }
  }

 private:
  void write(const char* p, std::size_t n) {
    hash_.add(p, n);
    f_.write(p, static_cast<std::streamsize>(n));
  }
  void size(std::size_t n) {
    const std::uint64_t u = n;
    write(reinterpret_cast<const char*>(&u), sizeof u);
  }
  std::ofstream& f_;
  Fnv1a64 hash_;
};

// A checkpoint whose bytes do not read as its fields (cut, or not such a file); the message names
// the file.
struct CheckpointFormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class BinaryIn {
 public:
  BinaryIn(std::ifstream& f, std::string error) : f_(f), error_(std::move(error)) {}
  void need(bool ok) const {
    if (!ok) throw CheckpointFormatError(error_);
  }
  std::uint64_t hash() const { return hash_.h; }
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      v.resize(size(1));
      read(v.data(), v.size());
    } else if constexpr (!is_std_vector<T>::value) {
      static_assert(std::is_trivially_copyable_v<T>);
      read(reinterpret_cast<char*>(&v), sizeof v);
    } else {
      static_assert(std::is_trivially_copyable_v<typename T::value_type>);
      v.resize(size(sizeof(typename T::value_type)));
      read(reinterpret_cast<char*>(v.data()), v.size() * sizeof(v[0]));
    }
  }

 private:
  void read(char* p, std::size_t n) {
    need(static_cast<bool>(f_.read(p, static_cast<std::streamsize>(n))));
    hash_.add(p, n);
  }
  // A size is checked against what is left of the file before anything is allocated.
  std::size_t size(std::size_t element_bytes);
  std::ifstream& f_;
  std::string error_;
  Fnv1a64 hash_;
};

// Writes magic, body, magic to path + ".tmp", flushes, then renames it to path. Throws
// std::runtime_error naming the file when a write fails.
void write_checkpoint_file(const std::string& path, const char (&magic)[8], const std::function<void(BinaryOut&)>& body);
// Throws CaseError "<path>: truncated or not a <what> (pass --overwrite ...)" unless the file starts and ends
// with magic and the body reads completely, "<path>: damaged ..." when the hash of the fields
// read differs from the stored one.
// `hint` ends every message: how the user goes on (a crushing series re-runs a damaged test by
// itself and passes "").
inline constexpr const char* kStartAfreshHint = " (pass --overwrite to start afresh)";
void read_checkpoint_file(const std::string& path, const char (&magic)[8], const std::string& what,
                          const std::function<void(BinaryIn&)>& body, const std::string& hint = kStartAfreshHint);

}  // namespace crushlab
