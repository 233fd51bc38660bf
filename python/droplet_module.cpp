// The Python module `droplet` (pybind11): scenes read and overridden as `droplet run` reads
// them, a simulation set up as `droplet run` sets it up, stepped from Python, and its particle
// fields and series.csv measures as numpy arrays and a dict. Import it from the build folder:
// PYTHONPATH=build/release/python python3 -c 'import droplet' (README, docs/architecture.md).
//
// Nothing here is physics or set-up of its own: the scene reader and its `--set` overrides
// (scenes/), the calibration and build_scene (setup/), the frame field list
// (for_each_frame_field, io/frame_io.h) and the series.csv columns (io/output.h) are those of
// the executable, so that a scene advanced here gives the bits of `droplet run` at the same
// thread count (tests/python/test_droplet_module.py compares them).
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <charconv>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "collision/triangle_mesh.h"
#include "engine/simulation.h"
#include "io/frame_io.h"
#include "io/output.h"
#include "scenes/scene.h"
#include "setup/calibration.h"
#include "setup/setup.h"

namespace py = pybind11;

namespace droplet {
namespace {

// OpenMP's thread count when the module was imported (OMP_NUM_THREADS, else the hardware's):
// what a scene with threads: 0 runs with, as `droplet run` does. Each Simulation is given its
// count (prepare_simulation) and sets it only while it steps, so simulations of one process
// keep their own counts.
int g_default_threads = 1;

// A scene as `droplet run [FILE] --set k=v ...` reads it: the file (or the built-in default)
// and the overrides in order, parsed afresh after each set(), so that a value is checked where
// it is given and against the same rules as on the command line.
class PyScene {
 public:
  static PyScene from_default() { return PyScene(std::nullopt); }
  static PyScene from_file(const std::filesystem::path& path) { return PyScene(path); }

  void set(const std::string& key, const std::string& yaml_value) {
    overrides_.emplace_back(key, yaml_value);
    try {
      scene_ = parse();
    } catch (...) {
      overrides_.pop_back();  // the scene stays as it was before the bad value
      throw;
    }
  }

  const scenes::Scene& scene() const { return scene_; }
  const std::vector<scenes::Override>& overrides() const { return overrides_; }
  std::string describe() const {
    std::string text = "droplet.Scene(" + (file_ ? "'" + file_->string() + "'" : "default");
    for (const auto& [key, value] : overrides_) text += ", " + key + "=" + value;
    return text + ")";
  }

 private:
  explicit PyScene(std::optional<std::filesystem::path> file)
      : file_(std::move(file)), scene_(parse()) {}
  scenes::Scene parse() const {
    return file_ ? scenes::load_scene(*file_, overrides_) : scenes::default_scene(overrides_);
  }

  std::optional<std::filesystem::path> file_;
  std::vector<scenes::Override> overrides_;
  scenes::Scene scene_;
};

// A Python value as the YAML text after `=` of `--set`: a str as it is (YAML, as on the command
// line), bool as true/false, int and float as their shortest exact text, a list or tuple as a
// YAML flow sequence of those.
std::string yaml_text(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value)) return format_number(value.cast<double>());
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string text = "[";
    bool first = true;
    for (const py::handle item : value) {
      text += (first ? "" : ", ") + yaml_text(item, key);
      first = false;
    }
    return text + "]";
  }
  throw py::type_error("Scene.set(" + key + "): expected a str (YAML, as after = of --set), " +
                       "bool, int, float or a list of them, got " +
                       py::str(py::type::of(value)).cast<std::string>());
}

// Text written to an ostream goes to Python's sys.stdout, a line at a time (the calibration
// prints its trials as it goes; the caller holds the GIL).
class PythonStdout : public std::stringbuf {
 protected:
  int sync() override {
    const std::string text = str();
    if (!text.empty()) {
      py::module_::import("sys").attr("stdout").attr("write")(text);
      str("");
    }
    return 0;
  }
};

// A numpy copy of one particle array: (N,) for scalars, (N, 3) for vectors.
template <class T>
py::array copy_array(const std::vector<T>& values) {
  if constexpr (std::is_same_v<T, Vec3>) {
    py::array_t<double> out({static_cast<py::ssize_t>(values.size()), py::ssize_t{3}});
    double* data = out.mutable_data();
    for (std::size_t i = 0; i < values.size(); ++i)
      for (int k = 0; k < 3; ++k) data[3 * i + static_cast<std::size_t>(k)] = values[i][k];
    return out;
  } else {
    py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
    if (!values.empty()) std::memcpy(out.mutable_data(), values.data(), values.size() * sizeof(T));
    return out;
  }
}

