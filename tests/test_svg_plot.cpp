// SvgPlot and the crush plots: structural checks of what can go wrong in a plot file.
//   - the SVG is well formed (one root, every tag closed in order, quoted attributes, escaped text);
//   - every data point is emitted (circles per scatter point, coordinate pairs per polyline);
//   - the ticks cover the data range and every point lies inside the plot area;
//   - non-finite values, non-positive values on log axes and length mismatches are rejected
//     with std::invalid_argument naming the series and index;
//   - write() leaves no temporary file and never a partial target.
// The crush-plot helpers are run on synthetic data (a Weibull sample with the report's 4 mm
// reference parameters, a crafted force–strain curve). With CRUSHLAB_DOC_IMG=<dir> in the
// environment they write their pictures there (how docs/img/crush_*.svg were made).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "cli_test_helpers.hpp"
#include "crush/crush_plots.hpp"
#include "io/svg_plot.hpp"

namespace crushlab {
namespace {

namespace fs = std::filesystem;

// A small XML well-formedness check: tags nest and close in order, attribute quotes pair up,
// '&' only starts an entity, one <svg> root; returns "" or what is wrong.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> stack;
  int roots = 0;
  std::size_t i = 0;
  if (s.compare(0, 5, "<?xml") != 0) return "no XML declaration";
  while ((i = s.find_first_of("<&", i)) != std::string::npos) {
    if (s[i] == '&') {
      const std::size_t e = s.find(';', i);
      if (e == std::string::npos || e - i > 6) return "bare & at " + std::to_string(i);
      const std::string ent = s.substr(i, e - i + 1);
      if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;") return "unknown entity " + ent;
      i = e;
      continue;
    }
    const std::size_t j = s.find('>', i);
    if (j == std::string::npos) return "unterminated tag at " + std::to_string(i);
    const std::string tag = s.substr(i + 1, j - i - 1);
    if (tag.find('<') != std::string::npos) return "'<' inside a tag at " + std::to_string(i);
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag[0] == '?') {
      // declaration
    } else if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return "unexpected </" + tag.substr(1) + ">";
      stack.pop_back();
    } else {
      const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
      if (stack.empty()) ++roots;
      if (stack.empty() && name != "svg") return "root element <" + name + ">";
      if (tag.back() != '/') stack.push_back(name);
    }
    i = j;
  }
  if (!stack.empty()) return "<" + stack.back() + "> not closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

std::vector<double> attribute_values(const std::string& s, const std::string& cls) {
  std::vector<double> v;
  const std::regex re("class=\"" + cls + "\" data-v=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    v.push_back(std::stod((*it)[1]));
  return v;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream b;
  b << f.rdbuf();
  return b.str();
}

fs::path scratch(const std::string& name) { return crushlab_test::scratch_dir("test_svg_" + name); }

TEST(SvgPlot, NiceTicksCoverTheRange) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> e(-9, 9), u(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const double scale = std::pow(10.0, e(g)), a = (u(g) - 0.3) * scale, b = a + u(g) * scale + 1e-3 * scale;
    const std::vector<double> t = nice_ticks(a, b, false, true);
    ASSERT_GE(t.size(), 3u) << a << " " << b;
    ASSERT_LE(t.size(), 12u) << a << " " << b;
    EXPECT_LE(t.front(), a) << a << " " << b;
    EXPECT_GE(t.back(), b) << a << " " << b;
    const double step = t[1] - t[0];
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
    for (double v : nice_ticks(a, b, false, false)) EXPECT_TRUE(v >= a - 1e-9 * step && v <= b + 1e-9 * step);
    // log axis over a positive range of 1.05 to 10^6 ratio
    const double lo = scale, hi = lo * std::pow(10.0, 0.02 + 6 * u(g));
    const std::vector<double> tl = nice_ticks(lo, hi, true, true);
    ASSERT_GE(tl.size(), 2u);
    EXPECT_LE(tl.front(), lo * (1 + 1e-9));
    EXPECT_GE(tl.back(), hi * (1 - 1e-9));
    for (std::size_t i = 1; i < tl.size(); ++i) EXPECT_GT(tl[i], tl[i - 1]);
  }
  const std::vector<double> t = nice_ticks(0.0, 1.0, false, true);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_NEAR(t[1], 0.2, 1e-15);
  EXPECT_NEAR(t.back(), 1.0, 1e-15);
  const std::vector<double> d = nice_ticks(2e-3, 4e-3, true, true);  // 2, 3, 4 mm: linear ticks inside the decade
  EXPECT_NEAR(d.front(), 2e-3, 1e-15);
  EXPECT_NEAR(d.back(), 4e-3, 1e-15);
  EXPECT_THROW(nice_ticks(0.0, std::nan(""), false, true), std::invalid_argument);
  EXPECT_THROW(nice_ticks(0.0, 1.0, true, true), std::invalid_argument);
}

