// What happens around the computation, through the command line as a user meets it:
//  - output paths that cannot be written are refused before any computation (exit 1, one line);
//  - a full disk (a file-size limit on the process; a 2 MiB tmpfs when running as root) ends in
//    one clear error, exit 1, and leaves neither a results folder nor a temporary one;
//  - a crushing series killed with SIGKILL and resumed gives the tests.csv of a straight run;
//    leftovers of killed runs are recognised: a stale checkpoint next to complete results, stale
//    ".partial-<pid>" folders, a grain file's .json without the grain file;
//  - --overwrite replaces only what crushlab wrote: never /, the current folder or its
//    ancestors, or a user's folder or file.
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

namespace fs = std::filesystem;

namespace {

const std::string kBin = CRUSHLAB_BINARY;
const std::string kSrc = CRUSHLAB_SOURCE_DIR;

struct CliRun {
  int rc = -1;
  std::string out, err;
};

using crushlab_test::slurp;

CliRun run(const fs::path& dir, const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + kBin + " " + args + " > " + (dir / "stdout").string() + " 2> " + (dir / "stderr").string();
  const int st = std::system(("bash -c '" + cmd + "'").c_str());
  CliRun r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

fs::path scratch(const std::string& name) { return crushlab_test::scratch_dir("robust_" + name); }

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool any_leftover(const fs::path& dir, const std::string& name) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(name, 0) == 0) return true;
  }
  return false;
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
  std::ofstream(here / "res" / "extra") << "x";
  r = run(d, "run scene.toml --quiet --threads 1 --output res --overwrite", cd);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(fs::exists(here / "res" / "extra"));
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

