#include "crush/crush_series.hpp"
#include "setup/provenance.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "analysis/weibull.hpp"
#include "io/case_error.hpp"
#include "crush/crush_checkpoint.hpp"
#include "crush/crush_plots.hpp"
#include "crush/crush_results.hpp"
#include "io/json_writer.hpp"
#include "io/mpi_ranks.hpp"
#include "io/results_folder.hpp"
#include "io/run_control.hpp"
#include "io/vtk_writer.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

std::string csv_field(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

void write_csv(const std::string& path, const std::vector<CrushTestResult>& tests) {
  std::ofstream f(path);
  f << "test,seed,alpha0_rad,beta0_rad,gamma0_rad,alpha_rad,beta_rad,gamma_rad,peak_force_N,strain_at_peak,strength_Pa,"
       "valid,reason,broken_tension,broken_shear,bonds,fragments,largest_fragment_micrograins,drop_settled,"
       "drop_time_s,compression_steps,time_step_min_s,time_step_max_s,energy_relative_error,wall_time_s\n";
  char b[1024];
  for (const CrushTestResult& r : tests) {
    std::snprintf(b, sizeof b, "%ld,%llu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6e,%.6e,%.6e,%d,", r.index,
                  static_cast<unsigned long long>(r.seed), r.alpha0, r.beta0, r.gamma0, r.alpha, r.beta, r.gamma, r.peak_force,
                  r.peak_strain, r.strength, r.judgement.valid ? 1 : 0);
    f << b << csv_field(r.error.empty() ? r.judgement.reason : "error: " + r.error);
    std::snprintf(b, sizeof b, ",%ld,%ld,%ld,%zu,%u,%d,%.5e,%ld,%.4e,%.4e,%.3e,%.2f\n", r.broken_tension,
                  r.broken_shear, r.bonds, r.fragment_sizes.size(), r.fragment_sizes.empty() ? 0u : r.fragment_sizes[0],
                  r.drop_settled ? 1 : 0, r.drop_time, r.steps, r.time_step_min, r.time_step_max,
                  r.energy_relative_error, r.wall_seconds);
    f << b;
  }
  f.flush();
  if (!f) throw OutputError(path + ": write failed (disk full?)");
}

// Finished tests of an interrupted run of this series, from the (settled) checkpoint folder;
// returns the tests to run.
std::vector<long> load_checkpoints(const CrushCase& c, const std::string& ck, long n, std::vector<CrushTestResult>& tests) {
  try {
    fs::create_directories(ck);
  } catch (const fs::filesystem_error& e) {
    throw OutputError(ck + ": cannot create the checkpoint folder: " + e.code().message());
  }
  if (!fs::exists(ck + "/case.toml")) write_text_file(ck + "/case.toml", c.text);
  std::vector<long> todo;
  long loaded = 0, in_progress = 0;
  for (long i = 0; i < n; ++i) {
    const std::string f = ck + "/" + crush_test_name(i) + ".bin";
    if (fs::exists(f)) {
      try {
        tests[i] = read_test_checkpoint(f, "");  // no hint: the series re-runs that test by itself
        ++loaded;
        continue;
      } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "%s; running that test again\n", e.what());
      }
    }
    todo.push_back(i);
    in_progress += fs::exists(ck + "/" + crush_test_name(i) + ".in_progress");
  }
  if (loaded > 0) std::printf("resuming: %ld of %ld tests loaded from %s\n", loaded, n, ck.c_str());
  if (in_progress > 0) std::printf("resuming: %ld test(s) continue from their state in progress\n", in_progress);
  return todo;
}

