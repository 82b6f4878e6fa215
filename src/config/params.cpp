#include "config/params.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.hpp"

#ifndef CELLDRY_PRESET_DIR
#define CELLDRY_PRESET_DIR "presets"
#endif

namespace celldry {
namespace {

using Kind = ParamSpec::Kind;

ParamSpec real(std::string key, std::string unit, double to_si, double mn, double mx, bool required,
               std::function<double&(Params&)> f, std::string desc, bool min_exclusive = true) {
  ParamSpec s;
  s.key = std::move(key);
  s.kind = Kind::Real;
  s.unit = std::move(unit);
  s.to_si = to_si;
  s.min = mn;
  s.max = mx;
  s.min_exclusive = min_exclusive;
  s.required = required;
  s.real = std::move(f);
  s.description = std::move(desc);
  return s;
}

template <class T>
ParamSpec integer(std::string key, double mn, double mx, bool required, T Params::*field, std::string desc) {
  ParamSpec s;
  s.key = std::move(key);
  s.kind = Kind::Integer;
  s.unit = "-";
  s.min = mn;
  s.max = mx;
  s.min_exclusive = false;
  s.required = required;
  s.get_int = [field](const Params& p) { return static_cast<long>(p.*field); };
  s.set_int = [field](Params& p, long v) { p.*field = static_cast<T>(v); };
  s.description = std::move(desc);
  return s;
}

ParamSpec text(std::string key, std::vector<std::string> choices, bool required,
               std::function<std::string&(Params&)> f, std::string desc) {
  ParamSpec s;
  s.key = std::move(key);
  s.kind = Kind::Text;
  s.unit = "-";
  s.choices = std::move(choices);
  s.required = required;
  s.text = std::move(f);
  s.description = std::move(desc);
  return s;
}

ParamSpec boolean(std::string key, std::function<bool&(Params&)> f, std::string desc) {
  ParamSpec s;
  s.key = std::move(key);
  s.kind = Kind::Boolean;
  s.unit = "-";
  s.boolean = std::move(f);
  s.description = std::move(desc);
  return s;
}

#define FIELD(name) [](Params& p) -> auto& { return p.name; }

std::vector<ParamSpec> build_table() {
  constexpr double inf = 1e300;
  std::vector<ParamSpec> t;
  // cell (paper Table 1)
  t.push_back(text("cell.name", {}, true, FIELD(cell_name), "label of the cell type, used in output"));
  t.push_back(real("cell.radius_um", "um", 1e-6, 0, 1e4, true, FIELD(radius), "initial cell radius R0"));
  t.push_back(real("cell.wall_thickness_um", "um", 1e-6, 0, 1e3, true, FIELD(wall_thickness),
                   "initial wall thickness t0"));
  t.push_back(real("cell.shear_modulus_mpa", "MPa", 1e6, 0, 1e5, true, FIELD(shear_modulus),
                   "wall shear modulus G"));
  t.push_back(real("cell.contraction_a", "-", 1, 0, 1, true, FIELD(contraction_a),
                   "wall contraction factor a (target bond length L0'(1-(a/b)(1-X/X0)))", false));
  t.push_back(real("cell.contraction_b", "-", 1, 0, 1, true, FIELD(contraction_b), "wall contraction factor b"));
  t.push_back(real("cell.turgor_kpa", "kPa", 1e3, 0, 1e5, true, FIELD(turgor), "fresh turgor pressure P_T0"));
  t.push_back(real("cell.osmotic_potential_kpa", "kPa", 1e3, -1e5, 0, true, FIELD(osmotic_potential),
                   "fresh osmotic potential Pi0 (negative; -P_T0 in the paper)", false));
  t.push_back(integer("cell.n_fluid", 8, 1e8, true, &Params::n_fluid, "fluid particles at paper resolution"));
  t.push_back(integer("cell.n_wall", 12, 1e8, true, &Params::n_wall, "wall particles at paper resolution"));
  t.push_back(real("cell.smoothing_length_um", "um", 1e-6, 0, 1e4, true, FIELD(smoothing_length),
                   "SPH smoothing length h0 at paper resolution"));
  // fluid (paper Table 2)
  t.push_back(real("fluid.viscosity_pa_s", "Pa s", 1, 0, 1e6, false, FIELD(viscosity), "dynamic viscosity mu"));
  t.push_back(real("fluid.density_kg_m3", "kg/m^3", 1, 0, 1e5, false, FIELD(density), "reference density rho0"));
  t.push_back(real("fluid.compression_modulus_mpa", "MPa", 1e6, 0, 1e6, false, FIELD(compression_modulus),
                   "compression modulus K of the Tait EOS P = P_T + K((rho/rho0)^n - 1)"));
  t.push_back(real("fluid.eos_exponent", "-", 1, 0, 20, false, FIELD(eos_exponent), "Tait exponent n"));
  t.push_back(real("fluid.permeability_m_per_pa_s", "m/(Pa s)", 1, 0, 1e3, false, FIELD(permeability),
                   "wall permeability L_p of the mass transfer dm/dt = -(A L_p rho/n_f)(P + Pi)", false));
  t.push_back(boolean("fluid.mass_transfer", FIELD(mass_transfer), "mass transfer across the wall on/off"));
  t.push_back(boolean("fluid.smoothing_follows_diameter", FIELD(smoothing_follows_diameter),
                      "smoothing length follows the cell diameter, h = (D/D0) h0"));
  // wall
  t.push_back(real("wall.damping_n_s_per_m", "N s/m", 1, 0, 1e3, false, FIELD(damping),
                   "dashpot damping gamma per bond", false));
  t.push_back(real("wall.bending_stiffness", "J", 1, 0, 1e3, false, FIELD(bending_stiffness),
                   "bending stiffness k_b (J with relative L_n, N with metric L_n)", false));
  t.push_back(real("wall.contraction_stiffness_n_per_m", "N/m", 1, 0, 1e9, false, FIELD(contraction_stiffness),
                   "wall contraction coefficient k_wc", false));
  t.push_back(real("wall.density_kg_m3", "kg/m^3", 1, 0, 1e6, false, FIELD(wall_density),
                   "wall material density; wall particle mass = rho_w t0 4 pi R0^2 / n_w"));
  t.push_back(text("wall.bond_coefficient", {"cotangent", "area_weighted", "paper"}, false, FIELD(bond_coefficient),
                   "stiff-bond prefactor c in T = c (lambda - lambda^-5): 'paper' G l0 t0/sqrt(3); 'area_weighted' "
                   "2 G t0 A_b/l0; 'cotangent' G t0 l0 (cot a + cot b)/2 (a, b the angles opposite the bond). All equal "
                   "on an equilateral mesh; on the irregular sphere mesh only 'cotangent' keeps an equibiaxial stretch "
                   "in equilibrium, so the wall follows the membrane law"));
  t.push_back(text("wall.bending_length", {"relative", "metric"}, false, FIELD(bending_length),
                   "L_n in the bending energy: edge length over its initial length, or edge length in m"));
  t.push_back(text("wall.contraction_mode", {"one_sided", "two_sided"}, false, FIELD(contraction_mode),
                   "contraction force acts only when a bond exceeds its target length, or both ways"));
  t.push_back(text("wall.damping_mode", {"full", "axial"}, false, FIELD(damping_mode),
                   "dashpot on the full relative velocity or on its bond-axis component"));
  // coupling
  t.push_back(real("coupling.gap_over_spacing", "-", 1, 0, 5, false, FIELD(gap_over_spacing),
                   "wall-fluid gap r0 as a fraction of the initial fluid lattice spacing"));
  t.push_back(real("coupling.repulsion_strength", "-", 1, 0, 1e6, false, FIELD(repulsion_strength),
                   "f0_rep in units of P_T0 * (wall area per wall particle) * r0"));
  t.push_back(real("coupling.attraction_ratio", "-", 1, 0, 10, false, FIELD(attraction_ratio),
                   "f0_att / f0_rep (attraction for r0 < r < r_cut)", false));
  t.push_back(real("coupling.cutoff_over_gap", "-", 1, 1, 10, false, FIELD(cutoff_over_gap),
                   "r_cut / r0 of the wall-fluid attraction", false));
  t.push_back(text("coupling.virtual_particles", {"edge_midpoints", "none"}, false, FIELD(virtual_particles),
                   "virtual wall particles: one at each bond midpoint, or none"));
  t.push_back(text("coupling.turgor_load", {"wall_traction", "fluid_particles"}, false, FIELD(turgor_load),
                   "how the turgor P_T reaches the wall: 'wall_traction' applies P_T on the wall triangles and the "
                   "SPH pressure force uses the gauge pressure P - P_T (the fluid transmits only deviations from "
                   "turgor); 'fluid_particles' is the literal reading, the full SPH pressure pushes the wall "
                   "through the wall-fluid forces (SPH's particle deficiency at the wall then lowers the load)"));
  // procedure
  t.push_back(text("procedure.dried_fluid_mass", {"fresh", "scaled"}, false, FIELD(dried_fluid_mass),
                   "fluid particle mass at the start of a dried state: the fresh steady masses, or those "
                   "scaled by the cube of the contraction target ratio (mass transfer then equilibrates)"));
  t.push_back(text("procedure.fluid_lattice", {"cubic", "fcc"}, false, FIELD(fluid_lattice),
                   "initial lattice of the fluid particles"));
  t.push_back(real("procedure.ramp_time_s", "s", 1, 0, 1, false, FIELD(ramp_time),
                   "a dried state's turgor, osmotic potential and contraction target move linearly from the fresh "
                   "values to the state's values over this time (0: at once)", false));
  // numerics
  t.push_back(real("numerics.time_step_s", "s", 1, 0, 1e-3, false, FIELD(time_step), "time step dt"));
  t.push_back(integer("numerics.coarse_n_wall", 60, 1e7, false, &Params::coarse_n_wall,
                      "wall particles at coarse resolution (fluid count and h scaled to keep h/spacing)"));
  t.push_back(real("numerics.neighbour_skin_over_h", "-", 1, 0, 2, false, FIELD(neighbour_skin),
                   "Verlet-list skin as a fraction of the smoothing length h at the last rebuild (lists are rebuilt when "
                   "particles have moved half of it)"));
  t.push_back(text("numerics.sph_precision", {"double", "single"}, false, FIELD(sph_precision),
                   "arithmetic of the SPH fluid-fluid pair forces: 'double', or 'single' (each pair's force and rates "
                   "in float, and their sums over a particle's own pairs: steps about 17% faster, the paper run's "
                   "reported numbers unchanged; positions, velocities, densities, masses and every other force stay "
                   "double; docs/model-choices.md)"));
  t.push_back(integer("numerics.max_steps", 1, 1e12, false, &Params::max_steps, "step budget per state"));
  t.push_back(integer("numerics.check_interval", 1, 1e9, false, &Params::check_interval,
                      "steps between health and steady-state checks"));
  t.push_back(real("steady.window_s", "s", 1, 0, 1, false, FIELD(steady_window),
                   "window over which the steady-state drifts are measured"));
  t.push_back(real("steady.volume_tol", "-", 1, 0, 1, false, FIELD(steady_volume_tol),
                   "max relative change of the cell volume over the window"));
  t.push_back(real("steady.radius_tol", "-", 1, 0, 1, false, FIELD(steady_radius_tol),
                   "max relative change of the mean wall radius over the window"));
  t.push_back(real("steady.pressure_tol", "-", 1, 0, 10, false, FIELD(steady_pressure_tol),
                   "max change of the mean fluid pressure over the window, relative to the turgor"));
  t.push_back(real("steady.speed_tol_m_per_s", "m/s", 1, 0, 1e3, false, FIELD(steady_speed_tol),
                   "max rms speed of the fluid particles and of the wall particles at the half step, both relative to their mean velocity"));
  t.push_back(real("steady.min_time_s", "s", 1, 0, 1, false, FIELD(min_time),
                   "no steady state is declared before this simulated time", false));
  t.push_back(text("steady.method", {"relaxation", "dynamic"}, false, FIELD(steady_method),
                   "how a state reaches its steady state: 'dynamic' integrates the model's equations with the "
                   "fixed numerics.time_step_s until the steady criteria hold over steady.window_s (paper-faithful, "
                   "with steady.min_time_s and procedure.ramp_time_s); 'relaxation' runs at relaxation.time_step_safety "
                   "times the smallest stability limit, damps all velocities at relaxation.damping_rate_per_s and speeds up the "
                   "mass transfer by relaxation.permeability_factor until the "
                   "criteria hold over relaxation.window_s, then switches the damping off and declares the state "
                   "steady only when the criteria hold again over a whole window of the undamped equations"));
  t.push_back(real("relaxation.damping_rate_per_s", "1/s", 1, 0, 1e12, false, FIELD(relaxation_rate),
                   "velocity damping rate of the relaxation stage (steady.method = relaxation): v <- v exp(-rate dt) "
                   "every step"));
  t.push_back(real("relaxation.ramp_time_s", "s", 1, 0, 1, false, FIELD(relaxation_ramp_time),
                   "dried-state ramp of turgor, osmotic potential and contraction target under steady.method = "
                   "relaxation (procedure.ramp_time_s is the ramp of the dynamic method)", false));
  t.push_back(real("relaxation.window_s", "s", 1, 0, 1, false, FIELD(relaxation_window),
                   "window of the steady criteria under steady.method = relaxation, for the damped stage and for "
                   "the undamped verification that follows it"));
  t.push_back(real("relaxation.permeability_factor", "-", 1, 1, 1e4, false, FIELD(relaxation_permeability_factor),
                   "the damped stage multiplies the permeability L_p by this factor, so the fluid mass reaches its "
                   "equilibrium (P + Pi = 0, which does not depend on L_p) sooner; the verification uses L_p itself",
                   false));
  t.push_back(real("relaxation.time_step_safety", "-", 1, 0, 1, false, FIELD(relaxation_dt_safety),
                   "time step under steady.method = relaxation as a fraction of the smallest stability limit "
                   "('celldry check' prints them); numerics.time_step_s is the dynamic method's"));
  t.push_back(real("health.density_band", "-", 1, 0, 1, false, FIELD(density_band),
                   "a fluid density outside rho0 (1 +- band) is a numerical failure"));
  // analysis
  t.push_back(text("analysis.mce_radius", {"auto", "fluid_volume", "wall", "wall_minus_gap"}, false, FIELD(mce_radius),
                   "radius R in the theoretical hoop force P pi R^2: 'wall' the volume-equivalent radius of the "
                   "wall polyhedron, 'fluid_volume' that of the fluid (sum m/rho), 'wall_minus_gap' wall minus r0; "
                   "'auto' = the surface the turgor acts on: 'wall' with wall_traction, 'fluid_volume' with fluid_particles"));
  t.push_back(integer("analysis.mce_planes", 1, 1000, false, &Params::mce_planes,
                      "planes through the cell centre averaged in the model consistency error"));
  t.push_back(boolean("analysis.mce_include_bending", FIELD(mce_include_bending),
                      "count the bending forces of hinges straddling the plane in the model hoop force (the wall's "
                      "full internal force across the cut); false: bond forces only, as the paper words it"));
  t.push_back(text("analysis.outline", {"raster", "convex_hull"}, false, FIELD(outline_method),
                   "projected outline of the cell (shape metrics): 'raster' rasterises the projected wall triangles "
                   "and traces the 0.5 contour of the coverage image, like a microscope image in ImageJ; "
                   "'convex_hull' the 2-D convex hull of the projected wall particles"));
  t.push_back(real("analysis.pixels_per_radius", "-", 1, 10, 5000, false, FIELD(pixels_per_radius),
                   "raster outline: pixel size = R0 / pixels_per_radius (200: 0.375 um for apple)"));
  t.push_back(integer("analysis.outline_supersample", 1, 16, false, &Params::outline_supersample,
                      "raster outline: sub-samples per pixel along each axis (coverage image)"));
  t.push_back(integer("seed", 0, 9.2e18, false, &Params::seed,
                      "seed of the random orientation of the wall lattice relative to the fluid lattice"));
  (void)inf;
  return t;
}
#undef FIELD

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

std::string allowed_text(const ParamSpec& s) {
  switch (s.kind) {
    case Kind::Real:
      return fmt::format("a number {} {} and <= {} [{}]", s.min_exclusive ? ">" : ">=", s.min, s.max, s.unit);
    case Kind::Integer: return fmt::format("an integer >= {} and <= {:.0f}", s.min, s.max);
    case Kind::Boolean: return "true or false";
    case Kind::Text:
      if (s.choices.empty()) return "a non-empty string";
      {
        std::string c;
        for (const auto& x : s.choices) c += (c.empty() ? "" : ", ") + ("'" + x + "'");
        return "one of " + c;
      }
  }
  return "";
}

[[noreturn]] void refuse(const std::string& source, const ParamSpec& s, const std::string& value,
                         const std::string& why = "") {
  throw InputError(fmt::format("{}: {} = {} is not allowed{}; allowed: {}", source, s.key, value,
                               why.empty() ? "" : " (" + why + ")", allowed_text(s)));
}

void check_real(const std::string& source, const ParamSpec& s, double v) {
  if (!std::isfinite(v)) refuse(source, s, fmt::format("{}", v), "not a finite number");
  bool low = s.min_exclusive ? v <= s.min : v < s.min;
  if (low || v > s.max) refuse(source, s, fmt::format("{}", v));
}

void set_real(Params& p, const std::string& source, const ParamSpec& s, double file_value) {
  check_real(source, s, file_value);
  s.real(p) = file_value * s.to_si;
}

void set_integer(Params& p, const std::string& source, const ParamSpec& s, long v) {
  if (static_cast<double>(v) < s.min || static_cast<double>(v) > s.max) refuse(source, s, std::to_string(v));
  s.set_int(p, v);
}

void set_text(Params& p, const std::string& source, const ParamSpec& s, const std::string& v) {
  if (s.choices.empty() ? v.empty() : std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end())
    refuse(source, s, "'" + v + "'");
  s.text(p) = v;
}

void flatten(const toml::table& tbl, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, node] : tbl) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &node);
  }
}

