#include "oedometer/oedometer_plots.hpp"

#include <algorithm>
#include <cmath>

#include "io/svg_plot.hpp"

namespace crushlab {
using namespace oedometer_column;
namespace {

const char* const kPalette[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};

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

struct Curve {
  const std::vector<double>& y;
  const char* name;
  const char* colour;
};

// Two curves over one x, the y axis with 20 % headroom, the legend top left (more may be added).
SvgPlot two_curves(const std::string& title, const PlotAxis& ax, const char* y_label, const std::vector<double>& x,
                   const Curve& a, const Curve& b) {
  PlotAxis ay{y_label};
  ay.headroom = 0.2;
  SvgPlot p(title, ax, ay);
  p.legend_position(LegendPosition::kTopLeft);
  p.line(x, a.y, a.name, a.colour);
  p.line(x, b.y, b.name, b.colour);
  return p;
}

}  // namespace

void plot_compression_curves(const OedometerRecords& r, const std::string& name, const std::string& path) {
  std::vector<double> sz, e, ec, br;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (!(r.col[kSigmaZ][k] > 0)) continue;  // a log axis
    sz.push_back(r.col[kSigmaZ][k] * 1e-3);
    e.push_back(r.col[kVoidRatio][k]);
    ec.push_back(r.col[kCoreVoidRatio][k]);
    br.push_back(100 * (r.col[kBrokenTension][k] + r.col[kBrokenShear][k]));
  }
  if (sz.size() < 2) return;
  PlotAxis x{"vertical stress σ_z [kPa]"}, y{"void ratio e [-]"}, y2{"broken bonds [% of initial bonds]"};
  x.log = true;
  y2.min = 0.0;
  y.headroom = 0.3;
  y2.headroom = 0.3;
  SvgPlot p(name + ": compression curves (report Fig. 36)", x, y);
  p.second_y_axis(y2).legend_position(LegendPosition::kTopRight);
  p.line(sz, e, "overall void ratio", "black");
  p.line(sz, ec, "core void ratio", "#1f77b4");
  p.line(sz, br, "broken bonds (right axis)", "#d62728", false, true);
  p.write(path);
}


void plot_compression(const OedometerAnalysis& A, const std::string& path, bool three_ps) {
  const OedometerResults& R = A.R;
  const auto &sz = R.col(kSigmaZ), &sx = R.col(kSigmaX), &sy = R.col(kSigmaY);
  std::vector<double> x, e, ec, br, xd, ed, ecd;
  for (std::size_t k = 0; k < R.n; ++k) {
    const double p = three_ps ? sx[k] + sy[k] + sz[k] : sz[k];
    if (!(sz[k] > 0) || !(p > 0)) continue;
    const bool branch = k < A.dilatancy.end;
    (branch ? xd : x).push_back(p * 1e-3);
    (branch ? ed : e).push_back(R.col(kVoidRatio)[k]);
    (branch ? ecd : ec).push_back(R.col(kCoreVoidRatio)[k]);
    if (!branch) br.push_back(100 * (R.col(kBrokenTension)[k] + R.col(kBrokenShear)[k]));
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
      if (R.steps.sigma_z[s - 1] > 0) sx_.push_back(R.steps.sigma_z[s - 1] * 1e-3), se_.push_back(R.steps.void_ratio[s - 1]);
    if (!sx_.empty()) p.scatter(sx_, se_, "end of each load step (overall e)", "black");
  }
  std::vector<double> px, pe;
  for (const auto& q : A.at)
    if (q.sigma_z > 0) px.push_back(q.sigma_z * 1e-3 * (three_ps ? 1 + 2 * A.lateral.k0 : 1.0)), pe.push_back(q.e_core);
  if (!px.empty() && (!three_ps || A.lateral.available)) p.scatter(px, pe, "points 1–" + std::to_string(px.size()) + " (core e)", "#2ca02c");
  p.write(path);
}