// Runs the tests `todo` on `workers` threads (each test single-threaded and deterministic),
// checkpointing each finished test, with progress and ETA. Over MPI ranks `todo` is this rank's
// share of `series` (the tests of the run on all ranks): the progress counts the tests of `series`
// finished on every rank (their checkpoints in the shared folder) against all of them (issue 30:
// it showed "[2/2]" for a 4-test series).
void run_tests(const CrushCase& c, const CrushOptions& o, const std::string& ck, const std::vector<long>& todo,
               const std::vector<long>& series, int workers, CrushSeriesResult& out) {
  const long n_run = static_cast<long>(todo.size());
  const bool shared = series.size() != todo.size();
  auto finished_in_series = [&] {
    long n = 0;
    for (long i : series) n += fs::exists(ck + "/" + crush_test_name(i) + ".bin") || fs::exists(ck + "/" + crush_test_name(i) + ".error");
    return n;
  };
  std::atomic<long> next{0}, done{0};
  std::atomic<double> psteps{0.0};
  std::mutex print_mutex;
  std::string failure;  // first checkpoint write that failed
  std::atomic<bool> interrupted{false};  // an in-process run was asked to stop (io/run_control.hpp)
  // At every record sample: a requested stop ends the test there (it is not checkpointed).
  const CrushSampleObserver stop_at_sample = [](const Simulation&, double, const Vec3&) {
    stop_if_requested("a record sample");
    return false;
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (long t = next++; t < n_run; t = next++) {
      const long i = todo[t];
      CrushTestResult r;
      // output.checkpoint_minutes = 0 writes no state in progress but resumes one left by an earlier run
      const CrushTestCheckpoint in_progress{ck + "/" + crush_test_name(i) + ".in_progress",
                                            c.checkpoint_minutes > 0 ? 60.0 * c.checkpoint_minutes : std::numeric_limits<double>::infinity()};
      try {
        stop_if_requested("between two tests");
        r = run_crushing_test(c.test, i, crush_test_seed(c.seed, i), stop_at_sample, &in_progress);
      } catch (const Interrupted&) {
        interrupted = true;
        next = n_run;
        return;
      } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove(in_progress.path, ec);  // it would end in the same error
        r.index = i;
        r.seed = crush_test_seed(c.seed, i);
        r.error = e.what();
        r.judgement.reason = std::string("error: ") + e.what();
      }
      double cur = psteps.load();
      while (!psteps.compare_exchange_weak(cur, cur + r.particle_steps)) {
      }
      if (r.error.empty()) {
        try {
          write_test_checkpoint(ck + "/" + crush_test_name(i) + ".bin", r);
          std::error_code ec;
          fs::remove(in_progress.path, ec);  // the finished test replaces its state in progress
        } catch (const Interrupted&) {  // this test is checkpointed; stop before the next
          interrupted = true;
          next = n_run;
        } catch (const std::exception& e) {  // e.g. a full disk: stop the series, report once
          std::lock_guard<std::mutex> lock(print_mutex);
          if (failure.empty()) failure = e.what();
          next = n_run;
          return;
        }
      }
      const long k = ++done;
      {
        std::lock_guard<std::mutex> lock(print_mutex);
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const long shown = shared ? std::max(k, finished_in_series()) : k, of = static_cast<long>(series.size());
        char line[1024];
        std::snprintf(line, sizeof line, "[%3ld/%ld] test %4ld: peak %.4g N at strain %.4f, %s; elapsed %s, ETA %s, %.3g particle-steps/s",
                      shown, of, i, r.peak_force, r.peak_strain, r.error.empty() ? r.judgement.reason.c_str() : r.error.c_str(),
                      format_duration(el).c_str(), format_duration(el * (n_run - k) / k).c_str(), psteps.load() / std::max(el, 1e-9));
        if (o.progress) std::fprintf(stderr, "%s\n", line);
        report_progress({"test", shown, of, line, el, el * (n_run - k) / k});
      }
      out.tests[i] = std::move(r);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers && n_run > 0; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!failure.empty()) throw OutputError(failure);
  if (interrupted) throw Interrupted{"crushing series " + c.name + ": stopped; finished tests kept in " + ck};
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.particle_steps = psteps.load();
}

// The figures of the series: ParaView snapshot and force-strain of the first valid test (else
// the first test), survival, Weibull plot and strength map of the valid tests. Returns the files.
std::vector<std::string> write_plots(const std::string& tmp, const CrushCase& c, const CrushSeriesResult& out,
                                     const std::vector<double>& valid_forces, bool have_fit) {
  const CrushTestSpec& spec = c.test;
  std::vector<std::string> files;
  const CrushTestResult* ex = &out.tests[0];
  for (const CrushTestResult& r : out.tests)
    if (r.error.empty() && r.judgement.valid) { ex = &r; break; }
  if (ex->error.empty() && !ex->final_position.empty()) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (const auto& [i, j] : spec.grain.bonds) pairs.push_back({std::min(i, j), std::max(i, j)});
    write_bonded_vtp(tmp + "/crushed_example.vtp", ex->final_position, spec.grain.radii, pairs, ex->bond_state);
    files.push_back("crushed_example.vtp");
  }
  if (ex->error.empty() && !ex->record.strain.empty()) {
    plot_force_strain(ex->record.strain, ex->record.force_top, ex->record.broken_tension, ex->record.broken_shear,
                      tmp + "/force_strain.svg", c.name + ", " + crush_test_name(ex->index) + " (" + ex->judgement.reason + ")",
                      ex->record.force_bottom);
    files.push_back("force_strain.svg");
  }
  if (have_fit) {
    plot_survival(valid_forces, spec.grain_diameter, tmp + "/survival.svg", c.name + ": survival probability");
    plot_weibull(valid_forces, spec.grain_diameter, tmp + "/weibull_plot.svg", c.name + ": Weibull plot");
    std::vector<double> al, be, st;
    for (const CrushTestResult& r : out.tests)
      if (r.error.empty() && r.judgement.valid) {
        al.push_back(r.alpha);
        be.push_back(r.beta);
        st.push_back(r.strength);
      }
    plot_strength_map(al, be, st, tmp + "/orientation_map.svg", c.name + ": strength over the orientation (alpha, beta)");
    files.insert(files.end(), {"survival.svg", "weibull_plot.svg", "orientation_map.svg"});
  }
  return files;
}

