#include "config/params.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <type_traits>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.hpp"

#ifndef CELLDRY_PRESET_DIR
#define CELLDRY_PRESET_DIR "presets"
#endif

namespace celldry {
namespace {

using Kind = ParamSpec::Kind;

ParamSpec real_spec(const char* key, const char* unit, double to_si, bool required, bool min_exclusive, double mn,
                    double mx, double Params::*field, const char* desc) {
  ParamSpec s;
  s.key = key;
  s.kind = Kind::Real;
  s.unit = unit;
  s.to_si = to_si;
  s.required = required;
  s.min = mn;
  s.max = mx;
  s.min_exclusive = min_exclusive;
  s.get_real = [field, to_si](const Params& p) { return p.*field / to_si; };
  s.set_real = [field, to_si](Params& p, double file_value) { p.*field = file_value * to_si; };
  s.description = desc;
  return s;
}

template <class T>
ParamSpec integer_spec(const char* key, bool required, double mn, double mx, T Params::*field, const char* desc) {
  ParamSpec s;
  s.key = key;
  s.kind = Kind::Integer;
  s.required = required;
  s.min = mn;
  s.max = mx;
  s.get_int = [field](const Params& p) { return static_cast<long>(p.*field); };
  s.set_int = [field](Params& p, long v) { p.*field = static_cast<T>(v); };
  s.description = desc;
  return s;
}

ParamSpec text_spec(const char* key, bool required, std::string Params::*field, const char* desc) {
  ParamSpec s;
  s.key = key;
  s.kind = Kind::Text;
  s.required = required;
  s.get_text = [field](const Params& p) { return p.*field; };
  s.set_text = [field](Params& p, const std::string& v) { p.*field = v; };
  s.description = desc;
  return s;
}

ParamSpec boolean_spec(const char* key, bool Params::*field, const char* desc) {
  ParamSpec s;
  s.key = key;
  s.kind = Kind::Boolean;
  s.get_bool = [field](const Params& p) { return p.*field; };
  s.set_bool = [field](Params& p, bool v) { p.*field = v; };
  s.description = desc;
  return s;
}

template <class E>
ParamSpec option_spec(const char* key, E Params::*field, const char* desc) {
  ParamSpec s;
  s.key = key;
  s.kind = Kind::Option;
  for (std::string_view n : Option<E>::names) s.choices.emplace_back(n);
  s.get_text = [field](const Params& p) { return std::string(option_name(p.*field)); };
  s.set_text = [field](Params& p, const std::string& v) { p.*field = *parse_option<E>(v); };
  s.description = desc;
  return s;
}

template <class T>
constexpr bool is_required(const T&) { return false; }
constexpr bool is_required(const Required&) { return true; }

std::vector<ParamSpec> build_table() {
  std::vector<ParamSpec> t;
#define REQUIRED Required{}
#define EXCLUSIVE true
#define INCLUSIVE false
#define CELLDRY_REAL(field, key, unit, to_si, def, bound, min, max, desc) \
  t.push_back(real_spec(key, unit, to_si, is_required(def), bound, min, max, &Params::field, desc));
#define CELLDRY_INTEGER(field, type, key, def, min, max, desc) \
  t.push_back(integer_spec(key, is_required(def), min, max, &Params::field, desc));
#define CELLDRY_TEXT(field, key, def, desc) t.push_back(text_spec(key, is_required(def), &Params::field, desc));
#define CELLDRY_BOOLEAN(field, key, def, desc) t.push_back(boolean_spec(key, &Params::field, desc));
#define CELLDRY_OPTION(field, Enum, key, def, desc) t.push_back(option_spec(key, &Params::field, desc));
#include "config/params.def"
  return t;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const std::string& key) {
  const ParamSpec* best = nullptr;
  std::size_t best_d = 1000;
  for (const auto& s : parameter_table()) {
    std::size_t d = edit_distance(key, s.key);
    // also compare the last component alone, so "radius_um" finds "cell.radius_um"
    auto dot = s.key.rfind('.');
    if (dot != std::string::npos) d = std::min(d, edit_distance(key, s.key.substr(dot + 1)) + 1);
    if (s.key.rfind(key + "_", 0) == 0) d = std::min<std::size_t>(d, 1);  // unit suffix left out
    if (d < best_d) { best_d = d; best = &s; }
  }
  if (best && best_d <= std::max<std::size_t>(3, key.size() / 3)) return fmt::format(" (did you mean '{}'?)", best->key);
  return "";
}


/// "SOURCE: KEY = VALUE is not allowed (WHY); allowed: ..." (without "SOURCE: " when it is empty).
[[noreturn]] void refuse(const std::string& source, const ParamSpec& s, const std::string& value,
                         const std::string& why = "") {
  throw InputError(fmt::format("{}{} = {} is not allowed{}; allowed: {}", source.empty() ? "" : source + ": ", s.key,
                               value, why.empty() ? "" : " (" + why + ")", allowed_text(s)));
}


void check_real(const std::string& source, const ParamSpec& s, double v) {
  const std::string why = out_of_bounds(s, v);
  if (why == "not a finite number") refuse(source, s, fmt::format("{}", v), why);
  if (!why.empty()) refuse(source, s, fmt::format("{}", v));
}

void set_real(Params& p, const std::string& source, const ParamSpec& s, double file_value) {
  check_real(source, s, file_value);
  s.set_real(p, file_value);
}

void set_integer(Params& p, const std::string& source, const ParamSpec& s, long v) {
  if (static_cast<double>(v) < s.min || static_cast<double>(v) > s.max) refuse(source, s, std::to_string(v));
  s.set_int(p, v);
}

void set_text(Params& p, const std::string& source, const ParamSpec& s, const std::string& v) {
  const bool allowed = s.kind == Kind::Option ? std::find(s.choices.begin(), s.choices.end(), v) != s.choices.end()
                                              : !v.empty();
  if (!allowed) refuse(source, s, "'" + v + "'");
  s.set_text(p, v);
}


void flatten(const toml::table& tbl, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, node] : tbl) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &node);
  }
}

