#include "generation/generation_run.hpp"
#include "setup/provenance.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/case_error.hpp"
#include "io/grain_file.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/vtk_writer.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

std::string properties_json(const GenerationCase& c, const GenerationReport& r, double secs) {
  JsonWriter j;
  j.begin_object().value("name", c.spec.name).value("case_file", c.file).value("seed", static_cast<long>(c.spec.seed));
  write_build(j);
  if (!c.overrides.empty()) j.value("overrides", override_list(c.overrides));
  j.value("diameter_m", c.spec.diameter).value("d_min_m", c.spec.d_min).value("d_max_m", c.spec.d_max);
  j.value("micrograins", r.micrograins).value("micrograin_volume_m3", r.micrograin_volume);
  j.value("contacts", r.contacts).value("bonds", r.bonds).value("core_void_ratio", r.core_void_ratio);
  j.value("core_diameter_m", r.core_diameter).value("box_balls", r.box_balls).value("box_void_ratio", r.box_void_ratio);
  j.value("servo_deviation", r.servo_deviation).value("floaters", r.floaters).value("floater_max_growth", r.max_growth);
  j.value("isotropic_stress_method",
          c.spec.isotropic_method == GenerationSpec::IsotropicMethod::kWalls ? "walls" : "radius_scaling");
  j.value("axis_stress_Pa", std::vector<double>{r.axis_stress.x, r.axis_stress.y, r.axis_stress.z});
  j.value("radius_factor", r.radius_factor);
  j.value("trim", c.spec.trim_by_centre ? "centre" : "inside");
  j.value("shape", c.spec.cylinder ? "cylinder" : "sphere");
  if (c.spec.cylinder) j.value("height_m", c.spec.height);
  j.value("volume_equivalent_diameter_m",
          r.micrograins > 0 ? std::cbrt(6 * r.micrograin_volume / (M_PI * r.micrograins)) : 0.0);
  j.value("steps", r.steps).value("wall_time_s", secs).end_object();
  return j.str();
}

}  // namespace

std::string run_generation(GenerationCase c, const GenerationRunOptions& o) {
  const std::string out = o.output.empty() ? c.output : o.output;
  if (out.empty()) throw OutputError("generate: the output file name is empty");
  if (fs::is_directory(out)) throw OutputError(out + ": is a folder, not a grain file");
  // The three files written; an existing one is replaced only with --overwrite (or, for the .json
  // and .vtp without the grain file, as the leftovers of an interrupted run), and only when
  // crushlab wrote it (a grain file, its properties, its ParaView file): never a user's file.
  const auto head = [](const std::string& f) {
    std::ifstream in(f, std::ios::binary);
    std::string h(4096, '\0');
    in.read(h.data(), static_cast<std::streamsize>(h.size()));
    h.resize(static_cast<std::size_t>(in.gcount()));
    return h;
  };
  const std::pair<std::string, std::string> written[3] = {
      {out, "# crushlab macrograin"}, {out + ".json", "\"micrograin_volume_m3\""}, {out + ".vtp", "<VTKFile"}};
  for (const auto& [f, mark] : written) {
    if (!fs::exists(f)) continue;
    const bool leftover = f != out && !fs::exists(out);  // the grain file is moved into place last
    if (!o.overwrite && !leftover) throw CaseError(f + ": exists already; pass --overwrite to replace it");
    if (fs::is_directory(f) || head(f).find(mark) == std::string::npos)
      throw CaseError(f + ": exists and was not written by crushlab generate (no '" + mark +
                      "' at its start); --overwrite replaces only crushlab's files: move it away or choose another output file");
  }
  check_output_location(fs::path(out).parent_path().empty() ? "." : fs::path(out).parent_path().string(), "grain file folder");
  // the size of the box of step 1, refused before it is allocated
  c.spec.progress = o.progress;
  std::printf("generating %s: D = %g mm, d = %g-%g mm, seed %llu\n", c.spec.name.c_str(), c.spec.diameter * 1e3,
              c.spec.d_min * 1e3, c.spec.d_max * 1e3, static_cast<unsigned long long>(c.spec.seed));
  const auto t0 = std::chrono::steady_clock::now();
  GrainGeometry g;
  const GenerationReport r = generate_macrograin(c.spec, g);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("  micrograins %ld, micrograin volume %.4f mm^3, contacts/bonds %ld/%ld, core void ratio %.3f "
              "(measurement sphere %.3g mm)\n",
              r.micrograins, r.micrograin_volume * 1e9, r.contacts, r.bonds, r.core_void_ratio, r.core_diameter * 1e3);
  std::printf("  box: %ld balls, void ratio %.3f at %.3g Pa; floaters %ld (max growth %.2f%%); %ld steps, %.1f s\n",
              r.box_balls, r.box_void_ratio, c.spec.isotropic_stress, r.floaters, 100 * r.max_growth, r.steps, secs);

  if (r.bonds == 0)  // not a bonded macrograin: every command that reads grains would refuse it
    throw CaseError(c.file + ": the generated grain has " + std::to_string(r.micrograins) +
                    " micrograin(s) and no bonds: grain.diameter is too small for grain.d_min / d_max (a grain needs "
                    "micrograins that touch); nothing written");
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  for (const std::string& f : {out, out + ".json", out + ".vtp"}) remove_stale_partials(f);
  const std::string tag = ".partial-" + std::to_string(::getpid());
  const std::string files[3] = {out + ".json", out + ".vtp", out};  // the grain file last
  try {
    write_text_file(files[0] + tag, properties_json(c, r, secs));
    write_bonded_vtp(files[1] + tag, g.centres, g.radii, g.bonds, {});
    write_grain_file(files[2] + tag, g);
    for (const std::string& f : files) sync_file(f + tag);
  } catch (const std::exception& e) {
    std::error_code ec;
    for (const std::string& f : files) fs::remove(f + tag, ec);
    if (dynamic_cast<const CaseError*>(&e)) throw;
    throw OutputError(std::string(e.what()));
  }
  for (const std::string& f : files) fs::rename(f + tag, f);
  std::printf("  written: %s (+ .json, .vtp)\n", out.c_str());
  return out;
}

}  // namespace crushlab
