// Scene files: YAML in, Scene out, and back. docs/scene-format.md is the user-facing reference;
// the tables in read_* below are the single source of truth for key names, ranges and units.
#include "scenes/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>

namespace droplet::scenes {
namespace {

// The built-in default scene. scenes/slope.yaml holds the same text (a test keeps them equal).
const char* const kDefaultSceneYaml =
    R"yaml(# The built-in default scene: a 2 mm drop on a 30 degree slope in air warmer than the drop.
# It slides down the plate while it warms up and evaporates; heat_time_scale speeds the heat
# transfer up so that this happens within time.end. All keys: docs/scene-format.md.
name: default-slope
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 4.0                       # s, simulated time to stop at (it is gone by about 2 s)
  output_interval: 0.05          # s, simulated time between output frames

# Particles leaving this box are removed. It holds the whole plate (length 0.08 at 30 deg
# spans +-0.0346 m in x and +-0.02 m in z) plus a 1 cm margin.
domain:
  min: [-0.045, -0.025, -0.03]   # m
  max: [0.045, 0.025, 0.03]      # m

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 3.3e-4       # m, dx: the lattice the drop is seeded on
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 35.0              # degC, t_a: warmer than the drop, so the drop heats up

model:
  tension_c: 8.0e-5              # N, c of Abe et al. eq. (1)
  tension_form: paper            # paper (eq. 1 as written) | conservative (pairwise cohesion:
                                 # a drop at rest stays at rest, docs/model.md 3)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count
  remove_net_tension: true       # subtract each drop's mean tension force
  tension_threshold_ramp: 15     # neighbours; fade Abe's force out below N instead of a hard
                                 # switch (0 = the paper): a calmer drop, see docs/validation.md
  drag_kr: 7.0e-7                # N, k_r of Sato et al. eq. (2); 0 = no contact-angle drag
                                 # (without it the drop accelerates off the plate in 0.2 s)
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 30.0  # degC, a particle reaching it is erased
  heat_time_scale: 30.0          # multiplies dt in the heat equations (1 = the paper);
                                 # 30 makes the drop evaporate in seconds, not minutes
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

collision:
  backend: bullet                # bullet | fcl: the library that finds the triangles near a
                                 # particle; both give the same contacts, bullet is 10-20x faster

# The drop's centre sits radius + dx/2 above the plate along its normal (sin 30, 0, cos 30),
# 15 mm up-slope from the plate centre along (-cos 30, 0, sin 30).
drops:
  - shape: sphere
    position: [-0.011908, 0.0, 0.009375]  # m, centre
    radius: 2.0e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC, initial

# A generated plate, centred at position, descending towards +x.
surfaces:
  - slope_deg: 30.0              # deg
    length: 0.08                 # m, down the slope
    width: 0.03                  # m, across the slope
    position: [0.0, 0.0, 0.0]    # m, plate centre
    rotation_deg: [0.0, 0.0, 0.0]  # deg, extra rotation about x, y, z
    temperature: 35.0            # degC, t_s: at air temperature, as in a warm room
    conductivity_l: 0.05         # 1/s, l of Hirayama et al. (surface to particle)
    friction: 0.0                # 1/s, rate at which touching particles lose tangential speed
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once every particle has evaporated
)yaml";

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kAbsoluteZero = -273.15;  // degC

// Shortest text that reads back as exactly the same double.
std::string fmt(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// One step of a field path: a map key, or a list index (index >= 0).
struct Step {
  std::string key;
  long index = -1;
  bool operator==(const Step&) const = default;
};
using Path = std::vector<Step>;

// As in the scene file: drops[0].radius
std::string file_style(const Path& path) {
  std::string s;
  for (const Step& st : path) {
    if (st.index >= 0) {
      // Appended piecewise: `"[" + std::to_string(..)` trips GCC 12's bogus -Wrestrict.
      s += '[';
      s += std::to_string(st.index);
      s += ']';
    } else {
      if (!s.empty()) s += ".";
      s += st.key;
    }
  }
  return s;
}

// Where values came from, for error messages.
struct Context {
  std::string source;  // file name as given, or "<default scene>"
  // Subtrees put there by `--set`, with the key as the user typed it; errors inside them name
  // the override, because a line number would point into the wrong text.
  std::vector<std::pair<Path, std::string>> overridden;

  const std::string* override_for(const Path& path) const {
    const std::string* best = nullptr;
    std::size_t best_len = 0;
    for (const auto& [p, key] : overridden) {
      if (p.size() <= path.size() && std::equal(p.begin(), p.end(), path.begin()) &&
          (best == nullptr || p.size() >= best_len)) {
        best = &key;
        best_len = p.size();
      }
    }
    return best;
  }
};

[[noreturn]] void fail_at(const Context& ctx, const Path& path, int line, const std::string& what) {
  if (const std::string* key = ctx.override_for(path)) {
    const std::string field = file_style(path);
    std::string dotted;
    for (const Step& st : path) {
      if (!dotted.empty()) dotted += ".";
      dotted += st.index >= 0 ? std::to_string(st.index) : st.key;
    }
    if (dotted == *key) throw SceneError("--set " + *key + ": " + what);
    throw SceneError("--set " + *key + ": " + field + ": " + what);
  }
  std::string msg = ctx.source + ":";
  if (line > 0) msg += std::to_string(line) + ":";
  msg += " ";
  if (!path.empty()) msg += file_style(path) + ": ";
  throw SceneError(msg + what);
}

int line_of(const YAML::Node& node, int fallback) {
  if (!node.IsDefined()) return fallback;
  const int line = node.Mark().line;
  return line >= 0 ? line + 1 : fallback;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return "nothing";
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? "the string \"" + node.Scalar() + "\""
                               : "\"" + node.Scalar() + "\"";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size());
    case YAML::NodeType::Map:
      return "a map";
  }
  return "something else";
}

