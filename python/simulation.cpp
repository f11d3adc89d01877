// crushlab.Simulation: the DEM engine (dem/engine/simulation.hpp) driven from Python, scripted like
// YADE or PFC's Python: materials, spheres and walls added by hand, the time loop run in chunks with a
// callback every N steps (YADE's PyRunner), and the structure-of-arrays state as NumPy arrays that
// VIEW the engine's arrays (no copy): positions, velocities, angular_velocities (writable, (n, 3)),
// forces, torques (read-only, (n, 3)), radii, masses (read-only, (n,)). Each view holds a reference
// to the Simulation (py::array's base), so the engine's memory stays alive while a view exists, even
// after `del sim`. The particle arrays never move after the set-up is frozen: the first view or the
// first run freezes it (add_sphere / add_wall / add_material are refused afterwards), so a view
// cannot dangle. Also: a Simulation from a scene case (from_case: the case reader and set-up of
// `crushlab run`, scene/scene_run.hpp), clumps (add_clump, clump_* views), servo-controlled walls
// (Wall.set_servo: the engine's servo of walls/wall.hpp), and the lists that change length as the
// run goes — contacts(), wall_contacts(), bonds() — as crushlab.results.Table copies.
// docs/python.md, "Simulation".
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <unordered_set>
#include <cstddef>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"
#include "io/case_error.hpp"
#include "io/case_override.hpp"
#include "scene/scene_case.hpp"
#include "scene/scene_run.hpp"
#include "setup/shared_keys.hpp"
#include "study.hpp"

namespace py = pybind11;
using namespace crushlab;

namespace {

// The Python object: the engine and what the binding must know about its life cycle.
struct PySimulation {
  // The engine lives in a scene case: from_case reads one (and keeps its duration, name ...); a
  // Simulation built by hand has an empty one (has_case false).
  SceneCase scene;
  Simulation& sim = scene.sim;
  bool has_case = false;
  bool initialized = false;
  bool frozen = false;  // a view was handed out or the run started: the particle arrays must not move
  bool stepping = false;  // the engine steps with the GIL released: another thread must not step it too
  bool provisional_dt = false;  // auto_time_step initialised with a stand-in step and found no estimate
  std::unordered_set<std::uint64_t> bonded;  // (smaller, larger) index pairs of sim.bonds[0, bonds_seen)
  std::size_t bonds_seen = 0;

  // Whether i and j are bonded already (by add_bond or by the case): a second bond of the same
  // pair would double its stiffness and strength; grain files refuse it too.
  bool bonded_pair(std::uint32_t i, std::uint32_t j) {
    auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
    for (; bonds_seen < sim.bonds.size(); ++bonds_seen) bonded.insert(key(sim.bonds.first[bonds_seen], sim.bonds.second[bonds_seen]));
    return bonded.count(key(i, j)) > 0;
  }

