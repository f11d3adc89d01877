// What happens around the computation, through the command line as a user meets it (the inputs
// that are refused: test_robustness_inputs.cpp):
//  - output paths that cannot be written are refused before any computation (exit 1, one line);
//  - a full disk (a file-size limit on the process; a 2 MiB tmpfs when running as root) ends in
//    one clear error, exit 1, and leaves neither a results folder nor a temporary one;
//  - a crushing series killed with SIGKILL and resumed gives the tests.csv of a straight run, also
//    when it is killed in the middle of a test (the test continues from its state in progress);
//    leftovers of killed runs are recognised: a stale checkpoint next to complete results, stale
//    ".partial-<pid>" folders, a grain file's .json without the grain file;
//  - --overwrite replaces only what crushlab wrote: never /, the current folder or its
//    ancestors, or a user's folder or file;
//  - a scene run killed and resumed gives the summary of a straight run; checkpoint files refuse
//    damage and read the old format.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <algorithm>
#include <thread>
#include <vector>

#include "cli_test_helpers.hpp"
#include "io/case_error.hpp"
#include "io/checkpoint_file.hpp"
#include "io/hdf5_file.hpp"
#include "robustness_helpers.hpp"

namespace fs = std::filesystem;
using namespace robustness;

namespace {

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A scene of 3000 spheres falling for a few steps: its particles_final.vtp is ~0.5 MB.
void write_scene(const fs::path& f) {
  std::ofstream(f) << "[simulation]\nduration = 2e-8\ntime_step = 1e-8\n[[material]]\nname = \"q\"\n"
                      "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\n[[particle_fill]]\n"
                      "material = \"q\"\nbox_min = [0, 0, 0]\nbox_max = [2e-2, 2e-2, 2e-2]\ncount = 3000\n"
                      "radius_min = 1e-4\n";
}

}  // namespace