// Allowed values of a number; open ends are exclusive.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string text(const std::string& unit) const {
    const std::string u = unit.empty() ? "" : " " + unit;
    if (hi == kInf) return std::string(lo_open ? "> " : ">= ") + fmt(lo) + u;
    if (lo == -kInf) return std::string(hi_open ? "< " : "<= ") + fmt(hi) + u;
    return std::string("in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
           (hi_open ? ")" : "]") + u;
  }
};
constexpr Range kAny{};
constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kNonNegative{0.0, kInf, false, false};
constexpr Range kUnit{0.0, 1.0, false, false};  // [0, 1]
constexpr Range kTemperature{kAbsoluteZero, kInf, true, false};

// A node being read, with its path and line for error messages.
struct Field {
  const Context* ctx;
  YAML::Node node;
  Path path;
  int line;  // 1-based; 0 when unknown

  [[noreturn]] void fail(const std::string& what) const { fail_at(*ctx, path, line, what); }

  Field element(std::size_t i) const {
    Path p = path;
    p.push_back({"", static_cast<long>(i)});
    const YAML::Node e = node[i];
    return {ctx, e, std::move(p), line_of(e, line)};
  }

  double number(const Range& range = kAny, const std::string& unit = "") const {
    double x = 0.0;
    if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<double>::decode(node, x)) {
      fail("expected a number" + (unit.empty() ? "" : " (" + unit + ")") + ", got " +
           describe(node));
    }
    if (!std::isfinite(x)) fail("must be a finite number, got " + node.Scalar());
    if (!range.contains(x)) fail("must be " + range.text(unit) + ", got " + fmt(x));
    return x;
  }

  int integer(int min) const {
    // Our own parse: yaml-cpp's would read 010 as octal and 0x10 as hex.
    int x = 0;
    const std::string s = node.IsScalar() ? node.Scalar() : "";
    const char* end = s.data() + s.size();
    const char* start = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
    const auto res = std::from_chars(start, end, x);
    if (!node.IsScalar() || node.Tag() == "!" || s.empty() || res.ec != std::errc() ||
        res.ptr != end) {
      fail("expected a whole number, got " + describe(node));
    }
    if (x < min) fail("must be >= " + std::to_string(min) + ", got " + std::to_string(x));
    return x;
  }

  bool boolean() const {
    bool b = false;
    if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, b)) {
      fail("expected true or false, got " + describe(node));
    }
    return b;
  }

  std::string text() const {
    if (!node.IsScalar()) fail("expected a text value, got " + describe(node));
    return node.Scalar();
  }

  // One of `names`, returned as its index.
  std::size_t choice(const std::vector<std::string>& names) const {
    const std::string s = node.IsScalar() ? node.Scalar() : "";
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (node.IsScalar() && s == names[i]) return i;
    }
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : " | ") + n;
    fail("expected one of " + list + ", got " + describe(node));
  }

  Vec3 vec3(const Range& range = kAny, const std::string& unit = "") const {
    if (!node.IsSequence() || node.size() != 3) {
      fail("expected a list of 3 numbers [x, y, z]" + (unit.empty() ? "" : " (" + unit + ")") +
           ", got " + describe(node));
    }
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i)
      v[static_cast<Eigen::Index>(i)] = element(i).number(range, unit);
    return v;
  }
};

// A known key of a map and how to read its value.
struct Key {
  std::string name;
  std::function<void(const Field&)> read;
};

Key num(std::string name, double& out, Range range, std::string unit = "") {
  return {std::move(name), [&out, range, unit](const Field& f) { out = f.number(range, unit); }};
}
Key vec(std::string name, Vec3& out, Range range = kAny, std::string unit = "") {
  return {std::move(name), [&out, range, unit](const Field& f) { out = f.vec3(range, unit); }};
}
Key whole(std::string name, int& out, int min) {
  return {std::move(name), [&out, min](const Field& f) { out = f.integer(min); }};
}
Key flag(std::string name, bool& out) {
  return {std::move(name), [&out](const Field& f) { out = f.boolean(); }};
}
Key section(std::string name, std::function<void(const Field&)> read) {
  return {std::move(name), std::move(read)};
}

