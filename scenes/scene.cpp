// Scene files: YAML in, Scene out, and back. docs/scene-format.md is the user-facing reference;
// its key tables are made from the key tables below (scene_keys() and the sections under it),
// the single source of truth for key names, members, ranges, units, defaults and doc lines.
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
#include <span>
#include <sstream>
#include <string_view>
#include <type_traits>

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

// A number as the docs write it: fmt's digits, exponents without leading zeros (1e-6, not
// 1e-06) and a true minus sign.
std::string doc_number(double x) {
  std::string s;
  for (const char c : fmt(x)) {
    if (c == '0' && !s.empty() && (s.back() == '-' || s.back() == '+') && s.size() >= 2 &&
        s[s.size() - 2] == 'e')
      continue;
    s += c;
  }
  std::string out;
  for (const char c : s) out += c == '-' ? std::string("−") : std::string(1, c);
  return out;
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

// A message as printable text: a NUL would cut it short (what() is a C string), other control
// bytes garble the terminal; each becomes \xNN, as the name or value holds it.
std::string printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

[[noreturn]] void throw_scene_error(const std::string& message) {
  throw SceneError(printable(message));
}

[[noreturn]] void fail_at(const Context& ctx, const Path& path, int line, const std::string& what) {
  if (const std::string* key = ctx.override_for(path)) {
    const std::string field = file_style(path);
    std::string dotted;
    for (const Step& st : path) {
      if (!dotted.empty()) dotted += ".";
      dotted += st.index >= 0 ? std::to_string(st.index) : st.key;
    }
    if (dotted == *key) throw_scene_error("--set " + *key + ": " + what);
    throw_scene_error("--set " + *key + ": " + field + ": " + what);
  }
  std::string msg = ctx.source + ":";
  if (line > 0) msg += std::to_string(line) + ":";
  msg += " ";
  if (!path.empty()) msg += file_style(path) + ": ";
  throw_scene_error(msg + what);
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
  // As the docs' "allowed" column shows it: "> 0", "≥ 0", "(0, 1]", "finite".
  std::string doc_text() const {
    if (lo == -kInf && hi == kInf) return "finite";
    if (hi == kInf) return std::string(lo_open ? "> " : "≥ ") + doc_number(lo);
    if (lo == -kInf) return std::string(hi_open ? "< " : "≤ ") + doc_number(hi);
    return std::string(lo_open ? "(" : "[") + doc_number(lo) + ", " + doc_number(hi) +
           (hi_open ? ")" : "]");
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
  std::size_t choice(std::span<const char* const> names) const {
    const std::string s = node.IsScalar() ? node.Scalar() : "";
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (node.IsScalar() && s == names[i]) return i;
    }
    std::string list;
    for (const char* n : names) list += (list.empty() ? "" : " | ") + std::string(n);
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

// The field of `key` in the map `f` if it is written there, with the line of the key as
// read_map gives it (for checks that tie keys together, after read_map).
std::optional<Field> child(const Field& f, const std::string& key) {
  if (!f.node.IsMap()) return std::nullopt;
  for (const auto& kv : f.node) {
    if (!kv.first.IsScalar() || kv.first.Scalar() != key) continue;
    Path p = f.path;
    p.push_back({key});
    return Field{f.ctx, kv.second, std::move(p), line_of(kv.first, f.line)};
  }
  return std::nullopt;
}

// "line 3", or "--set surfaces.0.scale" when an override put the field there.
std::string where(const Field& f) {
  const std::string* key = f.ctx->override_for(f.path);
  return key ? "--set " + *key : "line " + std::to_string(f.line);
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

void check_domain(const Field& f, const Model& m) {
  for (Eigen::Index a = 0; a < 3; ++a) {
    if (!(m.domain_min[a] < m.domain_max[a])) {
      const char* axis[] = {"x", "y", "z"};
      f.fail(std::string("min must be below max on every axis; on ") + axis[a] + " min is " +
             fmt(m.domain_min[a]) + " m and max is " + fmt(m.domain_max[a]) + " m");
    }
  }
}

// The physical heat takes its air and latent heat from the vapour field of the diffusion form.
void check_evaporation(const Field& f, const Model& m) {
  if (m.evaporation.heat_form == HeatForm::physical &&
      m.evaporation.form != EvaporationForm::diffusion) {
    f.fail(
        "heat_form: physical needs evaporation_form: diffusion (its air and latent heat come "
        "from the vapour field)");
  }
}

// A carried density has no wall share in it, so the wall's push is the mirror pair term alone
// (the consistent form is the gradient of that share); DFSPH solves for its density itself.
void check_density_form(const Field& f, const Model& m) {
  if (m.fluid.density_form != DensityForm::continuity) return;
  if (m.fluid.solver != PressureSolver::wcsph)
    f.fail("density_form: continuity needs solver: wcsph (dfsph solves for the density itself)");
  if (m.fluid.wall_pressure != WallPressure::mirror) {
    f.fail(
        "density_form: continuity needs wall_pressure: mirror (the carried density has no wall "
        "share, whose gradient the consistent form is)");
  }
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

std::string vec_text(const Vec3& v) {
  std::string s = "[";  // appended piecewise: see file_style
  s += fmt(v.x());
  s += ", ";
  s += fmt(v.y());
  s += ", ";
  s += fmt(v.z());
  s += ']';
  return s;
}

// ----- The key tables --------------------------------------------------------------------------
// Each section of a scene file is one table of KeySpec: a key's name, the member it sets, its
// unit, its range and its doc line. Reading (with its error messages), `--set` (which edits the
// YAML tree before it is read), writing (to_yaml), the defaults (those of the structs) and the
// key tables of docs/scene-format.md (with_key_tables, checked by tests/test_scene.cpp) all come
// from these tables. Checks that tie a key to others or to another section (a drop against the
// model, scale against units, contact_angle_deg against tension_c, one contact angle per scene,
// min < max of the domain) are code beside the tables, in read_drop, read_surface and
// read_scene: as table entries they would be contorted.

// A key that applies to some elements of a list only (slope-only, box-only keys): given on the
// others it is an error, because silently ignoring it would hide a scene that does not do what
// its author thinks. The test sees the keys read before it (`mesh:` decides the kind, `shape`
// is read first).
template <class S>
struct Only {
  bool (*applies)(const S&);
  const char* what;  // the error says "only applies to <what>"
  const char* doc;   // the docs' "applies to" column
};

// One key of a section whose values live in a struct S.
template <class S>
struct KeySpec {
  std::string name;
  std::string member;       // the field it sets, relative to S (the docs' "field" column)
  std::string unit;         // as error messages write it ("kg/m^3", "degC"); "" = none
  std::string allowed;      // the docs' "allowed" column
  std::string doc;          // the docs' "meaning" column
  std::string doc_default;  // the docs' "default" column when S{}'s value says nothing
  const Only<S>* only = nullptr;
  std::function<void(const Field&, S&)> read;         // empty: read by code beside the table
  std::function<void(const Field&, const S&)> check;  // after reading, e.g. min < max
  std::function<bool(const S&)> written;       // empty: always written (unless `only` says no)
  std::function<std::string(const S&)> value;  // the value as one line of YAML, or:
  std::function<void(std::ostream&, const S&, const std::string& indent)> block;  // nested lines
  std::function<std::string()> table;  // a section or list: its own docs table

  KeySpec applies_to(const Only<S>& o) const {
    KeySpec k = *this;
    k.only = &o;
    return k;
  }
  KeySpec also(const std::string& condition) const {  // checked by code beside the table
    KeySpec k = *this;
    k.allowed += condition;
    return k;
  }
  KeySpec default_doc(std::string text) const {
    KeySpec k = *this;
    k.doc_default = std::move(text);
    return k;
  }
  KeySpec written_when(std::function<bool(const S&)> when) const {
    KeySpec k = *this;
    k.written = std::move(when);
    return k;
  }
  KeySpec checked(std::function<void(const Field&, const S&)> c) const {
    KeySpec k = *this;
    k.check = std::move(c);
    return k;
  }
};

template <class S>
using KeyTable = std::vector<KeySpec<S>>;

// The keys of `table` as read_map reads them into `obj`.
template <class S>
std::vector<Key> bind(const KeyTable<S>& table, S& obj) {
  std::vector<Key> keys;
  for (const KeySpec<S>& k : table) {
    if (!k.read) {
      keys.push_back({k.name, nullptr});
      continue;
    }
    keys.push_back({k.name, [&k, &obj](const Field& f) {
                      if (k.only != nullptr && !k.only->applies(obj))
                        f.fail(std::string("only applies to ") + k.only->what);
                      k.read(f, obj);
                      if (k.check) k.check(f, obj);
                    }});
  }
  return keys;
}

// The reader of key `name` among `keys`, for the keys read by code beside the table.
std::function<void(const Field&)>& reader(std::vector<Key>& keys, std::string_view name) {
  for (Key& k : keys) {
    if (k.name == name) return k.read;
  }
  throw std::logic_error("no scene key " + std::string(name));
}

// Writes `obj`'s keys in block style, one per line; the first line starts with `first` (a list
// element's "  - "), the others with `indent`.
template <class S>
void emit_map(std::ostream& out, const KeyTable<S>& table, const S& obj, std::string first,
              const std::string& indent) {
  for (const KeySpec<S>& k : table) {
    if (k.only != nullptr && !k.only->applies(obj)) continue;
    if (k.written && !k.written(obj)) continue;
    if (!k.value && !k.block) continue;  // read only (`units` is written as `scale`)
    out << first << k.name << ":";
    first = indent;
    if (k.value) {
      out << " " << k.value(obj) << "\n";
    } else {
      k.block(out, obj, indent);
    }
  }
}

// A unit as the docs show it: kg/m³, °C; "–" for none.
std::string doc_unit(const std::string& unit) {
  if (unit.empty()) return "–";
  std::string s;
  for (std::size_t i = 0; i < unit.size(); ++i) {
    if (unit.compare(i, 2, "^2") == 0) {
      s += "²";
      ++i;
    } else if (unit.compare(i, 2, "^3") == 0) {
      s += "³";
      ++i;
    } else if (unit.compare(i, 4, "degC") == 0) {
      s += "°C";
      i += 3;
    } else {
      s += unit[i];
    }
  }
  return s;
}

// A markdown table cell: `|` would end it.
std::string cell(const std::string& text) {
  std::string s;
  for (const char c : text) {
    if (c == '|') s += '\\';
    s += c;
  }
  return s;
}

// The docs table of `table`: key, unit, default, allowed, (applies to,) meaning, field.
template <class S>
std::string markdown(const KeyTable<S>& table) {
  const bool some_only =
      std::any_of(table.begin(), table.end(), [](const KeySpec<S>& k) { return k.only; });
  std::string t = "| key | unit | default | allowed |";
  t += some_only ? " applies to |" : "";
  t += " meaning | field |\n|---|---|---|---|";
  t += some_only ? "---|" : "";
  t += "---|---|\n";
  const S defaults{};
  for (const KeySpec<S>& k : table) {
    std::string def = k.doc_default;
    if (def.empty() && k.value) {
      def = "`";
      for (const char c : k.value(defaults)) {  // 1e-06 as 1e-6
        if (c == '0' && def.size() >= 2 && def.back() == '-' && def[def.size() - 2] == 'e')
          continue;
        def += c;
      }
      def += "`";
    }
    t += "| `" + k.name + "` | " + cell(doc_unit(k.unit)) + " | " + cell(def) + " | " +
         cell(k.allowed) + " | ";
    if (some_only)
      t += (k.only != nullptr ? std::string(k.only->doc) : std::string("both")) + " | ";
    t += cell(k.doc) + " | " + (k.member.empty() ? "–" : "`" + k.member + "`") + " |\n";
  }
  return t;
}

// Makers of the entries of a table over S. `get` returns a reference to the member (the
// MEMBER macro below spells it once, for the docs and for the code).
template <class S>
struct Keys {
  using Spec = KeySpec<S>;

  static Spec make(std::string name, std::string member, std::string unit, std::string allowed,
                   std::string doc) {
    Spec k;
    k.name = std::move(name);
    k.member = std::move(member);
    k.unit = std::move(unit);
    k.allowed = std::move(allowed);
    k.doc = std::move(doc);
    return k;
  }

  template <class Get>
  static Spec number(std::string name, std::string member, Get get, Range range, std::string unit,
                     std::string doc) {
    Spec k = make(std::move(name), std::move(member), unit, range.doc_text(), std::move(doc));
    k.read = [get, range, unit](const Field& f, S& s) { get(s) = f.number(range, unit); };
    k.value = [get](const S& s) { return fmt(get(s)); };
    return k;
  }

  // A number that may be unset (std::optional): written only when set.
  template <class Get>
  static Spec optional_number(std::string name, std::string member, Get get, Range range,
                              std::string unit, std::string doc) {
    Spec k = make(std::move(name), std::move(member), unit, range.doc_text(), std::move(doc));
    k.read = [get, range, unit](const Field& f, S& s) { get(s) = f.number(range, unit); };
    k.written = [get](const S& s) { return get(s).has_value(); };
    k.value = [get](const S& s) { return fmt(get(s).value()); };
    k.doc_default = "not set";
    return k;
  }

  template <class Get>
  static Spec vector(std::string name, std::string member, Get get, Range range, std::string unit,
                     std::string doc) {
    const bool any = range.lo == -kInf && range.hi == kInf;
    Spec k = make(std::move(name), std::move(member), unit,
                  any ? "finite" : "each " + range.doc_text(), std::move(doc));
    k.read = [get, range, unit](const Field& f, S& s) { get(s) = f.vec3(range, unit); };
    k.value = [get](const S& s) { return vec_text(get(s)); };
    return k;
  }

  template <class Get>
  static Spec whole(std::string name, std::string member, Get get, int min, std::string doc) {
    Spec k = make(std::move(name), std::move(member), "", "whole number ≥ " + std::to_string(min),
                  std::move(doc));
    k.read = [get, min](const Field& f, S& s) { get(s) = f.integer(min); };
    k.value = [get](const S& s) { return std::to_string(get(s)); };
    return k;
  }

  template <class Get>
  static Spec flag(std::string name, std::string member, Get get, std::string doc) {
    Spec k = make(std::move(name), std::move(member), "", "`true` | `false`", std::move(doc));
    k.read = [get](const Field& f, S& s) { get(s) = f.boolean(); };
    k.value = [get](const S& s) { return get(s) ? "true" : "false"; };
    return k;
  }

  // An enum, by the names in `names` (in the enum's order).
  template <class Get, std::size_t N>
  static Spec choice(std::string name, std::string member, Get get,
                     const std::array<const char*, N>& names, std::string doc) {
    std::string allowed;
    for (const char* n : names) allowed += (allowed.empty() ? "`" : " | `") + std::string(n) + "`";
    Spec k = make(std::move(name), std::move(member), "", allowed, std::move(doc));
    using Enum = std::remove_cvref_t<decltype(get(std::declval<S&>()))>;
    k.read = [get, &names](const Field& f, S& s) { get(s) = static_cast<Enum>(f.choice(names)); };
    k.value = [get, &names](const S& s) {
      return std::string(names[static_cast<std::size_t>(get(s))]);
    };
    return k;
  }

  // Non-empty text; `empty_error` says what an empty one lacks.
  template <class Get>
  static Spec text(std::string name, std::string member, Get get, std::string empty_error,
                   std::string doc) {
    Spec k = make(std::move(name), std::move(member), "", "non-empty text", std::move(doc));
    k.read = [get, empty_error](const Field& f, S& s) {
      const std::string t = f.text();
      if (t.empty()) f.fail(empty_error);
      get(s) = t;
    };
    k.value = [get](const S& s) { return quoted(get(s)); };
    return k;
  }

  // A list of names of `what`, written when not empty (empty = all).
  template <class Get>
  static Spec list_of_names(std::string name, std::string member, Get get, std::string what,
                            std::string doc) {
    Spec k =
        make(std::move(name), std::move(member), "", "non-empty list of names", std::move(doc));
    k.read = [get, what](const Field& f, S& s) { get(s) = name_list(f, what); };
    k.written = [get](const S& s) { return !get(s).empty(); };
    k.value = [get](const S& s) {
      std::string t = "[";
      for (const std::string& n : get(s)) t += (t.size() > 1 ? ", " : "") + quoted(n);
      return t + "]";
    };
    k.doc_default = "all";
    return k;
  }

  // A nested map: the keys of `table`, in the member `get` returns.
  template <class Inner, class Get>
  static Spec section(std::string name, Get get, const KeyTable<Inner>& table) {
    Spec k = make(std::move(name), "", "", "map", "see below");
    k.read = [get, &table](const Field& f, S& s) { read_map(f, bind(table, get(s))); };
    k.block = [get, &table](std::ostream& out, const S& s, const std::string& indent) {
      out << "\n";
      emit_map(out, table, get(s), indent + "  ", indent + "  ");
    };
    k.table = [&table] { return markdown(table); };
    return k;
  }

  // A list of maps, each with the keys of `table`; read by code beside the table.
  template <class Inner, class Get>
  static Spec list(std::string name, Get get, const KeyTable<Inner>& table, std::string doc_default,
                   std::string doc) {
    Spec k = make(std::move(name), "", "", "list", std::move(doc));
    k.doc_default = std::move(doc_default);
    k.block = [get, &table](std::ostream& out, const S& s, const std::string& indent) {
      const auto& items = get(s);
      out << (items.empty() ? " []\n" : "\n");
      for (const Inner& item : items) emit_map(out, table, item, indent + "  - ", indent + "    ");
    };
    k.table = [&table] { return markdown(table); };
    return k;
  }

  // A table over a member of S (the material of a surface), its keys as if they were S's.
  template <class Inner, class Get>
  static std::vector<Spec> lift(const KeyTable<Inner>& table, const std::string& prefix, Get get) {
    std::vector<Spec> lifted;
    for (const KeySpec<Inner>& in : table) {
      Spec k = make(in.name, prefix + in.member, in.unit, in.allowed, in.doc);
      k.doc_default = in.doc_default;
      k.read = [r = in.read, get](const Field& f, S& s) { r(f, get(s)); };
      if (in.written) k.written = [w = in.written, get](const S& s) { return w(get(s)); };
      k.value = [v = in.value, get](const S& s) { return v(get(s)); };
      lifted.push_back(std::move(k));
    }
    return lifted;
  }
};

// The member `path` of a table's struct: its name for the docs, and a reference to it.
// clang-format off
#define MEMBER(path) #path, [](auto& x) -> auto& { return x.path; }
// A reference to the member `path`, for sections and lists.
#define REF(path) [](auto& x) -> auto& { return x.path; }
// clang-format on

// Enum names, in the order of each enum's values.
constexpr std::array<const char*, 2> kWallPressureNames{"mirror", "consistent"};
constexpr std::array<const char*, 2> kWallDensityNames{"continuum", "layered"};
constexpr std::array<const char*, 3> kWallSlipNames{"free", "no_slip", "navier"};
constexpr std::array<const char*, 2> kDensityFormNames{"summation", "continuity"};
constexpr std::array<const char*, 2> kPressureSolverNames{"wcsph", "dfsph"};
constexpr std::array<const char*, 2> kNeighbourListNames{"indices", "compact"};
constexpr std::array<const char*, 3> kTensionFormNames{"paper", "conservative", "physical"};
constexpr std::array<const char*, 2> kPhysicalForceNames{"pairwise", "csf"};
constexpr std::array<const char*, 2> kNeighbourHeatRuleNames{"paper", "symmetric"};
constexpr std::array<const char*, 2> kEvaporationFormNames{"threshold", "diffusion"};
constexpr std::array<const char*, 2> kHeatFormNames{"paper", "physical"};
constexpr std::array<const char*, 2> kCollisionBackendNames{"fcl", "bullet"};
constexpr std::array<const char*, 2> kShapeNames{"sphere", "box"};
constexpr std::array<const char*, 2> kUpAxisNames{"y", "z"};
constexpr std::array<const char*, 4> kLengthUnitNames{"m", "cm", "mm", "in"};
constexpr std::array<double, 4> kLengthUnitMetres{1.0, 0.01, 0.001, 0.0254};

constexpr std::array<const char*, 2> kFrameFormatNames{"binary", "ascii"};
constexpr std::array<const char*, 2> kFramePrecisionNames{"float32", "float64"};

const KeyTable<OutputSpec>& output_keys() {
  using K = Keys<OutputSpec>;
  static const KeyTable<OutputSpec> table = {
      K::choice("frames", MEMBER(frames), kFrameFormatNames,
                "form of `frames/frame_NNNNN.vtp`: `binary` (VTK XML with appended, "
                "zlib-compressed arrays) or `ascii` (VTK XML text); `droplet measure`, `render` "
                "and `export` read both"),
      K::choice("precision", MEMBER(precision), kFramePrecisionNames,
                "floating-point arrays of binary frames: `float32` (positions to 2^−24 of their "
                "size) or `float64` (the doubles, so that `droplet measure` gives series.csv's "
                "values to the bit); ascii frames always hold the doubles"),
  };
  return table;
}

const KeyTable<TimeSpec>& time_keys() {
  using K = Keys<TimeSpec>;
  static const KeyTable<TimeSpec> table = {
      K::number("end", MEMBER(end), kPositive, "s", "simulated time to stop at"),
      K::number("output_interval", MEMBER(output_interval), kPositive, "s",
                "simulated time between output frames"),
      K::number("checkpoint_interval", MEMBER(checkpoint_interval), kNonNegative, "s",
                "simulated time between checkpoints (`OUTDIR/checkpoint.bin`, for `droplet "
                "resume`); 0 = only at the start, at the end and on Ctrl-C / SIGTERM"),
  };
  return table;
}

const KeyTable<Model>& domain_keys() {
  using K = Keys<Model>;
  static const KeyTable<Model> table = {
      K::vector("min", MEMBER(domain_min), kAny, "m", "lower corner of the box")
          .also("; `min < max` on every axis"),
      K::vector("max", MEMBER(domain_max), kAny, "m", "upper corner"),
  };
  return table;
}

const KeyTable<FluidParams>& fluid_keys() {
  using K = Keys<FluidParams>;
  static const KeyTable<FluidParams> table = {
      K::number("rest_density", MEMBER(rest_density), kPositive, "kg/m^3", "ρ₀"),
      K::number("particle_spacing", MEMBER(particle_spacing), kPositive, "m",
                "dx, the lattice the drops are seeded on"),
      K::number("smoothing_ratio", MEMBER(smoothing_ratio), Range{1.0, 3.0}, "",
                "h / dx; the cubic-spline kernel reaches 2h"),
      K::number("sound_speed", MEMBER(sound_speed), kNonNegative, "m/s",
                "c₀ of the Tait equation; 0 = automatic (`docs/model.md`)"),
      K::number("tait_gamma", MEMBER(tait_gamma), kPositive, "",
                "exponent of the Tait equation of state"),
      K::number("viscosity_alpha", MEMBER(viscosity_alpha), kNonNegative, "",
                "Monaghan artificial viscosity α"),
      K::number("kinematic_viscosity", MEMBER(kinematic_viscosity), kNonNegative, "m^2/s",
                "laminar viscosity (Morris 1997); water 1e-6"),
      K::number("cfl", MEMBER(cfl), Range{0.0, 1.0, true, false}, "",
                "Courant number of the adaptive time step"),
      K::number("max_time_step", MEMBER(max_time_step), kPositive, "s",
                "upper bound of the adaptive time step"),
      K::vector("gravity", MEMBER(gravity), kAny, "m/s^2", "acceleration of gravity"),
      K::number("gravity_ramp_time", MEMBER(gravity_ramp_time), kNonNegative, "s",
                "beyond the paper: gravity grows linearly from 0 to full over this time, so a "
                "large drop seeded as a sphere sinks into a puddle instead of splashing apart "
                "(docs/model.md §1); 0 = full gravity from the start"),
      K::number("neighbour_skin", MEMBER(neighbour_skin), Range{0.0, 1.0}, "",
                "numerics, not physics: the neighbour lists reach this fraction of the kernel "
                "support (2h) farther and are built again only once some particle has moved half "
                "of that; each step keeps the pairs within 2h out of them (Verlet lists). Every "
                "pass sees exactly the neighbours within 2h, so only the order of the sums (their "
                "last bits) depends on it. 0 = lists of 2h, built every step (the bits from before "
                "the skin, and 40 % less memory; docs/performance.md)"),
      K::choice("neighbour_lists", MEMBER(neighbour_lists), kNeighbourListNames,
                "numerics, not physics: how the neighbour lists store a neighbour. `indices` = "
                "its index less the particle's in 2 bytes (4 when far apart), the fastest to "
                "read; `compact` = its slot in the grid of the build in 1 byte, about 70 bytes a "
                "particle less and a step about a quarter slower (each pass decodes the "
                "slots). The same lists in the same order, so the same bits "
                "(docs/performance.md)"),
      K::choice("wall_pressure", MEMBER(wall_pressure), kWallPressureNames,
                "how hard the solid pushes a particle away: `mirror` = 2 (p/ρ²) ρ0 G(d) n, the "
                "pair term with mirror particles; `consistent` = (p/ρ²) ρ0 G(d) n, the exact "
                "gradient of the wall's share in the density, which does no net work over a "
                "closed path (docs/model.md §2)"),
      K::choice("wall_density", MEMBER(wall_density), kWallDensityNames,
                "beyond the paper: the solid's share in a particle's density. `continuum` = ρ0 "
                "Φ(d), the kernel integrated over the half-space behind the wall, which fills a "
                "lattice layer at dx/2 to 1.6 % over the bulk and lifts it; `layered` = the same "
                "continuum taken as lattice layers at depths dx/2, 3dx/2, … behind the wall, so "
                "that the layer at dx/2 reads the bulk's density (its gradient is the wall push "
                "of `wall_pressure`; docs/model.md §2)"),
      K::choice("wall_slip", MEMBER(wall_slip), kWallSlipNames,
                "beyond the paper, whose wall has no viscosity: the liquid's viscous stress on "
                "the solid. `free` = none (the wall acts along its normal only); `no_slip` = "
                "Morris's laminar term (`kinematic_viscosity`) with the continuum behind the "
                "wall, its velocity extrapolated so that the liquid's is zero at the wall; "
                "`navier` = the same with the liquid slipping at the wall by `wall_slip_length` "
                "times its shear rate (docs/model.md §2)"),
      K::number("wall_slip_length", MEMBER(wall_slip_length), kNonNegative, "m",
                "`wall_slip: navier` only: the Navier slip length b, u = b du/dn at the wall; "
                "0 = no slip"),
      K::choice("density_form", MEMBER(density_form), kDensityFormNames,
                "beyond the paper: how a particle's density is found. `summation` = the kernel "
                "sum over its neighbours, which reads low at a free surface, so the pressure is "
                "clamped at 0 and the liquid has no cohesion of its own; `continuity` = carried "
                "from rho0 by the continuity equation, a free surface keeping rho0, the pressure "
                "free to go negative so the liquid holds together (WCSPH with `wall_pressure: "
                "mirror` only; docs/model.md §1)"),
      K::number("density_diffusion", MEMBER(density_diffusion), kNonNegative, "",
                "`density_form: continuity` only: δ of Molteni & Colagrossi's (2009) density "
                "diffusion, which keeps the carried density smooth; 0 = none"),
      K::choice("solver", MEMBER(solver), kPressureSolverNames,
                "beyond the paper, which says only SPH: how the pressure is found. `wcsph` = the "
                "Tait equation, weakly compressible, a time step set by the sound speed; `dfsph` "
                "= divergence-free SPH (Bender & Koschier 2015, 2017), solved for each step so "
                "that the density stays rho0 and the flow does not compress, a time step set by "
                "the flow (about ten times longer; docs/model.md §1)"),
      K::number("density_tolerance", MEMBER(density_tolerance), Range{0.0, 1.0, true, false}, "",
                "`dfsph` only: each solve stops once the mean density excess it leaves (and the "
                "mean compression rate times the step) is below this fraction of rho0"),
      K::whole("max_solver_iterations", MEMBER(max_solver_iterations), 1,
               "`dfsph` only: iterations per solve at most (a solve that reaches it is counted "
               "and reported, and the step goes on)"),
  };
  return table;
}

const KeyTable<HeatParams>& air_keys() {
  using K = Keys<HeatParams>;
  static const KeyTable<HeatParams> table = {
      K::number("temperature", MEMBER(air_temperature), kTemperature, "degC",
                "air temperature (t_a)"),
      K::number("relative_humidity", MEMBER(relative_humidity), kUnit, "",
                "`model.evaporation_form: diffusion`: the far air holds this fraction H of the "
                "saturated vapour, c_∞ = H c_sat(t_a) (docs/model.md §5b); ignored otherwise"),
      K::number("heat_transfer", MEMBER(air_heat_transfer), kNonNegative, "W/(m^2 K)",
                "`model.heat_form: physical`: air-to-surface heat-transfer coefficient on each "
                "particle's share of the surface; 0 = conduction through the still air around the "
                "drop, solved on the vapour grid (docs/model.md §5c)"),
  };
  return table;
}

const KeyTable<Model>& model_keys() {
  using K = Keys<Model>;
  static const KeyTable<Model> table = {
      K::number("tension_c", MEMBER(tension.c), kNonNegative, "N",
                "interfacial tension strength (c, Abe eq. 1); replaced by the calibrated c when a "
                "surface sets `contact_angle_deg`"),
      K::choice("tension_form", MEMBER(tension.form), kTensionFormNames,
                "`paper`: eq. 1 as written; `conservative` (beyond the paper): pairwise cohesion, "
                "equal and opposite pair forces from a potential, so a drop at rest stays at rest "
                "and none pushes itself; `remove_net_tension` is then ignored (docs/model.md §3); "
                "`physical` (beyond the paper): `surface_tension` in N/m and each surface's "
                "`contact_angle_deg` read as Young's angle, nothing calibrated, carried by "
                "`physical_force`; `tension_c` and `remove_net_tension` are then ignored "
                "(docs/model.md §3b)"),
      K::choice("physical_force", MEMBER(tension.physical_force), kPhysicalForceNames,
                "`physical` only: `pairwise`, balanced pair cohesion with the solid's "
                "Young–Dupré adhesion (1 + cos θ_e) γ per unit area; `csf`, continuum surface "
                "force with a contact-line force (docs/model.md §3b)"),
      K::number("surface_tension", MEMBER(tension.surface_tension), kNonNegative, "N/m",
                "`physical` only: the liquid's surface tension γ (water at 20 °C: 0.072)"),
      K::number("line_friction", MEMBER(tension.line_friction), kNonNegative, "Pa s",
                "`physical` only: contact-line friction ζ (linearised molecular-kinetic theory: "
                "the line moves at γ (cos θ_e − cos θ) / ζ); 0 = none"),
      K::whole("neighbour_threshold", MEMBER(tension.neighbour_threshold), 0,
               "N of Abe eq. 1; 0 = 0.75 × full lattice neighbour count"),
      K::flag("remove_net_tension", MEMBER(tension.remove_net_force),
              "subtract each drop's mean tension force (`false` = the paper's force as written, "
              "which makes a drop propel itself; every shipped scene sets `true`, docs/model.md "
              "§3)"),
      K::number("tension_threshold_ramp", MEMBER(tension.threshold_ramp), kNonNegative,
                "neighbours",
                "beyond the paper: Abe's force fades linearly to 0 over this many neighbours "
                "below N instead of switching off at N; 0 = the paper's hard switch"),
      K::number("tension_wall_adhesion", MEMBER(tension.wall_adhesion), kNonNegative, "",
                "`conservative` only: how strongly the solid pulls the liquid, against the "
                "liquid's pull on itself (Young: cos θ = 2a − 1; measured angles are higher, "
                "docs/model.md §3); ignored by `paper`"),
      K::number("tension_c_per_length", MEMBER(tension.c_per_length), kNonNegative, "N/m",
                "beyond the paper: c = this × dx (replaces `tension_c`), so the drop's shape "
                "holds when the spacing changes (docs/model.md §3); 0 = use `tension_c`"),
      K::number("drag_kr", MEMBER(drag.k_r), kNonNegative, "N",
                "contact-angle drag coefficient (k_r, Sato eq. 2) on every particle that feels "
                "tension; 0 = off"),
      K::number("drag_contact_line_kr", MEMBER(drag.contact_line_k), kNonNegative, "N/m",
                "beyond the paper: Sato's drag per unit length of contact line, on contact-line "
                "particles only (touching the solid and N_i + wall share < N), each getting this "
                "× dx, so it does not change with the spacing; adds to `drag_kr`"),
      K::number("drag_contact_line_friction", MEMBER(drag.contact_line_friction), kNonNegative,
                "Pa s",
                "beyond the paper: contact-line friction, force per unit length of line per unit "
                "speed, weighted by Sato's |v̂·f̂| and spread over the kernel neighbourhood of the "
                "line (docs/model.md §4); a drop on a slope reaches a terminal speed that falls "
                "as this grows"),
      K::number("drag_pinning", MEMBER(drag.pinning), kNonNegative, "N/m",
                "beyond the paper: contact-line pinning, a static (Coulomb-like) threshold force "
                "per unit length of contact line against the line's motion across the solid, "
                "advancing or receding, on the contact-line band (particles within 2 dx of a "
                "solid that feel tension and are exposed); each band particle is held with up to "
                "this × dx/2, so the total does not change with the spacing; implicit, never "
                "reverses a velocity (docs/model.md §4); on a slope the hysteresis grows and the "
                "sliding speed falls as it grows"),
      K::number("drag_velocity_epsilon", MEMBER(drag.velocity_epsilon), kPositive, "m/s",
                "regularises the unit velocity near v = 0"),
      K::number("conductivity_k", MEMBER(heat.conductivity_k), kNonNegative, "1/s",
                "particle-to-particle heat transfer (k, Hirayama)"),
      // Above every drop's temperature: checked in read_drop.
      K::number("evaporation_temperature", MEMBER(heat.evaporation_temperature), kTemperature,
                "degC", "a particle reaching it is erased")
          .also(" and above every drop's `temperature`"),
      K::number("heat_time_scale", MEMBER(heat.heat_time_scale), kPositive, "",
                "multiplies dt in Hirayama eqs. 4–6; 1 = the paper, larger = faster heating"),
      K::choice("neighbour_heat_rule", MEMBER(heat.neighbour_rule), kNeighbourHeatRuleNames,
                "`paper`: i gains from warmer j only, as published; `symmetric`: pairwise, "
                "conserves heat"),
      K::choice("evaporation_form", MEMBER(evaporation.form), kEvaporationFormNames,
                "`threshold`: the paper's Step 6, a particle reaching `evaporation_temperature` is "
                "erased; `diffusion` (beyond the paper): mass leaves the surface as vapour "
                "diffusing into the air, from a quasi-steady vapour field solved on a grid "
                "around the liquid and the solids (docs/model.md §5b)"),
      K::choice("heat_form", MEMBER(evaporation.heat_form), kHeatFormNames,
                "`paper`: Hirayama eqs. 4–7; `physical` (beyond the paper, needs "
                "`evaporation_form: diffusion`): heat in joules, water's heat capacity and "
                "conductivity, latent heat for the mass lost, the air and the solids' "
                "`conductance` (docs/model.md §5c)"),
      K::number("evaporation_time_scale", MEMBER(evaporation.time_scale), kPositive, "",
                "`evaporation_form: diffusion`: S, mass and heat exchange run S times faster "
                "than the flow; the state stands for the physical time S t (series.csv "
                "`physical_time`; docs/model.md §5b says when S is small enough)"),
      K::number("evaporation_removal_fraction", MEMBER(evaporation.removal_fraction),
                Range{0.0, 1.0, true, true}, "",
                "`evaporation_form: diffusion`: a particle whose mass falls below this fraction "
                "of its seeded mass is removed and what it holds passes to its neighbours"),
      K::number("vapour_cell_size", MEMBER(evaporation.vapour_cell_size), kNonNegative, "m",
                "`evaporation_form: diffusion`: the vapour grid's cells near the liquid; 0 = "
                "`fluid.particle_spacing`"),
      K::number("vapour_refresh_change", MEMBER(evaporation.vapour_refresh_change),
                Range{0.0, 1.0, true, false}, "",
                "`evaporation_form: diffusion`: the vapour field is solved again once the "
                "liquid's mass or its surface concentration has changed by this fraction since "
                "the last solve (or its bounding box moved by half a cell, or by this "
                "fraction of its extent where that is more)"),
      K::whole("vapour_refresh_steps", MEMBER(evaporation.vapour_refresh_steps), 1,
               "`evaporation_form: diffusion`: at most this many flow steps between two solves "
               "of the vapour field"),
  };
  return table;
}

const KeyTable<CollisionSpec>& collision_keys() {
  using K = Keys<CollisionSpec>;
  static const KeyTable<CollisionSpec> table = {
      K::choice("backend", MEMBER(backend), kCollisionBackendNames,
                "the library whose bounding-volume tree finds the triangles near a particle: "
                "`fcl` (an OBBRSS tree per surface, a sphere test per triangle) or `bullet` (a "
                "quantized `btBvhTriangleMeshShape` per surface, a box test per triangle)"),
  };
  return table;
}

bool is_sphere(const DropSpec& d) { return d.shape == DropSpec::Shape::sphere; }
bool is_box(const DropSpec& d) { return d.shape == DropSpec::Shape::box; }
constexpr Only<DropSpec> kSphereOnly{&is_sphere, "shape: sphere (a box has size:)", "sphere"};
constexpr Only<DropSpec> kBoxOnly{&is_box, "shape: box (a sphere has radius:)", "box"};

// read_drop checks the drop against the model beside this table.
const KeyTable<DropSpec>& drop_keys() {
  using K = Keys<DropSpec>;
  static const KeyTable<DropSpec> table = {
      K::choice("shape", MEMBER(shape), kShapeNames, "what is seeded"),
      K::vector("position", MEMBER(position), kAny, "m", "sphere centre or box centre")
          .also("; inside the domain"),
      K::number("radius", MEMBER(radius), kPositive, "m", "sphere radius")
          .also(", and 2·radius ≥ `particle_spacing`")
          .applies_to(kSphereOnly),
      K::vector("size", MEMBER(box_size), kPositive, "m", "full edge lengths, axis-aligned")
          .also(" and ≥ `particle_spacing`; **required** for a box")
          .applies_to(kBoxOnly)
          .default_doc("–"),
      K::vector("velocity", MEMBER(velocity), kAny, "m/s", "initial velocity"),
      K::number("temperature", MEMBER(temperature), kTemperature, "degC",
                "initial particle temperature")
          .also(" and < `model.evaporation_temperature`"),
  };
  return table;
}

const KeyTable<SurfaceMaterial>& material_keys() {
  using K = Keys<SurfaceMaterial>;
  static const KeyTable<SurfaceMaterial> table = {
      K::number("temperature", MEMBER(temperature), kTemperature, "degC",
                "surface temperature (t_s)"),
      K::number("conductivity_l", MEMBER(conductivity_l), Range{0.0, 1.0, false, true}, "1/s",
                "surface-to-particle heat transfer (l, Hirayama; the paper has 0 < l < 1, 0 "
                "switches it off)"),
      K::number("friction", MEMBER(friction), kNonNegative, "1/s",
                "rate at which the tangential velocity of particles touching the surface decays: "
                "v_t <- v_t / (1 + friction dt) each step"),
      K::number("restitution", MEMBER(restitution), kUnit, "",
                "fraction of the normal velocity kept on impact"),
      // < 0 = not set (the model's c). Not together with contact_angle_deg: read_surface.
      K::number("tension_c", MEMBER(tension_c), kNonNegative, "N",
                "beyond the paper: Abe's c for the particles within reach of this surface (their "
                "nearest surface within the kernel support), so each surface or material has a "
                "wettability of its own; other particles use `model.tension_c`. In newtons also "
                "when `model.tension_c_per_length` is set. Not together with `contact_angle_deg`")
          .written_when([](const SurfaceMaterial& m) { return m.tension_c >= 0.0; })
          .default_doc("not set"),
      K::number("conductance", MEMBER(conductance), kNonNegative, "W/(m^2 K)",
                "`model.heat_form: physical`: heat through the solid into the liquid on it, per "
                "area of footprint and kelvin between `temperature` and the particle's; 0 = "
                "insulating (docs/model.md §5c)"),
  };
  return table;
}

// The names of material_keys(), for an error message.
std::string material_key_names() {
  std::string names;
  for (const KeySpec<SurfaceMaterial>& k : material_keys())
    names += (names.empty() ? "" : ", ") + k.name;
  return names;
}

bool is_mesh(const SurfaceSpec& s) { return s.kind == SurfaceSpec::Kind::mesh; }
bool is_slope(const SurfaceSpec& s) { return s.kind == SurfaceSpec::Kind::slope; }
constexpr Only<SurfaceSpec> kMeshOnly{&is_mesh, "mesh surfaces (ones with mesh:)", "mesh"};
constexpr Only<SurfaceSpec> kSlopeOnly{&is_slope, "slope surfaces (this one has mesh:)", "slope"};

// A mesh surface's material_overrides: read with material_keys(), each starting from the
// surface's own material (so it comes after the material in the table).
void read_material_overrides(const Field& k, SurfaceSpec& s) {
  if (!k.node.IsMap() || k.node.size() == 0)
    k.fail(
        "expected a map from material names of the file to their surface parameters, "
        "e.g. { ptfe: { friction: 0 } }, got " +
        describe(k.node));
  for (const auto& kv : k.node) {
    Path p = k.path;
    const int line = line_of(kv.first, k.line);
    if (!kv.first.IsScalar() || kv.first.Scalar().empty())
      fail_at(*k.ctx, p, line, "material names must be plain non-empty text");
    p.push_back({kv.first.Scalar()});
    SurfaceSpec::MaterialOverride o{kv.first.Scalar(), s.material};
    const Field entry{k.ctx, kv.second, std::move(p), line};
    if (!kv.second.IsMap())
      entry.fail("expected a map of " + material_key_names() + ", got " + describe(kv.second));
    read_map(entry, bind(material_keys(), o.material));
    s.material_overrides.push_back(std::move(o));
  }
}

// Each override in flow style on one line: "name": { temperature: 40, friction: 0 }.
void write_material_overrides(std::ostream& out, const SurfaceSpec& s, const std::string& indent) {
  out << "\n";
  for (const SurfaceSpec::MaterialOverride& mo : s.material_overrides) {
    out << indent << "  " << quoted(mo.name) << ": {";
    const char* separator = " ";
    for (const KeySpec<SurfaceMaterial>& k : material_keys()) {
      if (k.written && !k.written(mo.material)) continue;
      out << separator << k.name << ": " << k.value(mo.material);
      separator = ", ";
    }
    out << " }\n";
  }
}

// read_surface resolves the mesh path, and checks scale against units and contact_angle_deg
// against tension_c, beside this table.
const KeyTable<SurfaceSpec>& surface_keys() {
  using K = Keys<SurfaceSpec>;
  static const KeyTable<SurfaceSpec> table = [] {
    KeyTable<SurfaceSpec> t;
    K::Spec mesh = K::make("mesh", "mesh", "", "non-empty path",
                           "OBJ/STL/PLY/… file. A relative path is relative to the folder of the "
                           "scene file. Existence is checked when the mesh is loaded, not here.");
    mesh.read = [](const Field& k, SurfaceSpec& s) {
      const std::string text = k.text();
      if (text.empty()) k.fail("must name a mesh file, got an empty string");
      s.mesh = text;  // resolved against the scene's folder by read_surface
    };
    mesh.value = [](const SurfaceSpec& s) {
      return quoted(std::filesystem::absolute(s.mesh).lexically_normal().string());
    };
    t.push_back(mesh.applies_to(kMeshOnly).default_doc("–"));
    t.push_back(K::number("scale", MEMBER(scale), kPositive, "",
                          "metres per file unit: multiplies the vertex coordinates (0.001 for a "
                          "file in mm)")
                    .applies_to(kMeshOnly));
    // Read after scale, so that giving both is caught (read_surface); written as scale.
    K::Spec units = K::make("units", "scale", "", "`m` | `cm` | `mm` | `in`",
                            "the file's length unit, instead of `scale` (`mm` = `scale: 0.001`, "
                            "`in` = 0.0254); giving both is an error");
    units.read = [](const Field& k, SurfaceSpec& s) {
      s.scale = kLengthUnitMetres[k.choice(kLengthUnitNames)];
    };
    t.push_back(units.applies_to(kMeshOnly).default_doc("`m`"));
    t.push_back(K::choice("up_axis", MEMBER(up_axis), kUpAxisNames,
                          "which axis of the file points up. Ours is z (gravity along −z); `y` "
                          "(glTF, most modelling tools) turns the file by +90° about x, (x, y, z) "
                          "→ (x, −z, y), before `position` and `rotation_deg`")
                    .applies_to(kMeshOnly));
    t.push_back(K::list_of_names("parts", MEMBER(parts), "meshes (parts) of the file",
                                 "the meshes of the file to use, by their names in the file "
                                 "(`droplet inspect FILE` lists them); a name the file lacks is "
                                 "an error listing the names it has")
                    .applies_to(kMeshOnly));
    t.push_back(K::list_of_names("materials", MEMBER(materials), "materials of the file",
                                 "the materials of the file to use, by name; with `parts` too, a "
                                 "triangle must pass both")
                    .applies_to(kMeshOnly));
    t.push_back(K::number("slope_deg", MEMBER(slope_deg), Range{-90.0, 90.0, true, true}, "deg",
                          "tilt about y; the plate descends towards +x, its normal is (sin a, 0, "
                          "cos a)")
                    .applies_to(kSlopeOnly));
    t.push_back(K::number("length", MEMBER(length), kPositive, "m",
                          "extent down the slope (x before tilting)")
                    .applies_to(kSlopeOnly));
    t.push_back(K::number("width", MEMBER(width), kPositive, "m", "extent across the slope (y)")
                    .applies_to(kSlopeOnly));
    t.push_back(K::vector("position", MEMBER(position), kAny, "m",
                          "translation; for a slope, the plate centre"));
    t.push_back(K::vector("rotation_deg", MEMBER(rotation_deg), kAny, "deg",
                          "rotations about x, then y, then z"));
    for (K::Spec& k : K::lift(material_keys(), "material.", REF(material)))
      t.push_back(std::move(k));
    // One angle per scene, and not with tension_c: checked by read_scene and read_surface.
    t.push_back(K::optional_number("contact_angle_deg", MEMBER(contact_angle_deg),
                                   Range{0.0, 180.0, true, true}, "deg",
                                   "static contact angle wanted on this surface: `model.tension_c` "
                                   "is replaced by the c calibrated for it (below); not set = "
                                   "`tension_c` as given. With `model.tension_form: physical`: "
                                   "Young's angle θ_e of this surface, used as it is (nothing "
                                   "calibrated; each surface its own); not set = 90"));
    K::Spec overrides = K::make(
        "material_overrides", "material_overrides", "",
        "map: material name → { " + material_key_names() + " }",
        "surface parameters of their own for some materials of the file; each entry starts from "
        "this surface's values. At load the file is split into one collision surface for the "
        "other materials and one per entry (in this order; the run prints them as `surface k "
        "(file:material)`, and `wall_surface` in the frames counts these), each with its own "
        "parameters. A name the file lacks is an error listing its materials");
    overrides.read = &read_material_overrides;
    overrides.written = [](const SurfaceSpec& s) { return !s.material_overrides.empty(); };
    overrides.block = &write_material_overrides;
    t.push_back(overrides.applies_to(kMeshOnly).default_doc("none"));
    return t;
  }();
  return table;
}

// The top level. read_scene reads drops and surfaces (which are checked against the model and
// each other) beside this table.
const KeyTable<Scene>& scene_keys() {
  using K = Keys<Scene>;
  static const KeyTable<Scene> table = {
      K::text("name", MEMBER(name), "must not be empty", "name of the run (used for output)"),
      K::whole("threads", MEMBER(threads), 0, "worker threads; 0 = all hardware threads"),
      K::section("time", REF(time), time_keys()),
      K::section("domain", REF(model), domain_keys()).checked([](const Field& f, const Scene& s) {
        check_domain(f, s.model);
      }),
      K::section("fluid", REF(model.fluid), fluid_keys())
          .checked([](const Field& f, const Scene& s) { check_density_form(f, s.model); }),
      K::section("air", REF(model.heat), air_keys()),
      K::section("model", REF(model), model_keys()).checked([](const Field& f, const Scene& s) {
        check_evaporation(f, s.model);
      }),
      K::section("collision", REF(collision), collision_keys()),
      K::section("output", REF(output), output_keys()),
      K::list("drops", REF(drops), drop_keys(), "one default sphere",
              "see below; `drops: []` means no drops at all"),
      K::list("surfaces", REF(surfaces), surface_keys(), "none", "see below"),
      K::flag("stop_when_evaporated", MEMBER(stop_when_evaporated),
              "end the run early once no particle is left"),
  };
  return table;
}

#undef MEMBER
#undef REF

// ----- Reading, with the checks beside the tables -----

// The checks against the model are here because a drop that evaporates at once, is smaller than
// one particle or starts outside the domain would silently simulate nothing.
DropSpec read_drop(const Field& f, const Model& m, const Field* evaporation_field) {
  const double dx = m.fluid.particle_spacing;
  const double evaporation = m.heat.evaporation_temperature;
  auto size_check = [dx](const Field& k, double size, const std::string& what) {
    if (size < dx) {
      k.fail(what + " " + fmt(size) + " m is smaller than fluid.particle_spacing " + fmt(dx) +
             " m, so no particle would be seeded; expected >= " + fmt(dx) + " m");
    }
  };
  if (!f.node.IsMap()) f.fail("expected a map describing a drop, got " + describe(f.node));
  DropSpec d;
  read_map(f, bind(drop_keys(), d));
  if (const auto k = child(f, "position")) {
    if ((d.position.array() < m.domain_min.array()).any() ||
        (d.position.array() > m.domain_max.array()).any()) {
      k->fail("lies outside the domain [" + fmt(m.domain_min.x()) + ", " + fmt(m.domain_max.x()) +
              "] x [" + fmt(m.domain_min.y()) + ", " + fmt(m.domain_max.y()) + "] x [" +
              fmt(m.domain_min.z()) + ", " + fmt(m.domain_max.z()) +
              "] m, where particles are removed at once");
    }
  }
  if (d.shape == DropSpec::Shape::sphere) {
    const auto radius = child(f, "radius");
    size_check(radius ? *radius : f, 2.0 * d.radius, "diameter");
  } else {
    const auto size = child(f, "size");
    if (!size) f.fail("shape: box needs size: [x, y, z] (m)");
    size_check(*size, d.box_size.minCoeff(), "smallest edge");
  }
  if (!(d.temperature < evaporation)) {
    const auto temperature = child(f, "temperature");
    const Field& blame = temperature ? *temperature : evaporation_field ? *evaporation_field : f;
    blame.fail("drop temperature " + fmt(d.temperature) +
               " degC is not below model.evaporation_temperature " + fmt(evaporation) +
               " degC, so the whole drop would evaporate in the first step; "
               "expected evaporation_temperature > drop temperature");
  }
  return d;
}

SurfaceSpec read_surface(const Field& f, const std::filesystem::path& base) {
  SurfaceSpec s;
  if (f.node.IsMap() && f.node["mesh"].IsDefined()) s.kind = SurfaceSpec::Kind::mesh;
  if (!f.node.IsMap())
    f.fail("expected a map (a slope, or a mesh: surface), got " + describe(f.node));
  read_map(f, bind(surface_keys(), s));
  if (s.kind == SurfaceSpec::Kind::mesh) {
    std::filesystem::path p = s.mesh;
    if (p.is_relative()) p = base / p;
    s.mesh = std::filesystem::absolute(p).lexically_normal();
  }
  const auto scale = child(f, "scale");
  const auto units = child(f, "units");
  if (scale && units) {
    const std::string* key = f.ctx->override_for(scale->path);
    units->fail("give either scale or units, not both (scale is " +
                (key ? "--set " + *key : "on line " + std::to_string(scale->line)) +
                "); expected one of them");
  }
  if (s.contact_angle_deg && s.material.tension_c >= 0.0)
    f.fail(
        "contact_angle_deg and tension_c both set; expected one of them (the angle is "
        "reached by calibrating c)");
  return s;
}

Scene read_scene(const Field& root, const std::filesystem::path& base) {
  Scene s;
  Model& m = s.model;
  std::optional<Field> evaporation_field;  // model.evaporation_temperature, if written
  bool has_drops = false;
  std::vector<Key> keys = bind(scene_keys(), s);
  reader(keys, "drops") = [&](const Field& k) {
    if (k.node.IsNull()) return;  // `drops:` with nothing: the default drop, as if absent
    has_drops = true;
    if (!k.node.IsSequence()) k.fail("expected a list of drops, got " + describe(k.node));
    for (std::size_t i = 0; i < k.node.size(); ++i) {
      s.drops.push_back(
          read_drop(k.element(i), m, evaporation_field ? &*evaporation_field : nullptr));
    }
  };
  reader(keys, "surfaces") = [&](const Field& k) {
    if (k.node.IsNull()) return;
    if (!k.node.IsSequence()) k.fail("expected a list of surfaces, got " + describe(k.node));
    // The first surface that sets contact_angle_deg: every other one must give the same.
    std::optional<Field> first;
    for (std::size_t i = 0; i < k.node.size(); ++i) {
      const Field e = k.element(i);
      s.surfaces.push_back(read_surface(e, base));
      if (!s.surfaces.back().contact_angle_deg) continue;
      const Field a = child(e, "contact_angle_deg").value();
      if (!first) {
        first = a;
        continue;
      }
      const double angle = *s.surfaces.back().contact_angle_deg;
      const double want =
          s.surfaces[static_cast<std::size_t>(first->path[1].index)].contact_angle_deg.value();
      // The physical form takes each surface's angle as its own Young's angle.
      if (angle != want && m.tension.form != TensionForm::physical) {
        a.fail(fmt(angle) + " deg differs from " + file_style(first->path) + " " + fmt(want) +
               " deg (" + where(*first) +
               "); different contact angles per surface are not supported yet");
      }
    }
  };
  if (const auto model = child(root, "model"))
    evaporation_field = child(*model, "evaporation_temperature");
  read_map(root, keys);

  if (!child(root, "domain")) check_domain(root, m);
  if (!has_drops) {
    // The documented default, checked like a written one.
    Field none{root.ctx, YAML::Node(YAML::NodeType::Map), {{"drops"}, {"", 0}}, root.line};
    s.drops.push_back(read_drop(none, m, evaporation_field ? &*evaporation_field : nullptr));
  }
  // The physical form reads contact_angle_deg as Young's angle of each surface, used as it is.
  for (SurfaceSpec& surface : s.surfaces) {
    if (!surface.contact_angle_deg) continue;
    surface.material.contact_angle_deg = *surface.contact_angle_deg;
    for (SurfaceSpec::MaterialOverride& o : surface.material_overrides)
      o.material.contact_angle_deg = *surface.contact_angle_deg;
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
  throw_scene_error("--set " + key + ": " + what);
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
      std::size_t index = 0;
      const auto parsed = std::from_chars(part.data(), part.data() + part.size(), index);
      if (parsed.ec != std::errc() || index >= cur.size()) {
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

}  // namespace

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> overrides;
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw_scene_error("--set " + s + ": expected key=value, e.g. surfaces.0.slope_deg=45");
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
    throw_scene_error(ctx.source + ":" + std::to_string(e.mark.line + 1) +
                      ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw_scene_error(ctx.source + ": YAML error: " + e.msg);
  }
  if (root.IsNull()) {
    throw_scene_error(
        ctx.source +
        ":1: the scene file is empty; expected a YAML map of scene fields "
        "(name, time, domain, fluid, air, model, drops, surfaces; see docs/scene-format.md)");
  }
  if (!root.IsMap()) {
    throw_scene_error(ctx.source + ":" + std::to_string(line_of(root, 1)) +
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
    throw_scene_error(ctx.source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Scene load_scene(const std::filesystem::path& path, const std::vector<Override>& overrides) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) {
    throw_scene_error(path.string() + ": cannot read scene file (it is a directory)");
  }
  // A FIFO or a device would block the reader or never end.
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw_scene_error(path.string() +
                      ": cannot read scene file (not a regular file: a FIFO, socket or device?)");
  }
  // A scene lists drops and surfaces (meshes are files of their own): 4 MiB is far more than
  // any needs, and keeps the YAML tree (about 70 bytes per byte of text) within reason.
  constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(4) << 20;
  if (std::filesystem::exists(status) && std::filesystem::file_size(path, ec) > kMaxSceneBytes) {
    throw_scene_error(path.string() + ": scene file is " +
                      std::to_string(std::filesystem::file_size(path, ec)) +
                      " bytes, more than the 4 MiB a scene file can be");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw_scene_error(path.string() + ": cannot read scene file (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw_scene_error(path.string() + ": cannot read scene file (read error)");
  return parse_scene(text.str(), path, overrides);
}

const std::string& default_scene_yaml() {
  static const std::string text = kDefaultSceneYaml;
  return text;
}

Scene default_scene(const std::vector<Override>& overrides) {
  return parse_scene(default_scene_yaml(), "", overrides);
}

const char* pressure_solver_name(PressureSolver solver) {
  return kPressureSolverNames[static_cast<std::size_t>(solver)];
}

std::string to_yaml(const Scene& s) {
  std::ostringstream out;
  emit_map(out, scene_keys(), s, "", "");
  return out.str();
}

std::string with_key_tables(const std::string& doc) {
  std::vector<std::pair<std::string, std::string>> tables = {{"top level", markdown(scene_keys())}};
  for (const KeySpec<Scene>& k : scene_keys()) {
    if (k.table) tables.emplace_back(k.name, k.table());
  }
  const std::string end = "<!-- /keys -->";
  std::string out = doc;
  for (const auto& [section, table] : tables) {
    const std::string begin = "<!-- keys: " + section + " -->";
    const std::size_t b = out.find(begin + "\n");
    const std::size_t e = b == std::string::npos ? b : out.find(end, b);
    if (e == std::string::npos) {
      throw std::invalid_argument("expected the key table of " + section + " between a line " +
                                  begin + " and a line " + end);
    }
    const std::size_t from = b + begin.size() + 1;
    out.replace(from, e - from, table);
  }
  return out;
}

}  // namespace droplet::scenes
