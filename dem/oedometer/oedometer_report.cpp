#include "oedometer/oedometer_report.hpp"
#include "setup/provenance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "analysis/clusters.hpp"
#include "analysis/fits.hpp"
#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "io/json_writer.hpp"
#include "io/results_folder.hpp"
#include "io/svg_plot.hpp"
#include "io/vtk_writer.hpp"
#include "oedometer/oedometer_case.hpp"

namespace crushlab {
namespace fs = std::filesystem;
namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string step_file(long k) {
  char b[32];
  std::snprintf(b, sizeof b, "step_%04ld", k);
  return b;
}

// --- step 1: the records, the load steps, the snapshots ------------------------------------------
struct Results {
  std::string dir, h5, name;
  double side = OedometerCase{}.side;
  double density = 0, gravity = OedometerCase{}.gravity;
  double weight_stress = 0;  // the specimen's weight over the base area, rho g h0 / (1 + e0) [Pa]
  std::map<std::string, std::vector<double>> rec;  // records by column name
  std::size_t n = 0;
  std::vector<double> step_sigma_z, step_e, step_e_core, step_broken;  // [k - 1]: end of load step k
  std::vector<long> snapshots;                                         // load steps with a snapshot
  long load_steps() const { return static_cast<long>(step_sigma_z.size()); }
  const std::vector<double>& col(const std::string& c) const { return rec.at(c); }
  std::string snapshot(long k) const { return dir + "/snapshots/" + step_file(k) + ".h5"; }
};

const char* const kColumnsUsed[] = {
    "time", "load_step", "height", "sigma_top", "sigma_bottom", "sigma_z", "delta_sigma_z", "sigma_x", "sigma_y",
    "void_ratio", "core_void_ratio", "broken_ratio_tension", "broken_ratio_shear", "top_platen_contacts",
    "energy/work_top_platen", "energy/kinetic", "energy/strain_contacts", "energy/strain_bonds",
    "energy/released_bonds", "energy/dissipated_local", "energy/dissipated_viscous", "energy/dissipated_slip",
    "energy/residual"};

Results read_results(const std::string& dir) {
  Results R;
  R.dir = dir;
  R.h5 = dir + "/records.h5";
  if (!fs::is_directory(dir)) throw CaseError(dir + ": no such folder (expected the results folder of crushlab oedometer)");
  if (!fs::exists(R.h5)) throw CaseError(R.h5 + ": missing (is " + dir + " the results folder of crushlab oedometer?)");
  Hdf5Reader in(R.h5);
  for (const char* c : kColumnsUsed) {
    const std::string ds = std::string("/records/") + c;
    if (!in.has(ds)) throw CaseError(R.h5 + ": dataset " + ds + " missing (not written by crushlab oedometer?)");
    R.rec[c] = in.doubles(ds);
    if (R.n == 0) R.n = R.rec[c].size();
    if (R.rec[c].size() != R.n) throw CaseError(R.h5 + ": dataset " + ds + " has " + std::to_string(R.rec[c].size()) +
                                                " values, the records " + std::to_string(R.n));
    for (double v : R.rec[c])
      if (!std::isfinite(v) && std::string(c) != "energy/residual")
        throw CaseError(R.h5 + ": dataset " + ds + " holds a non-finite value");
  }
  if (R.n < 2) throw CaseError(R.h5 + ": " + std::to_string(R.n) + " records; the analysis needs at least 2");
  R.step_sigma_z = in.doubles("/load_steps/sigma_z");
  R.step_e = in.doubles("/load_steps/void_ratio");
  R.step_e_core = in.doubles("/load_steps/core_void_ratio");
  R.step_broken = in.doubles("/load_steps/broken_ratio");
  if (R.step_e.size() != R.step_sigma_z.size() || R.step_e_core.size() != R.step_sigma_z.size() ||
      R.step_broken.size() != R.step_sigma_z.size())
    throw CaseError(R.h5 + ": the /load_steps datasets differ in length");
  // the box side from the case the run was made with (the same default as the case reader)
  const std::string text = in.attribute("/", "crushlab_case");
  try {
    const toml::table t = toml::parse(text);
    R.name = t["name"].value_or(fs::path(dir).filename().string());
    R.side = t["box"]["side"].value_or(R.side);
    R.density = t["material"]["density"].value_or(0.0);
    R.gravity = t["sedimentation"]["gravity"].value_or(R.gravity);
  } catch (const toml::parse_error& e) {
    throw CaseError(R.h5 + ": the case text it carries is not valid TOML: " + std::string(e.description()));
  }
  if (!(R.side > 0)) throw CaseError(R.h5 + ": box.side of the case is not positive");
  if (!(R.density > 0)) throw CaseError(R.h5 + ": material.density of the case is missing or not positive");
  R.weight_stress = R.density * R.gravity * R.col("height")[0] / (1 + R.col("void_ratio")[0]);
  for (long k = 0; k <= R.load_steps(); ++k)
    if (fs::exists(R.snapshot(k))) R.snapshots.push_back(k);
  if (R.snapshots.empty() || R.snapshots.front() != 0)
    throw CaseError(dir + "/snapshots/" + step_file(0) + ".h5: missing (the specimen before loading)");
  return R;
}

// --- step 2: the dilatancy branch -----------------------------------------------------------------
// §5.1: a grain trapped on top first penetrates the specimen, the core void ratio rises, and the
// compression proper starts from the top of that curve. Here: the largest core void ratio among
// the records before it first falls 1 % below its initial value; a branch when that maximum is
// more than 0.5 % above the initial value. Records [0, end) form the branch.
struct Dilatancy {
  bool present = false;
  std::size_t end = 0;
  double rise = 0, sigma_z_end = 0;
};

Dilatancy find_dilatancy_branch(const Results& R) {
  const auto& ec = R.col("core_void_ratio");
  const double e0 = ec[0];
  std::size_t top = 0;
  for (std::size_t k = 0; k < R.n && ec[k] >= 0.99 * e0; ++k)
    if (ec[k] > ec[top]) top = k;
  Dilatancy d;
  d.rise = ec[top] - e0;
  d.present = d.rise > 0.005 * e0;
  d.end = d.present ? top : 0;
  d.sigma_z_end = R.col("sigma_z")[d.end];
  return d;
}

// --- step 3: lateral stresses (Eq. 10, 11) ---------------------------------------------------------
struct Lateral {
  bool available = false;
  LinearFit x, y, mean, y_on_x;
  bool bilinear = false;
  BilinearFit kink;
  double k0 = NAN, mean_relative_difference = NAN, ps_ratio_median = NAN;
  double sigma_z_max = NAN;  // the largest sigma_z of the records fitted [Pa]
  // K0 of the records up to the first time sigma_z exceeds sigma_z_max (1, 2, 5 x 10^k Pa up to the
  // largest): the least-squares slope leans on the highest stresses, so it depends on where a run
  // ends (the report's runs end at other stresses than ours).
  struct RangeFit {
    double sigma_z_max = 0;
    LinearFit fit;
  };
  std::vector<RangeFit> by_end_stress;
};

Lateral fit_lateral_stresses(const Results& R, const Dilatancy& d) {
  const auto &sz = R.col("sigma_z"), &sx = R.col("sigma_x"), &sy = R.col("sigma_y");
  double smax = 0;
  for (double v : sz) smax = std::max(smax, v);
  std::vector<double> z, x, y, m, diff, ratio;
  for (std::size_t k = d.end; k < R.n; ++k) {
    if (!(sz[k] > 0)) continue;
    z.push_back(sz[k]), x.push_back(sx[k]), y.push_back(sy[k]), m.push_back(0.5 * (sx[k] + sy[k]));
    if (sz[k] > 0.01 * smax && sx[k] + sy[k] > 0) {
      diff.push_back(std::abs(sx[k] - sy[k]) / (0.5 * (sx[k] + sy[k])));
      ratio.push_back((sx[k] + sy[k] + sz[k]) / sz[k]);
    }
  }
  Lateral L;
  if (z.size() < 3) return L;
  L.available = true;
  L.x = fit_line(z, x), L.y = fit_line(z, y), L.mean = fit_line(z, m);
  L.y_on_x = fit_line(x, y);
  L.k0 = L.mean.slope;
  L.sigma_z_max = smax;
  for (double decade = 1e5; decade < smax; decade *= 10)
    for (double f : {1.0, 2.0, 5.0}) {
      const double cut = f * decade;
      if (cut >= smax) break;
      if (points_up_to(z, cut) >= 10) L.by_end_stress.push_back({cut, fit_line_up_to(z, m, cut)});
    }
  if (z.size() >= 7) {
    L.kink = fit_bilinear(z, m);
    L.bilinear = true;
  }
  auto median = [](std::vector<double> v) -> double {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  double s = 0;
  for (double v : diff) s += v / diff.size();
  L.mean_relative_difference = diff.empty() ? NAN : s;
  L.ps_ratio_median = median(ratio);
  return L;
}

// --- step 4: Bauer's compression law -----------------------------------------------------------------
struct Compression {
  bool available = false;
  BauerFit overall, core;
  std::size_t points = 0;
  double yield_sigma_z = NAN, limiting_sigma_z = NAN;  // from the overall-e fit via Eq. 11
  std::string note;
};

// Fitted to every record (taken at equal time, hence equal strain, intervals: the curve is
// weighted along e, oscillations and all, as the report's smoothing suggestion reads), leaving out
// the dilatancy branch and the records below the specimen's own weight stress rho g h0 / (1 + e0)
// (rearrangement under the platen, not compression).
Compression fit_compression_law(const Results& R, const Dilatancy& d, const Lateral& L) {
  const auto &sz = R.col("sigma_z"), &sx = R.col("sigma_x"), &sy = R.col("sigma_y");
  const auto &ev = R.col("void_ratio"), &evc = R.col("core_void_ratio");
  std::vector<double> p, e, ec;
  for (std::size_t k = d.end; k < R.n; ++k) {
    const double ps3 = sx[k] + sy[k] + sz[k];
    if (!(sz[k] >= R.weight_stress) || !(ps3 > 0) || !(ev[k] > 0) || !(evc[k] > 0)) continue;
    p.push_back(ps3), e.push_back(ev[k]), ec.push_back(evc[k]);
  }
  Compression C;
  C.points = p.size();
  if (p.size() < 4) {
    C.note = "fewer than 4 records above the weight stress " + fmt("%.3g", R.weight_stress) + " Pa after the dilatancy branch";
    return C;
  }
  const auto [p_lo, p_hi] = std::minmax_element(p.begin(), p.end());
  if (*p_hi < 10 * *p_lo) {  // a compression law needs the stress to change by a decade at least
    C.note = "the records span " + fmt("%.2g", std::log10(*p_hi / *p_lo)) + " decade(s) of 3 p_s (" + fmt("%.3g", *p_lo) + " to " +
             fmt("%.3g", *p_hi) + " Pa): too little to fit a compression law (at least one decade)";
    return C;
  }
  C.overall = fit_bauer(p, e);
  C.core = fit_bauer(p, ec);
  C.available = true;
  const double f = L.available ? 1 + 2 * L.k0 : NAN;  // Eq. 11: 3 p_s = (1 + 2 K0) sigma_z
  C.yield_sigma_z = C.overall.yield() / f;
  C.limiting_sigma_z = C.overall.limiting() / f;
  if (!C.overall.converged || !C.core.converged) C.note = "a Bauer fit did not converge";
  if (!(C.overall.yield() >= 0.1 * *p_lo && C.overall.yield() <= 10 * *p_hi)) {  // an extrapolation, not a result
    C.note = "the fitted clastic yield " + fmt("%.3g", C.overall.yield()) + " Pa (3 p_s) lies more than a decade outside the data (" +
             fmt("%.3g", *p_lo) + " to " + fmt("%.3g", *p_hi) + " Pa): not reported";
    C.yield_sigma_z = C.limiting_sigma_z = NAN;
  }
  return C;
}

// --- step 5: the characteristic points ---------------------------------------------------------------
struct Points {
  std::vector<long> steps;
  std::string method;
};

long nearest_step_in_lg(const Results& R, double sigma_z) {
  long best = -1;
  double dist = 1e300;
  for (long k : R.snapshots) {
    if (k == 0 || !(R.step_sigma_z[k - 1] > 0)) continue;
    const double d = std::abs(std::log(R.step_sigma_z[k - 1] / sigma_z));
    if (d < dist) dist = d, best = k;
  }
  return best;
}

// The smallest and largest positive sigma_z at the end of the load steps k with use(k) ({0, 0}: none).
template <class Use>
std::pair<double, double> step_sigma_z_range(const Results& R, Use use) {
  double lo = 0, hi = 0;
  for (long k = 1; k <= R.load_steps(); ++k) {
    const double s = R.step_sigma_z[k - 1];
    if (use(k) && s > 0) hi = std::max(hi, s), lo = lo > 0 ? std::min(lo, s) : s;
  }
  return {lo, hi};
}

Points choose_points(const Results& R, const OedometerReportOptions& o, const Compression& C, const Lateral& L) {
  Points P;
  const long last = R.load_steps();
  if (!o.steps.empty()) {
    for (long k : o.steps) {
      if (k < 0 || k > last)
        throw CaseError("command line: --points: load step " + std::to_string(k) + " outside 0.." + std::to_string(last) +
                        " (the load steps of " + R.dir + ")");
      if (!fs::exists(R.snapshot(k))) throw CaseError(R.snapshot(k) + ": missing (the snapshot of --points " + std::to_string(k) + ")");
      if (std::find(P.steps.begin(), P.steps.end(), k) != P.steps.end())
        throw CaseError("command line: --points: load step " + std::to_string(k) + " given twice (each point once)");
      P.steps.push_back(k);
    }
    P.method = "load steps given on the command line";
  } else {
    std::vector<double> targets;
    if (!o.stresses.empty()) {
      // within the curve of the snapshots (10 % beyond its ends at most: a point is never moved
      // silently to an end); each on its own load step (below)
      const auto [lo, hi] = step_sigma_z_range(R, [&](long k) {
        return std::find(R.snapshots.begin(), R.snapshots.end(), k) != R.snapshots.end();
      });
      for (double s : o.stresses)
        if (s > 0 && (!(hi > 0) || s < lo / 1.1 || s > hi * 1.1))
          throw CaseError("command line: --points-stress " + fmt("%g", s) + " Pa is outside the load steps' sigma_z of " + R.dir +
                          " (" + fmt("%g", lo) + " to " + fmt("%g", hi) + " Pa, 10 % beyond them allowed)");
      targets = o.stresses;
      P.method = "load steps nearest in lg sigma_z to the stresses given on the command line";
    } else if (C.available && L.available && C.overall.converged) {
      // along the fitted law: u = (3 p_s / h_s)^n = 0.02, 0.1 (elastic stiffening), 0.382 (clastic
      // yield), 1 (steepest), 2.618 (start of the limiting curve), and the last load step
      for (double u : {0.02, 0.1, 0.5 * (3 - std::sqrt(5.0)), 1.0, 0.5 * (3 + std::sqrt(5.0))})
        targets.push_back(C.overall.hs * std::pow(u, 1 / C.overall.n) / (1 + 2 * L.k0));
      P.method = "from the Bauer fit: (3p_s/h_s)^n = 0.02, 0.1, 0.382, 1, 2.618, and the last load step";
    } else {
      const auto [lo, hi] = step_sigma_z_range(R, [](long) { return true; });
      if (hi > 0)
        for (int i = 0; i < 5; ++i) targets.push_back(lo * std::pow(hi / lo, i / 5.0));
      P.method = "evenly in lg sigma_z (no converged Bauer fit), and the last load step";
    }
    std::vector<double> given;  // the target of each point so far
    for (double s : targets) {
      if (!(s > 0)) throw CaseError("command line: --points-stress: stresses must be positive (Pa)");
      const long k = nearest_step_in_lg(R, s);
      if (k <= 0) continue;
      const auto same = std::find(P.steps.begin(), P.steps.end(), k);
      if (same != P.steps.end()) {
        if (o.stresses.empty()) continue;  // automatic targets may meet on one step of a coarse curve
        throw CaseError("command line: --points-stress " + fmt("%g", given[same - P.steps.begin()]) + " and " + fmt("%g", s) +
                        " Pa fall on the same load step " + std::to_string(k) + " (sigma_z " + fmt("%g", R.step_sigma_z[k - 1]) +
                        " Pa): give one of them");
      }
      P.steps.push_back(k);
      given.push_back(s);
    }
    if (o.stresses.empty() && last > 0 && fs::exists(R.snapshot(last))) P.steps.push_back(last);
  }
  std::sort(P.steps.begin(), P.steps.end());
  P.steps.erase(std::unique(P.steps.begin(), P.steps.end()), P.steps.end());
  return P;
}

// --- step 6: one point ------------------------------------------------------------------------------
struct Snapshot {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<std::int64_t> grain;
  std::vector<std::uint32_t> bond_first, bond_second, contact_first, contact_second;
  std::vector<bool> bond_intact, contact_bonded;
  std::vector<Vec3> force;
};

std::vector<std::uint32_t> indices(const std::vector<std::int64_t>& v, std::size_t n, const std::string& file,
                                   const std::string& what) {
  std::vector<std::uint32_t> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] < 0 || static_cast<std::size_t>(v[k]) >= n)
      throw CaseError(file + ": " + what + "[" + std::to_string(k) + "] = " + std::to_string(v[k]) + " is not a micrograin (0.." +
                      std::to_string(n - 1) + ")");
    out[k] = static_cast<std::uint32_t>(v[k]);
  }
  return out;
}