// Reads a map: every key must be in `keys`; values are read in the order of `keys` (not of the
// file) so later keys may depend on earlier ones. Absent keys keep their defaults.
void read_map(const Field& f, const std::vector<Key>& keys) {
  if (f.node.IsNull()) return;  // `fluid:` with nothing under it: all defaults
  if (!f.node.IsMap()) {
    std::string names;
    for (const Key& k : keys) names += (names.empty() ? "" : ", ") + k.name;
    f.fail("expected a map with keys " + names + ", got " + describe(f.node));
  }
  std::map<std::string, Field> found;
  for (const auto& kv : f.node) {
    Path p = f.path;
    const int line = line_of(kv.first, f.line);
    if (!kv.first.IsScalar()) fail_at(*f.ctx, p, line, "field names must be plain words");
    const std::string name = kv.first.Scalar();
    p.push_back({name});
    const auto known =
        std::find_if(keys.begin(), keys.end(), [&](const Key& k) { return k.name == name; });
    if (known == keys.end()) {
      std::string best;
      std::size_t best_d = std::numeric_limits<std::size_t>::max();
      for (const Key& k : keys) {
        const std::size_t d = edit_distance(name, k.name);
        if (d < best_d) best_d = d, best = k.name;
      }
      if (best_d <= std::max<std::size_t>(2, name.size() / 3)) {
        fail_at(*f.ctx, p, line, "unknown field (did you mean " + best + "?)");
      }
      std::string names;
      for (const Key& k : keys) names += (names.empty() ? "" : ", ") + k.name;
      fail_at(*f.ctx, p, line, "unknown field (expected one of: " + names + ")");
    }
    if (found.count(name) != 0) fail_at(*f.ctx, p, line, "given twice");
    found.emplace(name, Field{f.ctx, kv.second, std::move(p), line});
  }
  for (const Key& k : keys) {
    const auto it = found.find(k.name);
    if (it != found.end()) k.read(it->second);
  }
}

void read_material(std::vector<Key>& keys, SurfaceMaterial& m) {
  keys.push_back(num("temperature", m.temperature, kTemperature, "degC"));
  keys.push_back(num("conductivity_l", m.conductivity_l, Range{0.0, 1.0, false, true}, "1/s"));
  keys.push_back(num("friction", m.friction, kNonNegative, "1/s"));
  keys.push_back(num("restitution", m.restitution, kUnit));
  keys.push_back(num("tension_c", m.tension_c, kNonNegative, "N"));
}

// A list of names (of parts or materials in a mesh file): non-empty texts, none twice.
std::vector<std::string> name_list(const Field& f, const std::string& what) {
  if (!f.node.IsSequence() || f.node.size() == 0)
    f.fail("expected a non-empty list of names of " + what + ", e.g. [body, lid], got " +
           describe(f.node));
  std::vector<std::string> names;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Field e = f.element(i);
    if (!e.node.IsScalar() || e.node.Scalar().empty())
      e.fail("expected a name of one of the " + what + ", got " + describe(e.node));
    if (std::find(names.begin(), names.end(), e.node.Scalar()) != names.end())
      e.fail("\"" + e.node.Scalar() + "\" is given twice");
    names.push_back(e.node.Scalar());
  }
  return names;
}