/// The one declaration of a dryness state X/X0 (run --moisture, each of --states).
const ParamSpec& moisture_spec() {
  static const ParamSpec spec = [] {
    ParamSpec s;
    s.key = "--moisture";
    s.kind = Kind::Real;
    s.min = 0;
    s.max = 1;
    s.min_exclusive = true;
    s.description = "dryness state X/X0 (dry-basis moisture over its fresh value)";
    return s;
  }();
  return spec;
}

}  // namespace

std::string allowed_text(const ParamSpec& s) {
  switch (s.kind) {
    case Kind::Real:
      return fmt::format("a number {} {} and <= {} [{}]", s.min_exclusive ? ">" : ">=", s.min, s.max, s.unit);
    case Kind::Integer: return fmt::format("an integer >= {} and <= {:.0f}", s.min, s.max);
    case Kind::Boolean: return "true or false";
    case Kind::Text: return "a non-empty string";
    case Kind::Option: {
      std::string c;
      for (const auto& x : s.choices) c += (c.empty() ? "" : ", ") + ("'" + x + "'");
      return "one of " + c;
    }
  }
  return "";
}

std::string out_of_bounds(const ParamSpec& s, double v) {
  if (!std::isfinite(v)) return "not a finite number";
  const bool low = s.min_exclusive ? v <= s.min : v < s.min;
  return low || v > s.max ? "out of range" : "";
}

const std::vector<ParamSpec>& parameter_table() {
  static const std::vector<ParamSpec> table = build_table();
  return table;
}

const ParamSpec* find_spec(const std::string& key) {
  for (const auto& s : parameter_table())
    if (s.key == key) return &s;
  return nullptr;
}

std::string preset_directory() {
  if (const char* env = std::getenv("CELLDRY_PRESET_DIR")) return env;
  return CELLDRY_PRESET_DIR;
}

std::vector<std::string> preset_names() { return {"apple", "potato", "grape", "carrot"}; }

const std::vector<std::string>& consistent_fluid_sets() {
  static const std::vector<std::string> sets = {"fluid.density_method=summation", "procedure.fluid_packing_iterations=300",
                                                "procedure.fluid_repack_iterations=300", "coupling.gap_follows_smoothing=true",
                                                "coupling.pressure_boundary=mirror"};
  return sets;
}