void write_summary(const std::string& path, const CrushCase& c, const CrushSeriesResult& out, long n, long errors,
                   int workers, const WeibullFit* fit, const std::vector<std::string>& files) {
  const CrushTestSpec& spec = c.test;
  JsonWriter j;
  j.begin_object();
  write_build(j);
  j.value("crushlab_version", build_info().version).value("case", c.name).value("case_file", c.file);
  j.value("grain_file", spec.grain_file).value("grain_diameter_m", spec.grain_diameter);
  j.value("micrograins", static_cast<long>(spec.grain.radii.size())).value("bonds", static_cast<long>(spec.grain.bonds.size()));
  j.value("series_seed", static_cast<long>(c.seed)).value("tests", n).value("valid", out.valid);
  j.value("rejected", n - out.valid - errors).value("errors", errors);
  if (fit) {
    j.begin_object("weibull");
    j.value("n", static_cast<long>(fit->n)).value("m", fit->m).value("F0_N", fit->F0).value("sigma0_Pa", fit->sigma0);
    j.value("sigma_mean_Pa", fit->sigma_mean).value("sigma_std_Pa", fit->sigma_std).value("sigma_sem_Pa", fit->sigma_sem);
    j.value("sigma_mean_weibull_Pa", fit->sigma_mean_weibull);
    j.value("r2_weibull_plot", fit->r2_weibull_plot).value("r2_survival", fit->r2_survival);
    j.end_object();
  }
  std::map<std::string, long> reasons;
  for (const CrushTestResult& r : out.tests) ++reasons[r.error.empty() ? r.judgement.reason : "error"];
  j.begin_object("reasons");
  for (const auto& [k, v] : reasons) j.value(k, v);
  j.end_object();
  j.begin_object("performance");
  j.value("wall_time_s", out.wall_seconds).value("workers", workers).value("mpi_ranks", ranks::size());
  j.value("particle_steps", out.particle_steps).value("particle_steps_per_s", out.particle_steps / std::max(out.wall_seconds, 1e-9));
  // the figures above are this run's; a resumed run also loaded tests run before: the whole series
  double all_steps = 0, all_test_seconds = 0;
  for (const CrushTestResult& r : out.tests) all_steps += r.particle_steps, all_test_seconds += r.wall_seconds;
  j.value("tests_loaded_from_checkpoint", out.tests_loaded).value("particle_steps_all_tests", all_steps);
  j.value("test_time_all_tests_s", all_test_seconds);
  j.end_object();
  j.begin_array("outputs");
  for (const auto& f : files) j.begin_object().value("file", f).end_object();
  j.end_array();
  j.end_object();
  write_text_file(path, j.str());
}

}  // namespace

static void write_series(const CrushCase& c, const CrushOptions& o, const std::string& dir, long n, int workers,
                  CrushSeriesResult& out);

// After an error: a checkpoint that holds no test, finished or in progress, is removed (nothing to
// resume); one with tests is kept and the user told how to continue or discard it.
static void forget_unfinished_checkpoint(const std::string& ck, bool had_checkpoint) {
  std::error_code ec;
  long finished = 0, in_progress = 0;
  for (const auto& e : fs::directory_iterator(ck, ec)) {
    finished += e.path().extension() == ".bin";
    in_progress += e.path().extension() == ".in_progress";
  }
  if (finished == 0 && in_progress == 0 && !had_checkpoint) {
    fs::remove_all(ck, ec);
  } else if (finished > 0 || in_progress > 0) {
    std::fprintf(stderr, "note: %ld finished test(s) and %ld test(s) in progress are kept in %s: --resume continues the series, "
                 "--overwrite starts afresh\n", finished, in_progress, ck.c_str());
  }
}

