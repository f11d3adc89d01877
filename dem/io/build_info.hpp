// Provenance: the build that made a result (issue 26: "every results folder names the build that
// made it"). The git state is read at build time (cmake/build_info.cmake), the compiler and flags
// at configure time; the SIMD target of the kernels is chosen at run time by the engine, which
// passes its name in (io is below the engine).
// Written into summary.json as "build": {...} and into results.h5 / records.h5 as attributes of "/".
#pragma once
#include <string>

namespace crushlab {

class JsonWriter;
class Hdf5File;

struct BuildInfo {
  std::string version;   // project version (CMake)
  std::string describe;  // git describe --always --dirty --abbrev=12 of the source tree
  std::string commit;    // full commit hash
  std::string compiler;  // e.g. "GNU 12.2.0"
  std::string flags;     // the engine's optimisation flags, -march resolved
  std::string build_type;
};

const BuildInfo& build_info();
// One line: "crushlab 0.1.0 (<describe>, GNU 12.2.0, -O3 ...; SIMD <simd>)".
std::string build_line(const std::string& simd);
// "build": { version, git, commit, compiler, flags, build_type, simd_target } inside an open object.
void write_build_json(JsonWriter& j, const std::string& simd);
// Attributes build_version, build_git, build_commit, build_compiler, build_flags, build_simd of "/".
void write_build_attributes(Hdf5File& h5, const std::string& simd);

}  // namespace crushlab