TEST(Robustness, UnwritableOutputsAreRefusedBeforeAnyComputation) {
  const fs::path d = scratch("paths");
  write_scene(d / "scene.toml");
  std::ofstream(d / "afile") << "x";
  CliRun r = run(d, "run " + (d / "scene.toml").string() + " --output " + (d / "afile" / "sub" / "out").string());
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("is a file, not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("finished"), std::string::npos) << "computed before refusing: " << r.out;
  r = run(d, "run " + (d / "scene.toml").string() + " --output \"\"");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--output needs a non-empty path"), std::string::npos) << r.err;
  r = run(d, "run " + (d / "scene.toml").string() + " --output " + (d / "afile").string() + " --overwrite");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("exists and is not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "afile"), "x");  // never replaced
  if (::geteuid() != 0) {  // root writes anywhere: the permission case only means something for users
    fs::create_directories(d / "ro");
    fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    r = run(d, "run " + (d / "scene.toml").string() + " --output " + (d / "ro" / "out").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no write permission"), std::string::npos) << r.err;
    fs::permissions(d / "ro", fs::perms::owner_all);
  }
  fs::remove_all(d);
}

// The disk fills while the results are written: one line, exit 1, nothing left that looks
// complete or half-written, and the next run with room succeeds.
void expect_clean_full_disk(const fs::path& d, const fs::path& out, const std::string& prefix) {
  write_scene(d / "scene.toml");
  CliRun r = run(d, "run " + (d / "scene.toml").string() + " --output " + out.string() + " --quiet", prefix);
  EXPECT_EQ(r.rc, 1) << r.out << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("results:"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(any_leftover(out.parent_path(), out.filename().string() + ".partial"));
}

TEST(Robustness, FullDiskUnderAFileSizeLimitIsOneCleanError) {
  const fs::path d = scratch("fsize");
  expect_clean_full_disk(d, d / "out", "ulimit -f 100; ");  // 100 kB per file
  CliRun r = run(d, "run " + (d / "scene.toml").string() + " --output " + (d / "out").string() + " --quiet");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));
  fs::remove_all(d);
}

TEST(Robustness, FullDiskOnASmallTmpfsIsOneCleanError) {
  const fs::path d = scratch("tmpfs");
  fs::create_directories(d / "disk");
  if (::geteuid() != 0 || ::mount("tmpfs", (d / "disk").c_str(), "tmpfs", 0, "size=2m") != 0) {
    fs::remove_all(d);
    GTEST_SKIP() << "needs root and tmpfs (the file-size-limit test covers the same path)";
  }
  // fill most of it first, so the results do not fit
  std::ofstream(d / "disk" / "ballast", std::ios::binary) << std::string(1800 * 1024, 'x');
  expect_clean_full_disk(d, d / "disk" / "out", "");
  ::umount((d / "disk").c_str());
  fs::remove_all(d);
}

namespace {

void write_tiny_series(const fs::path& f) {
  std::ofstream(f) << "name = \"tiny\"\n[grain]\npath = \"" << kSrc << "/cases/grains/grain_2mm_normal.txt\"\n"
                   << "[material]\nyoung_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\nfriction = 0.55\n"
                      "[bond]\nnormal_stiffness = 4.75e14\ntensile_strength = 465e6\n[compression]\nplaten_velocity = 0.005\n"
                      "max_strain = 0.003\nsample_strain = 1e-4\n[series]\ntests = 4\nseed = 11\nworkers = 1\n[output]\nplots = false\n";
}

// The records of test 0 in a crushing series' results.h5, every bit of them (NaN included): what
// a resumed test must reproduce beyond the 7 digits of tests.csv.
std::string test0_records(const fs::path& results) {
  const crushlab::Hdf5Reader h5(results.string());
  std::string bits;
  const std::string t = "/tests/test_0000/";
  for (const char* d : {"strain", "time", "force_top", "force_bottom", "broken_ratio", "energy/strain_bonds", "energy/kinetic",
                        "energy/dissipated_slip", "energy/residual", "bonds/break_strain", "platen_contacts/peak/radius",
                        "platen_contacts/half_peak/radius"}) {
    const std::vector<double> v = h5.doubles(t + d);
    bits += std::string(d) + ":" + std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  for (const char* d : {"platen_contacts/peak/force", "platen_contacts/half_peak/point"}) {
    const std::vector<crushlab::Vec3> v = h5.vectors(t + d);
    bits += std::string(d) + ":" + std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(crushlab::Vec3));
  }
  return bits;
}

std::string without_wall_time(const std::string& csv) {
  std::string out, line;
  std::istringstream in(csv);
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

}  // namespace

TEST(Robustness, KilledSeriesResumesToTheSameResultsAndLeftoversAreHandled) {
  const fs::path d = scratch("kill");
  write_tiny_series(d / "tiny.toml");
  const std::string c = (d / "tiny.toml").string();
  CliRun r = run(d, "crush " + c + " --output " + (d / "straight").string() + " --quiet");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string reference = without_wall_time(slurp(d / "straight" / "tests.csv"));

  // start, kill -9 after the first checkpoint appears, resume
  const fs::path out = d / "killed";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string o = out.string();
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(kBin.c_str(), kBin.c_str(), "crush", c.c_str(), "--output", o.c_str(), "--quiet", (char*)nullptr);
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out.string() + ".checkpoint/test_0000.bin") &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(out.string() + ".checkpoint"));
  ASSERT_FALSE(fs::exists(out / "tests.csv"));
  r = run(d, "crush " + c + " --output " + out.string() + " --quiet");  // without --resume: refused
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("pass --resume"), std::string::npos) << r.err;
  r = run(d, "crush " + c + " --output " + out.string() + " --resume --quiet");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(without_wall_time(slurp(out / "tests.csv")), reference);
  EXPECT_FALSE(fs::exists(out.string() + ".checkpoint"));

  // killed between the results' rename and the checkpoint's removal: the stale checkpoint goes
  fs::create_directories(out.string() + ".checkpoint");
  fs::copy_file(c, out.string() + ".checkpoint/case.toml");
  r = run(d, "crush " + c + " --output " + out.string() + " --overwrite --quiet");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("left by a run that completed"), std::string::npos) << r.err;
  EXPECT_EQ(without_wall_time(slurp(out / "tests.csv")), reference);

  // a checkpoint cut off before its case.toml: --overwrite starts afresh, --resume alone refuses
  fs::create_directories(d / "cut.checkpoint");
  std::ofstream(d / "cut.checkpoint" / "test_0000.bin") << "partial";
  r = run(d, "crush " + c + " --output " + (d / "cut").string() + " --resume --quiet");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("holds no case.toml"), std::string::npos) << r.err;
  r = run(d, "crush " + c + " --output " + (d / "cut").string() + " --resume --overwrite --quiet");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(without_wall_time(slurp(d / "cut" / "tests.csv")), reference);

  // a stale temporary folder of a dead process is removed by the next run
  fs::create_directories(d / "next.partial-999999999");
  r = run(d, "crush " + c + " --output " + (d / "next").string() + " --quiet --tests 1");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(fs::exists(d / "next.partial-999999999"));
  fs::remove_all(d);
}

