// Case-file validation: every malformed case in tests/cases_bad/ must be rejected with a message
// naming the file, the key and the allowed range (its first line "# expect: ..." gives the
// expected text), and the CLI must exit non-zero without writing results.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <set>
#include <string>

#include "cli_test_helpers.hpp"
#include "crush/crush_case.hpp"
#include "bridge_case.hpp"
#include "calibration/calibration_case.hpp"
#include "oedometer/oedometer_case.hpp"
#include "generation/generation_case.hpp"
#include "io/case_error.hpp"
#include "io/checked_table.hpp"
#include "io/grain_file.hpp"
#include "io/hdf5_file.hpp"
#include "io/packing_file.hpp"
#include "io/key_docs.hpp"
#include "scene/scene_case.hpp"

namespace fs = std::filesystem;
using namespace crushlab;

namespace {

// The text after "# expect: " on the line of `p` that starts with it (empty when none).
std::string expect_line(const fs::path& p) {
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("# expect: ", 0) == 0) return l.substr(10);
  return {};
}

// Every file of tests/<folder> (a corpus of malformed inputs) is refused by `read` with a CaseError
// that names the file and holds the text of its "# expect: " line; returns how many files there are.
template <class Reader>
int check_corpus(const std::string& folder, Reader read) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(CRUSHLAB_SOURCE_DIR) / "tests" / folder)) {
    ++count;
    const std::string expect = expect_line(entry.path());
    EXPECT_FALSE(expect.empty()) << entry.path() << " lacks its '# expect: ' line";
    try {
      read(entry.path().string());
      ADD_FAILURE() << entry.path() << " was accepted";
    } catch (const CaseError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(entry.path().string()), std::string::npos) << "message does not name the file: " << msg;
      EXPECT_NE(msg.find(expect), std::string::npos) << entry.path().filename() << ": got '" << msg << "'";
    }
  }
  return count;
}

int run_cli(const std::string& args, const std::string& log) { return crushlab_test::run_crushlab(args, log); }
using crushlab_test::slurp;
fs::path scratch(const std::string& name) { return crushlab_test::scratch_dir("test_" + name); }

const char* kValidCase = R"(
[simulation]
duration = 2e-6
time_step = "auto"
[[material]]
name = "quartz"
young_modulus = 90e9
poisson_ratio = 0.08
density = 2650.0
[[particle]]
material = "quartz"
position = [0.0, 0.0, 0.5e-3]
radius = 0.5e-3
velocity = [0.0, 0.0, -0.1]
[[wall]]
name = "base"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
)";

}  // namespace

TEST(CaseFiles, CorpusOfMalformedCasesIsRejectedWithTheRightMessage) {
  EXPECT_GE(check_corpus("cases_bad", [](const std::string& f) { read_scene_case(f); }), 10);
}

TEST(CaseFiles, ErrorsCarryTheLineNumber) {
  const fs::path f = fs::path(CRUSHLAB_SOURCE_DIR) / "tests" / "cases_bad" / "poisson_out_of_range.toml";
  int line = 0, n = 0;  // the line of the offending key, found independently
  std::ifstream in(f);
  for (std::string l; std::getline(in, l);)
    if (++n && l.rfind("poisson_ratio", 0) == 0) line = n;
  ASSERT_GT(line, 0);
  try {
    read_scene_case(f.string());
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find(f.string() + ":" + std::to_string(line) + ":"), std::string::npos) << e.what();
  }
}

TEST(CaseFiles, DefaultCaseIsValid) {
  const SceneCase c = read_scene_case(std::string(CRUSHLAB_SOURCE_DIR) + "/cases/settling_pack.toml");
  EXPECT_EQ(c.sim.particles.size(), 200u);
  EXPECT_EQ(c.sim.walls().size(), 5u);
  EXPECT_TRUE(c.time_step.automatic);
  EXPECT_DOUBLE_EQ(c.sim.settings.local_damping, 0.7);
  // every filled sphere lies inside the fill box and none overlap (random sequential addition)
  const auto& p = c.sim.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.position[i].z - p.radius[i], 0.0);
    for (std::size_t j = i + 1; j < p.size(); ++j)
      EXPECT_GE(norm(p.position[i] - p.position[j]), p.radius[i] + p.radius[j]);
  }
}

