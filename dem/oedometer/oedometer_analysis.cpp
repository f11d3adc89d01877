#include "oedometer/oedometer_analysis.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/case_error.hpp"
#include "io/hdf5_file.hpp"
#include "oedometer/oedometer_report.hpp"

namespace crushlab {
namespace fs = std::filesystem;
using namespace oedometer_column;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// --- step 1: the records, the load steps, the snapshots ------------------------------------------
bool OedometerResults::has_snapshot(long k) const {
  return std::binary_search(snapshots.begin(), snapshots.end(), k);
}

void require_results_folder(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw CaseError(dir + (fs::exists(dir) ? ": is a file, not a folder" : ": no such folder") +
                    " (expected the results folder of crushlab oedometer)");
}

OedometerResults read_results(const std::string& dir) {
  OedometerResults R;
  R.dir = dir;
  R.h5 = dir + "/records.h5";
  require_results_folder(dir);
  if (!fs::exists(R.h5)) throw CaseError(R.h5 + ": missing (is " + dir + " the results folder of crushlab oedometer?)");
  Hdf5Reader in(R.h5);
  R.rec = read_records(in, R.h5);
  R.n = R.rec.size();
  R.steps = read_load_steps(in, R.h5);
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
  R.weight_stress = R.density * R.gravity * R.col(kHeight)[0] / (1 + R.col(kVoidRatio)[0]);
  for (long k = 0; k <= R.load_steps(); ++k)
    if (fs::exists(R.snapshot(k))) R.snapshots.push_back(k);
  if (R.snapshots.empty() || R.snapshots.front() != 0)
    throw CaseError(dir + "/snapshots/" + oedometer_step_name(0) + ".h5: missing (the specimen before loading)");
  return R;
}

// --- step 2: the dilatancy branch -----------------------------------------------------------------
DilatancyBranch find_dilatancy_branch(const OedometerResults& R) {
  const auto& ec = R.col(kCoreVoidRatio);
  const double e0 = ec[0];
  std::size_t top = 0;
  for (std::size_t k = 0; k < R.n && ec[k] >= 0.99 * e0; ++k)
    if (ec[k] > ec[top]) top = k;
  DilatancyBranch d;
  d.rise = ec[top] - e0;
  d.present = d.rise > 0.005 * e0;
  d.end = d.present ? top : 0;
  d.sigma_z_end = R.col(kSigmaZ)[d.end];
  return d;
}

// --- step 3: lateral stresses (Eq. 10, 11) ---------------------------------------------------------
LateralStresses fit_lateral_stresses(const OedometerResults& R, const DilatancyBranch& d) {
  const auto &sz = R.col(kSigmaZ), &sx = R.col(kSigmaX), &sy = R.col(kSigmaY);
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
  LateralStresses L;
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
CompressionLaw fit_compression_law(const OedometerResults& R, const DilatancyBranch& d, const LateralStresses& L) {
  const auto &sz = R.col(kSigmaZ), &sx = R.col(kSigmaX), &sy = R.col(kSigmaY);
  const auto &ev = R.col(kVoidRatio), &evc = R.col(kCoreVoidRatio);
  std::vector<double> p, e, ec;
  for (std::size_t k = d.end; k < R.n; ++k) {
    const double ps3 = sx[k] + sy[k] + sz[k];
    if (!(sz[k] >= R.weight_stress) || !(ps3 > 0) || !(ev[k] > 0) || !(evc[k] > 0)) continue;
    p.push_back(ps3), e.push_back(ev[k]), ec.push_back(evc[k]);
  }
  CompressionLaw C;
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
long nearest_step_in_lg(const OedometerResults& R, double sigma_z) {
  long best = -1;
  double dist = 1e300;
  for (long k : R.snapshots) {
    if (k == 0 || !(R.steps.sigma_z[k - 1] > 0)) continue;
    const double d = std::abs(std::log(R.steps.sigma_z[k - 1] / sigma_z));
    if (d < dist) dist = d, best = k;
  }
  return best;
}

namespace {
// The smallest and largest positive sigma_z at the end of the load steps k with use(k) ({0, 0}: none).
template <class Use>
std::pair<double, double> step_sigma_z_range(const OedometerResults& R, Use use) {
  double lo = 0, hi = 0;
  for (long k = 1; k <= R.load_steps(); ++k) {
    const double s = R.steps.sigma_z[k - 1];
    if (use(k) && s > 0) hi = std::max(hi, s), lo = lo > 0 ? std::min(lo, s) : s;
  }
  return {lo, hi};
}
}  // namespace

CharacteristicPoints choose_points(const OedometerResults& R, const OedometerReportOptions& o, const CompressionLaw& C,
                                   const LateralStresses& L) {
  CharacteristicPoints P;
  const long last = R.load_steps();
  if (!o.steps.empty()) {
    for (long k : o.steps) {
      if (k < 0 || k > last)
        throw CaseError("command line: --points: load step " + std::to_string(k) + " outside 0.." + std::to_string(last) +
                        " (the load steps of " + R.dir + ")");
      if (!R.has_snapshot(k)) throw CaseError(R.snapshot(k) + ": missing (the snapshot of --points " + std::to_string(k) + ")");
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
                        " Pa fall on the same load step " + std::to_string(k) + " (sigma_z " + fmt("%g", R.steps.sigma_z[k - 1]) +
                        " Pa): give one of them");
      }
      P.steps.push_back(k);
      given.push_back(s);
    }
    if (o.stresses.empty() && last > 0 && R.has_snapshot(last)) P.steps.push_back(last);
  }
  std::sort(P.steps.begin(), P.steps.end());
  P.steps.erase(std::unique(P.steps.begin(), P.steps.end()), P.steps.end());
  return P;
}

// --- step 6: one point ------------------------------------------------------------------------------
namespace {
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
}  // namespace

OedometerSnapshot read_snapshot(const std::string& path, bool contacts) {
  Hdf5Reader in(path);
  OedometerSnapshot s;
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

PointAnalysis analyse_snapshot(const OedometerSnapshot& s) {
  PointAnalysis p;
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

PointAnalysis analyse_point(const OedometerResults& R, long k) {
  PointAnalysis p = analyse_snapshot(read_snapshot(R.snapshot(k), true));
  p.step = k;
  if (k == 0) {
    p.sigma_z = R.col(kSigmaZ)[0], p.e = R.col(kVoidRatio)[0], p.e_core = R.col(kCoreVoidRatio)[0];
    p.broken = R.col(kBrokenTension)[0] + R.col(kBrokenShear)[0];
  } else {
    p.sigma_z = R.steps.sigma_z[k - 1], p.e = R.steps.void_ratio[k - 1], p.e_core = R.steps.core_void_ratio[k - 1];
    p.broken = R.steps.broken_ratio[k - 1];
  }
  return p;
}

GradingCurve limiting_gsd(const OedometerSnapshot& s, GradingEntropy* entropy) {
  std::vector<double> d, v;
  for (double r : s.r) d.push_back(2 * r), v.push_back(4.0 / 3.0 * M_PI * r * r * r);
  *entropy = grading_entropy(d, v);
  return mass_passing(d, v);
}

GradingCurve limiting_gsd(const OedometerResults& R, GradingEntropy* entropy) {
  return limiting_gsd(read_snapshot(R.snapshot(0), false), entropy);
}

// --- step 7: self-similarity of the force distributions ------------------------------------------------
ForceHistograms compare_histograms(std::vector<PointAnalysis>& pts, int per_decade, const PointAnalysis& initial) {
  ForceHistograms H;
  double lo = 1e300, hi = 0;
  for (const PointAnalysis* p : {&initial})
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
std::vector<Vec3> grain_centroids(const OedometerSnapshot& s, const std::string& file, std::vector<double>* volume) {
  std::int64_t grains = 0;
  for (auto g : s.grain) grains = std::max(grains, g + 1);
  std::vector<Vec3> c(grains, Vec3{0, 0, 0});
  std::vector<double>& v = *volume;
  v.assign(grains, 0.0);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (s.grain[i] < 0) throw CaseError(file + ": /particles/grain holds a negative grain index");
    const double w = 4.0 / 3.0 * M_PI * s.r[i] * s.r[i] * s.r[i];
    c[s.grain[i]] += s.x[i] * w;
    v[s.grain[i]] += w;
  }
  for (std::int64_t g = 0; g < grains; ++g) c[g] = c[g] / v[g];
  return c;
}

DisplacementField displacement_field(const OedometerResults& R) {
  DisplacementField D;
  for (long k : R.snapshots) {
    std::vector<double> v;
    std::vector<Vec3> c = grain_centroids(read_snapshot(R.snapshot(k), false), R.snapshot(k), &v);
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

}  // namespace crushlab