SurfaceSpec read_surface(const Field& f, const std::filesystem::path& base) {
  SurfaceSpec s;
  if (f.node.IsMap() && f.node["mesh"].IsDefined()) s.kind = SurfaceSpec::Kind::mesh;
  const bool is_mesh = s.kind == SurfaceSpec::Kind::mesh;
  // Slope-only and mesh-only keys are rejected on the other kind: silently ignoring them would
  // hide a scene that does not do what its author thinks.
  auto only = [](bool ok, const char* what, std::function<void(const Field&)> read) {
    return [ok, what, read](const Field& k) {
      if (!ok) k.fail(std::string("only applies to ") + what);
      read(k);
    };
  };
  const char* slope_only = "slope surfaces (this one has mesh:)";
  const char* mesh_only = "mesh surfaces (ones with mesh:)";
  std::optional<Field> scale_field;  // `scale`, once read
  std::vector<Key> keys = {
      {"mesh",
       [&](const Field& k) {
         const std::string text = k.text();
         if (text.empty()) k.fail("must name a mesh file, got an empty string");
         std::filesystem::path p(text);
         if (p.is_relative()) p = base / p;
         s.mesh = std::filesystem::absolute(p).lexically_normal();
       }},
      {"scale", only(is_mesh, mesh_only,
                     [&](const Field& k) {
                       s.scale = k.number(kPositive);
                       scale_field = k;
                     })},
      // After scale (keys are read in this order), so that giving both can be caught.
      {"units", only(is_mesh, mesh_only,
                     [&](const Field& k) {
                       if (scale_field) {
                         const std::string* key = scale_field->ctx->override_for(scale_field->path);
                         k.fail("give either scale or units, not both (scale is " +
                                (key ? "--set " + *key : "on line " + std::to_string(scale_field->line)) +
                                "); expected one of them");
                       }
                       const std::size_t u = k.choice({"m", "cm", "mm", "in"});
                       s.scale = std::array{1.0, 0.01, 0.001, 0.0254}[u];
                     })},
      {"up_axis", only(is_mesh, mesh_only,
                       [&](const Field& k) {
                         s.up_axis = k.choice({"y", "z"}) == 0 ? SurfaceSpec::UpAxis::y
                                                               : SurfaceSpec::UpAxis::z;
                       })},
      {"parts", only(is_mesh, mesh_only,
                     [&](const Field& k) { s.parts = name_list(k, "meshes (parts) of the file"); })},
      {"materials", only(is_mesh, mesh_only,
                         [&](const Field& k) { s.materials = name_list(k, "materials of the file"); })},
      {"slope_deg", only(!is_mesh, slope_only,
                         [&](const Field& k) {
                           s.slope_deg = k.number(Range{-90.0, 90.0, true, true}, "deg");
                         })},
      {"length",
       only(!is_mesh, slope_only, [&](const Field& k) { s.length = k.number(kPositive, "m"); })},
      {"width",
       only(!is_mesh, slope_only, [&](const Field& k) { s.width = k.number(kPositive, "m"); })},
      vec("position", s.position, kAny, "m"),
      vec("rotation_deg", s.rotation_deg, kAny, "deg"),
      {"contact_angle_deg",
       [&](const Field& k) { s.contact_angle_deg = k.number(Range{0.0, 180.0, true, true}, "deg"); }},
  };
  read_material(keys, s.material);
  // Last, so that each override starts from the surface's own (already read) material.
  keys.push_back(
      {"material_overrides", only(is_mesh, mesh_only, [&](const Field& k) {
         if (!k.node.IsMap() || k.node.size() == 0)
           k.fail("expected a map from material names of the file to their surface parameters, "
                  "e.g. { ptfe: { friction: 0 } }, got " + describe(k.node));
         for (const auto& kv : k.node) {
           Path p = k.path;
           const int line = line_of(kv.first, k.line);
           if (!kv.first.IsScalar() || kv.first.Scalar().empty())
             fail_at(*k.ctx, p, line, "material names must be plain non-empty text");
           p.push_back({kv.first.Scalar()});
           SurfaceSpec::MaterialOverride o{kv.first.Scalar(), s.material};
           std::vector<Key> material_keys;
           read_material(material_keys, o.material);
           const Field entry{k.ctx, kv.second, std::move(p), line};
           if (!kv.second.IsMap())
             entry.fail("expected a map of temperature, conductivity_l, friction, restitution, tension_c, got " +
                        describe(kv.second));
           read_map(entry, material_keys);
           s.material_overrides.push_back(std::move(o));
         }
       })});
  if (!f.node.IsMap())
    f.fail("expected a map (a slope, or a mesh: surface), got " + describe(f.node));
  read_map(f, keys);
  if (s.contact_angle_deg && s.material.tension_c >= 0.0)
    f.fail("contact_angle_deg and tension_c both set; expected one of them (the angle is "
           "reached by calibrating c)");
  return s;
}

// The checks against the model are here because a drop that evaporates at once, is smaller than
// one particle or starts outside the domain would silently simulate nothing.
DropSpec read_drop(const Field& f, const Model& m, const Field* evaporation_field) {
  const double dx = m.fluid.particle_spacing;
  const double evaporation = m.heat.evaporation_temperature;
  DropSpec d;
  bool has_size = false;
  Field temperature_field = f;
  bool has_temperature = false;
  auto size_check = [dx](const Field& k, double size, const std::string& what) {
    if (size < dx) {
      k.fail(what + " " + fmt(size) + " m is smaller than fluid.particle_spacing " + fmt(dx) +
             " m, so no particle would be seeded; expected >= " + fmt(dx) + " m");
    }
  };
  if (!f.node.IsMap()) f.fail("expected a map describing a drop, got " + describe(f.node));
  read_map(f, {
                  {"shape",
                   [&](const Field& k) {
                     d.shape = k.choice({"sphere", "box"}) == 0 ? DropSpec::Shape::sphere
                                                                : DropSpec::Shape::box;
                   }},
                  {"position",
                   [&](const Field& k) {
                     d.position = k.vec3(kAny, "m");
                     if ((d.position.array() < m.domain_min.array()).any() ||
                         (d.position.array() > m.domain_max.array()).any()) {
                       k.fail("lies outside the domain [" + fmt(m.domain_min.x()) + ", " +
                              fmt(m.domain_max.x()) + "] x [" + fmt(m.domain_min.y()) + ", " +
                              fmt(m.domain_max.y()) + "] x [" + fmt(m.domain_min.z()) + ", " +
                              fmt(m.domain_max.z()) + "] m, where particles are removed at once");
                     }
                   }},
                  {"radius",
                   [&](const Field& k) {
                     if (d.shape != DropSpec::Shape::sphere)
                       k.fail("only applies to shape: sphere (a box has size:)");
                     d.radius = k.number(kPositive, "m");
                     size_check(k, 2.0 * d.radius, "diameter");
                   }},
                  {"size",
                   [&](const Field& k) {
                     if (d.shape != DropSpec::Shape::box)
                       k.fail("only applies to shape: box (a sphere has radius:)");
                     d.box_size = k.vec3(kPositive, "m");
                     size_check(k, d.box_size.minCoeff(), "smallest edge");
                     has_size = true;
                   }},
                  vec("velocity", d.velocity, kAny, "m/s"),
                  {"temperature",
                   [&](const Field& k) {
                     d.temperature = k.number(kTemperature, "degC");
                     temperature_field = k;
                     has_temperature = true;
                   }},
              });
  if (d.shape == DropSpec::Shape::box && !has_size) f.fail("shape: box needs size: [x, y, z] (m)");
  if (d.shape == DropSpec::Shape::sphere) size_check(f, 2.0 * d.radius, "diameter");
  if (!(d.temperature < evaporation)) {
    const Field& blame =
        has_temperature || evaporation_field == nullptr ? temperature_field : *evaporation_field;
    blame.fail("drop temperature " + fmt(d.temperature) +
               " degC is not below model.evaporation_temperature " + fmt(evaporation) +
               " degC, so the whole drop would evaporate in the first step; "
               "expected evaporation_temperature > drop temperature");
  }
  return d;
}