Params defaults_with_required_unset() { return Params{}; }

}  // namespace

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

Params load_params(const std::string& preset_or_file, const std::vector<std::string>& overrides) {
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
  return parse_params(text.str(), path, overrides);
}

Params parse_params(const std::string& toml_text, const std::string& path, const std::vector<std::string>& overrides) {
  toml::table tbl;
  try {
    tbl = toml::parse(toml_text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, b.line, b.column, e.description()));
  }
  Params p = defaults_with_required_unset();
  std::vector<std::pair<std::string, const toml::node*>> items;
  flatten(tbl, "", items);
  std::vector<std::string> given;
  for (const auto& item : items) {
    const std::string& key = item.first;  // not a structured binding: clang 14 cannot capture those
    const toml::node* node = item.second;
    const ParamSpec* s = find_spec(key);
    if (!s) throw InputError(fmt::format("{}: unknown key '{}'{}", path, key, suggestion(key)));
    auto type_error = [&](const char* got) {
      throw InputError(fmt::format("{}: {} has the wrong type ({}); allowed: {}", path, key, got, allowed_text(*s)));
    };
    switch (s->kind) {
      case Kind::Real:
        if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) set_real(p, path, *s, *v);
        else type_error("not a number");
        break;
      case Kind::Integer:
        if (auto v = node->as_integer()) set_integer(p, path, *s, static_cast<long>(v->get()));
        else type_error("not an integer");
        break;
      case Kind::Text:
        if (auto v = node->as_string()) set_text(p, path, *s, v->get());
        else type_error("not a string");
        break;
      case Kind::Boolean:
        if (auto v = node->as_boolean()) s->boolean(p) = v->get();
        else type_error("not a boolean");
        break;
    }
    given.push_back(key);
  }
  for (const auto& o : overrides) {
    apply_override(p, o);
    given.push_back(o.substr(0, o.find('=')));
  }
  for (const auto& s : parameter_table())
    if (s.required && std::find(given.begin(), given.end(), s.key) == given.end())
      throw InputError(fmt::format("{}: required key '{}' is missing; allowed: {}", path, s.key, allowed_text(s)));
  validate(p, path);
  return p;
}

