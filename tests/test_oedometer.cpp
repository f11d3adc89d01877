// The oedometer protocol end to end on a tiny specimen (tests/cases_oedometer/tiny.toml: 12 grains
// of 2 mm, three load steps of 0.2 mm at the report's time step with inertia scaling):
//  - after sedimentation the base carries the specimen's weight within 1e-3 (frictionless side
//    walls: nothing else can) and the equilibrium ratio criterion of report §4.1 holds;
//  - over the load steps the void ratio falls (the platen only moves down) and the broken-bond
//    ratio never decreases; the platen loads the specimen (sigma_z > 0 at some record);
//  - a run killed with SIGKILL after a load step and resumed gives the records (records.csv, all
//    digits) of a run that never stopped; so does one killed during the sedimentation (a checkpoint
//    at every equilibrium check: output.checkpoint_minutes tiny) and resumed with changed limits
//    (checkpoint interval, sedimentation time limit), while a change of physics is refused;
//  - crushlab oedometer-report on the straight run: the files; K0 recomputed by least squares from
//    records.csv; at load step 0 (no bond broken) one cluster per grain and every contact without a
//    bond between clusters; bad inputs (a missing folder, a load step out of range, both point
//    options, a damaged records.h5, an existing report) exit non-zero naming what is wrong and
//    leave nothing half-written.
#include <gtest/gtest.h>

#include <cstdio>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_test_helpers.hpp"
#include "oedometer/oedometer_case.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kBin = CRUSHLAB_BINARY;
const std::string kCase = std::string(CRUSHLAB_SOURCE_DIR) + "/tests/cases_oedometer/tiny.toml";

// records.csv as columns by name
std::vector<double> column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  int idx = -1, k = 0;
  std::istringstream hs(header);
  for (std::string h; std::getline(hs, h, ','); ++k)
    if (h.rfind(name + " [", 0) == 0) idx = k;
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string v;
    for (int c = 0; std::getline(ls, v, ','); ++c)
      if (c == idx) out.push_back(std::stod(v));
  }
  return out;
}

using namespace crushlab_test;

// least-squares slope of y on x
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mx += x[k] / x.size(), my += y[k] / x.size();
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) sxy += (x[k] - mx) * (y[k] - my), sxx += (x[k] - mx) * (x[k] - mx);
  return sxy / sxx;
}