void check_domain(const Field& f, const Model& m) {
  for (Eigen::Index a = 0; a < 3; ++a) {
    if (!(m.domain_min[a] < m.domain_max[a])) {
      const char* axis[] = {"x", "y", "z"};
      f.fail(std::string("min must be below max on every axis; on ") + axis[a] + " min is " +
             fmt(m.domain_min[a]) + " m and max is " + fmt(m.domain_max[a]) + " m");
    }
  }
}

Scene read_scene(const Field& root, const std::filesystem::path& base) {
  Scene s;
  Model& m = s.model;
  FluidParams& fl = m.fluid;
  std::optional<Field> evaporation_field;
  bool domain_checked = false;
  bool has_drops = false;
  read_map(
      root,
      {
          {"name",
           [&](const Field& k) {
             s.name = k.text();
             if (s.name.empty()) k.fail("must not be empty");
           }},
          whole("threads", s.threads, 0),
          section("time",
                  [&](const Field& k) {
                    read_map(k, {num("end", s.time.end, kPositive, "s"),
                                 num("output_interval", s.time.output_interval, kPositive, "s")});
                  }),
          section("domain",
                  [&](const Field& k) {
                    read_map(k, {vec("min", m.domain_min, kAny, "m"),
                                 vec("max", m.domain_max, kAny, "m")});
                    check_domain(k, m);
                    domain_checked = true;
                  }),
          section("fluid",
                  [&](const Field& k) {
                    read_map(k, {
                                    num("rest_density", fl.rest_density, kPositive, "kg/m^3"),
                                    num("particle_spacing", fl.particle_spacing, kPositive, "m"),
                                    num("smoothing_ratio", fl.smoothing_ratio, Range{1.0, 3.0}),
                                    num("sound_speed", fl.sound_speed, kNonNegative, "m/s"),
                                    num("tait_gamma", fl.tait_gamma, kPositive),
                                    num("viscosity_alpha", fl.viscosity_alpha, kNonNegative),
                                    num("kinematic_viscosity", fl.kinematic_viscosity, kNonNegative,
                                        "m^2/s"),
                                    num("cfl", fl.cfl, Range{0.0, 1.0, true, false}),
                                    num("max_time_step", fl.max_time_step, kPositive, "s"),
                                    vec("gravity", fl.gravity, kAny, "m/s^2"),
                                    num("gravity_ramp_time", fl.gravity_ramp_time, kNonNegative, "s"),
                                    num("neighbour_skin", fl.neighbour_skin, Range{0.0, 1.0}),
                                    {"wall_pressure",
                                     [&](const Field& e) {
                                       fl.wall_pressure =
                                           e.choice({"mirror", "consistent"}) == 0
                                               ? WallPressure::mirror
                                               : WallPressure::consistent;
                                     }},
                                });
                  }),
          section("air",
                  [&](const Field& k) {
                    read_map(k, {num("temperature", m.heat.air_temperature, kTemperature, "degC")});
                  }),
          section("model",
                  [&](const Field& k) {
                    read_map(
                        k,
                        {
                            num("tension_c", m.tension.c, kNonNegative, "N"),
                            {"tension_form",
                             [&](const Field& e) {
                               m.tension.form = e.choice({"paper", "conservative"}) == 0
                                                    ? TensionForm::paper
                                                    : TensionForm::conservative;
                             }},
                            whole("neighbour_threshold", m.tension.neighbour_threshold, 0),
                            flag("remove_net_tension", m.tension.remove_net_force),
                            num("tension_threshold_ramp", m.tension.threshold_ramp, kNonNegative,
                                "neighbours"),
                            num("tension_wall_adhesion", m.tension.wall_adhesion, kNonNegative),
                            num("tension_c_per_length", m.tension.c_per_length, kNonNegative,
                                "N/m"),
                            num("drag_kr", m.drag.k_r, kNonNegative, "N"),
                            num("drag_contact_line_kr", m.drag.contact_line_k, kNonNegative,
                                "N/m"),
                            num("drag_contact_line_friction", m.drag.contact_line_friction,
                                kNonNegative, "Pa s"),
                            num("drag_pinning", m.drag.pinning, kNonNegative, "N/m"),
                            num("drag_velocity_epsilon", m.drag.velocity_epsilon, kPositive, "m/s"),
                            num("conductivity_k", m.heat.conductivity_k, kNonNegative, "1/s"),
                            {"evaporation_temperature",
                             [&](const Field& e) {
                               m.heat.evaporation_temperature = e.number(kTemperature, "degC");
                               evaporation_field = e;
                             }},
                            num("heat_time_scale", m.heat.heat_time_scale, kPositive),
                            {"neighbour_heat_rule",
                             [&](const Field& e) {
                               m.heat.neighbour_rule = e.choice({"paper", "symmetric"}) == 0
                                                           ? NeighbourHeatRule::paper_one_sided
                                                           : NeighbourHeatRule::symmetric;
                             }},
                        });
                  }),
          section("collision",
                  [&](const Field& k) {
                    read_map(k, {{"backend", [&](const Field& e) {
                                    s.collision.backend = e.choice({"fcl", "bullet"}) == 0
                                                              ? CollisionBackend::fcl
                                                              : CollisionBackend::bullet;
                                  }}});
                  }),
          section("surfaces",
                  [&](const Field& k) {
                    if (k.node.IsNull()) return;
                    if (!k.node.IsSequence())
                      k.fail("expected a list of surfaces, got " + describe(k.node));
                    // The first surface that sets contact_angle_deg, for the check below.
                    std::optional<Field> first;
                    for (std::size_t i = 0; i < k.node.size(); ++i) {
                      const Field e = k.element(i);
                      s.surfaces.push_back(read_surface(e, base));
                      if (!s.surfaces.back().contact_angle_deg) continue;
                      const YAML::Node& map = e.node;  // const: operator[] must not insert
                      Path p = e.path;
                      p.push_back({"contact_angle_deg"});
                      Field a{e.ctx, map["contact_angle_deg"], std::move(p),
                              line_of(map["contact_angle_deg"], e.line)};
                      if (!first) {
                        first = std::move(a);
                        continue;
                      }
                      const double angle = *s.surfaces.back().contact_angle_deg;
                      const double want = s.surfaces[static_cast<std::size_t>(
                                                         first->path[1].index)]
                                              .contact_angle_deg.value();
                      if (angle != want) {
                        const std::string* key = first->ctx->override_for(first->path);
                        a.fail(fmt(angle) + " deg differs from " + file_style(first->path) + " " +
                               fmt(want) + " deg (" +
                               (key ? "--set " + *key : "line " + std::to_string(first->line)) +
                               "); different contact angles per surface are not supported yet");
                      }
                    }
                  }),
          section("drops",
                  [&](const Field& k) {
                    if (k.node.IsNull())
                      return;  // `drops:` with nothing: the default drop, as if absent
                    has_drops = true;
                    if (!k.node.IsSequence())
                      k.fail("expected a list of drops, got " + describe(k.node));
                    const Field* evap = evaporation_field ? &*evaporation_field : nullptr;
                    for (std::size_t i = 0; i < k.node.size(); ++i) {
                      s.drops.push_back(read_drop(k.element(i), m, evap));
                    }
                  }),
          flag("stop_when_evaporated", s.stop_when_evaporated),
      });

  if (!domain_checked) check_domain(root, m);
  if (!has_drops) {
    // The documented default, checked like a written one.
    Field none{root.ctx, YAML::Node(YAML::NodeType::Map), {{"drops"}, {"", 0}}, root.line};
    s.drops.push_back(read_drop(none, m, evaporation_field ? &*evaporation_field : nullptr));
  }
  m.surfaces.clear();
  for (const SurfaceSpec& surface : s.surfaces) m.surfaces.push_back(surface.material);
  return s;
}

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

