#include "scene/scene_case.hpp"
#include "core/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "contact/law_keywords.hpp"
#include "contact/viscous_damping.hpp"
#include "io/checked_table.hpp"
#include "io/key_table.hpp"
#include "io/grain_file.hpp"
#include "io/packing_file.hpp"
#include "io/record_reader.hpp"
#include "setup/shared_keys.hpp"

namespace crushlab {
namespace {

Material read_material(CheckedTable& t, const ContactModel& model) {
  Material m;
  m.name = t.string("name");
  read_elastic_material(t, m, "0");
  const bool has_ratio = t.has("damping_ratio"), has_e = t.has("restitution");
  if (has_ratio && has_e) t.fail("restitution", "give either damping_ratio or restitution, not both");
  if ((has_ratio || has_e) && model.damping == DampingLaw::kNone)
    t.fail(has_e ? "restitution" : "damping_ratio", "viscous damping needs [contact] damping = \"viscous\"");
  if (has_ratio) m.damping_ratio = t.number("damping_ratio", kMaterialRanges.damping_ratio);
  if (has_e) {
    const double e = t.number("restitution", right_closed(0.0, 1.0));
    m.damping_ratio = damping_ratio_from_restitution(e, model.normal == NormalLaw::kHertz ? 1.5 : 1.0);
  }
  const bool linear = model.normal == NormalLaw::kLinear || model.tangential == TangentialLaw::kLinear;
  if (linear) {
    if (model.normal == NormalLaw::kLinear) m.normal_stiffness = t.number("normal_stiffness", positive());
    if (model.tangential == TangentialLaw::kLinear) m.shear_stiffness = t.number("shear_stiffness", positive());
  }
  t.finish();
  return m;
}

std::uint16_t material_index(CheckedTable& t, const std::map<std::string, int>& mats) {
  const std::string name = t.string("material");
  auto it = mats.find(name);
  if (it == mats.end()) {
    std::string known;
    for (const auto& [k, v] : mats) known += (known.empty() ? "\"" : ", \"") + k + "\"";
    t.fail("material", "undefined material \"" + name + "\" (defined: " + known + ")");
  }
  return static_cast<std::uint16_t>(it->second);
}

// What a [[particle]], [[particle_file]], [[particle_fill]] or [[grain]] table says, each key
// declared once below (its `material` is read by material_index()).
struct ParticleSpec {
  Vec3 position, velocity, angular_velocity;
  double radius = 0;
  bool fixed = false;
};
struct FileSpec {  // [[particle_file]], [[grain]]
  std::string path;  // as given, or relative to the case file's folder
  Vec3 offset;
  bool clump = false;
};
struct FillSpec {
  Vec3 box_min, box_max, velocity;
  long count = 0;
  double radius_min = 0, radius_max = 0;
};

template <class T>
Key<T> material_key(const std::string& section, const std::string& meaning) {
  return documented<T>({section + ".material", "string", "required", "a defined material", meaning});
}

const Keys<ParticleSpec>& particle_keys() {
  using P = ParticleSpec;
  static const Keys<P> keys = {
      material_key<P>("particle[]", "one sphere"),
      vector3("particle[].position", &P::position, std::nullopt, "required", "centre [m]"),
      number("particle[].radius", &P::radius, positive(), "required", "[m]"),
      vector3("particle[].velocity", &P::velocity, Vec3{}, "[0, 0, 0]", "[m/s]"),
      vector3("particle[].angular_velocity", &P::angular_velocity, Vec3{}, "[0, 0, 0]", "[rad/s]"),
      flag("particle[].fixed", &P::fixed, "false", "velocity and angular velocity are prescribed (kept), forces do not move it"),
  };
  return keys;
}
// The keys of a table that places the spheres of a file (`kind`: "a packing file", "a grain file"):
// its material, the file and the offset added to every centre.
Keys<FileSpec> placed_file_keys(const std::string& section, const std::string& meaning, const std::string& kind,
                                const std::string& offset_meaning) {
  return {
      material_key<FileSpec>(section, meaning),
      documented<FileSpec>({section + ".path", "string", "required", kind, "relative to the case file's folder"},
                           [](CheckedTable& t, const std::string& k, FileSpec& f) {
                             std::filesystem::path file = t.string(k);
                             if (file.is_relative()) file = std::filesystem::path(t.file()).parent_path() / file;
                             f.path = file.string();
                           }),
      vector3(section + ".offset", &FileSpec::offset, Vec3{}, "[0, 0, 0]", offset_meaning),
  };
}
const Keys<FileSpec>& particle_file_keys() {
  static const Keys<FileSpec> keys = placed_file_keys(
      "particle_file[]", "spheres from a text file, one `x y z r` per line, `#` comments", "a packing file", "added to every centre [m]");
  return keys;
}
// The box is checked against radius_max as soon as that is read (before the velocity).
const Keys<FillSpec>& particle_fill_keys() {
  using F = FillSpec;
  static const Keys<F> keys = {
      material_key<F>("particle_fill[]", "random non-overlapping spheres in a box (random sequential addition, from `simulation.seed`)"),
      vector3("particle_fill[].box_min", &F::box_min, std::nullopt, "required", "lower corner of the box [m]"),
      documented<F>({"particle_fill[].box_max", "[3 numbers]", "required", "box larger than 2 `radius_max` in every direction", "upper corner of the box [m]"},
                    [](CheckedTable& t, const std::string& k, F& f) { f.box_max = t.vec3(k); }),
      integer("particle_fill[].count", &F::count, 1, 10'000'000, "required",
              "number of spheres (random sequential addition jams near 0.38: a fuller box is refused before placing)",
              "[1, 1e7]; their volume at most 0.34 of the box"),
      number("particle_fill[].radius_min", &F::radius_min, positive(), "required", "[m]"),
      documented<F>({"particle_fill[].radius_max", "number", "`radius_min`", ">= `radius_min`", "radii uniform in [min, max] [m]"},
                    [](CheckedTable& t, const std::string& k, F& f) {
                      f.radius_max = t.number(k, positive(), f.radius_min);
                      if (f.radius_max < f.radius_min) t.fail(k, "must be >= radius_min");
                      for (int d = 0; d < 3; ++d)
                        if (!(f.box_max[d] - f.box_min[d] > 2 * f.radius_max))
                          t.fail("box_max", "box must be larger than 2 radius_max in every direction");
                    }),
      vector3("particle_fill[].velocity", &F::velocity, Vec3{}, "[0, 0, 0]", "initial velocity of all [m/s]"),
  };
  return keys;
}
const Keys<FileSpec>& grain_keys() {
  static const Keys<FileSpec> keys = concat<FileSpec>({
      placed_file_keys("grain[]", "a macrograin from a grain file (`crushlab generate`), its bonds installed with `[grain.bond]`",
                       "a grain file", "added to every micrograin centre [m]"),
      {flag("grain[].clump", &FileSpec::clump, "false", "make the grain one rigid clump (its bonds carry no force until released)")},
  });
  return keys;
}
// A [[wall]]'s keys (its name, size and axis_u are read by the reader's own code).
const Keys<Wall>& wall_keys() {
  static const Keys<Wall> keys = {
      documented<Wall>({"wall[].name", "string", "`wall<i>`", "unique", "rigid plane"}),
      vector3("wall[].point", &Wall::point, std::nullopt, "required", "a point of the plane (centre of a finite wall) [m]"),
      documented<Wall>({"wall[].normal", "[3 numbers]", "required", "non-zero", "points towards the particles"},
                       [](CheckedTable& t, const std::string& k, Wall& w) {
                         w.normal = direction(t.vec3(k));  // any scale: [0, 0, 1e200] is +z
                         if (w.normal == Vec3{}) t.fail(k, "must be a non-zero vector");
                       }),
      vector3("wall[].velocity", &Wall::velocity, Vec3{}, "[0, 0, 0]", "prescribed translational velocity [m/s]"),
      number("wall[].friction", &Wall::friction, non_negative(), "0", "ball-wall Coulomb μ (the report's oedometer: 0)"),
      documented<Wall>({"wall[].size", "[2 numbers]", "infinite", "(0, inf)", "finite rectangle: side lengths along `axis_u` and `normal × axis_u` [m]"}),
      documented<Wall>({"wall[].axis_u", "[3 numbers]", "required with `size`", "not parallel to `normal`", "first in-plane axis"}),
  };
  return keys;
}

// Random sequential addition of non-overlapping spheres in a box (reproducible from the seed).
void fill_box(CheckedTable& t, SceneCase& c, std::uint16_t mat, Rng& rng) {
  FillSpec f;
  read_keys(t, particle_fill_keys(), f);
  t.finish();
  const Vec3 lo = f.box_min, hi = f.box_max, v = f.velocity;
  const long count = f.count;
  const double rmin = f.radius_min, rmax = f.radius_max;
  // Feasibility before any allocation: random sequential addition saturates near a solid
  // fraction of 0.38 (monodisperse spheres), so a fill that needs more than kMaxFraction of the
  // box cannot succeed; and the particles must fit in memory.
  constexpr double kMaxFraction = 0.34;
  const double mean_r3 = (rmax > rmin) ? (std::pow(rmax, 4) - std::pow(rmin, 4)) / (4 * (rmax - rmin)) : rmin * rmin * rmin;
  const double fraction = count * 4.0 / 3.0 * M_PI * mean_r3 / ((hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z));
  if (fraction > kMaxFraction) {
    char b[200];
    std::snprintf(b, sizeof b, "%ld spheres would fill %.3g of the box; random placement reaches at most ~0.38 "
                  "(allowed here: <= %.2f): enlarge the box or lower the count", count, fraction, kMaxFraction);
    t.fail("count", b);
  }
  check_memory_estimate(t.file() + ": " + t.key_path("count"), double(count + c.sim.particles.size()), kBytesPerParticle, "particles");
  // grid for the overlap check: cells of at least 2 rmax, and not many more cells than spheres
  const double volume = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
  const double cell = std::max(2 * rmax, std::cbrt(volume / count));
  const long nx = static_cast<long>((hi.x - lo.x) / cell) + 1, ny = static_cast<long>((hi.y - lo.y) / cell) + 1,
             nz = static_cast<long>((hi.z - lo.z) / cell) + 1;
  std::vector<std::vector<std::pair<Vec3, double>>> grid(nx * ny * nz);
  auto idx = [&](long x, long y, long z) { return (z * ny + y) * nx + x; };
  long placed = 0, tries = 0;
  const long max_tries = 1000 * count + 100000;
  const double rho = c.sim.materials[mat].density;
  // the radius is drawn once per sphere (re-drawing it with every rejected position would favour
  // small spheres); only the position is re-drawn
  double r = rmin + (rmax - rmin) * uniform01(rng);
  while (placed < count) {
    if (++tries > max_tries)
      t.fail("count", "could place only " + std::to_string(placed) + " of " + std::to_string(count) +
                          " spheres without overlap: enlarge the box or lower the count");
    const Vec3 x{lo.x + r + (hi.x - lo.x - 2 * r) * uniform01(rng), lo.y + r + (hi.y - lo.y - 2 * r) * uniform01(rng),
                 lo.z + r + (hi.z - lo.z - 2 * r) * uniform01(rng)};
    const long cx = static_cast<long>((x.x - lo.x) / cell), cy = static_cast<long>((x.y - lo.y) / cell),
               cz = static_cast<long>((x.z - lo.z) / cell);
    bool ok = true;
    for (long z = std::max(0L, cz - 1); ok && z <= std::min(nz - 1, cz + 1); ++z)
      for (long y = std::max(0L, cy - 1); ok && y <= std::min(ny - 1, cy + 1); ++y)
        for (long xx = std::max(0L, cx - 1); ok && xx <= std::min(nx - 1, cx + 1); ++xx)
          for (const auto& [q, rq] : grid[idx(xx, y, z)])
            if (norm2(q - x) < (r + rq) * (r + rq)) { ok = false; break; }
    if (!ok) continue;
    grid[idx(cx, cy, cz)].push_back({x, r});
    c.sim.particles.add_sphere(x, r, rho, mat, v);
    ++placed;
    r = rmin + (rmax - rmin) * uniform01(rng);
  }
}

}  // namespace

namespace {
using C = SceneCase;
using M = ContactModel;
using S = SimulationSettings;
using O = OutputSpec;

// The contact model's keys (the words from contact/law_keywords.hpp).
Keys<M> contact_keys() {
  return {
      choice("contact.normal", &M::normal, normal_law_keywords(), "hertz", "normal law: Hertz (PFC3D 3.1 form) or linear spring"),
      documented<M>({"contact.tangential", "string", "\"mindlin\" for Hertz, \"linear\" otherwise", quoted_words(words(tangential_law_keywords())),
                     "incremental shear spring with Coulomb limit: Mindlin no-slip stiffness as in PFC3D 3.1 (stored shear force kept when the stiffness changes), the same with the stored shear force scaled by k_new/k_old on unloading (like LAMMPS `mindlin_rescale/force`; no energy created in load cycles), or a constant stiffness"},
                    [](CheckedTable& t, const std::string& k, M& m) {
                      const Keywords<TangentialLaw>& kw = tangential_law_keywords();
                      m.tangential = value_of(kw, t.string(k, m.normal == NormalLaw::kHertz ? "mindlin" : "linear", words(kw)));
                    }),
      choice("contact.damping", &M::damping, damping_law_keywords(), "none", "viscous contact damping, normal and shear, fraction of critical per material"),
      choice("contact.friction_limit", &M::friction_limit, friction_limit_keywords(), "elastic",
             "Coulomb limit \\|F_s\\| <= μ F_n with F_n the elastic normal force (PFC3D 3.1, the report's model) or the total one, elastic + viscous (LAMMPS GRANULAR, textbook impact solutions; Chung & Ooi 2011)"),
      choice("contact.wall_law", &M::wall_law, wall_law_keywords(), "rigid_hertz", std::string("ball-wall contact law: ") + kWallLawMeaning),
      choice("contact.wall_torque_arm", &M::wall_torque_arm, torque_arm_keywords(), "contact_point",
             "lever arm of a ball-wall force: the distance to the wall plane R − U (the force acts at the contact point), or R (rigid-body impact theory)"),
      choice("contact.ball_torque_arm", &M::ball_torque_arm, torque_arm_keywords(), "contact_point",
             "lever arm of a ball-ball force about each centre: the distance to the middle of the overlap R − U/2, or R (rigid-body impact theory)"),
  };
}

// Every key of a scene case, once: the reader below walks the keys of [simulation], [contact] and
// [output], and those of particles, grains and walls (above); a material's keys are read by read_material().
const Keys<C>& scene_keys() {
  static const Keys<C> keys = concat<C>({
      {name_key<C>(&C::name, "case name; default output folder `results/<name>`"),
       number("simulation.duration", &C::duration, positive(), "required", "simulated time [s]")},
      nest(&C::time_step, time_step_keys("simulation.", "`time_step_safety` × critical estimate, re-estimated every `time_step_check_interval` steps")),
      {integer("simulation.time_step_check_interval", &C::time_step_check_interval, 1, 1'000'000'000, "1000", "steps between re-estimates of the critical time step")},
      nest(&C::sim, nest(&Simulation::settings, Keys<S>{
          vector3("simulation.gravity", &S::gravity, Vec3{0, 0, -9.81}, "[0, 0, -9.81]", "gravitational acceleration [m/s²]"),
          number("simulation.local_damping", &S::local_damping, left_closed(0.0, 1.0), "0", "Cundall local damping α per degree of freedom (PFC default for quasi-static work: 0.7)"),
          documented<S>({"simulation.skin", "number", "0.1 × largest radius", "(0, inf)", "Verlet skin of the neighbour list [m]"},
                        [](CheckedTable& t, const std::string& k, S& x) { x.skin = t.has(k) ? t.number(k, positive()) : 0.0; }),  // 0: 0.1 r_max
      })),
      {documented<C>({"simulation.stop_at_equilibrium", "number", "off", "(0, 1]", "stop when max unbalanced / max contact force or mean unbalanced / mean contact force drops below it (report §4.1 uses 1e-4); checked at every output sample"},
                     [](CheckedTable& t, const std::string& k, C& c) { c.stop_at_equilibrium = t.has(k) ? t.number(k, right_closed(0.0, 1.0)) : 0.0; }),
       integer("simulation.seed", &C::seed, 0, 1L << 62, "1", "seed of every random choice in the case (e.g. `particle_fill`)"),
       integer("simulation.threads", &C::threads, 0, 256, "0", "OpenMP threads; 0 = all cores. Results are bit-identical for any number")},
      nest(&C::sim, nest(&Simulation::settings, nest(&S::model, contact_keys()))),
  });
  return keys;
}

// output.pairs: ball-ball pairs [i, j] of distinct particles, each once.
void read_pairs(CheckedTable& ot, const std::string& k, C& c) {
  const toml::node* n = ot.raw(k);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a) ot.fail(k, "expected an array of [i, j] particle index pairs");
  for (const auto& e : *a) {
    const toml::array* pr = e.as_array();
    if (!pr || pr->size() != 2 || !(*pr)[0].is_integer() || !(*pr)[1].is_integer())
      ot.fail(k, "expected an array of [i, j] particle index pairs");
    const long i = *(*pr)[0].value<int64_t>(), j = *(*pr)[1].value<int64_t>();
    const long n_p = static_cast<long>(c.sim.particles.size());
    if (i < 0 || j < 0 || i >= n_p || j >= n_p || i == j)
      ot.fail(k, "pair [" + std::to_string(i) + ", " + std::to_string(j) + "] must name two different particles in [0, " +
                     std::to_string(n_p - 1) + "]");
    for (const auto& [a, b] : c.output.pairs)
      if ((long(a) == i && long(b) == j) || (long(a) == j && long(b) == i))
        ot.fail(k, "pair [" + std::to_string(i) + ", " + std::to_string(j) + "] given twice");
    c.output.pairs.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
  }
}

// [output]: results folder, sampling interval, recorded series and pairs.
const Keys<C>& output_keys() {
  static const Keys<C> keys = concat<C>({
      {documented<C>({"output.directory", "string", "`results/<name>`", "not empty", "results folder; an existing one is never replaced unless `--overwrite`"},
                     [](CheckedTable& t, const std::string& k, C& c) {
                       c.output.directory = t.string(k, "results/" + c.name);
                       if (c.output.directory.empty()) t.fail(k, "must not be empty");
                     })},
      nest(&C::output, Keys<O>{
          integer("output.interval", &O::interval, 1, 1'000'000'000, "100", "steps between samples of the time series"),
          flag("output.energy", &O::energy, "true", "record the energy series"),
          flag("output.walls", &O::walls, "true", "record the wall series"),
          flag("output.equilibrium", &O::equilibrium, "true", "record the equilibrium ratios"),
      }),
      {documented<C>({"output.pairs", "array of [i, j]", "[]", "distinct particle indices", "record normal force and overlap of these ball-ball pairs"}, read_pairs)},
      nest(&C::output, Keys<O>{
          integer("output.dump_interval", &O::dump_interval, 0, 1'000'000'000, "0", "steps between dumps (dumps/dump_NNNNNNNNN.h5: particles with id, position, velocity, spin, radius; ball-ball and ball-wall contacts with ids, contact point, normal and tangential force vectors, overlap, bonded flag); 0: none"),
          integer("output.vtp_interval", &O::vtp_interval, 0, 1'000'000'000, "0", "steps between ParaView snapshots (particles_NNNNNNNNN.vtp, listed with their times in particles.pvd); 0: only the final state"),
          number("output.checkpoint_minutes", &O::checkpoint_minutes, non_negative(), "10", "wall-clock minutes between checkpoints (<dir>.checkpoint/state.bin; a killed run continues with --resume, bit-identically); 0: none"),
      }),
  });
  return keys;
}

}  // namespace

const KeySchema& scene_case_keys() {
  static const KeySchema schema("scene", join({
    docs(scene_keys()),
    {     {"material[].name", "string", "required", "unique", "referenced by particles"}},
    docs(elastic_material_keys("material[].", "0", "ball-ball Coulomb μ (a pair uses the smaller of its two)")),
    {{"material[].damping_ratio", "number", "0", "[0, 1]", "viscous damping β, fraction of critical (needs `contact.damping = \"viscous\"`)"},
     {"material[].restitution", "number", "—", "(0, 1]", "alternative to `damping_ratio`: coefficient of restitution e, mapped exactly to β for the chosen normal law"},
     {"material[].normal_stiffness", "number", "required for `normal = \"linear\"`", "(0, inf)", "ball's normal spring [N/m] (pairs: springs in series; walls: the ball's)"},
     {"material[].shear_stiffness", "number", "required for `tangential = \"linear\"`", "(0, inf)", "ball's shear spring [N/m]"}},
    docs(particle_keys()),
    docs(particle_file_keys()),
    docs(particle_fill_keys()),
    docs(grain_keys()),
    docs(bond_property_keys("grain[].bond.")),
    docs(wall_keys()),
    docs(output_keys()),
  }));
  return schema;
}

namespace {

// [simulation]: duration, time step, gravity, damping, skin, stop criterion, seed, threads.
void read_simulation(CheckedTable& top, SceneCase& c) {
  CheckedTable st = top.section("simulation", "missing required table [simulation]");
  read_keys(st, scene_keys(), c);
  if (!c.time_step.automatic) c.sim.set_time_step(c.time_step.fixed, "fixed: simulation.time_step");
  if (!c.time_step.automatic && c.time_step.fixed > c.duration)
    st.fail("time_step", "the time step " + exact_number(c.time_step.fixed) + " s is longer than simulation.duration = " +
                             exact_number(c.duration) + " s (allowed: (0, duration])");
  st.finish();
}

// [[material]]: at least one; returns name -> index.
std::map<std::string, int> read_materials(CheckedTable& top, SceneCase& c) {
  const ContactModel& model = c.sim.settings.model;
  std::map<std::string, int> mats;
  for (CheckedTable& mt : top.array_of_tables("material")) {
    Material m = read_material(mt, model);
    if (mats.count(m.name)) mt.fail("name", "material \"" + m.name + "\" defined twice");
    mats[m.name] = static_cast<int>(c.sim.materials.size());
    c.sim.materials.push_back(m);
  }
  if (c.sim.materials.empty()) top.fail("", "no [[material]] defined (at least one is required)");

  return mats;
}

// What `read` makes of the file `file` that the key `path` of `t` names; its errors are that key's.
template <class Read>
auto read_named_file(CheckedTable& t, const std::string& file, Read read) -> decltype(read(file)) {
  try {
    return read(file);
  } catch (const std::runtime_error& e) {
    t.fail("path", e.what());
  }
}

// Particles: [[particle]], [[particle_file]], [[particle_fill]], [[grain]], in this order.
void read_particles(CheckedTable& top, SceneCase& c, const std::map<std::string, int>& mats, const std::string& path) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  for (CheckedTable& pt : top.array_of_tables("particle")) {
    const std::uint16_t mat = material_index(pt, mats);
    ParticleSpec p;
    read_keys(pt, particle_keys(), p);
    pt.finish();
    c.sim.particles.add_sphere(p.position, p.radius, c.sim.materials[mat].density, mat, p.velocity, p.angular_velocity,
                               p.fixed ? (kFixedTranslation | kFixedRotation) : 0);
  }
  for (CheckedTable& pf : top.array_of_tables("particle_file")) {
    const std::uint16_t mat = material_index(pf, mats);
    FileSpec spec;
    read_keys(pf, particle_file_keys(), spec);
    pf.finish();
    const PackingFile pk = read_named_file(pf, spec.path, [](const std::string& f) { return read_packing_file(f); });
    for (std::size_t i = 0; i < pk.radii.size(); ++i)
      c.sim.particles.add_sphere(pk.centres[i] + spec.offset, pk.radii[i], c.sim.materials[mat].density, mat);
  }
  for (CheckedTable& fb : top.array_of_tables("particle_fill")) fill_box(fb, c, material_index(fb, mats), rng);
  // [[grain]]: a macrograin from a grain file, its bonds installed with the given properties
  for (CheckedTable& gt : top.array_of_tables("grain")) {
    const std::uint16_t mat = material_index(gt, mats);
    FileSpec spec;
    read_keys(gt, grain_keys(), spec);
    auto bt = gt.table("bond");
    if (!bt) gt.fail("", "missing required table [grain.bond] (bond properties)");
    const BondProperties bp = read_bond_properties(*bt);
    bt->finish();
    gt.finish();
    const GrainGeometry g = read_named_file(gt, spec.path, [](const std::string& f) { return read_grain_file(f); });
    const std::uint32_t base = static_cast<std::uint32_t>(c.sim.particles.size());
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < g.radii.size(); ++i) {
      members.push_back(static_cast<std::uint32_t>(c.sim.particles.add_sphere(g.centres[i] + spec.offset, g.radii[i],
                                                                              c.sim.materials[mat].density, mat)));
    }
    for (const auto& [i, j] : g.bonds) c.sim.bonds.add(c.sim.particles, base + i, base + j, bp);
    if (spec.clump) c.clumps_to_make.push_back(members);
  }
  check_memory_estimate(path, double(c.sim.particles.size()), kBytesPerParticle, "particles");
  if (c.sim.particles.size() == 0)
    top.fail("", "no particles: add [[particle]], [[particle_file]], [[particle_fill]] or [[grain]]");

}

// [[wall]]: rigid planes, infinite or finite rectangles.
void read_walls(CheckedTable& top, SceneCase& c) {
  std::map<std::string, int> wall_names;
  for (CheckedTable& wt : top.array_of_tables("wall")) {
    Wall w;
    w.name = wt.string("name", "wall" + std::to_string(c.sim.walls().size()));
    if (wall_names.count(w.name)) wt.fail("name", "wall \"" + w.name + "\" defined twice");
    // the name is a group of results.h5 (/series/walls/<name>/...) and a column name
    const bool plain = !w.name.empty() && w.name != "." && w.name != ".." &&
                       w.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.") == std::string::npos;
    if (!plain) wt.fail("name", "\"" + w.name + "\" (allowed: letters, digits, '_', '-', '.'; not empty, not '.' or '..')");
    wall_names[w.name] = 1;
    read_keys(wt, wall_keys(), w);
    if (wt.has("size")) {
      const auto size = wt.numbers("size", 2, positive());
      w.finite = true;
      w.half_u = 0.5 * size[0];
      w.half_v = 0.5 * size[1];
      w.axis_u = direction(wt.vec3("axis_u"));
      if (w.axis_u == Vec3{}) wt.fail("axis_u", "must be a non-zero vector");
      const Vec3 in_plane = w.axis_u - dot(w.axis_u, w.normal) * w.normal;
      if (!(norm(in_plane) > 1e-12)) wt.fail("axis_u", "must not be parallel to the normal");
    } else if (wt.has("axis_u")) {
      wt.fail("axis_u", "only for finite walls (give size = [length_u, length_v] too)");
    }
    wt.finish();
    c.sim.add_wall(w);
  }

}

}  // namespace

SceneCase read_scene_case(const std::string& path, const CaseOverrides& overrides) {
  SceneCase c;
  CaseFile<SceneCase> f(c, path, scene_case_keys(), scene_keys(), overrides);
  CheckedTable& top = f.top;
  read_table(top, "contact", scene_keys(), c);
  read_simulation(top, c);
  const std::map<std::string, int> mats = read_materials(top, c);
  read_particles(top, c, mats, path);
  read_walls(top, c);
  read_table(top, "output", output_keys(), c);
  top.finish();
  return c;
}

}  // namespace crushlab