std::vector<std::string> frame_field_names() {
  std::vector<std::string> names;
  const Particles none;
  for_each_frame_field(none,
                       [&](const ParticleField& f, const auto&) { names.emplace_back(f.name); });
  return names;
}

// A cell of series.csv as a Python number: the counts as int, the rest as float (the cells are
// the shortest text that reads back to the double, so float() gives its bits; nan stays nan).
py::object cell_value(const std::string& cell) {
  long long integer = 0;
  const char* end = cell.data() + cell.size();
  const auto parsed = std::from_chars(cell.data(), end, integer);
  if (parsed.ec == std::errc() && parsed.ptr == end) return py::int_(integer);
  double number = 0.0;
  std::from_chars(cell.data(), end, number);  // also nan and inf
  return py::float_(number);
}

class PySimulation {
 public:
  PySimulation(const PyScene& scene, std::size_t max_particles) : scene_(scene.scene()) {
    // What `droplet run` does before its first step (prepare_simulation, setup/calibration.h):
    // the calibrated c where the scene sets a contact angle, the scene's thread count, then
    // build_scene. Its log (calibration, seeding warnings) goes to sys.stdout.
    PythonStdout buffer;
    std::ostream log(&buffer);
    built_ = prepare_simulation(scene_, log, g_default_threads, max_particles);
    for (const std::string& warning : built_.warnings) log << "warning: " << warning << "\n";
    log.flush();
  }

  // Steps until the time has grown by `duration`: the first step that reaches or passes
  // time + duration is the last, as `droplet run` ends at the first step past time.end.
  void advance(double duration) {
    if (!(duration >= 0.0))
      throw py::value_error("Simulation.advance: expected a duration >= 0 s, got " +
                            format_number(duration));
    Simulation& sim = *built_.simulation;
    const double end = sim.time() + duration;
    while (sim.time() < end) {
      if (scene_.stop_when_evaporated && sim.particles().size() == 0) break;
      sim.step();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C after a step
    }
  }

  const Simulation& sim() const { return *built_.simulation; }
  const scenes::Scene& scene() const { return scene_; }

  py::array field(const std::string& name) const {
    std::optional<py::array> out;
    for_each_frame_field(sim().particles(), [&](const ParticleField& f, const auto& values) {
      if (name == f.name) out = copy_array(values);
    });
    if (out) return *out;
    std::string names;
    for (const std::string& n : frame_field_names()) names += (names.empty() ? "" : ", ") + n;
    throw py::key_error("Simulation.field: no particle field '" + name +
                        "'; expected one of: " + names);
  }

  py::dict measures() const {
    const FrameSummary summary = summarize(sim());
    py::dict out;
    auto put = [&out](const auto& columns, const auto& row) {
      for (const auto& column : columns) out[column.name] = cell_value(column.cell(row));
    };
    put(frame_columns(), summary);
    put(drop_columns(), summary.drop);
    return out;
  }

 private:
  scenes::Scene scene_;  // as run: tension_c calibrated where the scene sets a contact angle
  BuiltScene built_;
};

}  // namespace
}  // namespace droplet

