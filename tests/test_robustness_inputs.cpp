// The inputs that are refused, through the command line as a user meets them (what happens around
// the computation: test_robustness.cpp): `crushlab check` validates every kind of case like its
// command; hostile inputs behind case files, scene inputs that no time step resolves and crush,
// oedometer and calibration runs that cannot end are refused naming the file and the key; unmet
// stop criteria, empty dumps and the direct solver are reported as they are; wall normals of any
// scale are directions; an energy ledger that does not close is reported; FEM caps the mesh cannot
// see are refused.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <algorithm>
#include <vector>

#include "cli_test_helpers.hpp"
#include "robustness_helpers.hpp"

namespace fs = std::filesystem;
using namespace robustness;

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
// billions of cells per row, a case or study file over 1 MiB, a tension lattice whose grips hold
// every layer, FEM meshes no machine holds.
TEST(Robustness, HostileInputsBehindCaseFilesAreRefusedByCheck) {
  const fs::path d = scratch("hostile");
  auto with = [&](const std::string& file, const std::string& from, const std::string& to) {
    return replaced(slurp(kSrc + "/" + file), from, to, file + ": ");
  };
  const std::string grain2 = kSrc + "/cases/grains/grain_2mm_normal.txt";
  struct Bad { const char* name; std::string dir, text, expect; };
  const std::vector<Bad> bad = {
      {"device", "cases/crush", with("cases/crush/crush_2mm_reference.toml", "../grains/grain_2mm_normal.txt", "/dev/zero"),
       "is not a regular file"},
      {"newline", "cases/grains", with("cases/grains/grain_2mm_normal.toml", "name = \"grain_2mm_normal\"", "name = \"x\\nbond 0 0\""),
       "control character"},
      // C1 control characters (U+0085 NEL, U+009B CSI: a terminal escape) and bytes that are not UTF-8
      {"c1_nel", "cases/grains", with("cases/grains/grain_2mm_normal.toml", "name = \"grain_2mm_normal\"", "name = \"x\\u0085y\""),
       "control characters or invalid UTF-8"},
      {"c1_csi", "cases/crush", with("cases/crush/crush_2mm_reference.toml", "name = \"crush_2mm_reference\"", "name = \"x\\u009b2Jy\""),
       "control characters or invalid UTF-8"},
      {"label_c1", "cases/studies", with("cases/studies/bond_strength_2mm.toml", "label = \"strength2x\"", "label = \"x\\u009by\""),
       "variant label with control characters or invalid UTF-8"},
      {"not_utf8", "cases/crush", with("cases/crush/crush_2mm_reference.toml", "name = \"crush_2mm_reference\"", "name = 'x\xff\xfey'"),
       "invalid utf-8"},  // toml++ refuses the file
      {"overflow", "cases/grains", with("cases/grains/grain_2mm_normal.toml", "diameter = 2.0e-3", "diameter = 1e300"), "overflow"},
      {"narrow_box", "cases/oedometer", with("cases/oedometer/oedometer_loose_reference.toml", "side = 16e-3", "side = 4.05e-3"),
       "its balls' reach"},
      {"wide_box", "cases/oedometer", with("cases/oedometer/oedometer_loose_reference.toml", "side = 16e-3", "side = 1e3"),
       "per row (allowed: at most 10,000)"},
      {"fem_refine", "cases", with("cases/fem_sphere_diametral.toml", "global_refinements = 1", "global_refinements = 6"),
       "unknowns (estimated) need about"},
      {"fem_thick", "cases", with("cases/fem_sphere_diametral.toml", "[grain]", "[grain]\nthickness = 1e-3"), "only for grain.dimension = 2"},
      // a name is the default results folder: one path component (it was results/../escape, results/studies/)
      {"dotdot_name", "cases/crush", with("cases/crush/crush_2mm_reference.toml", "name = \"crush_2mm_reference\"", "name = \"../escape\""),
       "name: '../escape' is not a folder name"},
      {"empty_study_name", "cases/studies", with("cases/studies/bond_strength_2mm.toml", "name = \"bond_strength_2mm\"", "name = \"\""),
       "name: '' is not a folder name"},
      // a case or study file over 1 MiB (a wrong file passed as the case, or a runaway generated one)
      {"huge_case", "cases/crush", slurp(kSrc + "/cases/crush/crush_2mm_reference.toml") + "# " + std::string(1u << 20, 'x') + "\n",
       "bytes; a case or study file holds at most 1048576 bytes"},
      {"huge_study", "cases/studies", slurp(kSrc + "/cases/studies/bond_strength_2mm.toml") + "# " + std::string(1u << 20, 'x') + "\n",
       "bytes; a case or study file holds at most 1048576 bytes"},
  };
  fs::copy(kSrc + "/cases", d / "cases", fs::copy_options::recursive);  // the probes beside copies: relative paths resolve
  for (const Bad& b : bad) {
    const fs::path f = d / b.dir / ("hostile_probe_" + std::string(b.name) + ".toml");
    std::ofstream(f) << b.text;
    const CliRun r = run(d, "check " + f.string());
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
  const std::string base = replaced(slurp(kSrc + "/cases/crush/crush_2mm_reference.toml"), "\"../grains/grain_2mm_normal.txt\"",
                                     "\"" + kSrc + "/cases/grains/grain_2mm_normal.txt\"");
  ASSERT_FALSE(::testing::Test::HasFailure());
  auto with = [&](const std::string& from, const std::string& to) { return replaced(base, from, to); };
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
  // the probes live in the scratch folder: their grains and specimens by full path
  const std::string oed = replaced(slurp(kSrc + "/tests/cases_oedometer/tiny.toml"), "../../cases/grains", kSrc + "/cases/grains");
  const std::string cal =
      replaced(slurp(kSrc + "/cases/calibration/uniaxial_reference.toml"), "../specimens", kSrc + "/cases/specimens");
  struct Bad { const char* name; const char* command; std::string text, expect; };
  const std::vector<Bad> bad = {
      {"creep", "oedometer", replaced(oed, "platen_velocity = 0.01", "platen_velocity = 1e-300"), "compression.platen_velocity = 1e-300"},
      {"long_load", "oedometer", replaced(oed, "loading_time = 0.02", "loading_time = 1e300"), "compression.loading_time = 1e+300"},
      {"short_load", "oedometer", replaced(oed, "loading_time = 0.02", "loading_time = 1e-9"), "compression.loading_time = 1e-09 s is shorter than half a time step"},
      {"short_rest", "oedometer", replaced(oed, "rest_time = 0.002", "rest_time = 1e-8"), "compression.rest_time = 1e-08 s is shorter"},
      {"load_steps", "oedometer", replaced(oed, "platen_velocity = 0.01", "platen_velocity = 1e-5"), "compression.max_load_steps = 1000"},
      {"column", "oedometer", replaced(replaced(oed, "side = 4.1e-3", "side = 2.6e-3"), "count = 12", "count = 100000"), "24.2 m"},
      {"sed_time", "oedometer", replaced(oed, "[series]", "[sedimentation]\nmax_time = 1e300\n[series]"), "sedimentation.max_time = 1e+300"},
      {"sed_step", "oedometer", replaced(oed, "[series]", "[sedimentation]\ntime_step = 1e-3\n[series]"), "sedimentation.time_step = 0.001 s exceeds the stable step"},
      {"cal_creep", "calibrate", replaced(cal, "platen_velocity = 0.02 ", "platen_velocity = 1e-300 "), "test.platen_velocity = 1e-300"},
      {"cal_settle", "calibrate", replaced(cal, "max_strain = 0.03", "max_strain = 0.03\nsettle_max_time = 1e300"), "test.settle_max_time = 1e+300"},
      {"cal_step", "calibrate", replaced(cal, "max_strain = 0.03", "max_strain = 0.03\ntime_step = 1e-3"), "test.time_step = 0.001 s exceeds the critical time step"},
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
  // far too short to settle
  std::ofstream(d / "short.toml") << replaced(slurp(kSrc + "/cases/settling_pack.toml"), "duration = 0.3 ", "duration = 2e-4 ");
  ASSERT_FALSE(::testing::Test::HasFailure());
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

namespace {

// A ball (R 0.5 mm, its centre 1.5 mm above the floor) run for 2e-2 s with the further [simulation]
// lines `simulation` over the floor (point 0) with the normal line `normal`, into d/out.
CliRun run_ball_over_floor(const fs::path& d, const std::string& simulation, const std::string& normal) {
  const fs::path f = d / "ball.toml";
  std::ofstream(f) << "[simulation]\nduration = 2e-2\n" << simulation << "\n[[material]]\nname = \"q\"\nyoung_modulus = 90e9\n"
                      "poisson_ratio = 0.08\ndensity = 2650.0\n[[particle]]\nmaterial = \"q\"\nposition = [0, 0, 1.5e-3]\n"
                      "radius = 5e-4\n[[wall]]\nname = \"floor\"\npoint = [0, 0, 0]\nnormal = "
                   << normal << "\n";
  fs::remove_all(d / "out");
  return run(d, "run " + f.string() + " --output " + (d / "out").string());
}

}  // namespace

// A wall normal is a direction: [0, 0, 1e200] and [0, 0, 1e-200] are +z (their norm overflowed to
// inf / underflowed to 0: "zero normal"); [0, 0, 0] is refused naming the key. A ball 1 mm above
// the wall falls onto it and bounces in all three cases alike (energies and wall work identical).
TEST(Robustness, WallNormalsOfAnyScaleAreDirections) {
  const fs::path d = scratch("normals");
  auto scene = [&](const std::string& normal) { return run_ball_over_floor(d, "time_step = \"auto\"\ngravity = [0, 0, -9.81]", normal); };
  auto energies_walls_equilibrium = [&] {
    const std::string js = slurp(d / "out" / "summary.json");
    const auto from = js.find("\"energy_J\""), to = js.find("\"performance\"");
    return from < to && to != std::string::npos ? js.substr(from, to - from) : "(missing) " + js;
  };
  std::vector<std::string> summaries;
  for (const char* n : {"[0, 0, 1]", "[0, 0, 1e200]", "[0, 0, 1e-200]"}) {
    const CliRun r = scene(n);
    EXPECT_EQ(r.rc, 0) << n << ": " << r.err;
    summaries.push_back(energies_walls_equilibrium());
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
    finite.push_back(energies_walls_equilibrium());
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
  auto scene = [&](const std::string& step) { return run_ball_over_floor(d, step, "[0, 0, 1]"); };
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

// The results folders that oedometer-report and size-effect read: a file given as the folder is
// named as such (it read "<file>/report: report folder cannot be created"), and a series whose
// tests.csv is a FIFO is refused (opening it waited forever for a writer). Exit 1, nothing written;
// the timeout only bounds a regression.
TEST(Robustness, ResultsFoldersThatAreFilesOrHoldPipesAreRefused) {
  const fs::path d = scratch("results_inputs");
  std::ofstream(d / "a_file") << "x\n";
  CliRun r = run(d, "oedometer-report " + (d / "a_file").string());
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("a_file: is a file, not a folder (expected the results folder of crushlab oedometer)"), std::string::npos) << r.err;
  for (const char* s : {"fifo1", "fifo2"}) {
    fs::create_directories(d / s);
    ASSERT_EQ(::mkfifo((d / s / "tests.csv").c_str(), 0600), 0);
  }
  r = run(d, "size-effect " + (d / "fifo1").string() + " " + (d / "fifo2").string() + " --output " + (d / "out").string(), "timeout 60 ");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("fifo1/tests.csv: is not a regular file (a device or a pipe?), not a crushing series table"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}
