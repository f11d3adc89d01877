// The DEM <-> FEM bridge (issue 15 step 2):
//  - balance_forces: a random contact set is put in force and moment equilibrium (1e-12), a
//    balanced one is left as it is (1e-12);
//  - a synthetic, symmetric DEM record (two opposite single platen contacts of force F on
//    micrograins of radius r at the poles of a 3 mm grain) through `crushlab bridge` reproduces
//    the FEM diametral solution with uniform caps of radius r (the same mesh: centre stress to
//    1e-6) and, within the FEM's discretisation error (3 %; Q3 ball: 0.2 %), the sphere series value;
//  - a record with a tilted (frictional) pair of forces is balanced and solved; bad bridge cases
//    exit 1 naming the key, nothing written;
//  - crush's reader of results.h5 reads the numbers of a committed series written with string
//    attributes (6 decimals) within their rounding, and a new series' number attributes exactly;
//  - the FEM solves inside the bridge: no process is started (issue 31).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "cli_test_helpers.hpp"

#include "bridge_case.hpp"
#include "bridge_run.hpp"
#include "crush/crush_results.hpp"
#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_reader.hpp"

namespace fs = std::filesystem;

namespace crushlab {
namespace {

int run(const std::string& args, const fs::path& log) { return crushlab_test::run_crushlab(args, log); }
using crushlab_test::json_number;
using crushlab_test::slurp;

// A crushing-series results folder with one valid test and the given platen contacts.
void write_series(const fs::path& dir, double D, const std::vector<Vec3>& point, const std::vector<Vec3>& force, double r) {
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{\"name\": \"synthetic\", \"grain_diameter_m\": " << D << "}\n";
  Hdf5File h5((dir / "results.h5").string());
  h5.write("/table/valid", std::vector<double>{1.0});
  h5.write("/table/peak_force", std::vector<double>{-force[1].z});
  h5.write("/table/index", std::vector<std::int64_t>{0});
  const std::string q = "/tests/test_0000/platen_contacts/peak/";
  h5.write(q + "wall", std::vector<std::int64_t>{0, 1});
  h5.write(q + "centre", point, "m");
  h5.write(q + "point", point, "m");
  h5.write(q + "force", force, "N");
  h5.write(q + "radius", std::vector<double>{r, r}, 1, "m");
  h5.number_attribute(q, "force_top_N", -force[1].z);
  h5.number_attribute(q, "strain", 0.01);
  h5.close();
}

}  // namespace

TEST(Bridge, BalanceForcesNullsForceAndMomentAndKeepsABalancedSet) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> x, f;
  for (int i = 0; i < 7; ++i) x.push_back({u(rng), u(rng), u(rng)}), f.push_back({u(rng), u(rng), u(rng)});
  const std::vector<Vec3> g = balance_forces(x, f);
  Vec3 F, M;
  for (std::size_t i = 0; i < g.size(); ++i) F += g[i], M += cross(x[i], g[i]);
  EXPECT_LT(norm(F), 1e-12);
  EXPECT_LT(norm(M), 1e-12);
  const std::vector<Vec3> h = balance_forces(x, g);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_LT(norm(h[i] - g[i]), 1e-12);
}

TEST(Bridge, SymmetricRecordReproducesTheDiametralFemSolution) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const double D = 3e-3, R = 0.5 * D, r = 0.25e-3, F = 100.0, E = 30e9, nu = 0.2;
  write_series(d / "series", D, {{0, 0, -R + r}, {0, 0, R - r}}, {{0, 0, F}, {0, 0, -F}}, r);
  const std::string mesh = "[fem]\nfe_degree = 3\nglobal_refinements = 1\nlocal_refinements = 0\n";
  std::ofstream(d / "bridge.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = " << E << "\npoisson_ratio = " << nu
                                   << "\n[load]\nprofile = \"uniform\"\nradius_factor = 1.0\n" << mesh;
  ASSERT_EQ(run("bridge " + (d / "bridge.toml").string() + " --output " + (d / "out").string() + " --quiet", d / "log"), 0) << slurp(d / "log");
  const JsonValue b = read_json_file((d / "out" / "summary.json").string());
  const double c_bridge = b["tests"].at(0)["c_centre"].num();
  // the same problem as a diametral FEM case
  std::ofstream(d / "fem.toml") << "[grain]\ndiameter = " << D << "\nyoung_modulus = " << E << "\npoisson_ratio = " << nu
                                << "\n[mesh]\nfe_degree = 3\nglobal_refinements = 1\nlocal_refinements = 0\n"
                                << "[load]\ntype = \"diametral\"\nforce = " << F << "\nprofile = \"uniform\"\ncontact_radius = " << r
                                << "\n[output]\nvtu = false\n";
  ASSERT_EQ(run("fem " + (d / "fem.toml").string() + " --output " + (d / "fem").string(), d / "log2"), 0) << slurp(d / "log2");
  const JsonValue f = read_json_file((d / "fem" / "summary.json").string());
  const JsonValue& centre = f["runs"].at(0)["centre"];
  const double J = F / (D * D), sigma = centre["sigma_transverse"].num(), series = centre["analytic_sigma_transverse"].num();
  std::printf("  c_centre: bridge %.9g, diametral FEM %.9g, sphere series %.9g\n", c_bridge, sigma / J, series / J);
  EXPECT_NEAR(c_bridge, sigma / J, 1e-6 * std::abs(sigma / J));
  EXPECT_NEAR(c_bridge, series / J, 0.03 * std::abs(series / J));
  EXPECT_EQ(b["tests"].at(0)["contacts"].num(), 2.0);

  // a tilted pair (friction at both platens, opposite and collinear through the centre is not
  // required: the bridge balances the moment) is solved too
  write_series(d / "tilted", D, {{0.1 * R, 0, -R}, {-0.1 * R, 0, R}}, {{0.05 * F, 0, F}, {-0.05 * F, 0, -F}}, r);
  std::ofstream(d / "tilted.toml") << "[dem]\nresults = \"tilted\"\n[material]\nyoung_modulus = " << E << "\npoisson_ratio = " << nu
                                   << "\n" << mesh;
  ASSERT_EQ(run("bridge " + (d / "tilted.toml").string() + " --output " + (d / "out2").string() + " --quiet", d / "log3"), 0) << slurp(d / "log3");
  const JsonValue t = read_json_file((d / "out2" / "summary.json").string());
  const double ct = t["tests"].at(0)["c_centre"].num();
  std::printf("  tilted pair: c_centre %.6g\n", ct);
  EXPECT_GT(ct, 0.5 * c_bridge);
  EXPECT_LT(ct, 1.5 * c_bridge);

  // bad cases: nothing written
  std::ofstream(d / "bad1.toml") << "[dem]\nresults = \"nowhere\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.2\n";
  EXPECT_EQ(run("bridge " + (d / "bad1.toml").string() + " --output " + (d / "o1").string(), d / "log4"), 1);
  EXPECT_NE(slurp(d / "log4").find("dem.results"), std::string::npos) << slurp(d / "log4");
  std::ofstream(d / "bad2.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.7\n";
  EXPECT_EQ(run("bridge " + (d / "bad2.toml").string() + " --output " + (d / "o2").string(), d / "log5"), 1);
  EXPECT_NE(slurp(d / "log5").find("material.poisson_ratio"), std::string::npos) << slurp(d / "log5");
  EXPECT_FALSE(fs::exists(d / "o1"));
  EXPECT_FALSE(fs::exists(d / "o2"));
  // the full case reads every documented key
  std::ofstream(d / "full.toml") << "name = \"full\"\n[dem]\nresults = \"series\"\n[material]\ncalibration = \"cal\"\nbrazilian = \"braz\"\n"
                                    "[load]\nat = \"peak\"\nprofile = \"hertz\"\nradius_factor = 1.5\n"
                                    "[fem]\nfe_degree = 2\nglobal_refinements = 1\nlocal_refinements = 1\nexclusion_distance = 0.2\n"
                                    "[series]\ntests = 1\nworkers = 2\n[output]\ndirectory = \"x\"\n"
                                    "[profile]\ncrush_case = \"crush.toml\"\ntest = 0\npoints = 7\nsphere_radius = 0.2\n";
  std::ofstream(d / "crush.toml") << "# exists\n";
  fs::create_directories(d / "cal");
  fs::create_directories(d / "braz");
  std::ofstream(d / "cal" / "summary.json") << "{\"test\": \"uniaxial\", \"young_modulus_Pa\": 3e10, \"poisson_ratio\": 0.2}";
  std::ofstream(d / "braz" / "summary.json") << "{\"test\": \"brazilian\", \"tensile_strength_Pa\": 5e6}";
  const BridgeCase full = read_bridge_case((d / "full.toml").string());
  EXPECT_EQ(full.workers, 2);
  std::ofstream(d / "full2.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.2\n";
  read_bridge_case((d / "full2.toml").string());
  fs::create_directories(d / "tens");
  std::ofstream(d / "tens" / "summary.json") << "{\"test\": \"tension\", \"tensile_strength_Pa\": 4e7}";
  std::ofstream(d / "full3.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.2\ntension = \"tens\"\n";
  EXPECT_FALSE(read_bridge_case((d / "full3.toml").string()).tension.empty());
  std::ofstream(d / "bad3.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 1e9\npoisson_ratio = 0.2\ntension = \"tens\"\nbrazilian = \"braz\"\n";
  EXPECT_THROW(read_bridge_case((d / "bad3.toml").string()), CaseError);
  const std::set<std::string> read = bridge_case_keys().read_keys();
  for (const KeyDoc& k : bridge_case_keys().keys()) EXPECT_TRUE(read.count(k.key)) << k.key << " is documented but never read";
  fs::remove_all(d);
}

// Issue 30: the bridge refuses what it can refuse before any FEM solve, leaving nothing behind —
// an --output (a crushlab results folder, --overwrite) that holds its DEM series (was refused
// only after every solve, leaving <output>.checkpoint/), and errors of its [profile] table (a test
// the series does not hold as valid, a series without the half-peak record the profile replays:
// they left a checkpoint folder holding only the case).
TEST(Bridge, OutputHoldingAnInputAndProfileErrorsAreRefusedBeforeAnySolve) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_early_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "res");
  std::ofstream(d / "res" / ".crushlab-results") << "";  // a results folder crushlab wrote
  const double D = 3e-3, R = 0.5 * D, r = 0.25e-3, F = 100.0;
  write_series(d / "res" / "series", D, {{0, 0, -R + r}, {0, 0, R - r}}, {{0, 0, F}, {0, 0, -F}}, r);
  const std::string head = "[dem]\nresults = \"res/series\"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n"
                           "[fem]\nfe_degree = 1\nglobal_refinements = 0\nlocal_refinements = 0\n";
  std::ofstream(d / "bridge.toml") << head;
  EXPECT_EQ(run("bridge " + (d / "bridge.toml").string() + " --output " + (d / "res").string() + " --overwrite --quiet", d / "log1"), 1);
  EXPECT_NE(slurp(d / "log1").find("series"), std::string::npos) << slurp(d / "log1");
  EXPECT_FALSE(fs::exists(d / "res.checkpoint")) << "nothing left behind";
  EXPECT_TRUE(fs::exists(d / "res" / "series" / "results.h5")) << "the input is untouched";
  std::ofstream(d / "crush_3mm.toml") << slurp(std::string(CRUSHLAB_SOURCE_DIR) + "/tests/cases_crush/short_2mm.toml");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"[profile]\ncrush_case = \"crush_3mm.toml\"\ntest = 5\n", "profile.test = 5 is not a valid test"},
      {"[profile]\ncrush_case = \"crush_3mm.toml\"\n", "half_peak/wall missing"}};  // the synthetic series has no half-peak record
  for (const auto& [profile, expect] : bad) {
    std::ofstream(d / "bad.toml") << head << profile;
    EXPECT_EQ(run("bridge " + (d / "bad.toml").string() + " --output " + (d / "o").string() + " --quiet", d / "log2"), 1) << profile;
    EXPECT_NE(slurp(d / "log2").find(expect), std::string::npos) << slurp(d / "log2");
    EXPECT_FALSE(fs::exists(d / "o.checkpoint")) << profile << ": no checkpoint folder left";
    EXPECT_FALSE(fs::exists(d / "o")) << profile;
  }
  fs::remove_all(d);
}

// dem.results whose results.h5 or summary.json is a FIFO (a pipe: opening it waited forever for a
// writer) or a folder is refused naming the file; a dem.results that is a file says so (it read
// "no such folder"). Exit 1, nothing written; the timeout only bounds a regression.
TEST(Bridge, ResultsThatAreNotRegularFilesAreRefused) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_fifo_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write_series(d / "good", 3e-3, {{0, 0, -1.25e-3}, {0, 0, 1.25e-3}}, {{0, 0, 100}, {0, 0, -100}}, 0.25e-3);
  fs::create_directories(d / "fifo_json");
  fs::copy_file(d / "good" / "results.h5", d / "fifo_json" / "results.h5");
  ASSERT_EQ(::mkfifo((d / "fifo_json" / "summary.json").c_str(), 0600), 0);
  fs::create_directories(d / "fifo_h5");
  fs::copy_file(d / "good" / "summary.json", d / "fifo_h5" / "summary.json");
  ASSERT_EQ(::mkfifo((d / "fifo_h5" / "results.h5").c_str(), 0600), 0);
  fs::create_directories(d / "dir_h5" / "results.h5");
  fs::copy_file(d / "good" / "summary.json", d / "dir_h5" / "summary.json");
  std::ofstream(d / "a_file") << "x\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"fifo_json", "fifo_json/summary.json: is not a regular file (a device or a pipe?), not a JSON file"},
      {"fifo_h5", "fifo_h5/results.h5: is not a regular file (a device or a pipe?), not an HDF5 file"},
      {"dir_h5", "dir_h5/results.h5: is a folder, not an HDF5 file"},
      {"a_file", "a_file: is a file, not a folder (allowed: a crushlab crush results folder)"}};
  for (const auto& [series, expect] : cases) {
    std::ofstream(d / "bridge.toml") << "[dem]\nresults = \"" << series << "\"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n";
    const int st = std::system(("timeout 60 " + std::string(CRUSHLAB_BINARY) + " bridge " + (d / "bridge.toml").string() + " --output " +
                                (d / "out").string() + " --quiet > " + (d / "log").string() + " 2>&1").c_str());
    EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 1) << series << ": " << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find(expect), std::string::npos) << series << ": " << slurp(d / "log");
    EXPECT_FALSE(fs::exists(d / "out")) << series;
    EXPECT_FALSE(fs::exists(d / "out.checkpoint")) << series;
  }
  fs::remove_all(d);
}