// crushlab check tells the kind of a case by its tables and validates it with that kind's own
// reader, as its command would: every committed case of each kind is valid; an unknown key, a
// scene's time step over its critical estimate or longer than its duration, a folder or a device
// as the case file are refused with exit 1 naming the file (and the key); an out-of-range value
// is printed so that it reads back (1.0000001, not 1); an option of another command is refused.
TEST(Robustness, CheckValidatesEveryKindOfCaseLikeItsCommand) {
  const fs::path d = scratch("check");
  const std::vector<std::pair<std::string, std::string>> valid = {
      {"cases/settling_pack.toml", "valid"},
      {"cases/grains/grain_2mm_normal.toml", "valid generation case"},
      {"cases/crush/crush_2mm_reference.toml", "valid crush case"},
      {"cases/oedometer/oedometer_loose_reference.toml", "valid oedometer case"},
      {"cases/calibration/tension_reference.toml", "valid calibration case"},
      {"cases/fem_sphere_diametral.toml", "valid fem case"}};
  for (const auto& [file, expect] : valid) {
    const CliRun r = run(d, "check " + kSrc + "/" + file);
    EXPECT_EQ(r.rc, 0) << file << ": " << r.err;
    EXPECT_NE(r.out.find(expect), std::string::npos) << file << ": " << r.out;
    // the same case with one unknown key in its first table: refused by its own reader
    std::string text = slurp(kSrc + "/" + file);
    const auto table = text.find("\n[");
    ASSERT_NE(table, std::string::npos) << file;
    const auto eol = text.find('\n', table + 1);
    text.insert(eol + 1, "no_such_key = 1\n");
    const fs::path bad = fs::path(kSrc) / fs::path(file).parent_path() / ("check_probe_" + std::to_string(::getpid()) + ".toml");
    std::ofstream(bad) << text;  // beside the original: its relative paths still resolve
    const CliRun b = run(d, "check " + bad.string());
    fs::remove(bad);
    EXPECT_EQ(b.rc, 1) << file << ": " << b.out;
    EXPECT_NE(b.err.find("no_such_key"), std::string::npos) << file << ": " << b.err;
    EXPECT_NE(b.err.find(bad.string()), std::string::npos) << file << ": the message names the file: " << b.err;
  }
  const std::string scene = "[simulation]\nduration = 1e-5\ntime_step = TS\n[[material]]\nname = \"q\"\n"
                            "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\nmaterial = \"q\"\n"
                            "position = [0, 0, 0]\nradius = 1e-4\n[[particle]]\nmaterial = \"q\"\nposition = [0, 0, 1.99e-4]\n"
                            "radius = 1e-4\n";
  auto with = [&](const std::string& ts) {
    std::string t = scene;
    t.replace(t.find("TS"), 2, ts);
    return t;
  };
  struct Bad { const char* name; std::string text, expect; };
  const std::vector<Bad> bad = {
      {"critical", with("1e-6"), "critical time step"},
      {"longer", with("1e-4\nforce_time_step = true"), "longer than simulation.duration"},
      {"exact", with("1e-9\ntime_step_safety = 1.0000001"), "value 1.0000001 is out of range"},
      {"kind", "[nothing]\nx = 1\n", "cannot tell what kind of case"}};
  for (const Bad& b : bad) {
    const fs::path f = d / (std::string(b.name) + ".toml");
    std::ofstream(f) << b.text;
    const CliRun r = run(d, "check " + f.string());
    EXPECT_EQ(r.rc, 1) << b.name << ": " << r.out;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(f.string()), std::string::npos) << b.name << ": " << r.err;
    if (std::string(b.name) != "kind") {
      const CliRun rr = run(d, "run " + f.string() + " --output " + (d / "out").string());  // run agrees
      EXPECT_EQ(rr.rc, 1) << b.name;
      EXPECT_FALSE(fs::exists(d / "out")) << b.name;
    }
  }
  CliRun r = run(d, "check " + (d / "..").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("is a folder, not a case file"), std::string::npos) << r.err;
  r = run(d, "check /dev/null");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  r = run(d, "check " + kSrc + "/cases/settling_pack.toml --tests 5");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--tests is not an option of crushlab check"), std::string::npos) << r.err;
  r = run(d, "run " + kSrc + "/cases/settling_pack.toml --threads \" 2\" --output " + (d / "out").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--threads expects an integer"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

// Hostile inputs behind the case files, each refused by `crushlab check` (so before any run) with
// exit 1 naming the file and what is wrong: a device as the grain file (it would never end), a
// control character in a name (it would end up as a record in a file header), a generation box
// whose size overflows, an oedometer box narrower than its grain's true extent or one with
// billions of cells per row, a tension lattice whose grips hold every layer, FEM meshes no
// machine holds.
TEST(Robustness, HostileInputsBehindCaseFilesAreRefusedByCheck) {
  const fs::path d = scratch("hostile");
  auto with = [&](const std::string& file, const std::string& from, const std::string& to) {
    std::string t = slurp(kSrc + "/" + file);
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << file << ": " << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  const std::string grain2 = kSrc + "/cases/grains/grain_2mm_normal.txt";
  struct Bad { const char* name; std::string dir, text, expect; };
  const std::vector<Bad> bad = {
      {"device", "cases/crush", with("cases/crush/crush_2mm_reference.toml", "../grains/grain_2mm_normal.txt", "/dev/zero"),
       "is not a regular file"},
      {"newline", "cases/grains", with("cases/grains/grain_2mm_normal.toml", "name = \"grain_2mm_normal\"", "name = \"x\\nbond 0 0\""),
       "control character"},
      {"overflow", "cases/grains", with("cases/grains/grain_2mm_normal.toml", "diameter = 2.0e-3", "diameter = 1e300"), "overflow"},
      {"narrow_box", "cases/oedometer", with("cases/oedometer/oedometer_loose_reference.toml", "side = 16e-3", "side = 4.05e-3"),
       "its balls' reach"},
      {"wide_box", "cases/oedometer", with("cases/oedometer/oedometer_loose_reference.toml", "side = 16e-3", "side = 1e3"),
       "per row (allowed: at most 10,000)"},
      {"fem_refine", "cases", with("cases/fem_sphere_diametral.toml", "global_refinements = 1", "global_refinements = 6"),
       "unknowns (estimated) need about"},
      {"fem_thick", "cases", with("cases/fem_sphere_diametral.toml", "[grain]", "[grain]\nthickness = 1e-3"), "only for grain.dimension = 2"},
  };
  for (const Bad& b : bad) {
    const fs::path f = fs::path(kSrc) / b.dir / ("hostile_probe_" + std::string(b.name) + "_" + std::to_string(::getpid()) + ".toml");
    std::ofstream(f) << b.text;  // beside the original: its relative paths resolve
    const CliRun r = run(d, "check " + f.string());
    fs::remove(f);
    EXPECT_EQ(r.rc, 1) << b.name << ": " << r.out;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(f.string()), std::string::npos) << b.name << ": the message names the case file: " << r.err;
  }
  // a tension test whose default grips take both layers of a 2-layer lattice
  std::ofstream(d / "tension.toml") << "[specimen]\nlattice = [2, 2, 2]\nlattice_radius = 0.25e-3\n[material]\nyoung_modulus = 90e9\n"
                                       "poisson_ratio = 0.08\ndensity = 2650.0\nfriction = 0.55\n[bond]\nnormal_stiffness = 4.75e14\n"
                                       "tensile_strength = 465e6\n[test]\nkind = \"tension\"\nplaten_velocity = 0.01\n";
  CliRun r = run(d, "check " + (d / "tension.toml").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("test.grip_length"), std::string::npos) << r.err;
  // size-effect: a tests.csv with trailing garbage in a number is refused, not read as 37.8
  const fs::path series = d / "series";
  fs::copy(kSrc + "/docs/crush_runs/crush_2mm_reference_n48", series, fs::copy_options::recursive);
  const std::string csv = slurp(series / "tests.csv");
  r = run(d, "size-effect " + series.string() + " " + kSrc + "/docs/crush_runs/crush_3mm_reference_n32 --output " + (d / "se").string());
  EXPECT_EQ(r.rc, 0) << r.err;
  fs::remove_all(d / "se");
  {
    std::istringstream in(csv);
    std::string head, line, out;
    std::getline(in, head);
    std::vector<std::string> h;
    std::istringstream hs(head);
    for (std::string c; std::getline(hs, c, ',');) h.push_back(c);
    const std::size_t col = std::find(h.begin(), h.end(), "peak_force_N") - h.begin();
    ASSERT_LT(col, h.size());
    out = head + "\n";
    std::getline(in, line);
    std::vector<std::string> v;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(c);
    v[col] += "abc";
    for (std::size_t k = 0; k < v.size(); ++k) out += (k ? "," : "") + v[k];
    out += "\n";
    while (std::getline(in, line)) out += line + "\n";
    std::ofstream(series / "tests.csv") << out;
  }
  r = run(d, "size-effect " + series.string() + " " + kSrc + "/docs/crush_runs/crush_3mm_reference_n32 --output " + (d / "se").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("abc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "se"));
  fs::remove_all(d);
}

// Scene inputs that no time step resolves, or that would corrupt the results, are refused with exit
// 1 naming the file (check and run agree): an auto step of 0 s or longer than the duration, a mass
// below double precision, particles overlapping by more than half a radius, a wall's face through
// a centre, duplicate output pairs, a wall name that is no HDF5 group name; states that outgrow the run end it as failed (exit 4,
// results marked failed); a linear-law scene without contacts at the start gets the stable step
// of its springs, by hand 0.8 x 2 / sqrt(2 max(k_n, 3.5 k_s) / m) (it was infinite: t = inf after
// one step, exit 0); leftovers of a run stopped before its first checkpoint are removed, not
// offered for --resume; a checkpoint that cannot be read is exit 1 with the way out.
TEST(Robustness, SceneInputsNoTimeStepResolvesAreRefused) {
  const fs::path d = scratch("scene_hostile");
  const std::string base = "[simulation]\nduration = 1e-5\ntime_step = \"auto\"\n[[material]]\nname = \"q\"\n"
                           "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = DENSITY\nfriction = 0.5\n"
                           "[[particle]]\nmaterial = \"q\"\nposition = [0, 0, 1e-3]\nradius = 0.5e-3\nEXTRA\n"
                           "[[particle]]\nmaterial = \"q\"\nposition = [0, 0, 2.05e-3]\nradius = 0.5e-3\n"
                           "[[wall]]\nname = \"WALL\"\npoint = [0, 0, 0.45e-3]\nnormal = [0, 0, 1]\n[output]\ninterval = 10\nOUTPUT\n";
  auto scene = [&](const std::string& density, const std::string& extra, const std::string& wall, const std::string& output) {
    std::string t = base;
    for (const auto& [k, v] : {std::pair<std::string, std::string>{"DENSITY", density}, {"EXTRA", extra}, {"WALL", wall}, {"OUTPUT", output}})
      t.replace(t.find(k), k.size(), v);
    return t;
  };
  struct Bad { const char* name; std::string text, expect; int rc; };
  const std::vector<Bad> bad = {
      {"velocity", scene("2650.0", "velocity = [0, 0, -1e299]", "base", ""), "came out as", 1},
      {"density", scene("1e300", "", "base", ""), "longer than simulation.duration", 1},
      {"pairs", scene("2650.0", "", "base", "pairs = [[0, 1], [1, 0]]"), "given twice", 1},
      {"wall_name", scene("2650.0", "", "a/force_x", ""), "wall[0].name", 1},
      {"spin", scene("2650.0", "angular_velocity = [0, 0, 1e299]", "base", ""), "non-finite energy", 4},
      {"light", scene("1e-300", "", "base", ""), "not positive normal numbers", 1},
      {"overlap", [&] { std::string t = scene("2650.0", "", "base", ""); t.replace(t.find("[0, 0, 2.05e-3]"), 15, "[0, 0, 1.1e-3]"); return t; }(),
       "overlap by", 1},
      {"cut", [&] { std::string t = scene("2650.0", "", "base", ""); t.replace(t.find("[0, 0, 0.45e-3]"), 15, "[0, 0, 1.0e-3]"); return t; }(),
       "behind the face of wall", 1}};
  for (const Bad& b : bad) {
    const fs::path f = d / (std::string(b.name) + ".toml"), out = d / (std::string(b.name) + "_out");
    std::ofstream(f) << b.text;
    if (b.rc == 1) {
      const CliRun c = run(d, "check " + f.string());
      EXPECT_EQ(c.rc, 1) << b.name << ": " << c.out;
      EXPECT_NE(c.err.find(b.expect), std::string::npos) << b.name << ": " << c.err;
    }
    const CliRun r = run(d, "run " + f.string() + " --threads 1 --quiet --output " + out.string());
    EXPECT_EQ(r.rc, b.rc) << b.name << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(f.string()), std::string::npos) << b.name << ": " << r.err;
    if (b.rc == 1) {
      EXPECT_FALSE(fs::exists(out)) << b.name;
    } else {
      EXPECT_NE(slurp(out / "summary.json").find("\"failed\""), std::string::npos) << b.name;
    }
  }
  // a typo in a key asked about only for its presence is listed with it
  std::ofstream(d / "typo.toml") << scene("2650.0", "", "base", "").replace(0, 12, "[simulation]\nstop_at_equilibrum = 1e-4");
  CliRun r = run(d, "check " + (d / "typo.toml").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("stop_at_equilibrium"), std::string::npos) << r.err;
  // the linear law: the springs' stable step, by hand
  std::string linear = scene("2650.0", "", "base", "");
  linear.replace(linear.find("friction = 0.5"), 14, "friction = 0.5\nnormal_stiffness = 1e6\nshear_stiffness = 1e6");
  std::ofstream(d / "linear.toml") << "[contact]\nnormal = \"linear\"\n" << linear;
  r = run(d, "run " + (d / "linear.toml").string() + " --threads 1 --quiet --output " + (d / "linear_out").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string js = slurp(d / "linear_out" / "summary.json");
  const double m = 2650.0 * 4.0 / 3.0 * M_PI * std::pow(0.5e-3, 3), dt = 0.8 * 2 / std::sqrt(2 * 3.5e6 / m);
  const auto at = js.find("\"time_step_s\"");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(js.substr(js.find(':', at) + 1)), dt, 1e-9 * dt);
  // stopped before its first checkpoint: the stateless folder goes with a note
  fs::create_directories(d / "lin2.checkpoint" / "dumps");
  fs::copy_file(d / "linear.toml", d / "lin2.checkpoint" / "case.toml");
  r = run(d, "run " + (d / "linear.toml").string() + " --threads 1 --quiet --output " + (d / "lin2").string());
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("nothing to resume"), std::string::npos) << r.err;
  // --resume without a checkpoint says so
  r = run(d, "run " + (d / "linear.toml").string() + " --threads 1 --quiet --resume --output " + (d / "lin3").string());
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("nothing to resume"), std::string::npos) << r.err;
  // a checkpoint that cannot be read: exit 1 and the way out
  fs::create_directories(d / "lin4.checkpoint");
  fs::copy_file(d / "linear.toml", d / "lin4.checkpoint" / "case.toml");
  std::ofstream(d / "lin4.checkpoint" / "state.bin") << "garbage";
  r = run(d, "run " + (d / "linear.toml").string() + " --threads 1 --quiet --resume --output " + (d / "lin4").string());
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  fs::remove_all(d);
}

