// Every configuration value of celldry, in SI units, and the one table that declares them.
//
// config/params.def declares each value once: its file key (with unit suffix), unit, conversion
// to SI, default, bounds or allowed names, and description. That list makes the fields of
// `Params` (below) and the table (`parameter_table()`) that the TOML reader, `--set`, validation,
// `celldry schema` and the parameter echo in every result file all use.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/options.hpp"

namespace celldry {

/// Marks a value in config/params.def that has no default: a preset or the user's file gives it.
struct Required {};

namespace detail {
constexpr double default_si(double file_value, double to_si) { return file_value * to_si; }
constexpr double default_si(Required, double) { return 0.0; }
template <class T>
constexpr T default_value(T v) { return v; }
template <class T>
constexpr T default_value(Required) { return T{}; }
}  // namespace detail

/// The resolved configuration: every value of config/params.def, SI inside, defaults set (the
/// required values are zero or empty until a file gives them).
struct Params {
#define REQUIRED ::celldry::Required{}
#define CELLDRY_REAL(field, key, unit, to_si, def, bound, min, max, desc) double field = detail::default_si(def, to_si);
#define CELLDRY_INTEGER(field, type, key, def, min, max, desc) type field = detail::default_value<type>(def);
#define CELLDRY_TEXT(field, key, def, desc) std::string field = detail::default_value<std::string>(def);
#define CELLDRY_BOOLEAN(field, key, def, desc) bool field = def;
#define CELLDRY_OPTION(field, Enum, key, def, desc) Enum field = def;
#include "config/params.def"

  bool relaxation() const { return steady_method == SteadyMethod::relaxation; }
};

/// One declared configuration value (an entry of config/params.def).
struct ParamSpec {
  enum class Kind { Real, Integer, Text, Boolean, Option };
  std::string key;          // file key, e.g. "cell.radius_um"
  Kind kind = Kind::Real;
  std::string unit = "-";   // unit of the file value, e.g. "um"; "-" if dimensionless
  double to_si = 1.0;       // SI value = file value * to_si
  bool required = false;    // must be given (no default)
  double min = 0, max = 0;  // bounds on the file value (Real, Integer)
  bool min_exclusive = false;
  std::vector<std::string> choices;  // allowed names (Option)
  std::string description;
  // Access to the field. Real: the file value (SI / to_si); Text and Option: the file spelling.
  std::function<double(const Params&)> get_real;
  std::function<void(Params&, double)> set_real;
  std::function<long(const Params&)> get_int;
  std::function<void(Params&, long)> set_int;
  std::function<std::string(const Params&)> get_text;
  std::function<void(Params&, const std::string&)> set_text;  // Option: a name in `choices`
  std::function<bool(const Params&)> get_bool;
  std::function<void(Params&, bool)> set_bool;
};

const std::vector<ParamSpec>& parameter_table();
const ParamSpec* find_spec(const std::string& key);
/// What a key allows, as its refusals say it: "a number > 0 and <= 1 [-]", "one of 'a', 'b'", ...
std::string allowed_text(const ParamSpec& s);
/// Why a file value is outside a real key's bounds ("out of range", "not a finite number"), or ""
/// when it is inside.
std::string out_of_bounds(const ParamSpec& s, double v);

/// A whole-string number, or nothing ("1.5x", "" and "abc" are not numbers).
template <class T>
std::optional<T> parse_number(const std::string& text) {
  std::size_t used = 0;
  T v{};
  try {
    if constexpr (std::is_floating_point_v<T>) v = std::stod(text, &used);
    else v = std::stol(text, &used);
  } catch (...) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size()) return std::nullopt;
  return v;
}

/// Directory holding the preset files (compiled in; overridable by CELLDRY_PRESET_DIR).
std::string preset_directory();
std::vector<std::string> preset_names();

/// The --set values of the consistent fluid (the --consistent-fluid flag; docs/model.md 4.7): the
/// summed density, the initial fluid packed into the wall and packed again at the end of every
/// state's damped stage, the gap r0 following h, and the mirror boundary. In every state of the
/// paper run the fluid then fills the same share of the cell (within 0.44%, docs/model-choices.md).
const std::vector<std::string>& consistent_fluid_sets();

/// Loads a preset name (apple, potato, grape, carrot) or a TOML file path, then applies
/// `key=value` overrides. Throws InputError naming file, key, value and what is allowed;
/// `overrides_source` names where the overrides came from in those messages.
Params load_params(const std::string& preset_or_file, const std::vector<std::string>& overrides = {},
                   const std::string& overrides_source = "--set");

/// The same from TOML text; `source` names it in messages (a file path).
Params parse_params(const std::string& toml_text, const std::string& source, const std::vector<std::string>& overrides = {},
                    const std::string& overrides_source = "--set");

/// Applies one `key=value` override.
void apply_override(Params& p, const std::string& assignment, const std::string& source = "--set");

/// Checks the values against each other and against physics (turgor below the wall's limit
/// pressure, a <= b, Pi = -P_T). Throws InputError.
void validate(const Params& p, const std::string& source);

/// The largest pressure an inflated wall of this cell can hold [Pa]: the limit point of the
/// neo-Hookean membrane law P = 2 G t0 (1 - lambda^-6) / (lambda R0), at lambda = 7^(1/6),
/// P_max = (12/7) 7^(-1/6) G t0 / R0, about 1.24 G t0 / R0.
double limit_pressure(const Params& p);

/// Every value with its unit, as written in result files.
nlohmann::json params_to_json(const Params& p);

/// Text for `celldry schema`.
std::string schema_text();
nlohmann::json schema_json();

// ---------------------------------------------------------------------------------------------
// Values of a run rather than of a configuration (command-line options), checked by the same
// declarations and messages as the configuration keys.

/// The dryness state X/X0 of `run --moisture`, in (0, 1]. `source` names the option in messages.
double parse_moisture(const std::string& text, const std::string& source = "--moisture");
/// The same check for a value already parsed.
void check_moisture(double x_over_x0, const std::string& source = "--moisture");
/// "1,0.9,0.5" (`--states`) into X/X0 values, each in (0, 1]; InputError naming the bad item.
std::vector<double> parse_states(const std::string& text, const std::string& source = "--states");

}  // namespace celldry
