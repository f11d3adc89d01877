// The crushlab commands: their options, runners and usage (commands.hpp).
#include "commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/contact_bench.hpp"
#include "bridge_run.hpp"
#include "io/run_control.hpp"
#include "calibration/calibration_run.hpp"
#include "crush/crush_case.hpp"
#include "crush/crush_series.hpp"
#include "crush/size_effect_report.hpp"
#include "generation/generation_case.hpp"
#include "generation/generation_run.hpp"
#include "generation/generation_study.hpp"
#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "oedometer/oedometer_report.hpp"
#include "oedometer/oedometer_run.hpp"
#include "scene/scene_case.hpp"
#include "scene/scene_run.hpp"
#include "sibling.hpp"
#include "study.hpp"

namespace crushlab {
namespace {


// "2,6,15" -> {2, 6, 15}, every item checked
std::vector<std::string> split_list(const std::string& opt, const std::string& v) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= v.size()) {
    const std::size_t comma = v.find(',', at);
    out.push_back(v.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  for (const auto& s : out)
    if (s.empty()) throw CaseError("command line: " + opt + " expects a comma-separated list without empty items, got '" + v + "'");
  return out;
}

long parse_long(const std::string& opt, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v.c_str(), &end, 10);
  const bool digits = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) || v[0] == '-' || v[0] == '+');  // no blanks
  if (!digits || *end != '\0' || errno == ERANGE || x < lo || x > hi)
    throw CaseError("command line: " + opt + " expects an integer in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "], got '" + v + "'");
  return x;
}


// The 25,000-sphere fixture committed in bench/ (found from the executable: <repo>/build/bin/).
std::string default_packing() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("CRUSHLAB_BENCH_PACKING")) return env;
  const fs::path self = cli_executable();
  for (const fs::path& c : {self.parent_path() / "../../bench/packing_25k.txt", fs::path("bench/packing_25k.txt")})
    if (fs::exists(c)) return fs::weakly_canonical(c).string();
  return "bench/packing_25k.txt";
}

// What `crushlab check` prints of a valid scene case.
std::string check_scene_case(const std::string& file, const CaseOverrides& set) {
  SceneCase c = read_scene_case(file, set);
  check_scene(c);
  char b[512];
  std::snprintf(b, sizeof b, ": valid — %zu particles, %zu walls, %zu materials, duration %g s, output ", c.sim.particles.size(),
                c.sim.walls().size(), c.sim.materials.size(), c.duration);
  return c.file + b + c.output.directory;
}

// A protocol's options (Options derives from RunOptions, io/run_options.hpp) with the part every
// run shares filled from the command line; the command then sets the protocol's own.
template <class Options>
Options run_options(const Args& a) {
  Options o;
  RunOptions& r = o;
  r.output = a.output;
  r.overwrite = a.overwrite;
  r.resume = a.resume;
  r.progress = !a.quiet;
  r.threads = a.threads > 0 ? a.threads : 0;
  r.workers = a.workers;
  return o;
}

int cmd_run(const Args& a) {
  if (a.positional.size() != 1) throw CaseError("command line: run expects exactly one case file");
  SceneCase c = read_scene_case(a.positional[0], a.set);
  run_scene(c, run_options<RunOptions>(a));
  return 0;
}

// `crushlab check <case>`: the kind of case from its tables (case_kind, study.hpp), then that
// kind's own reader (every key, range and referenced file checked as the command itself would),
// writing nothing.
// What `crushlab check` prints of a valid case, read by its command's own reader.
std::string check_generation(const std::string& file, const CaseOverrides& set) {
  const GenerationCase c = read_generation_case(file, set);
  return "grain " + c.spec.name + ", output " + c.output;
}
std::string check_crush(const std::string& file, const CaseOverrides& set) {
  return "crushing series " + read_crush_case(file, set).name;
}
std::string check_oedometer(const std::string& file, const CaseOverrides& set) {
  return "oedometer " + read_oedometer_case(file, set).name;
}
std::string check_calibration(const std::string& file, const CaseOverrides& set) {
  const CalibrationCase c = read_calibration_case(file, set);
  return std::string(calibration_test_name(c.test)) + " test " + c.name;
}
std::string check_bridge(const std::string& file, const CaseOverrides& set) {
  return "bridge " + read_bridge_case(file, set).name;
}