// The tests of this rank: every size-th of the list, starting at its rank (any split gives the
// same numbers: each test has its own seed and runs single-threaded).
static std::vector<long> share_of_rank(const std::vector<long>& todo) {
  std::vector<long> mine;
  for (std::size_t k = static_cast<std::size_t>(ranks::rank()); k < todo.size(); k += static_cast<std::size_t>(ranks::size()))
    mine.push_back(todo[k]);
  return mine;
}

static std::string join(const std::vector<long>& v) {
  std::string s;
  for (long x : v) s += std::to_string(x) + " ";
  return s;
}

static std::vector<long> split_longs(const std::string& s) {
  std::vector<long> v;
  std::istringstream in(s);
  for (long x; in >> x;) v.push_back(x);
  return v;
}

// Over MPI ranks (mpirun -np N crushlab crush ...): rank 0 checks the output and the checkpoint
// folder, loads finished tests and hands out the rest; every rank runs its share with its own
// workers and leaves each finished test in the shared checkpoint folder (a test that failed with
// an error leaves test_NNNN.error); rank 0 then reads them all and writes the results folder —
// the same folder, bit for bit in tests.csv but the wall times, as one process would write.
// The checkpoint and results folders must be on a file system every rank sees.
CrushSeriesResult run_crush_series(const CrushCase& c, const CrushOptions& o_in) {
  CrushOptions o = o_in;
  const bool root = ranks::rank() == 0, several = ranks::size() > 1;
  if (!root) o.progress = false;
  CrushSeriesResult out;
  const std::string dir = o.output.empty() ? c.output_directory : o.output;
  const std::string ck = checkpoint_folder_path(dir);
  const long n = o.tests > 0 ? o.tests : c.tests;
  out.tests.resize(n);
  std::vector<long> todo;
  bool had_checkpoint = false;
  std::string setup_error;  // rank 0's, told to the other ranks
  if (root) {
    bool settled = false;
    try {
      settle_checkpoint_folder(ck, dir, c.text, c.file, o.overwrite, o.resume, {}, "this series", crush_resume_limits());
      check_results_folder(dir, o.overwrite);
      check_output_location(dir, "results folder");
      remove_stale_partials(dir);
      had_checkpoint = fs::exists(ck);
      settled = true;
      todo = load_checkpoints(c, ck, n, out.tests);
      out.tests_loaded = n - static_cast<long>(todo.size());
    } catch (const std::exception& e) {
      if (settled) forget_unfinished_checkpoint(ck, had_checkpoint);
      if (!several) throw;
      setup_error = e.what();
      ranks::broadcast(setup_error);
      throw;
    }
  }
  if (several) {
    setup_error = ranks::broadcast(setup_error);
    if (!setup_error.empty()) throw QuietExit{1};  // rank 0 reports it
    todo = split_longs(ranks::broadcast(join(todo)));
  }
  unsigned hw = std::thread::hardware_concurrency();
  int workers = o.workers > 0 ? o.workers : (c.workers > 0 ? c.workers : static_cast<int>(hw ? hw : 1));
  workers = static_cast<int>(std::min<long>(workers, n));
  const CrushTestSpec& spec = c.test;
  if (root) {
    std::printf("series %s: %ld tests of %s (D = %.3g mm, %zu micrograins, %zu bonds), %d worker(s)%s\n", c.name.c_str(), n,
                spec.grain_file.c_str(), spec.grain_diameter * 1e3, spec.grain.radii.size(), spec.grain.bonds.size(),
                workers, several ? (" on each of " + std::to_string(ranks::size()) + " MPI ranks").c_str() : "");
    std::printf("platen %.4g mm/s to strain %.3g, local damping %.2f, time step %s\n", spec.platen_velocity * 1e3,
                spec.max_strain, spec.local_damping, spec.time_step.automatic ? "auto" : "fixed");
    std::fflush(stdout);
  }
  const std::vector<long> mine = several ? share_of_rank(todo) : todo;
  long failed = 0;
  std::string failure;
  try {
    workers = static_cast<int>(std::max<long>(1, std::min<long>(workers, static_cast<long>(mine.size()))));
    run_tests(c, o, ck, mine, todo, workers, out);
    if (several)
      for (long i : mine)
        if (!out.tests[i].error.empty()) write_text_file(ck + "/" + crush_test_name(i) + ".error", out.tests[i].error);
  } catch (const Interrupted&) {  // an in-process run stopped (io/run_control.hpp): resumable
    forget_unfinished_checkpoint(ck, had_checkpoint);
    throw;
  } catch (const std::exception& e) {
    if (!several) {
      forget_unfinished_checkpoint(ck, had_checkpoint);
      throw;
    }
    failed = 1;
    failure = e.what();
  }
  if (several) {
    failed = ranks::max_all(failed);
    out.particle_steps = ranks::sum_all(out.particle_steps);
    if (failed) {
      if (!root) throw QuietExit{1};
      forget_unfinished_checkpoint(ck, had_checkpoint);
      throw OutputError(failure.empty() ? "another MPI rank could not write its tests into " + ck : failure);
    }
    if (!root) return out;  // rank 0 writes the results
    for (long i : todo) {   // the other ranks' tests, from the shared checkpoint folder
      if (std::find(mine.begin(), mine.end(), i) != mine.end()) continue;
      const std::string bin = ck + "/" + crush_test_name(i) + ".bin", err = ck + "/" + crush_test_name(i) + ".error";
      if (fs::exists(bin)) {
        out.tests[i] = read_test_checkpoint(bin);
      } else {
        std::ifstream in(err);
        CrushTestResult r;
        r.index = i;
        r.seed = crush_test_seed(c.seed, i);
        std::getline(in, r.error);
        if (r.error.empty()) r.error = "no result from its MPI rank";
        r.judgement.reason = "error: " + r.error;
        out.tests[i] = std::move(r);
      }
    }
    workers *= ranks::size();
  }
  try {
    write_series(c, o, dir, n, workers, out);
  } catch (...) {
    forget_unfinished_checkpoint(ck, had_checkpoint);
    throw;
  }
  fs::remove_all(ck);  // the results are complete
  out.directory = dir;
  return out;
}