[[noreturn]] void override_error(const std::string& key, const std::string& what) {
  throw SceneError("--set " + key + ": " + what);
}

// Puts one `--set` value into the tree, creating missing maps on the way.
void apply_override(YAML::Node& root, const Override& o, Context& ctx) {
  const std::string& key = o.first;
  auto fail = [&key](const std::string& what) { override_error(key, what); };
  const std::vector<std::string> parts = split_key(key);
  for (const std::string& p : parts) {
    if (p.empty())
      fail(
          "empty name in the key; expected a dotted path such as model.tension_c or "
          "surfaces.0.slope_deg");
  }
  YAML::Node value;
  try {
    value = YAML::Load(o.second);
  } catch (const YAML::Exception& e) {
    fail("cannot read the value \"" + o.second + "\" as YAML (" + e.msg + ")");
  }
  YAML::Node cur = root;
  Path path;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (cur.IsSequence()) {
      const std::string here = file_style(path);
      if (!is_index(part))
        fail(here + " is a list; expected an index such as " + here + ".0, got " + part);
      const std::size_t index = std::stoul(part);
      if (index >= cur.size()) {
        fail("there is no " + here + "[" + part + "] (the scene has " + std::to_string(cur.size()) +
             ")");
      }
      path.push_back({"", static_cast<long>(index)});
      if (last) {
        cur[index] = value;
        ctx.overridden.emplace_back(path, key);
      } else {
        cur.reset(cur[index]);
      }
    } else if (cur.IsMap() || cur.IsNull()) {
      path.push_back({part});
      if (last) {
        cur[part] = value;
        ctx.overridden.emplace_back(path, key);
      } else {
        YAML::Node next = cur[part];
        if (!next.IsDefined() || next.IsNull()) {
          if (is_index(parts[i + 1])) {
            fail("there is no " + file_style(path) + "[" + parts[i + 1] +
                 "] (the scene file has no " + part + " list)");
          }
          cur[part] = YAML::Node(YAML::NodeType::Map);
          ctx.overridden.emplace_back(path, key);
        }
        cur.reset(cur[part]);
      }
    } else {
      fail(file_style(path) + " is a single value, not a map or list");
    }
  }
}