void apply_override(Params& p, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set '{}': expected key=value, e.g. --set cell.turgor_kpa=150", assignment));
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  const ParamSpec* s = find_spec(key);
  const std::string source = "--set";
  if (!s) throw InputError(fmt::format("--set: unknown key '{}'{}", key, suggestion(key)));
  switch (s->kind) {
    case Kind::Real: {
      std::size_t used = 0;
      double v = 0;
      try { v = std::stod(value, &used); } catch (...) { used = 0; }
      if (used == 0 || used != value.size()) refuse(source, *s, "'" + value + "'", "not a number");
      set_real(p, source, *s, v);
      break;
    }
    case Kind::Integer: {
      std::size_t used = 0;
      long v = 0;
      try { v = std::stol(value, &used); } catch (...) { used = 0; }
      if (used == 0 || used != value.size()) refuse(source, *s, "'" + value + "'", "not an integer");
      set_integer(p, source, *s, v);
      break;
    }
    case Kind::Text: set_text(p, source, *s, value); break;
    case Kind::Boolean:
      if (value == "true") s->boolean(p) = true;
      else if (value == "false") s->boolean(p) = false;
      else refuse(source, *s, "'" + value + "'");
      break;
  }
}

double limit_pressure(const Params& p) { return 1.24 * p.shear_modulus * p.wall_thickness / p.radius; }

