// The Python module's compiled part, `celldry._celldry` (pybind11). python/celldry/__init__.py is
// the module users import: it turns Python values into the configuration's `key=value`
// overrides, reads the result tables into numpy arrays and loads result folders, and calls what is
// defined here for the engine itself. The GIL is released while the engine runs; progress and log
// callbacks take it back.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>
#include <omp.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "config/params.hpp"
#include "core/cpus.hpp"
#include "core/error.hpp"
#include "core/isa.hpp"
#include "core/version.hpp"
#include "io/dump.hpp"
#include "physics/pressure.hpp"
#include "run/checkpoint.hpp"
#include "run/paper.hpp"
#include "run/calibrate.hpp"
#include "run/study.hpp"
#include "run/procedure.hpp"
#include "run/run_job.hpp"
#include "run/series.hpp"
#include "run/compress.hpp"
#include "run/tissue.hpp"
#include "run/setup.hpp"
#include "run/simulation.hpp"
#include "run/summary.hpp"
#include "state/size.hpp"

namespace py = pybind11;
using namespace celldry;

namespace {

/// A JSON value as the Python object json.loads would make of it.
py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// Sets the OpenMP threads for one call (threads = None: as they are, OMP_NUM_THREADS or all
/// cores) and restores them after it, so that one call's `threads` does not leak into the next.
class ThreadScope {
 public:
  explicit ThreadScope(std::optional<int> threads) : saved_(omp_get_max_threads()) {
    if (threads) {
      if (*threads < 1) throw InputError(fmt::format("threads = {} is not allowed; allowed: an integer >= 1", *threads));
      omp_set_num_threads(*threads);
    }
    const std::string warning = oversubscription_warning(omp_get_max_threads());
    if (!warning.empty() && PyErr_WarnEx(PyExc_RuntimeWarning, warning.c_str(), 1) != 0) {
      omp_set_num_threads(saved_);  // the warning raised (a warnings filter made it an error)
      throw py::error_already_set();
    }
  }
  ~ThreadScope() { omp_set_num_threads(saved_); }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int saved_;
};

/// The progress of a state as a dict.
py::dict progress_dict(const std::string& label, const Progress& p) {
  py::dict d;
  d["label"] = label;
  d["step"] = p.step;
  d["max_steps"] = p.max_steps;
  d["time_s"] = p.time;
  d["steps_per_s"] = p.steps_per_s;
  d["max_seconds_left"] = p.eta_s;  // at the current speed, if the state used its whole step budget
  d["volume_drift"] = p.volume_drift;
  d["radius_drift"] = p.radius_drift;
  d["rms_fluid_speed_m_per_s"] = p.rms_speed;
  d["rms_wall_half_step_speed_m_per_s"] = p.wall_speed;
  d["net_force_over_load"] = p.net_force;  // a tissue's largest net force on a cell (0 for one cell)
  return d;
}

/// A Python object shared by copies of an engine callback. The engine copies its callbacks into
/// worker threads and destroys the copies there, without the GIL: the object is released, with
/// the GIL, only when the last copy goes.
std::shared_ptr<py::object> shared_object(py::object o) {
  return {new py::object(std::move(o)), [](py::object* p) {
            py::gil_scoped_acquire gil;
            delete p;
          }};
}

/// Progress and log callbacks for the engine, which runs without the GIL: each takes the GIL to
/// call Python, and the progress one also checks for a pending KeyboardInterrupt, so that Ctrl-C
/// stops a run at its next report (the exception propagates through the engine to the caller).
ProgressFn python_progress(py::object callback) {
  auto cb = shared_object(std::move(callback));
  return [cb](const std::string& label, const Progress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!cb->is_none()) (*cb)(progress_dict(label, p));
  };
}
LogFn python_log(py::object callback) {
  if (callback.is_none()) return {};
  auto cb = shared_object(std::move(callback));
  return [cb](const std::string& line) {
    py::gil_scoped_acquire gil;
    (*cb)(line);
  };
}