TEST(CaseFiles, GrainEntryLoadsBallsAndBondsOfTheGrainFile) {
  const std::string grain = std::string(CRUSHLAB_SOURCE_DIR) + "/cases/grains/grain_2mm_normal.txt";
  const GrainGeometry g = read_grain_file(grain);
  const fs::path d = scratch("grain");
  std::ofstream(d / "c.toml") << "[simulation]\nduration = 1e-6\n[[material]]\nname = \"q\"\nyoung_modulus = 90e9\n"
                                 "poisson_ratio = 0.08\ndensity = 2650.0\n[[grain]]\npath = \""
                              << grain << "\"\nmaterial = \"q\"\noffset = [1.0, 0.0, 0.0]\n[grain.bond]\n"
                                          "normal_stiffness = 4.75e14\ntensile_strength = 465e6\n";
  const SceneCase c = read_scene_case((d / "c.toml").string());
  ASSERT_EQ(c.sim.particles.size(), g.radii.size());
  ASSERT_EQ(c.sim.bonds.size(), g.bonds.size());
  EXPECT_EQ(c.sim.particles.position[0], g.centres[0] + Vec3(1.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(c.sim.bonds.tau_c[0], 465e6);  // shear strength defaults to the tensile one
  EXPECT_DOUBLE_EQ(c.sim.bonds.radius[0], 0.5 * std::min(g.radii[g.bonds[0].first], g.radii[g.bonds[0].second]));
  fs::remove_all(d);
}

TEST(CaseFiles, SameSeedSameParticlesOtherSeedOtherParticles) {
  const std::string f = std::string(CRUSHLAB_SOURCE_DIR) + "/cases/settling_pack.toml";
  const SceneCase a = read_scene_case(f), b = read_scene_case(f);
  EXPECT_EQ(a.sim.particles.position, b.sim.particles.position);
  const fs::path d = scratch("seed");
  std::string text = slurp(f);
  text.replace(text.find("seed = 42"), 9, "seed = 43");
  std::ofstream(d / "c.toml") << text;
  const SceneCase c = read_scene_case((d / "c.toml").string());
  EXPECT_NE(a.sim.particles.position, c.sim.particles.position);
  fs::remove_all(d);
}

TEST(Cli, BadCaseExitsNonZeroAndWritesNothing) {
  const fs::path d = scratch("cli_bad");
  const fs::path bad = fs::path(CRUSHLAB_SOURCE_DIR) / "tests" / "cases_bad" / "negative_radius.toml";
  const int rc = run_cli("run " + bad.string() + " --output " + (d / "out").string(), (d / "log").string());
  EXPECT_EQ(rc, 1);
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_NE(slurp((d / "log").string()).find("particle[0].radius"), std::string::npos);
  EXPECT_EQ(run_cli("run", (d / "log").string()), 1);
  EXPECT_EQ(run_cli("bench contacts --steps -5", (d / "log").string()), 1);
  EXPECT_NE(slurp((d / "log").string()).find("--steps expects an integer"), std::string::npos);
  EXPECT_EQ(run_cli("frobnicate", (d / "log").string()), 1);
  fs::remove_all(d);
}

TEST(Cli, TimeStepAboveTheCriticalEstimateIsRejectedUnlessForced) {
  const fs::path d = scratch("cli_dt");
  std::string text = kValidCase;  // duration 2e-6 s; the critical step of its particle is 4.5e-7 s
  text.replace(text.find("time_step = \"auto\""), 18, "time_step = 1e-6");
  std::ofstream(d / "c.toml") << text;
  EXPECT_EQ(run_cli("run " + (d / "c.toml").string() + " --output " + (d / "out").string(), (d / "log").string()), 1);
  const std::string log = slurp((d / "log").string());
  EXPECT_NE(log.find("exceeds the critical time step"), std::string::npos) << log;
  EXPECT_NE(log.find("limited by particle 0"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "out"));
  text.replace(text.find("time_step = 1e-6"), 16, "time_step = 1e-6\nforce_time_step = true");
  std::ofstream(d / "c.toml") << text;
  EXPECT_EQ(run_cli("run " + (d / "c.toml").string() + " --output " + (d / "out").string() + " --quiet", (d / "log").string()), 0)
      << slurp((d / "log").string());
  fs::remove_all(d);
}

TEST(Cli, RunWritesResultsAndNeverOverwritesSilently) {
  const fs::path d = scratch("cli_run");
  std::ofstream(d / "c.toml") << kValidCase;
  const std::string run = "run " + (d / "c.toml").string() + " --output " + (d / "out").string() + " --quiet";
  ASSERT_EQ(run_cli(run, (d / "log").string()), 0) << slurp((d / "log").string());
  EXPECT_TRUE(fs::exists(d / "out" / "results.h5"));
  EXPECT_TRUE(fs::exists(d / "out" / "particles_final.vtp"));
  const std::string summary = slurp((d / "out" / "summary.json").string());
  EXPECT_NE(summary.find("\"relative_error\""), std::string::npos);
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos);
  // a second run into the same folder is refused ...
  EXPECT_EQ(run_cli(run, (d / "log").string()), 1);
  EXPECT_NE(slurp((d / "log").string()).find("exists already"), std::string::npos);
  // ... unless asked for
  EXPECT_EQ(run_cli(run + " --overwrite", (d / "log").string()), 0);
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << "left-over temporary folder";
  fs::remove_all(d);
}

// Provenance (issue 26): summary.json and results.h5 name the commit the binary was built from,
// as git itself reports it for the source tree (skipped outside a git checkout).
TEST(Cli, ResultsNameTheBuildThatMadeThem) {
  std::string head;
  if (FILE* g = ::popen(("git -C " + std::string(CRUSHLAB_SOURCE_DIR) + " rev-parse HEAD 2>/dev/null").c_str(), "r")) {
    char buf[128] = {0};
    if (std::fgets(buf, sizeof buf, g)) head = buf;
    ::pclose(g);
  }
  while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
  if (head.size() != 40) GTEST_SKIP() << "not a git checkout";
  const fs::path d = scratch("cli_build");
  std::ofstream(d / "c.toml") << kValidCase;
  const std::string run = "run " + (d / "c.toml").string() + " --output " + (d / "out").string() + " --quiet";
  ASSERT_EQ(run_cli(run, (d / "log").string()), 0) << slurp((d / "log").string());
  const std::string summary = slurp((d / "out" / "summary.json").string());
  EXPECT_NE(summary.find("\"commit\": \"" + head + "\""), std::string::npos)
      << "the binary does not name HEAD " << head << " (built before the last commit? rebuild):\n" << summary;
  EXPECT_NE(summary.find("\"simd_target\""), std::string::npos);
  EXPECT_NE(summary.find("\"compiler\""), std::string::npos);
  Hdf5Reader h5((d / "out" / "results.h5").string());
  EXPECT_EQ(h5.attribute("/", "build_commit"), head);
  EXPECT_FALSE(h5.attribute("/", "build_simd").empty());
  fs::remove_all(d);
}

// `crushlab version` prints the build a results folder names; `version --help` its usage, and an
// argument is refused (exit 1).
TEST(Cli, VersionPrintsTheBuildAndTakesNoArguments) {
  const fs::path d = scratch("cli_version");
  ASSERT_EQ(run_cli("version", (d / "v").string()), 0);
  const std::string v = slurp((d / "v").string());
  EXPECT_EQ(v.rfind("crushlab ", 0), 0u) << v;
  EXPECT_NE(v.find("SIMD"), std::string::npos) << v;
  ASSERT_EQ(run_cli("version --help", (d / "h").string()), 0);
  EXPECT_NE(slurp((d / "h").string()).find("usage:"), std::string::npos);
  EXPECT_EQ(run_cli("version extra", (d / "e").string()), 1);
  EXPECT_NE(slurp((d / "e").string()).find("version takes no arguments"), std::string::npos);
  fs::remove_all(d);
}

// `crushlab help <command>` prints that command's usage; help with anything else and `--version`
// with an argument are refused (exit 1; they printed the full help or the version with exit 0). An
// option given twice is refused (which value was meant?), except --set, which repeats.
TEST(Cli, HelpTakesOneCommandNameAndAnOptionIsGivenOnce) {
  const fs::path d = scratch("cli_help");
  const std::string log = (d / "log").string();
  ASSERT_EQ(run_cli("help crush", log), 0);
  EXPECT_EQ(slurp(log).rfind("usage:\n  crushlab crush <series.toml>", 0), 0u) << slurp(log);
  EXPECT_EQ(slurp(log).find("crushlab oedometer"), std::string::npos) << "one command's usage: " << slurp(log);
  ASSERT_EQ(run_cli("help", log), 0);
  EXPECT_NE(slurp(log).find("crushlab oedometer"), std::string::npos);
  for (const char* bad : {"help nope", "help crush extra", "--help --bogus", "-h x"}) {
    EXPECT_EQ(run_cli(bad, log), 1) << bad;
    EXPECT_NE(slurp(log).find("takes no argument or one command name, got '"), std::string::npos) << bad << ": " << slurp(log);
  }
  EXPECT_NE(slurp(log).find("got 'x'"), std::string::npos);
  EXPECT_EQ(run_cli("--version extra", log), 1);
  EXPECT_NE(slurp(log).find("--version takes no arguments, got 'extra'"), std::string::npos) << slurp(log);
  const std::string crush = std::string(CRUSHLAB_SOURCE_DIR) + "/tests/cases_crush/short_2mm.toml";
  for (const std::string& twice : {"crush " + crush + " --tests 1 --tests 2 --output " + (d / "o").string(),
                                  "crush " + crush + " --output " + (d / "o").string() + " --output " + (d / "p").string(),
                                  "crush " + crush + " --quiet --quiet --output " + (d / "o").string()}) {
    EXPECT_EQ(run_cli(twice, log), 1) << twice;
    EXPECT_NE(slurp(log).find("given twice (each option once; only --set repeats)"), std::string::npos) << slurp(log);
    EXPECT_FALSE(fs::exists(d / "o") || fs::exists(d / "p"));
  }
  EXPECT_EQ(run_cli("check " + crush + " --set series.tests=2 --set series.seed=3", log), 0) << slurp(log);
  fs::remove_all(d);
}

// --- one key table for reader and docs (io/key_docs.hpp) ---------------------------------------
namespace {

// Every section of the schema appears in the docs page exactly as `crushlab keys` prints it,
// and the page has no block of that kind the schema does not know.
void expect_docs_match(const KeySchema& schema, const std::string& page) {
  const std::string text = slurp(std::string(CRUSHLAB_SOURCE_DIR) + "/" + page);
  const auto sections = schema.sections();
  for (const std::string& sec : sections)
    EXPECT_NE(text.find(key_docs_block(schema, sec)), std::string::npos)
        << page << ": the table of section '" << sec << "' of " << schema.kind()
        << " is missing or stale (run python3 scripts/update_key_docs.py)";
  const std::string marker = "<!-- BEGIN keys " + schema.kind() + " ";
  for (std::size_t at = text.find(marker); at != std::string::npos; at = text.find(marker, at + 1)) {
    const std::size_t b = at + marker.size(), e = text.find(" -->", b);
    std::string sec = text.substr(b, e - b);
    if (sec == "top") sec = "";
    EXPECT_NE(std::find(sections.begin(), sections.end(), sec), sections.end())
        << page << ": a key table for unknown section '" << sec << "' of " << schema.kind();
  }
}

// Every documented key is one the reader asks for (after reading full example cases).
void expect_all_keys_read(const KeySchema& schema) {
  const std::set<std::string> read = schema.read_keys();
  for (const KeyDoc& k : schema.keys())
    EXPECT_TRUE(read.count(k.key)) << schema.kind() << ": documented key " << k.key << " is never read";
}

}  // namespace

TEST(CaseFiles, DocsListExactlyTheKeysTheReadersRead) {
  const std::string src = CRUSHLAB_SOURCE_DIR;
  for (const char* f : {"tests/cases_full/scene_full.toml", "tests/cases_full/scene_full_linear.toml",
                        "cases/settling_pack.toml", "cases/grain_compression_demo.toml"})
    EXPECT_NO_THROW(read_scene_case(src + "/" + f)) << f;
  EXPECT_NO_THROW(read_generation_case(src + "/tests/cases_full/generation_full.toml"));
  EXPECT_NO_THROW(read_crush_case(src + "/tests/cases_full/crush_full.toml"));
  for (const auto& e : fs::directory_iterator(src + "/cases/grains"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_generation_case(e.path().string())) << e.path();
    }
  for (const auto& e : fs::directory_iterator(src + "/cases/specimens"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_generation_case(e.path().string())) << e.path();
    }
  for (const auto& e : fs::directory_iterator(src + "/cases/crush"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_crush_case(e.path().string())) << e.path();
    }
  expect_all_keys_read(scene_case_keys());
  expect_all_keys_read(generation_case_keys());
  expect_all_keys_read(crush_case_keys());
  expect_docs_match(scene_case_keys(), "docs/case_files.md");
  expect_docs_match(generation_case_keys(), "docs/case_files.md");
  expect_docs_match(crush_case_keys(), "docs/crush_case.md");
  for (const auto& e : fs::directory_iterator(src + "/cases/oedometer"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_oedometer_case(e.path().string())) << e.path();
    }
  EXPECT_NO_THROW(read_oedometer_case(src + "/tests/cases_full/oedometer_full.toml"));
  expect_all_keys_read(oedometer_case_keys());
  expect_docs_match(oedometer_case_keys(), "docs/oedometer.md");
  for (const auto& e : fs::directory_iterator(src + "/cases/calibration"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_calibration_case(e.path().string())) << e.path();
    }
  for (const char* f : {"tests/cases_full/calibration_full_lattice.toml", "tests/cases_full/calibration_full_disc.toml"})
    EXPECT_NO_THROW(read_calibration_case(src + "/" + f)) << f;
  expect_all_keys_read(calibration_case_keys());
  expect_docs_match(calibration_case_keys(), "docs/calibration.md");
  expect_docs_match(bridge_case_keys(), "docs/bridge.md");  // its keys are all read in test_bridge
}

TEST(CaseFiles, ReaderRefusesAKeyItsTableDoesNotDeclare) {
  toml::table t = toml::parse("a = 1\n");
  const KeySchema schema("demo", {{"b", "number", "1", "(0, inf)", "a documented key"}});
  CheckedTable ct(t, "demo.toml", "", &schema);
  EXPECT_EQ(ct.number("b", positive(), 1.0), 1.0);
  EXPECT_THROW(ct.number("a", positive(), 1.0), std::logic_error);
}

TEST(CaseFiles, DeprecatedSpellingIsReadWithAWarningAndBothAreAnError) {
  toml::table t = toml::parse("youngs_modulus = 5.0\n");
  CheckedTable ct(t, "x.toml", "grain");
  ct.deprecated_alias("young_modulus", "youngs_modulus");
  EXPECT_EQ(ct.number("young_modulus", positive()), 5.0);
  EXPECT_NO_THROW(ct.finish());
  toml::table both = toml::parse("youngs_modulus = 5.0\nyoung_modulus = 6.0\n");
  CheckedTable cb(both, "x.toml", "grain");
  EXPECT_THROW(cb.deprecated_alias("young_modulus", "youngs_modulus"), CaseError);
}

// --- input files other than case files: packing and grain files -------------------------------
// Every malformed packing file is rejected with file:line and what is wrong (never skipped).
TEST(InputFiles, MalformedPackingFilesAreRejectedWithFileLineAndRange) {
  EXPECT_GE(check_corpus("inputs_bad/packing", [](const std::string& f) { read_packing_file(f); }), 12);
}

// Every malformed grain file is rejected: indices before narrowing, duplicates, metadata.
TEST(InputFiles, MalformedGrainFilesAreRejectedWithFileLineAndRange) {
  EXPECT_GE(check_corpus("inputs_bad/grain", [](const std::string& f) { read_grain_file(f); }), 15);
}

// Every committed grain file passes the strict reader, and its diameter encloses it.
TEST(InputFiles, CommittedGrainsPassTheStrictReader) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(CRUSHLAB_SOURCE_DIR) / "cases" / "grains"))
    if (e.path().extension() == ".txt") {
      const GrainGeometry g = read_grain_file(e.path().string());
      EXPECT_GT(g.diameter, 0.0) << e.path();
      ++n;
    }
  EXPECT_GE(n, 9);
}

