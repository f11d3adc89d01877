// Span<T>: a view of a contiguous array (pointer and length) that owns nothing, for the
// structure-of-arrays state a Simulation hands out (engine/simulation.hpp). The arrays stay where
// they are: a binding can wrap them (e.g. as NumPy arrays) without a copy. A Vec3 is three packed
// doubles, so a Span<const Vec3> of n entries is also n x 3 doubles (row-major). A span is valid
// until the array it views is resized (particles, bonds or contacts added or removed; the contact
// arrays change when the neighbour list is rebuilt during a step).
#pragma once
#include <cstddef>
#include <vector>

namespace crushlab {

template <class T>
class Span {
 public:
  Span() = default;
  Span(T* data, std::size_t size) : data_(data), size_(size) {}
  template <class U, class A>
  Span(std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit, like std::span
  template <class U, class A>
  Span(const std::vector<U, A>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT

  T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() const { return data_; }
  T* end() const { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace crushlab
