// Configuration: presets carry the paper's values; bad input is refused with a message that
// names the key, the value and what is allowed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "run/setup.hpp"
#include "config/params.hpp"
#include "core/error.hpp"
#include "state/model.hpp"

using namespace celldry;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "celldry-test-config";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string apple_with(const std::string& key_line_replacement, const std::string& original) {
  std::ifstream in(preset_directory() + "/apple.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto pos = text.find(original);
  EXPECT_NE(pos, std::string::npos) << original;
  text.replace(pos, original.size(), key_line_replacement);
  return text;
}

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Presets, CarryThePapersTableOneValues) {
  struct Row { const char* name; double R, t, G, a, b, P; int nf, nw; double h; };
  const Row rows[] = {{"apple", 75, 6, 18, 0.20, 0.90, 200, 3082, 2067, 6.8},
                      {"potato", 100, 1, 166, 0.07, 0.92, 200, 3708, 2516, 8.0},
                      {"grape", 75, 3, 33, 0.18, 0.43, 200, 3082, 2067, 6.8},
                      {"carrot", 50, 2, 33, 0.36, 0.93, 400, 2143, 1611, 5.0}};
  for (const auto& r : rows) {
    const Params p = load_params(r.name);
    EXPECT_EQ(p.cell_name, r.name);
    EXPECT_DOUBLE_EQ(p.radius, r.R * 1e-6);
    EXPECT_DOUBLE_EQ(p.wall_thickness, r.t * 1e-6);
    EXPECT_DOUBLE_EQ(p.shear_modulus, r.G * 1e6);
    EXPECT_DOUBLE_EQ(p.contraction_a, r.a);
    EXPECT_DOUBLE_EQ(p.contraction_b, r.b);
    EXPECT_DOUBLE_EQ(p.turgor, r.P * 1e3);
    EXPECT_DOUBLE_EQ(p.osmotic_potential, -r.P * 1e3);
    EXPECT_EQ(p.n_fluid, r.nf);
    EXPECT_EQ(p.n_wall, r.nw);
    EXPECT_DOUBLE_EQ(p.smoothing_length, r.h * 1e-6);
    // Table 2
    EXPECT_DOUBLE_EQ(p.viscosity, 0.1);
    EXPECT_DOUBLE_EQ(p.damping, 5e-6);
    EXPECT_DOUBLE_EQ(p.density, 1000);
    EXPECT_DOUBLE_EQ(p.permeability, 2.5e-6);
    EXPECT_DOUBLE_EQ(p.bending_stiffness, 1e-10);
    EXPECT_DOUBLE_EQ(p.contraction_stiffness, 1e4);
    EXPECT_DOUBLE_EQ(p.compression_modulus, 20e6);
    // Table 2's dt = 1e-9 s, except carrot: its damped, contracted wall is unstable at 1e-9 s
    // (docs/model-choices.md, "Time step"; Config.RefusesCarrotAtThePapersTimeStep)
    EXPECT_DOUBLE_EQ(p.time_step, r.name == std::string("carrot") ? 8e-10 : 1e-9);
  }
}

TEST(Presets, PaperResolutionReachesThePapersParticleCounts) {
  for (const auto& name : preset_names()) {
    Model m;
    State s;
    initialise(load_params(name), Resolution::Paper, m, s);
    EXPECT_EQ(s.n_wall(), m.p.n_wall) << name;
    EXPECT_EQ(s.n_fluid(), m.p.n_fluid) << name;
  }
}

TEST(Config, OverridesApplyWithUnits) {
  const Params p = load_params("apple", {"cell.turgor_kpa=150", "cell.osmotic_potential_kpa=-150", "wall.contraction_mode=two_sided", "fluid.mass_transfer=false"});
  EXPECT_DOUBLE_EQ(p.turgor, 150e3);
  EXPECT_EQ(p.contraction_mode, ContractionMode::two_sided);
  EXPECT_FALSE(p.mass_transfer);
}