Snapshot read_snapshot(const std::string& path, bool contacts) {
  Hdf5Reader in(path);
  Snapshot s;
  s.x = in.vectors("/particles/position");
  s.r = in.doubles("/particles/radius");
  s.grain = in.integers("/particles/grain");
  const std::size_t n = s.x.size();
  if (s.r.size() != n || s.grain.size() != n) throw CaseError(path + ": /particles datasets differ in length");
  s.bond_first = indices(in.integers("/bonds/first"), n, path, "/bonds/first");
  s.bond_second = indices(in.integers("/bonds/second"), n, path, "/bonds/second");
  const auto state = in.integers("/bonds/state");
  if (s.bond_second.size() != s.bond_first.size() || state.size() != s.bond_first.size())
    throw CaseError(path + ": /bonds datasets differ in length");
  for (auto v : state) s.bond_intact.push_back(v == 0);
  if (!contacts) return s;
  s.contact_first = indices(in.integers("/contacts/first"), n, path, "/contacts/first");
  s.contact_second = indices(in.integers("/contacts/second"), n, path, "/contacts/second");
  s.force = in.vectors("/contacts/force_on_first");
  const auto bonded = in.integers("/contacts/bonded");
  if (s.contact_second.size() != s.contact_first.size() || s.force.size() != s.contact_first.size() ||
      bonded.size() != s.contact_first.size())
    throw CaseError(path + ": /contacts datasets differ in length");
  for (auto v : bonded) s.contact_bonded.push_back(v != 0);
  return s;
}

