#include "generation/macrograin_generation.hpp"
#include "core/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "analysis/measurement_sphere.hpp"
#include "io/packing_file.hpp"
#include "io/record_reader.hpp"
#include "bonds/bond_store.hpp"
#include "engine/servo_box.hpp"

namespace crushlab {
namespace {

// Mean volume of a sphere whose diameter is uniform in [a, b]: pi/6 E[d^3].
double mean_sphere_volume(double a, double b) {
  const double e3 = (b > a) ? (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a)) : a * a * a;
  return M_PI / 6.0 * e3;
}

void say(bool on, const char* fmt, double a = 0, double b = 0, double c = 0) {
  if (!on) return;
  std::fprintf(stderr, fmt, a, b, c);
}

// Runs until the max unbalanced / max contact force ratio is below `ratio` (checked every 500
// steps) or `max_steps`; returns the steps taken.
long equilibrate(Simulation& s, double ratio, long max_steps, bool servo) {
  long n = 0;
  while (n < max_steps) {
    for (int k = 0; k < 500; ++k) {
      if (servo) ServoBox::update_areas(s);
      s.step();
    }
    n += 500;
    if (s.equilibrium().max_ratio() < ratio) break;
  }
  return n;
}

}  // namespace

double box_side(const GenerationSpec& g) { return g.diameter + 2 * g.d_max + g.box_margin; }
double box_micrograins(const GenerationSpec& g) {
  const double L = box_side(g);
  return L * L * L / (1.0 + g.void_ratio) / mean_sphere_volume(g.d_min, g.d_max);
}
void check_generation_size(const GenerationSpec& g) {
  check_memory_estimate("macrograin generation (" + g.name + ")", box_micrograins(g), kBytesPerParticle, "micrograins in the box");
}