namespace {

// The processes below `root` (children, grandchildren, ...), from /proc.
std::vector<pid_t> descendants(pid_t root) {
  std::vector<std::pair<pid_t, pid_t>> parent_of;  // (pid, ppid)
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream st(e.path() / "stat");
    std::string line;
    if (!std::getline(st, line) || line.rfind(')') == std::string::npos) continue;
    std::istringstream rest(line.substr(line.rfind(')') + 2));
    char state;
    pid_t ppid;
    if (rest >> state >> ppid) parent_of.push_back({std::stoi(name), ppid});
  }
  std::vector<pid_t> out{root};
  for (std::size_t k = 0; k < out.size(); ++k)
    for (const auto& [pid, ppid] : parent_of)
      if (ppid == out[k]) out.push_back(pid);
  out.erase(out.begin());
  return out;
}

bool alive(pid_t pid) {
  std::ifstream st("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(st, line) || line.rfind(')') == std::string::npos) return false;
  return line[line.rfind(')') + 2] != 'Z';  // a zombie has ended
}

}  // namespace

// Issue 31: the FEM solves inside the bridge (it used to run crushlab-fem, and Open MPI's
// singleton start adds an orted daemon): while a solve runs, the bridge has no child process. The
// solve is running once the checkpoint holds the test's case file and the bridge has not ended;
// the waits are bounds on reaching that point and on the kill, not timings of the code.
TEST(Bridge, TheFemSolvesInTheBridgeWithNoChildProcess) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_kill_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const double D = 3e-3, R = 0.5 * D, r = 0.25e-3, F = 100.0;
  write_series(d / "series", D, {{0, 0, -R + r}, {0, 0, R - r}}, {{0, 0, F}, {0, 0, -F}}, r);
  std::ofstream(d / "bridge.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n"
                                      "[fem]\nfe_degree = 3\nglobal_refinements = 3\nlocal_refinements = 0\n";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string c = (d / "bridge.toml").string(), o = (d / "out").string(), log = (d / "log").string();
    if (!std::freopen(log.c_str(), "w", stdout) || !std::freopen(log.c_str(), "a", stderr)) ::_exit(127);
    ::execl(CRUSHLAB_BINARY, CRUSHLAB_BINARY, "bridge", c.c_str(), "--output", o.c_str(), "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const fs::path case_file = d / "out.checkpoint" / "fem" / "test_0000" / "case.toml";
  bool solving = false;
  for (int k = 0; k < 6000 && !solving; ++k) {  // until the solve runs (at most 10 min)
    solving = fs::exists(case_file) && alive(pid);
    if (!solving) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(solving) << "the FEM never started: " << slurp(d / "log");
  std::vector<pid_t> children;
  for (int k = 0; k < 20 && alive(pid); ++k) {  // two seconds of the solve (MPI and PETSc start, the mesh, ...)
    for (pid_t c : descendants(pid)) children.push_back(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(children.empty()) << children.size() << " child process(es) of the bridge, the first " << children[0];
  for (pid_t c : children)
    if (alive(c)) ::kill(c, SIGKILL);  // do not leave one behind
  fs::remove_all(d);
}

// Issue 30: with no space at all, neither `run` nor `bridge` leaves an empty case.toml checkpoint
// behind (exit 1, nothing at the output); when the FEM's results cannot be written (a file-size
// limit), the bridge exits 1 like every command on a full disk (it was 4, "the run failed").
TEST(Bridge, FullDiskIsExitOneAndLeavesNoEmptyCheckpoint) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_disk_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "disk");
  const double D = 3e-3, R = 0.5 * D, r = 0.25e-3, F = 100.0;
  write_series(d / "series", D, {{0, 0, -R + r}, {0, 0, R - r}}, {{0, 0, F}, {0, 0, -F}}, r);
  std::ofstream(d / "bridge.toml") << "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n"
                                      "[fem]\nfe_degree = 1\nglobal_refinements = 0\nlocal_refinements = 0\n";
  std::ofstream(d / "scene.toml") << "[simulation]\nduration = 1e-8\ntime_step = 1e-8\n[[material]]\nname = \"q\"\n"
                                     "young_modulus = 90e9\npoisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\nmaterial = \"q\"\n"
                                     "position = [0, 0, 0]\nradius = 1e-4\n";
  // the FEM's results beyond a 4 kB file-size limit (its VTU and summary): exit 1, one message
  EXPECT_EQ(std::system(("bash -c 'ulimit -f 4; " + std::string(CRUSHLAB_BINARY) + " bridge " + (d / "bridge.toml").string() +
                         " --output " + (d / "lim").string() + " --quiet > " + (d / "log0").string() + " 2>&1'").c_str()) >> 8, 1)
      << slurp(d / "log0");
  EXPECT_NE(slurp(d / "log0").find("continue with --resume"), std::string::npos) << slurp(d / "log0");
  EXPECT_FALSE(fs::exists(d / "lim"));
  if (::geteuid() != 0 || ::mount("tmpfs", (d / "disk").c_str(), "tmpfs", 0, "size=256k") != 0) {
    fs::remove_all(d);
    GTEST_SKIP() << "the no-space part needs root and tmpfs";
  }
  {  // fill it to the last byte
    std::ofstream ballast(d / "disk" / "ballast", std::ios::binary);
    const std::string block(4096, 'x');
    while (ballast.write(block.data(), block.size())) {}
  }
  for (const std::string& cmd : {"run " + (d / "scene.toml").string(), "bridge " + (d / "bridge.toml").string()}) {
    const int rc = run(cmd + " --output " + (d / "disk" / "out").string() + " --quiet", d / "log1");
    EXPECT_EQ(rc, 1) << cmd << ": " << slurp(d / "log1");
    EXPECT_FALSE(fs::exists(d / "disk" / "out.checkpoint")) << cmd << ": a checkpoint without its case is left";
    EXPECT_FALSE(fs::exists(d / "disk" / "out")) << cmd;
  }
  ::umount((d / "disk").c_str());
  fs::remove_all(d);
}

// The DEM stress profile: a real 2 mm crushing test (tests/cases_crush/short_2mm.toml, test 0) is
// replayed to its half-peak record; the replay must give the recorded platen force (1e-6 N: the
// record has 6 decimals), and along the loading axis both the DEM (measurement spheres) and the FEM
// of the same loads must show compression along the axis (negative on average) and the FEM tension
// across it at the centre. A case with another seed is a different test: the replay refuses it
// (exit 1, naming the mismatch), nothing written.
TEST(Bridge, ReplayedTestGivesTheStressProfileAndRefusesAnotherCase) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_profile_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string src = CRUSHLAB_SOURCE_DIR, crush_case = src + "/tests/cases_crush/short_2mm.toml";
  ASSERT_EQ(run("crush " + crush_case + " --tests 1 --workers 1 --quiet --output " + (d / "series").string(), d / "log0"), 0) << slurp(d / "log0");
  const std::string common = "[dem]\nresults = \"series\"\n[material]\nyoung_modulus = 37.5e9\npoisson_ratio = 0.12\n"
                             "[fem]\nfe_degree = 2\nglobal_refinements = 1\n[profile]\npoints = 7\n";
  std::ofstream(d / "bridge.toml") << common << "crush_case = \"" << crush_case << "\"\n";
  ASSERT_EQ(run("bridge " + (d / "bridge.toml").string() + " --output " + (d / "out").string() + " --quiet", d / "log1"), 0) << slurp(d / "log1");
  const JsonValue p = read_json_file((d / "out" / "summary.json").string())["stress_profile"];
  ASSERT_TRUE(p["available"].boolean) << p["note"].str();
  EXPECT_NEAR(p["replay_force_top_N"].num(), p["force_top_N"].num(), 1e-6 + 1e-9 * p["force_top_N"].num());
  const std::vector<double> s = p["s_m"].numbers(), da = p["dem_sigma_axial_Pa"].numbers(), fa = p["fem_sigma_axial_Pa"].numbers(),
                            ft = p["fem_sigma_transverse_Pa"].numbers();
  ASSERT_EQ(s.size(), 7u);
  double mean_dem = 0, mean_fem = 0;
  for (std::size_t k = 0; k < s.size(); ++k) mean_dem += da[k] / s.size(), mean_fem += fa[k] / s.size();
  EXPECT_LT(mean_dem, 0.0);
  EXPECT_LT(mean_fem, 0.0);
  EXPECT_GT(ft[3], 0.0);
  EXPECT_TRUE(fs::exists(d / "out" / "stress_profile.svg"));
  // another seed: another test
  std::ifstream in(crush_case);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("seed = 7"), 8, "seed = 8");
  text.replace(text.find("\"../../cases/"), 13, "\"" + src + "/cases/");
  std::ofstream(d / "other_seed.toml") << text;
  std::ofstream(d / "bad.toml") << common << "crush_case = \"other_seed.toml\"\n";
  EXPECT_EQ(run("bridge " + (d / "bad.toml").string() + " --output " + (d / "o3").string() + " --quiet", d / "log2"), 1);
  EXPECT_NE(slurp(d / "log2").find("is not the case of"), std::string::npos) << slurp(d / "log2");
  EXPECT_FALSE(fs::exists(d / "o3"));
  // the series' platen contacts at the peak hold F_top and the strain as numbers: those of the
  // table's peak, exactly (the same doubles of the run)
  const CrushResultsReader crush((d / "series").string());
  const std::vector<CrushTableRow> rows = crush.table();
  ASSERT_EQ(rows.size(), 1u);
  const PlatenContacts pc = crush.platen_contacts(rows[0].index, "peak");
  EXPECT_EQ(pc.force_top, rows[0].peak_force);
  EXPECT_EQ(pc.strain, Hdf5Reader((d / "series" / "results.h5").string()).doubles("/table/strain_at_peak")[0]);
  fs::remove_all(d);
}