struct PointResult {
  long step = 0;
  double sigma_z = 0, e = 0, e_core = 0, broken = 0;
  std::size_t micrograins = 0, clusters = 0, bonded_contacts = 0;
  ClusterSizes sizes;
  GradingCurve gsd_eq9, gsd_principal;
  GradingEntropy entropy_eq9, entropy_principal;
  // The contacts without a bond: their normal force |F . n| (n along the centre line; the report's
  // and PFC's contact-force histograms) between clusters and inside one, and the magnitude |F|
  // (normal and shear; up to ~12 % more at sliding contacts) of all of them [N]
  std::vector<double> f_inter, f_intra, f_magnitude;
  LogHistogram h_all, h_inter, h_intra, h_magnitude;
};

PointResult analyse_point(const Results& R, long k) {
  const std::string path = R.snapshot(k);
  const Snapshot s = read_snapshot(path, true);
  PointResult p;
  p.step = k;
  if (k == 0) {
    p.sigma_z = R.col("sigma_z")[0], p.e = R.col("void_ratio")[0], p.e_core = R.col("core_void_ratio")[0];
    p.broken = R.col("broken_ratio_tension")[0] + R.col("broken_ratio_shear")[0];
  } else {
    p.sigma_z = R.step_sigma_z[k - 1], p.e = R.step_e[k - 1], p.e_core = R.step_e_core[k - 1], p.broken = R.step_broken[k - 1];
  }
  p.micrograins = s.x.size();
  const Fragments f = find_clusters(s.x.size(), s.bond_first, s.bond_second, s.bond_intact);
  p.clusters = f.count();
  p.sizes = cluster_sizes(f, s.x, s.r);
  p.gsd_eq9 = mass_passing(p.sizes.eq9, p.sizes.volume);
  p.gsd_principal = mass_passing(p.sizes.principal, p.sizes.volume);
  p.entropy_eq9 = grading_entropy(p.sizes.eq9, p.sizes.volume);
  p.entropy_principal = grading_entropy(p.sizes.principal, p.sizes.volume);
  const std::vector<ContactClass> c = classify_contacts(f, s.contact_first, s.contact_second, s.contact_bonded);
  for (std::size_t q = 0; q < c.size(); ++q) {
    const Vec3 d = s.x[s.contact_second[q]] - s.x[s.contact_first[q]];
    const double F = std::abs(dot(s.force[q], d)) / norm(d), magnitude = norm(s.force[q]);
    if (c[q] == ContactClass::kBonded) ++p.bonded_contacts;
    else if (!(F > 0)) continue;  // touching without force: not on a log axis
    else if (c[q] == ContactClass::kInterCluster) p.f_inter.push_back(F), p.f_magnitude.push_back(magnitude);
    else p.f_intra.push_back(F), p.f_magnitude.push_back(magnitude);
  }
  return p;
}

// Limiting GSD: every micrograin on its own (the report's red curve, Fig. 53).
GradingCurve limiting_gsd(const Results& R, GradingEntropy* entropy) {
  const Snapshot s = read_snapshot(R.snapshot(0), false);
  std::vector<double> d, v;
  for (double r : s.r) d.push_back(2 * r), v.push_back(4.0 / 3.0 * M_PI * r * r * r);
  *entropy = grading_entropy(d, v);
  return mass_passing(d, v);
}

// --- step 7: self-similarity of the force distributions ------------------------------------------------
struct Histograms {
  double lo = 0, hi = 0;
  int bins = 0;
  std::vector<std::vector<double>> ks;  // [a][b]: KS distance of F / mode (all contacts without a bond)
  double ks_max = 0, ks_max_inter = 0;
};

// The bins span every force of the points and of the initial state (shown on the same bins: a
// force outside them would be counted in an end bin and move its mode).
Histograms compare_histograms(std::vector<PointResult>& pts, int per_decade, const PointResult& initial) {
  Histograms H;
  double lo = 1e300, hi = 0;
  for (const PointResult* p : {&initial})
    for (const auto* v : {&p->f_inter, &p->f_intra, &p->f_magnitude})
      for (double F : *v)
        if (F > 0) lo = std::min(lo, F), hi = std::max(hi, F);
  for (const auto& p : pts)
    for (const auto* v : {&p.f_inter, &p.f_intra, &p.f_magnitude})
      for (double F : *v)
        if (F > 0) lo = std::min(lo, F), hi = std::max(hi, F);
  if (!(hi > 0)) return H;
  H.lo = std::pow(10.0, std::floor(std::log10(lo)));
  H.hi = std::pow(10.0, std::ceil(std::log10(hi)));
  if (H.hi <= H.lo) H.hi = 10 * H.lo;
  H.bins = static_cast<int>(std::lround(std::log10(H.hi / H.lo))) * per_decade;
  for (auto& p : pts) {
    std::vector<double> all = p.f_inter;
    all.insert(all.end(), p.f_intra.begin(), p.f_intra.end());
    p.h_all = log_histogram(all, H.lo, H.hi, H.bins);
    p.h_inter = log_histogram(p.f_inter, H.lo, H.hi, H.bins);
    p.h_intra = log_histogram(p.f_intra, H.lo, H.hi, H.bins);
    p.h_magnitude = log_histogram(p.f_magnitude, H.lo, H.hi, H.bins);
  }
  auto scaled = [](const std::vector<double>& a, const std::vector<double>& b, double mode) {
    std::vector<double> v;
    for (const auto* s : {&a, &b})
      for (double F : *s) v.push_back(F / mode);
    return v;
  };
  H.ks.assign(pts.size(), std::vector<double>(pts.size(), NAN));
  for (std::size_t a = 0; a < pts.size(); ++a)
    for (std::size_t b = 0; b < pts.size(); ++b) {
      if (pts[a].h_all.samples == 0 || pts[b].h_all.samples == 0) continue;
      H.ks[a][b] = ks_distance(scaled(pts[a].f_inter, pts[a].f_intra, pts[a].h_all.mode),
                               scaled(pts[b].f_inter, pts[b].f_intra, pts[b].h_all.mode));
      if (a < b) H.ks_max = std::max(H.ks_max, H.ks[a][b]);
      if (a < b && !pts[a].f_inter.empty() && !pts[b].f_inter.empty())
        H.ks_max_inter = std::max(H.ks_max_inter, ks_distance(scaled(pts[a].f_inter, {}, pts[a].h_inter.mode),
                                                              scaled(pts[b].f_inter, {}, pts[b].h_inter.mode)));
    }
  return H;
}

