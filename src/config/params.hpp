// Every configuration value of celldry, in SI units, and the single table that declares them.
//
// The table (`parameter_table()`) gives each value its file key (with unit suffix), unit,
// conversion to SI, default, bounds and description. The TOML reader, `--set`, validation,
// `celldry schema` and the parameter echo in every result file all use this one table.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace celldry {

struct Params {
  // --- cell (paper Table 1); no defaults: a preset or the user's file gives them ---
  std::string cell_name;       // label used in output
  double radius = 0;           // R0, initial cell radius [m]
  double wall_thickness = 0;   // t0, initial wall thickness [m]
  double shear_modulus = 0;    // G, wall shear modulus [Pa]
  double contraction_a = 0;    // a, wall contraction factor [-]
  double contraction_b = 0;    // b, wall contraction factor [-]
  double turgor = 0;           // P_T0, fresh turgor pressure [Pa]
  double osmotic_potential = 0;  // Pi0, fresh osmotic potential [Pa]
  int n_fluid = 0;             // fluid particles at paper resolution
  int n_wall = 0;              // wall particles at paper resolution
  double smoothing_length = 0;  // h0 at paper resolution [m]

  // --- fluid (paper Table 2) ---
  double viscosity = 0.1;              // mu [Pa s]
  double density = 1000;               // rho0 [kg/m^3]
  double compression_modulus = 20e6;   // K of the Tait EOS [Pa]
  double eos_exponent = 7;             // Tait exponent [-]
  double permeability = 2.5e-6;        // L_p [m Pa^-1 s^-1]
  bool mass_transfer = true;           // mass transfer across the wall on/off
  bool smoothing_follows_diameter = true;  // h = (D/D0) h0

  // --- wall (paper Table 2 and MODEL section 9 choices) ---
  double damping = 5e-6;               // gamma [N s/m]
  double bending_stiffness = 1e-10;    // k_b [J] (relative L_n) or [N] (metric L_n)
  double contraction_stiffness = 1e4;  // k_wc [N/m]
  double wall_density = 1000;          // rho_w, sets wall particle mass [kg/m^3]
  std::string bond_coefficient = "cotangent";  // cotangent | area_weighted | paper
  std::string bending_length = "relative";         // relative | metric
  std::string contraction_mode = "one_sided";      // one_sided | two_sided
  std::string damping_mode = "full";               // full | axial

  // --- wall-fluid coupling (MODEL section 5.3, open in the paper) ---
  double gap_over_spacing = 0.5;   // r0 / initial fluid lattice spacing [-]
  double repulsion_strength = 5.0;  // f0_rep / (P_T0 * wall area per wall particle * r0) [-]
  double attraction_ratio = 0.0;   // f0_att / f0_rep [-] (see docs/model-choices.md)
  double cutoff_over_gap = 1.5;    // r_cut / r0 [-]
  std::string virtual_particles = "edge_midpoints";  // edge_midpoints | none
  std::string turgor_load = "wall_traction";  // wall_traction | fluid_particles

  // --- procedure ---
  std::string dried_fluid_mass = "fresh";  // fresh | scaled: fluid mass at the start of a dried state
  std::string fluid_lattice = "cubic";     // cubic | fcc
  double ramp_time = 1e-5;                 // dried state: turgor and contraction target ramped over this time [s]