PYBIND11_MODULE(droplet, m) {
  using namespace droplet;
  m.doc() =
      "droplet: SPH simulation of water drops on surfaces (the engine of the droplet command).\n\n"
      "    scene = droplet.Scene.default()        # or droplet.Scene.load('scenes/sessile.yaml')\n"
      "    scene.set('fluid.particle_spacing', 5e-4)  # the keys of --set, docs/scene-format.md\n"
      "    sim = droplet.Simulation(scene)        # set up as `droplet run` sets it up\n"
      "    sim.advance(0.01)                      # 0.01 s of simulated time\n"
      "    sim.time, sim.positions(), sim.field('temperature'), sim.measures()['centroid_z']";
  m.attr("__version__") = DROPLET_VERSION;
  g_default_threads = omp_get_max_threads();

  // The errors of the scene reader, the mesh import and the engine, with their messages.
  static py::exception<scenes::SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  static py::exception<collision::MeshError> mesh_error(m, "MeshError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  static py::exception<CalibrationError> calibration_error(m, "CalibrationError",
                                                           PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const scenes::SceneError& e) {
      scene_error(e.what());
    } catch (const collision::MeshError& e) {
      mesh_error(e.what());
    } catch (const SimulationError& e) {
      simulation_error(e.what());
    } catch (const CalibrationError& e) {
      calibration_error(e.what());
    }
  });

  py::class_<PyScene>(m, "Scene",
                      "A scene as `droplet run [FILE] --set key=value ...` reads it: a scene file "
                      "or the built-in default, then overrides in order.")
      .def_static("default", &PyScene::from_default,
                  "The built-in default scene (`droplet default-scene` prints it).")
      .def_static("load", &PyScene::from_file, py::arg("path"),
                  "Reads a scene file (YAML, docs/scene-format.md); a bad file raises "
                  "droplet.SceneError naming the file, line and field.")
      .def(
          "set",
          [](PyScene& s, const std::string& key, const py::handle& value) {
            s.set(key, yaml_text(value, key));
          },
          py::arg("key"), py::arg("value"),
          "Overrides one scene key, as `--set key=value` does: the same dotted keys "
          "(surfaces.0.slope_deg), the same parsing and checks. value: a str is read as YAML "
          "text as on the command line; bool, int, float and lists of them are written as "
          "YAML. A bad key or value raises droplet.SceneError (a ValueError) with the message "
          "of --set, naming the key and what is expected; the scene is then left unchanged.")
      .def_property_readonly(
          "name", [](const PyScene& s) { return s.scene().name; }, "The scene's name.")
      .def_property_readonly(
          "overrides", [](const PyScene& s) { return s.overrides(); },
          "The (key, YAML value) pairs set so far, in order.")
      .def(
          "yaml", [](const PyScene& s) { return scenes::to_yaml(s.scene()); },
          "The scene with every default filled in, as YAML (what a run writes to scene.yaml).")
      .def("__repr__", &PyScene::describe);

  py::class_<PySimulation>(m, "Simulation",
                           "A simulation of a scene, set up as `droplet run` sets it up "
                           "(calibration where the scene sets a contact angle, the scene's "
                           "thread count, surfaces, seeding); the same scene advanced the same "
                           "time at the same thread count gives the bits of `droplet run`.")
      .def(py::init<const PyScene&, std::size_t>(), py::arg("scene"), py::arg("max_particles") = 0,
           "Sets the scene up (the scene is copied: later set() calls do not change it). "
           "max_particles: refuse scenes that seed more (0: half this machine's memory, as "
           "--max-particles). Raises droplet.SceneError, droplet.MeshError, "
           "droplet.CalibrationError.")
      .def("advance", &PySimulation::advance, py::arg("duration"),
           "Steps the simulation on by `duration` seconds of simulated time (a duration, not an "
           "end time): it stops at the first step that reaches or passes time + duration, so "
           "time ends up at or just past it (steps are adaptive), or earlier when the scene has "
           "stop_when_evaporated and no particle is left. time.end of the scene is not used. "
           "From t = 0, advance(k * output_interval) ends at the step where `droplet run` "
           "writes frame k. The steps are the same however the time is split into calls (a "
           "call's end does not change the step size), but advance(a) then advance(b) may end "
           "a step or more after advance(a + b): b counts from where the first call ended. "
           "Raises droplet.SimulationError as `droplet run` stops with exit code 3.")
      .def_property_readonly(
          "time", [](const PySimulation& s) { return s.sim().time(); }, "Simulated time, s.")
      .def_property_readonly(
          "steps", [](const PySimulation& s) { return s.sim().steps(); }, "Steps taken so far.")
      .def_property_readonly(
          "particle_count", [](const PySimulation& s) { return s.sim().particles().size(); },
          "Particles in the simulation now.")
      .def(
          "positions",
          [](const PySimulation& s) { return copy_array(s.sim().particles().position); },
          "Particle positions, m: a numpy float64 array of shape (N, 3), a copy.")
      .def("field", &PySimulation::field, py::arg("name"),
           "One particle array by its name in the frames (droplet.field_names()): a numpy copy, "
           "shape (N,) or (N, 3), of the values in memory (wall_distance is +inf where no "
           "surface is near; frames write -1 there). An unknown name raises KeyError listing "
           "the names.")
      .def("measures", &PySimulation::measures,
           "The columns of series.csv for the state now, by their series.csv names: a dict of "
           "int (counts) and float (nan where undefined).");

  m.def("field_names", &frame_field_names,
        "The names Simulation.field takes: the arrays of a frame, in the frame's order.");
  m.def(
      "measure_names",
      [] {
        std::vector<std::string> names;
        for (const auto& c : frame_columns()) names.emplace_back(c.name);
        for (const auto& c : drop_columns()) names.emplace_back(c.name);
        return names;
      },
      "The keys of Simulation.measures(): the header of series.csv.");
}