namespace {

// --- step 1: random placement at half size in a cube of side L, growth to full size in 100
// stages, frictionless equilibrium (fixed walls). The number of balls is set by the void ratio.
void fill_and_grow(const GenerationSpec& g, double L, Simulation& s, GenerationReport& rep) {
  const double n_estimate = box_micrograins(g);
  check_generation_size(g);
  const long n_balls = std::lround(n_estimate);
  rep.box_balls = n_balls;
  Material m = g.material;
  m.friction = 0.0;
  if (g.contact_law == NormalLaw::kLinear) m.normal_stiffness = m.shear_stiffness = g.linear_ball_stiffness();
  s.materials = {m};
  Rng rng(g.seed);
  // The radii are drawn first, uniform in diameter, and then placed in turn at half size, only
  // the position being re-drawn when a ball would overlap: drawing the radius again with the
  // position would reject large balls more often than small ones and bias the distribution
  // towards small balls (about -5% of the mean volume in a 2 mm grain's box).
  std::vector<double> final_radius(n_balls);
  for (double& r : final_radius) r = 0.5 * (g.d_min + (g.d_max - g.d_min) * uniform01(rng));
  {
    const double cell = g.d_max;  // >= 2 x the largest half-size radius
    const long nc = std::max(1L, static_cast<long>(L / cell));
    std::vector<std::vector<std::uint32_t>> grid(nc * nc * nc);
    auto cidx = [&](const Vec3& x, int d) { return std::min(nc - 1, static_cast<long>(x[d] / L * nc)); };
    const long max_tries = 100000;
    for (long i = 0; i < n_balls; ++i) {
      const double h = 0.5 * final_radius[i];  // placed at half size
      for (long tries = 0;; ++tries) {
        if (tries > max_tries)
          throw std::runtime_error("macrograin generation: cannot place micrograin " + std::to_string(i) + " of " +
                                   std::to_string(n_balls) + " at half size (void_ratio too small for the box?)");
        const Vec3 x{h + (L - 2 * h) * uniform01(rng), h + (L - 2 * h) * uniform01(rng), h + (L - 2 * h) * uniform01(rng)};
        const long cx = cidx(x, 0), cy = cidx(x, 1), cz = cidx(x, 2);
        bool ok = true;
        for (long z = std::max(0L, cz - 1); ok && z <= std::min(nc - 1, cz + 1); ++z)
          for (long y = std::max(0L, cy - 1); ok && y <= std::min(nc - 1, cy + 1); ++y)
            for (long xx = std::max(0L, cx - 1); ok && xx <= std::min(nc - 1, cx + 1); ++xx)
              for (std::uint32_t j : grid[(z * nc + y) * nc + xx])
                if (norm(s.particles.position[j] - x) < h + 0.5 * final_radius[j]) { ok = false; break; }
        if (!ok) continue;
        grid[(cz * nc + cy) * nc + cx].push_back(static_cast<std::uint32_t>(i));
        s.particles.add_sphere(x, h, m.density, 0);
        break;
      }
    }
  }
  ServoBox::add_walls(s, {0, 0, 0}, {L, L, L}, g.isotropic_stress, 0.0);
  for (Wall& w : s.walls()) w.servo = false;  // fixed box while growing
  s.settings.model = {g.contact_law, g.contact_law == NormalLaw::kLinear ? TangentialLaw::kLinear : TangentialLaw::kMindlin,
                      DampingLaw::kNone};
  s.settings.gravity = {};
  s.settings.local_damping = 0.7;
  s.set_time_step(1.0, "provisional: replaced once contacts are known");
  s.settings.skin = 0.05 * g.d_min;
  s.initialize();
  s.set_time_step(0.5 * s.critical_time_step().critical, "generation: 0.5 x critical estimate");
  const int stages = 100;
  for (int k = 1; k <= stages; ++k) {
    const double f = 0.5 + 0.5 * k / stages;
    for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.set_radius(i, f * final_radius[i]);
    s.refresh_contacts();
    s.run(100);
    rep.steps += 100;
  }
  s.set_time_step(0.5 * s.critical_time_step().critical, "generation: 0.5 x critical estimate");
  rep.steps += equilibrate(s, 1e-3, 100000, false);
  say(g.progress, "  step 1: %.0f balls in a %.3g mm box, grown and equilibrated\n", double(n_balls), L * 1e3);
}

void report_box(const Simulation& s, GenerationReport& rep) {
  rep.axis_stress = ServoBox::axis_stresses(s);
  const Vec3 e = ServoBox::extents(s);
  double vs = 0;
  for (double r : s.particles.radius) vs += 4.0 / 3.0 * M_PI * r * r * r;
  rep.box_void_ratio = e.x * e.y * e.z / vs - 1.0;
}

// --- step 2 (walls): isotropic compression to the target stress with six servo walls.
void compress_with_walls(const GenerationSpec& g, Simulation& s, GenerationReport& rep) {
  for (Wall& w : s.walls()) {
    w.servo = true;
    w.max_speed = 1e-3 * g.d_min / s.time_step();  // at most 0.1% of d_min per step
  }
  long n2 = ServoBox::run_to_target(s, 0.01, 200, 20, 2000000);
  rep.steps += std::abs(n2);
  rep.steps += equilibrate(s, 1e-3, 50000, true);
  rep.servo_deviation = ServoBox::max_deviation(s);
  report_box(s, rep);
}

// One radius-servo update: all radii times (1 + eps) with
//   eps = relax (sigma_t - sigma) A / (K r_mean),
// sigma the mean stress of the six walls, A their total area, K the sum of the normal tangent
// stiffnesses of the wall contacts: a relative radius change eps raises each wall overlap by
// ~eps r, i.e. the wall force by ~K eps r (PFC-style servo gain, relax < 1 for stability);
// |eps| <= eps_max. Returns the relative stress error before the update.
double scale_radii_once(const GenerationSpec& g, Simulation& s, double& factor) {
  constexpr double kRelax = 0.5, kEpsMax = 2e-4;
  double sigma = 0, area = 0, K = 0;
  for (const Wall& w : s.walls()) {
    sigma += w.stress() / 6.0;
    area += w.area;
    K += w.stiffness_sum;
  }
  double rmean = 0;
  for (double r : s.particles.radius) rmean += r / s.particles.size();
  const double err = (g.isotropic_stress - sigma) / g.isotropic_stress;
  double eps = K > 0 ? kRelax * (g.isotropic_stress - sigma) * area / (K * rmean) : kEpsMax;
  eps = std::max(-kEpsMax, std::min(kEpsMax, eps));
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.set_radius(i, (1 + eps) * s.particles.radius[i]);
  factor *= 1 + eps;
  s.refresh_contacts();
  return err;
}

// --- step 2 (radius scaling; Potyondy & Cundall 2004 §3.1): the box of step 1 stays fixed; every
// 10 steps all radii are scaled by one factor until the mean wall stress is within
// stress_tolerance of the target for 20 consecutive checks, then the pack is equilibrated as in
// step 1 with the servo still holding the stress. Scaling keeps the shape of the radius
// distribution (ratios of radii unchanged).
void scale_radii_to_stress(const GenerationSpec& g, Simulation& s, GenerationReport& rep) {
  ServoBox::update_areas(s);
  long ok = 0;
  const long max_steps = 2000000;
  long n = 0;
  while (n < max_steps && ok < 20) {
    const double err = scale_radii_once(g, s, rep.radius_factor);
    ok = std::abs(err) < g.stress_tolerance ? ok + 1 : 0;
    s.run(10);
    n += 10;
  }
  if (ok < 20) throw std::runtime_error("macrograin generation: radius scaling did not reach the isotropic stress");
  // equilibrium (max unbalanced / max contact force < 1e-3) with the stress held
  for (long m = 0; m < 50000; m += 500) {
    for (int k = 0; k < 50; ++k) {
      scale_radii_once(g, s, rep.radius_factor);
      s.run(10);
    }
    n += 500;
    if (s.equilibrium().max_ratio() < 1e-3) break;
  }
  rep.steps += n;
  rep.servo_deviation = ServoBox::max_deviation(s);
  report_box(s, rep);
}

// max/min ratio and coefficient of variation of the radii
void radius_shape(const std::vector<double>& r, double& ratio, double& cv) {
  double lo = 1e300, hi = 0, mean = 0, var = 0;
  for (double x : r) lo = std::min(lo, x), hi = std::max(hi, x), mean += x / r.size();
  for (double x : r) var += (x - mean) * (x - mean) / r.size();
  ratio = hi / lo;
  cv = std::sqrt(var) / mean;
}

// --- step 2: the isotropic stress, by either method.
void compress_isotropically(const GenerationSpec& g, Simulation& s, GenerationReport& rep) {
  radius_shape(s.particles.radius, rep.ratio_before, rep.cv_before);
  if (g.isotropic_method == GenerationSpec::IsotropicMethod::kWalls) compress_with_walls(g, s, rep);
  else scale_radii_to_stress(g, s, rep);
  radius_shape(s.particles.radius, rep.ratio_after, rep.cv_after);
  say(g.progress, "  step 2: isotropic %.3g Pa reached (largest wall deviation %.2e), box void ratio %.3f\n",
      g.isotropic_stress, rep.servo_deviation, rep.box_void_ratio);
}

// --- step 3: every ball with fewer than 3 ball-ball contacts grows by 0.5% of its radius, the
// pack relaxes for 300 steps (servo on), recount; until no floater is left (at most 400 rounds).
void eliminate_floaters(const GenerationSpec& g, Simulation& s, GenerationReport& rep) {
  std::vector<int> cc = s.contact_counts();
  const std::vector<double> r0 = s.particles.radius;
  for (int c : cc) rep.floaters += c < 3;
  for (int it = 0; it < 400; ++it) {
    bool any = false;
    for (std::size_t i = 0; i < cc.size(); ++i)
      if (cc[i] < 3) {
        s.particles.set_radius(i, 1.005 * s.particles.radius[i]);
        any = true;
      }
    if (!any) break;
    ++rep.floater_iterations;
    s.refresh_contacts();
    for (int k = 0; k < 300; ++k) {
      ServoBox::update_areas(s);  // servo walls follow the stress; with radius scaling they stay fixed
      s.step();
    }
    rep.steps += 300;
    cc = s.contact_counts();
  }
  for (std::size_t i = 0; i < r0.size(); ++i) rep.max_growth = std::max(rep.max_growth, s.particles.radius[i] / r0[i] - 1);
  rep.min_contacts = cc.empty() ? 0 : *std::min_element(cc.begin(), cc.end());
  say(g.progress, "  step 3: %.0f floaters grown (at most +%.2f%% radius, %.0f rounds)\n", double(rep.floaters),
      100 * rep.max_growth, double(rep.floater_iterations));
}

// --- steps 4-5: bonds at all contacts, trimmed to the sphere of diameter D centred in the box
// (balls not entirely inside removed, or with trim = centre those whose centre is outside);
// the grain is centred on the sphere's centre.
void bond_and_trim(const GenerationSpec& g, const Simulation& s, GrainGeometry& out, GenerationReport& rep) {
  const Vec3 e = ServoBox::extents(s);
  const Vec3 lo = ServoBox::low_corner(s);
  const Vec3 centre{lo.x + 0.5 * e.x, lo.y + 0.5 * e.y, lo.z + 0.5 * e.z};
  const double R = 0.5 * g.diameter;
  const double half_height = g.height_box ? 0.5 * e.z * (1 + 1e-9) : 0.5 * g.height;  // the box: every ball is inside
  const Particles& p = s.particles;
  std::vector<long> map(p.size(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double reach = g.trim_by_centre ? 0.0 : p.radius[i];
    const Vec3 d = p.position[i] - centre;
    if (g.cylinder ? (std::hypot(d.x, d.y) + reach > R || (!g.height_box && std::abs(d.z) + reach > half_height)) : norm(d) + reach > R)
      continue;
    map[i] = static_cast<long>(out.radii.size());
    out.centres.push_back(p.position[i] - centre);
    out.radii.push_back(p.radius[i]);
  }
  BondStore all;
  all.install_at_contacts(p, 0.0, BondProperties{});
  for (std::size_t b = 0; b < all.size(); ++b) {
    const long i = map[all.first[b]], j = map[all.second[b]];
    if (i >= 0 && j >= 0) out.bonds.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
  }
  if (g.height_box) {
    char h[32];
    std::snprintf(h, sizeof h, "%.10g", e.z * (1 + 1e-9));
    out.metadata["height_m"] = h;
  }
  rep.micrograins = static_cast<long>(out.radii.size());
  for (double r : out.radii) rep.micrograin_volume += 4.0 / 3.0 * M_PI * r * r * r;
  rep.bonds = rep.contacts = static_cast<long>(out.bonds.size());
  rep.core_diameter = g.core_diameter > 0 ? g.core_diameter : 0.5 * (g.cylinder ? std::min(g.diameter, g.height) : g.diameter);
  MeasurementSphere core{{0, 0, 0}, 0.5 * rep.core_diameter};
  rep.core_void_ratio = core.void_ratio(out.centres, out.radii);
}

// --- step 6 (the file itself is written by the caller): the grain's metadata.
void describe(const GenerationSpec& g, const GenerationReport& rep, GrainGeometry& out) {
  auto num = [](double v) {
    std::ostringstream o;
    o.precision(10);
    o << v;
    return o.str();
  };
  out.metadata["name"] = g.name;
  out.metadata["diameter_m"] = num(g.diameter);
  if (g.cylinder) {
    out.metadata["shape"] = "cylinder";
    if (!g.height_box) out.metadata["height_m"] = num(g.height);  // "box": written by bond_and_trim
  }
  out.metadata["d_min_m"] = num(g.d_min);
  out.metadata["d_max_m"] = num(g.d_max);
  out.metadata["seed"] = std::to_string(g.seed);
  out.metadata["micrograins"] = std::to_string(rep.micrograins);
  out.metadata["bonds"] = std::to_string(rep.bonds);
  out.metadata["micrograin_volume_m3"] = num(rep.micrograin_volume);
  out.metadata["core_void_ratio"] = num(rep.core_void_ratio);
  out.metadata["core_diameter_m"] = num(rep.core_diameter);
  out.metadata["floaters"] = std::to_string(rep.floaters);
  out.metadata["trim"] = g.trim_by_centre ? "centre" : "inside";
  out.metadata["isotropic_stress_method"] =
      g.isotropic_method == GenerationSpec::IsotropicMethod::kWalls ? "walls" : "radius_scaling";
}

}  // namespace

namespace {

// Steps 1-3: the bonded box before trimming.
void prepare_box(const GenerationSpec& g, Simulation& s, GenerationReport& rep) {
  const double L = box_side(g);
  fill_and_grow(g, L, s, rep);
  compress_isotropically(g, s, rep);
  eliminate_floaters(g, s, rep);
}

}  // namespace

GenerationReport generate_macrograin(const GenerationSpec& g, GrainGeometry& out) {
  GenerationReport rep;
  Simulation s;
  prepare_box(g, s, rep);
  bond_and_trim(g, s, out, rep);
  describe(g, rep, out);
  return rep;
}

TrimmedGrains generate_macrograin_both_trims(const GenerationSpec& spec) {
  TrimmedGrains t;
  GenerationReport box;
  Simulation s;
  prepare_box(spec, s, box);
  for (int k = 0; k < 2; ++k) {
    GenerationSpec g = spec;
    g.trim_by_centre = k == 1;
    t.report[k] = box;
    bond_and_trim(g, s, t.grain[k], t.report[k]);
    describe(g, t.report[k], t.grain[k]);
  }
  return t;
}

}  // namespace crushlab