TEST(SvgPlot, WellFormedWithEveryPointAndTicksAroundTheData) {
  std::mt19937_64 g(3);
  std::normal_distribution<double> n(5.0, 3.0);
  std::vector<double> x1, y1, x2, y2, y3;
  for (int i = 0; i < 123; ++i) x1.push_back(0.01 * i), y1.push_back(n(g));
  for (int i = 0; i < 37; ++i) x2.push_back(n(g)), y2.push_back(1000 * n(g) + 20000), y3.push_back(n(g));
  SvgPlot p("Title with <markup> & \"quotes\"", PlotAxis{"x [m]"}, PlotAxis{"y [N] & more"});
  p.second_y_axis(PlotAxis{"y2 [%]"});
  p.line(x1, y1, "a line", "", true).scatter(x2, y2, "scatter on y2 <b>", "", true);
  p.colour_scatter(x2, y3, y2, "coloured", "value [Pa]");
  const std::string s = p.render();
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "<svg"), 1u);
  EXPECT_EQ(count(s, "</svg>"), 1u);
  EXPECT_NE(s.find("Title with &lt;markup&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  // points: one polyline with 123 coordinate pairs, 37 + 37 scatter circles
  EXPECT_EQ(count(s, "<polyline"), 1u);
  const std::smatch m = [&] {
    std::smatch r;
    std::regex_search(s, r, std::regex("<polyline[^>]*points=\"([^\"]*)\""));
    return r;
  }();
  EXPECT_EQ(count(m[1].str(), ","), 123u);
  EXPECT_EQ(count(s, "class=\"pt\""), 74u);
  EXPECT_NE(s.find("data-n=\"123\""), std::string::npos);
  // ticks cover the data of each axis
  auto covers = [](const std::vector<double>& ticks, std::vector<std::vector<double>> data) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& d : data)
      for (double v : d) lo = std::min(lo, v), hi = std::max(hi, v);
    ASSERT_GE(ticks.size(), 2u);
    const double tol = 1e-9 * (ticks.back() - ticks.front());
    EXPECT_LE(*std::min_element(ticks.begin(), ticks.end()), lo + tol);
    EXPECT_GE(*std::max_element(ticks.begin(), ticks.end()), hi - tol);
  };
  covers(attribute_values(s, "xtick"), {x1, x2});
  covers(attribute_values(s, "ytick"), {y1, y3});
  covers(attribute_values(s, "y2tick"), {y2});
  covers(attribute_values(s, "vtick"), {y2});
  // every marker inside the plot area (the first <rect> inside the clip path)
  std::smatch a;
  ASSERT_TRUE(std::regex_search(s, a, std::regex("<clipPath id=\"plotarea\"><rect x=\"([^\"]+)\" y=\"([^\"]+)\" width=\"([^\"]+)\" height=\"([^\"]+)\"")));
  const double L = std::stod(a[1]), T = std::stod(a[2]), R = L + std::stod(a[3]), B = T + std::stod(a[4]);
  const std::regex c("class=\"pt\" cx=\"([^\"]+)\" cy=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), c); it != std::sregex_iterator(); ++it) {
    const double cx = std::stod((*it)[1]), cy = std::stod((*it)[2]);
    EXPECT_TRUE(cx >= L - 0.01 && cx <= R + 0.01 && cy >= T - 0.01 && cy <= B + 0.01) << cx << " " << cy;
  }
}