int cmd_check(const Args& a) {
  if (a.positional.size() != 1) throw CaseError("command line: check expects exactly one case file");
  const std::string& file = a.positional[0];
  const std::string kind = case_kind(file);
  if (kind == "fem" && a.jobs == 0) {  // the FEM reader lives in crushlab-fem (deal.II)
    const std::string fem = (std::filesystem::path(cli_executable()).parent_path() / "crushlab-fem").string();
    char check_flag[] = "--check";
    std::vector<std::string> set;  // the overrides again as arguments of crushlab-fem
    for (const CaseOverride& o : a.set) set.insert(set.end(), {"--set", o.key + "=" + o.value});
    std::vector<char*> args{const_cast<char*>(fem.c_str()), check_flag, const_cast<char*>(file.c_str())};
    for (std::string& s : set) args.push_back(s.data());
    args.push_back(nullptr);
    execv(fem.c_str(), args.data());
    throw std::runtime_error("cannot start " + fem + " (build the crushlab-fem target)");
  }
  const std::string line = check_case(file, a.set, a.jobs);
  if (!line.empty()) std::printf("%s\n", line.c_str());
  return 0;
}

// The one case file a command reads.
const std::string& the_case(const Args& a, const std::string& cmd) {
  if (a.positional.size() != 1) throw CaseError("command line: " + cmd + " expects exactly one case file");
  return a.positional[0];
}

int cmd_crush(const Args& a) {
  const CrushCase c = read_crush_case(the_case(a, "crush"), a.set);
  CrushOptions o = run_options<CrushOptions>(a);
  o.tests = a.tests;  // > 0: this many tests instead of the case's
  run_crush_series(c, o);
  return 0;
}

int cmd_generate(const Args& a) {
  namespace fs = std::filesystem;
  GenerationCase c = read_generation_case(the_case(a, "generate"), a.set);
  if (!a.study.empty()) {
    GenerationStudyOptions o = run_options<GenerationStudyOptions>(a);
    o.output = a.study;  // --study DIR (parse refuses --output beside it)
    o.seeds = a.seeds;
    std::printf("generation study %s: seeds 1-%ld, walls and radius scaling, trims inside and centre\n",
                c.spec.name.c_str(), o.seeds);
    run_generation_study(c.spec, c.file, o);
    std::printf("  written: %s/{grains.csv, summary.json}\n", o.output.c_str());
    return 0;
  }
  run_generation(c, run_options<GenerationRunOptions>(a));
  return 0;
}

int cmd_oedometer(const Args& a) {
  const OedometerCase c = read_oedometer_case(the_case(a, "oedometer"), a.set);
  OedometerOptions o = run_options<OedometerOptions>(a);
  o.max_load_steps = a.load_steps;
  run_oedometer(c, o);
  return 0;
}

int cmd_calibrate(const Args& a) {
  const CalibrationCase c = read_calibration_case(the_case(a, "calibrate"), a.set);
  run_calibration(c, run_options<CalibrationOptions>(a));
  return 0;
}

BridgeRunner& bridge_runner() {
  static BridgeRunner run = nullptr;
  return run;
}

int cmd_bridge(const Args& a) {
  const BridgeCase c = read_bridge_case(the_case(a, "bridge"), a.set);  // bad input stops here, before the FEM loads
  const BridgeOptions o = run_options<BridgeOptions>(a);
  if (!bridge_runner()) {
    run_sibling("crushlab-bridge", a.argv);  // the crushlab executable: does not return
    note_committed_folder(o.output.empty() ? c.output_directory : o.output);  // what an in-process run reports
    return 0;
  }
  bridge_runner()(c, o);
  return 0;
}