/// Where and how a series (or a tissue's) writes its files, from the Python call's arguments.
SeriesOutput series_output(const std::string& dir, py::object progress, py::object log, long dump_every,
                           long checkpoint_every, bool resume, int jobs) {
  SeriesOutput so;
  so.dir = dir;
  so.progress = python_progress(std::move(progress));
  so.log = python_log(std::move(log));
  so.dump_every = dump_every;
  so.checkpoint_every = checkpoint_every;
  so.resume = resume;
  so.jobs = jobs;
  return so;
}

/// A numpy array over memory the object `owner` keeps alive (no copy), read-only: the engine's
/// arrays may be read, not written, from Python.
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t d = shape.size(); d-- > 0;) {
    strides[d] = stride;
    stride *= shape[d];
  }
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// A vector of scalars or of fixed-size rows (Vec3, std::array<int, N>) as its data and shape.
template <class T>
struct Rows {
  using value_type = T;
  const void* data;
  std::vector<py::ssize_t> shape;
};
template <class T>
Rows<T> rows_of(const void* data, std::size_t n, std::size_t width) {
  if (width == 1) return {data, {static_cast<py::ssize_t>(n)}};
  return {data, {static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(width)}};
}
inline Rows<double> rows(const std::vector<double>& v) { return rows_of<double>(v.data(), v.size(), 1); }
inline Rows<int> rows(const std::vector<int>& v) { return rows_of<int>(v.data(), v.size(), 1); }
inline Rows<double> rows(const std::vector<Vec3>& v) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");
  return rows_of<double>(v.data(), v.size(), 3);
}
template <std::size_t N>
Rows<int> rows(const std::vector<std::array<int, N>>& v) {
  return rows_of<int>(v.data(), v.size(), N);
}

/// A read-only property `name` of the Python Simulation: a view of the array `get` returns.
template <class Class, class Get>
void add_view(Class& c, const char* name, Get get, const char* doc) {
  c.def_property_readonly(name, [get](py::object self) {
    const auto r = get(self.cast<typename Class::type&>());
    using T = typename decltype(r)::value_type;
    return view(static_cast<const T*>(r.data), r.shape, self);
  }, doc);
}

py::dict outcome_dict(const RunOutcome& o) {
  py::dict d;
  d["steady"] = o.steady;
  d["stop_reason"] = o.stop_reason;
  d["message"] = o.message;
  d["steps"] = o.steps;
  d["simulated_time_s"] = o.simulated_time;
  d["wall_time_s"] = o.wall_time;
  d["time_step_s"] = o.time_step;
  if (!o.health.ok) {
    d["failure"] = py::dict(py::arg("criterion") = o.health.criterion, py::arg("ids") = o.health.particle_ids,
                            py::arg("id_kind") = o.health.id_kind);
  }
  return d;
}

/// A live system in Python: its state to read, steps to take, steady states to reach.
class PySimulation {
 public:
  PySimulation(const std::vector<CellSpec>& cells, Resolution res, std::optional<int> threads) : threads_(threads) {
    const ThreadScope check(threads);  // refuses threads < 1 now rather than at the first step
    Model m;
    State s;
    initialise(cells, res, m, s);
    sim_ = std::make_unique<Simulation>(std::move(m), std::move(s));
    sim_->set_moisture(1.0);
  }
  void set_moisture(double x) {
    const Busy busy(*this, "set_moisture");
    if (x < 1 && state().bond_ref.empty())
      throw InputError(fmt::format("set_moisture({:g}): a dried state starts from the fresh steady state; call "
                                   "run_to_steady() and then record_fresh_reference() at X/X0 = 1 first", x));
    sim_->set_moisture(x);
  }
  void record_fresh_reference() {
    const Busy busy(*this, "record_fresh_reference");
    sim_->record_fresh_reference();
  }
  Simulation& sim() { return *sim_; }
  const Model& model() const { return sim_->model(); }
  const State& state() const { return sim_->state(); }