void check_report(const fs::path& d, const fs::path& results, const std::string& csv) {
  const fs::path rep = results / "report";
  ASSERT_EQ(run("oedometer-report " + results.string(), d / "rlog1"), 0) << slurp(d / "rlog1");
  for (const char* f : {"report.md", "summary.json", "report.h5", "compression_sigma_z.svg", "compression_3ps.svg",
                        "gsd_eq9.svg", "grading_entropy.svg", "displacement.pvd"})
    EXPECT_TRUE(fs::exists(rep / f)) << f;
  const std::string js = slurp(rep / "summary.json"), run_js = slurp(results / "summary.json");
  EXPECT_EQ(json_number(js, "load_steps"), 3.0);
  EXPECT_EQ(json_number(js, "records"), double(column(csv, "time").size()));
  // at load step 0 ("initial" is the first object holding these keys): every bond intact
  EXPECT_EQ(json_number(js, "clusters"), 12.0);
  EXPECT_EQ(json_number(js, "micrograins"), json_number(run_js, "micrograins"));
  EXPECT_EQ(json_number(js, "contacts_inside_clusters"), 0.0);
  EXPECT_EQ(json_number(js, "contacts_between_clusters"), json_number(js, "contacts_without_bond"));
  // K0: the slope of (sigma_x + sigma_y)/2 on sigma_z over the records with sigma_z > 0 from the
  // end of the dilatancy branch on
  const std::vector<double> sx = column(csv, "sigma_x"), sy = column(csv, "sigma_y"), sz = column(csv, "sigma_z");
  const std::size_t first = static_cast<std::size_t>(json_number(js, "end_record"));
  std::vector<double> z, m;
  for (std::size_t k = first; k < sz.size(); ++k)
    if (sz[k] > 0) z.push_back(sz[k]), m.push_back(0.5 * (sx[k] + sy[k]));
  ASSERT_GE(z.size(), 3u);
  const double k0 = slope(z, m);
  std::printf("  report K0 %.9g, recomputed %.9g over %zu records\n", json_number(js, "K0"), k0, z.size());
  EXPECT_NEAR(json_number(js, "K0"), k0, 1e-6 * std::abs(k0));

  // bad inputs
  const std::string md = slurp(rep / "report.md");
  EXPECT_NE(run("oedometer-report " + results.string(), d / "rlog2"), 0);
  EXPECT_NE(slurp(d / "rlog2").find("--overwrite"), std::string::npos) << slurp(d / "rlog2");
  EXPECT_EQ(slurp(rep / "report.md"), md) << "an existing report was touched";
  EXPECT_NE(run("oedometer-report " + (d / "nowhere").string(), d / "rlog3"), 0);
  EXPECT_NE(slurp(d / "rlog3").find((d / "nowhere").string() + ": no such folder"), std::string::npos) << slurp(d / "rlog3");
  EXPECT_NE(run("oedometer-report " + results.string() + " --points 2,9 --output " + (d / "r9").string(), d / "rlog4"), 0);
  EXPECT_NE(slurp(d / "rlog4").find("load step 9 outside 0..3"), std::string::npos) << slurp(d / "rlog4");
  EXPECT_FALSE(fs::exists(d / "r9"));
  EXPECT_NE(run("oedometer-report " + results.string() + " --points 2 --points-stress 1e5 --output " + (d / "r2").string(), d / "rlog5"), 0);
  EXPECT_NE(slurp(d / "rlog5").find("not both"), std::string::npos) << slurp(d / "rlog5");
  const fs::path damaged = d / "damaged";
  fs::copy(results, damaged, fs::copy_options::recursive);
  fs::remove_all(damaged / "report");
  fs::resize_file(damaged / "records.h5", 200);
  EXPECT_NE(run("oedometer-report " + damaged.string(), d / "rlog6"), 0);
  EXPECT_NE(slurp(d / "rlog6").find("records.h5"), std::string::npos) << slurp(d / "rlog6");
  EXPECT_FALSE(fs::exists(damaged / "report"));
  // chosen points by load step, into another folder, and --overwrite replaces
  ASSERT_EQ(run("oedometer-report " + results.string() + " --points 1,3 --output " + (d / "r13").string(), d / "rlog7"), 0)
      << slurp(d / "rlog7");
  EXPECT_NE(slurp(d / "r13" / "summary.json").find("\"load_step\": 3"), std::string::npos);
  // points are never merged or moved silently: a load step twice, the option twice, a stress
  // beyond the curve, two stresses on one load step
  const std::string j13 = slurp(d / "r13" / "summary.json");
  const double s3 = json_number(j13.substr(j13.find("\"load_step\": 3")), "sigma_z_Pa");
  ASSERT_GT(s3, 0);
  char two[100];
  std::snprintf(two, sizeof two, "%.9g,%.9g", s3, s3 * 1.0001);
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"--points 1,1", "given twice"}, {"--points 1 --points 3", "given twice"},
      {"--points-stress 1e15", "outside the load steps"}, {std::string("--points-stress ") + two, "the same load step 3"}};
  for (const auto& [args, expect] : refused) {
    EXPECT_EQ(run("oedometer-report " + results.string() + " " + args + " --output " + (d / "rbad").string(), d / "rlog9"), 1) << args;
    EXPECT_NE(slurp(d / "rlog9").find(expect), std::string::npos) << args << ": " << slurp(d / "rlog9");
    EXPECT_FALSE(fs::exists(d / "rbad")) << args;
  }
  EXPECT_EQ(run("oedometer-report " + results.string() + " --overwrite", d / "rlog8"), 0) << slurp(d / "rlog8");
  // issue 30: a disk that fills while the plots are converted to PNG (a converter leaving an empty
  // file and saying success, or a cut one and failing) is exit 1 with nothing written
  const fs::path fake = d / "fakebin";
  fs::create_directories(fake);
  for (const auto& [body, name] : std::vector<std::pair<std::string, std::string>>{
           {"while [ $# -gt 1 ]; do [ \"$1\" = -o ] && : > \"$2\"; shift; done; exit 0", "empty"},
           {"while [ $# -gt 1 ]; do [ \"$1\" = -o ] && printf '\\211PNG\\r\\n\\032\\nabc' > \"$2\"; shift; done; exit 1", "incomplete"}}) {
    std::ofstream(fake / "rsvg-convert") << "#!/bin/sh\n" << body << "\n";
    fs::permissions(fake / "rsvg-convert", fs::perms::owner_all);
    const fs::path out = d / ("rpng_" + name), log = d / ("rlog_png_" + name);
    const int st = std::system(("PATH=" + fake.string() + ":$PATH " + kBin + " oedometer-report " + results.string() + " --output " +
                                out.string() + " > " + log.string() + " 2>&1").c_str());
    EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 1) << name << ": " << slurp(log);
    EXPECT_NE(slurp(log).find(".png: rsvg-convert left it " + name), std::string::npos) << slurp(log);
    EXPECT_FALSE(fs::exists(out)) << name;
  }
}

}  // namespace