int cmd_oedometer_report(const Args& a) {
  if (a.positional.size() != 1) throw CaseError("command line: oedometer-report expects exactly one results folder");
  OedometerReportOptions o;
  o.results_dir = a.positional[0];
  o.output_dir = a.output;
  o.overwrite = a.overwrite;
  o.steps = a.points;
  o.stresses = a.points_stress;
  run_oedometer_report(o);
  return 0;
}

int cmd_study(const Args& a) {
  if (a.positional.size() != 1) throw CaseError("command line: study expects exactly one study file");
  StudyOptions o = run_options<StudyOptions>(a);
  o.jobs = a.jobs;
  o.self = cli_executable();
  run_study(a.positional[0], o);
  return 0;
}

int cmd_keys(const Args& a) {
  const std::string kind = a.positional.size() == 1 ? a.positional[0] : "";
  for (const Command& c : commands())
    if (!kind.empty() && c.kind == kind && c.keys) {
      std::fputs(c.keys().markdown_all().c_str(), stdout);
      return 0;
    }
  throw CaseError("command line: keys expects one case kind: scene, generation, crush, oedometer, calibration, bridge, fem, study");
}

int cmd_size_effect(const Args& a) {
  run_size_effect(a.positional, a.output, a.overwrite);
  return 0;
}

int cmd_bench(const Args& a) {
  if (a.positional.size() != 1 || (a.positional[0] != "contacts" && a.positional[0] != "bonds"))
    throw CaseError("command line: bench expects a benchmark name: contacts or bonds");
  ContactBenchOptions o;
  o.packing = a.packing.empty() ? default_packing() : a.packing;
  o.steps = a.steps;
  o.warmup = a.warmup;
  o.threads = a.threads > 0 ? a.threads : 1;
  try {
    if (a.positional[0] == "contacts") run_contact_bench(o);
    else run_bond_bench(o);
  } catch (const std::runtime_error& e) {
    throw CaseError(e.what());
  }
  return 0;
}


}  // namespace

std::string check_case(const std::string& file, const CaseOverrides& set, int jobs) {
  const std::string kind = case_kind(file);
  if (kind != "study" && jobs > 0) throw CaseError("command line: check: --jobs belongs to a study file (crushlab check <study.toml> --jobs N)");
  if (kind == "study") {
    if (!set.empty()) throw CaseError("command line: check: --set applies to a case file; a study gives its overrides per variant");
    check_study(file, cli_executable(), jobs);
    return "";
  }
  if (kind == "scene") return check_scene_case(file, set);
  if (kind == "fem") throw CaseError(file + ": a fem case is checked by crushlab-fem (crushlab check " + file + ")");
  const Command* c = nullptr;
  for (const Command& k : commands())
    if (k.kind == kind && k.check) c = &k;
  return file + ": valid " + kind + " case — " + c->check(file, set);
}