TEST(Config, RefusesNegativeRadius) {
  const auto path = write_temp("neg.toml", apple_with("radius_um = -75", "radius_um = 75"));
  const std::string msg = refusal([&] { load_params(path); });
  EXPECT_NE(msg.find("cell.radius_um"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-75"), std::string::npos) << msg;
  EXPECT_NE(msg.find("allowed"), std::string::npos) << msg;
}

TEST(Config, RefusesUnknownKeyWithSuggestion) {
  const auto path = write_temp("unknown.toml", apple_with("radius_mu = 75", "radius_um = 75"));
  const std::string msg = refusal([&] { load_params(path); });
  EXPECT_NE(msg.find("cell.radius_mu"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'cell.radius_um'"), std::string::npos) << msg;
  EXPECT_NE(refusal([] { load_params("apple", {"cell.turgor=3"}); }).find("did you mean"), std::string::npos);
}

TEST(Config, RefusesContradictoryTurgorAndOsmoticPotential) {
  const std::string msg = refusal([] { load_params("apple", {"cell.turgor_kpa=150"}); });
  EXPECT_NE(msg.find("cell.osmotic_potential_kpa"), std::string::npos) << msg;
  EXPECT_NE(msg.find("coupling.pressure_boundary = mirror"), std::string::npos) << msg;
  // an osmotic offset is allowed where the fluid passes the pressure to the wall, up to the wall's
  // limit pressure (apple: 1784.7 kPa)
  const std::vector<std::string> mirror = {"fluid.density_method=summation", "coupling.pressure_boundary=mirror"};
  auto with = [&](const std::string& osmotic) {
    auto sets = mirror;
    sets.push_back("cell.osmotic_potential_kpa=" + osmotic);
    return refusal([&] { load_params("apple", sets); });
  };
  EXPECT_EQ(with("-300"), "");
  const std::string above = with("-1800");
  EXPECT_NE(above.find("limit pressure"), std::string::npos) << above;
  EXPECT_NE(above.find("-1800"), std::string::npos) << above;
}

TEST(Config, RefusesTheFluidsRepackingWhereItsMassesAreNotFree) {
  // the re-packing sets the masses from the summed density at the end of the damped stage: it needs
  // the summed density and the relaxation method, and it would change the water a water-loss cell holds
  const std::string repack = "procedure.fluid_repack_iterations=300", summation = "fluid.density_method=summation";
  const std::string continuity = refusal([&] { load_params("apple", {repack}); });
  EXPECT_NE(continuity.find("procedure.fluid_repack_iterations = 300"), std::string::npos) << continuity;
  EXPECT_NE(continuity.find("fluid.density_method = summation"), std::string::npos) << continuity;
  const std::string dynamic = refusal([&] { load_params("apple", {repack, summation, "steady.method=dynamic"}); });
  EXPECT_NE(dynamic.find("steady.method = relaxation"), std::string::npos) << dynamic;
  const std::string water = refusal([&] { load_params("apple", {repack, summation, "procedure.drying=water_loss"}); });
  EXPECT_NE(water.find("procedure.drying = contraction"), std::string::npos) << water;
  EXPECT_EQ(refusal([&] { load_params("apple", {repack, summation}); }), "");
  EXPECT_EQ(refusal([&] { load_params("apple", {"procedure.fluid_repack_iterations=0"}); }), "");
}

TEST(Config, RefusesTurgorAboveWallLimitPressure) {
  // apple: (12/7) 7^(-1/6) G t0 / R0 = 1.2394 * 18e6 * 6e-6 / 75e-6 = 1784.7 kPa
  const std::string msg = refusal([] { load_params("apple", {"cell.turgor_kpa=1800", "cell.osmotic_potential_kpa=-1800"}); });
  EXPECT_NE(msg.find("cell.turgor_kpa"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1800"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit pressure"), std::string::npos) << msg;
  EXPECT_EQ(refusal([] { load_params("apple", {"cell.turgor_kpa=1700", "cell.osmotic_potential_kpa=-1700"}); }), "");
}

TEST(Config, RefusesWrongTypeMissingKeyBadChoiceAndMissingFile) {
  const auto wrong = write_temp("wrong.toml", apple_with("radius_um = \"big\"", "radius_um = 75"));
  EXPECT_NE(refusal([&] { load_params(wrong); }).find("wrong type"), std::string::npos);
  const auto missing = write_temp("missing.toml", apple_with("", "radius_um = 75"));
  EXPECT_NE(refusal([&] { load_params(missing); }).find("required key 'cell.radius_um'"), std::string::npos);
  EXPECT_NE(refusal([] { load_params("apple", {"wall.contraction_mode=sideways"}); }).find("one_sided"), std::string::npos);
  EXPECT_NE(refusal([] { load_params("apple", {"cell.radius_um=abc"}); }).find("not a number"), std::string::npos);
  EXPECT_NE(refusal([] { load_params("apple", {"cell.radius_um=nan"}); }).find("finite"), std::string::npos);
  EXPECT_NE(refusal([] { load_params("/no/such/file.toml"); }).find("neither a preset"), std::string::npos);
}

TEST(Config, RefusesTimeStepAboveStabilityLimit) {
  Model m;
  State s;
  const std::string msg = refusal([&] { initialise(load_params("apple", {"numerics.time_step_s=1e-8"}), Resolution::Paper, m, s); });
  EXPECT_NE(msg.find("numerics.time_step_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
}

TEST(Config, RefusesCarrotAtThePapersTimeStep) {
  Model m;
  State s;
  const std::string msg =
      refusal([&] { initialise(load_params("carrot", {"numerics.time_step_s=1e-9"}), Resolution::Paper, m, s); });
  EXPECT_NE(msg.find("damped contracted wall"), std::string::npos) << msg;
  EXPECT_NE(msg.find("allowed: a time step <="), std::string::npos) << msg;
  // the limit is a property of the model: between the preset's step and the paper's
  initialise(load_params("carrot"), Resolution::Paper, m, s);
  EXPECT_GT(m.limits.wall_damped, 8e-10);
  EXPECT_LT(m.limits.wall_damped, 1e-9);
}

TEST(Config, SchemaListsEveryKeyWithUnitAndDefault) {
  const auto schema = schema_json();
  EXPECT_EQ(schema.size(), parameter_table().size());
  for (const auto& e : schema) {
    EXPECT_TRUE(e.contains("unit"));
    EXPECT_TRUE(e.contains("description"));
    EXPECT_TRUE(e["required"].get<bool>() || e.contains("default")) << e["key"];
  }
  // the echo of resolved values uses the same table
  EXPECT_EQ(params_to_json(load_params("carrot")).size(), parameter_table().size());
}

TEST(Config, EveryOptionNameParsesBackToItsValue) {
  // each option-valued key: the schema's allowed names are the enum's, and each name round-trips
  for (const auto& s : parameter_table()) {
    if (s.kind != ParamSpec::Kind::Option) continue;
    ASSERT_FALSE(s.choices.empty()) << s.key;
    for (const auto& name : s.choices) {
      std::vector<std::string> sets = {s.key + "=" + name};
      // the mirror and water-loss drying need the summed density
      if (s.key == "coupling.pressure_boundary" || s.key == "procedure.drying") sets.emplace_back("fluid.density_method=summation");
      // the lattice of a tissue of spheres (the default tissue is Voronoi cells)
      if (s.key == "tissue.lattice") sets.emplace_back("tissue.geometry=spheres");
      Params p = load_params("apple", sets);
      EXPECT_EQ(s.get_text(p), name) << s.key;
      EXPECT_EQ(params_to_json(p)[s.key], name) << s.key;
    }
    EXPECT_NE(refusal([&] { load_params("apple", {s.key + "=no_such_choice"}); }).find("allowed: one of"),
              std::string::npos)
        << s.key;
  }
  EXPECT_EQ(parse_option<SphPrecision>("single"), SphPrecision::single_precision);
  EXPECT_EQ(option_name(MceRadius::automatic), "auto");
  EXPECT_FALSE(parse_option<ContractionMode>("one-sided").has_value());
}

TEST(Config, DefaultsComeFromTheOneDeclaration) {
  // a default-constructed Params holds the schema's defaults, converted to SI
  const Params d;
  const nlohmann::json echoed = params_to_json(d);
  for (const auto& e : schema_json()) {
    if (!e.contains("default")) continue;
    EXPECT_EQ(echoed[e["key"].get<std::string>()], e["default"]) << e["key"];
  }
  EXPECT_DOUBLE_EQ(d.compression_modulus, 20e6);  // 20 MPa
  EXPECT_EQ(d.contraction_mode, ContractionMode::one_sided);
  EXPECT_EQ(d.max_steps, 600000);
}

TEST(Config, LimitPressureIsTheMaximumOfTheMembraneLaw) {
  // P(lambda) = 2 G t0 (1 - lambda^-6) / (lambda R0), scanned finely around its maximum
  const Params p = load_params("apple");
  double best = 0;
  for (double lam = 1.0; lam < 2.0; lam += 1e-6)
    best = std::max(best, 2 * p.shear_modulus * p.wall_thickness * (1 - std::pow(lam, -6)) / (lam * p.radius));
  EXPECT_NEAR(limit_pressure(p) / best, 1.0, 1e-10);
  EXPECT_NEAR(limit_pressure(p) * p.radius / (p.shear_modulus * p.wall_thickness), 1.2394, 1e-4);
}

TEST(Config, RunValuesAreCheckedLikeConfigurationValues) {
  EXPECT_DOUBLE_EQ(parse_moisture("0.5"), 0.5);
  EXPECT_DOUBLE_EQ(parse_moisture("1"), 1.0);
  for (const char* bad : {"0", "1.5", "-0.1", "abc", "0.5x", "", "nan"}) {
    const std::string msg = refusal([&] { parse_moisture(bad); });
    EXPECT_NE(msg.find("--moisture"), std::string::npos) << bad << ": " << msg;
    EXPECT_NE(msg.find("allowed: a number > 0 and <= 1"), std::string::npos) << bad << ": " << msg;
  }
  EXPECT_EQ(parse_states("1,0.5,0.1"), (std::vector<double>{1.0, 0.5, 0.1}));
  for (const char* bad : {"1,abc", "1,,0.5", "1,2", "0"}) {
    const std::string msg = refusal([&] { parse_states(bad); });
    EXPECT_NE(msg.find("--states: '"), std::string::npos) << bad << ": " << msg;
    EXPECT_NE(msg.find("each a number > 0 and <= 1"), std::string::npos) << bad << ": " << msg;
  }
}

TEST(Config, FileErrorsNameTheLine) {
  const auto path = write_temp("line.toml", apple_with("radius_um = \"big\"", "radius_um = 75"));
  const std::string msg = refusal([&] { load_params(path); });
  EXPECT_NE(msg.find("line.toml:7: cell.radius_um has the wrong type"), std::string::npos) << msg;
}