void validate(const Params& p, const std::string& source) {
  const double pmax = limit_pressure(p);
  if (p.turgor >= pmax)
    throw InputError(fmt::format(
        "{}: cell.turgor_kpa = {} is not allowed (no inflated equilibrium exists above the wall's limit pressure "
        "1.24 G t0/R0 = {:.4g} kPa); allowed: a turgor below {:.4g} kPa",
        source, p.turgor / 1e3, pmax / 1e3, pmax / 1e3));
  if (p.contraction_a > p.contraction_b)
    throw InputError(fmt::format("{}: cell.contraction_a = {} exceeds cell.contraction_b = {}; allowed: a <= b "
                                 "(the target bond length L0'(1-(a/b)(1-X/X0)) must stay positive)",
                                 source, p.contraction_a, p.contraction_b));
  if (std::abs(p.osmotic_potential + p.turgor) > 1e-9 * std::max(1.0, p.turgor))
    throw InputError(fmt::format("{}: cell.osmotic_potential_kpa = {} is not allowed with cell.turgor_kpa = {}; "
                                 "allowed: -turgor (the model's steady state needs P + Pi = 0 in every state)",
                                 source, p.osmotic_potential / 1e3, p.turgor / 1e3));
  if (p.coarse_n_wall > p.n_wall)
    throw InputError(fmt::format("{}: numerics.coarse_n_wall = {} exceeds cell.n_wall = {}; allowed: <= cell.n_wall",
                                 source, p.coarse_n_wall, p.n_wall));
}

nlohmann::json params_to_json(const Params& pc) {
  Params p = pc;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : parameter_table()) {
    switch (s.kind) {
      case Kind::Real: j[s.key] = s.real(p) / s.to_si; break;
      case Kind::Integer: j[s.key] = s.get_int(p); break;
      case Kind::Text: j[s.key] = s.text(p); break;
      case Kind::Boolean: j[s.key] = s.boolean(p); break;
    }
  }
  return j;
}

nlohmann::json schema_json() {
  Params d;
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : parameter_table()) {
    nlohmann::json e;
    e["key"] = s.key;
    e["unit"] = s.unit;
    e["required"] = s.required;
    e["description"] = s.description;
    e["allowed"] = allowed_text(s);
    if (!s.required) {
      switch (s.kind) {
        case Kind::Real: e["default"] = s.real(d) / s.to_si; break;
        case Kind::Integer: e["default"] = s.get_int(d); break;
        case Kind::Text: e["default"] = s.text(d); break;
        case Kind::Boolean: e["default"] = s.boolean(d); break;
      }
    }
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

}  // namespace celldry