Params load_params(const std::string& preset_or_file, const std::vector<std::string>& overrides,
                   const std::string& overrides_source) {
  std::string path = preset_or_file;
  auto names = preset_names();
  if (std::find(names.begin(), names.end(), preset_or_file) != names.end())
    path = preset_directory() + "/" + preset_or_file + ".toml";
  if (!std::filesystem::exists(path)) {
    std::string presets;
    for (const auto& n : names) presets += (presets.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("'{}' is neither a preset ({}) nor an existing TOML file", preset_or_file, presets));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read the configuration file '{}'", path));
  std::stringstream text;
  text << in.rdbuf();
  return parse_params(text.str(), path, overrides, overrides_source);
}

Params parse_params(const std::string& toml_text, const std::string& path, const std::vector<std::string>& overrides,
                    const std::string& overrides_source) {
  toml::table tbl;
  try {
    tbl = toml::parse(toml_text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, b.line, b.column, e.description()));
  }
  Params p;  // the declared defaults
  std::vector<std::pair<std::string, const toml::node*>> items;
  flatten(tbl, "", items);
  std::vector<std::string> given;
  for (const auto& item : items) {
    const std::string& key = item.first;  // not a structured binding: clang 14 cannot capture those
    const toml::node* node = item.second;
    const ParamSpec* s = find_spec(key);
    const std::string where = fmt::format("{}:{}", path, node->source().begin.line);
    if (!s) throw InputError(fmt::format("{}: unknown key '{}'{}", where, key, suggestion(key)));
    auto type_error = [&](const char* got) {
      throw InputError(fmt::format("{}: {} has the wrong type ({}); allowed: {}", where, key, got, allowed_text(*s)));
    };
    switch (s->kind) {
      case Kind::Real:
        if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) set_real(p, where, *s, *v);
        else type_error("not a number");
        break;
      case Kind::Integer:
        if (auto v = node->as_integer()) set_integer(p, where, *s, static_cast<long>(v->get()));
        else type_error("not an integer");
        break;
      case Kind::Text:
      case Kind::Option:
        if (auto v = node->as_string()) set_text(p, where, *s, v->get());
        else type_error("not a string");
        break;
      case Kind::Boolean:
        if (auto v = node->as_boolean()) s->set_bool(p, v->get());
        else type_error("not a boolean");
        break;
    }
    given.push_back(key);
  }
  for (const auto& o : overrides) {
    apply_override(p, o, overrides_source);
    given.push_back(o.substr(0, o.find('=')));
  }
  for (const auto& s : parameter_table())
    if (s.required && std::find(given.begin(), given.end(), s.key) == given.end())
      throw InputError(fmt::format("{}: required key '{}' is missing; allowed: {}", path, s.key, allowed_text(s)));
  validate(p, path);
  return p;
}

void apply_override(Params& p, const std::string& assignment, const std::string& source) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{} '{}': expected key=value, e.g. --set cell.turgor_kpa=150", source, assignment));
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  const ParamSpec* s = find_spec(key);
  if (!s) throw InputError(fmt::format("{}: unknown key '{}'{}", source, key, suggestion(key)));
  switch (s->kind) {
    case Kind::Real: {
      const auto v = parse_number<double>(value);
      if (!v) refuse(source, *s, "'" + value + "'", "not a number");
      set_real(p, source, *s, *v);
      break;
    }
    case Kind::Integer: {
      const auto v = parse_number<long>(value);
      if (!v) refuse(source, *s, "'" + value + "'", "not an integer");
      set_integer(p, source, *s, *v);
      break;
    }
    case Kind::Text:
    case Kind::Option: set_text(p, source, *s, value); break;
    case Kind::Boolean:
      if (value == "true") s->set_bool(p, true);
      else if (value == "false") s->set_bool(p, false);
      else refuse(source, *s, "'" + value + "'");
      break;
  }
}

double limit_pressure(const Params& p) {
  // dP/dlambda = 0 of P(lambda) = 2 G t0 (1 - lambda^-6) / (lambda R0): lambda^6 = 7
  const double lambda = std::pow(7.0, 1.0 / 6.0);
  return 2.0 * p.shear_modulus * p.wall_thickness * (1.0 - 1.0 / 7.0) / (lambda * p.radius);
}