TEST(Oedometer, TinySpecimenSettlesCompressesAndResumesBitIdentically) {
  const fs::path d = scratch_dir("oedometer");
  ASSERT_EQ(run("oedometer " + kCase + " --output " + (d / "straight").string() + " --load-steps 3 --threads 1", d / "log1"), 0)
      << slurp(d / "log1");
  // issue 30: stdout (the header lines) is flushed before each progress line (stderr) — in one file
  // the headers come first
  const std::string log1 = slurp(d / "log1");
  ASSERT_NE(log1.find("cell grid:"), std::string::npos) << log1;
  for (const char* progress : {"  sedimentation: t =", "[load step"}) {
    if (log1.find(progress) != std::string::npos) {
      EXPECT_LT(log1.find("cell grid:"), log1.find(progress)) << log1;
    }
  }
  EXPECT_LT(log1.find("compression: "), log1.find("[load step")) << log1;
  const std::string summary = slurp(d / "straight" / "summary.json");
  const double weight = json_number(summary, "weight_N"), base = json_number(summary, "base_force_N");
  std::printf("  weight %.9g N, base force %.9g N\n", weight, base);
  EXPECT_LT(std::abs(base - weight) / weight, 1e-3);
  EXPECT_TRUE(json_number(summary, "equilibrium_max_ratio") < 1e-4 || json_number(summary, "equilibrium_mean_ratio") < 1e-4);
  const std::string csv = slurp(d / "straight" / "records.csv");
  const std::vector<double> e = column(csv, "void_ratio"), step = column(csv, "load_step"),
                            bt = column(csv, "broken_ratio_tension"), bs = column(csv, "broken_ratio_shear"),
                            sz = column(csv, "sigma_z");
  ASSERT_GT(e.size(), 10u);
  for (std::size_t k = 1; k < e.size(); ++k) {
    EXPECT_LE(e[k], e[k - 1] + 1e-15) << "void ratio rose at record " << k;
    EXPECT_GE(bt[k] + bs[k], bt[k - 1] + bs[k - 1]) << "broken-bond ratio fell at record " << k;
  }
  EXPECT_EQ(step.back(), 3.0);
  EXPECT_GT(*std::max_element(sz.begin(), sz.end()), 0.0);
  EXPECT_TRUE(fs::exists(d / "straight" / "snapshots" / "step_0003.h5"));
  check_report(d, d / "straight", csv);

  // killed after a load step, resumed
  const fs::path out = d / "killed";
  const pid_t pid = spawn_silently(kBin, {"oedometer", kCase, "--output", out.string(), "--load-steps", "3", "--threads", "1"});
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out.string() + ".checkpoint/step_0002.h5") && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_FALSE(fs::exists(out / "records.csv"));
  // issue 30: the same checkpoint without its first snapshot is refused on --resume (it wrote a
  // results folder the report then refused), naming the file; nothing written
  const fs::path cut = d / "cut";
  fs::copy(out.string() + ".checkpoint", cut.string() + ".checkpoint", fs::copy_options::recursive);
  fs::remove(cut.string() + ".checkpoint/step_0000.h5");
  EXPECT_EQ(run("oedometer " + kCase + " --output " + cut.string() + " --load-steps 3 --threads 1 --resume", d / "log2c"), 1)
      << slurp(d / "log2c");
  EXPECT_NE(slurp(d / "log2c").find("step_0000.h5: missing"), std::string::npos) << slurp(d / "log2c");
  EXPECT_FALSE(fs::exists(cut));
  fs::remove_all(cut.string() + ".checkpoint");
  ASSERT_EQ(run("oedometer " + kCase + " --output " + out.string() + " --load-steps 3 --threads 1 --resume", d / "log2"), 0)
      << slurp(d / "log2");
  EXPECT_NE(slurp(d / "log2").find("resuming"), std::string::npos);
  EXPECT_EQ(slurp(out / "records.csv"), csv) << "the resumed run differs from the straight run";

  // killed during the sedimentation, resumed: the same case with a checkpoint at every check
  std::string text = slurp(kCase);
  const std::string rel = "path = \"../../cases/grains/";
  ASSERT_NE(text.find(rel), std::string::npos);
  text.replace(text.find(rel), rel.size(), "path = \"" + std::string(CRUSHLAB_SOURCE_DIR) + "/cases/grains/");
  ASSERT_EQ(text.find("checkpoint_minutes"), std::string::npos);
  text += "checkpoint_minutes = 1e-9\n";  // [output] is the case's last table
  const std::string case2 = (d / "tiny_checkpoints.toml").string();
  std::ofstream(case2) << text;
  const fs::path out2 = d / "killed_sedimenting";
  std::fflush(stdout);
  const pid_t pid2 = fork();
  if (pid2 == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    const std::string o = out2.string();
    execl(kBin.c_str(), kBin.c_str(), "oedometer", case2.c_str(), "--output", o.c_str(), "--load-steps", "3", "--threads",
          "1", (char*)nullptr);
    _exit(127);
  }
  const auto t1 = std::chrono::steady_clock::now();
  const std::string state = out2.string() + ".checkpoint/state.bin";
  while (!fs::exists(state) && std::chrono::steady_clock::now() - t1 < std::chrono::minutes(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a few more checks
  ::kill(pid2, SIGKILL);
  ::waitpid(pid2, nullptr, 0);
  ASSERT_TRUE(fs::exists(state));
  ASSERT_FALSE(fs::exists(out2.string() + ".checkpoint/step_0000.h5")) << "killed after the sedimentation, not during it";
  // a change of physics is refused on --resume, naming what may change ...
  std::string physics = text;
  physics.replace(physics.find("friction = 0.55"), 15, "friction = 0.45");
  const std::string case_physics = (d / "tiny_physics.toml").string();
  std::ofstream(case_physics) << physics;
  EXPECT_EQ(run("oedometer " + case_physics + " --output " + out2.string() + " --load-steps 3 --threads 1 --resume", d / "log3p"), 1);
  EXPECT_NE(slurp(d / "log3p").find("sedimentation.max_time"), std::string::npos) << slurp(d / "log3p");
  // ... a change of limits is not (here the checkpoint interval and the sedimentation time limit)
  std::string limits = text;
  limits.replace(limits.find("checkpoint_minutes = 1e-9"), 25, "checkpoint_minutes = 10");
  limits.replace(limits.find("[compression]"), 13, "[sedimentation]\nmax_time = 5.0\n[compression]");
  ASSERT_EQ(limits.find("[sedimentation]", limits.find("[sedimentation]") + 1), std::string::npos) << "tiny.toml has its own [sedimentation]";
  std::ofstream(case2) << limits;
  ASSERT_EQ(run("oedometer " + case2 + " --output " + out2.string() + " --load-steps 3 --threads 1 --resume", d / "log3"), 0)
      << slurp(d / "log3");
  EXPECT_NE(slurp(d / "log3").find("resuming with sedimentation.max_time, output.checkpoint_minutes changed"), std::string::npos)
      << slurp(d / "log3");
  EXPECT_NE(slurp(d / "log3").find("resuming tiny in the sedimentation"), std::string::npos) << slurp(d / "log3");
  EXPECT_EQ(slurp(out2 / "records.csv"), csv) << "the run resumed in its sedimentation differs from the straight run";
  fs::remove_all(d);
}

// The automatic compression step `crushlab check` estimates for a case (estimated_automatic_step:
// one bonded grain at rest) against an independent bound: two balls on one normal spring of
// stiffness K = k_n pi (alpha R_min)^2 oscillate at omega^2 = K (1/m_i + 1/m_j), so no stable step
// exceeds 2 / omega for any bond of the grain, and the automatic step is 0.8 of the stability
// bound. From below: every ball has at most a few tens of springs, each no stiffer than the
// stiffest bond's normal and rotational springs, so the step cannot be 100x below that bound.
TEST(OedometerCase, EstimatedAutomaticStepIsBelowEveryBondsTwoBallBound) {
  using namespace crushlab;
  OedometerCase c = read_oedometer_case(kCase);
  c.time_step = 0;  // "auto": the case file fixes 1e-6 s
  const GrainGeometry& g = c.grains.at(0).grain;
  ASSERT_FALSE(g.bonds.empty());
  double bound = 1e300;
  for (const auto& [i, j] : g.bonds) {
    const double ri = g.radii[i], rj = g.radii[j], r = c.bond.radius_multiplier * std::min(ri, rj);
    const double K = c.bond.normal_stiffness * M_PI * r * r;
    const double mi = c.material.density * 4.0 / 3.0 * M_PI * ri * ri * ri, mj = c.material.density * 4.0 / 3.0 * M_PI * rj * rj * rj;
    bound = std::min(bound, 2.0 / std::sqrt(K * (1 / mi + 1 / mj)));
  }
  const double dt = estimated_automatic_step(c);
  EXPECT_LE(dt, 0.8 * bound * (1 + 1e-12));
  EXPECT_GT(dt, 0.01 * bound);
  EXPECT_LE(dt, plan_oedometer_steps(c).largest_compression_step * (1 + 1e-12));
}