// --- step 8: displacement field -------------------------------------------------------------------------
struct Displacements {
  std::vector<long> steps;
  std::vector<std::vector<Vec3>> centroid;  // [step][grain]
  std::vector<double> grain_radius;         // radius of the sphere of the grain's solid volume
};

Displacements displacement_field(const Results& R) {
  Displacements D;
  for (long k : R.snapshots) {
    const Snapshot s = read_snapshot(R.snapshot(k), false);
    std::int64_t grains = 0;
    for (auto g : s.grain) grains = std::max(grains, g + 1);
    std::vector<Vec3> c(grains, Vec3{0, 0, 0});
    std::vector<double> v(grains, 0.0);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (s.grain[i] < 0) throw CaseError(R.snapshot(k) + ": /particles/grain holds a negative grain index");
      const double w = 4.0 / 3.0 * M_PI * s.r[i] * s.r[i] * s.r[i];
      c[s.grain[i]] += s.x[i] * w;
      v[s.grain[i]] += w;
    }
    for (std::int64_t g = 0; g < grains; ++g) c[g] = c[g] / v[g];
    if (D.steps.empty())
      for (double w : v) D.grain_radius.push_back(std::cbrt(3 * w / (4 * M_PI)));
    else if (c.size() != D.centroid.front().size())
      throw CaseError(R.snapshot(k) + ": holds " + std::to_string(c.size()) + " grains, the first snapshot " +
                      std::to_string(D.centroid.front().size()));
    D.steps.push_back(k);
    D.centroid.push_back(std::move(c));
  }
  return D;
}

// --- step 9: the report ---------------------------------------------------------------------------------
struct Analysis {
  Results R;
  Dilatancy dilatancy;
  Lateral lateral;
  Compression compression;
  Points points;
  PointResult initial;
  std::vector<PointResult> at;
  GradingCurve limiting;
  GradingEntropy limiting_entropy;
  Histograms histograms;
  Displacements displacements;
};

const char* const kPalette[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};

void plot_compression(const Analysis& A, const std::string& path, bool three_ps) {
  const Results& R = A.R;
  const auto &sz = R.col("sigma_z"), &sx = R.col("sigma_x"), &sy = R.col("sigma_y");
  std::vector<double> x, e, ec, br, xd, ed, ecd;
  for (std::size_t k = 0; k < R.n; ++k) {
    const double p = three_ps ? sx[k] + sy[k] + sz[k] : sz[k];
    if (!(sz[k] > 0) || !(p > 0)) continue;
    const bool branch = k < A.dilatancy.end;
    (branch ? xd : x).push_back(p * 1e-3);
    (branch ? ed : e).push_back(R.col("void_ratio")[k]);
    (branch ? ecd : ec).push_back(R.col("core_void_ratio")[k]);
    if (!branch) br.push_back(100 * (R.col("broken_ratio_tension")[k] + R.col("broken_ratio_shear")[k]));
  }
  if (x.size() < 2) return;
  PlotAxis ax{three_ps ? "3 p_s = σ_x + σ_y + σ_z [kPa]" : "vertical stress σ_z [kPa]"}, ay{"void ratio e [-]"},
      ay2{"broken bonds [% of initial bonds]"};
  ax.log = true;
  ay.headroom = 0.35;
  ay2.min = 0;
  ay2.headroom = 0.35;
  SvgPlot p(R.name + (three_ps ? ": e against 3p_s with Bauer's law (report Fig. 62)" : ": compression curves (report Figs. 36, 44, 45)"), ax, ay);
  p.second_y_axis(ay2).legend_position(LegendPosition::kTopRight);
  p.line(x, e, "overall void ratio", "black");
  p.line(x, ec, "core void ratio", "#1f77b4");
  if (!xd.empty()) {
    p.line(xd, ed, "dilatancy branch (not fitted)", "#ff7f0e");
    p.line(xd, ecd, "", "#ff7f0e");
  }
  if (A.compression.available) {
    const double f = three_ps ? 1.0 : 1 + 2 * A.lateral.k0;
    std::vector<double> fx, fe, fc;
    const double lo = *std::min_element(x.begin(), x.end()), hi = *std::max_element(x.begin(), x.end());
    for (int i = 0; i <= 200; ++i) {
      const double v = lo * std::pow(hi / lo, i / 200.0);
      fx.push_back(v);
      fe.push_back(A.compression.overall.value(v * 1e3 * f));
      fc.push_back(A.compression.core.value(v * 1e3 * f));
    }
    p.line(fx, fe, "Bauer fit, overall e", "#d62728", true);
    p.line(fx, fc, "Bauer fit, core e", "#9467bd", true);
  }
  p.line(x, br, "broken bonds (right axis)", "#7f7f7f", false, true);
  if (!three_ps) {
    std::vector<double> sx_, se_;
    for (long s = 1; s <= R.load_steps(); ++s)
      if (R.step_sigma_z[s - 1] > 0) sx_.push_back(R.step_sigma_z[s - 1] * 1e-3), se_.push_back(R.step_e[s - 1]);
    if (!sx_.empty()) p.scatter(sx_, se_, "end of each load step (overall e)", "black");
  }
  std::vector<double> px, pe;
  for (const auto& q : A.at)
    if (q.sigma_z > 0) px.push_back(q.sigma_z * 1e-3 * (three_ps ? 1 + 2 * A.lateral.k0 : 1.0)), pe.push_back(q.e_core);
  if (!px.empty() && (!three_ps || A.lateral.available)) p.scatter(px, pe, "points 1–" + std::to_string(px.size()) + " (core e)", "#2ca02c");
  p.write(path);
}