// A long test killed in the middle resumes from its state in progress (output.checkpoint_minutes),
// not from its start, to the same numbers as a straight run, bit for bit in its records (also
// when resumed with checkpoint_minutes = 0: no new state is written, the old one is used); a
// damaged state in progress is noted and the test runs from its start, to the same numbers again.
TEST(Robustness, KilledTestResumesFromItsStateInProgress) {
  const fs::path d = scratch("in_progress");
  write_tiny_series(d / "tiny.toml");
  const std::string c = (d / "tiny.toml").string();
  const std::string one = " --tests 1 --set compression.max_strain=0.02";
  CliRun r = run(d, "crush " + c + one + " --set output.checkpoint_minutes=0 --output " + (d / "straight").string() + " --quiet");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string reference = without_wall_time(slurp(d / "straight" / "tests.csv"));

  const fs::path out = d / "killed";
  const fs::path state = out.string() + ".checkpoint/test_0000.in_progress";
  const std::vector<std::string> args{"crush", c, "--tests", "1", "--set", "compression.max_strain=0.02", "--set",
                                      "output.checkpoint_minutes=0.0005", "--output", out.string(), "--quiet"};
  const pid_t pid = crushlab_test::spawn_silently(kBin, args);
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(state) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a few more states in progress
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(state)) << "no state in progress was written";
  ASSERT_FALSE(fs::exists(out / "tests.csv")) << "the test ended before it was killed: make it longer";
  fs::copy(out.string() + ".checkpoint", d / "checkpoint_copy", fs::copy_options::recursive);
  // resumed with checkpoint_minutes = 0 (a limit --resume may change): no new state, the old one is used
  r = run(d, "crush " + c + one + " --set output.checkpoint_minutes=0 --output " + out.string() + " --resume");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("1 test(s) continue from their state in progress"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("running that test from its start"), std::string::npos) << r.err;
  EXPECT_EQ(without_wall_time(slurp(out / "tests.csv")), reference);
  EXPECT_TRUE(test0_records(out / "results.h5") == test0_records(d / "straight" / "results.h5")) << "the records differ in some bit";
  EXPECT_FALSE(fs::exists(out.string() + ".checkpoint"));

  // the same state cut in half: noted, the test runs from its start (and may change the interval)
  fs::remove_all(out);
  fs::copy(d / "checkpoint_copy", out.string() + ".checkpoint", fs::copy_options::recursive);
  {
    const std::string bytes = slurp(state);
    std::ofstream(state, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  }
  r = run(d, "crush " + c + one + " --set output.checkpoint_minutes=0.0005 --output " + out.string() + " --resume");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("running that test from its start"), std::string::npos) << r.err;
  EXPECT_EQ(without_wall_time(slurp(out / "tests.csv")), reference);
  fs::remove_all(d);
}