void plot_records(const OedometerAnalysis& A, const std::string& dir, std::vector<std::string>& files) {
  const OedometerResults& R = A.R;
  const auto &t = R.col(kTime), &sz = R.col(kSigmaZ);
  {  // Fig. 39
    std::vector<double> x, y;
    for (std::size_t k = 0; k < R.n; ++k)
      if (sz[k] > 0) x.push_back(sz[k] * 1e-3), y.push_back(R.col(kDeltaSigmaZ)[k] / sz[k]);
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
      x.push_back(t[k]), top.push_back(R.col(kSigmaTop)[k] * 1e-3), bottom.push_back(R.col(kSigmaBottom)[k] * 1e-3);
    two_curves(R.name + ": platen and base pressures (report Figs. 41–42)", PlotAxis{"time t [s]"}, "pressure [kPa]", x,
               {top, "top platen", "#d62728"}, {bottom, "base", "#1f77b4"})
        .write(dir + "/pressures_time.svg");
    files.push_back("pressures_time.svg");
  }
  {  // Figs. 37–38, 43
    std::vector<double> x, c, ec;
    for (std::size_t k = 0; k < R.n; ++k)
      x.push_back(t[k]), c.push_back(R.col(kTopContacts)[k]), ec.push_back(R.col(kCoreVoidRatio)[k]);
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
      if (sz[k] > 0) xs.push_back(sz[k] * 1e-3), cs.push_back(R.col(kTopContacts)[k]);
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
    const double h0 = R.col(kHeight)[0];
    std::vector<double> eps;
    for (double h : R.col(kHeight)) eps.push_back(100 * (1 - h / h0));
    PlotAxis ax{"axial strain ε = 1 − h/h0 [%]"}, ay{"energy [mJ]"};
    ay.headroom = 0.3;
    SvgPlot p(R.name + ": energy ledger", ax, ay);
    p.legend_position(LegendPosition::kTopLeft);
    const std::pair<Column, const char*> terms[] = {
        {kWorkTop, "work of the platen"}, {kStrainContacts, "strain, contacts"},
        {kStrainBonds, "strain, bonds"},          {kReleasedBonds, "released by broken bonds"},
        {kDissipatedLocal, "local damping"},     {kDissipatedViscous, "viscous damping"},
        {kDissipatedSlip, "friction slip"},      {kKinetic, "kinetic"}};
    for (const auto& [c, label] : terms) {
      std::vector<double> y;
      for (double v : R.col(c)) y.push_back(v * 1e3);
      p.line(eps, y, label);
    }
    p.write(dir + "/energies.svg");
    files.push_back("energies.svg");
  }
}

void plot_lateral(const OedometerAnalysis& A, const std::string& path) {
  const OedometerResults& R = A.R;
  std::vector<double> z, x, y;
  for (std::size_t k = A.dilatancy.end; k < R.n; ++k)
    if (R.col(kSigmaZ)[k] > 0)
      z.push_back(R.col(kSigmaZ)[k] * 1e-3), x.push_back(R.col(kSigmaX)[k] * 1e-3), y.push_back(R.col(kSigmaY)[k] * 1e-3);
  SvgPlot p = two_curves(R.name + ": lateral stresses (report Figs. 60–61, Eq. 10)", PlotAxis{"vertical stress σ_z [kPa]"},
                         "lateral stress [kPa]", z, {x, "σ_x", "#1f77b4"}, {y, "σ_y", "#2ca02c"});
  const double zmax = *std::max_element(z.begin(), z.end());
  const LateralStresses& L = A.lateral;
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

void plot_gsd(const OedometerAnalysis& A, const std::string& path, bool principal) {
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

void plot_entropy(const OedometerAnalysis& A, const std::string& path) {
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

void plot_histograms(const OedometerAnalysis& A, const std::string& dir, std::vector<std::string>& files) {
  if (A.histograms.bins == 0) return;
  for (std::size_t i = 0; i < A.at.size(); ++i) {
    const PointAnalysis& q = A.at[i];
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

void plot_section(const OedometerAnalysis& A, const std::string& path) {
  const DisplacementField& D = A.displacements;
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

}  // namespace crushlab