// A committed series written before the attributes were numbers (runs/, read only): F_top and the
// strain of every test's peak contacts were strings with 6 decimals; read as numbers, they are the
// table's peak force and strain (doubles) within that rounding (5e-7), and the contact sets are whole.
TEST(Bridge, CrushReaderReadsACommittedSeriesWithStringAttributes) {
  const std::string dir = std::string(CRUSHLAB_SOURCE_DIR) + "/docs/study_runs/bond_strength_2mm/variants/reference";
  const CrushResultsReader crush(dir);
  EXPECT_EQ(crush.grain_diameter(), 2e-3);
  const std::vector<CrushTableRow> rows = crush.table();
  ASSERT_EQ(rows.size(), 96u);
  const std::vector<double> strain = Hdf5Reader(dir + "/results.h5").doubles("/table/strain_at_peak");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const PlatenContacts pc = crush.platen_contacts(rows[k].index, "peak");
    EXPECT_NEAR(pc.force_top, rows[k].peak_force, 5e-7 * (1 + 1e-9)) << rows[k].index;
    EXPECT_NEAR(pc.strain, strain[k], 5e-7 * (1 + 1e-9)) << rows[k].index;
    EXPECT_GE(pc.wall.size(), 2u);
    EXPECT_EQ(pc.point.size(), pc.wall.size());
  }
  // a string attribute that is not a number is an error naming the file and the attribute
  const fs::path d = fs::temp_directory_path() / ("crushlab_bridge_attr_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  {
    Hdf5File h5((d / "a.h5").string());
    h5.write("/g/x", std::vector<double>{1.0});
    h5.attribute("/g", "text", "12.5 N");
    h5.number_attribute("/g", "number", 0.1);
    h5.close();
  }
  const Hdf5Reader in((d / "a.h5").string());
  EXPECT_EQ(in.number_attribute("/g", "number"), 0.1);
  try {
    in.number_attribute("/g", "text");
    ADD_FAILURE() << "\"12.5 N\" read as a number";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("/g@text"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace crushlab