  void require_setup(const char* what) const {
    if (frozen)
      throw std::runtime_error(std::string("Simulation.") + what + ": the set-up is frozen (" +
                               (initialized ? "the simulation has run" : "a state array was taken") +
                               "); add every material, sphere, bond and wall first");
  }
  void ensure_initialized() {
    if (initialized) return;
    if (!(sim.time_step() > 0.0))
      throw std::runtime_error("Simulation.run: no time step; call set_time_step(dt, reason) or auto_time_step()");
    sim.initialize();
    frozen = initialized = true;
  }
  void check_time_step() const {
    if (provisional_dt) throw std::runtime_error("Simulation.run: no time step (auto_time_step found nothing to estimate from); call set_time_step(dt, reason)");
  }
};

// A wall of a Simulation; keeps the Simulation alive.
struct PyWall {
  py::object owner;  // the PySimulation
  WallHandle handle;
  Wall& wall() const { return owner.cast<PySimulation&>().sim.wall(handle); }
};

Vec3 vec3_of(const py::handle& obj, const char* what) {
  const py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 3 || !(a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u'))
    throw py::value_error(std::string(what) + ": expected 3 numbers (shape (3,))");
  const auto d = py::array_t<double, py::array::forcecast>::ensure(a);
  return {d.at(0), d.at(1), d.at(2)};
}

py::tuple tuple_of(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

// A NumPy view of n rows of `cols` doubles at data (cols = 0: shape (n,)), owned by `base`.
py::array view(const double* data, std::size_t n, int cols, const py::object& base, bool writable) {
  py::array a = cols == 0 ? py::array(py::dtype::of<double>(), {n}, {sizeof(double)}, data, base)
                          : py::array(py::dtype::of<double>(), {n, static_cast<std::size_t>(cols)},
                                      {cols * sizeof(double), sizeof(double)}, data, base);
  if (!writable) a.attr("flags").attr("writeable") = false;
  return a;
}

template <class V>
py::array vec3_view(Span<V> s, const py::object& self, bool writable) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "a Vec3 array is n x 3 doubles");
  PySimulation& p = self.cast<PySimulation&>();
  p.frozen = true;
  return view(reinterpret_cast<const double*>(s.data()), s.size(), 3, self, writable);
}

py::array scalar_view(Span<const double> s, const py::object& self) {
  self.cast<PySimulation&>().frozen = true;
  return view(s.data(), s.size(), 0, self, false);
}

// Copies an (n, 3) float64 array into a Vec3 array (the setters of positions and velocities).
void assign_vec3(Span<Vec3> dst, const py::handle& src, const char* what) {
  const py::array a = py::array::ensure(src);
  const std::string expected = "(" + std::to_string(dst.size()) + ", 3) float64";
  if (!a || a.dtype().kind() != 'f' || a.itemsize() != 8)
    throw py::value_error(std::string("Simulation.") + what + ": expected a " + expected + " array, got dtype " +
                          (a ? std::string(py::str(a.dtype())) : std::string("(not an array)")));
  if (a.ndim() != 2 || a.shape(0) != static_cast<py::ssize_t>(dst.size()) || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw py::value_error(std::string("Simulation.") + what + ": expected shape " + expected + ", got " + shape +
                          (a.ndim() == 1 ? ",)" : ")"));
  }
  const auto c = py::array_t<double, py::array::c_style>::ensure(a);
  const double* d = c.data();
  if (static_cast<const void*>(d) == static_cast<const void*>(dst.data())) return;  // the view itself
  for (std::size_t i = 0; i < dst.size(); ++i) dst[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
}

// --- lists that change length during a run: copies, as crushlab.results.Table ----------------------

// Columns of one Table (crushlab/results.py): name -> NumPy array, with its unit ("-": dimensionless).
struct TableBuilder {
  std::size_t rows;
  py::dict columns, units;
  template <class T>
  T* column(const char* name, int cols, const char* unit) {
    py::array_t<T> a = cols == 0 ? py::array_t<T>(rows) : py::array_t<T>({rows, static_cast<std::size_t>(cols)});
    columns[name] = a;
    units[name] = unit;
    return a.mutable_data();
  }
  double* vec3(const char* name, const char* unit) { return column<double>(name, 3, unit); }
  double* scalar(const char* name, const char* unit) { return column<double>(name, 0, unit); }
  std::int64_t* index(const char* name) { return column<std::int64_t>(name, 0, "-"); }
  py::object table() const { return py::module_::import("crushlab.results").attr("Table")(columns, units); }
};

void put(double* out, std::size_t k, const Vec3& v) { out[3 * k] = v.x, out[3 * k + 1] = v.y, out[3 * k + 2] = v.z; }

// f split along the unit normal n: the normal part (n, 3) and the tangential part (n, 3) of row k;
// returns the normal component f . n.
double split(const Vec3& f, const Vec3& n, double* normal_part, double* tangential_part, std::size_t k) {
  const double fn = dot(f, n);
  put(normal_part, k, fn * n);
  put(tangential_part, k, f - fn * n);
  return fn;
}

// The ball-ball contacts at the last force evaluation (Simulation::ball_ball_contact_list).
py::object contacts_table(const Simulation& s) {
  const Simulation::ContactList c = s.ball_ball_contact_list();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bonded;  // intact bonds, sorted
  for (std::size_t b = 0; b < s.bonds.size(); ++b)
    if (s.bonds.failure[b] == BondFailure::kIntact)
      bonded.push_back({std::min(s.bonds.first[b], s.bonds.second[b]), std::max(s.bonds.first[b], s.bonds.second[b])});
  std::sort(bonded.begin(), bonded.end());
  TableBuilder t{c.first.size(), {}, {}};
  std::int64_t *first = t.index("first"), *second = t.index("second");
  double *f = t.vec3("force_on_first", "N"), *fn = t.vec3("normal_force_on_first", "N");
  double *ft = t.vec3("tangential_force_on_first", "N"), *normal = t.vec3("normal", "-");
  double *point = t.vec3("point", "m"), *overlap = t.scalar("overlap", "m"), *magnitude = t.scalar("normal_force", "N");
  bool* is_bonded = t.column<bool>("bonded", 0, "-");
  for (std::size_t k = 0; k < t.rows; ++k) {
    const std::uint32_t i = c.first[k], j = c.second[k];
    const Vec3 n = normalized(s.particles.position[j] - s.particles.position[i]);
    first[k] = i, second[k] = j;
    put(f, k, c.force_on_first[k]);
    put(normal, k, n);
    put(point, k, c.point[k]);
    overlap[k] = c.overlap[k];
    magnitude[k] = -split(c.force_on_first[k], n, fn, ft, k);  // compression > 0
    is_bonded[k] = std::binary_search(bonded.begin(), bonded.end(), std::make_pair(std::min(i, j), std::max(i, j)));
  }
  return t.table();
}

// The ball-wall contacts (Simulation::wall_contact_list).
py::object wall_contacts_table(const Simulation& s) {
  const Simulation::WallContactList c = s.wall_contact_list();
  TableBuilder t{c.wall.size(), {}, {}};
  std::int64_t *wall = t.index("wall"), *particle = t.index("particle");
  double *f = t.vec3("force_on_particle", "N"), *fn = t.vec3("normal_force_on_particle", "N");
  double *ft = t.vec3("tangential_force_on_particle", "N"), *point = t.vec3("point", "m");
  double *overlap = t.scalar("overlap", "m"), *magnitude = t.scalar("normal_force", "N");
  for (std::size_t k = 0; k < t.rows; ++k) {
    wall[k] = c.wall[k].index(), particle[k] = c.particle[k];
    put(f, k, c.force_on_particle[k]);
    put(point, k, c.point[k]);
    overlap[k] = c.overlap[k];
    magnitude[k] = split(c.force_on_particle[k], s.wall(c.wall[k]).normal, fn, ft, k);  // the wall pushes along its normal
  }
  return t.table();
}

// Every parallel bond (BondStore order), intact or broken: its balls, section, strengths, state.
py::object bonds_table(const Simulation& s) {
  const BondStore& b = s.bonds;
  TableBuilder t{b.size(), {}, {}};
  std::int64_t *first = t.index("first"), *second = t.index("second");
  std::uint8_t* failure = t.column<std::uint8_t>("failure", 0, "-");
  double *radius = t.scalar("radius", "m"), *kn = t.scalar("normal_stiffness", "Pa/m"), *ks = t.scalar("shear_stiffness", "Pa/m");
  double *sc = t.scalar("tensile_strength", "Pa"), *tc = t.scalar("shear_strength", "Pa");
  double *fn = t.scalar("normal_force", "N"), *fs = t.vec3("shear_force", "N");
  double *twist = t.scalar("twist", "N m"), *bending = t.vec3("bending", "N m");
  for (std::size_t k = 0; k < t.rows; ++k) {
    first[k] = b.first[k], second[k] = b.second[k], failure[k] = static_cast<std::uint8_t>(b.failure[k]);
    radius[k] = b.radius[k], kn[k] = b.kn[k], ks[k] = b.ks[k], sc[k] = b.sigma_c[k], tc[k] = b.tau_c[k];
    fn[k] = b.state[k].normal_force, twist[k] = b.state[k].twist;
    put(fs, k, b.state[k].shear_force);
    put(bending, k, b.state[k].bending);
  }
  return t.table();
}

// The bonds' BondState array as a structured NumPy view (no copy; read-only).
py::array bond_states_view(const py::object& self) {
  static_assert(sizeof(BondState) == 8 * sizeof(double) && offsetof(BondState, shear_force) == 8 &&
                    offsetof(BondState, twist) == 32 && offsetof(BondState, bending) == 40,
                "BondState is normal_force, shear_force[3], twist, bending[3] (doubles)");
  PySimulation& p = self.cast<PySimulation&>();
  p.frozen = true;
  const py::object np = py::module_::import("numpy");
  py::list fields;  // numpy.dtype([(name, type[, shape]) ...])
  fields.append(py::make_tuple("normal_force", "<f8")), fields.append(py::make_tuple("shear_force", "<f8", 3));
  fields.append(py::make_tuple("twist", "<f8")), fields.append(py::make_tuple("bending", "<f8", 3));
  const py::dtype dt = py::reinterpret_borrow<py::dtype>(np.attr("dtype")(fields));
  const Span<const BondState> st = p.sim.bond_states();
  py::array a(dt, {st.size()}, {sizeof(BondState)}, st.data(), self);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// Simulation.from_case(case): a scene case (a path or a crushlab.Case with its overrides) read and
// set up by the code of `crushlab run` (scene/scene_run.hpp's set_up_scene).
std::unique_ptr<PySimulation> from_case(const py::object& case_obj, int threads, bool report) {
  const py::object os = py::module_::import("os");
  const bool is_case = py::hasattr(case_obj, "overrides") && py::hasattr(case_obj, "file");
  const std::string file = py::str(os.attr("fspath")(is_case ? case_obj.attr("file") : case_obj));
  CaseOverrides overrides;
  if (is_case)
    for (const py::handle o : case_obj.attr("overrides")) overrides.push_back(parse_case_override(py::str(o)));
  const std::string kind = case_kind(file);
  if (kind != "scene")
    throw CaseError(file + ": Simulation.from_case takes a scene case (the case of `crushlab run`), this is a " + kind + " case");
  if (threads < 0) throw py::value_error("Simulation.from_case: threads must be >= 0 (0: the case's)");
  auto p = std::make_unique<PySimulation>();
  p->scene = read_scene_case(file, overrides);
  set_up_scene(p->scene, threads, report);
  if (report) std::fflush(stdout);
  p->has_case = true;
  p->initialized = p->frozen = true;
  return p;
}

py::dict scene_info(const PySimulation& p) {
  const SceneCase& c = p.scene;
  py::dict d;
  d["name"] = c.name, d["file"] = c.file, d["duration"] = c.duration, d["stop_at_equilibrium"] = c.stop_at_equilibrium;
  d["time_step_check_interval"] = c.time_step_check_interval, d["seed"] = c.seed, d["threads"] = c.threads;
  d["output_directory"] = c.output.directory;
  return d;
}

// Turns spheres into one rigid clump (clumps/clump_store.hpp) before the set-up is frozen.
std::size_t add_clump(PySimulation& p, const std::vector<std::int64_t>& members) {
  p.require_setup("add_clump");
  const std::size_t n = p.sim.particles.size();
  if (members.empty()) throw py::value_error("Simulation.add_clump: no members (give the indices of its spheres)");
  std::vector<std::uint32_t> list;
  for (std::int64_t i : members) {
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw py::value_error("Simulation.add_clump: sphere " + std::to_string(i) + " is not one of the " + std::to_string(n) + " spheres");
    const auto u = static_cast<std::uint32_t>(i);
    if (std::find(list.begin(), list.end(), u) != list.end() ||
        (u < p.sim.clumps.clump_of.size() && p.sim.clumps.clump_of[u] >= 0))
      throw py::value_error("Simulation.add_clump: sphere " + std::to_string(i) + " is already in a clump");
    list.push_back(u);
  }
  return p.sim.clumps.make_clump(p.sim.particles, list);
}

void set_servo(const PyWall& w, double target_stress, double area, double max_speed, double relaxation) {
  if (!std::isfinite(target_stress) || !(area > 0) || !std::isfinite(area) || !(max_speed > 0) || !std::isfinite(max_speed) ||
      !(relaxation > 0 && relaxation < 1))
    throw py::value_error("Wall.set_servo: need a finite target_stress, area > 0, max_speed > 0 and 0 < relaxation < 1");
  Wall& x = w.wall();
  x.servo = true, x.target_stress = target_stress, x.area = area, x.max_speed = max_speed, x.relaxation = relaxation;
}

// run(steps=N) or run(until=t), with callback(sim) after every `every` steps of this run (not after
// a shorter last chunk). The GIL
// is released while the engine steps; an exception of the callback stops the run and propagates
// (with its traceback); Ctrl-C is checked between chunks.
void run(py::object self, py::object steps_obj, py::object until_obj, long every, py::object callback) {
  PySimulation& p = self.cast<PySimulation&>();
  if (steps_obj.is_none() == until_obj.is_none())
    throw py::value_error("Simulation.run: give exactly one of steps=N or until=t");
  if (!callback.is_none() && every <= 0) throw py::value_error("Simulation.run: a callback needs every=N > 0 steps");
  if (!callback.is_none() && !PyCallable_Check(callback.ptr())) throw py::type_error("Simulation.run: callback is not callable");
  p.check_time_step();
  p.ensure_initialized();
  Simulation& sim = p.sim;
  // A state set from Python (positions, velocities) is checked before the engine steps it, and the
  // state after: a NaN or inf never runs on silently (the CLI's runs end with exit 4 the same way).
  auto refuse_non_finite = [&](const char* when) {
    if (const std::string bad = sim.first_non_finite(); !bad.empty())
      throw RunFailed("Simulation.run: non-finite state " + std::string(when) + " (step " + std::to_string(sim.step_count()) + "): " + bad);
  };
  refuse_non_finite("before the run");
  long total;
  if (!steps_obj.is_none()) {
    total = steps_obj.cast<long>();
    if (total < 0) throw py::value_error("Simulation.run: steps must be >= 0");
  } else {
    const double until = until_obj.cast<double>();
    if (!std::isfinite(until)) throw py::value_error("Simulation.run: until must be finite");
    // steps until time >= until (within half a step)
    const double remaining = (until - sim.time()) / sim.time_step();
    total = remaining > 0.5 ? static_cast<long>(std::ceil(remaining - 0.5)) : 0;
  }
  const long chunk = callback.is_none() ? 1000 : every;  // Ctrl-C is checked between chunks
  for (long done = 0; done < total;) {
    const long n = std::min(chunk, total - done);
    if (p.stepping) throw std::runtime_error("Simulation.run: this simulation is already stepping in another thread");
    {
      struct Stepping {
        bool& flag;
        ~Stepping() { flag = false; }
      } stepping{p.stepping = true};
      py::gil_scoped_release nogil;
      sim.run(n);
    }
    done += n;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!callback.is_none() && n == every) callback(self);
  }
  refuse_non_finite("after the run");
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PyWall>(m, "Wall", "A wall of a Simulation (Simulation.add_wall); keeps the Simulation alive.")
      .def_property(
          "velocity", [](const PyWall& w) { return tuple_of(w.wall().velocity); },
          [](const PyWall& w, const py::object& v) { w.wall().velocity = vec3_of(v, "Wall.velocity"); },
          "Prescribed translational velocity [m/s]; settable between runs (the wall moves by it every step).")
      .def_property(
          "point", [](const PyWall& w) { return tuple_of(w.wall().point); },
          [](const PyWall& w, const py::object& x) { w.wall().point = vec3_of(x, "Wall.point"); },
          "A point of the plane [m] (moves with the wall); settable between runs (a jump: the contacts follow at the next step).")
      .def_property_readonly("normal", [](const PyWall& w) { return tuple_of(w.wall().normal); })
      .def_property_readonly("force", [](const PyWall& w) { return tuple_of(w.wall().force); },
                             "Force of the particles on the wall at the last step [N].")
      .def_property_readonly("contacts", [](const PyWall& w) { return w.wall().contacts; })
      .def_property_readonly("work", [](const PyWall& w) { return w.wall().work; }, "Work done by the wall on the particles [J].")
      .def_property_readonly("name", [](const PyWall& w) { return w.wall().name; })
      .def("set_servo", &set_servo, py::arg("target_stress"), py::arg("area"), py::arg("max_speed"), py::arg("relaxation") = 0.5,
           "Stress control by the engine (walls/wall.hpp): before every step the wall's velocity along its normal is "
           "G (target_stress - stress), G = relaxation * area / (sum of its contacts' normal stiffnesses * dt), at most "
           "max_speed [m/s] (and max_speed towards the particles without contacts); stress = -force . normal / area "
           "[Pa], compression > 0. Area [m^2] settable later (Wall.area).")
      .def("stop_servo", [](const PyWall& w) {
             w.wall().servo = false;
             w.wall().velocity = Vec3{};
           }, "Ends the stress control: the wall stops (velocity 0) until a velocity is set.")
      .def_property_readonly("servo", [](const PyWall& w) { return w.wall().servo; }, "Is the wall stress-controlled (set_servo)?")
      .def_property(
          "target_stress", [](const PyWall& w) { return w.wall().target_stress; },
          [](const PyWall& w, double v) {
            if (!std::isfinite(v)) throw py::value_error("Wall.target_stress: must be finite");
            w.wall().target_stress = v;
          },
          "Servo target [Pa], compression > 0; settable between runs (a stress path).")
      .def_property(
          "area", [](const PyWall& w) { return w.wall().area; },
          [](const PyWall& w, double v) {
            if (!(v > 0) || !std::isfinite(v)) throw py::value_error("Wall.area: must be > 0");
            w.wall().area = v;
          },
          "Loaded area of the stress [m^2]; update it as the specimen deforms.")
      .def_property_readonly("max_speed", [](const PyWall& w) { return w.wall().max_speed; }, "Servo speed cap [m/s].")
      .def_property_readonly("relaxation", [](const PyWall& w) { return w.wall().relaxation; })
      .def_property_readonly("stress", [](const PyWall& w) { return w.wall().stress(); },
                             "-force . normal / area [Pa] (0 without an area): the stress the servo controls.")
      .def_property_readonly("stiffness_sum", [](const PyWall& w) { return w.wall().stiffness_sum; },
                             "Sum of the normal tangent stiffnesses of its contacts [N/m].")
      .def_property_readonly("finite", [](const PyWall& w) { return w.wall().finite; })
      .def_property_readonly("index", [](const PyWall& w) { return w.handle.index(); });

  py::class_<PySimulation>(m, "Simulation",
                           "The DEM engine: add materials, spheres and walls, set the time step, run; the state as "
                           "NumPy views (docs/python.md, Simulation).")
      .def(py::init([](const py::object& gravity, double local_damping) {
             auto p = std::make_unique<PySimulation>();
             p->sim.settings.gravity = vec3_of(gravity, "Simulation(gravity)");
             p->sim.settings.local_damping = local_damping;
             return p;
           }),
           py::arg("gravity") = py::make_tuple(0.0, 0.0, 0.0), py::arg("local_damping") = 0.0)
      .def(
          "add_material",
          [](PySimulation& p, double E, double nu, double density, double friction, double damping_ratio, const std::string& name) {
            p.require_setup("add_material");
            Material mat;
            mat.name = name.empty() ? "material " + std::to_string(p.sim.materials.size()) : name;
            mat.young_modulus = E, mat.poisson_ratio = nu, mat.density = density, mat.friction = friction;
            mat.damping_ratio = damping_ratio;
            // the scene case's ranges (docs/case_files.md, material[]; setup/shared_keys.hpp kMaterialRanges)
            if (std::string bad = material_range_error(mat); !bad.empty()) {
              // the argument's name first, the case key it stands for beside it
              for (const auto& [key, arg] : {std::pair<std::string, std::string>{"young_modulus", "E"}, {"poisson_ratio", "nu"}})
                if (bad.rfind(key + " ", 0) == 0) bad = arg + " (" + key + ")" + bad.substr(key.size());
              throw py::value_error("Simulation.add_material: " + bad + " (the scene case's ranges: docs/case_files.md)");
            }
            if (damping_ratio > 0) p.sim.settings.model.damping = DampingLaw::kViscous;
            p.sim.materials.push_back(mat);
            return p.sim.materials.size() - 1;
          },
          py::arg("E"), py::arg("nu"), py::arg("density"), py::arg("friction") = 0.0, py::arg("damping_ratio") = 0.0,
          py::arg("name") = "", "Adds a material (Hertz-Mindlin contacts); returns its index.")
      .def(
          "add_sphere",
          [](PySimulation& p, const py::object& position, double radius, std::size_t material, const py::object& velocity) {
            p.require_setup("add_sphere");
            if (material >= p.sim.materials.size())
              throw py::value_error("Simulation.add_sphere: material " + std::to_string(material) + " is not defined (" +
                                    std::to_string(p.sim.materials.size()) + " materials)");
            if (!(radius > 0) || !std::isfinite(radius)) throw py::value_error("Simulation.add_sphere: radius must be > 0");
            const std::size_t i = p.sim.particles.add_sphere(vec3_of(position, "add_sphere(position)"), radius,
                                                             p.sim.materials[material].density, static_cast<std::uint16_t>(material),
                                                             vec3_of(velocity, "add_sphere(velocity)"));
            p.sim.particles.id[i] = static_cast<std::uint32_t>(i);
            return i;
          },
          py::arg("position"), py::arg("radius"), py::arg("material") = 0, py::arg("velocity") = py::make_tuple(0.0, 0.0, 0.0),
          "Adds a solid sphere of the material's density; returns its index (the row of the state arrays).")
      .def(
          "add_wall",
          [](py::object self, const py::object& point, const py::object& normal, double friction, const py::object& velocity,
             const std::string& name, const py::object& size, const py::object& axis_u) {
            PySimulation& p = self.cast<PySimulation&>();
            p.require_setup("add_wall");
            Wall w;
            w.point = vec3_of(point, "add_wall(point)");
            w.normal = vec3_of(normal, "add_wall(normal)");
            if (!(norm(w.normal) > 0)) throw py::value_error("Simulation.add_wall: the normal must not be zero");
            w.velocity = vec3_of(velocity, "add_wall(velocity)");
            w.friction = friction;
            w.name = name.empty() ? "wall " + std::to_string(p.sim.walls().size()) : name;
            if (!size.is_none()) {  // a finite rectangle, as a scene case's wall[].size / axis_u
              const auto lengths = size.cast<std::vector<double>>();
              if (lengths.size() != 2 || !(lengths[0] > 0) || !(lengths[1] > 0) || !std::isfinite(lengths[0]) || !std::isfinite(lengths[1]))
                throw py::value_error("Simulation.add_wall: size must be 2 lengths > 0 (along axis_u and normal x axis_u)");
              w.finite = true, w.half_u = 0.5 * lengths[0], w.half_v = 0.5 * lengths[1];
              if (axis_u.is_none()) throw py::value_error("Simulation.add_wall: a finite wall (size) needs axis_u");
              w.axis_u = vec3_of(axis_u, "add_wall(axis_u)");
            } else if (!axis_u.is_none()) {
              throw py::value_error("Simulation.add_wall: axis_u is only for finite walls (give size = (length_u, length_v) too)");
            }
            return PyWall{self, p.sim.add_wall(w)};
          },
          py::arg("point"), py::arg("normal"), py::arg("friction") = 0.0, py::arg("velocity") = py::make_tuple(0.0, 0.0, 0.0),
          py::arg("name") = "", py::arg("size") = py::none(), py::arg("axis_u") = py::none(),
          "Adds a plane wall (the normal points to the particles), infinite or, with size = (length_u, length_v) and "
          "axis_u, a rectangle centred at point; returns a Wall.")
      .def_property_readonly(
          "walls",
          [](py::object self) {
            py::list out;
            for (const WallHandle h : self.cast<PySimulation&>().sim.wall_handles()) out.append(PyWall{self, h});
            return out;
          },
          "Every wall, in the order they were added (a scene case's [[wall]] order).")
      .def(
          "wall",
          [](py::object self, const std::string& name) {
            const WallHandle h = self.cast<PySimulation&>().sim.find_wall(name);
            if (!h.valid()) throw py::key_error("Simulation.wall: no wall named '" + name + "'");
            return PyWall{self, h};
          },
          py::arg("name"), "The wall of that name.")
      .def_static("from_case", &from_case, py::arg("case"), py::arg("threads") = 0, py::arg("report") = false,
                  "A scene case (a path or a crushlab.Case with overrides; `crushlab keys scene`) read and set up as "
                  "`crushlab run` does it: particles (spatially sorted in plain ball scenes: see ids), clumps, walls, "
                  "bonds, contact model and the time step of its policy, initialized; nothing is written. threads > 0 "
                  "overrides the case's simulation.threads (OpenMP threads of this process). report prints run's two "
                  "set-up lines. CaseError as the CLI's.")
      .def_property_readonly("scene", [](const PySimulation& p) -> py::object {
             if (!p.has_case) return py::none();
             return scene_info(p);
           }, "From a scene case: {name, file, duration [s], stop_at_equilibrium, time_step_check_interval, seed, threads, "
              "output_directory}; None otherwise.")
      .def(
          "add_clump", &add_clump, py::arg("members"),
          "Makes the spheres `members` one rigid clump (mass, centre and inertia of the members; their velocities give "
          "its momentum); contacts between its members are ignored. Returns the clump index (the row of the clump_* arrays).")
      .def(
          "release_clump",
          [](PySimulation& p, std::size_t c, bool stop_motion) {
            if (c >= p.sim.clumps.size() || !p.sim.clumps.active(c))
              throw py::value_error("Simulation.release_clump: clump " + std::to_string(c) + " is not one of the " +
                                    std::to_string(p.sim.clumps.size()) + " clumps, or released already");
            if (p.initialized) p.sim.release_clump(c, stop_motion);
            else p.sim.clumps.release(p.sim.particles, c);
          },
          py::arg("clump"), py::arg("stop_motion") = false,
          "Releases a clump into free spheres with its rigid-body velocities (stop_motion: at rest); its row stays (mass 0).")
      .def_property_readonly("clump_count", [](const PySimulation& p) { return p.sim.clumps.size(); })
      .def_property_readonly(
          "clump_of",
          [](const PySimulation& p) {
            const std::size_t n = p.sim.particles.size();
            py::array_t<std::int32_t> out(n);
            for (std::size_t i = 0; i < n; ++i)
              out.mutable_data()[i] = i < p.sim.clumps.clump_of.size() ? p.sim.clumps.clump_of[i] : -1;
            return out;
          },
          "Per sphere: its clump, -1 a free sphere (a copy).")
      .def_property_readonly("clump_positions", [](py::object self) { return vec3_view(Span<const Vec3>(self.cast<PySimulation&>().sim.clumps.position), self, false); },
                             "(clumps, 3) read-only view of the clumps' centres of mass [m].")
      .def_property_readonly("clump_velocities", [](py::object self) { return vec3_view(Span<Vec3>(self.cast<PySimulation&>().sim.clumps.velocity), self, true); },
                             "(clumps, 3) view of the clumps' velocities [m/s], writable.")
      .def_property_readonly("clump_angular_velocities", [](py::object self) { return vec3_view(Span<const Vec3>(self.cast<PySimulation&>().sim.clumps.angular_velocity), self, false); },
                             "(clumps, 3) read-only view of the clumps' angular velocities [rad/s] (world frame).")
      .def_property_readonly("clump_forces", [](py::object self) { return vec3_view(Span<const Vec3>(self.cast<PySimulation&>().sim.clumps.force), self, false); },
                             "(clumps, 3) read-only view of the force summed over each clump's members [N].")
      .def_property_readonly("clump_torques", [](py::object self) { return vec3_view(Span<const Vec3>(self.cast<PySimulation&>().sim.clumps.torque), self, false); },
                             "(clumps, 3) read-only view of the torque about each clump's centre of mass [N m].")
      .def_property_readonly("clump_masses", [](py::object self) { return scalar_view(self.cast<PySimulation&>().sim.clumps.mass, self); },
                             "(clumps,) read-only view of the clumps' masses [kg] (0: released).")
      .def("contacts", [](const PySimulation& p) { return contacts_table(p.sim); },
           "The ball-ball contacts at the last force evaluation as a crushlab.results.Table (a copy): first, second "
           "(rows, first < second), force_on_first, normal_force_on_first, tangential_force_on_first (n, 3) [N], normal "
           "(unit, first to second), point [m], overlap [m], normal_force [N] (compression > 0), bonded (an intact bond "
           "joins the pair).")
      .def("wall_contacts", [](const PySimulation& p) { return wall_contacts_table(p.sim); },
           "The ball-wall contacts (a Table copy): wall (Wall.index), particle, force_on_particle, "
           "normal_force_on_particle, tangential_force_on_particle [N], point (on the plane) [m], overlap [m], "
           "normal_force [N] (> 0 pushing).")
      .def("bonds", [](const PySimulation& p) { return bonds_table(p.sim); },
           "Every parallel bond (a Table copy): first, second, failure (0 intact, 1 tension, 2 shear), radius [m], "
           "normal/shear_stiffness [Pa/m], tensile/shear_strength [Pa], and its state on the first ball: normal_force [N] "
           "(compression > 0), shear_force [N], twist [N m], bending [N m].")
      .def_property_readonly("bond_states", &bond_states_view,
                             "(bonds,) read-only structured view of the bond states (no copy): normal_force [N], "
                             "shear_force (3) [N], twist [N m], bending (3) [N m].")
      .def_property_readonly(
          "ids",
          [](py::object self) {
            PySimulation& p = self.cast<PySimulation&>();
            p.frozen = true;
            const auto& id = p.sim.particles.id;
            py::array a(py::dtype::of<std::uint32_t>(), {id.size()}, {sizeof(std::uint32_t)}, id.data(), self);
            a.attr("flags").attr("writeable") = false;
            return a;
          },
          "(n,) read-only view of each row's id: its index in the case file (from_case sorts plain ball scenes in "
          "space) or in the order of add_sphere.")
      .def(
          "add_bond",
          [](PySimulation& p, std::uint32_t i, std::uint32_t j, double kn, double ks, double tensile_strength,
             double shear_strength, double radius_multiplier) {
            p.require_setup("add_bond");
            const std::size_t n = p.sim.particles.size();
            if (i >= n || j >= n || i == j)
              throw py::value_error("Simulation.add_bond: particles " + std::to_string(i) + " and " + std::to_string(j) +
                                    " are not two of the " + std::to_string(n) + " spheres");
            if (!(kn > 0) || !(ks > 0) || !(tensile_strength > 0) || !(shear_strength > 0) || !(radius_multiplier > 0))
              throw py::value_error("Simulation.add_bond: stiffnesses, strengths and radius_multiplier must be > 0");
            if (p.bonded_pair(i, j))
              throw py::value_error("Simulation.add_bond: particles " + std::to_string(i) + " and " + std::to_string(j) +
                                    " are bonded already (one bond per pair)");
            BondProperties b;
            b.radius_multiplier = radius_multiplier, b.normal_stiffness = kn, b.shear_stiffness = ks;
            b.tensile_strength = tensile_strength, b.shear_strength = shear_strength;
            return p.sim.bonds.add(p.sim.particles, i, j, b);
          },
          py::arg("i"), py::arg("j"), py::arg("normal_stiffness"), py::arg("shear_stiffness"),
          py::arg("tensile_strength") = std::numeric_limits<double>::infinity(),
          py::arg("shear_strength") = std::numeric_limits<double>::infinity(), py::arg("radius_multiplier") = 0.5,
          "Adds a parallel bond between spheres i and j at their present distance (stiffnesses per unit area [Pa/m], "
          "strengths [Pa], infinite: unbreakable; bond radius = radius_multiplier x the smaller radius); returns its index.")
      .def_property_readonly(
          "bond_failures",
          [](const PySimulation& p) {
            const std::vector<std::uint8_t> codes = p.sim.bonds.failure_codes();
            py::array_t<std::uint8_t> out(codes.size());
            std::copy(codes.begin(), codes.end(), out.mutable_data());
            return out;
          },
          "Per bond: 0 intact, 1 broken in tension, 2 in shear (a copy).")
      .def(
          "set_time_step",
          [](PySimulation& p, double dt, const std::string& reason) {
            p.sim.set_time_step(dt, reason);
            p.provisional_dt = false;
          },
          py::arg("dt"), py::arg("reason") = "fixed: python", "Sets the time step [s]; `reason` is kept (time_step_reason).")
      .def(
          "auto_time_step",
          [](PySimulation& p, double safety, double steps_per_impact) {
            if (!p.initialized) {  // the estimate needs the contact lists: initialize with a provisional step
              if (!(p.sim.time_step() > 0.0)) p.sim.set_time_step(1.0, "provisional");
              p.ensure_initialized();
            }
            TimeStepPolicy policy;
            policy.safety = safety;
            policy.steps_per_impact = steps_per_impact;
            const TimeStepEstimate e = apply_time_step_policy(p.sim, policy, "python");
            p.provisional_dt = p.sim.time_step_reason() == "provisional";
            if (p.provisional_dt)
              throw std::runtime_error("Simulation.auto_time_step: no stiffness to estimate from; set_time_step(dt, reason)");
            return e.critical;
          },
          py::arg("safety") = 0.8, py::arg("steps_per_impact") = 50.0,
          "Sets the time step from the current contacts and speeds (engine/time_step_policy.hpp); returns the critical step. "
          "Evaluated once: call again to re-evaluate. Freezes the set-up.")
      .def_property_readonly("time_step", [](const PySimulation& p) { return p.sim.time_step(); })
      .def_property_readonly("time_step_reason", [](const PySimulation& p) { return p.sim.time_step_reason(); })
      .def_property_readonly("time", [](const PySimulation& p) { return p.sim.time(); })
      .def_property_readonly("step_count", [](const PySimulation& p) { return p.sim.step_count(); })
      .def_property_readonly("size", [](const PySimulation& p) { return p.sim.particles.size(); })
      .def("__len__", [](const PySimulation& p) { return p.sim.particles.size(); })
      .def("run", &run, py::arg("steps") = py::none(), py::arg("until") = py::none(), py::arg("every") = 0,
           py::arg("callback") = py::none(),
           "run(steps=N) or run(until=t); callback(sim) every `every` steps. A callback that raises stops the run.")
      .def("refresh_contacts", [](PySimulation& p) { if (p.initialized) p.sim.refresh_contacts(); },
           "Rebuilds the contact lists: call after moving particles by more than the skin by hand.")
      .def_property(
          "positions", [](py::object self) { return vec3_view(self.cast<PySimulation&>().sim.positions(), self, true); },
          [](PySimulation& p, const py::object& a) { assign_vec3(p.sim.positions(), a, "positions"); },
          "(n, 3) view of the centres [m], writable; assigning copies an (n, 3) float64 array in.")
      .def_property(
          "velocities", [](py::object self) { return vec3_view(self.cast<PySimulation&>().sim.velocities(), self, true); },
          [](PySimulation& p, const py::object& a) { assign_vec3(p.sim.velocities(), a, "velocities"); },
          "(n, 3) view of the velocities [m/s], writable.")
      .def_property(
          "angular_velocities",
          [](py::object self) { return vec3_view(self.cast<PySimulation&>().sim.angular_velocities(), self, true); },
          [](PySimulation& p, const py::object& a) { assign_vec3(p.sim.angular_velocities(), a, "angular_velocities"); },
          "(n, 3) view of the angular velocities [rad/s], writable.")
      .def_property_readonly(
          "forces", [](py::object self) { return vec3_view(std::as_const(self.cast<PySimulation&>().sim).forces(), self, false); },
          "(n, 3) read-only view of the forces at the last evaluation [N].")
      .def_property_readonly(
          "torques", [](py::object self) { return vec3_view(std::as_const(self.cast<PySimulation&>().sim).torques(), self, false); },
          "(n, 3) read-only view of the torques [N m].")
      .def_property_readonly("radii", [](py::object self) { return scalar_view(self.cast<PySimulation&>().sim.radii(), self); },
                             "(n,) read-only view of the radii [m].")
      .def_property_readonly("masses", [](py::object self) { return scalar_view(self.cast<PySimulation&>().sim.masses(), self); },
                             "(n,) read-only view of the masses [kg].")
      .def(
          "pair_state",
          [](PySimulation& p, std::uint32_t i, std::uint32_t j) {
            if (i >= p.sim.particles.size() || j >= p.sim.particles.size()) throw py::index_error("Simulation.pair_state: no such particle");
            const PairState s = p.sim.pair_state(i, j);
            py::dict d;
            d["normal_force"] = s.normal_force;
            d["overlap"] = s.overlap;
            d["force_on_first"] = tuple_of(s.force_on_first);
            return d;
          },
          py::arg("i"), py::arg("j"), "Normal force [N], overlap [m] and force on i of the pair (i, j), zeros if apart.");
}