void validate(const Params& p, const std::string& source) {
  const double pmax = limit_pressure(p);
  if (p.turgor >= pmax)
    throw InputError(fmt::format(
        "{}: cell.turgor_kpa = {} is not allowed (no inflated equilibrium exists above the wall's limit pressure "
        "(12/7) 7^(-1/6) G t0/R0 = {:.4g} kPa); allowed: a turgor below {:.4g} kPa",
        source, p.turgor / 1e3, pmax / 1e3, pmax / 1e3));
  if (p.contraction_a > p.contraction_b)
    throw InputError(fmt::format("{}: cell.contraction_a = {} exceeds cell.contraction_b = {}; allowed: a <= b "
                                 "(the target bond length L0'(1-(a/b)(1-X/X0)) must stay positive)",
                                 source, p.contraction_a, p.contraction_b));
  // Pi != -P_T: the steady pressure P = -Pi differs from the turgor the wall traction or the
  // repulsion's strength is set for, and the difference must reach the wall through the fluid,
  // which only the mirror boundary delivers (docs/model.md 4.8)
  if (std::abs(p.osmotic_potential + p.turgor) > 1e-9 * std::max(1.0, p.turgor)) {
    if (p.pressure_boundary != PressureBoundary::mirror)
      throw InputError(fmt::format("{}: cell.osmotic_potential_kpa = {} is not allowed with cell.turgor_kpa = {} and "
                                   "coupling.pressure_boundary = {}; allowed: -turgor, or another value with "
                                   "coupling.pressure_boundary = mirror (the steady pressure is then -Pi, and the fluid "
                                   "must pass its difference from the turgor to the wall)",
                                   source, p.osmotic_potential / 1e3, p.turgor / 1e3, option_name(p.pressure_boundary)));
    if (-p.osmotic_potential >= pmax)
      throw InputError(fmt::format("{}: cell.osmotic_potential_kpa = {} is not allowed (the steady pressure -Pi = {} kPa "
                                   "has no inflated equilibrium above the wall's limit pressure {:.4g} kPa); allowed: "
                                   "above {:.4g} kPa",
                                   source, p.osmotic_potential / 1e3, -p.osmotic_potential / 1e3, pmax / 1e3, -pmax / 1e3));
  }
  if (p.pressure_boundary == PressureBoundary::mirror && p.density_method != DensityMethod::summation)
    throw InputError(fmt::format("{}: coupling.pressure_boundary = mirror is not allowed with fluid.density_method = {}; "
                                 "allowed: fluid.density_method = summation (the images' pressures need the densities "
                                 "summed with the same images)",
                                 source, option_name(p.density_method)));
  if (p.drying == Drying::water_loss && p.density_method != DensityMethod::summation)
    throw InputError(fmt::format("{}: procedure.drying = water_loss is not allowed with fluid.density_method = {}; "
                                 "allowed: fluid.density_method = summation (the water the cell holds sets its volume "
                                 "only if the fluid's volume sum m/rho follows the particle positions)",
                                 source, option_name(p.density_method)));
  // the re-packing sets the fluid's masses from its summed density, at the end of the relaxation
  // method's damped stage; under water loss the masses are the water the cell holds
  if (p.fluid_repack > 0) {
    const char* why = p.density_method != DensityMethod::summation ? "fluid.density_method = summation (the masses are set so that the summed density is rho0)"
                      : !p.relaxation() ? "steady.method = relaxation (the fluid is packed again at the end of its damped stage)"
                      : p.drying != Drying::contraction ? "procedure.drying = contraction (under water_loss the fluid's masses are the water the cell holds, which the re-packing would change)"
                                                        : nullptr;
    if (why)
      throw InputError(fmt::format("{}: procedure.fluid_repack_iterations = {} is not allowed with fluid.density_method = "
                                   "{}, steady.method = {} and procedure.drying = {}; allowed: 0, or a value > 0 with {}",
                                   source, p.fluid_repack, option_name(p.density_method), option_name(p.steady_method),
                                   option_name(p.drying), why));
  }
  if (p.coarse_n_wall > p.n_wall)
    throw InputError(fmt::format("{}: numerics.coarse_n_wall = {} exceeds cell.n_wall = {}; allowed: <= cell.n_wall",
                                 source, p.coarse_n_wall, p.n_wall));
  // each geometry's own keys: a value other than the default under the other geometry is a mistake
  const Params defaults;
  if (p.tissue_geometry == TissueGeometry::voronoi && p.tissue_lattice != defaults.tissue_lattice)
    throw InputError(fmt::format("{}: tissue.lattice = {} is not allowed with tissue.geometry = voronoi; allowed: the "
                                 "default ({}; a Voronoi tissue's seeds are set by tissue.seeds), or "
                                 "tissue.geometry = spheres",
                                 source, option_name(p.tissue_lattice), option_name(defaults.tissue_lattice)));
  if (p.tissue_geometry == TissueGeometry::spheres && p.tissue_seeds != defaults.tissue_seeds)
    throw InputError(fmt::format("{}: tissue.seeds = {} is not allowed with tissue.geometry = spheres; allowed: the "
                                 "default ({}; the spheres lie on tissue.lattice), or tissue.geometry = voronoi",
                                 source, option_name(p.tissue_seeds), option_name(defaults.tissue_seeds)));
  if (p.tissue_seeds == TissueSeeds::random_packing && p.tissue_jitter != defaults.tissue_jitter)
    throw InputError(fmt::format("{}: tissue.jitter = {:g} is not allowed with tissue.seeds = random_packing (the "
                                 "packing places the seeds); allowed: the default ({:g}), or tissue.seeds = jittered_lattice",
                                 source, p.tissue_jitter, defaults.tissue_jitter));
  if (p.contact_distance_length > 0 && p.contact_distance_over_spacing != defaults.contact_distance_over_spacing)
    throw InputError(fmt::format("{}: tissue.contact_distance_um = {:g} and tissue.contact_distance_over_spacing = {:g} "
                                 "are both set; allowed: one of them (the length, or the share of the mean wall bond "
                                 "length, default {:g}, with tissue.contact_distance_um = 0)",
                                 source, p.contact_distance_length * 1e6, p.contact_distance_over_spacing,
                                 defaults.contact_distance_over_spacing));
  if (p.tissue_seeds != TissueSeeds::random_packing && p.tissue_radius_cv != defaults.tissue_radius_cv)
    throw InputError(fmt::format("{}: tissue.radius_cv = {:g} is not allowed with tissue.seeds = {}; allowed: the "
                                 "default ({:g}), or tissue.seeds = random_packing (the radii are the packed spheres')",
                                 source, p.tissue_radius_cv, option_name(p.tissue_seeds), defaults.tissue_radius_cv));
  if (p.tissue_geometry == TissueGeometry::spheres)
    for (const auto& [key, value, fallback] : {std::tuple{"tissue.porosity", p.tissue_porosity, defaults.tissue_porosity},
                                               std::tuple{"tissue.jitter", p.tissue_jitter, defaults.tissue_jitter}})
      if (value != fallback)
        throw InputError(fmt::format("{}: {} = {:g} is not allowed with tissue.geometry = spheres (the spheres' "
                                     "porosity is the lattice's); allowed: the default ({:g}), or tissue.geometry = voronoi",
                                     source, key, value, fallback));
}