Args parse(int argc, char** argv, int from) {
  Args a;
  a.argv.assign(argv + from - 1, argv + argc);
  for (int i = from; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw CaseError("command line: " + s + " needs a value");
      return argv[++i];
    };
    if (!s.empty() && s[0] == '-') {
      // an option once (which of two values would be meant?); --set repeats, --points and
      // --points-stress say themselves how to give several values
      if (s != "--set" && s != "--points" && s != "--points-stress" && std::find(a.given.begin(), a.given.end(), s) != a.given.end())
        throw CaseError("command line: " + s + " given twice (each option once; only --set repeats)");
      a.given.push_back(s);
    }
    if (s == "--overwrite") a.overwrite = true;
    else if (s == "--quiet") a.quiet = true;
    else if (s == "--resume") a.resume = true;
    else if (s == "--threads") a.threads = static_cast<int>(parse_long(s, next(), 1, 256));
    else if (s == "--steps") a.steps = parse_long(s, next(), 1, 1'000'000'000);
    else if (s == "--warmup") a.warmup = parse_long(s, next(), 0, 1'000'000'000);
    else if (s == "--output") {
      a.output = next();
      if (a.output.empty()) throw CaseError("command line: --output needs a non-empty path");
    }
    else if (s == "--tests") a.tests = parse_long(s, next(), 1, 100000);
    else if (s == "--jobs") a.jobs = static_cast<int>(parse_long(s, next(), 1, 256));
    else if (s == "--workers") a.workers = static_cast<int>(parse_long(s, next(), 1, 256));
    else if (s == "--packing") {
      a.packing = next();
      if (a.packing.empty()) throw CaseError("command line: --packing needs a non-empty path");
    }
    else if (s == "--study") {
      a.study = next();
      if (a.study.empty()) throw CaseError("command line: --study needs a non-empty folder");
    }
    else if (s == "--set") a.set.push_back(parse_case_override(next()));
    else if (s == "--seeds") a.seeds = parse_long(s, next(), 1, 1000);
    else if (s == "--load-steps") a.load_steps = parse_long(s, next(), 1, 100000);
    else if (s == "--points") {
      if (!a.points.empty()) throw CaseError("command line: --points given twice (give all points in one list: --points 2,6,15)");
      for (const auto& v : split_list(s, next())) a.points.push_back(parse_long(s, v, 0, 100000));
    }
    else if (s == "--points-stress") {
      if (!a.points_stress.empty())
        throw CaseError("command line: --points-stress given twice (give all stresses in one list: --points-stress 27e3,112e3)");
      for (const auto& v : split_list(s, next())) {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (*end != '\0' || !(x > 0) || !std::isfinite(x))
          throw CaseError("command line: --points-stress expects positive stresses in Pa (e.g. 27e3,112e3), got '" + v + "'");
        a.points_stress.push_back(x);
      }
    }
    else if (!s.empty() && s[0] == '-') throw CaseError("command line: unknown option '" + s + "' (see crushlab help)");
    else a.positional.push_back(s);
  }
  return a;
}

void check_options(const Command& c, const Args& a) {
  for (const std::string& g : a.given)
    if (std::find(c.options.begin(), c.options.end(), g) == c.options.end()) {
      std::string list;
      for (const std::string& o : c.options) list += (list.empty() ? "" : ", ") + o;
      throw CaseError("command line: " + g + " is not an option of crushlab " + c.name + " (" +
                      (list.empty() ? "it takes none" : "its options: " + list) + ")");
    }
  if (c.name == "generate" && a.study.empty())
    for (const char* o : {"--seeds", "--workers"})
      if (std::find(a.given.begin(), a.given.end(), o) != a.given.end())
        throw CaseError(std::string("command line: generate: ") + o + " belongs to a generation study (--study DIR)");
  if (c.name == "generate" && !a.study.empty() && !a.output.empty())
    throw CaseError("command line: generate: --output names a grain file; a study writes into --study DIR");
}

namespace {
Command cmd(std::string name, std::string usage, std::vector<std::string> options, int (*run)(const Args&)) {
  Command c;
  c.name = std::move(name);
  c.usage = std::move(usage);
  c.options = std::move(options);
  c.run = run;
  return c;
}
// A command that reads a case of `kind`.
Command reads(Command c, std::string kind, const KeySchema& (*keys)(), std::string (*check)(const std::string&, const CaseOverrides&),
              std::vector<std::string> headlines = {}, std::string one_thread = "") {
  c.kind = std::move(kind);
  c.keys = keys;
  c.check = check;
  c.headlines = std::move(headlines);
  c.one_thread = std::move(one_thread);
  return c;
}
// A command whose runs a study resumes: see Command::case_record.
Command resumes(Command c, std::string case_record, std::vector<std::string> may_change = {}) {
  c.case_record = std::move(case_record);
  c.resume_may_change = std::move(may_change);
  return c;
}
}  // namespace

// The registry: `crushlab help` lists the commands in this order.
namespace {
std::string& cli_executable_override() {
  static std::string path;
  return path;
}
}  // namespace

std::string cli_executable() {
  const std::string& o = cli_executable_override();
  return o.empty() ? std::filesystem::read_symlink("/proc/self/exe").string() : o;
}
void set_cli_executable(const std::string& path) { cli_executable_override() = path; }
bool cli_executable_is_overridden() { return !cli_executable_override().empty(); }
void link_bridge_runner(BridgeRunner run) { bridge_runner() = run; }

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      reads(cmd("run",
             "  crushlab run <case.toml> [--overwrite] [--resume] [--threads N] [--output DIR] [--quiet]\n"
             "      run a scene case; results go to [output] directory (default results/<case name>)\n",
          {"--overwrite", "--resume", "--threads", "--output", "--quiet", "--set"},
          cmd_run),
          "scene", scene_case_keys, nullptr),
      cmd("check",
             "  crushlab check <case.toml>\n"
             "      validate a case file of any kind (scene, grain, crush, oedometer, calibration, bridge,\n"
             "      fem: told by its tables) as its command would, and print what it sets up; writes nothing\n",
          {"--set", "--jobs"},
          cmd_check),
      reads(cmd("generate",
             "  crushlab generate <grain.toml> [--output FILE] [--overwrite]\n"
             "      generate a bonded macrograin (report §2 steps 1-6); writes FILE (grain file),\n"
             "      FILE.json (its properties) and FILE.vtp (ParaView: balls and bonds)\n"
             "  crushlab generate <grain.toml> --study DIR [--seeds N] [--workers N] [--overwrite]\n"
             "      the grain with seeds 1..N (default 5), both isotropic-stress methods and both trims:\n"
             "      DIR/grains.csv and DIR/summary.json (means and spreads against report Table 2)\n",
          {"--output", "--overwrite", "--quiet", "--study", "--seeds", "--workers", "--set"},
          cmd_generate),
          "generation", generation_case_keys, check_generation),
      resumes(reads(cmd("crush",
             "  crushlab crush <series.toml> [--tests N] [--workers N] [--output DIR] [--overwrite] [--resume] [--quiet]\n"
             "      single-grain crushing test series (report §3): per-test curves, tests.csv, Weibull fit\n"
             "      in summary.json, plots (SVG); results go to [output] directory (default results/<name>);\n"
             "      finished tests are checkpointed in <dir>.checkpoint, --resume continues an interrupted series\n",
          {"--tests", "--workers", "--output", "--overwrite", "--resume", "--quiet", "--set"},
          cmd_crush),
          "crush", crush_case_keys, check_crush, {"n_valid", "m", "sigma0_MPa", "sigma_mean_MPa"}, "--workers"),
          "results.h5", crush_resume_limits()),
      cmd("size-effect",
             "  crushlab size-effect <series dir> <series dir>... --output DIR [--overwrite]\n"
             "      Weibull fit per crushing series and the size effect sigma0 ~ D^b across them\n"
             "      (report §3.4.6) against Weibull's -3/m; writes summary.json and SVG plots\n",
          {"--output", "--overwrite"},
          cmd_size_effect),
      reads(cmd("fem",
             "  crushlab fem <case.toml> [--output DIR] [--overwrite]\n"
             "      FEM grain stress verifier (deal.II): runs build/bin/crushlab-fem; keys docs/fem_check.md\n",
          {"--output", "--overwrite", "--set"},
          nullptr),
          "fem", nullptr, nullptr),
      cmd("bench",
             "  crushlab bench contacts|bonds [--packing FILE] [--steps N] [--warmup N] [--threads N]\n"
             "      Hertz-Mindlin benchmark on the 25,000-sphere packing (default bench/packing_25k.txt),\n"
             "      or the same packing with every contact bonded (report Table 3 parallel bonds);\n"
             "      prints particle-steps per second, time and memory per particle\n",
          {"--packing", "--steps", "--warmup", "--threads"},
          cmd_bench),
      resumes(reads(cmd("oedometer",
             "  crushlab oedometer <case.toml> [--output DIR] [--overwrite] [--resume] [--threads N] [--load-steps N] [--quiet]\n"
             "      high-pressure oedometer test (report §4): specimen from the cell grid, sedimentation,\n"
             "      load steps to 0.375 h0; records, snapshots, checkpoint after every load step (--resume)\n",
          {"--output", "--overwrite", "--resume", "--threads", "--load-steps", "--quiet", "--set"},
          cmd_oedometer),
          "oedometer", oedometer_case_keys, check_oedometer, {"h0_mm", "e_core", "K0", "final_sigma_z_MPa", "final_e"}, "--threads"),
          "records.h5", oedometer_resume_limits()),
      cmd("oedometer-report",
             "  crushlab oedometer-report <results dir> [--points 2,6,15,41,62,69 | --points-stress 27e3,112e3,...]\n"
             "                            [--output DIR] [--overwrite]\n"
             "      analysis of an oedometer test (report §5): phases, K0, Bauer fit, GSD of the clusters,\n"
             "      grading entropy, inter/intra-cluster force histograms, displacements; default <dir>/report\n",
          {"--points", "--points-stress", "--output", "--overwrite"},
          cmd_oedometer_report),
      reads(cmd("calibrate",
             "  crushlab calibrate <case.toml> [--output DIR] [--overwrite] [--threads N] [--quiet]\n"
             "      virtual material test on the bonded micrograin material (uniaxial or Brazilian):\n"
             "      E, nu, strength, sigma_t = 2P/(pi D t), stress on the loaded diameter vs Hondros\n",
          {"--output", "--overwrite", "--threads", "--quiet", "--set"},
          cmd_calibrate),
          "calibration", calibration_case_keys, check_calibration),
      reads(cmd("bridge",
             "  crushlab bridge <case.toml> [--output DIR] [--overwrite] [--resume] [--quiet]\n"
             "      DEM <-> FEM: every valid test of a crushing series as a FEM sphere under its own platen\n"
             "      contacts: c = sigma / (F/D^2), Weibull of F/D^2 and of c F/D^2, F_pred (docs/bridge.md)\n",
          {"--output", "--overwrite", "--resume", "--quiet", "--set"},
          cmd_bridge),
          "bridge", bridge_case_keys, check_bridge),
      reads(cmd("study",
             "  crushlab study <study.toml> [--jobs N] [--output DIR] [--resume] [--overwrite] [--quiet]\n"
             "      a parameter study (docs/studies.md): the variants of a base case (crush or oedometer) as a\n"
             "      queue of N one-thread runs (default: the core count), each in DIR/variants/<label> with its\n"
             "      own checkpoint (--resume continues the unfinished, keeps the finished); study.md, study.csv,\n"
             "      summary.json and plots beside the report's values; crushlab check <study.toml> estimates the cost\n",
          {"--jobs", "--output", "--overwrite", "--resume", "--quiet"},
          cmd_study),
          "study", study_keys, nullptr),
      cmd("keys",
             "  crushlab keys <scene|generation|crush|oedometer|calibration|bridge|fem|study>\n"
             "      print every case key of that case kind (type, default, allowed, meaning) as Markdown\n",
          {},
          cmd_keys),
      cmd("version",
             "  crushlab version\n"
             "      the version and the build that every results folder records (git state, compiler, flags,\n"
             "      SIMD target)\n",
          {},
          nullptr),
      cmd("help",
             "  crushlab help\n",
          {},
          nullptr),
  };
  return table;
}

const Command* find_command(const std::string& name) {
  for (const Command& c : commands())
    if (c.name == name) return &c;
  return nullptr;
}

namespace {
const char* kSetNote =
         "Every command that reads a case takes --set key.path=value (repeatable): the value replaces\n"
         "the case file's (or adds the key), checked like the file's own keys; the case text as run, with\n"
         "the overrides, is what the results and the checkpoint record (--resume needs the same --set).\n";
}  // namespace

std::string usage_text() {
  std::string s =
         "crushlab 0.1.0 — a laboratory for crushable granular materials\n"
         "\n"
         "usage:\n";
  for (const Command& c : commands()) s += c.usage;
  return s + "\n" + kSetNote + "\n" + "Case-file keys: docs/case_files.md\n";
}

std::string command_help(const Command& c) {
  std::string s = "usage:\n" + c.usage, list;
  for (const std::string& o : c.options) list += (list.empty() ? "" : ", ") + o;
  s += "options: " + (list.empty() ? std::string("none") : list) + "\n";
  if (std::find(c.options.begin(), c.options.end(), "--set") != c.options.end()) s += "\n" + std::string(kSetNote);
  return s;
}

}  // namespace crushlab
