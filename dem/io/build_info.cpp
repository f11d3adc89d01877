#include "io/build_info.hpp"

#include "build_commit.hpp"  // generated: CRUSHLAB_GIT_DESCRIBE, CRUSHLAB_GIT_COMMIT
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"

namespace crushlab {

const BuildInfo& build_info() {
  static const BuildInfo info{CRUSHLAB_VERSION, CRUSHLAB_GIT_DESCRIBE, CRUSHLAB_GIT_COMMIT, CRUSHLAB_COMPILER,
                              CRUSHLAB_ENGINE_FLAGS, CRUSHLAB_BUILD_TYPE};
  return info;
}

std::string build_line(const std::string& simd) {
  const BuildInfo& b = build_info();
  return "crushlab " + b.version + " (" + b.describe + ", " + b.compiler + ", " + b.flags + "; SIMD " +
         (simd.empty() ? std::string("n/a") : simd) + ")";
}

void write_build_json(JsonWriter& j, const std::string& simd) {
  const BuildInfo& b = build_info();
  j.begin_object("build");
  j.value("version", b.version).value("git", b.describe).value("commit", b.commit);
  j.value("compiler", b.compiler).value("flags", b.flags).value("build_type", b.build_type);
  j.value("simd_target", simd.empty() ? std::string("n/a") : simd);
  j.end_object();
}

void write_build_attributes(Hdf5File& h5, const std::string& simd) {
  const BuildInfo& b = build_info();
  h5.attribute("/", "build_version", b.version);
  h5.attribute("/", "build_git", b.describe);
  h5.attribute("/", "build_commit", b.commit);
  h5.attribute("/", "build_compiler", b.compiler);
  h5.attribute("/", "build_flags", b.flags);
  h5.attribute("/", "build_simd", simd.empty() ? std::string("n/a") : simd);
}

}  // namespace crushlab
