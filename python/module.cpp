// _crushlab: the C++ side of the Python package `crushlab` (python/crushlab/, docs/python.md).
// It runs the commands of the CLI's registry (cli/commands.hpp) in-process — the same argument
// parser, checked case readers, messages and results folders — and adds what a Python caller
// needs: a progress callback, KeyboardInterrupt as a cooperative stop at the next safe point
// (io/run_control.hpp: the checkpoint stays, resume continues), and the CLI's error kinds as
// Python exceptions (CaseError is a ValueError).
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <mutex>
#include <new>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "io/build_info.hpp"
#include "io/case_error.hpp"
#include "io/case_override.hpp"
#include "io/run_control.hpp"
#include "setup/provenance.hpp"
#include "study.hpp"

namespace py = pybind11;
using namespace crushlab;

namespace {

PyObject* g_case_error = nullptr;   // crushlab.CaseError (ValueError)
PyObject* g_output_error = nullptr; // crushlab.OutputError (CaseError)
PyObject* g_run_failed = nullptr;   // crushlab.RunFailed (RuntimeError)

// A dict of (key, value) items, in their order.
py::dict dict_of(std::initializer_list<std::pair<const char*, py::object>> items) {
  py::dict d;
  for (const auto& [k, v] : items) d[k] = v;
  return d;
}

CaseOverrides overrides_of(const std::vector<std::pair<std::string, std::string>>& set) {
  CaseOverrides out;
  for (const auto& [k, v] : set) out.push_back({k, v});
  return out;
}

// One command of the registry, as `crushlab <argv...>` would run it, on a thread of its own while
// this (Python's) thread waits, looks for signals and hands progress events to `progress`.
std::string run_command(const std::vector<std::string>& argv_in, const py::object& progress) {
  if (argv_in.empty()) throw py::value_error("run: no command");
  const Command* c = find_command(argv_in[0]);
  if (!c || !c->run) throw CaseError("command line: unknown command '" + argv_in[0] + "'");
  std::vector<std::string> argv{"crushlab"};
  argv.insert(argv.end(), argv_in.begin(), argv_in.end());
  std::vector<char*> ptrs;
  for (std::string& s : argv) ptrs.push_back(s.data());
  const Args a = parse(static_cast<int>(ptrs.size()), ptrs.data(), 2);
  check_options(*c, a);

  static std::mutex one_run;  // the stop flag and the hook are per process
  std::unique_lock<std::mutex> busy(one_run, std::try_to_lock);
  if (!busy.owns_lock()) throw std::runtime_error("crushlab: another run is in progress in this process");
  clear_stop();
  note_committed_folder("");

  std::optional<py::error_already_set> callback_error;  // the first exception of the callback
  if (!progress.is_none())
    set_progress_hook([&](const ProgressEvent& e) {
      py::gil_scoped_acquire gil;
      if (callback_error) return;
      try {
        const py::object eta = e.eta_s < 0 ? py::object(py::none()) : py::object(py::float_(e.eta_s));
        progress(dict_of({{"kind", py::cast(e.kind)}, {"done", py::cast(e.done)}, {"total", py::cast(e.total)},
                          {"text", py::cast(e.text)}, {"elapsed_s", py::cast(e.elapsed_s)}, {"eta_s", eta}}));
      } catch (py::error_already_set& err) {
        callback_error.emplace(std::move(err));
        request_stop();
      }
    });

  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr failure;
  bool interrupted = false;  // the run ended at a stop (Interrupted)
  std::string stop_where;
  std::thread worker([&] {
    try {
      c->run(a);
    } catch (const Interrupted& i) {
      interrupted = true;
      stop_where = i.where;
    } catch (...) {
      failure = std::current_exception();
    }
    std::fflush(stdout);
    std::lock_guard<std::mutex> lock(m);
    done = true;
    cv.notify_all();
  });
  std::optional<py::error_already_set> signal_error;  // KeyboardInterrupt (or another signal's)
  for (;;) {
    {
      py::gil_scoped_release nogil;
      std::unique_lock<std::mutex> lock(m);
      if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
    }
    if (!signal_error && PyErr_CheckSignals() != 0) {
      signal_error.emplace();  // fetches the pending exception
      request_stop();
    }
  }
  {
    py::gil_scoped_release nogil;
    worker.join();
  }
  set_progress_hook(nullptr);
  clear_stop();
  if (signal_error) {
    if (interrupted) PySys_WriteStderr("crushlab: %s\n", stop_where.c_str());
    throw std::move(*signal_error);
  }
  if (callback_error) throw std::move(*callback_error);
  if (failure) std::rethrow_exception(failure);
  if (interrupted) throw std::runtime_error("crushlab: the run stopped (" + stop_where + ")");
  return last_committed_folder();
}

}  // namespace