  // --- numerics ---
  double time_step = 1e-9;            // dt [s]
  int coarse_n_wall = 600;            // wall particles of the coarse resolution
  double neighbour_skin = 0.3;        // Verlet-list skin as a fraction of h at the last rebuild [-]
  std::string sph_precision = "double";  // double | single: arithmetic of the SPH pair forces
  long max_steps = 600000;            // step budget per state
  int check_interval = 500;           // steps between health / steady-state checks
  double steady_window = 5e-6;        // window over which drifts are measured [s]
  double steady_volume_tol = 5e-5;    // max relative drift of cell volume over the window [-]
  double steady_radius_tol = 2e-5;    // max relative drift of mean wall radius over the window [-]
  double steady_speed_tol = 2e-3;     // max rms fluid speed [m/s]
  double steady_pressure_tol = 5e-3;  // max relative drift of mean fluid pressure over the window [-]
  double min_time = 2e-5;             // no steady state is declared before this simulated time [s]
  // How a state reaches its steady state (docs/model-choices.md, "Reaching the steady state"):
  // "dynamic" integrates the paper's equations with the fixed numerics.time_step_s until the
  // steady criteria hold (paper-faithful); "relaxation" adds a velocity damping stage at the
  // largest stable time step and then verifies the steady state with the undamped equations.
  std::string steady_method = "relaxation";  // relaxation | dynamic
  double relaxation_rate = 2e6;       // velocity damping rate of the relaxation stage [1/s]
  double relaxation_ramp_time = 2e-6;  // dried-state ramp under the relaxation method [s]
  double relaxation_window = 1e-6;    // steady window under the relaxation method [s]
  double relaxation_permeability_factor = 10;  // L_p multiplier of the damped stage [-]
  double relaxation_dt_safety = 0.95;  // relaxation time step = this * the smallest stability limit [-]
  double density_band = 0.2;          // health: |rho/rho0 - 1| must stay below this [-]

  // --- analysis ---
  std::string mce_radius = "auto";  // auto | fluid_volume | wall | wall_minus_gap
  int mce_planes = 9;
  bool mce_include_bending = true;  // count bending forces across the plane in the model hoop force
  std::string outline_method = "raster";  // raster | convex_hull: how the projected outline is measured
  double pixels_per_radius = 200;          // raster pixel size = R0 / this [-]
  int outline_supersample = 4;             // raster sub-samples per pixel along each axis

  std::uint64_t seed = 1;  // orientation of the wall lattice relative to the fluid lattice
};

/// One declared configuration value.
struct ParamSpec {
  enum class Kind { Real, Integer, Text, Boolean };
  std::string key;          // file key, e.g. "cell.radius_um"
  Kind kind;
  std::string unit;         // unit of the file value, e.g. "um"; "-" if dimensionless
  double to_si = 1.0;       // SI value = file value * to_si
  bool required = false;    // must be given (no default)
  double min = 0, max = 0;  // bounds on the file value (Real, Integer)
  bool min_exclusive = false;
  std::vector<std::string> choices;  // allowed values (Text)
  std::string description;
  // Access to the field (SI for Real).
  std::function<double&(Params&)> real;
  std::function<long(const Params&)> get_int;
  std::function<void(Params&, long)> set_int;
  std::function<std::string&(Params&)> text;
  std::function<bool&(Params&)> boolean;
};

const std::vector<ParamSpec>& parameter_table();
const ParamSpec* find_spec(const std::string& key);

/// Directory holding the preset files (compiled in; overridable by CELLDRY_PRESET_DIR).
std::string preset_directory();
std::vector<std::string> preset_names();

/// Loads a preset name (apple, potato, grape, carrot) or a TOML file path, then applies
/// `key=value` overrides. Throws InputError naming file, key, value and what is allowed.
Params load_params(const std::string& preset_or_file, const std::vector<std::string>& overrides = {});

/// The same from TOML text; `source` names it in messages (a file path).
Params parse_params(const std::string& toml_text, const std::string& source, const std::vector<std::string>& overrides = {});

/// Applies one `key=value` override.
void apply_override(Params& p, const std::string& assignment);

/// Checks bounds, required values and physical consistency (turgor below the wall's limit
/// pressure, time step below the stability limits). Throws InputError.
void validate(const Params& p, const std::string& source);

/// Every value with its unit, as written in result files.
nlohmann::json params_to_json(const Params& p);

/// Text for `celldry schema`.
std::string schema_text();
nlohmann::json schema_json();

}  // namespace celldry