TEST(SvgPlot, LogAxesAndFixedRanges) {
  PlotAxis x{"D [mm]"}, y{"σ₀ [MPa]"};
  x.log = y.log = true;
  SvgPlot p("log", x, y);
  p.scatter({2, 3, 4}, {18.5, 18.4, 21.4}, "series");
  const std::string s = p.render();
  EXPECT_EQ(xml_problem(s), "");
  // within one decade a log axis gets the linear ticks: 2, 2.5, 3, 3.5, 4
  const std::vector<double> xt = attribute_values(s, "xtick");
  EXPECT_EQ(xt, (std::vector<double>{2, 2.5, 3, 3.5, 4}));
  // over decades: 1, 10, 100, 1000 (and the y axis, 18.4–21.4, linear ticks inside the decade)
  SvgPlot wide("wide", x, y);
  wide.scatter({1.5, 900}, {18.4, 21.4}, "");
  EXPECT_EQ(attribute_values(wide.render(), "xtick"), (std::vector<double>{1, 10, 100, 1000}));
  PlotAxis fx{"α [°]"};
  fx.min = -180, fx.max = 180, fx.step = 90;
  SvgPlot q("fixed", fx, PlotAxis{"y"});
  q.scatter({-170, 0, 170}, {1, 2, 3}, "");
  EXPECT_EQ(attribute_values(q.render(), "xtick"), (std::vector<double>{-180, -90, 0, 90, 180}));
  // a series that is constant or empty still gives a drawable axis
  SvgPlot r("constant", PlotAxis{"x"}, PlotAxis{"y"});
  r.line({1, 2, 3}, {0, 0, 0}, "zero").line({}, {}, "empty");
  EXPECT_EQ(xml_problem(r.render()), "");
  EXPECT_GE(attribute_values(r.render(), "ytick").size(), 2u);
}

TEST(SvgPlot, BadInputIsRejectedWithAClearMessage) {
  SvgPlot p("t", PlotAxis{"x"}, PlotAxis{"y"});
  try {
    p.line({1, 2, 3}, {1, 2, std::nan("")}, "force");
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("\"force\""), std::string::npos) << w;
    EXPECT_NE(w.find("y[2]"), std::string::npos) << w;
  }
  EXPECT_THROW(p.scatter({HUGE_VAL}, {1}, "inf"), std::invalid_argument);
  EXPECT_THROW(p.scatter({1, 2}, {1}, "mismatch"), std::invalid_argument);
  EXPECT_THROW(p.colour_scatter({1, 2}, {1, 2}, {1, std::nan("")}, "map", "v"), std::invalid_argument);
  EXPECT_THROW(p.line({1}, {1}, "no second axis", "", false, true), std::invalid_argument);
  PlotAxis lx{"log x"};
  lx.log = true;
  SvgPlot q("t", lx, PlotAxis{"y"});
  EXPECT_THROW(q.scatter({1, 0}, {1, 2}, "zero on log axis"), std::invalid_argument);
  PlotAxis bad{"bad"};
  bad.min = 2, bad.max = 1;
  EXPECT_THROW(SvgPlot("t", bad, PlotAxis{"y"}).render(), std::invalid_argument);
  const fs::path d = scratch("bad");
  EXPECT_THROW(plot_force_strain({0, 0.01}, {0, std::nan("")}, {0, 0}, {0, 0}, (d / "f.svg").string()),
               std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(SvgPlot, WriteIsAtomic) {
  const fs::path d = scratch("write");
  SvgPlot p("t", PlotAxis{"x"}, PlotAxis{"y"});
  p.line({0, 1}, {0, 1}, "l");
  p.write((d / "sub" / "plot.svg").string());
  EXPECT_EQ(read(d / "sub" / "plot.svg"), p.render());
  for (const auto& e : fs::directory_iterator(d / "sub")) EXPECT_EQ(e.path().filename(), "plot.svg");
  // a target whose directory cannot exist (a file is in the way) fails without leftovers
  std::ofstream(d / "file").put('x');
  EXPECT_ANY_THROW(p.write((d / "file" / "plot.svg").string()));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 2u);  // sub/ and file
}