void bind_simulation(py::module_& m);  // simulation.cpp: crushlab.Simulation

PYBIND11_MODULE(_crushlab, m) {
  m.doc() = "crushlab's C++ side: the CLI's commands in-process (see the crushlab package)";
  g_case_error = PyErr_NewExceptionWithDoc("crushlab.CaseError",
                                           "Bad input (case file, --set override, option): the CLI's message, exit code 1.",
                                           PyExc_ValueError, nullptr);
  g_output_error = PyErr_NewExceptionWithDoc("crushlab.OutputError", "A results folder cannot be written.", g_case_error, nullptr);
  g_run_failed = PyErr_NewExceptionWithDoc("crushlab.RunFailed",
                                           "The computation failed; results up to then written and marked failed (CLI exit 4).",
                                           PyExc_RuntimeError, nullptr);
  m.attr("CaseError") = py::reinterpret_borrow<py::object>(g_case_error);
  m.attr("OutputError") = py::reinterpret_borrow<py::object>(g_output_error);
  m.attr("RunFailed") = py::reinterpret_borrow<py::object>(g_run_failed);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const OutputError& e) {
      PyErr_SetString(g_output_error, e.what());
    } catch (const CaseError& e) {
      PyErr_SetString(g_case_error, e.what());
    } catch (const RunFailed& e) {
      PyErr_SetString(g_run_failed, e.what());
    } catch (const QuietExit& q) {
      PyErr_SetString(g_run_failed, ("the run ended with exit code " + std::to_string(q.code)).c_str());
    } catch (const std::filesystem::filesystem_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "out of memory (the set-up is larger than this machine can hold)");
    }
  });

  set_cli_executable(CRUSHLAB_CLI_EXECUTABLE);
  m.attr("cli_executable") = CRUSHLAB_CLI_EXECUTABLE;
  m.def("set_cli_executable", &set_cli_executable, "The crushlab executable the study's variants run as (and crushlab-fem beside it).");
  m.def("version", [] { return build_info().version; });
  m.def("build", [] { return build_description(); }, "What `crushlab version` prints.");
  m.def("build_info", [] {
    const BuildInfo& b = build_info();
    return dict_of({{"version", py::cast(b.version)}, {"git", py::cast(b.describe)}, {"commit", py::cast(b.commit)},
                    {"compiler", py::cast(b.compiler)}, {"flags", py::cast(b.flags)}, {"build_type", py::cast(b.build_type)},
                    {"simd_target", py::cast(kernel_simd_target())}});
  });
  m.def("case_kind", &case_kind, "The kind of a case file, from its tables (as crushlab check tells it).");
  m.def("parse_override", [](const std::string& arg) {
    const CaseOverride o = parse_case_override(arg);
    return std::make_pair(o.key, o.value);
  });
  m.def(
      "check",
      [](const std::string& file, const std::vector<std::pair<std::string, std::string>>& set, int jobs) {
        const std::string line = check_case(file, overrides_of(set), jobs);
        std::fflush(stdout);
        return line;
      },
      py::arg("file"), py::arg("set") = std::vector<std::pair<std::string, std::string>>{}, py::arg("jobs") = 0,
      "`crushlab check`: the line it prints of a valid case; CaseError otherwise.");
  m.def("keys", [](const std::string& kind) {
    for (const Command& c : commands())
      if (c.kind == kind && c.keys) return c.keys().markdown_all();
    throw CaseError("command line: keys expects one case kind: scene, generation, crush, oedometer, calibration, bridge, study");
  });
  m.def("commands", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const Command& c : commands())
      if (c.run) out.push_back({c.name, c.kind});
    return out;
  });
  m.def("run", &run_command, py::arg("argv"), py::arg("progress") = py::none(),
        "Runs `crushlab <argv...>` in this process; returns the results folder it wrote.");
  bind_simulation(m);
}