TEST(Robustness, GrainFilePropertiesWithoutTheGrainFileAreReplaced) {
  const fs::path d = scratch("generate");
  std::ofstream(d / "g.toml") << "[grain]\ndiameter = 1.2e-3\nd_min = 0.4e-3\nd_max = 0.5e-3\n[output]\nfile = \"g.txt\"\n";
  // killed between moving the properties and the grain file into place (complete files: each is
  // written under a temporary name and renamed)
  std::ofstream(d / "g.txt.json") << "{\n  \"name\": \"left by a killed run\",\n  \"micrograin_volume_m3\": 1e-9\n}\n";
  fs::create_directories(d / "g.txt.partial-999999999");
  CliRun r = run(d, "generate " + (d / "g.toml").string() + " --quiet");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "g.txt"));
  EXPECT_EQ(slurp(d / "g.txt.json").find("left by a killed run"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "g.txt.partial-999999999"));
  r = run(d, "generate " + (d / "g.toml").string() + " --quiet");  // now it exists: refused
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("exists already"), std::string::npos) << r.err;
  // --overwrite replaces only crushlab's files: not a user's file at the grain file's name or its
  // siblings' (with or without the grain file), nothing of them touched
  const std::string mine = "my notes\n";
  for (const char* f : {"h.txt", "k.txt.json", "m.txt.vtp"}) {
    std::ofstream(d / f) << mine;
    const std::string out = (d / std::string(f).substr(0, 5)).string();
    r = run(d, "generate " + (d / "g.toml").string() + " --quiet --output " + out + " --overwrite");
    EXPECT_EQ(r.rc, 1) << f;
    EXPECT_NE(r.err.find("was not written by crushlab generate"), std::string::npos) << f << ": " << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
    EXPECT_EQ(slurp(d / f), mine) << f;
    EXPECT_FALSE(fs::exists(out) && std::string(f) != "h.txt") << f;
  }
  fs::remove_all(d);
}

