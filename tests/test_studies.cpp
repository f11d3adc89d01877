// Issue 27: `--set key.path=value` through the checked case readers, and `crushlab study` /
// `crushlab check <study.toml>` on tiny studies of the CI cases (tests/cases_crush/short_2mm.toml,
// tests/cases_oedometer/tiny.toml): the table against each variant's own results, a study killed
// with SIGKILL and resumed gives the table of a straight run, bad studies are refused before
// anything runs, naming the study file's line and the variant.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "cli_test_helpers.hpp"
#include "crush/crush_case.hpp"
#include "io/case_error.hpp"
#include "io/json_reader.hpp"
#include "oedometer/oedometer_case.hpp"

namespace fs = std::filesystem;
using crushlab_test::json_number;
using crushlab_test::run_crushlab;
using crushlab_test::slurp;
using crushlab_test::spawn_silently;

namespace {

const std::string kSrc = CRUSHLAB_SOURCE_DIR;
const std::string kCrush = kSrc + "/tests/cases_crush/short_2mm.toml";
const std::string kOedometer = kSrc + "/tests/cases_oedometer/tiny.toml";

fs::path scratch(const std::string& name) { return crushlab_test::scratch_dir("study_" + name); }

// The CSV field `column` of the row whose first field is "label".
std::string csv_field(const std::string& csv, const std::string& label, const std::string& column) {
  auto fields = [](const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      else if (ch == ',' && !quoted) out.emplace_back();
      else out.back() += ch;
    }
    return out;
  };
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = fields(line);
  const auto col = std::find(head.begin(), head.end(), column);
  if (col == head.end()) return "no column " + column;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = fields(line);
    if (f[0] == label) return f[static_cast<std::size_t>(col - head.begin())];
  }
  return "no row " + label;
}

}  // namespace

// --- --set through the readers ---------------------------------------------------------------