  void step(long n) {
    if (n < 0) throw InputError(fmt::format("step: n = {} is not allowed; allowed: an integer >= 0", n));
    const Busy busy(*this, "step");
    const ThreadScope thread_scope(threads_);
    py::gil_scoped_release release;
    for (long k = 0; k < n; ++k) sim_->step();
  }
  py::dict run_to_steady(py::object progress) {
    const ProgressFn report = python_progress(std::move(progress));
    RunOutcome o;
    {
      const Busy busy(*this, "run_to_steady");
      const ThreadScope thread_scope(threads_);
      py::gil_scoped_release release;
      o = sim_->run_to_steady([&](const Progress& p) { report("state", p); });
    }
    return outcome_dict(o);
  }
  py::list measure() {
    Measurements mm;
    {
      const Busy busy(*this, "measure");
      const ThreadScope thread_scope(threads_);
      py::gil_scoped_release release;
      mm = celldry::measure(*sim_);
    }
    py::list out;
    for (const auto& c : mm.cells) out.append(to_python(measurements_json(c)));
    return out;
  }

  /// Every particle (fluid, then wall), copies: position, velocity [SI], kind (0 fluid, 1 wall),
  /// cell, mass [kg], density [kg/m^3] and absolute pressure [Pa] (NaN for the wall).
  /// Marks the system busy for one engine call, which runs without the GIL: a second Python
  /// thread calling into the same system meanwhile gets an error instead of a data race.
  class Busy {
   public:
    Busy(PySimulation& s, const char* what) : s_(s) {
      if (s_.busy_.exchange(true))
        throw std::runtime_error(fmt::format("Simulation.{}: the system is running in another thread", what));
    }
    ~Busy() { s_.busy_ = false; }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;

   private:
    PySimulation& s_;
  };

  py::dict particles() const {
    const State& s = state();
    const Model& m = model();
    const py::ssize_t nf = s.n_fluid(), nw = s.n_wall(), n = nf + nw;
    py::array_t<double> x({n, py::ssize_t{3}}), v({n, py::ssize_t{3}});
    py::array_t<int> kind(n), cell(n);
    py::array_t<double> mass(n), rho(n), pressure(n);
    auto X = x.mutable_unchecked<2>();
    auto V = v.mutable_unchecked<2>();
    auto K = kind.mutable_unchecked<1>();
    auto C = cell.mutable_unchecked<1>();
    auto M = mass.mutable_unchecked<1>();
    auto R = rho.mutable_unchecked<1>();
    auto P = pressure.mutable_unchecked<1>();
    const std::vector<double> pf = fluid_pressures(m, s);
    for (py::ssize_t i = 0; i < n; ++i) {
      const bool fluid = i < nf;
      const py::ssize_t j = fluid ? i : i - nf;
      const Vec3 xi = fluid ? s.xf[j] : s.xw[j];
      const Vec3 vi = fluid ? s.vf[j] : s.vw[j];
      X(i, 0) = xi.x, X(i, 1) = xi.y, X(i, 2) = xi.z;
      V(i, 0) = vi.x, V(i, 1) = vi.y, V(i, 2) = vi.z;
      K(i) = fluid ? 0 : 1;
      C(i) = fluid ? m.fluid_cell[j] : m.wall_cell[j];
      M(i) = fluid ? s.mass[j] : m.cells[m.wall_cell[j]].wall_mass;
      R(i) = fluid ? s.rho[j] : NAN;
      P(i) = fluid ? pf[j] : NAN;
    }
    py::dict d;
    d["position_m"] = x;
    d["velocity_m_per_s"] = v;
    d["kind"] = kind;
    d["cell"] = cell;
    d["mass_kg"] = mass;
    d["density_kg_m3"] = rho;
    d["pressure_pa"] = pressure;
    return d;
  }

 private:
  std::optional<int> threads_;
  std::unique_ptr<Simulation> sim_;
  std::atomic<bool> busy_{false};
};

Resolution resolution_of(const std::string& r) { return parse_resolution(r); }