// --overwrite replaces only what crushlab wrote, and never a folder the command runs in: the
// filesystem root, the current folder and its ancestors are refused (with or without
// --overwrite), so is a folder of the user's; a crushlab results folder (its marker file, or a
// summary.json of an older crushlab) is replaced. Nothing is deleted by a refused command.
TEST(Robustness, OverwriteReplacesOnlyCrushlabResultsFolders) {
  const fs::path d = scratch("overwrite");
  fs::create_directories(d / "work" / "here");
  const fs::path here = d / "work" / "here";
  std::ofstream(here / "scene.toml") << "[simulation]\nduration = 2e-8\ntime_step = 1e-8\n[[material]]\nname = \"q\"\n"
                                        "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\n"
                                        "material = \"q\"\nposition = [0, 0, 1e-3]\nradius = 1e-3\n";
  std::ofstream(here / "keep.txt") << "keep";
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "data.txt") << "data";
  const std::string cd = "cd " + here.string() + " && ";
  struct Refused { std::string output, expect; };
  const std::vector<Refused> refused = {
      {".", "is the current folder"}, {"./", "is the current folder"}, {"..", "one of its ancestors"},
      {"../..", "one of its ancestors"}, {here.string() + "/", "is the current folder"}, {"/", "filesystem root"},
      {"/tmp/..", "filesystem root"}, {(d / "mine").string(), "not a crushlab results folder"}};
  for (const Refused& x : refused)
    for (const char* ow : {" --overwrite", ""}) {
      if (*ow && x.output[0] == '/' && x.expect == "filesystem root") continue;  // never risk / itself: without --overwrite only
      const CliRun r = run(d, "run scene.toml --quiet --threads 1 --output " + x.output + ow, cd);
      EXPECT_EQ(r.rc, 1) << x.output << ow;
      const std::string expect = *ow || x.expect != "not a crushlab results folder" ? x.expect : "exists already";
      EXPECT_NE(r.err.find(expect), std::string::npos) << x.output << ow << ": " << r.err;
      EXPECT_EQ(r.out.find("finished"), std::string::npos) << x.output << ": computed before refusing";
    }
  EXPECT_EQ(slurp(here / "keep.txt"), "keep");
  EXPECT_EQ(slurp(here / "scene.toml").substr(0, 12), "[simulation]");
  EXPECT_EQ(slurp(d / "mine" / "data.txt"), "data");
  EXPECT_TRUE(fs::exists("/tmp"));
  // a results folder written by crushlab (trailing separator: the same folder) is replaced
  CliRun r = run(d, "run scene.toml --quiet --threads 1 --output res/", cd);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(here / "res" / ".crushlab-results"));
  EXPECT_FALSE(fs::exists(here / "res" / ".checkpoint")) << "the checkpoint belongs beside the folder";
  // ... but not while it holds a file crushlab did not write there (the marker lists what it wrote)
  std::ofstream(here / "res" / "extra") << "x";
  fs::create_directories(here / "res" / "notes");
  r = run(d, "run scene.toml --quiet --threads 1 --output res --overwrite", cd);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("holds extra, notes/, which crushlab did not write there"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("finished"), std::string::npos) << "computed before refusing";
  EXPECT_EQ(slurp(here / "res" / "extra"), "x");
  fs::remove(here / "res" / "extra");
  fs::remove(here / "res" / "notes");
  r = run(d, "run scene.toml --quiet --threads 1 --output res --overwrite", cd);
  ASSERT_EQ(r.rc, 0) << r.err;
  // ... so is one of an older crushlab (no marker; its summary.json names crushlab)
  fs::remove(here / "res" / ".crushlab-results");
  r = run(d, "run scene.toml --quiet --threads 1 --output res --overwrite", cd);
  EXPECT_EQ(r.rc, 0) << r.err;
  // ... but never when it holds an input of the run (here the case file itself)
  fs::copy_file(here / "scene.toml", here / "res" / "input.toml");
  r = run(d, "run res/input.toml --quiet --threads 1 --output res --overwrite", cd);
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.err.find("an input of this run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(here / "res" / "input.toml"));
  // a symbolic link to nothing is refused before the run
  fs::create_symlink(d / "nowhere", here / "dangling");
  r = run(d, "run scene.toml --quiet --threads 1 --output dangling", cd);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("symbolic link to nothing"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("finished"), std::string::npos) << r.out;
  fs::remove_all(d);
}

// crushlab run restarts: killed after a checkpoint and resumed, the summary's numbers (steps,
// energies, wall forces: every digit JSON prints) equal a run that never stopped; dumps and the
// ParaView series are in the results.
TEST(Robustness, KilledSceneRunResumesToTheSameSummary) {
  const fs::path d = scratch("runresume");
  std::ofstream(d / "s.toml") << "[simulation]\nduration = 0.05\nlocal_damping = 0.1\n[[material]]\nname = \"q\"\n"
                                 "young_modulus = 1e8\npoisson_ratio = 0.25\ndensity = 2650.0\nfriction = 0.3\n"
                                 "[[particle_fill]]\nmaterial = \"q\"\nbox_min = [0, 0, 0]\nbox_max = [4e-3, 4e-3, 8e-3]\n"
                                 "count = 300\nradius_min = 1e-4\nradius_max = 1.5e-4\n[[wall]]\nname = \"base\"\n"
                                 "point = [0, 0, 0]\nnormal = [0, 0, 1]\nfriction = 0.3\n"
                                 "[output]\ninterval = 500\ndump_interval = 5000\nvtp_interval = 10000\ncheckpoint_minutes = 0.0002\n";
  const std::string c = (d / "s.toml").string();
  CliRun r = run(d, "run " + c + " --output " + (d / "straight").string() + " --quiet --threads 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  auto strip = [](std::string s) {  // the summary without the timing lines
    std::string out, line;
    std::istringstream in(s);
    while (std::getline(in, line))
      if (line.find("wall_time") == std::string::npos && line.find("particle_steps_per_s") == std::string::npos &&
          line.find("case_file") == std::string::npos)
        out += line + "\n";
    return out;
  };
  const std::string reference = strip(slurp(d / "straight" / "summary.json"));
  EXPECT_TRUE(fs::exists(d / "straight" / "particles.pvd"));
  EXPECT_FALSE(fs::is_empty(d / "straight" / "dumps"));
  const fs::path out = d / "killed";
  const pid_t pid = crushlab_test::spawn_silently(kBin, {"run", c, "--output", out.string(), "--quiet", "--threads", "1"});
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out.string() + ".checkpoint/state.bin") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  if (fs::exists(out / "summary.json")) GTEST_SKIP() << "the run finished before it could be killed";
  r = run(d, "run " + c + " --output " + out.string() + " --resume --quiet --threads 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("resuming"), std::string::npos) << r.out;
  EXPECT_EQ(strip(slurp(out / "summary.json")), reference);
  fs::remove_all(d);
}

