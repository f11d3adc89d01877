// The build that made a result, with the SIMD target the engine's kernels run on (io/build_info.hpp
// holds the compile-time part; the engine knows the run-time part). Every protocol writes it into
// its summary.json ("build") and its HDF5 files (attributes of "/").
#pragma once
#include "engine/simulation.hpp"
#include "io/build_info.hpp"

namespace crushlab {

inline void write_build(JsonWriter& j) { write_build_json(j, kernel_simd_target()); }
inline void write_build(Hdf5File& h5) { write_build_attributes(h5, kernel_simd_target()); }
inline std::string build_description() { return build_line(kernel_simd_target()); }

}  // namespace crushlab