// A fill that random placement cannot reach is refused at once, naming the key and the limit.
TEST(InputFiles, ImpossibleFillIsRefusedBeforeItStarts) {
  const fs::path d = scratch("fill");
  std::ofstream(d / "c.toml") << "[simulation]\nduration = 1e-6\n[[material]]\nname = \"q\"\nyoung_modulus = 90e9\n"
                                 "poisson_ratio = 0.08\ndensity = 2650.0\n[[particle_fill]]\nmaterial = \"q\"\n"
                                 "box_min = [0, 0, 0]\nbox_max = [1e-3, 1e-3, 1e-3]\ncount = 1000\nradius_min = 0.1e-3\n";
  try {
    read_scene_case((d / "c.toml").string());
    ADD_FAILURE() << "accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("particle_fill[0].count"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("random placement reaches at most"), std::string::npos) << e.what();
  }
  // and a fill of more particles than the machine's memory is refused with the estimate
  std::ofstream(d / "m.toml") << "[simulation]\nduration = 1e-6\n[[material]]\nname = \"q\"\nyoung_modulus = 90e9\n"
                                 "poisson_ratio = 0.08\ndensity = 2650.0\n[[particle_fill]]\nmaterial = \"q\"\n"
                                 "box_min = [0, 0, 0]\nbox_max = [1, 1, 1]\ncount = 10000000\nradius_min = 1e-6\n";
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (1e7 * 2000.0 > 0.8 * double(pages) * double(page)) {
    EXPECT_THROW(read_scene_case((d / "m.toml").string()), CaseError);
  }
  fs::remove_all(d);
}