// Checkpoint files carry the FNV-1a hash of their fields: one changed byte is "damaged", a cut
// file "truncated", both CaseErrors naming the file; a file of the format before the hash
// (magic, fields, magic) is still read with the same values.
TEST(Robustness, CheckpointFilesRefuseDamageAndReadTheOldFormat) {
  const fs::path d = scratch("checkpoint_hash");
  const char magic[8] = {'C', 'K', 'T', 'E', 'S', 'T', '0', '1'};
  std::vector<double> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.1 * i);
  const std::string name = "a test record";
  const std::string f = (d / "state.bin").string();
  crushlab::write_checkpoint_file(f, magic, [&](crushlab::BinaryOut& o) { o(name), o(x); });
  auto read = [&](std::vector<double>& y, std::string& s) {
    crushlab::read_checkpoint_file(f, magic, "test checkpoint", [&](crushlab::BinaryIn& i) { i(s), i(y); });
  };
  std::vector<double> y;
  std::string s;
  read(y, s);
  EXPECT_EQ(y, x);
  EXPECT_EQ(s, name);
  std::string bytes = slurp(f);
  auto expect_error = [&](const std::string& content, const std::string& what) {
    std::ofstream(f, std::ios::binary | std::ios::trunc) << content;
    try {
      read(y, s);
      ADD_FAILURE() << what << ": read without an error";
    } catch (const crushlab::CaseError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  };
  std::string flipped = bytes;
  flipped[8 + 8 + name.size() + 8 + 500 * 8 + 3] ^= 0x10;  // inside x[500]
  expect_error(flipped, "damaged");
  expect_error(bytes.substr(0, bytes.size() / 2), "truncated");
  expect_error(bytes.substr(0, bytes.size() - 8), "truncated");  // the trailer cut off
  expect_error(flipped, "pass --overwrite");                       // the default way on ...
  std::ofstream(f, std::ios::binary | std::ios::trunc) << flipped;  // ... and none where the caller re-runs
  try {
    crushlab::read_checkpoint_file(f, magic, "test checkpoint", [&](crushlab::BinaryIn& i) { i(s), i(y); }, "");
    ADD_FAILURE() << "damaged file read without an error";
  } catch (const crushlab::CaseError& e) {
    EXPECT_EQ(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
  }
  // the old format: the same fields without the hash tag and hash
  std::string old = bytes.substr(0, bytes.size() - 24) + std::string(magic, 8);
  std::ofstream(f, std::ios::binary | std::ios::trunc) << old;
  y.clear();
  s.clear();
  read(y, s);
  EXPECT_EQ(y, x);
  EXPECT_EQ(s, name);
  fs::remove_all(d);
}