TEST(CaseOverrides, ReplaceAndAddKeysAndTheTextAsRunReadsBackToTheSameCase) {
  const crushlab::CrushCase plain = crushlab::read_crush_case(kCrush);
  const crushlab::CrushCase c = crushlab::read_crush_case(
      kCrush, {{"bond.tensile_strength", "930e6"}, {"drop.gap", "2e-6"}, {"compression.platen_contact", "pfc3d_3_1"},
               {"series.tests", "5"}});
  EXPECT_EQ(plain.test.bond.tensile_strength, 465e6);  // the file's value
  EXPECT_EQ(c.test.bond.tensile_strength, 930e6);      // replaced
  EXPECT_EQ(c.test.drop_gap, 2e-6);                    // added: the file does not give it
  EXPECT_EQ(plain.test.drop_gap, 1e-6);                // (its default)
  EXPECT_EQ(c.test.platen_contact, crushlab::WallLaw::kPfc31);  // a bare string
  EXPECT_EQ(c.tests, 5);
  EXPECT_EQ(c.test.bond.normal_stiffness, plain.test.bond.normal_stiffness);
  // the case text as run, read back as a case file of its own (beside the original, for the grain path)
  const fs::path as_run = fs::path(kCrush).parent_path() / ("as_run_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(as_run) << c.text;
  const crushlab::CrushCase back = crushlab::read_crush_case(as_run.string());
  fs::remove(as_run);
  EXPECT_EQ(back.test.bond.tensile_strength, 930e6);
  EXPECT_EQ(back.test.drop_gap, 2e-6);
  EXPECT_EQ(back.test.platen_contact, crushlab::WallLaw::kPfc31);
  EXPECT_EQ(back.tests, 5);
  EXPECT_EQ(c.text.rfind("# crushlab: ", 0), 0u) << c.text;
  EXPECT_NE(c.text.find("--set bond.tensile_strength=930e6"), std::string::npos);
  EXPECT_EQ(plain.text, slurp(kCrush));  // without overrides: the file itself

  // an element of an array of tables
  const crushlab::OedometerCase o = crushlab::read_oedometer_case(kOedometer, {{"grain[0].count", "10"}});
  EXPECT_EQ(o.grains.at(0).count, 10);
  EXPECT_EQ(crushlab::read_oedometer_case(kOedometer).grains.at(0).count, 12);
}

TEST(CaseOverrides, ErrorsNameTheOverride) {
  auto error = [](const crushlab::CaseOverrides& set) {
    try {
      crushlab::read_crush_case(kCrush, set);
    } catch (const crushlab::CaseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({{"bond.tensile_strrength", "3e6"}}).rfind("--set bond.tensile_strrength=3e6: bond.tensile_strrength: unknown key", 0), 0u)
      << error({{"bond.tensile_strrength", "3e6"}});
  EXPECT_EQ(error({{"bond.tensile_strength", "abc"}}), "--set bond.tensile_strength=abc: bond.tensile_strength: expected a number, got a string (allowed: (0, inf))");
  EXPECT_EQ(error({{"bond.tensile_strength", "-1"}}), "--set bond.tensile_strength=-1: bond.tensile_strength: value -1 is out of range (allowed: (0, inf))");
  EXPECT_EQ(error({{"series.tests", "2.5"}}).rfind("--set series.tests=2.5: series.tests: expected an integer", 0), 0u);
  EXPECT_EQ(error({{"bondx.y", "1"}}).rfind("--set bondx.y=1: bondx: unknown key", 0), 0u) << error({{"bondx.y", "1"}});
  EXPECT_NE(error({{"bond", "1"}}).find("is a table"), std::string::npos) << error({{"bond", "1"}});
  EXPECT_NE(error({{"series.tests", "2"}, {"series.tests", "3"}}).find("set twice"), std::string::npos);

  // through the command line: exit 1 before anything is written
  const fs::path d = scratch("set");
  EXPECT_EQ(run_crushlab("crush " + kCrush + " --output " + (d / "out").string() + " --set bond.tensile_strrength=3e6", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("error: --set bond.tensile_strrength=3e6: bond.tensile_strrength: unknown key"), std::string::npos)
      << slurp(d / "log");
  EXPECT_EQ(run_crushlab("crush " + kCrush + " --output " + (d / "out").string() + " --set novalue", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("--set expects key.path=value"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(run_crushlab("oedometer " + kOedometer + " --output " + (d / "out").string() + " --set grain[3].count=1", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("has 1 [[grain]] tables"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(run_crushlab("check " + kCrush + " --set compression.max_strain=0.01", d / "log"), 0) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

// The checkpoint records the case text as run: --resume with other overrides is refused.
TEST(CaseOverrides, ResumeNeedsTheSameOverrides) {
  const fs::path d = scratch("resume");
  const fs::path ck = d / "out.checkpoint";
  fs::create_directories(ck);
  std::ofstream(ck / "case.toml") << crushlab::read_crush_case(kCrush, {{"series.seed", "8"}}).text;
  std::ofstream(ck / "test_0000.bin") << "state";
  EXPECT_EQ(run_crushlab("crush " + kCrush + " --output " + (d / "out").string() + " --resume --set series.seed=9", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("was started from a different case text"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(run_crushlab("crush " + kCrush + " --output " + (d / "out").string() + " --resume", d / "log"), 1);  // none
  EXPECT_NE(slurp(d / "log").find("was started from a different case text"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(ck / "test_0000.bin"), "state");  // untouched
  fs::remove_all(d);
}

// `crushlab <command> --help`: the command's usage and options from the registry.
TEST(Commands, HelpOfACommand) {
  const fs::path d = scratch("help");
  ASSERT_EQ(run_crushlab("crush --help", d / "log"), 0);
  const std::string crush = slurp(d / "log");
  EXPECT_EQ(crush.rfind("usage:\n  crushlab crush <series.toml>", 0), 0u) << crush;
  EXPECT_NE(crush.find("options: --tests, --workers, --output, --overwrite, --resume, --quiet, --set\n"), std::string::npos) << crush;
  ASSERT_EQ(run_crushlab("study cases/none.toml --help", d / "log"), 0);
  EXPECT_NE(slurp(d / "log").find("options: --jobs, --output, --overwrite, --resume, --quiet\n"), std::string::npos);
  ASSERT_EQ(run_crushlab("help", d / "log"), 0);
  const std::string all = slurp(d / "log");
  for (const char* c : {"run", "check", "generate", "crush", "size-effect", "fem", "bench", "oedometer", "oedometer-report",
                        "calibrate", "bridge", "study", "keys", "help"})
    EXPECT_TRUE(all.find(std::string("\n  crushlab ") + c + " ") != std::string::npos ||
                all.find(std::string("\n  crushlab ") + c + "\n") != std::string::npos) << c;
  fs::remove_all(d);
}

// --- crushlab study ---------------------------------------------------------------------------

namespace {

// Two crushing variants at 1 % strain: a (1 test, a reference value) and b (2 tests, stronger bonds).
void write_crush_study(const fs::path& f) {
  std::ofstream(f) << "name = \"tiny\"\nbase = \"" << kCrush << "\"\n"
                   << "set = { \"compression.max_strain\" = 0.01, \"series.tests\" = 1 }\n"
                   << "[[variant]]\nlabel = \"a\"\nreport = { n_valid = 3, source = \"made up\" }\n"
                   << "[[variant]]\nlabel = \"b\"\nset = { \"series.tests\" = 2, bond = { tensile_strength = 930e6 } }\n";
}

// The pid of a running crushlab process whose command line holds all of `texts` (-1: none).
pid_t process_with_arguments(const std::vector<std::string>& texts) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::ifstream in(e.path() / "cmdline");
    std::string cmd((std::istreambuf_iterator<char>(in)), {});
    bool all = cmd.find("crushlab") != std::string::npos;
    for (const std::string& t : texts) all = all && cmd.find(t) != std::string::npos;
    if (all) return static_cast<pid_t>(std::atol(e.path().filename().c_str()));
  }
  return -1;
}

bool process_with_argument(const std::string& text) { return process_with_arguments({text}) > 0; }

}  // namespace

TEST(Study, CrushingStudyTabulatesEachVariantAndAKilledStudyResumesToTheSameTable) {
  const fs::path d = scratch("crush");
  const fs::path study = d / "tiny.toml";
  write_crush_study(study);
  ASSERT_EQ(run_crushlab("check " + study.string(), d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("valid study tiny — 2 crush variants"), std::string::npos) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("  a "), std::string::npos);
  EXPECT_NE(slurp(d / "log").find("particle-steps"), std::string::npos);

  const fs::path straight = d / "straight";
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + straight.string() + " --jobs 2", d / "log"), 0) << slurp(d / "log");
  const std::string log = slurp(d / "log");
  EXPECT_NE(log.find("[1/2]"), std::string::npos) << log;
  EXPECT_NE(log.find("[2/2]"), std::string::npos) << log;
  EXPECT_NE(log.find("study ETA"), std::string::npos) << log;
  const std::string csv = slurp(straight / "study.csv");
  for (const char* v : {"a", "b"}) {
    const std::string s = slurp(straight / "variants" / v / "summary.json");
    EXPECT_EQ(csv_field(csv, v, "status"), "done") << csv;
    EXPECT_EQ(std::stod(csv_field(csv, v, "n_valid")), json_number(s, "valid")) << v;
    EXPECT_EQ(json_number(s, "tests"), v == std::string("a") ? 1 : 2);
  }
  // the reference value and the difference (the column is the variant's own result minus it)
  EXPECT_EQ(csv_field(csv, "a", "report_n_valid"), "3");
  EXPECT_EQ(std::stod(csv_field(csv, "a", "diff_n_valid")), std::stod(csv_field(csv, "a", "n_valid")) - 3);
  EXPECT_EQ(csv_field(csv, "a", "report_source"), "made up");
  EXPECT_EQ(csv_field(csv, "b", "overrides"), "compression.max_strain=0.01 bond.tensile_strength=9.3e+08 series.tests=2");
  EXPECT_TRUE(fs::exists(straight / "study.md"));
  EXPECT_TRUE(fs::exists(straight / "summary.json"));
  // the study names the build of each variant, from the variant's own summary (a study resumed
  // with another build, or with a variant copied in, has several)
  {
    const crushlab::JsonValue st = crushlab::read_json_file((straight / "summary.json").string());
    for (std::size_t i = 0; i < 2; ++i) {
      const crushlab::JsonValue& v = st["variants"].at(i);
      const crushlab::JsonValue own = crushlab::read_json_file((straight / "variants" / v["label"].str() / "summary.json").string());
      EXPECT_EQ(v["build"].str(), own["build"]["git"].str());
    }
    EXPECT_NE(slurp(straight / "study.md").find("Builds that made the variants: a "), std::string::npos);
  }
  // the case text as run, with the overrides, is in the variant's results
  EXPECT_NE(slurp(straight / "variants" / "b" / "results.h5").find("tensile_strength = 9.3e+08"), std::string::npos);

  // again without --resume: refused; with --resume: nothing to run, same table
  EXPECT_EQ(run_crushlab("study " + study.string() + " --output " + straight.string(), d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("pass --resume"), std::string::npos) << slurp(d / "log");
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + straight.string() + " --resume", d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("(0 to run"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(straight / "study.csv"), csv);

  // SIGKILL while variant b runs (a done, b's first test checkpointed), then --resume
  const fs::path out = d / "killed";
  const pid_t pid = spawn_silently(CRUSHLAB_BINARY, {"study", study.string(), "--output", out.string(), "--jobs", "1"});
  const fs::path marker = out / "variants" / "b.checkpoint" / "test_0000.bin";
  for (int i = 0; i < 6000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(marker));
  // the running variant dies with the study (PR_SET_PDEATHSIG)
  for (int i = 0; i < 500 && process_with_argument(out.string()); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(process_with_argument(out.string()));
  EXPECT_FALSE(fs::exists(out / "study.csv"));
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("(1 to run"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(out / "study.csv"), csv);
  EXPECT_EQ(slurp(out / "study.md"), slurp(straight / "study.md"));
  EXPECT_EQ(slurp(out / "summary.json"), slurp(straight / "summary.json"));

  fs::remove_all(d);
}

TEST(Study, OedometerStudyTabulatesHeightVoidRatioAndK0) {
  const fs::path d = scratch("oedometer");
  const fs::path study = d / "oed.toml";
  std::ofstream(study) << "base = \"" << kOedometer << "\"\nprotocol = \"oedometer\"\n"
                       << "set = { compression = { final_height_ratio = 0.95 }, \"grain[0].count\" = 6 }\n"
                       << "[sweep]\nvalues = { \"series.seed\" = [3, 4] }\n"
                       << "[[sweep.report]]\nK0 = 0.42\nsource = \"Table 13\"\n[[sweep.report]]\n";
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + (d / "out").string() + " --jobs 2 --quiet", d / "log"), 0)
      << slurp(d / "log");
  const std::string csv = slurp(d / "out" / "study.csv");
  for (const char* v : {"series.seed=3", "series.seed=4"}) {
    const std::string s = slurp(d / "out" / "variants" / v / "summary.json");
    const std::string r = slurp(d / "out" / "variants" / v / "report" / "summary.json");
    EXPECT_EQ(csv_field(csv, v, "status"), "done") << csv;
    EXPECT_NEAR(std::stod(csv_field(csv, v, "h0_mm")), json_number(s, "h0_m") * 1e3, 1e-4);  // 4 decimals in the table
    EXPECT_NEAR(std::stod(csv_field(csv, v, "e_core")), json_number(s, "initial_core_void_ratio"), 1e-4);
    EXPECT_NEAR(std::stod(csv_field(csv, v, "final_e")), json_number(s, "final_void_ratio"), 1e-4);
    EXPECT_NEAR(std::stod(csv_field(csv, v, "final_sigma_z_MPa")), json_number(s, "final_sigma_z_Pa") * 1e-6, 1e-4);
    if (std::isfinite(json_number(r, "K0")))  // (blank when the report has no K0: 6 grains may not press the walls)
      EXPECT_NEAR(std::stod(csv_field(csv, v, "K0")), json_number(r, "K0"), 1e-4);
    else
      EXPECT_EQ(csv_field(csv, v, "K0"), "");
    EXPECT_LT(json_number(s, "final_height_m"), 0.951 * json_number(s, "h0_m"));  // the common overrides were applied
    EXPECT_NE(s.find("\"count\": 6"), std::string::npos) << s;
  }
  EXPECT_NEAR(std::stod(csv_field(csv, "series.seed=3", "diff_K0")), std::stod(csv_field(csv, "series.seed=3", "K0")) - 0.42, 1e-4);
  EXPECT_EQ(csv_field(csv, "series.seed=4", "report_K0"), "");
  EXPECT_TRUE(fs::exists(d / "out" / "K0.svg"));
  EXPECT_NE(slurp(d / "out" / "compression_curves.svg").find("series.seed=4"), std::string::npos);  // one curve per variant
  fs::remove_all(d);
}


// The defects a hostile-input probe found (2026-12-25): a finished variant of an edited base case
// was reused; --overwrite removed a file of the user's inside a variant folder and left the
// variants of the study it replaced; a variant killed by a signal failed without a reason.
TEST(Study, ResumeRefusesAnEditedBaseAndOverwriteKeepsWhatCrushlabDidNotWrite) {
  const fs::path d = scratch("edited");
  const fs::path base = d / "base.toml", study = d / "s.toml", out = d / "out";
  {
    std::string t = slurp(kCrush);  // its grain by absolute path, so that the copy finds it
    const std::string rel = "\"../../cases/grains/";
    ASSERT_NE(t.find(rel), std::string::npos);
    t.replace(t.find(rel), rel.size(), "\"" + kSrc + "/cases/grains/");
    std::ofstream(base) << t;
  }
  std::ofstream(study) << "name = \"s\"\nbase = \"base.toml\"\n"
                       << "set = { \"compression.max_strain\" = 0.01, \"series.tests\" = 1 }\n"
                       << "[[variant]]\nlabel = \"a\"\n[[variant]]\nlabel = \"b\"\nset = { \"bond.tensile_strength\" = 930e6 }\n";
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --jobs 1", d / "log"), 0) << slurp(d / "log");
  const std::string csv = slurp(out / "study.csv");

  // the base case edited: --resume refuses before anything runs, the table stays
  const std::string text = slurp(base);
  std::ofstream(base, std::ios::app) << "\n[drop]\ninitial_rotation = \"uniform\"\n";
  EXPECT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 1) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("variant 'a' was run with another case text"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(d / "log").find("[1/"), std::string::npos) << "a variant ran before the refusal";
  EXPECT_EQ(slurp(out / "study.csv"), csv);
  // only a comment added: the same case, the finished variants are kept (nothing runs), with a note
  std::ofstream(base, std::ios::trunc) << text << "\n# a comment added after the run\n";
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("kept: its case text as run differs from the one this study gives now in comments or layout only"),
            std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(d / "log").find("[1/"), std::string::npos) << "a finished variant ran again";
  EXPECT_EQ(slurp(out / "study.csv"), csv);
  std::ofstream(base, std::ios::trunc) << text;
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 0) << slurp(d / "log");
  EXPECT_EQ(slurp(out / "study.csv"), csv);
  // a comment edited into the study file: the same study (--resume keeps every variant, nothing
  // runs, its study.toml takes the new text); without --resume it asks for it
  const std::string study_text = slurp(study);
  std::ofstream(study, std::ios::app) << "# a note added after the run\n";
  EXPECT_EQ(run_crushlab("study " + study.string() + " --output " + out.string(), d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("pass --resume to continue it"), std::string::npos) << slurp(d / "log");
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 0) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("differed from"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(d / "log").find("[1/"), std::string::npos) << "a finished variant ran again";
  EXPECT_EQ(slurp(out / "study.toml"), slurp(study));
  EXPECT_EQ(slurp(out / "study.csv"), csv);
  std::ofstream(study, std::ios::trunc) << study_text;
  ASSERT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --resume", d / "log"), 0) << slurp(d / "log");

  // a file of the user's inside a variant's folder: --overwrite refuses (before anything runs) and keeps it
  std::ofstream(out / "variants" / "a" / "mine.txt") << "mine";
  EXPECT_EQ(run_crushlab("study " + study.string() + " --output " + out.string() + " --overwrite", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("holds mine.txt, which crushlab did not write there"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(out / "variants" / "a" / "mine.txt"), "mine");
  EXPECT_TRUE(fs::exists(out / "variants" / "b" / "summary.json"));
  fs::remove(out / "variants" / "a" / "mine.txt");

  // --overwrite with another study (variant a only): b's folder and log go, a file of the user's in variants/ stays
  std::ofstream(out / "variants" / "notes.txt") << "notes";
  const fs::path other = d / "other.toml";
  std::ofstream(other) << "name = \"o\"\nbase = \"base.toml\"\nset = { \"compression.max_strain\" = 0.01, \"series.tests\" = 1 }\n"
                       << "[[variant]]\nlabel = \"a\"\n";
  ASSERT_EQ(run_crushlab("study " + other.string() + " --output " + out.string() + " --overwrite", d / "log"), 0) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(out / "variants" / "b"));
  EXPECT_FALSE(fs::exists(out / "variants" / "b.log"));
  EXPECT_EQ(slurp(out / "variants" / "notes.txt"), "notes");
  EXPECT_EQ(csv_field(slurp(out / "study.csv"), "b", "status"), "no row b");

  // a variant killed by a signal: the study says so in its log and in the table
  const fs::path killed = d / "killed";
  std::ofstream(d / "long.toml") << "name = \"l\"\nbase = \"base.toml\"\nset = { \"series.tests\" = 20 }\n[[variant]]\nlabel = \"a\"\n";
  const pid_t pid = spawn_silently(CRUSHLAB_BINARY, {"study", (d / "long.toml").string(), "--output", killed.string(), "--jobs", "1"});
  pid_t child = -1;
  for (int i = 0; i < 3000 && child < 0; ++i) {
    child = process_with_arguments({"crush", (killed / "variants" / "a").string()});
    if (child < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(child, 0);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0);
  EXPECT_NE(slurp(killed / "variants" / "a.log").find("error: killed by signal 9"), std::string::npos) << slurp(killed / "variants" / "a.log");
  EXPECT_NE(csv_field(slurp(killed / "study.csv"), "a", "status").find("failed: error: killed by signal 9"), std::string::npos)
      << slurp(killed / "study.csv");
  fs::remove_all(d);
}

TEST(Study, BadStudiesAreRefusedBeforeAnythingRuns) {
  const fs::path d = scratch("bad");
  const std::string head = "base = \"" + kCrush + "\"\n";
  struct Bad {
    std::string text, message;
  };
  const std::vector<Bad> bad = {
      {head + "[[variant]]\nlabel = \"a\"\n[[variant]]\nlabel = \"typo\"\nset = { \"bond.tensile_strrength\" = 3e6 }\n",
       ":5: variant 'typo': --set bond.tensile_strrength=3e+06: bond.tensile_strrength: unknown key"},
      {head + "[sweep]\nvalues = { \"series.tests\" = [\"a\", \"b\"] }\n",
       ":3: sweep variant 'series.tests=a': --set series.tests='a': series.tests: expected an integer"},
      {head + "[[variant]]\nlabel = \"a\"\n[[variant]]\nlabel = \"a\"\n", ":5: variant 'a': the label is given twice (first at "},
      {"base = \"" + kOedometer + "\"\nprotocol = \"crush\"\n[[variant]]\nlabel = \"a\"\n", "is an oedometer case, not a crush case"},
      {"base = \"" + kSrc + "/cases/grain_compression_demo.toml\"\n[[variant]]\nlabel = \"a\"\n", "grain_compression_demo.toml is a scene case, not a crush case"},
      {head + "[sweep]\nvalues = { \"series.tests\" = [] }\n", ":3: sweep.values.series.tests: expected a non-empty array"},
      {head + "[sweep]\nmode = \"zip\"\nvalues = { \"series.tests\" = [1, 2], \"series.seed\" = [1] }\n", "zipped lists"},
      {head, "the study has no variants"},
      {head + "[[variant]]\nlabel = \"a\"\nreport = { m = 3.78, sigma_0 = 21.4 }\n", "variant[0].report.sigma_0: unknown key"},
      // a folder name that crushlab gives to a variant's checkpoint, log or temporary folder
      {head + "[[variant]]\nlabel = \"a.checkpoint\"\n[[variant]]\nlabel = \"a\"\n", "ends in or holds '.checkpoint', which crushlab puts beside"},
      {head + "[[variant]]\nlabel = \"a.log\"\n", "ends in or holds '.log'"},
      {head + "[[variant]]\nlabel = \"a.partial-99999\"\n", "ends in or holds '.partial-'"},
      {"base = \"\"\n[[variant]]\nlabel = \"a\"\n", ":1: base: expected a non-empty path to the base case"},
      {head + "[sweep]\nvalues = { \"series.tests\" = 3 }\n", ":3: sweep.values.series.tests: expected an array of values, e.g. [3]"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const fs::path f = d / ("bad" + std::to_string(i) + ".toml");
    std::ofstream(f) << bad[i].text;
    EXPECT_EQ(run_crushlab("study " + f.string() + " --output " + (d / "out").string(), d / "log"), 1) << i << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find(bad[i].message), std::string::npos) << i << ": " << slurp(d / "log");
    EXPECT_EQ(slurp(d / "log").find("error: " + f.string()), 0u) << slurp(d / "log");  // the study file first
    EXPECT_EQ(run_crushlab("check " + f.string(), d / "log"), 1) << i;
    EXPECT_NE(slurp(d / "log").find(bad[i].message), std::string::npos) << i << ": " << slurp(d / "log");
    EXPECT_FALSE(fs::exists(d / "out")) << i;
  }
  // a study without its base: check says what is missing
  std::ofstream(d / "nobase.toml") << "[[variant]]\nlabel = \"a\"\n";
  EXPECT_EQ(run_crushlab("check " + (d / "nobase.toml").string(), d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("not a study file: it has [[variant]] but names no base case"), std::string::npos) << slurp(d / "log");
  // an output folder that holds another study's results, or is not a study folder
  const fs::path good = d / "good.toml";
  write_crush_study(good);
  fs::create_directories(d / "other");
  std::ofstream(d / "other" / "study.toml") << "base = \"x.toml\"\n";
  EXPECT_EQ(run_crushlab("study " + good.string() + " --output " + (d / "other").string() + " --resume", d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("holds a study.toml but no .crushlab-results: not a study folder crushlab made"),
            std::string::npos) << slurp(d / "log");  // a study.toml alone does not make a folder crushlab's
  std::ofstream(d / "other" / ".crushlab-results") << "";
  EXPECT_EQ(run_crushlab("study " + good.string() + " --output " + (d / "other").string(), d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("holds the results of another study"), std::string::npos) << slurp(d / "log");
  EXPECT_EQ(slurp(d / "other" / "study.toml"), "base = \"x.toml\"\n");
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "mine";
  EXPECT_EQ(run_crushlab("study " + good.string() + " --output " + (d / "mine").string(), d / "log"), 1);
  EXPECT_NE(slurp(d / "log").find("not a study folder"), std::string::npos) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "mine" / "variants"));
  fs::remove_all(d);
}

// A few lines of sweep that multiply to more variants than any study runs (20 values of 8 keys,
// factorial: 2.56e10) are refused at once, naming the file, the key and the limit (they were made
// one by one until the memory ran out); a label too long for a folder name is refused before the
// study folder is made (it was made, and the first variant's folder failed with a filesystem error).
TEST(Study, TooManyVariantsAndOverlongLabelsAreRefusedBeforeTheFolderIsMade) {
  const fs::path d = scratch("limits");
  auto bounded = [&](const fs::path& study) {  // a regression must fail, not fill the machine
    const int st = std::system(("bash -c 'ulimit -v 4000000; timeout 120 " + std::string(CRUSHLAB_BINARY) + " study " +
                                study.string() + " --output " + (d / "out").string() + " > " + (d / "log").string() + " 2>&1'").c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  std::string values;
  for (const char* k : {"series.seed", "series.tests", "drop.gap", "material.friction", "compression.platen_friction",
                        "material.density", "bond.tensile_strength", "bond.normal_stiffness"}) {
    std::string list;
    for (int i = 1; i <= 20; ++i) list += (i > 1 ? ", " : "") + std::to_string(i);
    values += std::string(values.empty() ? "" : ", ") + "\"" + k + "\" = [" + list + "]";
  }
  const fs::path sweep = d / "sweep.toml";
  std::ofstream(sweep) << "base = \"" << kCrush << "\"\n[sweep]\nvalues = { " << values << " }\n";
  EXPECT_EQ(bounded(sweep), 1) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("sweep.toml:3: sweep.values: the factorial sweep has more than 10000 variants (allowed: at most 10000"),
            std::string::npos) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "out"));
  const fs::path labels = d / "labels.toml";
  std::ofstream(labels) << "base = \"" << kCrush << "\"\n[[variant]]\nlabel = \"" << std::string(201, 'x') << "\"\n";
  EXPECT_EQ(bounded(labels), 1) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("labels.toml:3: variant 'xxxx"), std::string::npos) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("the label has 201 bytes (allowed: at most 200"), std::string::npos) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "out")) << "nothing half-written";
  std::ofstream(labels) << "base = \"" << kCrush << "\"\n[[variant]]\nlabel = \"" << std::string(200, 'x') << "\"\n";
  EXPECT_EQ(run_crushlab("check " + labels.string(), d / "log"), 0) << slurp(d / "log");
  fs::remove_all(d);
}

// The report's parameter studies (cases/studies/): every variant valid through its reader, and
// the report's values sit in them as references (docs/studies.md).
TEST(Study, EveryReportStudyIsValid) {
  const fs::path d = scratch("report");
  int studies = 0, variants = 0;
  for (const auto& e : fs::directory_iterator(kSrc + "/cases/studies")) {
    if (e.path().extension() != ".toml") continue;
    ASSERT_EQ(run_crushlab("check " + e.path().string(), d / "log"), 0) << e.path() << slurp(d / "log");
    const std::string log = slurp(d / "log");
    ++studies;
    for (std::size_t at = log.find("particle-steps"); at != std::string::npos; at = log.find("particle-steps", at + 1)) ++variants;
  }
  EXPECT_GE(studies, 15);
  EXPECT_GE(variants, 60);
  fs::remove_all(d);
}

// docs/studies.md shows the study keys as `crushlab keys study` prints them (each section's block).
TEST(Study, DocsShowTheStudyKeys) {
  const fs::path d = scratch("keys");
  ASSERT_EQ(run_crushlab("keys study", d / "keys"), 0);
  const std::string keys = slurp(d / "keys"), doc = slurp(kSrc + "/docs/studies.md");
  int blocks = 0;
  for (std::size_t at = keys.find("<!-- BEGIN"); at != std::string::npos; at = keys.find("<!-- BEGIN", at + 1)) {
    const std::size_t end = keys.find("<!-- END keys -->", at);
    ASSERT_NE(end, std::string::npos);
    EXPECT_NE(doc.find(keys.substr(at, end - at)), std::string::npos) << keys.substr(at, end - at);
    ++blocks;
  }
  EXPECT_EQ(blocks, 5);
  fs::remove_all(d);
}

// crushlab check's cost follows the time step a variant will take. The automatic step is 2 / omega
// with omega^2 bounded by the bond springs b plus the contact and platen springs c (per mass):
// bonds x4 give 4b + c <= 4(b + c), so at most twice the cost, and at least the cost of the
// reference; bonds x0.25 give b/4 + c >= (b + c)/4, so at least half the cost and at most the
// reference's. The 2 mm grain's bonds dominate its bound, so x4 is near 2 (within 10 %).
TEST(Study, CheckCostFollowsTheVariantsTimeStep) {
  const fs::path d = scratch("cost");
  fs::create_directories(d);
  const fs::path study = d / "cost.toml";
  std::ofstream(study) << "base = \"" << kSrc << "/cases/crush/crush_2mm_reference.toml\"\n"
                       << "[[variant]]\nlabel = \"reference\"\n"
                       << "[[variant]]\nlabel = \"stiff\"\nset = { \"bond_variation.stiffness_scale\" = 4.0 }\n"
                       << "[[variant]]\nlabel = \"soft\"\nset = { \"bond_variation.stiffness_scale\" = 0.25 }\n";
  ASSERT_EQ(run_crushlab("check " + study.string() + " --jobs 1", d / "log"), 0) << slurp(d / "log");
  const std::string log = slurp(d / "log");
  if (log.find("cost not estimated") != std::string::npos) GTEST_SKIP() << "no committed runs beside this build's binary: " << log;
  auto cost = [&](const std::string& label) {
    const std::size_t at = log.find("  " + label + " ");
    EXPECT_NE(at, std::string::npos) << log;
    return at == std::string::npos ? NAN : std::stod(log.substr(log.find_first_not_of(' ', at + 2 + label.size())));
  };
  const double ref = cost("reference"), stiff = cost("stiff"), soft = cost("soft");
  EXPECT_LE(stiff / ref, 2.0 * (1 + 1e-9)) << log;
  EXPECT_GE(stiff / ref, 1.8) << log;
  EXPECT_GE(soft / ref, 0.5 * (1 - 1e-9)) << log;
  EXPECT_LT(soft / ref, 1.0) << log;
  fs::remove_all(d);
}
