// crushlab.Simulation: the DEM engine (dem/engine/simulation.hpp) driven from Python, scripted like
// YADE or PFC's Python: materials, spheres and walls added by hand, the time loop run in chunks with a
// callback every N steps (YADE's PyRunner), and the structure-of-arrays state as NumPy arrays that
// VIEW the engine's arrays (no copy): positions, velocities, angular_velocities (writable, (n, 3)),
// forces, torques (read-only, (n, 3)), radii, masses (read-only, (n,)). Each view holds a reference
// to the Simulation (py::array's base), so the engine's memory stays alive while a view exists, even
// after `del sim`. The particle arrays never move after the set-up is frozen: the first view or the
// first run freezes it (add_sphere / add_wall / add_material are refused afterwards), so a view
// cannot dangle. docs/python.md, "Simulation".
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/simulation.hpp"
#include "engine/time_step_policy.hpp"

namespace py = pybind11;
using namespace crushlab;

namespace {

// The Python object: the engine and what the binding must know about its life cycle.
struct PySimulation {
  Simulation sim;
  bool initialized = false;
  bool frozen = false;  // a view was handed out or the run started: the particle arrays must not move
  bool stepping = false;  // the engine steps with the GIL released: another thread must not step it too
  bool provisional_dt = false;  // auto_time_step initialised with a stand-in step and found no estimate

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
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PyWall>(m, "Wall", "A wall of a Simulation (Simulation.add_wall); keeps the Simulation alive.")
      .def_property(
          "velocity", [](const PyWall& w) { return tuple_of(w.wall().velocity); },
          [](const PyWall& w, const py::object& v) { w.wall().velocity = vec3_of(v, "Wall.velocity"); },
          "Prescribed translational velocity [m/s]; settable between runs (the wall moves by it every step).")
      .def_property_readonly("point", [](const PyWall& w) { return tuple_of(w.wall().point); }, "A point of the plane [m] (moves with the wall).")
      .def_property_readonly("normal", [](const PyWall& w) { return tuple_of(w.wall().normal); })
      .def_property_readonly("force", [](const PyWall& w) { return tuple_of(w.wall().force); },
                             "Force of the particles on the wall at the last step [N].")
      .def_property_readonly("contacts", [](const PyWall& w) { return w.wall().contacts; })
      .def_property_readonly("work", [](const PyWall& w) { return w.wall().work; }, "Work done by the wall on the particles [J].")
      .def_property_readonly("name", [](const PyWall& w) { return w.wall().name; })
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
            if (!(E > 0) || !(nu > -1 && nu < 0.5) || !(density > 0) || !(friction >= 0) || !(damping_ratio >= 0))
              throw py::value_error("Simulation.add_material: need E > 0, -1 < nu < 0.5, density > 0, friction >= 0, damping_ratio >= 0");
            Material mat;
            mat.name = name.empty() ? "material " + std::to_string(p.sim.materials.size()) : name;
            mat.young_modulus = E, mat.poisson_ratio = nu, mat.density = density, mat.friction = friction;
            mat.damping_ratio = damping_ratio;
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
             const std::string& name) {
            PySimulation& p = self.cast<PySimulation&>();
            p.require_setup("add_wall");
            Wall w;
            w.point = vec3_of(point, "add_wall(point)");
            w.normal = vec3_of(normal, "add_wall(normal)");
            if (!(norm(w.normal) > 0)) throw py::value_error("Simulation.add_wall: the normal must not be zero");
            w.velocity = vec3_of(velocity, "add_wall(velocity)");
            w.friction = friction;
            w.name = name.empty() ? "wall " + std::to_string(p.sim.walls().size()) : name;
            return PyWall{self, p.sim.add_wall(w)};
          },
          py::arg("point"), py::arg("normal"), py::arg("friction") = 0.0, py::arg("velocity") = py::make_tuple(0.0, 0.0, 0.0),
          py::arg("name") = "", "Adds an infinite plane wall (the normal points to the particles); returns a Wall.")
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