void plot_records(const Analysis& A, const std::string& dir, std::vector<std::string>& files) {
  const Results& R = A.R;
  const auto &t = R.col("time"), &sz = R.col("sigma_z");
  {  // Fig. 39
    std::vector<double> x, y;
    for (std::size_t k = 0; k < R.n; ++k)
      if (sz[k] > 0) x.push_back(sz[k] * 1e-3), y.push_back(R.col("delta_sigma_z")[k] / sz[k]);
    if (x.size() >= 2) {
      PlotAxis ax{"vertical stress σ_z [kPa]"}, ay{"(σ_bottom − σ_top) / σ_z [-]"};
      ax.log = true;
      SvgPlot p(R.name + ": difference of base and platen pressure (report Fig. 39)", ax, ay);
      p.line(x, y, "Δσ_z / σ_z", "black");
      p.write(dir + "/delta_sigma_z.svg");
      files.push_back("delta_sigma_z.svg");
    }
  }
  {  // Figs. 41–42
    std::vector<double> x, top, bottom;
    for (std::size_t k = 0; k < R.n; ++k)
      x.push_back(t[k]), top.push_back(R.col("sigma_top")[k] * 1e-3), bottom.push_back(R.col("sigma_bottom")[k] * 1e-3);
    PlotAxis ax{"time t [s]"}, ay{"pressure [kPa]"};
    ay.headroom = 0.2;
    SvgPlot p(R.name + ": platen and base pressures (report Figs. 41–42)", ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    p.line(x, top, "top platen", "#d62728");
    p.line(x, bottom, "base", "#1f77b4");
    p.write(dir + "/pressures_time.svg");
    files.push_back("pressures_time.svg");
  }
  {  // Figs. 37–38, 43
    std::vector<double> x, c, ec;
    for (std::size_t k = 0; k < R.n; ++k)
      x.push_back(t[k]), c.push_back(R.col("top_platen_contacts")[k]), ec.push_back(R.col("core_void_ratio")[k]);
    PlotAxis ax{"time t [s]"}, ay{"contacts on the top platen [-]"}, ay2{"core void ratio [-]"};
    ay.min = 0;
    ay.headroom = 0.2;
    ay2.headroom = 0.2;
    SvgPlot p(R.name + ": top-platen contacts and core void ratio (report Figs. 37, 43)", ax, ay);
    p.second_y_axis(ay2).legend_position(LegendPosition::kTopLeft);
    p.line(x, c, "top-platen contacts", "black");
    p.line(x, ec, "core void ratio (right axis)", "#1f77b4", false, true);
    if (A.dilatancy.present) p.scatter({t[A.dilatancy.end]}, {ec[A.dilatancy.end]}, "end of the dilatancy branch", "#ff7f0e", true);
    p.write(dir + "/top_contacts_time.svg");
    files.push_back("top_contacts_time.svg");
    std::vector<double> xs, cs;
    for (std::size_t k = 0; k < R.n; ++k)
      if (sz[k] > 0) xs.push_back(sz[k] * 1e-3), cs.push_back(R.col("top_platen_contacts")[k]);
    if (xs.size() >= 2) {
      PlotAxis bx{"vertical stress σ_z [kPa]"}, by{"contacts on the top platen [-]"};
      bx.log = true;
      by.min = 0;
      SvgPlot q(R.name + ": top-platen contacts against σ_z (report Fig. 38)", bx, by);
      q.legend_position(LegendPosition::kTopLeft);
      q.line(xs, cs, "top-platen contacts", "black");
      q.write(dir + "/top_contacts_stress.svg");
      files.push_back("top_contacts_stress.svg");
    }
  }
  {  // energies against axial strain
    const double h0 = R.col("height")[0];
    std::vector<double> eps;
    for (double h : R.col("height")) eps.push_back(100 * (1 - h / h0));
    PlotAxis ax{"axial strain ε = 1 − h/h0 [%]"}, ay{"energy [mJ]"};
    ay.headroom = 0.3;
    SvgPlot p(R.name + ": energy ledger", ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    const std::pair<const char*, const char*> terms[] = {
        {"energy/work_top_platen", "work of the platen"}, {"energy/strain_contacts", "strain, contacts"},
        {"energy/strain_bonds", "strain, bonds"},          {"energy/released_bonds", "released by broken bonds"},
        {"energy/dissipated_local", "local damping"},     {"energy/dissipated_viscous", "viscous damping"},
        {"energy/dissipated_slip", "friction slip"},      {"energy/kinetic", "kinetic"}};
    for (const auto& [c, label] : terms) {
      std::vector<double> y;
      for (double v : R.col(c)) y.push_back(v * 1e3);
      p.line(eps, y, label);
    }
    p.write(dir + "/energies.svg");
    files.push_back("energies.svg");
  }
}

void plot_lateral(const Analysis& A, const std::string& path) {
  const Results& R = A.R;
  std::vector<double> z, x, y;
  for (std::size_t k = A.dilatancy.end; k < R.n; ++k)
    if (R.col("sigma_z")[k] > 0)
      z.push_back(R.col("sigma_z")[k] * 1e-3), x.push_back(R.col("sigma_x")[k] * 1e-3), y.push_back(R.col("sigma_y")[k] * 1e-3);
  PlotAxis ax{"vertical stress σ_z [kPa]"}, ay{"lateral stress [kPa]"};
  ay.headroom = 0.2;
  SvgPlot p(R.name + ": lateral stresses (report Figs. 60–61, Eq. 10)", ax, ay);
  p.legend_position(LegendPosition::kTopLeft);
  p.line(z, x, "σ_x", "#1f77b4");
  p.line(z, y, "σ_y", "#2ca02c");
  const double zmax = *std::max_element(z.begin(), z.end());
  const Lateral& L = A.lateral;
  p.line({0, zmax}, {L.mean.intercept * 1e-3, L.mean.intercept * 1e-3 + L.k0 * zmax}, "K0 = " + fmt("%.3f", L.k0) + " (R² = " + fmt("%.4f", L.mean.r2) + ")", "#d62728", true);
  if (L.bilinear) {
    const double xk = L.kink.x_kink * 1e-3, yk = L.kink.y_kink * 1e-3;
    p.line({0, xk, zmax}, {yk - L.kink.slope_below * xk, yk, yk + L.kink.slope_above * (zmax - xk)},
           "bilinear: kink at " + fmt("%.4g", xk * 1e-3) + " MPa, slopes " + fmt("%.3f", L.kink.slope_below) + " / " +
               fmt("%.3f", L.kink.slope_above),
           "#ff7f0e", true);
  }
  p.write(path);
}

void plot_gsd(const Analysis& A, const std::string& path, bool principal) {
  PlotAxis ax{std::string("grain size D ") + (principal ? "along the principal axes" : "by Eq. 9, (d_x d_y d_z)^(1/3)") + " [mm]"},
      ay{"mass passing [%]"};
  ax.log = true;
  ay.min = 0, ay.max = 100;
  SvgPlot p(A.R.name + ": grain size distributions (report Figs. 53, 55)", ax, ay);
  p.legend_position(LegendPosition::kTopLeft);
  auto mm = [](const std::vector<double>& v) {
    std::vector<double> o;
    for (double d : v) o.push_back(d * 1e3);
    return o;
  };
  // soil-mechanics fraction limits (EN ISO 14688-1): fine / medium / coarse sand, fine gravel
  bool first = true;
  for (double d : {0.063, 0.2, 0.63, 2.0, 6.3}) {
    p.line({d, d}, {0, 100}, first ? "fraction limits 0.063 / 0.2 / 0.63 / 2 / 6.3 mm" : "", "#cccccc", true);
    first = false;
  }
  const GradingCurve& g0 = principal ? A.initial.gsd_principal : A.initial.gsd_eq9;
  p.line(mm(g0.size), g0.passing_percent, "initial (load step 0)", "black");
  for (std::size_t i = 0; i < A.at.size(); ++i) {
    const GradingCurve& g = principal ? A.at[i].gsd_principal : A.at[i].gsd_eq9;
    p.line(mm(g.size), g.passing_percent, "point " + std::to_string(i + 1) + " (load step " + std::to_string(A.at[i].step) + ")",
           kPalette[i % 8]);
  }
  p.line(mm(A.limiting.size), A.limiting.passing_percent, "limiting: single micrograins", "#d62728");
  p.write(path);
}

void plot_entropy(const Analysis& A, const std::string& path) {
  PlotAxis ax{"relative base entropy A [-]"}, ay{"normalised entropy increment B [-]"};
  ax.min = 0, ax.max = 1;
  ay.min = 0, ay.max = 1.5;
  SvgPlot p(A.R.name + ": grading entropy path (Lőrincz), sizes by Eq. 9", ax, ay);
  std::vector<double> a{A.initial.entropy_eq9.A}, b{A.initial.entropy_eq9.B};
  for (const auto& q : A.at) a.push_back(q.entropy_eq9.A), b.push_back(q.entropy_eq9.B);
  p.line(a, b, "initial → points 1–" + std::to_string(A.at.size()), "#1f77b4");
  p.scatter({A.initial.entropy_eq9.A}, {A.initial.entropy_eq9.B}, "initial", "black");
  p.scatter({A.limiting_entropy.A}, {A.limiting_entropy.B}, "limiting (single micrograins)", "#d62728");
  p.write(path);
}

// A histogram as a step line (counts per bin, bin edges in N).
void step_line(SvgPlot& p, const LogHistogram& h, const std::string& name, const std::string& colour, bool dashed = false) {
  if (h.samples == 0) return;
  std::vector<double> x, y;
  for (std::size_t b = 0; b < h.counts.size(); ++b) {
    x.push_back(h.edges[b]), y.push_back(h.counts[b]);
    x.push_back(h.edges[b + 1]), y.push_back(h.counts[b]);
  }
  p.line(x, y, name, colour, dashed);
}

void plot_histograms(const Analysis& A, const std::string& dir, std::vector<std::string>& files) {
  if (A.histograms.bins == 0) return;
  for (std::size_t i = 0; i < A.at.size(); ++i) {
    const PointResult& q = A.at[i];
    PlotAxis ax{"normal contact force F_n [N]"}, ay{"number of contacts [-]"};
    ax.log = true;
    ay.min = 0;
    ay.headroom = 0.25;
    SvgPlot p(A.R.name + ": point " + std::to_string(i + 1) + " (load step " + std::to_string(q.step) + ", σ_z = " +
                  fmt("%.4g", q.sigma_z * 1e-3) + " kPa), contacts without a bond (report Figs. 46–51)",
              ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    step_line(p, q.h_all, "all without a bond (the report's histogram): " + std::to_string(q.h_all.samples), "black");
    step_line(p, q.h_inter, "between clusters: " + std::to_string(q.h_inter.samples), "#1f77b4");
    step_line(p, q.h_intra, "cracks inside a cluster: " + std::to_string(q.h_intra.samples), "#d62728", true);
    step_line(p, q.h_magnitude, "all without a bond, |F| (normal and shear)", "#7f7f7f", true);
    const std::string name = "force_histogram_point_" + std::to_string(i + 1) + ".svg";
    p.write(dir + "/" + name);
    files.push_back(name);
  }
  {  // Fig. 52: all points, inter-cluster contacts
    PlotAxis ax{"contact force |F| [N]"}, ay{"share of contacts per bin [%]"};
    ax.log = true;
    ay.min = 0;
    ay.headroom = 0.25;
    SvgPlot p(A.R.name + ": force histograms between clusters at the points (report Fig. 52)", ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    for (std::size_t i = 0; i < A.at.size(); ++i) {
      LogHistogram h = A.at[i].h_inter;
      for (double& c : h.counts) c *= 100.0 / std::max<std::size_t>(1, h.samples);
      step_line(p, h, "point " + std::to_string(i + 1), kPalette[i % 8]);
    }
    p.write(dir + "/force_histograms.svg");
    files.push_back("force_histograms.svg");
  }
  {  // self-similarity: distribution functions of F / mode
    PlotAxis ax{"F / mode of its point [-]"}, ay{"cumulative share [%]"};
    ax.log = true;
    ay.min = 0, ay.max = 100;
    SvgPlot p(A.R.name + ": self-similarity, all contacts without a bond (max KS distance " + fmt("%.3f", A.histograms.ks_max) + ")",
              ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    for (std::size_t i = 0; i < A.at.size(); ++i) {
      std::vector<double> v = A.at[i].f_inter;
      v.insert(v.end(), A.at[i].f_intra.begin(), A.at[i].f_intra.end());
      if (v.empty()) continue;
      std::sort(v.begin(), v.end());
      std::vector<double> x, y;
      const std::size_t stride = std::max<std::size_t>(1, v.size() / 400);
      for (std::size_t k = 0; k < v.size(); k += stride) x.push_back(v[k] / A.at[i].h_all.mode), y.push_back(100.0 * (k + 1) / v.size());
      x.push_back(v.back() / A.at[i].h_all.mode), y.push_back(100.0);
      p.line(x, y, "point " + std::to_string(i + 1), kPalette[i % 8]);
    }
    p.write(dir + "/force_self_similarity.svg");
    files.push_back("force_self_similarity.svg");
  }
}

void plot_section(const Analysis& A, const std::string& path) {
  const Displacements& D = A.displacements;
  if (D.steps.size() < 2 || A.at.empty()) return;
  const long k = A.at.back().step;
  const std::size_t s = static_cast<std::size_t>(std::find(D.steps.begin(), D.steps.end(), k) - D.steps.begin());
  if (s >= D.steps.size()) return;
  const double L = A.R.side;
  PlotAxis ax{"x [mm]"}, ay{"z [mm]"};
  ax.min = 0, ax.max = L * 1e3;
  ay.min = 0;
  SvgPlot p(A.R.name + ": grain centroids in the section |y − L/2| < L/6, load step 0 → " + std::to_string(k), ax, ay);
  p.size(720, 720);
  std::vector<double> x0, z0, x1, z1;
  for (std::size_t g = 0; g < D.centroid[0].size(); ++g) {
    const Vec3 a = D.centroid[0][g], b = D.centroid[s][g];
    if (std::abs(a.y - 0.5 * L) >= L / 6) continue;
    p.line({a.x * 1e3, b.x * 1e3}, {a.z * 1e3, b.z * 1e3}, "", "#7f7f7f");
    x0.push_back(a.x * 1e3), z0.push_back(a.z * 1e3), x1.push_back(b.x * 1e3), z1.push_back(b.z * 1e3);
  }
  if (x0.empty()) return;
  p.scatter(x0, z0, "load step 0", "#1f77b4");
  p.scatter(x1, z1, "load step " + std::to_string(k), "#d62728");
  p.write(path);
}

std::string markdown(const Analysis& A) {
  const Results& R = A.R;
  std::string m = "# Oedometer analysis: " + R.name + "\n\nResults folder: `" + R.dir + "` (" + std::to_string(R.n) +
                  " records, " + std::to_string(R.load_steps()) + " load steps). Definitions: docs/oedometer.md \"Analysis\".\n\n";
  m += "## Phases\n\n";
  if (A.dilatancy.present)
    m += "- Dilatancy branch (§5.1): the core void ratio rises by " + fmt("%.4f", A.dilatancy.rise) + " up to record " +
         std::to_string(A.dilatancy.end) + " (σ_z = " + fmt("%.4g", A.dilatancy.sigma_z_end * 1e-3) + " kPa); left out of the fits.\n";
  else
    m += "- No dilatancy branch (the core void ratio never rises more than 0.5 % above its initial value before it falls).\n";
  const Compression& C = A.compression;
  if (C.available) {
    auto row = [&](const char* what, const BauerFit& f) {
      return std::string("| ") + what + " | " + fmt("%.4f", f.e0) + " ± " + fmt("%.4f", f.se_e0) + " | " + fmt("%.4g", f.hs * 1e-3) +
             " ± " + fmt("%.2g", f.se_hs * 1e-3) + " | " + fmt("%.4f", f.n) + " ± " + fmt("%.4f", f.se_n) + " | " +
             fmt("%.5f", f.r2) + " | " + fmt("%.4g", f.yield() * 1e-3) + " | " + fmt("%.4g", f.limiting() * 1e-3) + " |\n";
    };
    m += "- Bauer's law e = e0 exp(−(3p_s/h_s)^n) fitted to " + std::to_string(C.points) +
         " records with σ_z above the weight stress " + fmt("%.3g", R.weight_stress) + " Pa" +
         (C.note.empty() ? "" : " (" + C.note + ")") + ":\n\n| void ratio | e0 | h_s [kPa] | n | R² | yield 3p_s [kPa] | limiting 3p_s [kPa] |\n|---|---|---|---|---|---|---|\n";
    m += row("overall", C.overall) + row("core", C.core) + "\n";
    m += "- Clastic yield stress (largest curvature of e against ln 3p_s, u = (3p_s/h_s)^n = 0.382), overall e: σ_z = " +
         fmt("%.4g", C.yield_sigma_z * 1e-3) + " kPa; start of the limiting compression curve (u = 2.618): σ_z = " +
         fmt("%.4g", C.limiting_sigma_z * 1e-3) + " kPa (3p_s / (1 + 2 K0), Eq. 11).\n";
  } else {
    m += "- Bauer's law: not fitted (" + C.note + ").\n";
  }
  m += "\n## Lateral stresses (§5.5)\n\n";
  const Lateral& L = A.lateral;
  if (L.available) {
    m += "| fit | slope | intercept [kPa] | R² |\n|---|---|---|---|\n";
    m += "| σ_x on σ_z | " + fmt("%.4f", L.x.slope) + " | " + fmt("%.4g", L.x.intercept * 1e-3) + " | " + fmt("%.5f", L.x.r2) + " |\n";
    m += "| σ_y on σ_z | " + fmt("%.4f", L.y.slope) + " | " + fmt("%.4g", L.y.intercept * 1e-3) + " | " + fmt("%.5f", L.y.r2) + " |\n";
    m += "| (σ_x + σ_y)/2 on σ_z: **K0** | **" + fmt("%.4f", L.k0) + "** | " + fmt("%.4g", L.mean.intercept * 1e-3) + " | " +
         fmt("%.5f", L.mean.r2) + " |\n";
    m += "| σ_y on σ_x | " + fmt("%.4f", L.y_on_x.slope) + " | " + fmt("%.4g", L.y_on_x.intercept * 1e-3) + " | " + fmt("%.5f", L.y_on_x.r2) + " |\n\n";
    if (L.bilinear)
      m += "Bilinear fit of (σ_x + σ_y)/2: kink at σ_z = " + fmt("%.4g", L.kink.x_kink * 1e-6) + " MPa, slopes " +
           fmt("%.4f", L.kink.slope_below) + " below and " + fmt("%.4f", L.kink.slope_above) + " above (R² " + fmt("%.5f", L.kink.r2) +
           "). Report: K0 = 0.42 dense / 0.46 loose, kink near 70 MPa.\n\n";
    if (!L.by_end_stress.empty()) {
      m += "K0 of the records up to the first time σ_z reaches σ_z,max (a run stopped there; the slope leans on the highest "
           "stresses, so K0 of runs ending at different stresses differ — docs/oedometer.md):\n\n| σ_z,max [MPa] |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.4g", r.sigma_z_max * 1e-6) + " |";
      m += " " + fmt("%.4g", L.sigma_z_max * 1e-6) + " (all) |\n|---|";
      for (std::size_t k = 0; k <= L.by_end_stress.size(); ++k) m += "---|";
      m += "\n| K0 |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.3f", r.fit.slope) + " |";
      m += " " + fmt("%.3f", L.k0) + " |\n| R² |";
      for (const auto& r : L.by_end_stress) m += " " + fmt("%.4f", r.fit.r2) + " |";
      m += " " + fmt("%.4f", L.mean.r2) + " |\n\n";
    }
    m += "Mean |σ_x − σ_y| / ((σ_x + σ_y)/2) over the records above 1 % of the largest σ_z: " + fmt("%.4f", L.mean_relative_difference) +
         ". Median 3p_s / σ_z = " + fmt("%.4f", L.ps_ratio_median) + " against 1 + 2 K0 = " + fmt("%.4f", 1 + 2 * L.k0) + " (Eq. 11).\n";
  } else {
    m += "Not enough records with σ_z > 0.\n";
  }
  m += "\n## Characteristic points (Tables 15–16)\n\nChosen " + A.points.method + ".\n\n";
  m += "| point | load step | σ_z [kPa] | core e | e | broken bonds [%] | contacts without a bond | between clusters | inside a cluster (cracks) | mode, all [N] | mode, between [N] | grains (clusters) | A | B |\n";
  m += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto prow = [&](const std::string& name, const PointResult& q) {
    return "| " + name + " | " + std::to_string(q.step) + " | " + fmt("%.4g", q.sigma_z * 1e-3) + " | " + fmt("%.3f", q.e_core) + " | " +
           fmt("%.3f", q.e) + " | " + fmt("%.3g", 100 * q.broken) + " | " + std::to_string(q.f_inter.size() + q.f_intra.size()) + " | " +
           std::to_string(q.f_inter.size()) + " | " + std::to_string(q.f_intra.size()) + " | " + fmt("%.3g", q.h_all.mode) + " | " +
           fmt("%.3g", q.h_inter.mode) + " | " + std::to_string(q.clusters) + " | " + fmt("%.3f", q.entropy_eq9.A) + " | " +
           fmt("%.3f", q.entropy_eq9.B) + " |\n";
  };
  m += prow("initial", A.initial);
  for (std::size_t i = 0; i < A.at.size(); ++i) m += prow(std::to_string(i + 1), A.at[i]);
  m += "\nLimiting GSD (single micrograins): A = " + fmt("%.3f", A.limiting_entropy.A) + ", B = " + fmt("%.3f", A.limiting_entropy.B) +
       ". Report Table 15 (dense, reference grains): load steps 2/6/15/41/62/69, σ_z 27 / 112 / 1 286 / 3 733 / 10 304 / 40 412 kPa, "
       "core e 2.05 / 2.03 / 1.80 / 1.36 / 0.87 / 0.72, broken 0.014 / 0.077 / 1.35 / 18.5 / 48.4 / 80.3 %, contacts 567 / 720 / 1 811 / "
       "5 582 / 21 057 / 48 630, mode 0.02 / 0.65 / 5 / 3.5 / 4 / 10 N; Table 16 grains 285 / 313 / 775 / 5 007 / 11 610 / 19 179.\n";
  m += "\n## Self-similarity of the force distributions\n\nLargest Kolmogorov–Smirnov distance between the distributions of F / mode "
       "of two points: " + fmt("%.3f", A.histograms.ks_max) + " (all contacts without a bond), " + fmt("%.3f", A.histograms.ks_max_inter) +
       " (between clusters only). 0 = identical shapes; for two samples of n contacts each, distances above about 1.36 sqrt(2/n) "
       "reject equal shapes at 5 %.\n";
  m += "\n## Files\n\nPlots (SVG): compression_sigma_z, compression_3ps, delta_sigma_z, pressures_time, top_contacts_time, "
       "top_contacts_stress, energies, lateral_stresses, gsd_eq9, gsd_principal, grading_entropy, force_histogram_point_N, "
       "force_histograms, force_self_similarity, displacement_section. Numbers: summary.json; arrays: report.h5; "
       "ParaView: displacement.pvd (grain centroids with their displacement per load step).\n";
  return m;
}

void write_fit(JsonWriter& j, const char* key, const BauerFit& f) {
  j.begin_object(key).value("e0", f.e0).value("hs_Pa", f.hs).value("n", f.n).value("se_e0", f.se_e0).value("se_hs_Pa", f.se_hs);
  j.value("se_n", f.se_n).value("r2", f.r2).value("converged", f.converged).value("yield_3ps_Pa", f.yield());
  j.value("limiting_3ps_Pa", f.limiting()).end_object();
}

std::string summary_json(const Analysis& A) {
  JsonWriter j;
  j.begin_object().value("crushlab_version", build_info().version).value("results", A.R.dir).value("case", A.R.name);
  write_build(j);
  j.value("records", static_cast<long>(A.R.n)).value("load_steps", A.R.load_steps());
  j.begin_object("dilatancy_branch").value("present", A.dilatancy.present).value("end_record", static_cast<long>(A.dilatancy.end));
  j.value("rise", A.dilatancy.rise).value("sigma_z_end_Pa", A.dilatancy.sigma_z_end).end_object();
  j.begin_object("lateral_stresses").value("available", A.lateral.available);
  if (A.lateral.available) {
    const Lateral& L = A.lateral;
    j.value("K0", L.k0).value("K0_r2", L.mean.r2).value("slope_x", L.x.slope).value("slope_y", L.y.slope).value("r2_x", L.x.r2);
    j.value("r2_y", L.y.r2).value("intercept_Pa", L.mean.intercept).value("slope_y_on_x", L.y_on_x.slope);
    j.value("mean_relative_difference_x_y", L.mean_relative_difference).value("median_3ps_over_sigma_z", L.ps_ratio_median);
    j.begin_array("K0_by_end_stress");
    for (const auto& r : L.by_end_stress)
      j.begin_object().value("sigma_z_max_Pa", r.sigma_z_max).value("K0", r.fit.slope).value("r2", r.fit.r2)
          .value("records", static_cast<long>(r.fit.n)).end_object();
    j.end_array();
    if (L.bilinear)
      j.begin_object("bilinear").value("kink_sigma_z_Pa", L.kink.x_kink).value("slope_below", L.kink.slope_below)
          .value("slope_above", L.kink.slope_above).value("r2", L.kink.r2).end_object();
  }
  j.end_object();
  j.begin_object("bauer").value("available", A.compression.available).value("records_fitted", static_cast<long>(A.compression.points));
  j.value("weight_stress_Pa", A.R.weight_stress);
  if (A.compression.available) {
    write_fit(j, "overall", A.compression.overall);
    write_fit(j, "core", A.compression.core);
    j.value("clastic_yield_sigma_z_Pa", A.compression.yield_sigma_z).value("limiting_curve_sigma_z_Pa", A.compression.limiting_sigma_z);
  }
  j.value("note", A.compression.note).end_object();
  j.value("points_method", A.points.method);
  auto point = [&](const std::string& key, const PointResult& q) {
    j.begin_object(key).value("load_step", q.step).value("sigma_z_Pa", q.sigma_z).value("core_void_ratio", q.e_core);
    j.value("void_ratio", q.e).value("broken_ratio", q.broken).value("micrograins", static_cast<long>(q.micrograins));
    j.value("clusters", static_cast<long>(q.clusters)).value("bonded_contacts", static_cast<long>(q.bonded_contacts));
    j.value("contacts_without_bond", static_cast<long>(q.f_inter.size() + q.f_intra.size()));
    j.value("contacts_between_clusters", static_cast<long>(q.f_inter.size())).value("contacts_inside_clusters", static_cast<long>(q.f_intra.size()));
    j.value("mode_all_N", q.h_all.mode).value("mode_between_N", q.h_inter.mode).value("mode_inside_N", q.h_intra.mode);
    j.value("entropy_A_eq9", q.entropy_eq9.A).value("entropy_B_eq9", q.entropy_eq9.B);
    j.value("entropy_A_principal", q.entropy_principal.A).value("entropy_B_principal", q.entropy_principal.B).end_object();
  };
  point("initial", A.initial);
  j.begin_array("points");
  for (const auto& q : A.at) point("", q);
  j.end_array();
  j.begin_object("limiting_gsd").value("entropy_A", A.limiting_entropy.A).value("entropy_B", A.limiting_entropy.B).end_object();
  j.begin_object("self_similarity").value("ks_max_all", A.histograms.ks_max).value("ks_max_between", A.histograms.ks_max_inter);
  j.value("histogram_lo_N", A.histograms.lo).value("histogram_hi_N", A.histograms.hi).value("histogram_bins", A.histograms.bins).end_object();
  j.end_object();
  return j.str();
}

void write_arrays(const Analysis& A, const std::string& path) {
  Hdf5File h5(path);
  write_build(h5);
  h5.attribute("/", "results", A.R.dir);
  auto point = [&](const std::string& g, const PointResult& q) {
    h5.write(g + "/gsd_eq9/size", q.gsd_eq9.size, 1, "m");
    h5.write(g + "/gsd_eq9/passing", q.gsd_eq9.passing_percent, 1, "%");
    h5.write(g + "/gsd_principal/size", q.gsd_principal.size, 1, "m");
    h5.write(g + "/gsd_principal/passing", q.gsd_principal.passing_percent, 1, "%");
    h5.write(g + "/clusters/size_eq9", q.sizes.eq9, 1, "m");
    h5.write(g + "/clusters/size_principal", q.sizes.principal, 1, "m");
    h5.write(g + "/clusters/volume", q.sizes.volume, 1, "m^3");
    h5.write(g + "/forces/between_clusters", q.f_inter, 1, "N");
    h5.write(g + "/forces/inside_clusters", q.f_intra, 1, "N");
    h5.write(g + "/forces/magnitude", q.f_magnitude, 1, "N");
    if (!q.h_all.edges.empty()) {
      h5.write(g + "/histogram/edges", q.h_all.edges, 1, "N");
      h5.write(g + "/histogram/all", q.h_all.counts, 1, "-");
      h5.write(g + "/histogram/between_clusters", q.h_inter.counts, 1, "-");
      h5.write(g + "/histogram/inside_clusters", q.h_intra.counts, 1, "-");
      if (!q.h_magnitude.counts.empty()) h5.write(g + "/histogram/all_magnitude", q.h_magnitude.counts, 1, "-");
    }
    h5.attribute(g, "load_step", std::to_string(q.step));
  };
  point("/initial", A.initial);
  for (std::size_t i = 0; i < A.at.size(); ++i) point("/point_" + std::to_string(i + 1), A.at[i]);
  h5.write("/limiting_gsd/size", A.limiting.size, 1, "m");
  h5.write("/limiting_gsd/passing", A.limiting.passing_percent, 1, "%");
  const Displacements& D = A.displacements;
  std::vector<std::int64_t> steps(D.steps.begin(), D.steps.end());
  h5.write("/displacement/load_steps", steps);
  std::vector<Vec3> flat;
  for (const auto& c : D.centroid) flat.insert(flat.end(), c.begin(), c.end());
  h5.write("/displacement/centroid", flat, "m");  // rows: load step major, grain minor
  h5.close();
}

void write_displacement_vtp(const Analysis& A, const std::string& dir, std::vector<std::string>& files) {
  const Displacements& D = A.displacements;
  if (D.steps.empty()) return;
  fs::create_directories(dir + "/displacement");
  std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (std::size_t s = 0; s < D.steps.size(); ++s) {
    std::vector<Vec3> u;
    for (std::size_t g = 0; g < D.centroid[s].size(); ++g) u.push_back(D.centroid[s][g] - D.centroid[0][g]);
    const std::string name = "displacement/grains_" + step_file(D.steps[s]).substr(5) + ".vtp";
    write_points_vtp(dir + "/" + name, D.centroid[s], {{"radius", D.grain_radius, {}}, {"displacement", {}, u}});
    pvd += "<DataSet timestep=\"" + std::to_string(D.steps[s]) + "\" file=\"" + name + "\"/>\n";
  }
  pvd += "</Collection>\n</VTKFile>\n";
  write_text_file(dir + "/displacement.pvd", pvd);
  files.push_back("displacement.pvd");
}

// A whole PNG file: the signature first and the IEND chunk last (a cut or empty file is not).
bool complete_png(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string head(8, '\0'), tail(12, '\0');
  if (!f.read(&head[0], 8) || head != "\x89PNG\r\n\x1a\n") return false;
  f.seekg(-12, std::ios::end);
  return f.read(&tail[0], 12) && tail.substr(4) == std::string("IEND\xae\x42\x60\x82", 8);
}

// PNG copies when librsvg's converter is installed (Debian: librsvg2-bin). A converter that
// refuses an SVG (no PNG) is a warning; a PNG left empty or cut (a full disk) is an OutputError:
// the report is not written (issue 30: it exited 0 over such files).
void convert_to_png(const std::string& dir, const std::vector<std::string>& files) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) return;
  for (const auto& f : files)
    if (f.size() > 4 && f.substr(f.size() - 4) == ".svg") {
      const std::string svg = dir + "/" + f, png = svg.substr(0, svg.size() - 4) + ".png";
      const std::string cmd = "rsvg-convert -o '" + png + "' '" + svg + "' > /dev/null 2>&1";
      const bool ok = std::system(cmd.c_str()) == 0;
      if (!ok && !fs::exists(png)) {
        std::fprintf(stderr, "warning: rsvg-convert failed on %s (the SVG is kept)\n", svg.c_str());
        continue;
      }
      if (!ok || !complete_png(png))
        throw OutputError(png + ": rsvg-convert left it " + (fs::exists(png) && fs::file_size(png) == 0 ? "empty" : "incomplete") +
                          " (disk full?)");
    }
}

void write_report(const Analysis& A, const std::string& out, bool overwrite) {
  write_results_folder(out, overwrite, [&](const std::string& tmp) {
    std::vector<std::string> files;
    plot_compression(A, tmp + "/compression_sigma_z.svg", false);
    plot_compression(A, tmp + "/compression_3ps.svg", true);
    files.push_back("compression_sigma_z.svg"), files.push_back("compression_3ps.svg");
    plot_records(A, tmp, files);
    if (A.lateral.available) plot_lateral(A, tmp + "/lateral_stresses.svg"), files.push_back("lateral_stresses.svg");
    plot_gsd(A, tmp + "/gsd_eq9.svg", false);
    plot_gsd(A, tmp + "/gsd_principal.svg", true);
    plot_entropy(A, tmp + "/grading_entropy.svg");
    files.push_back("gsd_eq9.svg"), files.push_back("gsd_principal.svg"), files.push_back("grading_entropy.svg");
    plot_histograms(A, tmp, files);
    plot_section(A, tmp + "/displacement_section.svg");
    if (fs::exists(tmp + "/displacement_section.svg")) files.push_back("displacement_section.svg");
    write_displacement_vtp(A, tmp, files);
    write_arrays(A, tmp + "/report.h5");
    write_text_file(tmp + "/report.md", markdown(A));
    write_text_file(tmp + "/summary.json", summary_json(A));
    convert_to_png(tmp, files);
  });
}

}  // namespace