// The analysis and the results folder of a finished series.
static void write_series(const CrushCase& c, const CrushOptions& o, const std::string& dir, long n, int workers,
                  CrushSeriesResult& out) {
  const CrushTestSpec& spec = c.test;

  long errors = 0;
  std::vector<double> valid_forces;
  for (const CrushTestResult& r : out.tests) {
    if (!r.error.empty()) ++errors;
    if (r.error.empty() && r.judgement.valid) valid_forces.push_back(r.peak_force);
  }
  out.valid = static_cast<long>(valid_forces.size());
  if (errors == n) throw CaseError(c.file + ": every test failed; first error: " + out.tests[0].error);

  bool have_fit = false;
  WeibullFit fit;
  if (valid_forces.size() >= 2) {
    try {
      fit = fit_weibull(valid_forces, spec.grain_diameter);
      have_fit = true;
    } catch (const std::invalid_argument&) {
    }
  }
  std::printf("finished %ld tests in %s (%.3g particle-steps/s over %d workers): %ld valid, %ld rejected, %ld errors\n", n,
              format_duration(out.wall_seconds).c_str(), out.particle_steps / std::max(out.wall_seconds, 1e-9), workers,
              out.valid, n - out.valid - errors, errors);
  if (have_fit) {
    std::printf("Weibull (valid tests, n = %zu): m = %.3f, F0 = %.4g N, sigma0 = F0/D^2 = %.4g MPa, sigma_mean = %.4g MPa "
                "(s/sqrt(n) = %.3g MPa), R^2 Weibull plot %.3f, R^2 P_s %.3f\n",
                fit.n, fit.m, fit.F0, fit.sigma0 * 1e-6, fit.sigma_mean * 1e-6, fit.sigma_sem * 1e-6,
                fit.r2_weibull_plot, fit.r2_survival);
  } else {
    std::printf("Weibull: fewer than 2 valid tests, no fit\n");
  }

  std::vector<std::string> files = {"results.h5", "tests.csv", "summary.json"};
  write_results_folder(dir, o.overwrite, [&](const std::string& tmp) {
    write_crush_results(tmp + "/results.h5", c, out.tests);
    write_csv(tmp + "/tests.csv", out.tests);
    if (c.plots) {
      const std::vector<std::string> plots = write_plots(tmp, c, out, valid_forces, have_fit);
      files.insert(files.end(), plots.begin(), plots.end());
    }
    write_summary(tmp + "/summary.json", c, out, n, errors, workers, have_fit ? &fit : nullptr, files);
  });
  std::printf("results: %s/{", dir.c_str());
  for (std::size_t k = 0; k < files.size(); ++k) std::printf("%s%s", k ? ", " : "", files[k].c_str());
  std::printf("}\n");
}

}  // namespace crushlab