namespace {
/// The value of one key as it is written in files (file units).
nlohmann::json file_value(const ParamSpec& s, const Params& p) {
  switch (s.kind) {
    case Kind::Real: return s.get_real(p);
    case Kind::Integer: return s.get_int(p);
    case Kind::Text:
    case Kind::Option: return s.get_text(p);
    case Kind::Boolean: return s.get_bool(p);
  }
  return nullptr;
}
}  // namespace

nlohmann::json params_to_json(const Params& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : parameter_table()) j[s.key] = file_value(s, p);
  return j;
}

nlohmann::json schema_json() {
  const Params defaults;
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : parameter_table()) {
    nlohmann::json e;
    e["key"] = s.key;
    e["unit"] = s.unit;
    e["required"] = s.required;
    e["description"] = s.description;
    e["allowed"] = allowed_text(s);
    if (!s.required) e["default"] = file_value(s, defaults);
    arr.push_back(e);
  }
  return arr;
}

std::string schema_text() {
  std::ostringstream os;
  os << "celldry configuration keys (file value units; the engine works in SI)\n\n";
  for (const auto& e : schema_json()) {
    os << e["key"].get<std::string>() << "  [" << e["unit"].get<std::string>() << "]  default: "
       << (e.contains("default") ? e["default"].dump() : std::string("(required)")) << "\n    "
       << e["description"].get<std::string>() << "\n    allowed: " << e["allowed"].get<std::string>() << "\n";
  }
  return os.str();
}

void check_moisture(double x, const std::string& source) {
  const ParamSpec& s = moisture_spec();
  if (!out_of_bounds(s, x).empty())
    throw InputError(fmt::format("{} = {} is not allowed; allowed: {} (X/X0, the dryness state)", source, x,
                                 allowed_text(s)));
}

double parse_moisture(const std::string& text, const std::string& source) {
  const auto v = parse_number<double>(text);
  if (!v)
    throw InputError(fmt::format("{} = '{}' is not allowed (not a number); allowed: {} (X/X0, the dryness state)",
                                 source, text, allowed_text(moisture_spec())));
  check_moisture(*v, source);
  return *v;
}

std::vector<double> parse_states(const std::string& text, const std::string& source) {
  std::vector<double> xs;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto x = parse_number<double>(item);
    if (!x || !out_of_bounds(moisture_spec(), *x).empty())
      throw InputError(fmt::format("{}: '{}' is not allowed; allowed: comma-separated X/X0 values, each {}, "
                                   "e.g. 1,0.9,0.7,0.5,0.3,0.1",
                                   source, item, allowed_text(moisture_spec())));
    xs.push_back(*x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return xs;
}

}  // namespace celldry