std::string run_oedometer_report(const OedometerReportOptions& o) {
  const std::string out = o.output_dir.empty() ? o.results_dir + "/report" : o.output_dir;
  if (!o.steps.empty() && !o.stresses.empty())
    throw CaseError("command line: give the points either by load step (--points) or by stress (--points-stress), not both");
  if (o.histogram_bins_per_decade < 1 || o.histogram_bins_per_decade > 100)
    throw CaseError("command line: histogram bins per decade must be in [1, 100]");
  check_results_folder(out, o.overwrite);
  check_output_location(out, "report folder");
  Analysis A;
  A.R = read_results(o.results_dir);
  A.dilatancy = find_dilatancy_branch(A.R);
  A.lateral = fit_lateral_stresses(A.R, A.dilatancy);
  A.compression = fit_compression_law(A.R, A.dilatancy, A.lateral);
  A.points = choose_points(A.R, o, A.compression, A.lateral);
  A.initial = analyse_point(A.R, 0);
  for (long k : A.points.steps) A.at.push_back(analyse_point(A.R, k));
  A.limiting = limiting_gsd(A.R, &A.limiting_entropy);
  A.histograms = compare_histograms(A.at, o.histogram_bins_per_decade, A.initial);
  if (A.histograms.bins > 0) {  // the initial state on the same bins
    std::vector<double> all = A.initial.f_inter;
    all.insert(all.end(), A.initial.f_intra.begin(), A.initial.f_intra.end());
    A.initial.h_all = log_histogram(all, A.histograms.lo, A.histograms.hi, A.histograms.bins);
    A.initial.h_inter = log_histogram(A.initial.f_inter, A.histograms.lo, A.histograms.hi, A.histograms.bins);
    A.initial.h_intra = log_histogram(A.initial.f_intra, A.histograms.lo, A.histograms.hi, A.histograms.bins);
  }
  A.displacements = displacement_field(A.R);
  write_report(A, out, o.overwrite);
  std::printf("oedometer report of %s: %zu points (load steps", A.R.dir.c_str(), A.at.size());
  for (long k : A.points.steps) std::printf(" %ld", k);
  std::printf("), K0 = %s, clastic yield sigma_z = %s kPa\n", A.lateral.available ? fmt("%.3f", A.lateral.k0).c_str() : "n/a",
              A.compression.available && std::isfinite(A.compression.yield_sigma_z) ? fmt("%.4g", A.compression.yield_sigma_z * 1e-3).c_str() : "n/a");
  std::printf("report: %s/{report.md, summary.json, report.h5, *.svg, displacement.pvd}\n", out.c_str());
  return out;
}

}  // namespace crushlab