void emit_vec(std::ostream& out, const Vec3& v) {
  out << "[" << fmt(v.x()) << ", " << fmt(v.y()) << ", " << fmt(v.z()) << "]\n";
}

// Double-quoted YAML scalar, so no name or path can be mistaken for a number, bool or null.
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      q += buf;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

}  // namespace

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> overrides;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw SceneError("--set " + s + ": expected key=value, e.g. surfaces.0.slope_deg=45");
    }
    overrides.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  return overrides;
}

Scene parse_scene(const std::string& yaml_text, const std::filesystem::path& source_name,
                  const std::vector<Override>& overrides) {
  Context ctx;
  ctx.source = source_name.empty() ? std::string("<default scene>") : source_name.string();
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw SceneError(ctx.source + ":" + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw SceneError(ctx.source + ": YAML error: " + e.msg);
  }
  if (root.IsNull()) {
    throw SceneError(
        ctx.source +
        ":1: the scene file is empty; expected a YAML map of scene fields "
        "(name, time, domain, fluid, air, model, drops, surfaces; see docs/scene-format.md)");
  }
  if (!root.IsMap()) {
    throw SceneError(ctx.source + ":" + std::to_string(line_of(root, 1)) +
                     ": expected a YAML map of scene fields (name, time, domain, ...), got " +
                     describe(root));
  }
  try {
    for (const Override& o : overrides) apply_override(root, o, ctx);
    Scene scene = read_scene(Field{&ctx, root, {}, 1}, source_name.parent_path());
    scene.source = source_name;
    return scene;
  } catch (const YAML::Exception& e) {
    // Should not happen (every read is checked), but must not escape as a non-SceneError.
    throw SceneError(ctx.source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Scene load_scene(const std::filesystem::path& path, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw SceneError(path.string() + ": cannot read scene file (it is a directory)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SceneError(path.string() + ": cannot read scene file (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path.string() + ": cannot read scene file (read error)");
  return parse_scene(text.str(), path, overrides);
}

const std::string& default_scene_yaml() {
  static const std::string text = kDefaultSceneYaml;
  return text;
}

Scene default_scene(const std::vector<Override>& overrides) {
  return parse_scene(default_scene_yaml(), "", overrides);
}

std::string to_yaml(const Scene& s) {
  const Model& m = s.model;
  const FluidParams& f = m.fluid;
  std::ostringstream o;
  o << "name: " << quoted(s.name) << "\n";
  o << "threads: " << s.threads << "\n";
  o << "time:\n";
  o << "  end: " << fmt(s.time.end) << "\n";
  o << "  output_interval: " << fmt(s.time.output_interval) << "\n";
  o << "domain:\n";
  o << "  min: ", emit_vec(o, m.domain_min);
  o << "  max: ", emit_vec(o, m.domain_max);
  o << "fluid:\n";
  o << "  rest_density: " << fmt(f.rest_density) << "\n";
  o << "  particle_spacing: " << fmt(f.particle_spacing) << "\n";
  o << "  smoothing_ratio: " << fmt(f.smoothing_ratio) << "\n";
  o << "  sound_speed: " << fmt(f.sound_speed) << "\n";
  o << "  tait_gamma: " << fmt(f.tait_gamma) << "\n";
  o << "  viscosity_alpha: " << fmt(f.viscosity_alpha) << "\n";
  o << "  kinematic_viscosity: " << fmt(f.kinematic_viscosity) << "\n";
  o << "  cfl: " << fmt(f.cfl) << "\n";
  o << "  max_time_step: " << fmt(f.max_time_step) << "\n";
  o << "  gravity: ", emit_vec(o, f.gravity);
  o << "  gravity_ramp_time: " << fmt(f.gravity_ramp_time) << "\n";
  o << "  neighbour_skin: " << fmt(f.neighbour_skin) << "\n";
  o << "  wall_pressure: "
    << (f.wall_pressure == WallPressure::consistent ? "consistent" : "mirror") << "\n";
  o << "air:\n";
  o << "  temperature: " << fmt(m.heat.air_temperature) << "\n";
  o << "model:\n";
  o << "  tension_c: " << fmt(m.tension.c) << "\n";
  o << "  tension_form: "
    << (m.tension.form == TensionForm::conservative ? "conservative" : "paper") << "\n";
  o << "  neighbour_threshold: " << m.tension.neighbour_threshold << "\n";
  o << "  remove_net_tension: " << (m.tension.remove_net_force ? "true" : "false") << "\n";
  o << "  tension_threshold_ramp: " << fmt(m.tension.threshold_ramp) << "\n";
  o << "  tension_wall_adhesion: " << fmt(m.tension.wall_adhesion) << "\n";
  o << "  tension_c_per_length: " << fmt(m.tension.c_per_length) << "\n";
  o << "  drag_kr: " << fmt(m.drag.k_r) << "\n";
  o << "  drag_contact_line_kr: " << fmt(m.drag.contact_line_k) << "\n";
  o << "  drag_contact_line_friction: " << fmt(m.drag.contact_line_friction) << "\n";
  o << "  drag_pinning: " << fmt(m.drag.pinning) << "\n";
  o << "  drag_velocity_epsilon: " << fmt(m.drag.velocity_epsilon) << "\n";
  o << "  conductivity_k: " << fmt(m.heat.conductivity_k) << "\n";
  o << "  evaporation_temperature: " << fmt(m.heat.evaporation_temperature) << "\n";
  o << "  heat_time_scale: " << fmt(m.heat.heat_time_scale) << "\n";
  o << "  neighbour_heat_rule: "
    << (m.heat.neighbour_rule == NeighbourHeatRule::symmetric ? "symmetric" : "paper") << "\n";
  o << "collision:\n";
  o << "  backend: " << (s.collision.backend == CollisionBackend::bullet ? "bullet" : "fcl") << "\n";
  o << "drops:" << (s.drops.empty() ? " []" : "") << "\n";
  for (const DropSpec& d : s.drops) {
    const bool sphere = d.shape == DropSpec::Shape::sphere;
    o << "  - shape: " << (sphere ? "sphere" : "box") << "\n";
    o << "    position: ", emit_vec(o, d.position);
    if (sphere) {
      o << "    radius: " << fmt(d.radius) << "\n";
    } else {
      o << "    size: ", emit_vec(o, d.box_size);
    }
    o << "    velocity: ", emit_vec(o, d.velocity);
    o << "    temperature: " << fmt(d.temperature) << "\n";
  }
  o << "surfaces:" << (s.surfaces.empty() ? " []" : "") << "\n";
  for (const SurfaceSpec& su : s.surfaces) {
    if (su.kind == SurfaceSpec::Kind::mesh) {
      o << "  - mesh: " << quoted(std::filesystem::absolute(su.mesh).lexically_normal().string())
        << "\n";
      o << "    scale: " << fmt(su.scale) << "\n";
      o << "    up_axis: " << (su.up_axis == SurfaceSpec::UpAxis::y ? "y" : "z") << "\n";
      for (const auto& [key, names] : {std::pair{"parts", &su.parts}, std::pair{"materials", &su.materials}}) {
        if (names->empty()) continue;
        o << "    " << key << ": [";
        for (std::size_t i = 0; i < names->size(); ++i) o << (i ? ", " : "") << quoted((*names)[i]);
        o << "]\n";
      }
    } else {
      o << "  - slope_deg: " << fmt(su.slope_deg) << "\n";
      o << "    length: " << fmt(su.length) << "\n";
      o << "    width: " << fmt(su.width) << "\n";
    }
    o << "    position: ", emit_vec(o, su.position);
    o << "    rotation_deg: ", emit_vec(o, su.rotation_deg);
    o << "    temperature: " << fmt(su.material.temperature) << "\n";
    o << "    conductivity_l: " << fmt(su.material.conductivity_l) << "\n";
    o << "    friction: " << fmt(su.material.friction) << "\n";
    o << "    restitution: " << fmt(su.material.restitution) << "\n";
    if (su.material.tension_c >= 0.0) o << "    tension_c: " << fmt(su.material.tension_c) << "\n";
    if (su.contact_angle_deg) o << "    contact_angle_deg: " << fmt(*su.contact_angle_deg) << "\n";
    if (!su.material_overrides.empty()) o << "    material_overrides:\n";
    for (const SurfaceSpec::MaterialOverride& mo : su.material_overrides) {
      o << "      " << quoted(mo.name) << ": { temperature: " << fmt(mo.material.temperature)
        << ", conductivity_l: " << fmt(mo.material.conductivity_l)
        << ", friction: " << fmt(mo.material.friction)
        << ", restitution: " << fmt(mo.material.restitution);
      if (mo.material.tension_c >= 0.0) o << ", tension_c: " << fmt(mo.material.tension_c);
      o << " }\n";
    }
  }
  o << "stop_when_evaporated: " << (s.stop_when_evaporated ? "true" : "false") << "\n";
  return o.str();
}

}  // namespace droplet::scenes