// Synthetic data: the report's 4 mm reference law (m = 3.78, σ0 = 21.42 MPa, Table 9).
std::vector<double> sample(std::size_t n, double m, double sigma0, double d, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<double> F(n);
  for (double& f : F) f = sigma0 * d * d * std::pow(-std::log((static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53), 1.0 / m);
  return F;
}

TEST(SvgPlot, CrushPlotsFromSyntheticData) {
  const char* env = std::getenv("CRUSHLAB_DOC_IMG");
  const fs::path d = env ? fs::path(env) : scratch("crush");
  const double D = 4e-3;
  // force–strain: Hertz-like rise with small asperity drops, peak at 1.3 %, brittle drop, remnants
  std::vector<double> eps, F, bt, bs;
  for (int i = 0; i <= 500; ++i) {
    const double e = 0.05 * i / 500;
    double f = 350.0 * std::pow(e / 0.013, 1.5) * (1 - 0.04 * (std::fmod(e, 0.003) > 0.0025));
    double b = 0.01 * std::pow(std::min(e, 0.013) / 0.013, 4);
    if (e > 0.013) f = 60.0 + 2000.0 * (e - 0.013) + 25.0 * std::sin(900 * e), b = 0.06 + 1.2 * (e - 0.013);
    eps.push_back(e), F.push_back(f), bt.push_back(0.8 * b), bs.push_back(0.2 * b);
  }
  plot_force_strain(eps, F, bt, bs, (d / "crush_force_strain.svg").string(), "Single-grain crushing test (synthetic)");
  std::string s = read(d / "crush_force_strain.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "data-n=\"501\""), 4u);  // force, total, tension, shear

  const std::vector<double> peaks = sample(96, 3.78, 21.42e6, D, 96);
  const WeibullFit w = plot_survival(peaks, D, (d / "crush_survival.svg").string(), "Survival probability, 4 mm (synthetic)");
  const WeibullFit direct = fit_weibull(peaks, D);
  EXPECT_EQ(w.m, direct.m);
  EXPECT_EQ(w.sigma0, direct.sigma0);
  s = read(d / "crush_survival.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "class=\"pt\""), 96u);
  EXPECT_NE(s.find("(n = 96)"), std::string::npos);

  plot_weibull(peaks, D, (d / "crush_weibull.svg").string(), "Weibull plot, 4 mm (synthetic)");
  s = read(d / "crush_weibull.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "class=\"pt\""), 96u);

  const std::vector<double> p2 = sample(115, 2.52, 18.54e6, 2e-3, 2), p3 = sample(103, 4.66, 18.37e6, 3e-3, 3);
  const std::vector<WeibullFit> fits = plot_survival_sizes({p2, p3, peaks}, {2e-3, 3e-3, D}, {"2 mm", "3 mm", "4 mm"},
                                                           (d / "crush_survival_sizes.svg").string(),
                                                           "Survival probability, 2–3–4 mm (synthetic)");
  ASSERT_EQ(fits.size(), 3u);
  s = read(d / "crush_survival_sizes.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "class=\"pt\""), 115u + 103u + 96u);

  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> angle(-3.14159265358979, 3.14159265358979);
  std::vector<double> al, be, st;
  for (double f : peaks) al.push_back(angle(g)), be.push_back(angle(g)), st.push_back(f / (D * D));
  plot_strength_map(al, be, st, (d / "crush_strength_map.svg").string(), "Crushing strength over orientation, 4 mm (synthetic)");
  s = read(d / "crush_strength_map.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "class=\"pt\""), 96u);

  // size effect: the report's Table 9 σ0 and the mean m of its three series
  const SizeEffectFit se = plot_size_effect({2e-3, 3e-3, 4e-3}, {18.54e6, 18.37e6, 21.42e6}, (2.52 + 4.66 + 3.78) / 3,
                                            (d / "crush_size_effect.svg").string(), "Size effect, reference series (report Table 9)");
  EXPECT_GT(se.b, 0.0);
  s = read(d / "crush_size_effect.svg");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "class=\"pt\""), 3u);
  EXPECT_EQ(count(s, "<polyline"), 2u);
}

}  // namespace
}  // namespace crushlab