// A crushing case whose test cannot end is refused by check (and so by crush) before anything
// runs, naming the key and the bound: a platen creeping at 1e-300 m/s (it ran for ever), a drop
// allowed 1e300 s, a record sampled every 1e-300 of strain (a sample every step).
TEST(Robustness, CrushTestsThatCannotEndAreRefused) {
  const fs::path d = scratch("cannot_end");
  // the probes live in the scratch folder (other tests scan cases/crush), the grain by its full path
  std::string base = slurp(kSrc + "/cases/crush/crush_2mm_reference.toml");
  const std::string rel = "\"../grains/grain_2mm_normal.txt\"";
  ASSERT_NE(base.find(rel), std::string::npos);
  base.replace(base.find(rel), rel.size(), "\"" + kSrc + "/cases/grains/grain_2mm_normal.txt\"");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = base;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  struct Bad { const char* name; std::string text, expect; };
  const std::vector<Bad> bad = {
      {"creep", with("platen_velocity = 0.005", "platen_velocity = 1e-300"), "[compression] platen_velocity"},
      {"drop", with("[series]", "[drop]\nmax_time = 1e300\n[series]"), "[drop] max_time"},
      {"samples", with("max_strain = 0.05", "max_strain = 0.05\nsample_strain = 1e-300"), "sample_strain"},
      {"fixed_step", with("max_strain = 0.05", "max_strain = 0.05\ntime_step = 1e-5"), "exceeds the"},
  };
  for (const Bad& b : bad) {
    const fs::path f = d / ("cannot_end_" + std::string(b.name) + ".toml");
    std::ofstream(f) << b.text;
    const CliRun c = run(d, "check " + f.string());
    const CliRun s = run(d, "crush " + f.string() + " --tests 1 --output " + (d / b.name).string());
    fs::remove(f);
    EXPECT_EQ(c.rc, 1) << b.name << ": " << c.out << c.err;
    EXPECT_NE(c.err.find(b.expect), std::string::npos) << b.name << ": " << c.err;
    EXPECT_NE(c.err.find(f.string()), std::string::npos) << b.name << ": the message names the case file: " << c.err;
    EXPECT_EQ(s.rc, 1) << b.name << ": crush refuses it too: " << s.err;
    EXPECT_FALSE(fs::exists(d / b.name)) << b.name << ": nothing written";
  }
  // the reference case itself passes (the bound is far from real cases)
  const CliRun ok = run(d, "check " + kSrc + "/cases/crush/crush_2mm_reference.toml");
  EXPECT_EQ(ok.rc, 0) << ok.err;
  fs::remove_all(d);
}

