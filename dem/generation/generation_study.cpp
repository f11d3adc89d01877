#include "generation/generation_study.hpp"
#include "setup/provenance.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "io/json_writer.hpp"
#include "io/results_folder.hpp"

namespace crushlab {
namespace {

const char* method_name(GenerationSpec::IsotropicMethod m) {
  return m == GenerationSpec::IsotropicMethod::kWalls ? "walls" : "radius_scaling";
}

struct Stat {
  double mean = 0, sd = 0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  // one seed has no spread: NaN, written as null in summary.json (0 would claim an exact value)
  s.sd = v.size() > 1 ? std::sqrt(s.sd / (v.size() - 1)) : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace

std::vector<GenerationStudyRow> run_generation_study(const GenerationSpec& spec, const std::string& case_file,
                                                     const GenerationStudyOptions& o) {
  check_results_folder(o.output, o.overwrite);
  check_output_location(o.output, "results folder");
  struct Job {
    std::uint64_t seed;
    GenerationSpec::IsotropicMethod method;
  };
  std::vector<Job> jobs;
  for (long s = 1; s <= o.seeds; ++s)
    for (auto m : {GenerationSpec::IsotropicMethod::kWalls, GenerationSpec::IsotropicMethod::kRadiusScaling})
      jobs.push_back({static_cast<std::uint64_t>(s), m});
  std::vector<GenerationStudyRow> rows(2 * jobs.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  std::vector<std::string> errors(jobs.size());
  auto worker = [&]() {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      GenerationSpec g = spec;
      g.seed = jobs[k].seed;
      g.isotropic_method = jobs[k].method;
      g.progress = false;
      try {
        const TrimmedGrains t = generate_macrograin_both_trims(g);
        for (int tr = 0; tr < 2; ++tr) {
          GenerationStudyRow& r = rows[2 * k + tr];
          r.seed = g.seed;
          r.method = method_name(g.isotropic_method);
          r.trim = tr == 0 ? "inside" : "centre";
          r.report = t.report[tr];
          r.d_eq = r.report.micrograins > 0 ? std::cbrt(6 * r.report.micrograin_volume / (M_PI * r.report.micrograins)) : 0;
        }
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
      const std::size_t n = ++done;
      if (o.progress) {
        std::lock_guard<std::mutex> lock(print);
        std::fprintf(stderr, "[%zu/%zu] seed %llu, %s: %s\n", n, jobs.size(), static_cast<unsigned long long>(g.seed),
                     method_name(g.isotropic_method),
                     errors[k].empty() ? (std::to_string(rows[2 * k].report.micrograins) + " / " +
                                          std::to_string(rows[2 * k + 1].report.micrograins) + " micrograins (inside / centre)")
                                             .c_str()
                                       : errors[k].c_str());
      }
    }
  };
  unsigned hw = std::thread::hardware_concurrency();
  const int workers = std::max(1, std::min<int>(o.workers > 0 ? o.workers : (hw ? hw : 1), static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const std::string& e : errors)
    if (!e.empty()) throw std::runtime_error("generation study: " + e);

  write_results_folder(o.output, o.overwrite, [&](const std::string& tmp) {
    std::ofstream f(tmp + "/grains.csv");
    f << "seed,method,trim,micrograins,micrograin_volume_mm3,bonds,core_void_ratio,d_eq_mm,radius_factor,"
         "box_void_ratio,floaters,floater_max_growth,axis_stress_x_Pa,axis_stress_y_Pa,axis_stress_z_Pa\n";
    char b[512];
    for (const GenerationStudyRow& r : rows) {
      const GenerationReport& p = r.report;
      std::snprintf(b, sizeof b, "%llu,%s,%s,%ld,%.5f,%ld,%.5f,%.5f,%.6f,%.5f,%ld,%.5f,%.2f,%.2f,%.2f\n",
                    static_cast<unsigned long long>(r.seed), r.method.c_str(), r.trim.c_str(), p.micrograins,
                    p.micrograin_volume * 1e9, p.bonds, p.core_void_ratio, r.d_eq * 1e3, p.radius_factor, p.box_void_ratio,
                    p.floaters, p.max_growth, p.axis_stress.x, p.axis_stress.y, p.axis_stress.z);
      f << b;
    }
    f.close();
    if (!f) throw std::runtime_error(tmp + "/grains.csv: write failed");
    JsonWriter j;
    j.begin_object().value("case_file", case_file).value("name", spec.name).value("seeds", o.seeds);
    write_build(j);
    j.value("diameter_m", spec.diameter).value("d_min_m", spec.d_min).value("d_max_m", spec.d_max);
    j.begin_array("groups");
    for (const char* m : {"walls", "radius_scaling"})
      for (const char* t : {"inside", "centre"}) {
        std::vector<double> n, v, bo, e, d;
        for (const GenerationStudyRow& r : rows)
          if (r.method == m && r.trim == t) {
            n.push_back(r.report.micrograins);
            v.push_back(r.report.micrograin_volume);
            bo.push_back(r.report.bonds);
            e.push_back(r.report.core_void_ratio);
            d.push_back(r.d_eq);
          }
        j.begin_object().value("method", m).value("trim", t);
        auto put = [&](const char* key, const std::vector<double>& x) {
          const Stat s = stat(x);
          j.begin_object(key).value("mean", s.mean).value("sd", s.sd).end_object();
        };
        put("micrograins", n);
        put("micrograin_volume_m3", v);
        put("bonds", bo);
        put("core_void_ratio", e);
        put("d_eq_m", d);
        j.end_object();
      }
    j.end_array().end_object();
    write_text_file(tmp + "/summary.json", j.str());
  });
  return rows;
}

}  // namespace crushlab
