// WallHandle: names one wall of a Simulation. Simulation::add_wall returns it; a protocol keeps the
// handles of the walls it made (or finds them by name after a checkpoint was read:
// Simulation::find_wall) and addresses its walls only through them, never by position.
#pragma once
#include <cstdint>

namespace crushlab {

class Simulation;

class WallHandle {
 public:
  WallHandle() = default;  // no wall (valid() is false)
  bool valid() const { return index_ != kNone; }
  // Position of the wall in Simulation::walls() (the order of add_wall): for output columns and
  // arrays that list walls, not for addressing a wall.
  std::uint32_t index() const { return index_; }
  friend bool operator==(WallHandle a, WallHandle b) { return a.index_ == b.index_; }
  friend bool operator!=(WallHandle a, WallHandle b) { return a.index_ != b.index_; }

 private:
  friend class Simulation;
  static constexpr std::uint32_t kNone = 0xffffffffu;
  explicit WallHandle(std::uint32_t index) : index_(index) {}
  std::uint32_t index_ = kNone;
};

}  // namespace crushlab