// Issue 30: the oedometer and the virtual material tests refuse, like crush, what cannot end or
// whose steps round to nothing, in check and in the command alike, before anything is written,
// naming the file and the key: a platen at 1e-300 m/s; 100,000 grains in a column over a 2.6 mm
// base (24 m of platen travel at least: it placed grains for minutes in silence); a load step's loading substep of 1e300 s
// or of less than half a time step; a rest substep that rounds to no step; a platen too slow to
// reach the final height within max_load_steps; a sedimentation allowed 1e300 s or given a fixed
// step far above the clumps' stable one (it blew up: exit 4 at step 200); a calibration platen
// at 1e-300 m/s (an ETA of 300 digits), a settling of 1e300 s, and a fixed step far above the
// critical one (was exit 3, an internal error).
TEST(Robustness, OedometerAndCalibrationRunsThatCannotEndAreRefused) {
  const fs::path d = scratch("cannot_end_protocols");
  auto case_from = [&](const std::string& file, const std::string& rel, const std::string& abs) {
    std::string t = slurp(kSrc + "/" + file);
    EXPECT_NE(t.find(rel), std::string::npos) << file;
    if (t.find(rel) != std::string::npos) t.replace(t.find(rel), rel.size(), abs);  // the probes live in the scratch folder
    return t;
  };
  const std::string oed = case_from("tests/cases_oedometer/tiny.toml", "../../cases/grains", kSrc + "/cases/grains");
  const std::string cal = case_from("cases/calibration/uniaxial_reference.toml", "../specimens", kSrc + "/cases/specimens");
  auto with = [](std::string t, const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  struct Bad { const char* name; const char* command; std::string text, expect; };
  const std::vector<Bad> bad = {
      {"creep", "oedometer", with(oed, "platen_velocity = 0.01", "platen_velocity = 1e-300"), "compression.platen_velocity = 1e-300"},
      {"long_load", "oedometer", with(oed, "loading_time = 0.02", "loading_time = 1e300"), "compression.loading_time = 1e+300"},
      {"short_load", "oedometer", with(oed, "loading_time = 0.02", "loading_time = 1e-9"), "compression.loading_time = 1e-09 s is shorter than half a time step"},
      {"short_rest", "oedometer", with(oed, "rest_time = 0.002", "rest_time = 1e-8"), "compression.rest_time = 1e-08 s is shorter"},
      {"load_steps", "oedometer", with(oed, "platen_velocity = 0.01", "platen_velocity = 1e-5"), "compression.max_load_steps = 1000"},
      {"column", "oedometer", with(with(oed, "side = 4.1e-3", "side = 2.6e-3"), "count = 12", "count = 100000"), "24.2 m"},
      {"sed_time", "oedometer", with(oed, "[series]", "[sedimentation]\nmax_time = 1e300\n[series]"), "sedimentation.max_time = 1e+300"},
      {"sed_step", "oedometer", with(oed, "[series]", "[sedimentation]\ntime_step = 1e-3\n[series]"), "sedimentation.time_step = 0.001 s exceeds the stable step"},
      {"cal_creep", "calibrate", with(cal, "platen_velocity = 0.02 ", "platen_velocity = 1e-300 "), "test.platen_velocity = 1e-300"},
      {"cal_settle", "calibrate", with(cal, "max_strain = 0.03", "max_strain = 0.03\nsettle_max_time = 1e300"), "test.settle_max_time = 1e+300"},
      {"cal_step", "calibrate", with(cal, "max_strain = 0.03", "max_strain = 0.03\ntime_step = 1e-3"), "test.time_step = 0.001 s exceeds the critical time step"},
  };
  for (const Bad& b : bad) {
    const fs::path f = d / ("case_" + std::string(b.name) + ".toml");
    std::ofstream(f) << b.text;
    const CliRun c = run(d, "check " + f.string());
    EXPECT_EQ(c.rc, 1) << b.name << ": " << c.out << c.err;
    EXPECT_NE(c.err.find(b.expect), std::string::npos) << b.name << ": " << c.err;
    EXPECT_NE(c.err.find(f.string()), std::string::npos) << b.name << ": the message names the case file: " << c.err;
    const CliRun r = run(d, std::string(b.command) + " " + f.string() + " --threads 1 --output " + (d / b.name).string());
    EXPECT_EQ(r.rc, 1) << b.name << ": " << b.command << " refuses it too: " << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.name << ": " << r.err;
    EXPECT_FALSE(any_leftover(d, std::string(b.name) + ".")) << b.name << ": nothing written (no checkpoint)";
    EXPECT_FALSE(fs::exists(d / b.name)) << b.name << ": nothing written";
  }
  // the unchanged cases pass (the bounds are far from real cases)
  for (const std::string& t : {oed, cal}) {
    std::ofstream(d / "ok.toml") << t;
    const CliRun ok = run(d, "check " + (d / "ok.toml").string());
    EXPECT_EQ(ok.rc, 0) << ok.err;
  }
  fs::remove_all(d);
}

// Issue 30, honest states: a scene whose stop criterion (stop_at_equilibrium) is not met by the end
// of its duration says so (summary.json status "incomplete", its stop reason, a warning on the
// terminal; exit 0, the results are written) and a scene without dumps announces and leaves no
// dumps/ folder; the FEM names the direct solver instead of printing "CG 0 it".
TEST(Robustness, UnmetStopCriteriaEmptyDumpsAndTheDirectSolverAreReportedAsTheyAre) {
  const fs::path d = scratch("honest");
  std::string text = slurp(kSrc + "/cases/settling_pack.toml");
  const std::string dur = "duration = 0.3 ";
  ASSERT_NE(text.find(dur), std::string::npos);
  text.replace(text.find(dur), dur.size(), "duration = 2e-4 ");  // far too short to settle
  std::ofstream(d / "short.toml") << text;
  CliRun r = run(d, "run " + (d / "short.toml").string() + " --threads 1 --output " + (d / "out").string());
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("simulation.stop_at_equilibrium = 0.0001 was not met"), std::string::npos) << r.err;
  const std::string summary = slurp(d / "out" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"incomplete\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("duration reached before equilibrium"), std::string::npos) << summary;
  EXPECT_FALSE(fs::exists(d / "out" / "dumps")) << "no dumps were asked for";
  EXPECT_EQ(r.out.find("dumps/"), std::string::npos) << r.out;
  // the FEM of a small diametral case (direct solver below direct_max_dofs)
  std::ofstream(d / "fem.toml") << "[grain]\ndiameter = 3e-3\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n"
                                   "[mesh]\nfe_degree = 1\nglobal_refinements = 0\nlocal_refinements = 0\n"
                                   "[load]\ntype = \"diametral\"\nforce = 100\nprofile = \"uniform\"\ncontact_radius = 2.5e-4\n"
                                   "[output]\nvtu = false\n";
  r = run(d, "fem " + (d / "fem.toml").string() + " --output " + (d / "fem").string());
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("direct solver (MUMPS)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("CG 0 it"), std::string::npos) << r.out;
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

// A wall normal is a direction: [0, 0, 1e200] and [0, 0, 1e-200] are +z (their norm overflowed to
// inf / underflowed to 0: "zero normal"); [0, 0, 0] is refused naming the key. A ball 1 mm above
// the wall falls onto it and bounces in all three cases alike (energies and wall work identical).
TEST(Robustness, WallNormalsOfAnyScaleAreDirections) {
  const fs::path d = scratch("normals");
  auto scene = [&](const std::string& normal) {
    const fs::path f = d / "wall.toml";
    std::ofstream(f) << "[simulation]\nduration = 2e-2\ntime_step = \"auto\"\ngravity = [0, 0, -9.81]\n[[material]]\nname = \"q\"\n"
                        "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\nmaterial = \"q\"\n"
                        "position = [0, 0, 1.5e-3]\nradius = 5e-4\n[[wall]]\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = "
                     << normal << "\n";
    fs::remove_all(d / "out");
    return run(d, "run " + f.string() + " --output " + (d / "out").string());
  };
  std::vector<std::string> summaries;
  for (const char* n : {"[0, 0, 1]", "[0, 0, 1e200]", "[0, 0, 1e-200]"}) {
    const CliRun r = scene(n);
    EXPECT_EQ(r.rc, 0) << n << ": " << r.err;
    const std::string js = slurp(d / "out" / "summary.json");
    const auto from = js.find("\"energy_J\""), to = js.find("\"performance\"");  // energies, walls, equilibrium
    summaries.push_back(from < to && to != std::string::npos ? js.substr(from, to - from) : "(missing) " + js);
  }
  EXPECT_EQ(summaries[1], summaries[0]);
  EXPECT_EQ(summaries[2], summaries[0]);
  const CliRun z = scene("[0, 0, 0]");
  EXPECT_EQ(z.rc, 1);
  EXPECT_NE(z.err.find("normal"), std::string::npos) << z.err;
  // a finite wall's in-plane axis at any scale too ([1e200, 0, 0] overflowed its norm)
  std::vector<std::string> finite;
  for (const char* u : {"[1, 0, 0]", "[1e200, 0, 0]", "[1e-200, 0, 0]"}) {
    const CliRun r = scene(std::string("[0, 0, 1]\nsize = [0.01, 0.01]\naxis_u = ") + u);
    EXPECT_EQ(r.rc, 0) << u << ": " << r.err;
    const std::string js = slurp(d / "out" / "summary.json");
    const auto from = js.find("\"energy_J\""), to = js.find("\"performance\"");
    finite.push_back(from < to && to != std::string::npos ? js.substr(from, to - from) : "(missing) " + js);
  }
  EXPECT_EQ(finite[1], finite[0]);
  EXPECT_EQ(finite[2], finite[0]);
  for (const char* u : {"[0, 0, 0]", "[0, 0, 1e200]"}) {
    const CliRun r = scene(std::string("[0, 0, 1]\nsize = [0.01, 0.01]\naxis_u = ") + u);
    EXPECT_EQ(r.rc, 1) << u;
    EXPECT_NE(r.err.find("axis_u"), std::string::npos) << r.err;
  }
  fs::remove_all(d);
}

// A run whose energy ledger misses by more than 5 % of the input completes (its state is finite)
// but says so: a warning on stderr and energy_J.ledger_closes = false. A ball bouncing on a wall
// at a forced step of 2e-6 s (the Hertz impact lasts ~3.4e-6 s: one or two steps) gains energy;
// at the automatic step the ledger closes.
TEST(Robustness, AnEnergyLedgerThatDoesNotCloseIsReported) {
  const fs::path d = scratch("ledger");
  auto scene = [&](const std::string& step) {
    const fs::path f = d / "bounce.toml";
    std::ofstream(f) << "[simulation]\nduration = 2e-2\n" << step << "\n[[material]]\nname = \"q\"\nyoung_modulus = 90e9\n"
                        "poisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\nmaterial = \"q\"\nposition = [0, 0, 1.5e-3]\n"
                        "radius = 5e-4\n[[wall]]\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\n";
    fs::remove_all(d / "out");
    return run(d, "run " + f.string() + " --output " + (d / "out").string());
  };
  CliRun r = scene("time_step = 2e-6\nforce_time_step = true");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("energy ledger does not close"), std::string::npos) << r.err;
  EXPECT_NE(slurp(d / "out" / "summary.json").find("\"ledger_closes\": false"), std::string::npos);
  r = scene("time_step = \"auto\"");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err.find("energy ledger"), std::string::npos) << r.err;
  EXPECT_NE(slurp(d / "out" / "summary.json").find("\"ledger_closes\": true"), std::string::npos);
  fs::remove_all(d);
}

// A FEM cap that the boundary quadrature cannot see (contact radius 1e-9 m on a 4 mm ball: 0 N of
// 100 N measured; rescaling gave inf -> NaN stresses -> an internal error in the bridge's plots)
// is refused naming the load and the cure, with nothing written; the same coarse mesh with a
// 10 degree cap runs.
TEST(Robustness, FemCapsTheMeshCannotSeeAreRefused) {
  const fs::path d = scratch("fem_cap");
  const std::string base = "[grain]\ndimension = 3\ndiameter = 4e-3\nyoung_modulus = 90e9\npoisson_ratio = 0.08\n[mesh]\n"
                           "fe_degree = 1\nglobal_refinements = 0\nlocal_refinements = 0\n[load]\ntype = \"diametral\"\n"
                           "force = 100.0\naxis = [0, 0, 1]\nprofile = \"uniform\"\n";
  std::ofstream(d / "tiny.toml") << base << "contact_radius = 1e-9\n[output]\nvtu = false\n";
  std::ofstream(d / "cap.toml") << base << "cap_half_angle_deg = 10\n[output]\nvtu = false\n";
  CliRun r = run(d, "fem " + (d / "tiny.toml").string() + " --output " + (d / "tiny").string());
  EXPECT_EQ(r.rc, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("boundary quadrature sees 0 N of its 100 N"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mesh.local_refinements"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "tiny"));
  r = run(d, "fem " + (d / "cap.toml").string() + " --output " + (d / "cap").string());
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(d / "cap" / "summary.json"));
  fs::remove_all(d);
}