void check_output_intervals(long dump_every, long checkpoint_every, const Params& p) {
  if (dump_every < 0)
    throw InputError(fmt::format("dump_every = {} is not allowed; allowed: 0 (no trajectory) or a step count >= 1", dump_every));
  check_checkpoint_every(checkpoint_every, p, "checkpoint_every");
}

/// The configuration of a preset or TOML file with overrides, or (cell = None) of the overrides
/// alone: a configuration given whole as a Python dict.
Params params_of(const std::optional<std::string>& cell, const std::vector<std::string>& sets) {
  return cell ? load_params(*cell, sets, "set") : parse_params("", "the configuration dict", sets, "the configuration dict");
}

}  // namespace

PYBIND11_MODULE(_celldry, mod) {
  mod.doc() = "celldry's engine (the compiled part of the celldry module; import celldry)";
  mod.attr("__version__") = version_string();
  mod.attr("CONSISTENT_FLUID") = consistent_fluid_sets();
  py::register_exception<InputError>(mod, "InputError", PyExc_ValueError);
  py::register_exception<NumericalFailure>(mod, "NumericalFailure", PyExc_RuntimeError);
  py::register_exception<IoError>(mod, "IoError", PyExc_OSError);

  mod.def("schema", [] { return to_python(schema_json()); }, "Every configuration key with unit, default, bounds and meaning.");
  mod.def("presets", &preset_names, "The preset cells.");
  mod.def(
      "resolve", [](const std::optional<std::string>& cell, const std::vector<std::string>& sets) { return to_python(params_to_json(params_of(cell, sets))); },
      py::arg("cell"), py::arg("sets"), "The resolved configuration (file units) of a preset or TOML file with overrides.");
  mod.def(
      "size",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::string& resolution) {
        const SizeEstimate e = estimate_size(params_of(cell, sets), resolution_of(resolution));
        py::dict d;
        d["n_fluid"] = e.counts.n_fluid;
        d["n_wall"] = e.counts.n_wall;
        d["n_bonds"] = e.n_bonds;
        d["n_triangles"] = e.n_triangles;
        d["n_virtual_sites"] = e.n_virtual_sites;
        d["smoothing_length_m"] = e.counts.h0;
        d["fluid_spacing_m"] = e.fluid_spacing;
        d["fluid_pairs"] = e.fluid_pairs;
        d["bytes_per_state"] = e.bytes_per_state;
        return d;
      },
      py::arg("cell"), py::arg("sets"), py::arg("resolution"), "Particle counts and memory, from the configuration alone.");
  mod.def("kernel_isa", [] { return std::string(isa_name(kernel_isa())); }, "The instruction set of the force kernels.");

  mod.def(
      "run",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, double moisture, const std::string& resolution,
         const std::string& out, std::optional<int> threads, py::object progress, py::object log, long dump_every,
         long checkpoint_every, bool resume, bool memory_check) {
        const ThreadScope thread_scope(threads);
        RunJob job;
        job.params = params_of(cell, sets);
        job.resolution = resolution_of(resolution);
        check_moisture(moisture, "moisture");
        check_output_intervals(dump_every, checkpoint_every, job.params);
        if (memory_check) require_memory(estimate_size(job.params, job.resolution), run_states_held(moisture), "this run");
        job.x_over_x0 = moisture;
        job.dir = out;
        job.dump_every = dump_every;
        job.checkpoint_every = checkpoint_every;
        job.resume = resume;
        job.progress = python_progress(std::move(progress));
        job.log = python_log(std::move(log));
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          summary = run_job(job).summary;
        }
        return to_python(summary);
      },
      py::arg("cell"), py::arg("sets"), py::arg("moisture"), py::arg("resolution"), py::arg("out"), py::arg("threads"),
      py::arg("progress"), py::arg("log"), py::arg("dump_every"), py::arg("checkpoint_every"), py::arg("resume"),
      py::arg("memory_check"));

  mod.def(
      "series",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::vector<double>& states,
         const std::string& resolution, const std::string& out, int jobs, std::optional<int> threads, py::object progress,
         py::object log, long dump_every, long checkpoint_every, bool resume, bool memory_check) {
        const ThreadScope thread_scope(threads);
        for (double x : states) check_moisture(x, "states");
        if (jobs < 1) throw InputError(fmt::format("jobs = {} is not allowed; allowed: an integer >= 1", jobs));
        const Params p = params_of(cell, sets);
        check_output_intervals(dump_every, checkpoint_every, p);
        if (memory_check) require_memory(estimate_size(p, resolution_of(resolution)), series_states_held(jobs), "this series");
        const SeriesOutput so = series_output(out, std::move(progress), std::move(log), dump_every, checkpoint_every, resume, jobs);
        bool all_ok = false;
        {
          py::gil_scoped_release release;
          all_ok = write_series(p, resolution_of(resolution), states, so).all_ok();
        }
        return all_ok;
      },
      py::arg("cell"), py::arg("sets"), py::arg("states"), py::arg("resolution"), py::arg("out"), py::arg("jobs"),
      py::arg("threads"), py::arg("progress"), py::arg("log"), py::arg("dump_every"), py::arg("checkpoint_every"),
      py::arg("resume"), py::arg("memory_check"));

  mod.def(
      "tissue",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::vector<double>& states,
         const std::string& resolution, const std::string& out, int jobs, std::optional<int> threads, py::object progress,
         py::object log, long dump_every, long checkpoint_every, bool resume, bool memory_check) {
        const ThreadScope thread_scope(threads);
        for (double x : states) check_moisture(x, "states");
        if (jobs < 1) throw InputError(fmt::format("jobs = {} is not allowed; allowed: an integer >= 1", jobs));
        const Params p = params_of(cell, sets);
        check_output_intervals(dump_every, checkpoint_every, p);
        const int n_cells = p.tissue_cells_x * p.tissue_cells_y * p.tissue_cells_z;
        if (memory_check)
          require_memory(estimate_size(p, resolution_of(resolution)), n_cells * series_states_held(jobs), "this tissue");
        const SeriesOutput to = series_output(out, std::move(progress), std::move(log), dump_every, checkpoint_every, resume, jobs);
        bool all_ok = false;
        {
          py::gil_scoped_release release;
          all_ok = write_tissue(p, resolution_of(resolution), states, to).series.all_ok();
        }
        return all_ok;
      },
      py::arg("cell"), py::arg("sets"), py::arg("states"), py::arg("resolution"), py::arg("out"), py::arg("jobs"),
      py::arg("threads"), py::arg("progress"), py::arg("log"), py::arg("dump_every"), py::arg("checkpoint_every"),
      py::arg("resume"), py::arg("memory_check"));

  mod.def(
      "compress",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, double moisture,
         const std::string& resolution, const std::string& out, bool tissue, std::optional<int> threads,
         py::object progress, py::object log, bool memory_check) {
        const ThreadScope thread_scope(threads);
        check_moisture(moisture, "moisture");
        const Params p = params_of(cell, sets);
        const Resolution res = resolution_of(resolution);
        const int n_cells = tissue ? p.tissue_cells_x * p.tissue_cells_y * p.tissue_cells_z : 1;
        if (memory_check) require_memory(estimate_size(p, res), n_cells * 2, "this test");
        Model model;
        State init;
        if (tissue) initialise_tissue(p, res, model, init);
        else initialise(p, res, model, init);
        const CompressionOutput to{out, python_log(std::move(log)), python_progress(std::move(progress))};
        bool all_ok = false;
        {
          py::gil_scoped_release release;
          all_ok = run_compression(model, init, p, moisture, to).all_ok();
        }
        return all_ok;
      },
      py::arg("cell"), py::arg("sets"), py::arg("moisture"), py::arg("resolution"), py::arg("out"), py::arg("tissue"),
      py::arg("threads"), py::arg("progress"), py::arg("log"), py::arg("memory_check"));

  mod.def(
      "paper",
      [](const std::vector<std::string>& sets, const std::vector<double>& states, const std::string& resolution,
         const std::string& out, int jobs, std::optional<int> threads, bool alternatives, bool water_loss, bool tissue,
         bool compress, py::object progress, py::object log, bool resume, long checkpoint_every, bool memory_check) {
        const ThreadScope thread_scope(threads);
        for (double x : states) check_moisture(x, "states");
        if (jobs < 0) throw InputError(fmt::format("jobs = {} is not allowed; allowed: 0 (as many as threads, at most 4) or more", jobs));
        PaperOptions opt;
        opt.resolution = resolution_of(resolution);
        opt.checkpoint_every = checkpoint_every;
        opt.sets = sets;
        opt.states = states;
        opt.out_dir = out;
        opt.jobs = jobs > 0 ? jobs : std::min(4, omp_get_max_threads());
        opt.alternatives = alternatives;
        opt.water_loss = water_loss;
        opt.tissue = tissue;
        opt.compress = compress;
        opt.resume = resume;
        for (const auto& row : paper_table3()) {
          const Params p = load_params(row.cell, sets, "set");
          check_output_intervals(0, checkpoint_every, p);
          if (memory_check) require_memory(estimate_size(p, opt.resolution), paper_states_held(opt.jobs), "the paper run");
        }
        opt.progress = python_progress(std::move(progress));
        opt.log = python_log(std::move(log));
        bool all_ok = false;
        {
          py::gil_scoped_release release;
          all_ok = run_paper(opt).all_ok;
        }
        return all_ok;
      },
      py::arg("sets"), py::arg("states"), py::arg("resolution"), py::arg("out"), py::arg("jobs"), py::arg("threads"),
      py::arg("alternatives"), py::arg("water_loss"), py::arg("tissue"), py::arg("compress"), py::arg("progress"), py::arg("log"),
      py::arg("resume"), py::arg("checkpoint_every"),
      py::arg("memory_check"));

  // the studies (run/study.hpp, run/calibrate.hpp): their files in `out`, loaded by the Python side
  mod.def(
      "convergence",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::vector<std::string>& levels,
         const std::vector<double>& states, const std::string& out, int jobs, std::optional<int> threads, py::object progress,
         py::object log, bool resume) {
        const ThreadScope thread_scope(threads);
        for (double x : states) check_moisture(x, "states");
        if (jobs < 1) throw InputError(fmt::format("jobs = {} is not allowed; allowed: an integer >= 1", jobs));
        const Params p = params_of(cell, sets);
        ConvergenceOptions opt;
        opt.levels = parse_levels(levels, p);
        opt.states = states;
        opt.out_dir = out;
        opt.jobs = jobs;
        opt.resume = resume;
        opt.progress = python_progress(std::move(progress));
        opt.log = python_log(std::move(log));
        py::gil_scoped_release release;
        return run_convergence(p, opt).all_ok();
      },
      py::arg("cell"), py::arg("sets"), py::arg("levels"), py::arg("states"), py::arg("out"), py::arg("jobs"),
      py::arg("threads"), py::arg("progress"), py::arg("log"), py::arg("resume"));

  mod.def(
      "sensitivity",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::vector<std::string>& keys,
         double step, const std::vector<double>& states, const std::string& resolution, const std::string& out, int jobs,
         std::optional<int> threads, py::object progress, py::object log) {
        const ThreadScope thread_scope(threads);
        for (double x : states) check_moisture(x, "states");
        if (jobs < 0) throw InputError(fmt::format("jobs = {} is not allowed; allowed: 0 (as many as threads) or more", jobs));
        const Params p = params_of(cell, sets);
        SensitivityOptions opt;
        opt.resolution = resolution_of(resolution);
        opt.keys = keys;
        opt.step = step;
        opt.states = states;
        opt.out_dir = out;
        opt.jobs = jobs > 0 ? jobs : omp_get_max_threads();
        opt.progress = python_progress(std::move(progress));
        opt.log = python_log(std::move(log));
        py::gil_scoped_release release;
        const SensitivityResult r = run_sensitivity(p, opt);
        bool ok = r.base_ok;
        for (const auto& e : r.entries) ok = ok && e.ok;
        return ok;
      },
      py::arg("cell"), py::arg("sets"), py::arg("keys"), py::arg("step"), py::arg("states"), py::arg("resolution"),
      py::arg("out"), py::arg("jobs"), py::arg("threads"), py::arg("progress"), py::arg("log"));

  mod.def(
      "calibrate",
      [](const std::optional<std::string>& cell, const std::vector<std::string>& sets, const std::string& data,
         const std::vector<std::string>& fit, const std::vector<std::string>& bounds, const std::string& name,
         const std::string& resolution, int max_iterations, const std::string& out, int jobs, std::optional<int> threads,
         py::object progress, py::object log) {
        const ThreadScope thread_scope(threads);
        if (max_iterations < 1)
          throw InputError(fmt::format("max_iterations = {} is not allowed; allowed: an integer >= 1", max_iterations));
        if (jobs < 0) throw InputError(fmt::format("jobs = {} is not allowed; allowed: 0 (as many as threads) or more", jobs));
        const Params p = params_of(cell, sets);
        const CalibrationData d = read_calibration_data(data);
        CalibrationOptions opt;
        opt.resolution = resolution_of(resolution);
        opt.fit = parse_fit_keys(p, fit, bounds);
        opt.preset_name = name;
        opt.max_iterations = max_iterations;
        opt.out_dir = out;
        opt.jobs = jobs > 0 ? jobs : omp_get_max_threads();
        opt.progress = python_progress(std::move(progress));
        opt.log = python_log(std::move(log));
        py::gil_scoped_release release;
        run_calibration(p, d, opt);
      },
      py::arg("cell"), py::arg("sets"), py::arg("data"), py::arg("fit"), py::arg("bounds"), py::arg("name"),
      py::arg("resolution"), py::arg("max_iterations"), py::arg("out"), py::arg("jobs"), py::arg("threads"),
      py::arg("progress"), py::arg("log"));

  py::class_<PySimulation> simulation(mod, "Simulation");
  simulation
      .def(py::init([](const std::vector<std::tuple<std::optional<std::string>, std::vector<std::string>, std::array<double, 3>>>& cells,
                       const std::string& resolution, std::optional<int> threads) {
             std::vector<CellSpec> specs;
             for (const auto& [cell, sets, centre_um] : cells)
               specs.push_back({params_of(cell, sets), Vec3{centre_um[0] * 1e-6, centre_um[1] * 1e-6, centre_um[2] * 1e-6}});
             return std::make_unique<PySimulation>(specs, resolution_of(resolution), threads);
           }),
           py::arg("cells"), py::arg("resolution"), py::arg("threads"))
      .def("step", &PySimulation::step, py::arg("n") = 1, "Takes n steps (the GIL released).")
      .def("run_to_steady", &PySimulation::run_to_steady, py::arg("progress") = py::none(),
           "Runs to the steady state (or a failure, or the step budget); returns the outcome.")
      .def("set_moisture", &PySimulation::set_moisture, py::arg("x_over_x0"),
           "Starts the dryness state X/X0 (after record_fresh_reference at the fresh steady state).")
      .def("record_fresh_reference", &PySimulation::record_fresh_reference,
           "Records the present (fresh steady) state as the reference of the dried states and their ratios.")
      .def("measure", &PySimulation::measure, "Every cell's measurements now.")
      .def("particles", &PySimulation::particles,
           "Every particle (fluid, then wall) as copied arrays: position_m, velocity_m_per_s, kind (0 fluid, 1 wall), "
           "cell, mass_kg, density_kg_m3 and pressure_pa (NaN for the wall)")
      .def("health", [](PySimulation& s) {
        const PySimulation::Busy busy(s, "health");
        const HealthReport h = s.sim().check_health();
        return py::dict(py::arg("ok") = h.ok, py::arg("criterion") = h.criterion, py::arg("message") = h.message,
                        py::arg("ids") = h.particle_ids, py::arg("id_kind") = h.id_kind);
      })
      .def("write", [](PySimulation& s, const std::string& dir, const std::string& stem) {
        const PySimulation::Busy busy(s, "write");
        write_snapshot(s.model(), s.state(), fluid_pressures(s.model(), s.state()), dir, stem);
      }, py::arg("dir"), py::arg("stem") = "final", "Writes the state's particle files (xyz, LAMMPS data, vtp).")
      .def_property_readonly("n_cells", [](PySimulation& s) { return s.model().n_cells(); })
      .def_property_readonly("time", [](PySimulation& s) { return s.state().time; }, "simulated time [s]")
      .def_property_readonly("step_count", [](PySimulation& s) { return s.state().step; })
      .def_property_readonly("dt", [](PySimulation& s) { return s.model().dt; }, "time step [s]")
      .def_property_readonly("cells", [](PySimulation& s) {
        py::list out;
        for (int c = 0; c < s.model().n_cells(); ++c) {
          const CellModel& cm = s.model().cells[c];
          const CellState& cs = s.state().cells[c];
          py::dict d;
          d["name"] = cm.p.cell_name;
          d["x_over_x0"] = cs.x_over_x0;
          d["turgor_pa"] = cs.holds_water ? cs.traction : cs.turgor;  // now, during a ramp too
          d["holds_water"] = cs.holds_water;
          d["fluid_mass_factor"] = cs.mass_factor;
          d["osmotic_potential_pa"] = cs.osmotic;
          d["contraction_factor"] = cs.contraction_factor;
          d["smoothing_length_m"] = cs.h;
          d["fluid"] = py::make_tuple(cm.fluid.begin, cm.fluid.end);
          d["wall"] = py::make_tuple(cm.wall.begin, cm.wall.end);
          d["parameters"] = to_python(params_to_json(cm.p));
          out.append(d);
        }
        return out;
      }, "every cell: its name, drying state, h, particle ranges and configuration")
      .def_property_readonly("fluid_pressure", [](PySimulation& s) {
        return py::array_t<double>(py::cast(fluid_pressures(s.model(), s.state())));
      }, "absolute pressure by the equation of state [Pa] (computed: a copy)");
  // the particle arrays, as read-only numpy views without a copy (SI units)
  using Sim = PySimulation;
  add_view(simulation, "fluid_positions", [](Sim& s) { return rows(s.state().xf); }, "[m], shape (n_fluid, 3)");
  add_view(simulation, "fluid_velocities", [](Sim& s) { return rows(s.state().vf); }, "[m/s], shape (n_fluid, 3)");
  add_view(simulation, "fluid_density", [](Sim& s) { return rows(s.state().rho); }, "[kg/m^3]");
  add_view(simulation, "fluid_mass", [](Sim& s) { return rows(s.state().mass); }, "[kg]");
  add_view(simulation, "fluid_cell", [](Sim& s) { return rows(s.model().fluid_cell); }, "the cell of each fluid particle");
  add_view(simulation, "wall_positions", [](Sim& s) { return rows(s.state().xw); }, "[m], shape (n_wall, 3)");
  add_view(simulation, "wall_velocities", [](Sim& s) { return rows(s.state().vw); }, "[m/s], shape (n_wall, 3)");
  add_view(simulation, "wall_cell", [](Sim& s) { return rows(s.model().wall_cell); }, "the cell of each wall particle");
  add_view(simulation, "triangles", [](Sim& s) { return rows(s.model().top.triangles); },
           "the wall triangles (indices of wall particles), outward, shape (n_triangles, 3)");
  add_view(simulation, "bonds", [](Sim& s) { return rows(s.model().top.bonds); },
           "the wall bonds (indices of wall particles), shape (n_bonds, 2)");
}
